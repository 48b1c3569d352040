"""Calibration of free lift, convection scale and drag of the Nevada flight to telemetry.

The telemetry is CSV with columns `time_s`, `z_m` and optionally `P_SP_Pa` (lines starting
with # are comments), with an optional sidecar JSON (same name, .json) recording the FMU
GUID that made it and, for synthetic telemetry, the true values. `calibrate` refuses
telemetry whose sidecar names another FMU than the one fitted, and warns when a fit sits
on a bound of the scan or of the least-squares box (the best lies outside: widen it).
"""

from __future__ import annotations

import csv
import json
import math
import os
import pathlib
import time
import warnings
from typing import Any, Mapping, Sequence

import numpy as np

from . import runner as fr
from .fmpy_util import guid

FITTED = ("free_lift0", "convection_scale", "drag_scale")
# The synthetic telemetry's true values: off the design point, so that the fit must move.
SYNTHETIC_TRUTH = {"free_lift0": 0.37, "convection_scale": 1.2, "drag_scale": 0.9}
SCAN_STEP = 0.05  # kg: the paper's 50 g free-lift steps
LOWER, UPPER = [0.0, 0.3, 0.3], [2.0, 3.0, 3.0]  # the least-squares box of FITTED


class TelemetryError(ValueError):
    """Telemetry that cannot be fitted: unreadable, or made by another FMU."""


class FitWarning(UserWarning):
    """A fit that sits on a bound of its scan or box."""


class Model:
    """The FMU as a function of the three fitted numbers, sampled at the telemetry times."""

    def __init__(self, fmu: str | os.PathLike[str], t_obs: np.ndarray, step: float) -> None:
        self.fmu = fmu
        self.nominal = fr.nominal_values(fmu)
        self.t_obs = t_obs
        self.step = step
        self.stop = math.ceil(t_obs[-1] / step) * step
        self.runs = 0

    def params(self, x: Sequence[float]) -> dict[str, float]:
        fl, conv, drag = x
        return {"free_lift0": fl, "convection_scale": conv,
                "Cd_top": drag * self.nominal["Cd_top"], "Cd_side": drag * self.nominal["Cd_side"]}

    def __call__(self, x: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        self.runs += 1
        traj = fr.run_flight(self.params(x), self.stop, self.step, fmu_path=self.fmu)
        return (np.interp(self.t_obs, traj["time"], traj["z"]),
                np.interp(self.t_obs, traj["time"], traj["P_SP"]))


def sidecar(path: str | os.PathLike[str]) -> pathlib.Path:
    """The telemetry's sidecar JSON."""
    return pathlib.Path(path).with_suffix(".json")


def read_telemetry(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """The telemetry's columns as arrays; raises TelemetryError naming the bad line."""
    rows = [ln for ln in pathlib.Path(path).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    reader = csv.DictReader(rows)
    data: dict[str, list[float]] = {k: [] for k in reader.fieldnames or []}
    for i, r in enumerate(reader, start=2):
        for k, v in r.items():
            try:
                data[k].append(float(v))
            except (TypeError, ValueError):
                raise TelemetryError(f"{path}: data line {i}: {k} = {v!r} is not a number") from None
    for need in ("time_s", "z_m"):
        if need not in data:
            raise TelemetryError(f"{path}: no column {need!r} (have {list(data)})")
    out = {k: np.array(v) for k, v in data.items()}
    bad = ~np.isfinite(out["time_s"]) | ~np.isfinite(out["z_m"])
    if bad.any():
        i = int(np.argmax(bad))
        raise TelemetryError(f"{path}: row {i + 1}: time_s = {out['time_s'][i]}, z_m = {out['z_m'][i]} (must be finite)")
    if np.any(np.diff(out["time_s"]) <= 0):
        raise TelemetryError(f"{path}: time_s must increase strictly")
    return out


def check_guid(telemetry: str | os.PathLike[str], fmu: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The telemetry's sidecar (None without one); raises TelemetryError when it records
    another FMU's GUID: a fit to another model's telemetry recovers nothing."""
    meta_path = sidecar(telemetry)
    if not meta_path.is_file():
        return None
    meta = json.loads(meta_path.read_text())
    made, have = meta.get("fmu_guid"), guid(fmu)
    if made is not None and made != have:
        raise TelemetryError(
            f"{telemetry} was made by the FMU with GUID {made} ({meta_path.name}), {fmu} has {have}: "
            f"regenerate it (examples/calibrate.py --make-synthetic {telemetry}) or fit the FMU that made it")
    return meta


def make_synthetic(path: str | os.PathLike[str], fmu: str | os.PathLike[str], hours: float = 2.0,
                   telemetry_step: float = 10.0, step: float = 10.0, sigma_z: float = 3.0, sigma_p: float = 30.0,
                   seed: int = 8, truth: Mapping[str, float] = SYNTHETIC_TRUTH) -> dict[str, Any]:
    """Writes telemetry made by the FMU with `truth` plus Gaussian noise, and its sidecar
    (the truth, the noise, the FMU's GUID); returns the sidecar's content."""
    t = np.arange(0.0, hours * 3600.0 + telemetry_step / 2, telemetry_step)
    truth = dict(truth)
    z, p = Model(fmu, t, step)([truth[k] for k in FITTED])
    rng = np.random.default_rng(seed)
    z_obs = z + sigma_z * rng.standard_normal(t.size)
    p_obs = p + sigma_p * rng.standard_normal(t.size)
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"truth": truth, "sigma_z_m": sigma_z, "sigma_p_Pa": sigma_p, "seed": seed, "fmu_guid": guid(fmu),
            "flight_s": float(t[-1]), "model_step_s": step}
    with open(path, "w", newline="") as f:
        f.write("# Synthetic Nevada-flight telemetry made by examples/calibrate.py --make-synthetic\n")
        f.write("# from target/fmu/aerobot.fmu with known values plus Gaussian noise:\n")
        f.write("# truth: " + ", ".join(f"{k} = {v:g}" for k, v in truth.items())
                + f"; noise: sigma_z = {sigma_z:g} m, sigma_p = {sigma_p:g} Pa; seed {seed}\n")
        w = csv.writer(f)
        w.writerow(["time_s", "z_m", "P_SP_Pa"])
        for row in zip(t, z_obs, p_obs):
            w.writerow([f"{row[0]:g}", f"{row[1]:.2f}", f"{row[2]:.1f}"])
    sidecar(path).write_text(json.dumps(meta, indent=2) + "\n")
    return meta


def calibrate(telemetry: str | os.PathLike[str], fmu: str | os.PathLike[str], step: float = 10.0,
              use_pressure: bool = False, sigma_z: float = 3.0, sigma_p: float = 30.0, scan_min: float = 0.10,
              scan_max: float = 0.80, max_nfev: int = 60) -> dict[str, Any]:
    """The fit: a scan of the free lift in 50 g steps at nominal convection and drag (as
    the paper tailored it by hand), then a bounded soft-L1 least-squares refinement of all
    three (scipy), residuals weighted by sigma_z and sigma_p. Returns the result (estimates,
    1-sigma, scan, rms, warnings, truth and error when the sidecar has them) and, under
    "series", the observed and fitted series. Raises TelemetryError; warns FitWarning."""
    meta = check_guid(telemetry, fmu)
    tel = read_telemetry(telemetry)
    if use_pressure and "P_SP_Pa" not in tel:
        raise TelemetryError(f"--use-pressure: {telemetry} has no P_SP_Pa column")
    if use_pressure and not np.isfinite(tel["P_SP_Pa"]).all():
        i = int(np.argmax(~np.isfinite(tel["P_SP_Pa"])))
        raise TelemetryError(f"{telemetry}: row {i + 1}: P_SP_Pa = {tel['P_SP_Pa'][i]} (must be finite with --use-pressure)")
    t = tel["time_s"]
    model = Model(fmu, t, step)
    z_obs, p_obs = tel["z_m"], tel.get("P_SP_Pa")
    failures: list[str] = []

    def residuals(x: Sequence[float]) -> np.ndarray:
        try:
            z, p = model(x)
        except fr.RunError as e:  # an impossible trial point: a large, finite penalty
            failures.append(f"{dict(zip(FITTED, x))}: {e}")
            return np.full(t.size * (2 if use_pressure else 1), 1e3)
        r = (z - z_obs) / sigma_z
        if use_pressure:
            r = np.concatenate([r, (p - p_obs) / sigma_p])
        return r

    tic = time.perf_counter()
    scan = []
    grid = np.arange(scan_min, scan_max + SCAN_STEP / 2, SCAN_STEP)
    for fl in grid:
        r = residuals([fl, 1.0, 1.0])
        scan.append((float(fl), float(np.sqrt(np.mean(r ** 2)))))
    fl0 = min(scan, key=lambda s: s[1])[0]
    from scipy.optimize import least_squares

    sol = least_squares(residuals, x0=[fl0, 1.0, 1.0], bounds=(LOWER, UPPER), loss="soft_l1", f_scale=2.0,
                        diff_step=1e-3, x_scale=[0.05, 0.1, 0.1], max_nfev=max_nfev)
    wall = time.perf_counter() - tic
    est = dict(zip(FITTED, map(float, sol.x)))
    try:  # 1-sigma from the Gauss-Newton covariance (J^T J)^-1 of the weighted residuals
        sd = dict(zip(FITTED, map(float, np.sqrt(np.diag(np.linalg.inv(sol.jac.T @ sol.jac))))))
    except np.linalg.LinAlgError:
        sd = {k: math.nan for k in FITTED}
    z_fit, p_fit = model(sol.x)
    z_scan, _ = model([fl0, 1.0, 1.0])
    notes = bound_warnings(fl0, grid, est)
    for n in notes:
        warnings.warn(n, FitWarning, stacklevel=2)
    result: dict[str, Any] = {
        "telemetry": str(telemetry), "use_pressure": use_pressure, "estimate": est, "sigma": sd,
        "scan_best_free_lift0": fl0, "scan": scan, "rms_z_m": float(np.sqrt(np.mean((z_fit - z_obs) ** 2))),
        "fmu_runs": model.runs, "wall_s": wall, "optimizer": sol.message, "nfev": int(sol.nfev),
        "njev": int(sol.njev or 0), "failed_trial_runs": failures, "warnings": notes}
    if meta and "truth" in meta:
        result["truth"] = meta["truth"]
        result["error"] = {k: est[k] - meta["truth"][k] for k in FITTED}
    result["series"] = {"time_s": t, "z_obs": z_obs, "z_fit": z_fit, "z_scan": z_scan, "p_obs": p_obs, "p_fit": p_fit}
    return result


def bound_warnings(fl0: float, grid: np.ndarray, est: Mapping[str, float]) -> list[str]:
    """Messages for a scan best on the scan's end and an estimate on the box's bound."""
    out = []
    if len(grid) > 1 and (fl0 == grid[0] or fl0 == grid[-1]):
        out.append(f"the free-lift scan's best, {fl0 * 1000:.0f} g, is on its bound "
                   f"({grid[0] * 1000:.0f}..{grid[-1] * 1000:.0f} g): the best fit may lie outside; widen the scan")
    for k, lo, hi in zip(FITTED, LOWER, UPPER):
        if min(est[k] - lo, hi - est[k]) <= 1e-3 * (hi - lo):
            out.append(f"{k} = {est[k]:.4f} sits on its least-squares bound ({lo:g}..{hi:g})")
    return out


def write_fit(out: pathlib.Path, result: Mapping[str, Any]) -> None:
    """out/fit.json (the result without the series) and out/fit.csv (the series)."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "fit.json").write_text(json.dumps({k: v for k, v in result.items() if k != "series"}, indent=2) + "\n")
    s = result["series"]
    with open(out / "fit.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "z_obs_m", "z_fit_m", "z_scan_m", "P_SP_obs_Pa", "P_SP_fit_Pa"])
        for i in range(s["time_s"].size):
            w.writerow([f"{s['time_s'][i]:g}", f"{s['z_obs'][i]:.2f}", f"{s['z_fit'][i]:.2f}", f"{s['z_scan'][i]:.2f}",
                        "" if s["p_obs"] is None else f"{s['p_obs'][i]:.1f}", f"{s['p_fit'][i]:.1f}"])
