"""The aerobot FMU in its built-in environment (docs/environment.md) and its launch state in
thermal equilibrium (docs/model.md, section 6), through the packaged FMUs only."""

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import Instance, assert_all_finite, run

NODES = ["T1", "T2", "T3", "T4", "T_ZP", "T_SP"]
LAUNCH = 1300.0


def test_the_instance_logs_its_environment_source(nevada):
    for env, words in [(1, "built-in Earth environment"), (2, "environment from the FMU inputs")]:
        with Instance(nevada) as inst:
            inst.initialize({"environment": env})
            assert any(words in m for m in inst.messages()), inst.messages()
    # With the inputs as the source it says what it flies in until they are set.
    with Instance(nevada) as inst:
        inst.initialize({"environment": 2, "E_ir_down": 355.0})
        line = next(m for m in inst.messages() if "environment from the FMU inputs" in m)
        assert "until they are set" in line and "E_ir_down = 355 W/m2" in line, line


def test_start_utc_is_a_string_parameter_and_a_bad_one_is_named(nevada):
    with Instance(nevada) as inst:
        inst.initialize()
        assert inst.get("start_utc") == "2022-07-16T12:45:00Z"
    with Instance(nevada) as inst:
        inst.set("start_utc", "yesterday")
        with pytest.raises(AssertionError):
            inst.initialize()
        assert any("start_utc" in m and "yesterday" in m for m in inst.messages())


@pytest.mark.parametrize("start_utc", ["2022-07-16T12:45:00Z", "2022-07-16T08:00:00Z",
                                       "2022-07-16T19:45:00Z"], ids=["sunrise", "night", "noon"])
def test_launch_state_is_in_thermal_equilibrium(nevada, start_utc):
    """At rest (no free lift, on the pad) the equilibrium launch state hardly moves in the
    first second: its rates are zero at t = 0, and what moves it is the environment itself
    (at sunrise the beam grows by about 0.1 W/m2 per second); the air start moves at once."""
    drift = {}
    for mode in (1, 2):
        with Instance(nevada) as inst:
            inst.initialize({"thermal_init": mode, "free_lift0": -0.05, "start_utc": start_utc})
            r = run(inst, 1.0, 1.0, NODES + ["T_atm", "free_lift"])
            assert r["free_lift"][0] == pytest.approx(-0.05, abs=1e-6)
            drift[mode] = max(abs(r[n][1] - r[n][0]) for n in NODES)
    assert drift[1] < 1e-4 and drift[1] < 0.01 * drift[2], f"equilibrium start moved {drift[1]:.2e} K in 1 s"
    assert drift[2] > 1e-3, f"air start moved only {drift[2]:.2e} K in 1 s"


@pytest.mark.parametrize("mode", [1, 2], ids=["equilibrium", "air"])
def test_free_lift_at_time_zero_is_free_lift0_in_both_modes(nevada, mode):
    with Instance(nevada) as inst:
        inst.initialize({"thermal_init": mode})
        assert inst.get("free_lift") == pytest.approx(0.42, abs=1e-9)
        at_air = [abs(inst.get(n) - inst.get("T_atm")) < 1e-9 for n in NODES]
        assert all(at_air) == (mode == 2)


def test_default_nevada_flight_leaves_the_ground_within_the_first_minute(nevada):
    with Instance(nevada) as inst:
        inst.initialize()
        r = run(inst, 60.0, 1.0, ["z", "v_z"])
        assert r["z"][-1] > LAUNCH + 2.0 and np.all(r["v_z"][1:] > 0.0), r["z"][-1]
        assert not inst.get("on_ground")


def test_default_nevada_fmu_left_alone_six_hours_climbs_to_its_ceiling(nevada):
    """`simulate_fmu` with only `stop_time`: left alone from sunrise, the morning's rise of
    the equilibrium superheat takes the aerobot through the day to its ZP-full ceiling
    (about 3.8 km by about 5.9 h) with the SP taut and past its 14 kPa rating; it does not
    float near the flights' 2.4 km (docs/environment.md, "Flights in this environment",
    says which physics sets the altitude)."""
    res = simulate_fmu(nevada.unzipdir, stop_time=6 * 3600.0, output=["z", "dP_SP", "zp_full"])
    t, z, dp, full = res["time"], res["z"], res["dP_SP"], res["zp_full"].astype(bool)
    assert_all_finite({"z": z, "dP_SP": dp})
    hourly = z[np.searchsorted(t, np.arange(0.0, 6.5 * 3600.0, 3600.0)).clip(max=len(z) - 1)]
    assert np.all(np.diff(hourly) > 0.0), f"not climbing hour by hour: {np.round(hourly)}"
    assert full.any(), f"the ZP is not full by 6 h: z up to {z.max():.0f} m"
    t_full = t[full][0]
    print(f"ZP full at {t_full / 3600:.2f} h, {z[full][0]:.0f} m; ceiling {z.max():.0f} m; SP up to {dp.max() / 1e3:.1f} kPa")
    assert 3500.0 < z.max() < 4200.0 and 4.5 * 3600.0 < t_full
    assert dp.min() > 0.0 and dp.max() > nevada.start("dP_SP_max")


@pytest.mark.parametrize("step", [1.0, 60.0, 1800.0])
def test_nodes_at_the_air_temperature_wait_on_the_pad_without_failing(nevada, step):
    """`thermal_init = air` in the built-in environment: the gas cools below the dawn air,
    the aerobot settles back on the pad, its SP goes slack (measured: from about 210 s, the
    dawn ground skin 2 K below the air cooling the gas further) and taut again as the
    morning warms the gas (about 2160 s), and it waits there. The
    slack-to-taut switch failed the step at 1238 s with more than 200 switches while the
    event functions were evaluated with the air of the step's end (docs/environment.md)."""
    res = simulate_fmu(nevada.unzipdir, stop_time=3600.0, output_interval=step,
                       start_values={"thermal_init": 2}, output=["z", "dP_SP", "sp_slack", "on_ground"])
    assert res["time"][-1] == pytest.approx(3600.0)
    assert res["on_ground"][-1] and not res["sp_slack"][-1] and res["dP_SP"][-1] > 0.0
    assert np.abs(res["z"][-1] - LAUNCH) < 1e-9
    if step < 600.0:
        slack = res["time"][res["sp_slack"].astype(bool)]
        assert slack.size and 100.0 < slack.min() < slack.max() < 3000.0, slack


def test_venus_ten_days_in_the_built_in_environment(venus):
    """From local sunset at 5 deg, 60 s steps: stays in 52-62 km, each full local day's
    highest altitude within 2 h of local noon, the longitude moving at the zonal wind's
    rate (westward, the wind read from the 55 km profile through the FMU's own drift)."""
    with Instance(venus) as inst:
        inst.initialize()
        r = run(inst, 10 * 86400.0, 60.0, ["z", "lon", "lat", "v_east", "local_solar_time"])
    assert_all_finite(r)
    z, lst = r["z"], r["local_solar_time"]
    assert z.min() > 52_000.0 and z.max() < 62_000.0, f"z in [{z.min():.0f}, {z.max():.0f}] m"
    # local days: from one local midnight (the local solar time wrapping) to the next
    wraps = np.flatnonzero(np.diff(lst) < -12.0) + 1
    assert len(wraps) >= 2, "no full local day in 10 Earth days"
    for a, b in zip(wraps[:-1], wraps[1:]):
        k = a + int(np.argmax(z[a:b]))
        assert abs(lst[k] - 12.0) < 2.0, f"local day peak {z[k] / 1e3:.2f} km at LST {lst[k]:.2f} h"
    # longitude moved at the aerobot's own eastward speed (the drag keeps it at the wind's)
    lon = np.unwrap(np.radians(r["lon"]))
    moved = lon[-1] - lon[0]
    radius = 6_051_800.0 + np.mean(z)
    expected = np.sum(r["v_east"][:-1] * 60.0) / (radius * np.cos(np.radians(np.mean(r["lat"]))))
    print(f"z {z.min() / 1e3:.2f}-{z.max() / 1e3:.2f} km, lat {r['lat'][-1]:.2f} deg at the end, "
          f"longitude moved {np.degrees(moved):.1f} deg (v_east along the track "
          f"{np.degrees(expected):.1f} deg, mean {np.mean(r['v_east']):.1f} m/s)")
    for a, b in zip(wraps[:-1], wraps[1:]):
        k = a + int(np.argmax(z[a:b]))
        print(f"  local day from day {r['time'][a] / 86400.0:.2f} to {r['time'][b] / 86400.0:.2f}: "
              f"highest {z[k] / 1e3:.2f} km at LST {lst[k]:.2f} h")
    assert moved < 0.0 and moved == pytest.approx(expected, rel=0.02)
    assert -100.0 < np.mean(r["v_east"]) < -10.0, "zonal wind: westward, tens of m/s"


# The environment FMU's outputs and the aerobot inputs they feed (fmu-build's SSP list).
ENV_TO_AEROBOT = {"E_solar_direct": "E_solar_direct", "E_solar_down": "E_solar_down",
                  "E_solar_up": "E_solar_up", "E_ir_up": "E_ir_up", "E_ir_down": "E_ir_down",
                  "sun_zenith": "sun_zenith", "wind_east": "wind_east", "wind_north": "wind_north",
                  "wind_up": "wind_up", "P_atm": "P_atm_in", "T_atm": "T_atm_in",
                  "dTdz_atm": "dTdz_atm_in"}


def test_built_in_environment_and_environment_fmu_agree_within_the_one_step_delay(nevada, environment):
    """The default aerobot with its built-in environment, and the same aerobot with
    `environment = inputs` and `external_atmosphere` driven by environment.fmu from one
    master loop at 1 s steps, over the first two hours (launch and climb).

    The coupling's one-step delay: the master sets the environment FMU's position inputs
    to the aerobot's at t_k, steps it to t_k (it evaluates at its step's end), and the
    aerobot holds those outputs over [t_k, t_k + 1 s]; the built-in environment is
    evaluated at every instant of the step. Each input the coupled aerobot sees is the
    built-in one of at most one step earlier, so the coupled flight is the built-in one
    delayed by at most one step: at every time its altitude lies within one step's
    motion of the built-in altitude, |z_c(t) - z_b(t)| <= max|v_z| dt.

    T_offset = 0 in all three: the free atmosphere of paper Table 1 (standard pressure,
    temperature + T_offset) is not hydrostatic in its own density (its pressure falls 7 %
    faster than rho g at +20 K). The built-in environment gives the model that gradient for
    the gas's boundary work; the external atmosphere carries the pressure hydrostatically
    across each step, so with the +20 K default the coupled flight drifts by more than the
    delay (9 m at 2 h, docs/environment.md). The plain standard atmosphere isolates the
    coupling's delay."""
    dt, t_end = 1.0, 7200.0
    names = ["z", "v_z", "lat", "lon", "T_atm", "T_ZP"]
    builtin = Instance(nevada, name="builtin")
    coupled = Instance(nevada, name="coupled")
    env = Instance(environment, name="environment")
    outs = list(ENV_TO_AEROBOT)
    try:
        builtin.initialize({"T_offset": 0.0})
        env.initialize({"T_offset": 0.0}, {"z": nevada.start("z0"), "lat": nevada.start("lat0"),
                                           "lon": nevada.start("lon0")})
        e = dict(zip(outs, env.get_reals(outs)))
        coupled.initialize({"environment": 2, "external_atmosphere": True, "T_offset": 0.0},
                           {ENV_TO_AEROBOT[k]: v for k, v in e.items()})
        rows_b, rows_c = [builtin.get_reals(names)], [coupled.get_reals(names)]
        for k in range(int(t_end / dt)):
            builtin.step(dt)
            coupled.step(dt)
            zc, latc, lonc = coupled.get_reals(["z", "lat", "lon"])
            env.set_many({"z": zc, "lat": latc, "lon": lonc})
            env.step(dt)
            coupled.set_many({ENV_TO_AEROBOT[n]: v for n, v in zip(outs, env.get_reals(outs))})
            rows_b.append(builtin.get_reals(names))
            rows_c.append(coupled.get_reals(names))
    finally:
        for inst in (builtin, coupled, env):
            inst.free()
    b, c = np.array(rows_b), np.array(rows_c)
    z_b, z_c, vz_b = b[:, 0], c[:, 0], b[:, 1]
    bound = np.abs(vz_b).max() * dt
    dz = np.abs(z_c - z_b)
    dT = np.abs(c[:, 4] - b[:, 4])
    dT_step = np.abs(np.diff(b[:, 4])).max()
    print(f"max |z_c - z_b| = {dz.max():.3f} m (one step of motion: {bound:.3f} m); "
          f"max |T_atm_c - T_atm_b| = {dT.max():.4f} K (one step's change: {dT_step:.4f} K); "
          f"z(2 h) = {z_b[-1]:.1f} / {z_c[-1]:.1f} m")
    assert z_b.max() > LAUNCH + 200.0, "the flights climb"
    assert dz.max() <= bound, f"altitudes differ by {dz.max():.3f} m > {bound:.3f} m"
