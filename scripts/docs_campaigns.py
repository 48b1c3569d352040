"""The campaigns' documented numbers (scripts/docs): the Monte Carlo at the documented
seeds (serially: the same rows as on Dask), the sensitivity study, the synthetic telemetry
and the calibration to it. Wall times and throughput are left out: they are measured by
hand (docs/system.md, "Campaign throughput"), since no rerun repeats them."""

from __future__ import annotations

import pathlib
import warnings

import numpy as np

from aerobot_fmu import calibration as cal
from aerobot_fmu import campaigns, plots
from aerobot_fmu import runner as fr
from aerobot_fmu.fmpy_util import start_value

HOURS, STEP = 2.0, 10.0  # the campaigns' defaults
ENVELOPE_STEP = 60.0
MC_RUNS, MC_SEED = 200, 1  # the documented command
MC_LARGE_RUNS, MC_LARGE_SEED = 1000, 5
TELEMETRY = pathlib.Path("examples/data/synthetic_telemetry.csv")


def _campaign(fmu: str, runs: int, seed: int, inject=()):
    cases = campaigns.make_cases(fr.nominal_values(fmu), runs, seed, inject)
    keep = int(round(ENVELOPE_STEP / STEP))
    results, _, _, _ = campaigns.run_serial(cases, fmu, HOURS * 3600.0, STEP, keep, progress=False)
    return [r for r, _ in results], [z for _, z in results], keep


def _counts(rows) -> str:
    failed = sum(r["status"].startswith("failed") for r in rows)
    burst = sum(r["status"].startswith("burst") for r in rows)
    return f"{failed} failed, {burst} burst"


def monte_carlo(fmu_dir: pathlib.Path, figures: pathlib.Path) -> dict[str, str]:
    fmu = str(fmu_dir / "aerobot.fmu")
    rows, z_runs, keep = _campaign(fmu, MC_RUNS, MC_SEED)
    t_keep = (np.arange(int(round(HOURS * 3600.0 / STEP)) + 1) * STEP)[::keep]
    plots.monte_carlo(figures / "monte-carlo.png", rows, campaigns.envelope(z_runs), t_keep,
                      {"mode": f"seed {MC_SEED}"}, list(fr.UNCERTAIN), plots.fmu_rating(fmu))
    ok = [r for r in rows if r["status"] == "ok"]
    fa = np.array([r["float_alt_m"] for r in ok])
    ce = np.array([r["ceiling_m"] for r in ok])
    dp = np.array([r["max_dP_SP_Pa"] for r in ok])
    big, _, _ = _campaign(fmu, MC_LARGE_RUNS, MC_LARGE_SEED)
    big_fa = np.array([r["float_alt_m"] for r in big if r["status"] == "ok"])
    ground = start_value(fmu, "z_ground")
    inj, _, _ = _campaign(fmu, 1, MC_SEED, [0])
    rating = plots.fmu_rating(fmu)
    over = int(np.sum(dp > rating))
    text = (
        f"Measured (`--runs {MC_RUNS} --seed {MC_SEED}`, {HOURS:g} h at {STEP:g} s steps; "
        f"docs/figures/monte-carlo.png): {_counts(rows)}; float altitude (the mean of the last 30 min, "
        f"which on these flights is still a climb) mean {fa.mean():.0f} m, 5-95 % "
        f"{np.percentile(fa, 5):.0f}-{np.percentile(fa, 95):.0f} m, "
        f"range {span(fa.min(), fa.max())}; ceiling {span(ce.min(), ce.max())}; maximum SP gauge "
        f"{dp.min() / 1000:.1f}-{dp.max() / 1000:.1f} kPa, above the {rating / 1000:g} kPa rating in {over} runs. "
        f"{MC_LARGE_RUNS} runs of seed {MC_LARGE_SEED}: {_counts(big)}, float altitudes "
        f"{span(big_fa.min(), big_fa.max())}, {'all' if big_fa.min() > ground else 'not all'} above the "
        f"{ground:.0f} m launch elevation (the launch trimmed in thermal equilibrium, `thermal_init`, docs/model.md).")
    return {"monte-carlo": text, "inject-failure": f"`--inject-failure 0` (seed {MC_SEED}) gives run 0 the status `{inj[0]['status']}`."}


def span(a: float, b: float) -> str:
    return f"{a:.0f}-{b:.0f} m"


def sensitivity(fmu_dir: pathlib.Path, figures: pathlib.Path) -> dict[str, str]:
    fmu = str(fmu_dir / "aerobot.fmu")
    base, rows = campaigns.sensitivity(fmu, HOURS * 3600.0, STEP)
    plots.tornado(figures / "tornado.png", rows, base, HOURS)
    rows = sorted(rows, key=campaigns.swing, reverse=True)
    lines = [f"Measured ({1 + 2 * len(rows)} runs, {HOURS:g} h at {STEP:g} s steps; nominal float "
             f"{base['float_alt_m']:.0f} m, ceiling {base['ceiling_m']:.0f} m):", "",
             "| parameter | low .. high | float altitude change low / high |", "| --- | --- | --- |"]
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"| `{r['parameter']}` | {r['low']:.3g} .. {r['high']:.3g} {r['unit']} | {r['status']} |")
            continue
        unit = "" if r["unit"] == "1" else f" {r['unit']}"
        lines.append(f"| `{r['parameter']}` | {r['low']:.3g} .. {r['high']:.3g}{unit} | "
                     f"{r['dz_float_low_m']:+.0f} / {r['dz_float_high_m']:+.0f} m |".replace("+0 ", "0 ")
                     .replace("-0 ", "0 "))
    top = rows[0]
    lines += ["", f"The largest swing is `{top['parameter']}`'s "
              f"({abs(top['dz_float_high_m'] - top['dz_float_low_m']):.0f} m between its low and high value)."]
    return {"sensitivity": "\n".join(lines)}


def telemetry(fmu_dir: pathlib.Path, out: pathlib.Path) -> None:
    """The shipped synthetic telemetry, made from today's FMU at the documented settings."""
    cal.make_synthetic(out, str(fmu_dir / "aerobot.fmu"))


def calibration(fmu_dir: pathlib.Path, figures: pathlib.Path, telemetry_csv: pathlib.Path) -> dict[str, str]:
    fmu = str(fmu_dir / "aerobot.fmu")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", cal.FitWarning)
        res = cal.calibrate(telemetry_csv, fmu)
    s = res["series"]
    res["telemetry"] = str(TELEMETRY)  # the figure's title names the shipped file
    plots.calibration(figures / "calibration.png", s["time_s"], s["z_obs"], s["z_fit"], s["z_scan"], s["p_obs"],
                      s["p_fit"], res)
    est, err = res["estimate"], res["error"]
    text = (
        f"Measured with the defaults (`calibrate.py`) on the shipped file: the scan's best is "
        f"{res['scan_best_free_lift0'] * 1000:.0f} g, the fit gives free lift {est['free_lift0']:.4f} kg "
        f"(error {err['free_lift0'] * 1000:+.1f} g), convection scale {est['convection_scale']:.4f}, drag scale "
        f"{est['drag_scale']:.4f}, rms altitude residual {res['rms_z_m']:.1f} m (the noise); "
        f"{res['fmu_runs']} FMU runs; {len(caught)} warnings.")
    return {"calibration": text}
