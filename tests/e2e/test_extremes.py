"""Physical extremes through the FMU (docs/robustness.md, section 1): a pump held against the
SP saturates on its curve, the SP burst is a terminal event (fmi2Discard, fmi2Terminated,
finite outputs), the pump starves at an exhausted ZP, and the sun's rise and set are flagged,
each logged once per occurrence."""
import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

from conftest import Instance, fmi2Discard, fmi2OK, fmi2Warning, run, status_of

HOUR = 3600.0


def finite_outputs(inst):
    names = inst.fmu.outputs()
    bad = [n for n, v in zip(names, inst.get_reals(names)) if not math.isfinite(v)]
    assert not bad, f"non-finite outputs: {bad}"


def count(inst, needle, min_status=0):
    return sum(needle in m for m in inst.messages(min_status))


def test_a_held_pump_levels_the_sp_off_below_its_shut_off_head(nevada):
    """The stuck pump of docs/robustness.md, "The pump against the SP": pump_cmd = 1 held
    for 10 h on the Nevada FMU. The SP gauge levels off below dP_pump_shutoff (50 kPa) and
    the burst pressure, instead of 55 kPa and rising on paper Eq. 3 alone."""
    with Instance(nevada).initialize(inputs={"pump_cmd": 1.0}) as inst:
        r = run(inst, 10 * HOUR, 60.0, ["dP_SP", "mdot_pump"])
        head = inst.get("dP_pump_shutoff")
        burst = inst.get("sp_burst_factor") * inst.get("dP_SP_max")
        hourly = r["dP_SP"][::60]
        print("SP gauge each hour [kPa]:", np.round(hourly / 1e3, 1))
        assert hourly[-1] < head < burst
        assert hourly[-1] - hourly[-2] < 0.5 * (hourly[2] - hourly[1])
        assert not inst.get("sp_burst")
        finite_outputs(inst)


def test_a_held_pump_moves_eq3_flow_while_the_sp_is_under_its_rating(nevada):
    """Paper Eq. 3's displacement flow, V_dot_pump times the ZP gas density, is what the
    flights validated up to the SP's rating: the pump delivers it (within 2 %) while the SP
    gauge is under dP_SP_max, and less only above it (docs/model.md Section 3)."""
    with Instance(nevada).initialize(inputs={"pump_cmd": 1.0}) as inst:
        r = run(inst, 6 * HOUR, 60.0, ["dP_SP", "mdot_pump", "m_ZP", "V_ZP"])
        eq3 = inst.get("V_dot_pump") * r["m_ZP"] / r["V_ZP"]
        rated = r["dP_SP"] < inst.get("dP_SP_max")
        assert rated.sum() > 60 and (~rated).sum() > 60, "the flight crosses the rating"
        ratio = r["mdot_pump"] / eq3
        print(f"mdot_pump / Eq. 3 under the rating: {ratio[rated].min():.4f}-{ratio[rated].max():.4f}, "
              f"above it down to {ratio[~rated].min():.4f}")
        assert ratio[rated].min() >= 0.98
        assert ratio[~rated].min() < 0.98


@pytest.mark.parametrize("logging_on", [True, False])
def test_a_pump_held_past_the_sp_rating_steps_ok_flags_and_warns_once(nevada, logging_on):
    """pump_cmd = 1 held for 4 h at 60 s steps on the Nevada FMU: the SP gauge passes
    dP_SP_max (14 kPa) within 2 h. Every fmi2DoStep returns fmi2OK (a rating crossed is a
    state the model computes, not a fault: an importer that stops at any other status flies
    on); sp_overpressure rises with the crossing and stays up; one log message of status
    fmi2Warning names dP_SP and the rating, delivered also with loggingOn = false (it goes
    through logStatusWarning, on by default)."""
    with Instance(nevada, logging_on=logging_on).initialize(inputs={"pump_cmd": 1.0}) as inst:
        rating = inst.get("dP_SP_max")
        statuses, over, dp = [], [], []
        for k in range(4 * 60):
            t = 60.0 * k
            statuses.append(status_of(lambda: inst.slave.doStep(currentCommunicationPoint=t,
                                                                communicationStepSize=60.0)))
            over.append(inst.get("sp_overpressure"))
            dp.append(inst.get("dP_SP"))
        dp, over = np.array(dp), np.array(over)
        assert set(statuses) == {fmi2OK}, sorted(set(statuses))
        assert dp[0] < rating < dp[-1], (dp[0], dp[-1])
        assert np.array_equal(over, dp > rating)
        first = int(np.argmax(over))
        assert over[first:].all(), "one excursion: the flag stays up while the pump holds"
        said = [r for r in inst.log if "SP gauge pressure above dP_SP_max" in r.message]
        assert len(said) == 1, [str(r) for r in said]
        assert said[0].status == fmi2Warning and said[0].category == "logEvents", str(said[0])
        t_cross = 60.0 * (first + 1)
        assert f"t = {t_cross:g} s" in said[0].message and f"dP_SP_max = {rating:g} Pa" in said[0].message, \
            said[0].message
        print(said[0])


def test_the_sp_burst_is_a_terminal_discard_with_finite_outputs(nevada):
    """No head (paper Eq. 3) and a burst at 1.2 x dP_SP_max: the step that reaches it returns
    fmi2Discard, fmi2Terminated is true, fmi2LastSuccessfulTime is the burst time inside the
    step, the outputs there are finite with sp_burst raised, the log says so once."""
    inst = Instance(nevada).initialize(params={"dP_pump_shutoff": 1e12, "sp_burst_factor": 1.2},
                                       inputs={"pump_cmd": 1.0})
    try:
        burst = 1.2 * inst.get("dP_SP_max")
        status = None
        while inst.time < 48 * HOUR:
            t = inst.time
            status = status_of(lambda: inst.slave.doStep(currentCommunicationPoint=t,
                                                        communicationStepSize=600.0))
            if status == fmi2Discard:
                break
            assert status <= fmi2Warning
            inst.time = t + 600.0
        assert status == fmi2Discard, "no burst within 48 h"
        assert inst.slave.getBooleanStatus(fmi2Terminated)
        t_burst = inst.slave.getRealStatus(fmi2LastSuccessfulTime)
        assert t < t_burst < t + 600.0
        assert inst.get("sp_burst")
        assert abs(inst.get("dP_SP") - burst) < 1e-3 * burst
        finite_outputs(inst)
        assert count(inst, "the SP burst", fmi2Warning) == 1, inst.messages(fmi2Warning)
        inst.slave.terminate()
    finally:
        inst.slave.freeInstance()


def test_a_pump_held_for_days_starves_at_the_exhausted_zp(nevada):
    """No head and no burst: 200 h of pumping draw the ZP's helium down to what its
    collapsed film keeps; zp_exhausted is raised (and logged) once, the aerobot has landed,
    helium is conserved and every step succeeds."""
    with Instance(nevada).initialize(params={"dP_pump_shutoff": 1e12, "sp_burst_factor": 1e3},
                                     inputs={"pump_cmd": 1.0}) as inst:
        r = run(inst, 200 * HOUR, 600.0, ["m_ZP", "m_SP"])
        m = r["m_ZP"] + r["m_SP"]
        assert np.max(np.abs(m - m[0])) <= 1e-9 * m[0]
        assert inst.get("zp_exhausted") and inst.get("on_ground")
        assert r["m_ZP"][-1] < 0.02 * m[0] and np.all(r["m_ZP"] > 0)
        assert count(inst, "exhausted", fmi2Warning) == 1, inst.messages(fmi2Warning)
        finite_outputs(inst)


def test_sunset_and_sunrise_are_flagged_and_logged_once_each(nevada):
    """26 h of the Nevada flight with the built-in environment (Flight 2 launched at
    sunrise): sun_up goes false once and true once, each change logged once."""
    with Instance(nevada).initialize() as inst:
        up = [inst.get("sun_up")]
        t = 0.0
        while t < 26 * HOUR:
            inst.slave.doStep(currentCommunicationPoint=t, communicationStepSize=600.0)
            t += 600.0
            up.append(inst.get("sun_up"))
        changes = np.flatnonzero(np.diff(np.array(up, dtype=int)))
        assert up[0] and len(changes) == 2, changes
        assert count(inst, "sunset at the aerobot") == 1
        assert count(inst, "sunrise at the aerobot") == 1


def test_a_stalled_pump_is_flagged_and_warned_once(nevada):
    """A 12 kPa head above a 6 kPa rating: the pump stalls within hours; pump_stalled rises,
    one warning (the SP's burst stays at the 61 kPa it survived)."""
    with Instance(nevada).initialize(params={"dP_SP_max": 6_000.0, "sp_burst_factor": 61.0 / 6.0,
                                             "dP_pump_shutoff": 12_000.0},
                                     inputs={"pump_cmd": 1.0}) as inst:
        stalled = []
        t = 0.0
        while t < 12 * HOUR:
            try:
                inst.slave.doStep(currentCommunicationPoint=t, communicationStepSize=600.0)
            except FMICallException as e:
                raise AssertionError(f"doStep at {t}: {e}\n{inst.messages(fmi2Warning)}") from e
            t += 600.0
            stalled.append(inst.get("pump_stalled"))
        assert any(stalled)
        assert count(inst, "the pump stalled", fmi2Warning) == 1, inst.messages(fmi2Warning)


def test_a_venus_solar_day_at_60_s_steps(venus):
    """One Venus solar day (116.75 Earth days) of aerobot-venus.fmu with its built-in
    environment at 60 s steps, no command: every step succeeds, no NaN, helium conserved to
    1e-9 relative, the float inside the 52-62 km band (the same flight as the model test
    a_venus_solar_day_at_60_s_steps_stays_in_the_band_and_conserves_helium, through the FMU;
    about 30 s)."""
    with Instance(venus).initialize() as inst:
        vrs = [venus.vr(n) for n in ("z", "m_ZP", "m_SP")]
        get, step = inst.slave.getReal, inst.slave.doStep
        n = int(round(116.75 * 86400.0 / 60.0))
        rows = np.empty((n + 1, 3))
        rows[0] = get(vrs)
        for k in range(n):
            step(currentCommunicationPoint=60.0 * k, communicationStepSize=60.0)
            rows[k + 1] = get(vrs)
        assert np.all(np.isfinite(rows))
        m = rows[:, 1] + rows[:, 2]
        assert np.max(np.abs(m - m[0])) <= 1e-9 * m[0]
        z = rows[:, 0]
        print(f"z {z.min():.0f}..{z.max():.0f} m over {n} steps")
        assert 52_000.0 <= z.min() and z.max() <= 62_000.0
        inst.time = 60.0 * n
        finite_outputs(inst)


def test_a_venus_pump_held_below_the_design_band_widens_the_shape_table(venus):
    """pump_cmd = 1 held for 6 h from a neutral start at 52 km: the aerobot sinks below the
    design band, past the baked table's densest load (near 45 km). The step that leaves the
    table's range rebuilds it over a wider range and succeeds, logged once (info); every
    step succeeds and the aerobot settles below 50 km."""
    with Instance(venus).initialize(params={"z0": 52_000.0, "free_lift0": 0.0},
                                    inputs={"pump_cmd": 1.0}) as inst:
        r = run(inst, 6 * HOUR, 60.0, ["z", "mdot_pump", "m_SP"])
        starved = np.flatnonzero(r["mdot_pump"] <= 0.0)
        print(f"z after 6 h {r['z'][-1]:.0f} m (min {r['z'].min():.0f} m), {r['m_SP'][-1]:.1f} kg in the SP, "
              f"pump starved from {r['time'][starved[0]] / HOUR if starved.size else float('nan'):.1f} h, "
              f"zp_exhausted {inst.get('zp_exhausted')}")
        assert 40_000.0 < r["z"][-1] < 50_000.0, r["z"][-1]
        assert count(inst, "left the shape table's load range") == 1, inst.messages()
        finite_outputs(inst)
