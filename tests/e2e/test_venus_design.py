"""The Venus design point in the physical built-in environment (docs/venus-sizing.md),
and the documented defaults against the FMUs (docs/model.md section 8).

Every flight is `aerobot-venus.fmu` with its default built-in environment (diffuse solar
and infrared fluxes at the aerobot's own altitude and local solar time, super-rotating
wind), 60 s communication steps."""

from __future__ import annotations

import re

import numpy as np
import pytest

from conftest import ROOT, Instance, assert_all_finite, run

DAY = 86400.0
NAMES = ["z", "v_z", "dP_SP", "dP_ZP", "T_ZP", "T_SP", "T_atm", "m_SP", "m_ZP",
         "local_solar_time", "pump_energy"]


def sun_down(lst):
    return (lst >= 18.0) | (lst <= 6.0)


def fly(fmu, controller=None, days=1.0, params=None, dt=60.0):
    """A flight of `days` Earth days; `controller(t, inst, state)` returns the commands
    for the step that starts at t."""
    inst = Instance(fmu)
    state: dict = {}
    try:
        inst.initialize(params or {})
        r = run(inst, days * DAY, dt, NAMES,
                None if controller is None else (lambda t, i: controller(t, i, state)))
    finally:
        inst.free()
    assert_all_finite(r)
    r["state"] = state
    return r


def until(cmd, reached, t0=3600.0):
    """`cmd` at full rate from t0 until `reached(z)`, then nothing (the time and the pump
    energy at the stop are kept in the state)."""
    def c(t, inst, st):
        if t < t0 or st.get("t_stop") is not None:
            return {cmd: 0.0}
        if reached(inst.get("z")):
            st["t_stop"], st["energy"] = t, inst.get("pump_energy")
            return {cmd: 0.0}
        return {cmd: 1.0}
    return c


def pulses(cmd, reached, pulse=300.0, settle=1800.0, t0=3600.0):
    """`cmd` in pulses of `pulse` s, each after the aerobot has settled (|v_z| < 2 cm/s
    for `settle` s), until `reached(z)` after a settling: how an operator approaches the
    top of the range, where the float is most sensitive to the SP helium."""
    def c(t, inst, st):
        if t < t0 or st.get("t_stop") is not None:
            return {cmd: 0.0}
        st.setdefault("on_since", t)
        if st["on_since"] is not None:
            if t - st["on_since"] < pulse:
                return {cmd: 1.0}
            st["on_since"], st["calm"] = None, None
        if abs(inst.get("v_z")) < 0.02:
            st["calm"] = st["calm"] if st["calm"] is not None else t
        else:
            st["calm"] = None
        if st["calm"] is not None and t - st["calm"] >= settle:
            if reached(inst.get("z")):
                st["t_stop"] = t
            else:
                st["on_since"] = t
                return {cmd: 1.0}
        return {cmd: 0.0}
    return c


def test_the_preset_floats_inside_52_to_62_km_day_and_night(venus):
    """Left alone from local sunset (18 h): through the night and the first local day."""
    r = fly(venus, days=7.0)
    z, lst = r["z"], r["local_solar_time"]
    night, day = sun_down(lst), ~sun_down(lst)
    assert night.any() and day.any() and np.any(np.abs(lst - 12.0) < 0.1), "no local noon seen"
    for what, k in (("night", night), ("day", day)):
        lo, hi = z[k].min(), z[k].max()
        print(f"{what}: {lo / 1e3:.2f}-{hi / 1e3:.2f} km")
        assert 52_000.0 < lo and hi < 62_000.0, f"{what}: z in [{lo:.0f}, {hi:.0f}] m"
    assert r["dP_SP"].max() < venus.start("dP_SP_max") and r["dP_SP"].min() > 0.0


@pytest.mark.parametrize("lst0", [18.0, 8.0], ids=["night", "day"])
def test_pumping_reaches_52_to_53_km_within_a_day(venus, lst0):
    """Pump at full rate until 52.5 km, then hold: within a day the aerobot floats in
    52-53 km (by day as well: the pumping stops in the morning and noon follows)."""
    r = fly(venus, until("pump_cmd", lambda z: z <= 52_500.0), params={"local_solar_time0": lst0})
    st, t, z = r["state"], r["time"], r["z"]
    assert st.get("t_stop") is not None, f"still above 52.5 km after a day: {z[-1]:.0f} m"
    after = t >= st["t_stop"] + 2 * 3600.0
    pumping_h = (st["t_stop"] - 3600.0) / 3600.0
    print(f"LST0 {lst0}: pumped {pumping_h:.2f} h, {st['energy'] / 3600:.0f} Wh for "
          f"{(r['z'][0] - 52_500.0) / 1e3:.2f} km; then {z[after].min():.0f}-{z[after].max():.0f} m")
    assert 52_000.0 < z[after].min() and z[after].max() < 53_000.0
    assert r["dP_SP"].max() < venus.start("dP_SP_max")


def test_venting_reaches_61_to_62_km_within_a_night_day(venus):
    """Vent in settled pulses from the night float until 61 km: within a day the aerobot
    floats in 61-62 km, below the 62.3 km ceiling (by day the noon warming takes any float
    above about 57.5 km to the ceiling: docs/venus-sizing.md section 7)."""
    r = fly(venus, pulses("vent_cmd", lambda z: z >= 61_000.0))
    st, t, z = r["state"], r["time"], r["z"]
    assert st.get("t_stop") is not None, f"not at 61 km after a day: {z[-1]:.0f} m"
    assert sun_down(r["local_solar_time"]).all()
    after = t >= st["t_stop"]
    print(f"61 km reached after {(st['t_stop'] - 3600.0) / 3600:.2f} h; "
          f"then {z[after].min():.0f}-{z[after].max():.0f} m")
    assert 61_000.0 <= z[after].min() and z[after].max() < 62_000.0
    assert r["dP_SP"][after].min() > 0.0, "the SP went slack at the top"


def noon_peak(venus, vent_s):
    """From the night float after `vent_s` s of venting (pumping if negative) at 1 h,
    through the first local noon: (night float [m], max dP_SP [Pa], max z [m], max dP_ZP [Pa])."""
    cmd = "vent_cmd" if vent_s > 0 else "pump_cmd"
    r = fly(venus, lambda t, i, st: {cmd: 1.0 if 3600.0 <= t < 3600.0 + abs(vent_s) else 0.0},
            days=6.5)
    night = (r["time"] > DAY) & (r["time"] < 2 * DAY)
    assert np.any(np.abs(r["local_solar_time"] - 12.0) < 0.1), "no local noon in the flight"
    return (float(np.mean(r["z"][night])), float(r["dP_SP"].max()), float(r["z"][r["time"] > DAY].max()),
            float(r["dP_ZP"].max()))


def test_the_sp_gauge_stays_under_its_rating_at_the_worst_noon(venus):
    """The SP gauge peaks at local noon; it is highest for the night float whose noon
    excursion just reaches the ceiling (above it the ZP is full and the SP helium is less).
    Night floats from 52.5 km (pumped) across the range, refined around the worst."""
    rating = venus.start("dP_SP_max")
    peaks = {s: noon_peak(venus, s) for s in (-3600.0, 0.0, 1200.0, 2400.0, 3600.0)}
    for step in (600.0, 300.0, 120.0, 60.0):  # the vent resolution is the 60 s step
        worst = max(peaks, key=lambda s: peaks[s][1])
        for s in (worst - step, worst + step):
            peaks.setdefault(s, noon_peak(venus, s))
    for s in sorted(peaks):
        zn, dp, zmax, dpzp = peaks[s]
        print(f"vent {s:+.0f} s: night {zn / 1e3:.2f} km, noon up to {zmax / 1e3:.2f} km, "
              f"dP_SP max {dp / 1e3:.2f} kPa ({dp / rating:.0%} of the rating), dP_ZP max {dpzp:.0f} Pa")
    worst = max(peaks, key=lambda s: peaks[s][1])
    # The worst lies inside the scan: the neighbours on both sides are lower.
    assert min(peaks) < worst < max(peaks)
    assert peaks[worst][1] < rating, f"{peaks[worst][1]:.0f} Pa over the {rating:.0f} Pa rating"
    # The ZP, full at the ceiling by noon, stays under its rating from night floats up to
    # 57.7 km; above that the noon superheat takes it over (docs/venus-sizing.md section 7).
    zp_rating = venus.start("dP_ZP_max")
    for zn, _, _, dpzp in peaks.values():
        if zn < 57_700.0:
            assert dpzp < zp_rating, f"ZP at {dpzp:.0f} Pa from a {zn:.0f} m night float"


def doublet(venus, first, dm_target=0.3):
    """A displacement from the night float at 6 h with the aerobot's own helium: `first`
    (pump or vent) until `dm_target` kg have moved, then the other back to the same SP mass
    (1 s steps), then free. Returns the record at 60 s after the release."""
    second = "vent_cmd" if first == "pump_cmd" else "pump_cmd"
    sign = 1.0 if first == "pump_cmd" else -1.0
    with Instance(venus) as inst:
        inst.initialize()
        before = run(inst, 6 * 3600.0, 60.0, NAMES)
        m0, z0 = before["m_SP"][-1], before["z"][-1]
        leg = run(inst, 1200.0, 1.0, NAMES,
                  lambda t, i: {first: 1.0 if sign * (i.get("m_SP") - m0) < dm_target else 0.0})
        back = run(inst, 3600.0, 1.0, NAMES,
                   lambda t, i: {first: 0.0, second: 1.0 if sign * (i.get("m_SP") - m0) > 0.0 else 0.0})
        after = run(inst, 8 * 3600.0, 60.0, NAMES, lambda t, i: {first: 0.0, second: 0.0})
    return m0, z0, leg, back, after


@pytest.mark.parametrize("first", ["pump_cmd", "vent_cmd"], ids=["down", "up"])
def test_small_displacements_from_a_night_float_return(venus, first):
    """Static stability (docs/venus-sizing.md section 7): displaced a few hundred metres
    down (pump, then vent the same helium back) or up (vent, then pump back), the aerobot
    returns to its night float. On the way the ZP gas, following the ambient pressure,
    cools faster than the air as it rises and warms faster as it sinks, which also
    restores it."""
    m0, z0, leg, back, after = doublet(venus, first)
    z_all = np.concatenate([leg["z"], back["z"], after["z"]])
    excursion = z_all.min() - z0 if first == "pump_cmd" else z_all.max() - z0
    dm = after["m_SP"][-1] - m0
    tail = after["z"][after["time"] >= after["time"][-1] - 2 * 3600.0]
    print(f"{first}: float {z0:.1f} m, excursion {excursion:+.0f} m, after {after['z'][-1] - z0:+.1f} m, "
          f"SP helium {dm * 1e3:+.1f} g")
    assert abs(excursion) > 100.0, "not a displacement"
    assert abs(dm) < 5e-3, f"the SP helium did not return: {dm:.4f} kg"
    assert abs(after["z"][-1] - z0) < 20.0, f"did not return: {after['z'][-1] - z0:+.1f} m"
    assert np.ptp(tail) < 5.0, "still moving"
    # The ZP gas superheat from the float to the far end of the displacement
    moving = {n: np.concatenate([leg[n], back[n]]) for n in ("z", "T_ZP", "T_atm")}
    k = np.argmax(np.abs(moving["z"] - z0))
    d_super = (moving["T_ZP"][k] - moving["T_atm"][k]) - (moving["T_ZP"][0] - moving["T_atm"][0])
    dz = moving["z"][k] - z0
    print(f"  over {dz:+.0f} m the ZP gas superheat changed {d_super:+.2f} K")
    assert d_super * dz < 0.0, "the ZP gas did not cool faster than the air on the way up"


# --- the documented defaults (docs/model.md section 8) ------------------------------------

BLOCK = re.compile(r"<!-- generated: defaults .*?-->(.*?)<!-- end generated: defaults -->", re.S)


def documented_defaults():
    text = (ROOT / "docs" / "model.md").read_text()
    block = BLOCK.search(text)
    assert block, "docs/model.md: the generated defaults block is missing"
    rows = {}
    for line in block.group(1).splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            rows[cells[0].strip("`")] = cells[2:4]
    return rows


def as_documented(fmu, name):
    """The FMU's start value written as the docs write it (item names for enumerations)."""
    v = fmu.var(name)
    x = fmu.start(name)
    if v.type == "Enumeration":
        return next(it.name for it in v.declaredType.items if int(it.value) == x)
    return x


def parse_cell(cell, like):
    if isinstance(like, bool):
        return cell == "true"
    if isinstance(like, float):
        return float(cell)
    if isinstance(like, int):
        return int(cell)
    return cell.strip('"')


def test_the_documented_defaults_equal_the_fmus(nevada, venus):
    rows = documented_defaults()
    for fmu, col in ((nevada, 0), (venus, 1)):
        settable = {v.name for v in fmu.md.modelVariables if v.causality in ("parameter", "input")}
        assert settable == set(rows), f"{fmu.path.name}: undocumented {settable - set(rows)}, " \
                                      f"not in the FMU {set(rows) - settable}"
        for name, cells in rows.items():
            want = as_documented(fmu, name)
            assert parse_cell(cells[col], want) == want, f"{fmu.path.name}: {name} documented {cells[col]}, " \
                                                         f"the FMU says {want}"


def test_the_other_pages_defaults_equal_their_fmus(nevada, environment, environment_venus, controller):
    """docs/environment.md's parameter table (the Nevada default, and the Venus one where it
    says "(Venus x)") against environment.fmu and environment-venus.fmu, and the defaults
    quoted in the prose of docs/controller.md and docs/model.md against controller.fmu and
    aerobot.fmu."""
    text = (ROOT / "docs" / "environment.md").read_text()
    table = text[text.index("## Parameters"):text.index("## Outputs")]
    checked = 0
    for line in table.splitlines():
        if not line.startswith("| `"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        names = re.findall(r"`([^`]+)`", cells[0])
        m = re.match(r"`?([^`\s(]+)`?(?:\s*\(([^)]*)\))?", cells[2])
        nevada_cell, paren = m.group(1), m.group(2) or ""
        venus_cell = paren.split()[1] if paren.startswith("Venus") else None
        for name in names:
            for fmu, cell in ((environment, nevada_cell), (environment_venus, venus_cell)):
                if cell is None or name not in fmu.variables or fmu.var(name).causality != "parameter":
                    continue  # the crate's parameters that the FMU sets itself (`lon0`) or outputs
                want = as_documented(fmu, name)
                assert parse_cell(cell, want) == want, \
                    f"docs/environment.md: {name} documented {cell}, {fmu.path.name} says {want}"
                checked += 1
    assert checked >= 15, f"only {checked} environment defaults checked"
    # "`name` (default x", "`name`, default x", "`name * other` (default x"
    quoted = re.compile(r"`(\w+)(?: \* \w+)?`(?:\s*\(|,\s*)default\s+([-0-9.eE+]+)")
    for page, fmu, least in (("controller.md", controller, 2), ("model.md", nevada, 3)):
        found = quoted.findall((ROOT / "docs" / page).read_text())
        assert len(found) >= least, f"docs/{page}: only {found} found"
        for name, value in found:
            assert float(value) == fmu.start(name), f"docs/{page}: {name} default {value}, the FMU {fmu.start(name)}"
