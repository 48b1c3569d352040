"""The paper's flights as schedules over a `Flight` (docs/system.md, examples/README.md):

* the Venus schedule: one circumnavigation passive, then a vent (SP -> ZP, raises the
  float), then a pump (ZP -> SP, lowers it) on the dayside after the third local noon; it
  reads only the outputs (the unwrapped longitude, the local solar time);
* the Nevada vent-and-pump schedule: fixed periods after release at sunrise, flown on
  the aerobot coupled to the environment FMU, with the physics checks of the result.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from .flight import Flight
from .system import PathArg

Interval = tuple[str, float, float]

# --- Venus ---------------------------------------------------------------------------------

DAY = 86400.0  # s
NOON = 12.0  # h, local solar time


def wrap180(deg: Any) -> Any:
    return (deg + 180.0) % 360.0 - 180.0


def is_night(lst: Any) -> Any:
    """Deep night, away from the twilight and the daytime excursion: 20 h to 4 h."""
    return (lst >= 20.0) | (lst < 4.0)


def fly_venus(flight: Flight, days: float, step: float, vent_hours: float, pump_hours: float,
              noons_before_pump: int = 3) -> tuple[np.ndarray, list[Interval], list[float]]:
    """Flies the schedule; returns (structured array, intervals [(kind, t0, t1)], noon times)."""
    rows, noon_times = [], []
    y = flight.values()
    y["local_solar_time"] = flight.local_solar_time()
    lon0 = lon_prev = lon_unwrapped = y["lon"]
    lst_prev = y["local_solar_time"]
    vent_start = pump_start = None
    n_steps = int(round(days * DAY / step))
    t = 0.0
    for k in range(n_steps + 1):
        if k > 0:
            lon_unwrapped += wrap180(y["lon"] - lon_prev)
            lon_prev = y["lon"]
            if lst_prev < NOON <= y["local_solar_time"]:
                noon_times.append(t)
            lst_prev = y["local_solar_time"]
        # The schedule: vent once round the planet, pump after the third local noon.
        if vent_start is None and lon_unwrapped <= lon0 - 360.0:
            vent_start = t
        if pump_start is None and len(noon_times) >= noons_before_pump:
            pump_start = t
        vent = vent_start is not None and t < vent_start + 3600.0 * vent_hours
        pump = pump_start is not None and t < pump_start + 3600.0 * pump_hours
        rows.append((t, lon_unwrapped, float(vent), float(pump), *y.values()))
        if k == n_steps:
            break
        flight.step(t, step, vent, pump)
        t = (k + 1) * step
        y = flight.values()
        y["local_solar_time"] = flight.local_solar_time()
        bad = [n for n, v in y.items() if not math.isfinite(v)]
        if bad:
            raise RuntimeError(f"non-finite output {bad[0]} = {y[bad[0]]} at t = {t:.0f} s")
    names = ["time", "lon_unwrapped", "vent_cmd", "pump_cmd"] + flight.outputs
    res = np.array(rows, dtype=[(n, float) for n in names])
    intervals = []
    if vent_start is not None:
        intervals.append(("vent", vent_start, vent_start + 3600.0 * vent_hours))
    if pump_start is not None:
        intervals.append(("pump", pump_start, pump_start + 3600.0 * pump_hours))
    return res, intervals, noon_times


def night_float(res: np.ndarray, t0: float, t1: float) -> float:
    """Median altitude [m] over the deep-night points in [t0, t1), NaN if there are none."""
    m = (res["time"] >= t0) & (res["time"] < t1) & is_night(res["local_solar_time"])
    return float(np.median(res["z"][m])) if m.any() else math.nan


def transfer_effects(res: np.ndarray, intervals: Sequence[Interval], window: float = 7.0 * DAY,
                     settle: float = 6 * 3600.0) -> list[dict[str, Any]]:
    """For each transfer: the night-time float over `window` before it and over `window`
    after it has `settle`d, the helium it moved (m_SP change), as dicts."""
    out = []
    for kind, t0, t1 in intervals:
        dm = float(np.interp(t1, res["time"], res["m_SP"]) - np.interp(t0, res["time"], res["m_SP"]))
        out.append(dict(kind=kind, t0=t0, t1=t1, dm_SP=dm, before=night_float(res, t0 - window, t0),
                        after=night_float(res, t1 + settle, t1 + settle + window)))
    return out



# --- Nevada --------------------------------------------------------------------------------

STOP = 3 * 3600.0  # s: Flight 2 flew about three hours from sunrise
STEP = 5.0  # s, communication step

# (command, start [s], end [s]) after release at sunrise. The prototype's two Boxer pumps
# move only about 16 mg/s of helium, the 7 mm vent some 0.2 g/s at a few kPa of SP gauge:
# the pump runs longer than the vent to make a visible difference.
SCHEDULE: list[Interval] = [
    ("vent", 20 * 60.0, 25 * 60.0),
    ("pump", 50 * 60.0, 80 * 60.0),
]

# The environment outputs recorded beside the aerobot's (not aerobot inputs).
ENV_RECORD = ["local_solar_time", "sun_zenith", "E_solar_down"]


def commands(schedule: Sequence[Interval], t: float) -> tuple[float, float]:
    """vent_cmd, pump_cmd at time t: 1 inside a period of that kind, else 0."""
    vent = any(k == "vent" and t0 <= t < t1 for k, t0, t1 in schedule)
    pump = any(k == "pump" and t0 <= t < t1 for k, t0, t1 in schedule)
    return float(vent), float(pump)


def fly_schedule(ssp: PathArg, schedule: Sequence[Interval], stop: float = STOP, step: float = STEP) -> np.ndarray:
    """The aerobot and the environment of the SSP, coupled as its SSD says
    (`Flight.coupled`), with the schedule's commands; returns a structured array of
    every aerobot output (and the environment's ENV_RECORD) at every communication point."""
    f = Flight.coupled(ssp, release=False)  # from sunrise, not the system's noon
    try:
        rows, t, k = [], 0.0, 0
        while True:
            rows.append((t, *f.values().values(), *(f.get(n, "environment") for n in ENV_RECORD)))
            if t >= stop - 1e-9:
                break
            f.step(t, step, *commands(schedule, t))
            k += 1
            t = k * step
    finally:
        f.free()
    return np.array(rows, dtype=[("time", float)] + [(n, float) for n in f.outputs]
                    + [(f"environment.{n}", float) for n in ENV_RECORD])


def at(res: np.ndarray, name: str, t: float) -> float:
    """Value of an output at time t (linear interpolation between communication points)."""
    return float(np.interp(t, res["time"], res[name]))


def check(res: np.ndarray, none: np.ndarray, no_pump: np.ndarray,
          schedule: Sequence[Interval]) -> tuple[float, float, float, float]:
    """The physics checks; returns (dz_vent, dz_pump, dm_vent, dm_pump). Venting moves
    helium from the rigid SP into the ZP, where it displaces about rho_atm / rho_He times
    its mass of air: the aerobot must be higher than on the no-action flight once the vent
    has acted. Pumping does the reverse: against the same flight without the pump it must be
    lower."""
    (_, v0, v1) = next(s for s in schedule if s[0] == "vent")
    (_, p0, p1) = next(s for s in schedule if s[0] == "pump")
    t_check = v1 + 300.0
    dz_vent = at(res, "z", t_check) - at(none, "z", t_check)
    assert dz_vent > 20.0, (
        f"venting {v0:.0f}-{v1:.0f} s should raise the aerobot above the no-action flight, "
        f"but at t = {t_check:.0f} s it is {dz_vent:+.1f} m relative to it")
    t_check = p1 + 300.0
    dz_pump = at(res, "z", t_check) - at(no_pump, "z", t_check)
    assert dz_pump < -20.0, (
        f"pumping {p0:.0f}-{p1:.0f} s should lower the aerobot below the same flight without "
        f"the pump, but at t = {t_check:.0f} s it is {dz_pump:+.1f} m relative to it")
    dm_vent = at(res, "m_SP", v0) - at(res, "m_SP", v1)
    assert dm_vent > 0.0, f"venting should take helium from the SP, m_SP changed by {-dm_vent:+.4f} kg"
    dm_pump = at(res, "m_SP", p1) - at(res, "m_SP", p0)
    assert dm_pump > 0.0, f"pumping should add helium to the SP, m_SP changed by {dm_pump:+.4f} kg"
    m_he = res["m_SP"] + res["m_ZP"]
    assert np.ptp(m_he) < 1e-6 * m_he[0], (
        f"the transfers must conserve helium: m_SP + m_ZP spans {np.ptp(m_he):.3g} kg")
    return dz_vent, dz_pump, dm_vent, dm_pump
