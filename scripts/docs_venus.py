"""The Venus 25-day flight's documented numbers (scripts/docs, examples/venus_25_days.py):
the default schedule in the built-in environment, a longer vent and a longer pump, and the
same schedule coupled to environment-venus.fmu."""

from __future__ import annotations

import pathlib

import numpy as np

from aerobot_fmu import Flight, plots
from aerobot_fmu import flights as fl
from aerobot_fmu.fmpy_util import start_value

DAY = fl.DAY
DAYS, STEP, VENT_H, PUMP_H = 25.0, 60.0, 0.25, 2.0  # the example's defaults


def fly(flight: Flight, vent_hours: float = VENT_H, pump_hours: float = PUMP_H):
    try:
        res, intervals, noons = fl.fly_venus(flight, DAYS, STEP, vent_hours, pump_hours)
    finally:
        flight.free()
    return res, dict((k, (t0, t1)) for k, t0, t1 in intervals), noons, fl.transfer_effects(res, intervals)


def superheat(res: np.ndarray, m: np.ndarray) -> float:
    return float(np.max(np.maximum(res["T_ZP"], res["T_SP"])[m] - res["T_atm"][m]))


def venus(fmu_dir: pathlib.Path, figures: pathlib.Path) -> dict[str, str]:
    fmu = str(fmu_dir / "aerobot-venus.fmu")
    res, iv, noons, eff = fly(Flight.builtin(fmu))
    plots.venus(res, [(k, *v) for k, v in iv.items()], noons,
                "Altitude over the Venus surface (aerobot-venus.fmu, built-in environment)",
                figures / "venus-25-days.png")
    (v0, v1), (p0, p1) = iv["vent"], iv["pump"]
    vent, pump = eff
    t, z = res["time"], res["z"]
    before = t < v0
    k_pass = int(np.argmax(np.where(before, z, -np.inf)))
    mid = (t > v1) & (t < p0)
    after = t > p1 + 6 * 3600.0
    rating = start_value(fmu, "dP_SP_max")
    laps = (res["lon_unwrapped"][0] - res["lon_unwrapped"][-1]) / 360.0

    vr, viv, _, veff = fly(Flight.builtin(fmu), vent_hours=1.0)
    pr, piv, _, peff = fly(Flight.builtin(fmu), pump_hours=4.0)
    plots.shape_regimes(pr, "Shape regimes of the Venus aerobot pumped for 4 h (aerobot-venus.fmu)",
                        figures / "shape-regimes.png")
    shares = {name: float(np.mean(pr["shape_regime"] == value)) for value, name in plots.SHAPE_REGIMES.items()}
    zp_h = vr["zp_full"].sum() * STEP / 3600.0
    first_full = vr["time"][vr["zp_full"] > 0.5]

    cr, civ, _, _ = fly(Flight.coupled(fmu_dir.parent / "ssp" / "venus-closed-loop.ssp"))
    dz = np.abs(cr["z"] - z)
    up_to_pump = (t >= v0) & (t < p0)
    cp0 = civ["pump"][0]
    descent = (t >= p0) & (t < 16 * DAY)
    k_d = int(np.argmax(np.where(descent, dz, -np.inf)))
    late = t >= 16 * DAY
    lag = float(np.interp(p0, cr["time"], cr["lon_unwrapped"]) - np.interp(p0, t, res["lon_unwrapped"]))  # westward drift
    c_after = fl.night_float(cr, cp0 + (p1 - p0) + 6 * 3600.0, cp0 + (p1 - p0) + 6 * 3600.0 + 7 * DAY)
    flags = "neither `sp_overpressure` nor `zp_full` ever set" if not (
        res["sp_overpressure"].any() or res["zp_full"].any()) else "`sp_overpressure` or `zp_full` set at times"
    km = lambda m: f"{m / 1000:.2f} km"  # noqa: E731
    text = f"""\
- {laps:.2f} circumnavigations and {len(noons)} local noons (days {', '.join(f'{tn / DAY:.2f}' for tn in noons)}) \
in {DAYS:g} days; latitude {res['lat'][0]:.1f} -> {res['lat'][-1]:.1f} deg: the built-in meridional wind is zero \
up to 55 km and poleward above (docs/environment.md), so the aerobot drifts poleward only above its \
{vent['before'] / 1000:.1f} km night float, on its daytime excursions and after the vent.
- Passive: {km(vent['before'])} at night (the deployment altitude: the aerobot is released moving with the \
wind), a daytime excursion to {km(z[k_pass])} peaking at local noon ({res['local_solar_time'][k_pass]:.2f} h; \
the gases up to about {superheat(res, before):.0f} K above the air).
- Vent at day {v0 / DAY:.2f}: {-vent['dm_SP']:.2f} kg SP -> ZP in {(v1 - v0) / 60:.0f} min; night float \
{km(vent['before'])[:-3]} -> {km(vent['after'])}, with the daytime excursion to {km(z[mid].max())} (the gases \
up to about {superheat(res, mid):.0f} K above the air).
- Pump at day {p0 / DAY:.2f} (at the third noon): {pump['dm_SP']:.2f} kg ZP -> SP in {(p1 - p0) / 3600:g} h; \
night float {km(pump['before'])[:-3]} -> {km(pump['after'])}, the fourth noon's excursion to {km(z[after].max())}.
- {km(z.min())[:-3]}-{km(z.max())} throughout; SP gauge {res['dP_SP'].min() / 1000:.1f}-\
{res['dP_SP'].max() / 1000:.1f} kPa (rating {rating / 1000:g} kPa), {flags}.
- Why {VENT_H * 60:.0f} min and {PUMP_H:g} h: a 1 h vent ({-veff[0]['dm_SP']:.2f} kg) floats the aerobot at \
{veff[0]['after'] / 1000:.1f} km by night and takes it to the ZP-full ceiling, {vr['z'].max() / 1000:.1f} km, by \
day ({zp_h:.0f} h of `zp_full` in the {DAYS:g} days, the first at day \
{first_full[0] / DAY if first_full.size else float('nan'):.2f}); a 4 h pump from the \
{peff[1]['before'] / 1000:.1f} km night float's noon moves {peff[1]['dm_SP']:.2f} kg (the pump is volumetric, \
and the ZP gas gets denser as the aerobot sinks) and takes it to {pr['z'].min() / 1000:.1f} km. Both leave the \
52-62 km band the design is for (docs/venus-sizing.md).
- With `--ssp target/ssp/venus-closed-loop.ssp`: the same schedule, {km(cr['z'].min())[:-3]}-{km(cr['z'].max())}; \
within {dz[before].max():.0f} m of the built-in flight before the vent and at most {dz[up_to_pump].max():.0f} m \
apart up to the pump (median {np.median(dz[up_to_pump]):.0f} m). The coupled aerobot lags {lag:.2f} deg in \
longitude by then, so its third local noon, and the pump, come {(cp0 - p0) / 60:.0f} min later (day \
{cp0 / DAY:.2f}); the two descents are up to {dz[k_d]:.0f} m apart (day {t[k_d] / DAY:.2f}), and after day 16 \
they are again within {dz[late].max():.0f} m (median {np.median(dz[late]):.0f} m), night floats \
{pump['after'] / 1000:.2f} and {c_after / 1000:.2f} km."""
    regimes = ", ".join(f"{name} {100 * share:.1f} %" for name, share in shares.items() if share > 0)
    shape = (f"The figure: the 25-day Venus flight of examples/venus_25_days.py with a 4 h pump "
             f"(`scripts/docs`), sampled once a minute: {regimes}. The pump takes the aerobot to "
             f"{pr['z'].min() / 1000:.1f} km, far below the 52-62 km band of the design range, whose "
             "flights meet no stand-in (\"Design range\").")
    return {"venus-25-days": text, "shape-regimes": shape}
