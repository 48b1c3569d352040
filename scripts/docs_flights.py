"""The flights behind the documented numbers (scripts/docs): each function flies what an
example flies at its documented settings, writes its figure and returns the text of its
generated blocks {name: markdown}. Numbers are rounded as written, so that a rerun on the
same FMUs gives the same text.
"""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np
from fmpy import read_model_description, simulate_fmu

from aerobot_fmu import Flight, fly_targets, plots, read_system
from aerobot_fmu import flights as fl
from aerobot_fmu.fmpy_util import start_value
from aerobot_fmu.masters import CLOSED_LOOP_FLIGHTS, CLOSED_LOOP_RECORD
from aerobot_fmu.system import component_value

Blocks = dict[str, str]

# A climb, not a creep: the default flight's rate once above the dawn inversion.
CLIMB_RATE = 0.1  # m/s


def span(a: float, b: float, fmt: str = ".0f", unit: str = "m") -> str:
    """"a-b unit", or "a unit" when both round alike (as the docs write a range)."""
    sa, sb = format(a, fmt), format(b, fmt)
    return f"{sa} {unit}" if sa == sb else f"{sa}-{sb} {unit}"


def at(res: np.ndarray, name: str, t: float) -> float:
    return float(np.interp(t, res["time"], res[name]))


def minutes(res: np.ndarray, flag: str, step: float) -> float:
    return float(res[flag].sum() * step / 60.0)


# --- the default flight ---------------------------------------------------------------------

def default_flight(fmu_dir: pathlib.Path, figures: pathlib.Path) -> Blocks:
    fmu = str(fmu_dir / "aerobot.fmu")
    md = read_model_description(fmu)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    res = simulate_fmu(fmu, output=outputs)
    rating = plots.fmu_rating(fmu)
    plots.default_flight(res, f"{md.modelName}: default flight, no inputs (altitude, pressures, "
                         f"temperatures)", figures / "default-flight.png", rating)
    t, z, vz = res["time"], res["z"], res["v_z"]
    k = int(np.argmax((t > 600.0) & (vz > CLIMB_RATE)))  # the end of the creep (after the launch transient)
    t_b, z_b = float(t[k]), float(z[k])
    late = t >= t_b + 600.0
    rate = float(np.polyfit(t[late], z[late], 1)[0])
    text = (
        f"Launch from {z[0]:.0f} m with {start_value(fmu, 'free_lift0'):.2f} kg free lift at "
        f"{res['local_solar_time'][0]:.1f} h local solar time, {t[-1] / 3600:g} h: the aerobot creeps "
        f"through the dawn inversion (docs/environment.md, \"Air\") at "
        f"{np.mean(vz[(t > 300) & (t < t_b)]):.2f} m/s, {z[0]:.0f} -> {z_b:.0f} m in {t_b / 60:.0f} min, "
        f"then climbs at {rate:.2f} m/s and is still rising at the end ({z[-1]:.0f} m, "
        f"{vz[-1]:.2f} m/s): it does not reach a float in the default experiment. "
        f"SP gauge at most {res['dP_SP'].max() / 1000:.1f} kPa (rating {rating / 1000:g} kPa).")
    return {"default-flight": text}


# --- Nevada vent and pump -------------------------------------------------------------------

def _builtin_schedule(fmu: str, schedule: Any, stop: float, step: float) -> np.ndarray:
    """The schedule flown by the aerobot FMU alone (its built-in environment)."""
    f = Flight.builtin(fmu)
    try:
        rows, t, k = [], 0.0, 0
        while True:
            rows.append((t, f.get("z")))
            if t >= stop - 1e-9:
                break
            f.step(t, step, *fl.commands(schedule, t))
            k += 1
            t = k * step
    finally:
        f.free()
    return np.array(rows, dtype=[("time", float), ("z", float)])


def nevada_vent_pump(fmu_dir: pathlib.Path, figures: pathlib.Path) -> Blocks:
    ssp = fmu_dir.parent / "ssp" / "nevada-closed-loop.ssp"
    stop, step = fl.STOP, fl.STEP
    res = fl.fly_schedule(ssp, fl.SCHEDULE, stop, step)
    long = fl.fly_schedule(ssp, [], 8 * 3600.0, step)  # no action, on to the ZP-full ceiling
    none = long[long["time"] <= stop + 1e-9]
    no_pump = fl.fly_schedule(ssp, [s for s in fl.SCHEDULE if s[0] != "pump"], stop, step)
    dz_vent, dz_pump, dm_vent, dm_pump = fl.check(res, none, no_pump, fl.SCHEDULE)
    rating = component_value(ssp, "aerobot", "dP_SP_max")
    plots.nevada_vent_pump(res, none, no_pump, fl.SCHEDULE, figures / "nevada-vent-pump.png", rating)
    (_, v0, v1), (_, p0, p1) = [next(s for s in fl.SCHEDULE if s[0] == k) for k in ("vent", "pump")]
    full = long["time"][long["zp_full"] > 0.5]
    ceiling = f"the ZP-full ceiling comes at {full[0] / 3600:.1f} h" if full.size else "no ZP-full ceiling in 8 h"
    over = [minutes(r, "sp_overpressure", step) for r in (res, none)]
    built = _builtin_schedule(str(fmu_dir / "aerobot.fmu"), fl.SCHEDULE, stop, step)
    dz = np.abs(built["z"] - res["z"])
    i = int(np.argmax(dz))
    z0 = res["z"][0]
    text = f"""\
- No action: the slow morning climb of the default flight ({component_value(ssp, 'aerobot', 'free_lift0'):.2f} kg \
free lift, SP at {at(none, 'dP_SP', 0) :.0f} Pa), {z0:.0f} m to {at(none, 'z', 1800):.0f} m in 30 min, \
{at(none, 'z', 6600):.0f} m at 110 min, {at(none, 'z', 9600):.0f} m at 160 min and {none['z'][-1]:.0f} m at \
{stop / 3600:g} h, {'still climbing' if none['v_z'][-1] > 0 else 'descending'}, the ZP \
{'slack throughout' if not none['zp_full'].any() else 'full at times'} ({ceiling}).
- Vent ({(v1 - v0) / 60:g} min): {dm_vent:.3f} kg SP -> ZP, {dz_vent:+.0f} m against the no-action flight 5 min \
after it closes: at {v0 / 60:g} min the aerobot is still in the dawn inversion, {at(res, 'z', v0) - z0:.0f} m up, \
with {at(res, 'dP_SP', v0) / 1000:.1f} kPa of SP gauge, so the vent moves little helium; the SP gas cools on \
expansion.
- Pump ({(p1 - p0) / 60:g} min): {dm_pump:.3f} kg ZP -> SP (the two Boxer pumps, about \
{dm_pump / (p1 - p0) * 1e6:.0f} mg/s), {dz_pump:+.0f} m against the vent-only flight 5 min after it stops; \
{res['pump_energy'][-1]:.0f} J of pump energy. At {stop / 3600:g} h the flight with the schedule is at \
{res['z'][-1]:.0f} m, the vent-only flight at {no_pump['z'][-1]:.0f} m.
- SP gauge: at most {res['dP_SP'].max() / 1000:.1f} kPa with the schedule, {none['dP_SP'].max() / 1000:.1f} kPa \
on the no-action flight (rating {rating / 1000:g} kPa): `sp_overpressure` for the last {over[0]:.0f} min with \
the schedule, {over[1]:.0f} min without.
- The same schedule with the aerobot's built-in environment (aerobot.fmu alone, the `environment = builtin` \
default) flies within {dz[i]:.0f} m of the coupled flight (largest at {built['time'][i] / 60:.0f} min; \
{dz[-1]:.0f} m apart at {stop / 3600:g} h): the coupling's one-step delay of the environment \
(docs/environment-fmu.md, "Time and stepping") and the external atmosphere's hydrostatic pressure \
(docs/environment.md)."""
    return {"nevada-vent-pump": text}


# --- closed loop ----------------------------------------------------------------------------

NEVADA_LONG = dict(targets=[(0.0, 1800.0), (7200.0, 2300.0), (14400.0, 2000.0)], stop=21600.0)
RECORD = CLOSED_LOOP_RECORD + ("aerobot.on_ground", "aerobot.sp_burst")


def _last_halves(r: np.ndarray, targets: Any) -> list[str]:
    out = []
    for (t0, _), t1 in zip(targets, [t for t, _ in targets[1:]] + [r["time"][-1]]):
        m = (r["time"] >= t0 + 0.5 * (t1 - t0)) & (r["time"] <= t1)
        out.append(span(r["aerobot.z"][m].min(), r["aerobot.z"][m].max()))
    return out


def closed_loop(fmu_dir: pathlib.Path, figures: pathlib.Path) -> Blocks:
    ssp_dir = fmu_dir.parent / "ssp"

    def fly(name: str, flight: dict[str, Any], figure: str | None = None) -> tuple[np.ndarray, float]:
        ssp = ssp_dir / f"{name}.ssp"
        r = fly_targets(ssp, flight["targets"], flight["stop"], flight["step"], RECORD)
        deadband = read_system(ssp)[0]["controller"].bindings["deadband"][1]
        if figure:
            plots.closed_loop(r, deadband, component_value(ssp, "aerobot", "dP_SP_max"),
                              f"{name}.ssp: closed loop, targets "
                              f"{' -> '.join(f'{z / 1000:g}' for _, z in flight['targets'])} km, "
                              f"{flight['step']:g} s steps", figures / figure)
        return r, deadband

    venus = CLOSED_LOOP_FLIGHTS["venus"]
    nevada = CLOSED_LOOP_FLIGHTS["nevada"]
    vh, db_v = fly("venus-hold", venus)
    vc, _ = fly("venus-closed-loop", venus, "closed-loop-venus.png")
    nh, db_n = fly("nevada-hold", nevada)
    nl, _ = fly("nevada-hold", dict(nevada, **NEVADA_LONG), "closed-loop-nevada.png")
    landings = [t for k, t in plots.events(nl["time"], nl["aerobot.on_ground"], nl["aerobot.sp_burst"])
                if k == "landing"]
    landed = f"it lands at {landings[0] / 3600:.1f} h" if landings else "it does not land"
    text = (
        f"Measured (venus-hold.ssp): {', '.join(_last_halves(vh, venus['targets']))}, deadband {db_v:.0f} m "
        f"(venus-closed-loop.ssp, `--environment`: {', '.join(_last_halves(vc, venus['targets']))}). "
        f"Nevada (nevada-hold.ssp, released at local noon, the SSD's start): "
        f"{' and '.join(_last_halves(nh, nevada['targets']))}, deadband {db_n:.0f} m; through the morning the "
        f"prototype's pumps cannot hold it below its ceiling, and after about 3.5 h the afternoon's cooling has "
        f"spent the SP's reserve (the third line: {landed}; docs/system.md).")
    return {"closed-loop": text}
