"""The launch state through the FMU (docs/model.md, section 6): an airborne release moves
with the air and starts in its thermal steady state, releases in thin air find theirs, and
the local solar time runs with either environment source."""

import numpy as np
import pytest

from conftest import Instance, run

NODES = ["T1", "T2", "T3", "T4", "T_ZP", "T_SP"]
INPUTS = {"environment": 2}


def node_rates(inst, dt=1.0):
    """The node temperature rates [K/s] over the first `dt` seconds."""
    before = inst.get_reals(NODES)
    r = run(inst, dt, dt, NODES)
    return np.array([r[n][-1] for n in NODES]) - before


def test_a_venus_noon_release_starts_steady_and_moving_with_the_wind(venus, environment_venus):
    """Released neutral at 55 km at local noon, the aerobot moves with the zonal wind (the
    environment FMU's at that place and time), its nodes start steady (under 2 mK/s) and
    it stays within 150 m of 55 km for 40 minutes."""
    params = {"local_solar_time0": 12.0, "z0": 55_000.0, "free_lift0": 0.0}
    env = Instance(environment_venus).initialize(
        params={"local_solar_time0": 12.0}, inputs={"z": 55_000.0, "lat": venus.start("lat0")})
    try:
        wind = env.get("wind_east")
    finally:
        env.free()
    with Instance(venus).initialize(params=params) as inst:
        assert inst.get("v_east") == pytest.approx(wind, abs=1e-9)
        assert wind < -30.0, f"wind_east {wind} m/s"
        rates = node_rates(inst)
        assert np.abs(rates).max() < 2e-3, dict(zip(NODES, rates))
        r = run(inst, 2400.0, 10.0, ["z"])
        print(f"noon release: wind {wind:.2f} m/s, node rates up to {np.abs(rates).max():.1e} K/s, "
              f"z {r['z'].min():.1f}-{r['z'].max():.1f} m over 40 min")
        assert np.abs(r["z"] - 55_000.0).max() < 150.0


def test_a_pad_launch_starts_at_rest(nevada):
    """On the pad (z0 = z_ground) the aerobot starts at rest in the wind."""
    with Instance(nevada).initialize() as inst:
        assert inst.get("v_east") == 0.0 and inst.get("v_north") == 0.0


LIGHT = {"areal_density_ZP": 0.05, "areal_density_SP": 0.10, "m_fittings": 0.0, "free_lift0": 0.0,
         "z_ground": 0.0, **INPUTS}


def light_payload(nevada, z0):
    """The payload for about 48 m3 of ZP gas at z0 (the fill is linear in the payload)."""
    def v_zp(m):
        with Instance(nevada).initialize(params={**LIGHT, "z0": z0, "m_payload": m, "thermal_init": 2}) as inst:
            return inst.get("V_ZP")
    a, b = 10.0, 12.0
    va, vb = v_zp(a), v_zp(b)
    return a + (48.0 - va) * (b - a) / (vb - va)


@pytest.mark.parametrize("which,z0", [("nevada", 9_400.0), ("nevada", 10_800.0),
                                      ("venus", 61_000.0), ("venus", 62_000.0)])
def test_thin_air_releases_start_in_thermal_equilibrium(request, which, z0):
    """A light Nevada envelope with about 48 m3 of ZP gas at 9.4 and 10.8 km, and the Venus
    preset at 61 and 62 km, under the held default inputs: the gases settle 30-40 K above
    the air, and the launch solve finds that steady state."""
    fmu = request.getfixturevalue(which)
    if which == "nevada":
        params = {**LIGHT, "z0": z0, "m_payload": light_payload(fmu, z0)}
    else:
        params = {**INPUTS, "z0": z0, "free_lift0": 0.0}
    with Instance(fmu).initialize(params=params) as inst:
        superheat = inst.get("T_ZP") - inst.get("T_atm")
        rates = node_rates(inst)
        print(f"{which} at {z0:.0f} m: T_ZP - T_atm {superheat:.2f} K, node rates up to "
              f"{np.abs(rates).max():.1e} K/s")
        assert superheat > 20.0
        assert np.abs(rates).max() < 2e-3, dict(zip(NODES, rates))


@pytest.mark.parametrize("which", ["nevada", "venus"])
def test_local_solar_time_runs_with_the_inputs_environment(request, which):
    """With environment = inputs the local_solar_time output is the site's clock at the
    aerobot's own time and position, as with the built-in environment: on Earth the two
    sources agree (the aerobot stays at its longitude in calm air); on Venus it follows the
    retrograde clock `LST0 + 24 t / 116.75 d - (lon - lon0) / 15` of its own longitude."""
    fmu = request.getfixturevalue(which)
    got = {}
    for source in (1, 2):
        with Instance(fmu).initialize(params={"environment": source, "thermal_init": 2}) as inst:
            got[source] = run(inst, 3600.0, 600.0, ["local_solar_time", "lon"])
    builtin, inputs = got[1], got[2]
    lst = inputs["local_solar_time"]
    assert lst[0] == builtin["local_solar_time"][0] != 0.0
    assert np.all(np.diff(lst) > 0.0)
    if which == "nevada":
        np.testing.assert_allclose(lst, builtin["local_solar_time"], atol=1e-9)
    else:
        clock = (fmu.start("local_solar_time0") + 24.0 * inputs["time"] / (116.75 * 86400.0)
                 - (inputs["lon"] - fmu.start("lon0")) / 15.0) % 24.0
        np.testing.assert_allclose(lst, clock, atol=1e-9)
