"""The design range's baked shape table, starts across the design range, ZP
superpressure (docs/model-shape.md, "Design range", "Baked table"; docs/model.md, "ZP
superpressure")."""

from __future__ import annotations


import numpy as np
import pytest

from conftest import Instance, run

NIGHT = {"E_solar_direct": 0.0, "E_solar_up": 0.0}

def test_the_fmus_ship_their_baked_shape_table(nevada, venus):
    for fmu in (nevada, venus):
        with Instance(fmu) as inst:
            assert any("baked shape table" in m and "loaded" in m for m in inst.messages()), inst.messages()


def venus_night_hours(venus) -> dict[int, tuple[float, float]]:
    """Start neutral at every km 52-62, one hour at night: the altitude range of each."""
    out = {}
    for km in range(52, 63):
        with Instance(venus).initialize({"z0": 1e3 * km, "free_lift0": 0.0}, NIGHT) as inst:
            r = run(inst, 3600.0, 60.0, ["z"])
        assert np.all(np.isfinite(r["z"])), km
        out[km] = (float(r["z"].min()), float(r["z"].max()))
    return out


def test_venus_starts_neutral_at_every_km_and_flies_an_hour_at_night(venus):
    ranges = venus_night_hours(venus)
    print({km: (round(lo), round(hi)) for km, (lo, hi) in ranges.items()})
    assert sorted(ranges) == list(range(52, 63))


def test_venus_started_neutral_holds_the_band_an_hour_at_night(venus):
    # Launched in thermal equilibrium with the night sky, each start sinks a little as the
    # gas cools on the way (52 km: 50 m in the hour, 53 km: 73 m, measured with the necked
    # low-fill shape; 42 and 48 m with the former blend); 100 m of slack at the edges.
    for km, (lo, hi) in venus_night_hours(venus).items():
        assert 51_900.0 < lo and hi < 62_100.0, f"start {km} km: z in [{lo:.0f}, {hi:.0f}] m"


def test_nevada_starts_every_250_m_from_launch_until_the_zp_is_full(nevada):
    z_ground = nevada.start("z_ground")
    started = 0
    for k in range(200):
        inst = Instance(nevada)
        try:
            inst.initialize({"z0": z_ground + 250.0 * k})
            started += 1
        except AssertionError as e:
            assert started > 0 and "the envelope holds only" in str(e), str(e)
            break
        finally:
            inst.free()
    assert started >= 4, started


def test_a_vent_into_a_full_zp_raises_dp_zp_past_its_rating(nevada):
    names = ["dP_ZP", "dP_SP", "dP_SP_atm", "P_SP", "P_atm"]
    # 3 kg of free lift fill the ZP within the hour from the cold dawn (2 kg take 1.7 h in
    # the built-in environment's air of the day, docs/environment.md)
    with Instance(nevada).initialize({"free_lift0": 3.0}, NIGHT) as inst:
        assert inst.get("dP_ZP") == 0.0 and inst.get("zp_overpressure") is False
        r = run(inst, 3600.0, 10.0, names)
        before = inst.get("dP_ZP")
        assert inst.get("zp_full") is True and before > 0.0
        rating = inst.get("dP_ZP_max")
        inst.log.clear()
        r2 = run(inst, 1800.0, 10.0, names, lambda t, i: {"vent_cmd": 1.0})
        after = inst.get("dP_ZP")
        over = inst.get("zp_overpressure")
        warnings = [m for m in inst.messages() if "ZP superpressure above dP_ZP_max" in m]
    for res in (r, r2):
        assert np.allclose(res["dP_SP_atm"], res["P_SP"] - res["P_atm"])
    print(f"dP_ZP {before:.0f} Pa before the vent, {after:.0f} Pa after, rating {rating:.0f} Pa")
    assert after > before + 500.0
    assert after > rating and over is True
    assert len(warnings) == (1 if before <= rating else 0), warnings


def test_shape_regime_follows_a_venus_vent_climb_from_the_necked_start(venus):
    """shape_regime (full 1, slack 2, transition 3, necked 4, stand_in 5): the Venus FMU
    started neutral at 52 km is necked; venting without stop it rises through the transition
    and the slack shapes to the full ZP at its ceiling, in that order, never a stand-in
    (docs/model-shape.md, "Transition")."""
    with Instance(venus).initialize({"z0": 52_000.0, "free_lift0": 0.0}, {"vent_cmd": 1.0}) as inst:
        regimes = [inst.get("shape_regime")]
        t = 0.0
        while t < 12 * 3600.0:
            inst.slave.doStep(currentCommunicationPoint=t, communicationStepSize=60.0)
            t += 60.0
            regimes.append(inst.get("shape_regime"))
        z = inst.get("z")
    order = [r for k, r in enumerate(regimes) if k == 0 or r != regimes[k - 1]]
    print("regimes in order:", order, "steps in each:", {r: regimes.count(r) for r in set(regimes)},
          f"z at 12 h {z:.0f} m")
    assert order == [4, 3, 2, 1], order


def test_shape_regime_of_the_nevada_default_start_is_slack(nevada):
    with Instance(nevada).initialize() as inst:
        assert inst.get("shape_regime") == 2
