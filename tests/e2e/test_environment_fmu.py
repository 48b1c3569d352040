"""The environment FMU (target/fmu/environment.fmu, environment-venus.fmu;
docs/environment-fmu.md): the environment's checks (docs/environment.md) through the FMU,
and bad input refused with a message naming the variable and the value (fmpy validate and
fmutool -check: test_conformance.py, for every FMU).
"""

import math

import numpy as np
import pytest

from conftest import ENVIRONMENT_FMU, ENVIRONMENT_VENUS_FMU, Instance, fmi2Error, fmi2OK, fmi2Warning, status_of

FMUS = [pytest.param(ENVIRONMENT_FMU, id="nevada"), pytest.param(ENVIRONMENT_VENUS_FMU, id="venus")]

# Black Rock desert, Flight 2 (docs/environment.md); start_utc = 2022-07-16T12:45:00Z.
LAT, LON = 40.87, -119.06
START_UTC_JD = 2459777.03125  # 2022-07-16 12:45 UTC as a Julian day
VENUS_SOLAR_DAY = 116.75 * 86400.0
SOLAR = ["E_solar_direct", "E_solar_up", "E_solar_down"]


def almanac_zenith(jd: float, lat: float, lon: float) -> float:
    """The sun's zenith angle [deg] by the Astronomical Almanac's low-precision formulas
    (section C, 'Sun': about 0.01 deg in 1950-2050), independent of the FMU's NOAA code."""
    n = jd - 2451545.0
    L = math.radians((280.460 + 0.9856474 * n) % 360.0)
    g = math.radians((357.528 + 0.9856003 * n) % 360.0)
    lam = L + math.radians(1.915) * math.sin(g) + math.radians(0.020) * math.sin(2 * g)
    eps = math.radians(23.439 - 4.0e-7 * n)
    ra = math.atan2(math.cos(eps) * math.sin(lam), math.cos(lam))
    dec = math.asin(math.sin(eps) * math.sin(lam))
    gmst = math.radians((280.46061837 + 360.98564736629 * n) % 360.0)
    ha = gmst + math.radians(lon) - ra
    phi = math.radians(lat)
    cz = math.sin(phi) * math.sin(dec) + math.cos(phi) * math.cos(dec) * math.cos(ha)
    return math.degrees(math.acos(cz))


def instance(fmu, start_time=0.0, params=None, inputs=None):
    return Instance(fmu, name="environment").initialize(params, inputs, start_time=start_time)


def sample(inst, dt, names, inputs=None):
    """One step of dt (inputs set before it), then the outputs at its end."""
    if inputs:
        inst.set_many(inputs)
    inst.step(dt)
    return dict(zip(names, inst.get_reals(names)))


def test_contract_and_outputs_match_the_aerobots_inputs(environment, environment_venus, nevada):
    md = environment.md
    assert md.coSimulation.modelIdentifier == "environment"
    for name, unit in {"z": "m", "lat": "deg", "lon": "deg"}.items():
        v = environment.var(name)
        assert (v.causality, v.unit) == ("input", unit), name
        # the aerobot's outputs of the same names, same unit
        assert nevada.var(name).causality == "output" and nevada.var(name).unit == unit
    assert environment.var("planet").type == "Enumeration"
    assert environment.var("start_utc").type == "String"
    assert environment.start("start_utc") == "2022-07-16T12:45:00Z"
    assert environment.start("planet") == 1 and environment_venus.start("planet") == 2
    assert environment_venus.start("local_solar_time0") == 18.0
    assert environment_venus.start("z") == 55000.0
    # every environment input of the aerobot (not the gas commands) has an output of the
    # same unit; the atmosphere's are P_atm_in -> P_atm etc.
    # the built-in environment's parameters: the same names and defaults on the aerobot
    for name in ["T_offset", "z_ground", "ground_albedo", "ground_emissivity", "T_ground_max",
                 "T_ground_min", "ground_peak_time", "T_air_max", "T_air_min", "inversion_depth",
                 "T_dew_ground", "vapour_scale_height", "wind_east_ref", "wind_north_ref",
                 "wind_up_ref", "wind_z_ref", "wind_shear_exponent", "wind_scale"]:
        a, e = nevada.var(name), environment.var(name)
        assert a.causality == e.causality == "parameter" and a.unit == e.unit, name
        assert nevada.start(name) == environment.start(name), name
    aerobot_inputs = [v for v in nevada.md.modelVariables
                      if v.causality == "input" and not v.name.endswith("_cmd")]
    assert aerobot_inputs
    for a in aerobot_inputs:
        name = a.name[:-3] if a.name.endswith("_in") else a.name
        e = environment.var(name)
        assert e.causality == "output" and e.unit == a.unit, (a.name, name)


def test_outputs_valid_after_initialization_at_time_0(environment):
    with instance(environment) as inst:
        o = dict(zip(environment.outputs(), inst.get_reals(environment.outputs())))
        assert all(math.isfinite(x) for x in o.values()), o
        # Time 0 is sunrise at Black Rock: the geometric sun within about a degree of the horizon.
        assert abs(math.degrees(o["sun_zenith"]) - 90.0) < 1.5, o
        assert 80_000 < o["P_atm"] < 90_000 and 280 < o["T_atm"] < 320, o
        assert o["E_ir_up"] > 0 and o["E_ir_down"] > 0


def test_earth_zenith_at_solar_noon_within_1_deg_of_the_almanac(environment):
    # From 19:00 to 21:00 UTC (t = 6.25 h to 8.25 h) every minute: solar noon is the
    # smallest zenith.
    t0 = 6.25 * 3600.0
    with instance(environment, start_time=t0, inputs={"z": 2400.0}) as inst:
        rows = [(t0, inst.get("sun_zenith"), inst.get("local_solar_time"))]
        for _ in range(120):
            o = sample(inst, 60.0, ["sun_zenith", "local_solar_time"])
            rows.append((inst.time, o["sun_zenith"], o["local_solar_time"]))
    t_noon, zen, lst = min(rows, key=lambda r: r[1])
    zen = math.degrees(zen)
    want = almanac_zenith(START_UTC_JD + t_noon / 86400.0, LAT, LON)
    # the almanac's own noon: its minimum over the same minutes
    almanac_min = min(almanac_zenith(START_UTC_JD + t / 86400.0, LAT, LON) for t, _, _ in rows)
    print(f"solar noon at t = {t_noon / 3600:.3f} h, zenith {zen:.3f} deg; almanac {want:.3f} "
          f"(its minimum {almanac_min:.3f}); local solar time {lst:.3f} h")
    assert abs(zen - want) < 1.0 and abs(zen - almanac_min) < 1.0
    assert abs(lst - 12.0) < 0.05
    assert 19.0 < zen < 20.5  # 40.87 N minus a declination of about 21.3 deg


def test_earth_no_shortwave_at_night(environment):
    inst = instance(environment, inputs={"z": 2400.0})
    names = ["sun_zenith", *SOLAR]
    nights = days = 0
    try:
        for _ in range(144):  # a day, every 10 min
            o = sample(inst, 600.0, names)
            if o["sun_zenith"] > math.pi / 2:
                nights += 1
                assert all(o[k] == 0.0 for k in SOLAR), (inst.time, o)
            else:
                days += 1
                assert o["E_solar_direct"] > 0.0
    finally:
        inst.free()
    assert nights > 40 and days > 70, (nights, days)


def test_earth_longwave_down_below_up_on_a_clear_day_and_falling_with_altitude(environment):
    t_noon = 7.3 * 3600.0
    with instance(environment, start_time=t_noon - 5.0) as inst:
        last = math.inf
        for z in [1300.0, 1800.0, 2400.0, 3000.0, 4000.0, 6000.0]:
            o = sample(inst, 1.0, ["E_ir_down", "E_ir_up"], {"z": z})
            assert o["E_ir_down"] < o["E_ir_up"], (z, o)
            assert o["E_ir_down"] < last, (z, o, last)
            last = o["E_ir_down"]


def test_venus_zenith_at_local_noon_equals_the_latitude(environment_venus):
    # 18 h at lon 0 at time 0; local noon is 18 h of local time later.
    t_noon = 18.0 / 24.0 * VENUS_SOLAR_DAY
    for lat in [5.0, 30.0, -20.0]:
        with instance(environment_venus, start_time=t_noon - 60.0, inputs={"lat": lat}) as inst:
            o = sample(inst, 60.0, ["sun_zenith", "local_solar_time", "E_solar_down"])
        assert abs(o["local_solar_time"] - 12.0) < 1e-6, o
        assert abs(math.degrees(o["sun_zenith"]) - abs(lat)) < 1e-6, (lat, o)
        assert o["E_solar_down"] > 0


def test_venus_night_local_time_and_wind(environment_venus):
    day = 86400.0
    names = ["local_solar_time", "sun_zenith", "wind_east", *SOLAR]
    with instance(environment_venus) as inst:
        first = dict(zip(names, inst.get_reals(names)))
        assert first["local_solar_time"] == 18.0
        rows = [first]
        # Local sunset (18 h) to sunrise (6 h) at a fixed longitude: 58.4 Earth days.
        for _ in range(58):
            rows.append(sample(inst, day, names))
    for k, o in enumerate(rows):
        assert o["sun_zenith"] >= math.pi / 2 - 1e-12, (k, o)
        assert all(o[s] == 0.0 for s in SOLAR), (k, o)
    # The local solar time advances 24/116.75 h per Earth day at a fixed longitude.
    lst = np.array([o["local_solar_time"] for o in rows])
    steps = np.diff(np.unwrap(lst, period=24.0))
    assert np.allclose(steps, 24.0 / 116.75, rtol=0, atol=1e-9), steps[:3]
    # The zonal wind at 55 km: westward, tens of m/s.
    for o in rows:
        assert -100.0 < o["wind_east"] < -10.0, o


def test_venus_zonal_wind_at_the_vega_float_is_the_balloons_mean(environment_venus):
    # VEGA-1 69.4 m/s at 7 deg N, VEGA-2 66.0 m/s at 7 deg S, at 53-54 km (Crisp et al.
    # 1990): the FMU's wind at 53.6 km and 7 deg is westward within 63-72 m/s.
    for lat in (7.0, -7.0):
        with instance(environment_venus, inputs={"z": 53_600.0, "lat": lat}) as inst:
            u = inst.get("wind_east")
        assert -72.0 <= u <= -63.0, (lat, u)
    # One circuit at that wind: 2 pi (R + z) cos(lat)/|u|, with R = 6051.8 km.
    days = 2 * math.pi * (6_051_800.0 + 53_600.0) * math.cos(math.radians(7.0)) / -u / 86400.0
    print(f"wind_east {u:.2f} m/s at 53.6 km, 7 deg: a circuit in {days:.2f} Earth days")
    assert 6.3 < days < 6.7, days


def venus_time_of(lst: float) -> float:
    """Time [s] at which lon 0 has the local solar time `lst` [h] (18 h at time 0)."""
    return ((lst - 18.0) % 24.0) / 24.0 * VENUS_SOLAR_DAY


def test_venus_diffuse_flux_per_mu0_grows_towards_an_overhead_sun(environment_venus):
    # At 55 km on the equator: noon (sun overhead) against the Pioneer Venus large probe's
    # 65.7 deg zenith, 65.7/15 h before noon. The escape function puts more diffuse flux
    # per unit mu0 S under a high sun (docs/environment.md, "Solar fluxes").
    per_mu0 = {}
    for lst in (12.0, 12.0 - 65.7 / 15.0):
        with instance(environment_venus, start_time=venus_time_of(lst),
                      inputs={"z": 55_000.0, "lat": 0.0, "lon": 0.0}) as inst:
            zen, down = inst.get("sun_zenith"), inst.get("E_solar_down")
        per_mu0[round(math.degrees(zen), 3)] = down / math.cos(zen)
    assert set(per_mu0) == {0.0, 65.7}, per_mu0
    ratio = per_mu0[0.0] / per_mu0[65.7]
    print(f"E_solar_down / cos(zenith) at 55 km: overhead / 65.7 deg = {ratio:.3f}")
    assert 1.25 <= ratio <= 1.8, ratio
    # At 65.7 deg it is still the reference 45 % of S (S = 1361/0.72333^2 W/m2).
    assert abs(per_mu0[65.7] / (1361.0 / 0.72333**2) - 0.45) < 1e-6, per_mu0


def test_earth_dawn_ground_skin_below_the_air(environment):
    # At sunrise (time 0) at the ground: the skin implied by E_ir_up = eps sigma T^4 +
    # (1 - eps) E_ir_down is colder than the air after a clear calm night.
    z_g = environment.start("z_ground")
    eps = environment.start("ground_emissivity")
    with instance(environment, inputs={"z": z_g, "lat": LAT, "lon": LON}) as inst:
        up, down, t_air = (inst.get(k) for k in ("E_ir_up", "E_ir_down", "T_atm"))
    t_skin = ((up - (1.0 - eps) * down) / (eps * 5.670374419e-8)) ** 0.25
    print(f"sunrise: ground skin {t_skin:.2f} K, air {t_air:.2f} K")
    assert t_skin < t_air, (t_skin, t_air)


@pytest.mark.parametrize("name,value,words", [
    ("z", float("nan"), ["z", "NaN"]),
    ("planet", 3, ["planet", "3"]),
    ("start_utc", "16/07/2022 12:45", ["start_utc", "16/07/2022 12:45"]),
    ("start_utc", "2022-13-16T12:45:00Z", ["start_utc", "2022-13-16T12:45:00Z"]),
])
def test_bad_input_is_refused_naming_it(environment, name, value, words):
    with Instance(environment, name="environment") as inst:
        inst.slave.setupExperiment(startTime=0.0)
        assert status_of(lambda: inst.set(name, value)) == fmi2Error
        msg = " ".join(inst.messages(fmi2Error))
        assert all(w in msg for w in words), msg
        # fmi2Error puts the instance in the error state; fmi2Reset brings it back
        inst.slave.reset()
        inst.slave.setupExperiment(startTime=0.0)
        inst.slave.enterInitializationMode()
        inst.slave.exitInitializationMode()
        assert inst.get("start_utc") == "2022-07-16T12:45:00Z" and inst.get("planet") == 1


def test_altitude_outside_the_atmosphere_is_an_error_naming_z(environment):
    with instance(environment) as inst:
        before = inst.get("P_atm")
        inst.set("z", 1.0e6)
        assert status_of(lambda: inst.step(1.0)) == fmi2Error
        msg = " ".join(inst.messages(fmi2Error))
        assert "z" in msg and "1000000" in msg.replace(".0", "").replace(",", ""), msg
        assert inst.get("P_atm") == before


def test_both_fmus_declare_z_where_their_atmosphere_ends_and_lat_to_the_poles(environment,
                                                                              environment_venus):
    """z's declared min and max are the planet's atmosphere's: US 1976 -5..86 km, VIRA
    (with its extrapolation) 0..100 km; lat -90..90 on both."""
    for fmu, lo, hi in [(environment, -5_000.0, 86_000.0), (environment_venus, 0.0, 100_000.0)]:
        z, lat = fmu.var("z"), fmu.var("lat")
        assert (float(z.min), float(z.max)) == (lo, hi), (z.min, z.max)
        assert (float(lat.min), float(lat.max)) == (-90.0, 90.0)
        assert float(z.min) <= fmu.start("z") <= float(z.max)


@pytest.mark.parametrize("which", ["nevada", "venus"])
def test_every_declared_altitude_is_accepted_up_to_the_ends(environment, environment_venus, which):
    """Both FMUs evaluate z at its declared min and max and just inside (the pressure
    gradient one-sided at the table's end): fmi2OK, finite outputs, P_atm falling with z.
    Venus's z = 0 is what a master's connector holds before the first exchange."""
    fmu = environment if which == "nevada" else environment_venus
    lo, hi = float(fmu.var("z").min), float(fmu.var("z").max)
    with instance(fmu, inputs={"z": lo}) as inst:
        p = []
        for z in [lo, lo + 0.25, hi - 0.25, hi]:
            inst.set("z", z)
            assert status_of(lambda: inst.step(60.0)) == fmi2OK, inst.messages(fmi2Warning)
            o = dict(zip(fmu.outputs(), inst.get_reals(fmu.outputs())))
            assert all(math.isfinite(x) for x in o.values()), (z, o)
            p.append(o["P_atm"])
        assert p[0] > p[1] and p[2] > p[3] > 0.0, p


@pytest.mark.parametrize("which,z", [("nevada", -5_000.5), ("nevada", 86_000.5),
                                     ("venus", -0.5), ("venus", 100_000.5)])
def test_an_altitude_past_the_declared_range_names_the_callers_value(environment, environment_venus,
                                                                     which, z):
    fmu = environment if which == "nevada" else environment_venus
    with instance(fmu) as inst:
        before = inst.get("P_atm")
        inst.set("z", z)
        assert status_of(lambda: inst.step(60.0)) == fmi2Error
        msg = " ".join(inst.messages(fmi2Error))
        assert f"input z = {z} m" in msg and "declared" in msg, msg
        assert inst.get("P_atm") == before


def test_venus_accepts_z_0_at_initialization(environment_venus):
    """The connector's 0 before the first exchange, through initialization and a step."""
    with instance(environment_venus, inputs={"z": 0.0}) as inst:
        # the extrapolated surface (docs/model-atmosphere.md): 86 bar, hot
        assert inst.get("P_atm") > 5e6 and inst.get("T_atm") > 600.0, (inst.get("P_atm"), inst.get("T_atm"))
        inst.set("z", 55_000.0)
        assert status_of(lambda: inst.step(60.0)) == fmi2OK
        assert not [m for m in inst.messages(fmi2Warning)], inst.messages(fmi2Warning)


@pytest.mark.parametrize("logging_on", [True, False])
def test_earth_below_the_ground_is_the_ground_flagged_and_warned_once(environment, logging_on):
    """z = 0, 1300 m under Black Rock's playa (a connector's start before the exchange): the
    outputs are those at z_ground, below_ground is raised, one warning-level message names
    z and z_ground, every call returns fmi2OK; back above the ground the flag falls, and a
    second excursion is warned once more."""
    z_ground = environment.start("z_ground")
    names = environment.outputs()
    names = [n for n in names if environment.var(n).type == "Real"]
    with Instance(environment, name="environment", logging_on=logging_on) as inst:
        inst.initialize(inputs={"z": 0.0})
        assert inst.get("below_ground") is True
        t0 = inst.time
        statuses, flags, rows = [], [], []
        for z in [0.0, -100.0, z_ground, 2000.0, 500.0, z_ground + 1.0]:
            inst.set("z", z)
            t = inst.time
            statuses.append(status_of(lambda: inst.slave.doStep(currentCommunicationPoint=t,
                                                                communicationStepSize=60.0)))
            inst.time = t + 60.0
            flags.append(inst.get("below_ground"))
            rows.append(dict(zip(names, inst.get_reals(names))))
    assert statuses == [fmi2OK] * 6, statuses
    assert flags == [True, True, False, False, True, False], flags
    # below the ground: the ground's environment (at the same time, the same numbers)
    ground = Instance(environment, name="ground")
    try:
        ground.initialize(inputs={"z": z_ground}, start_time=t0)
        g = dict(zip(names, ground.get_reals(names)))
        ground.set("z", z_ground)
        ground.step(60.0)
        g1 = dict(zip(names, ground.get_reals(names)))
    finally:
        ground.free()
    assert rows[0] == g1, (rows[0], g1)
    assert 280.0 < g["T_atm"] < 320.0, g
    said = [r for r in inst.log if "below the ground" in r.message]
    assert len(said) == 2, [str(r) for r in said]
    assert all(r.status == fmi2Warning and r.category == "logEvents" for r in said), [str(r) for r in said]
    assert "input z = 0 m" in said[0].message and f"z_ground = {z_ground:g} m" in said[0].message, \
        said[0].message
    assert "input z = 500 m" in said[1].message, said[1].message


def test_serialized_state_continues_exactly(environment):
    inst = instance(environment, inputs={"z": 2000.0})
    names = environment.outputs()
    try:
        sample(inst, 3600.0, names)
        saved = inst.slave.serializeFMUstate(inst.slave.getFMUstate())
        t = inst.time
        a = [sample(inst, 600.0, names, {"z": 2000.0 + 100 * k}) for k in range(3)]
        inst.slave.setFMUstate(inst.slave.deSerializeFMUstate(saved))
        inst.time = t
        b = [sample(inst, 600.0, names, {"z": 2000.0 + 100 * k}) for k in range(3)]
    finally:
        inst.free()
    assert a == b


@pytest.mark.parametrize("path", FMUS)
def test_package_exports_and_documentation(path, environment, environment_venus):
    import io
    import zipfile

    from elftools.elf.elffile import ELFFile

    from test_conformance import FMI2_COMMON, FMI2_CS

    fmu = environment if path == ENVIRONMENT_FMU else environment_venus
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        assert {"modelDescription.xml", "binaries/linux64/environment.so",
                "documentation/index.html"} <= names, names
        elf = ELFFile(io.BytesIO(z.read("binaries/linux64/environment.so")))
        doc = z.read("documentation/index.html").decode("utf-8")
        has_preset = "resources/preset.toml" in names
    exported = {s.name for s in elf.get_section_by_name(".dynsym").iter_symbols()
                if s["st_shndx"] != "SHN_UNDEF" and s["st_info"]["type"] == "STT_FUNC"}
    assert not [f for f in FMI2_COMMON + FMI2_CS if f not in exported]
    assert has_preset == (path == ENVIRONMENT_VENUS_FMU)
    # the physics (docs/environment.md), the contract (docs/environment-fmu.md), every variable
    assert "NOAA" in doc and "Parton and Logan" in doc
    assert not [v.name for v in fmu.md.modelVariables if f'id="var-{v.name}"' not in doc]


def test_fmpy_simulate_fmu_with_a_string_start_value(environment):
    from fmpy import simulate_fmu

    res = simulate_fmu(environment.unzipdir, stop_time=86400.0, output_interval=600.0,
                       start_values={"start_utc": "2022-12-21T12:00:00Z", "z": 2000.0},
                       output=["sun_zenith", "E_solar_direct"])
    zen = np.degrees(res["sun_zenith"])
    # The winter solstice at 40.87 N: noon zenith 40.87 + 23.44 deg (the almanac's
    # formulas agree, at the FMU's own minimum).
    t_min = res["time"][np.argmin(zen)]
    want = almanac_zenith(2459935.0 + t_min / 86400.0, LAT, LON)
    assert abs(zen.min() - want) < 1.0 and abs(zen.min() - 64.3) < 1.0, (zen.min(), want)
    assert np.all(res["E_solar_direct"][zen > 90.0] == 0.0)
