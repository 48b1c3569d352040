"""Physics end to end, through the FMU's interface only (docs/requirements.md sections 3 and 7)."""

import numpy as np
import pytest

from conftest import Instance, assert_all_finite, flight, in_threads, on_a_new_thread, run, us1976

DT = 1.0
NO_RADIATION = {"E_solar_direct": 0.0, "E_solar_up": 0.0, "E_ir_up": 0.0, "E_ir_down": 0.0}
DARK_FILMS = {"alpha_ZP": 0.0, "eps_ZP": 0.0, "eps_SP": 0.0, "gas_ir_emissivity": 0.0}
# The tests that drive the sun, flux and wind inputs read them (environment = inputs); the
# default built-in environment computes them instead (tests/e2e/test_environment_flight.py).
INPUTS = {"environment": 2}


def test_us1976_helper_matches_reference():
    """The tests' own US 1976 against published values (shared/data/us1976-reference.csv and
    the standard's tables at 10 and 20 km)."""
    for z, t, p in [(0, 288.150, 101325.0), (1000, 281.651, 89876.3), (2000, 275.154, 79501.4),
                    (3000, 268.659, 70121.2), (10000, 223.252, 26499.9), (20000, 216.650, 5529.3)]:
        pp, tt = us1976(z)
        assert pp == pytest.approx(p, abs=0.1) and tt == pytest.approx(t, abs=1e-3)


def test_helium_is_conserved_by_pump_and_vent(nevada):
    def commands(t, inst):
        return {"pump_cmd": 1.0 if 600.0 <= t < 1800.0 else 0.0,
                "vent_cmd": 1.0 if 2400.0 <= t < 2460.0 else 0.0}

    r = flight(nevada, t_end=3000.0, dt=DT, inputs=commands,
               names=["m_ZP", "m_SP", "mdot_pump", "mdot_vent", "pump_power", "pump_energy", "z"])
    assert_all_finite(r)
    total = r["m_ZP"] + r["m_SP"]
    drift = np.max(np.abs(total - total[0])) / total[0]
    assert drift < 1e-9, f"total helium drifted by {drift:.2e} (relative)"
    t = r["time"]
    # the pump moved helium into the SP, the vent back out
    i_pump_end, i_vent0, i_vent_end = (np.searchsorted(t, x) for x in (1800.0, 2400.0, 2460.0))
    assert r["m_SP"][i_pump_end] - r["m_SP"][0] > 1e-3
    assert r["m_SP"][i_vent_end] < r["m_SP"][i_vent0] - 1e-3
    pumping = (t > 601.0) & (t < 1800.0)
    assert np.all(r["mdot_pump"][pumping] > 0) and np.all(r["pump_power"][pumping] > 0)
    assert np.all(r["mdot_pump"][t < 600.0] == 0)
    assert np.all(np.diff(r["pump_energy"]) >= 0) and r["pump_energy"][-1] > 0
    # the energy is the integral of the power (trapezoid over the 1 s samples)
    integral = np.sum(0.5 * (r["pump_power"][1:] + r["pump_power"][:-1]) * np.diff(t))
    assert r["pump_energy"][-1] == pytest.approx(integral, rel=1e-2)
    venting = (t > 2401.0) & (t < 2460.0)
    assert np.all(r["mdot_vent"][venting] > 0)


def test_venting_raises_and_pumping_lowers_the_float(nevada):
    """From the same state at 40 min: venting SP helium into the ZP gives more lift, pumping
    ZP helium into the SP (ballast) less, than doing nothing."""
    names = ["z", "m_SP"]
    t_branch, t_end = 2400.0, 7200.0
    with Instance(nevada).initialize() as inst:
        run(inst, t_branch, 2.0, names)
        state = inst.slave.getFMUstate()
        ends = {}
        for action, cmd in (("none", {}), ("vent", {"vent_cmd": 1.0}), ("pump", {"pump_cmd": 1.0})):
            inst.slave.setFMUstate(state)
            inst.time = t_branch
            stop = {"vent_cmd": 0.0, "pump_cmd": 0.0}

            def commands(t, _inst, cmd=cmd):
                if "vent_cmd" in cmd:
                    return cmd if t < t_branch + 120.0 else stop
                return cmd or stop

            r = run(inst, t_end - t_branch, 2.0, names, commands)
            last = r["time"] >= t_end - 600.0
            ends[action] = float(np.mean(r["z"][last]))
        inst.slave.freeFMUstate(state)
    assert ends["vent"] > ends["none"] + 20.0, ends
    assert ends["pump"] < ends["none"] - 20.0, ends


def branches(fmu, cases: dict, t_end, dt, names, params=None):
    """Fly each case's inputs from the same initialized state at t = 0 (inputs set after the
    initialization; one initialization for all cases)."""
    with Instance(fmu).initialize(params) as inst:
        state = inst.slave.getFMUstate()
        out = {}
        for key, inputs in cases.items():
            inst.slave.setFMUstate(state)
            inst.time = 0.0
            inst.set_many(inputs)
            out[key] = run(inst, t_end, dt, names)
        inst.slave.freeFMUstate(state)
        return out


def test_zp_is_warmer_in_the_sun(nevada):
    names = ["T_ZP", "T4", "T_atm", "z"]
    common = {"sun_zenith": 0.5, "E_solar_up": 0.0}
    r = branches(nevada, {"dark": {**common, "E_solar_direct": 0.0},
                          "sun": {**common, "E_solar_direct": 1000.0}}, 1800.0, 2.0, names, INPUTS)
    dark, sun = r["dark"], r["sun"]
    last = dark["time"] >= 1200.0
    for n in ("T_ZP", "T4"):
        excess_sun = np.mean(sun[n][last] - sun["T_atm"][last])
        excess_dark = np.mean(dark[n][last] - dark["T_atm"][last])
        assert excess_sun > excess_dark + 3.0, (n, excess_sun, excess_dark)
    # a warmer gas gives more lift: the sunlit flight climbs higher
    assert sun["z"][-1] > dark["z"][-1]


def test_no_direct_sun_below_the_horizon(nevada):
    names = ["T_ZP", "T1", "T2", "T3", "T4", "z"]
    night = {"sun_zenith": 2.0, "E_solar_up": 0.0}
    r = branches(nevada, {"a": {**night, "E_solar_direct": 0.0},
                          "b": {**night, "E_solar_direct": 1000.0}}, 600.0, 2.0, names, INPUTS)
    a, b = r["a"], r["b"]
    for n in names:
        assert np.array_equal(a[n], b[n]), f"{n}: direct sun acts with the sun below the horizon"


def no_boundary_layer(t_offset):
    """The built-in environment's air without its boundary layer (docs/environment.md,
    "Air"): the screen-level air held at the free atmosphere's temperature at the ground
    and no surface inversion leave the free atmosphere, US 1976 + T_offset, everywhere."""
    t_free = us1976(1300.0)[1] + t_offset
    return {"T_offset": t_offset, "T_air_max": t_free, "T_air_min": t_free, "inversion_depth": 0.0}


def test_builtin_earth_atmosphere_is_us1976_plus_offset(nevada):
    r = flight(nevada, params=no_boundary_layer(20.0), t_end=7200.0, dt=1.0,
               names=["z", "P_atm", "T_atm", "rho_atm"])
    p, t = np.array([us1976(z) for z in r["z"]]).T
    assert np.allclose(r["P_atm"], p, rtol=1e-5), np.max(np.abs(r["P_atm"] / p - 1))
    assert np.allclose(r["T_atm"], t + 20.0, atol=1e-6)
    assert np.allclose(r["rho_atm"], r["P_atm"] / (287.053 * r["T_atm"]), rtol=1e-4)
    # paper Table 1, Earth columns (km ASL: kg/m3) within the altitudes flown
    zs = np.argsort(r["z"])
    for z_km, rho in [(2.2, 0.92), (3.3, 0.82), (4.5, 0.72)]:
        if r["z"][zs][0] <= z_km * 1e3 <= r["z"][zs][-1]:
            assert np.interp(z_km * 1e3, r["z"][zs], r["rho_atm"][zs]) == pytest.approx(rho, abs=0.006)


def test_external_atmosphere_gives_the_builtin_flight(nevada):
    """external_atmosphere = true with P_atm_in, T_atm_in and the lapse rate from the US 1976
    at the aerobot's altitude, supplied at every step, flies as the built-in US 1976.

    T_offset = 0 in both: the built-in "standard pressure, temperature + 20 K" atmosphere of
    Table 1 is not hydrostatic (its pressure falls 7 % faster with height than its own density
    says), so an external atmosphere carried hydrostatically across each step cannot follow it
    to round-off; the plain standard atmosphere can."""
    names = ["z", "v_z", "T_ZP", "T_SP", "P_SP", "P_atm", "T_atm"]
    t_end = 3600.0
    builtin = flight(nevada, params=no_boundary_layer(0.0), t_end=t_end, dt=DT, names=names)
    lapse = [v.name for v in nevada.md.modelVariables if v.causality == "input"
             and ("lapse" in v.name.lower() or "dtdz" in v.name.lower())]
    assert lapse, "no lapse-rate input (docs/requirements.md section 3: external atmosphere)"

    def atmosphere(z, cooler=0.0):
        p, t = us1976(z)
        h = 6356766.0 * z / (6356766.0 + z)
        dtdz = -0.0065 * (6356766.0 / (6356766.0 + z)) ** 2 if h < 11000.0 else 0.0
        return {"P_atm_in": p, "T_atm_in": t - cooler, lapse[0]: dtdz}

    z0 = nevada.start("z0")
    ext_params = {"external_atmosphere": True, **no_boundary_layer(0.0)}
    ext = flight(nevada, params=ext_params, t_end=t_end, dt=DT, names=names,
                 start_inputs=atmosphere(z0), inputs=lambda t, inst: atmosphere(inst.get("z")))
    assert_all_finite(ext)
    assert ext["P_atm"][0] == builtin["P_atm"][0] and ext["T_atm"][0] == builtin["T_atm"][0]
    # the comparison spans most of a kilometre of climb (968 m in the hour)
    assert builtin["z"][-1] - z0 > 800.0
    dz = np.max(np.abs(ext["z"] - builtin["z"]))
    assert dz < 0.05, f"external vs built-in altitude differ by up to {dz:.3f} m"
    dt_zp = np.max(np.abs(ext["T_ZP"] - builtin["T_ZP"]))
    assert dt_zp < 0.01, f"T_ZP differs by up to {dt_zp:.4f} K"
    # the external mode really reads the inputs: a colder atmosphere changes the flight
    cold = flight(nevada, params=ext_params, t_end=600.0, dt=DT, names=names,
                  start_inputs=atmosphere(z0, 15.0),
                  inputs=lambda t, inst: atmosphere(inst.get("z"), 15.0))
    t_cold = np.array([us1976(z)[1] - 15.0 for z in cold["z"]])
    assert np.max(np.abs(cold["T_atm"] - t_cold)) < 0.01
    assert np.max(np.abs(cold["z"] - ext["z"][:601])) > 5.0


def test_venus_atmosphere_matches_table_1(venus):
    r = flight(venus, t_end=6 * 3600.0, dt=10.0, names=["z", "rho_atm", "T_atm"])
    zs = np.argsort(r["z"])
    z, rho, t = r["z"][zs], r["rho_atm"][zs], r["T_atm"][zs]
    table = [(52, 1.28, 60.2), (53, 1.15, 49.9), (54, 1.03, 39.7), (55, 0.92, 29.2),
             (56, 0.82, 18.7), (57, 0.72, 9.4), (58, 0.63, 2.1), (59, 0.54, -4.4),
             (60, 0.47, -10.4), (62, 0.34, -18.7)]
    checked = 0
    for z_km, rho_t, t_c in table:
        if z[0] <= z_km * 1e3 <= z[-1]:
            assert np.interp(z_km * 1e3, z, rho) == pytest.approx(rho_t, abs=0.006), z_km
            assert np.interp(z_km * 1e3, z, t) == pytest.approx(t_c + 273.15, abs=0.6), z_km
            checked += 1
    assert checked >= 1, f"the Venus flight stayed within [{z[0]:.0f}, {z[-1]:.0f}] m"


def test_results_do_not_depend_on_the_communication_step(nevada):
    names = ["z", "v_z", "T_ZP", "T4", "P_SP", "m_ZP"]
    fine = flight(nevada, t_end=7200.0, dt=1.0, names=names)
    coarse = flight(nevada, t_end=7200.0, dt=10.0, names=names)
    f = {n: v[::10] for n, v in fine.items()}
    assert np.array_equal(f["time"], coarse["time"])
    # (the internal integrator keeps its steps across communication points: with unchanged
    # inputs the two agree far inside the integrator's tolerance, rtol = 1e-6)
    tol = {"z": (0.05, 0.0), "v_z": (1e-3, 0.0), "T_ZP": (1e-3, 0.0), "T4": (1e-3, 0.0),
           "P_SP": (0.0, 1e-6), "m_ZP": (0.0, 1e-9)}
    for n, (atol, rtol) in tol.items():
        err = np.abs(f[n] - coarse[n])
        assert np.all(err <= atol + rtol * np.abs(f[n])), f"{n}: 1 s vs 10 s differ by up to {err.max():.3g}"


def test_heat_transfer_off_zp_gas_follows_the_adiabat(nevada):
    """No radiation, no convection: the ZP gas expands adiabatically, T ~ P^((k-1)/k), k = 5/3."""
    names = ["T_ZP", "P_atm", "P_SP", "dP_SP", "z"]
    r = flight(nevada, params={**DARK_FILMS, **INPUTS, "convection_scale": 0.0}, start_inputs=NO_RADIATION,
               t_end=900.0, dt=DT, names=names)
    assert_all_finite(r)
    p_zp = r["P_SP"] - r["dP_SP"]  # the ZP gas pressure
    expected = r["T_ZP"][0] * (p_zp / p_zp[0]) ** 0.4
    assert r["z"][-1] > r["z"][0] + 100.0, "did not climb"
    assert np.allclose(r["T_ZP"], expected, rtol=1e-6), np.max(np.abs(r["T_ZP"] / expected - 1))


def test_strong_convection_no_radiation_nodes_follow_the_air(nevada):
    names = ["T1", "T2", "T3", "T4", "T_ZP", "T_SP", "T_atm", "z"]
    params = {**DARK_FILMS, **INPUTS, "convection_scale": 100.0}
    r = flight(nevada, params=params, start_inputs=NO_RADIATION, t_end=1800.0, dt=2.0, names=names)
    assert_all_finite(r)
    late = r["time"] >= 600.0
    for n in names[:6]:
        dev = np.max(np.abs(r[n][late] - r["T_atm"][late]))
        assert dev < 0.1, f"{n} is up to {dev:.3f} K from the air temperature"


def test_many_instances_in_threads_equal_sequential_runs(nevada):
    """Instances initialized and flown at the same time in threads (as container FMUs and
    parallel masters do) give the sequential runs' numbers."""
    names = ["z", "T_ZP", "m_SP", "P_SP"]
    lifts = [0.42, 0.6, 0.8]
    seq = [flight(nevada, {"free_lift0": fl}, t_end=1800.0, dt=DT, names=names) for fl in lifts]

    def fly(inst, fl):
        inst.initialize({"free_lift0": fl})
        return run(inst, 1800.0, DT, names)

    par = in_threads(nevada, fly, lifts)
    for fl, a, b in zip(lifts, seq, par):
        for n in names:
            assert np.array_equal(a[n], b[n]), f"free_lift0={fl}: {n} differs in a thread"


def test_instance_moved_between_threads_mid_run(nevada):
    names = ["z", "T_ZP", "v_z"]
    ref = flight(nevada, t_end=1200.0, dt=DT, names=names)
    inst = Instance(nevada).initialize()
    chunks = []
    try:
        chunks.append({n: inst.get_reals(names)[k:k + 1] for k, n in enumerate(names)})
        for k in range(12):  # each 100 s chunk on a new thread
            out = on_a_new_thread(lambda: run(inst, 100.0, DT, names))
            chunks.append({n: out[n][1:] for n in names})
    finally:
        inst.free()
    for n in names:
        assert np.array_equal(np.concatenate([c[n] for c in chunks]), ref[n]), n


def test_negative_free_lift_rests_on_the_ground(nevada):
    names = ["z", "v_z", "free_lift"]
    with Instance(nevada).initialize({"free_lift0": -0.5}) as inst:
        r = run(inst, 600.0, 2.0, names)
        on_ground = inst.get("on_ground")
    assert_all_finite(r)
    z_ground = nevada.start("z_ground")
    assert np.all(r["z"] >= z_ground - 1e-6), f"sank to {r['z'].min():.3f} m"
    assert np.all(np.abs(r["z"] - z_ground) < 0.5)
    assert on_ground is True


def test_full_zp_caps_the_volume(nevada):
    """A large free lift climbs until the ZP is full; then the volume stops growing (the ZP
    holds superpressure) and the aerobot floats, with no NaN."""
    names = ["z", "v_z", "V_total", "V_ZP"]
    with Instance(nevada).initialize({"free_lift0": 3.0}) as inst:
        r = run(inst, 7200.0, 10.0, names)
        zp_full = inst.get("zp_full")
    assert_all_finite(r)
    v = r["V_total"]
    v_max = v.max()
    capped = v >= v_max * (1 - 1e-6)
    assert capped.sum() > 10, "the volume never reached a cap"
    assert np.max(r["z"]) < 12_000.0
    last = r["time"] >= 6600.0
    assert abs(np.mean(r["v_z"][last])) < 0.3
    assert zp_full is True


def test_wind_carries_the_aerobot(nevada):
    """Horizontal drag (Eqs. 9-10) makes the aerobot drift with the wind; latitude and longitude
    follow the velocity on a sphere of the Earth's radius; an updraft lifts it."""
    names = ["z", "v_z", "lat", "lon", "v_east", "v_north"]
    calm, windy = (flight(nevada, INPUTS, t_end=1800.0, dt=DT, names=names, start_inputs=w)
                   for w in ({}, {"wind_east": 5.0, "wind_north": -3.0, "wind_up": 0.5}))
    assert calm["lat"][0] == pytest.approx(nevada.start("lat0"))
    assert calm["lon"][0] == pytest.approx(nevada.start("lon0"))
    assert np.max(np.abs(calm["v_east"])) < 1e-9 and np.max(np.abs(calm["v_north"])) < 1e-9
    late = windy["time"] >= 600.0
    assert np.allclose(windy["v_east"][late], 5.0, atol=0.05)
    assert np.allclose(windy["v_north"][late], -3.0, atol=0.05)
    # position from the velocity: d(lat)/dt = v_north / (R + z), d(lon)/dt = v_east / ((R + z) cos lat)
    r_earth = 6.371e6
    t = windy["time"]
    dlat = np.degrees(np.sum(0.5 * np.diff(t) * (windy["v_north"][1:] + windy["v_north"][:-1])
                             / (r_earth + windy["z"][1:])))
    coslat = np.cos(np.radians(windy["lat"][1:]))
    dlon = np.degrees(np.sum(0.5 * np.diff(t) * (windy["v_east"][1:] + windy["v_east"][:-1])
                             / ((r_earth + windy["z"][1:]) * coslat)))
    assert windy["lat"][-1] - windy["lat"][0] == pytest.approx(dlat, rel=5e-3)
    assert windy["lon"][-1] - windy["lon"][0] == pytest.approx(dlon, rel=5e-3)
    # The updraft lifts it sooner (checked at 5 min: +73 m measured). By 10 min both near the
    # float altitude, which a wind does not change (it is a buoyancy balance); with the
    # default equilibrium launch and max(forced, natural) convection the gap there is 13 m.
    assert windy["z"][300] > calm["z"][300] + 30.0, "the updraft did not lift it"


def test_venus_pump_and_vent_move_the_float_within_52_to_62_km(venus):
    """docs/requirements.md section 2: the Venus design's pumping and venting move its equilibrium
    altitude across about 52 to 62 km. From the deployment state: half an hour of venting
    raises the float, half an hour of pumping lowers it, and neither leaves the range (with
    1 km of slack for "about") or stops the integration."""
    names = ["z", "dP_SP"]
    inst = Instance(venus).initialize()
    ends, ranges = {}, {}
    try:
        state = inst.slave.getFMUstate()
        for action, cmd in (("none", {}), ("vent", {"vent_cmd": 1.0}), ("pump", {"pump_cmd": 1.0})):
            inst.slave.setFMUstate(state)
            inst.time = 0.0

            def commands(t, _inst, cmd=cmd):
                return cmd if t < 1800.0 else {"vent_cmd": 0.0, "pump_cmd": 0.0}

            r = run(inst, 4 * 3600.0, 30.0, names, commands)
            ends[action] = float(np.mean(r["z"][r["time"] >= 3.5 * 3600.0]))
            ranges[action] = (float(r["z"].min()), float(r["z"].max()))
        inst.slave.freeFMUstate(state)
    finally:
        inst.free()
    assert ends["vent"] > ends["none"] + 1000.0, ends
    assert ends["pump"] < ends["none"] - 1000.0, ends
    for action, (lo, hi) in ranges.items():
        assert 51_000.0 < lo and hi < 63_000.0, f"{action}: z in [{lo:.0f}, {hi:.0f}] m"


def air_transport_us1976(t):
    """Viscosity [Pa s] and conductivity [W/(m K)] of air, US Standard Atmosphere 1976
    Eqs. 51 and 53, and its c_p = 7/2 R* / M0 [J/(kg K)]."""
    mu = 1.458e-6 * t**1.5 / (t + 110.4)
    k = 2.64638e-3 * t**1.5 / (t + 245.4 * 10.0 ** (-12.0 / t))
    return mu, k, 3.5 * 8314.32 / 28.9644


def churchill_sphere(ra, pr):
    """Free convection from an isothermal sphere over the whole range of Ra (S. W. Churchill,
    Heat Exchanger Design Handbook 1983, section 2.5.7; docs/model.md)."""
    psi = 1.0 + (0.469 / pr) ** (9.0 / 16.0)
    return 2.0 + 0.589 * ra**0.25 / psi ** (4.0 / 9.0) * (1.0 + 7.44e-8 * ra / psi ** (16.0 / 9.0)) ** (1.0 / 12.0)


def test_calm_air_outside_film_is_full_range_natural_convection(nevada):
    """On the pad in still air under a high sun, no air moves past the envelope: h_ext is
    the natural convection of the warm top film, at least 90 % of Churchill's full-range
    value for the Ra_ext the FMU reports (its outer length recovered from Ra_ext itself),
    and well above the paper's laminar 2 + 0.6 Ra^(1/4) at this balloon-scale Ra."""
    names = ["h_ext", "Ra_ext", "Re_ext", "T4", "T_atm", "rho_atm", "z"]
    calm = {"wind_east": 0.0, "wind_north": 0.0, "wind_up": 0.0,
            "E_solar_direct": 1000.0, "sun_zenith": 0.3}
    with Instance(nevada).initialize({"free_lift0": -0.5, "environment": 2}, calm) as inst:
        r = run(inst, 1200.0, 20.0, names)
        on_ground = inst.get("on_ground")
    assert_all_finite(r)
    assert on_ground is True
    h, ra, re = r["h_ext"][-1], r["Ra_ext"][-1], r["Re_ext"][-1]
    t_atm, dt, rho = r["T_atm"][-1], abs(r["T4"][-1] - r["T_atm"][-1]), r["rho_atm"][-1]
    assert re == 0.0
    assert ra > 1e9, f"Ra_ext {ra:.3e} is not balloon scale"
    mu, k, cp = air_transport_us1976(t_atm)
    pr = mu * cp / k
    g = 9.80665 * (6356766.0 / (6356766.0 + r["z"][-1])) ** 2
    length = (ra * t_atm * mu * k / (g * dt * rho**2 * cp)) ** (1.0 / 3.0)
    assert 3.0 < length < 15.0, length
    churchill = churchill_sphere(ra, pr) * k / length
    laminar = (2.0 + 0.6 * ra**0.25) * k / length
    assert h >= 0.9 * churchill, (h, churchill, ra)
    assert h < 1.05 * churchill, (h, churchill, ra)
    assert h > 1.1 * laminar, (h, laminar, ra)


@pytest.mark.parametrize("which,tension", [("nevada", 1725.0), ("venus", 3450.0)])
def test_the_zp_rating_is_the_cone_hoop_limit(request, which, tension):
    """dP_ZP_max is where the cone's hoop resultant p R_ZP_top, where it meets the upper
    sphere, reaches the film's rated tension (25 um Kapton at yield, doubled on Venus):
    T / R_ZP_top, half the sphere's 2 T / R (docs/model.md, "ZP superpressure")."""
    fmu = request.getfixturevalue(which)
    rating = fmu.start("dP_ZP_max")
    assert rating == pytest.approx(tension / fmu.start("R_ZP_top"), rel=1e-12)
    assert rating <= (700.0 if which == "nevada" else 560.0)
