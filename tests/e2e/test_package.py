"""The Python package aerobot_fmu (src/python): its masters, messages and calibration
checks, and that `pip install src/python` in a fresh venv gives a working package.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap
import venv
import warnings

import numpy as np
import pytest

import aerobot_fmu
from aerobot_fmu import calibration as cal
from aerobot_fmu import runner
from conftest import FMU_DIR, NEVADA_FMU, ROOT

VENUS_SSP = FMU_DIR.parent / "ssp" / "venus-closed-loop.ssp"
DAY = 86400.0


def venus_ssp():
    if not VENUS_SSP.is_file():
        pytest.fail(f"fmu-build did not write {VENUS_SSP}")
    return VENUS_SSP


def test_simulate_system_defaults_and_masters_agree():
    """The defaults come from the SSD (its DefaultExperiment, its step annotation); the
    three masters give the same columns, and altitudes within the deadband of each other
    (docs/system.md gives the measured differences)."""
    ssp = venus_ssp()
    start, stop = aerobot_fmu.experiment(ssp)
    step = aerobot_fmu.step_size(ssp)
    runs = {m: aerobot_fmu.simulate_system(ssp, stop_time=6 * 3600.0, master=m) for m in aerobot_fmu.MASTERS}
    names = {r.dtype.names for r in runs.values()}
    assert len(names) == 1
    cols = names.pop()
    assert cols[0] == "time" and "aerobot.z" in cols and "controller.pump_cmd" in cols and "environment.T_atm" in cols
    for m, r in runs.items():
        assert r["time"][0] == step and r["time"][-1] == 6 * 3600.0, m
        assert np.all(np.isfinite(r["aerobot.z"])), m
    deadband = aerobot_fmu.read_system(ssp)[0]["controller"].bindings["deadband"][1]
    for m in ("fmpy", "libcosim"):
        assert np.abs(runs[m]["aerobot.z"] - runs["gauss-seidel"]["aerobot.z"]).max() <= deadband, m
    with pytest.raises(ValueError, match="expected one of gauss-seidel, fmpy, libcosim"):
        aerobot_fmu.simulate_system(ssp, master="euler")
    assert stop > start


def test_input_signals_is_complete_and_fmpy_does_not_warn(caplog):
    from fmpy import read_model_description, simulate_fmu

    t = [0.0, 1800.0, 1800.0, 2100.0, 2100.0, 3600.0]
    sig = aerobot_fmu.input_signals(NEVADA_FMU, t, vent_cmd=[0, 0, 1, 1, 0, 0])
    inputs = [v.name for v in read_model_description(str(NEVADA_FMU)).modelVariables if v.causality == "input"]
    assert list(sig.dtype.names) == ["time"] + inputs
    assert list(sig["vent_cmd"]) == [0, 0, 1, 1, 0, 0] and np.all(sig["pump_cmd"] == 0.0)
    with pytest.raises(ValueError, match="no input 'vent'"):
        aerobot_fmu.input_signals(NEVADA_FMU, t, vent=[0] * 6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = simulate_fmu(str(NEVADA_FMU), input=sig, stop_time=3600.0, output=["z"])
    assert np.all(np.isfinite(res["z"]))
    assert "missing input" not in caplog.text.lower()


def test_a_burst_run_is_reported_as_a_burst():
    """The SP burst ends the flight (fmi2Discard, fmi2Terminated): the campaign row says
    so, with the metrics of the flight up to it, not a bare failure."""
    row, z = runner.run_case({"run": 0, "sp_burst_factor": 1.0, "pump_cmd": 1.0}, DAY, 10.0, fmu_path=NEVADA_FMU)
    assert row["status"].startswith("burst at t = "), row["status"]
    assert "the SP burst" in row["status"]
    assert z is None and np.isnan(row["float_alt_m"]) and row["max_dP_SP_Pa"] > 13_000.0
    row, _ = runner.run_case({"run": 1}, 600.0, 10.0, fmu_path=NEVADA_FMU)
    assert row["status"] == "ok"


def test_calibration_refuses_telemetry_of_another_fmu(tmp_path):
    tel = tmp_path / "tel.csv"
    cal.make_synthetic(tel, NEVADA_FMU, hours=0.5)
    meta = json.loads(tel.with_suffix(".json").read_text())
    meta["fmu_guid"] = "{00000000-0000-0000-0000-000000000000}"
    tel.with_suffix(".json").write_text(json.dumps(meta))
    with pytest.raises(cal.TelemetryError, match="was made by the FMU with GUID"):
        cal.calibrate(tel, NEVADA_FMU)


def test_calibration_warns_when_the_fit_sits_on_the_scan_bound(tmp_path):
    tel = tmp_path / "tel.csv"
    cal.make_synthetic(tel, NEVADA_FMU, hours=0.5)  # free lift 0.37 kg
    with pytest.warns(cal.FitWarning, match="is on its bound"):
        res = cal.calibrate(tel, NEVADA_FMU, scan_min=0.55, scan_max=0.80, max_nfev=3)
    assert any("on its bound" in w for w in res["warnings"])


def test_calibrate_defaults_recover_the_shipped_telemetry(tmp_path):
    """examples/calibrate.py with its defaults on examples/data/synthetic_telemetry.csv,
    which must be today's FMU's (its sidecar's GUID): the free lift within 20 g."""
    out = tmp_path / "fit"
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "calibrate.py"), "--fmu", str(NEVADA_FMU),
                           "--out", str(out)], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    fit = json.loads((out / "fit.json").read_text())
    print(proc.stdout)
    assert abs(fit["error"]["free_lift0"]) < 0.020, fit["estimate"]
    assert "warning" not in proc.stdout


def test_fresh_venv_installs_the_package_and_flies_every_master(tmp_path):
    """`pip install src/python[libcosim]` into a fresh venv (no system site packages),
    then a day of venus-closed-loop.ssp at the SSP's step with each master."""
    # A copy, so that the build leaves no build/ or egg-info in the checkout.
    pkg = tmp_path / "pkg"
    shutil.copytree(ROOT / "src" / "python", pkg, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    env = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True, system_site_packages=False).create(env)
    py = env / "bin" / "python"
    pip = subprocess.run([str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check",
                          f"{pkg}[libcosim]"], capture_output=True, text=True, timeout=900)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    script = textwrap.dedent(f"""
        import numpy as np, aerobot_fmu
        assert "site-packages" in aerobot_fmu.__file__, aerobot_fmu.__file__
        for m in aerobot_fmu.MASTERS:
            r = aerobot_fmu.simulate_system({str(venus_ssp())!r}, stop_time={DAY}, master=m)
            z = r["aerobot.z"]
            assert r["time"][-1] == {DAY} and np.all(np.isfinite(z)), m
            print(m, len(r), round(float(z.min())), round(float(z.max())))
    """)
    run = subprocess.run([str(py), "-c", script], capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    print(run.stdout)
    assert len(run.stdout.splitlines()) == 3
