"""The paper's flights as examples/ flies them (examples/README.md).

- examples/venus_25_days.py: 25 Earth days from local sunset at 5 deg latitude, with the
  built-in environment at 60 s steps: stays within 52-62 km, circles the planet at least
  three times, vents after the first circumnavigation and rises, pumps on the dayside after
  the third local noon and sinks (night-time float before and after, away from the daytime
  excursion).
- examples/nevada_vent_pump.py: aerobot.fmu coupled to environment.fmu (the SSD of
  nevada-closed-loop.ssp) with a vent and a pump period; the script's own checks (venting
  raises, pumping lowers, pumping fills the SP, helium conserved) and its outputs.
"""

import csv
import subprocess
import sys

import numpy as np
import pytest

from conftest import FMU_DIR, ROOT, VENUS_FMU

from aerobot_fmu import Flight
from aerobot_fmu import flights as v25

DAY = v25.DAY
NEVADA_SSP = FMU_DIR.parent / "ssp" / "nevada-closed-loop.ssp"


@pytest.fixture(scope="module")
def venus():
    flight = Flight.builtin(VENUS_FMU)
    try:
        # The example's defaults (a 15 min vent, a 2 h pump) at 60 s steps.
        res, intervals, noons = v25.fly_venus(flight, days=25.0, step=60.0, vent_hours=0.25, pump_hours=2.0)
    finally:
        flight.free()
    return res, dict((k, (t0, t1)) for k, t0, t1 in intervals), noons


def test_venus_stays_within_52_62_km(venus):
    res, _, _ = venus
    z = res["z"]
    assert np.all(np.isfinite(z))
    print(f"venus 25 days: {z.min():.0f}..{z.max():.0f} m")
    assert 52000.0 <= z.min() and z.max() <= 62000.0, f"altitude {z.min():.0f}..{z.max():.0f} m"
    assert not res["sp_overpressure"].any() and not res["zp_full"].any()


def test_venus_circles_the_planet_three_times(venus):
    res, _, noons = venus
    laps = (res["lon_unwrapped"][0] - res["lon_unwrapped"][-1]) / 360.0
    print(f"venus 25 days: {laps:.2f} circumnavigations, noons at days {[round(t / DAY, 2) for t in noons]}")
    assert laps >= 3.0
    assert len(noons) >= 3


def test_venus_rises_after_the_vent_and_sinks_after_the_pump(venus):
    res, iv, noons = venus
    assert set(iv) == {"vent", "pump"}
    (v0, v1), (p0, p1) = iv["vent"], iv["pump"]
    # The schedule: the vent once round the planet, the pump on the dayside after the third noon.
    k = int(np.searchsorted(res["time"], v0))
    assert res["lon_unwrapped"][0] - res["lon_unwrapped"][k] >= 360.0
    assert p0 >= noons[2]
    lst = np.interp(p0, res["time"], res["local_solar_time"])
    assert 6.0 <= lst <= 18.0, f"pump at local solar time {lst:.2f} h: not on the dayside"
    e = {x["kind"]: x for x in v25.transfer_effects(res, [("vent", v0, v1), ("pump", p0, p1)])}
    for kind in e.values():
        print(f"venus {kind['kind']}: m_SP {kind['dm_SP']:+.2f} kg, night float {kind['before']:.0f} -> "
              f"{kind['after']:.0f} m")
    assert e["vent"]["dm_SP"] < 0 and e["pump"]["dm_SP"] > 0
    assert e["vent"]["after"] > e["vent"]["before"] + 1000.0
    assert e["pump"]["after"] < e["pump"]["before"] - 1000.0


def test_nevada_vent_pump_with_the_environment_fmu(tmp_path):
    if not NEVADA_SSP.is_file():
        pytest.fail(f"fmu-build did not write {NEVADA_SSP}")
    out = tmp_path / "nevada"
    # The script asserts the physics (aerobot_fmu.flights.check) and writes the CSV and the PNG.
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "nevada_vent_pump.py"), "--ssp", str(NEVADA_SSP),
                           "--out", str(out)], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    print(proc.stdout)
    assert out.with_suffix(".png").stat().st_size > 10_000
    with open(out.with_suffix(".csv")) as f:
        rows = list(csv.DictReader(f))
    assert float(rows[-1]["time"]) == v25.STOP
    # The environment FMU drove the aerobot: Black Rock from sunrise, the sun rising.
    lst = [float(r["environment.local_solar_time"]) for r in rows]
    assert 4.5 < lst[0] < 5.0 and lst[-1] > lst[0] + 2.9
