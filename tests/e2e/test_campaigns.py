"""The campaign scripts (examples/monte_carlo.py, calibrate.py, sensitivity.py) end to end.

Each script runs as a separate process against target/fmu/aerobot.fmu, as a user runs it.
Flights are the scripts' defaults (the 2 h Nevada flight at 10 s communication steps): a
run, its initialization and 720 doSteps, costs about 11 ms of CPU (measured with
aerobot_fmu.runner.run_flight, docs/system.md), so the file's time is mostly Dask's start-up and
Python's.
"""

from __future__ import annotations

import csv
import json
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import NEVADA_FMU, ROOT

EXAMPLES = ROOT / "examples"
PY = sys.executable
RUNS = 200
FAILING_RUN = 17  # --inject-failure: an impossible free lift
SEED = 3


# A 200-run campaign took 4-10 s on the 2-core machine loaded by parallel builds (load
# average 3-15; docs/system.md). The bound is generous, so that it catches a hang, not a
# slow machine.
TIMEOUT = 600  # s


def run_script(name, *args, timeout=TIMEOUT):
    proc = subprocess.run([PY, str(EXAMPLES / name), "--fmu", str(NEVADA_FMU), *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    return proc


def check(proc):
    assert proc.returncode == 0, f"exit {proc.returncode}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


def read_summary(out: Path):
    with open(out / "summary.csv") as f:
        return list(csv.DictReader(f))


def assert_complete_summary(out: Path):
    rows = read_summary(out)
    assert len(rows) == RUNS
    assert sorted(int(r["run"]) for r in rows) == list(range(RUNS))
    failed = {int(r["run"]): r["status"] for r in rows if r["status"] != "ok"}
    # The injected failure is a row with the FMU's own message; every other run flew.
    assert list(failed) == [FAILING_RUN], failed
    assert "free_lift0 = 1000 kg" in failed[FAILING_RUN] and "envelope" in failed[FAILING_RUN]
    ok = [r for r in rows if r["status"] == "ok"]
    for r in ok:
        z_float, ceiling = float(r["float_alt_m"]), float(r["ceiling_m"])
        assert 1000.0 < z_float <= ceiling < 10000.0, r
        assert float(r["max_dP_SP_Pa"]) > 0.0, r
    # The sampler draws what examples/README.md documents: free lift sd 150 g, +-2 sd.
    fl = [float(r["free_lift0"]) for r in ok]
    mean = sum(fl) / len(fl)
    sd = (sum((x - mean) ** 2 for x in fl) / (len(fl) - 1)) ** 0.5
    assert abs(mean - 0.42) < 0.03 and 0.10 < sd < 0.16, (mean, sd)
    assert 0.42 - 0.30 <= min(fl) and max(fl) <= 0.42 + 0.30
    # Instances are reused: one instantiation per worker process, not per run.
    pids = {r["worker_pid"] for r in rows}
    assert len(pids) == 2, pids
    for pid in pids:
        assert {r["worker_instantiations"] for r in rows if r["worker_pid"] == pid} == {"1"}
    timing = json.loads((out / "timing.json").read_text())
    assert timing["runs"] == RUNS and timing["runs_per_second"] > 0
    assert (out / "summary.png").stat().st_size > 10_000
    with open(out / "altitude_envelope.csv") as f:
        env = list(csv.DictReader(f))
    assert len(env) == 121  # 2 h at the default 60 s envelope resolution, both ends
    for e in env:
        assert float(e["z_min_m"]) <= float(e["z_p50_m"]) <= float(e["z_max_m"])
    return rows


@pytest.fixture(scope="module")
def local_campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc-local")
    proc = check(run_script("monte_carlo.py", "--runs", RUNS, "--out", out, "--seed", SEED,
                            "--inject-failure", FAILING_RUN))
    return out, proc


def test_monte_carlo_local_cluster(local_campaign):
    out, proc = local_campaign
    assert_complete_summary(out)
    assert "LocalCluster, 2 workers" in proc.stdout
    assert f"run {FAILING_RUN}: failed" in proc.stdout


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_monte_carlo_external_scheduler(local_campaign, tmp_path):
    dask = Path(PY).with_name("dask")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = []
    try:
        procs.append(subprocess.Popen(
            [str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port),
             "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        for i in range(2):
            # --no-nanny: the worker is this very process, so its pid is the one in the rows
            procs.append(subprocess.Popen(
                [str(dask), "worker", address, "--nthreads", "1", "--no-nanny",
                 "--no-dashboard", "--name", f"w{i}"], cwd=tmp_path,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from dask.distributed import Client

        with Client(address, timeout="60s") as c:
            c.wait_for_workers(2, timeout=60)
        out = tmp_path / "mc-scheduler"
        proc = check(run_script("monte_carlo.py", "--runs", RUNS, "--out", out, "--seed", SEED,
                                "--inject-failure", FAILING_RUN, "--scheduler", address))
        for p in procs:
            assert p.poll() is None, "a Dask process died during the campaign"
    finally:
        for p in reversed(procs):
            p.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + 20
        for p in procs:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=10)
    rows = assert_complete_summary(out)
    assert f"scheduler {address}, 2 workers" in proc.stdout
    # The runs were served by the two separately started workers ...
    assert {int(r["worker_pid"]) for r in rows} == {p.pid for p in procs[1:]}
    # ... and give the same numbers as the local cluster for the same seed.
    local = {r["run"]: r for r in read_summary(local_campaign[0])}
    for r in rows:
        for k in ("free_lift0", "convection_scale", "float_alt_m", "ceiling_m", "max_dP_SP_Pa",
                  "status"):
            assert r[k] == local[r["run"]][k], (r["run"], k)


def test_monte_carlo_rejects_bad_arguments(tmp_path):
    proc = run_script("monte_carlo.py", "--runs", 0, "--out", tmp_path)
    assert proc.returncode == 2 and "--runs must be at least 1, got 0" in proc.stderr
    proc = run_script("monte_carlo.py", "--runs", 3, "--out", tmp_path, "--inject-failure", 5)
    assert proc.returncode != 0 and "--inject-failure 5 is not a run index" in proc.stderr


def test_calibrate_recovers_free_lift(tmp_path):
    # Fresh synthetic telemetry from the FMU under test (the shipped file is from the FMU
    # that made it), then the fit.
    tel = tmp_path / "telemetry.csv"
    check(run_script("calibrate.py", "--make-synthetic", tel))
    truth = json.loads(tel.with_suffix(".json").read_text())["truth"]
    assert abs(truth["free_lift0"] - 0.42) > 0.04  # away from the design point and scan start
    out = tmp_path / "fit"
    proc = check(run_script("calibrate.py", "--telemetry", tel, "--out", out,
                            "--scan-min", 0.25, "--scan-max", 0.55, "--max-nfev", 30))
    fit = json.loads((out / "fit.json").read_text())
    err = fit["estimate"]["free_lift0"] - truth["free_lift0"]
    assert abs(err) < 0.020, (fit["estimate"], truth, proc.stdout)
    assert fit["rms_z_m"] < 2 * 3.0  # the residual is the noise (sigma 3 m)
    assert (out / "fit.png").stat().st_size > 10_000
    with open(out / "fit.csv") as f:
        assert len(list(csv.DictReader(f))) == 721


def test_shipped_synthetic_telemetry_records_its_truth():
    tel = EXAMPLES / "data" / "synthetic_telemetry.csv"
    meta = json.loads(tel.with_suffix(".json").read_text())
    header = [ln for ln in tel.read_text().splitlines() if ln.startswith("# truth:")]
    assert len(header) == 1
    for k, v in meta["truth"].items():
        assert f"{k} = {v:g}" in header[0]
    rows = [ln for ln in tel.read_text().splitlines() if not ln.startswith("#")]
    assert rows[0] == "time_s,z_m,P_SP_Pa" and len(rows) == 722


def test_sensitivity_writes_tornado_and_finds_temperature_matters(tmp_path):
    out = tmp_path / "sens"
    check(run_script("sensitivity.py", "--out", out))
    with open(out / "sensitivity.csv") as f:
        rows = {r["parameter"]: r for r in csv.DictReader(ln for ln in f if not ln.startswith("#"))}
    assert set(rows) == {"free_lift0", "Cd_top", "Cd_side", "convection_scale", "alpha_ZP",
                         "eps_ZP", "T_offset"}
    assert all(r["status"] == "ok" for r in rows.values())
    t = rows["T_offset"]
    assert float(t["high"]) - float(t["low"]) == pytest.approx(6.0)
    # A few kelvin of air temperature move the flight. With the launch trimmed in thermal
    # equilibrium (thermal_init, the default) most of an air-temperature offset is absorbed
    # by the trim: +-3 K moved the 2-h altitude by 59-60 m (measured), not hundreds of
    # metres as with nodes launched at the air's temperature. The paper's finding concerns
    # gas temperature errors against the trim, which this offset does not probe.
    assert min(abs(float(t["dz_float_low_m"])), abs(float(t["dz_float_high_m"]))) > 30.0
    # More free lift floats higher (the sign of the derivative is physics, not noise).
    assert float(rows["free_lift0"]["dz_float_dp"]) > 0.0
    assert (out / "tornado.png").stat().st_size > 10_000
