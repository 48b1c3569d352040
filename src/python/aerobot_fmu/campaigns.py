"""Campaigns over the Nevada flight: a Monte Carlo on Dask (or serial) and a
one-at-a-time sensitivity study, both on `runner` (one FMU instance per worker thread,
reused with fmi2Reset).

A run that fails or bursts is a row with its status, never a crash of the campaign.
"""

from __future__ import annotations

import asyncio
import contextlib
import csv
import io
import json
import logging
import os
import pathlib
import sys
import tempfile
import time
import zipfile
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from . import runner as fr
from .runner import Row

# An impossible free lift for an injected failure: far more than the full ZP envelope lifts.
IMPOSSIBLE_FREE_LIFT = 1000.0  # kg

Result = tuple[Row, "np.ndarray | None"]


# --- Monte Carlo ----------------------------------------------------------------------------

def make_cases(nominal: Mapping[str, float], runs: int, seed: int, inject_failure: Sequence[int] = ()) -> list[Row]:
    """`runs` draws of every uncertain parameter (runner.UNCERTAIN) around `nominal`, as
    rows {"run": i, name: value}; the runs in `inject_failure` get an impossible free lift.
    Raises ValueError for an injected index that is not a run."""
    draws = fr.sample(np.random.default_rng(seed), nominal, runs)
    cases: list[Row] = [{"run": i, **{k: float(v[i]) for k, v in draws.items()}} for i in range(runs)]
    for k in inject_failure:
        if not 0 <= k < runs:
            raise ValueError(f"--inject-failure {k} is not a run index (0..{runs - 1})")
        cases[k]["free_lift0"] = IMPOSSIBLE_FREE_LIFT
    return cases


def _package_zip() -> bytes:
    """This package as a zip, for workers that may not have it installed."""
    here = pathlib.Path(__file__).resolve().parent
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for f in sorted(here.glob("*.py")):
            z.write(f, f"{here.name}/{f.name}")
    return buf.getvalue()


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int = 2) -> Iterator[Any]:
    """A dask.distributed Client on an existing scheduler, or on an embedded LocalCluster
    of `workers` single-threaded processes. On exit the client closes before the cluster,
    and the shutdown's known race (a worker's CancelledError logged after the work is
    done) is kept out of the output: by then every result has been gathered."""
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler:
        client = Client(scheduler, timeout="30s")
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        yield client
    finally:
        quiet = [logging.getLogger(n) for n in ("distributed", "tornado", "asyncio")]
        levels = [lg.level for lg in quiet]
        for lg in quiet:
            lg.setLevel(logging.CRITICAL)
        try:
            with contextlib.suppress(asyncio.CancelledError, TimeoutError):
                client.close()
                if cluster is not None:
                    cluster.close()
        finally:
            for lg, lv in zip(quiet, levels):
                lg.setLevel(lv)


def run_dask(cases: Sequence[Row], fmu: str | os.PathLike[str], stop_time: float, step: float, keep_every: int,
             batch: int = 10, scheduler: str | None = None, workers: int = 2,
             progress: bool = True) -> tuple[list[Result], float, float, int]:
    """The cases on Dask, `batch` per task (a flight costs about 10 ms, as much as Dask's
    own work per task). The FMU travels to the workers as bytes (scattered once), the
    package as a zip, so they need not see the client's files. Returns the results in
    case order, the wall time, the cluster's start-up time and the number of workers."""
    tic = time.perf_counter()
    with dask_client(scheduler, workers) as client:
        with tempfile.TemporaryDirectory(prefix="aerobot-fmu-") as tmp:
            (pathlib.Path(tmp) / "aerobot_fmu.zip").write_bytes(_package_zip())
            client.upload_file(str(pathlib.Path(tmp) / "aerobot_fmu.zip"))
        blob = client.scatter(pathlib.Path(fmu).read_bytes(), broadcast=True)
        startup = time.perf_counter() - tic
        tic = time.perf_counter()
        batches = [list(cases[i:i + batch]) for i in range(0, len(cases), batch)]
        futures = client.map(fr.run_cases, batches, stop_time=stop_time, step=step, fmu_bytes=blob,
                             keep_every=keep_every, pure=False)
        if progress:
            from dask.distributed import progress as show

            show(futures)
            print(file=sys.stderr)
        results = [r for b in client.gather(futures) for r in b]
        wall = time.perf_counter() - tic
        n_workers = len(client.scheduler_info()["workers"])
    return results, wall, startup, n_workers


def run_serial(cases: Sequence[Row], fmu: str | os.PathLike[str], stop_time: float, step: float,
               keep_every: int, progress: bool = True) -> tuple[list[Result], float, float, int]:
    """The same cases in this process (the throughput baseline); returns as `run_dask`."""
    it: Any = cases
    if progress:
        from tqdm import tqdm

        it = tqdm(cases, unit="run")
    tic = time.perf_counter()
    results = [fr.run_case(c, stop_time, step, fmu_path=fmu, keep_every=keep_every) for c in it]
    return results, time.perf_counter() - tic, 0.0, 1


def envelope(z_runs: Sequence["np.ndarray | None"]) -> dict[str, np.ndarray] | None:
    """min, 5/50/95 % and max altitude in time over the runs that flew (None if none did)."""
    ok = [z for z in z_runs if z is not None]
    if not ok:
        return None
    zs = np.vstack(ok)
    return {"min": zs.min(0), "p5": np.percentile(zs, 5, 0), "p50": np.percentile(zs, 50, 0),
            "p95": np.percentile(zs, 95, 0), "max": zs.max(0)}


def write_monte_carlo(out: pathlib.Path, rows: Sequence[Row], z_runs: Sequence["np.ndarray | None"],
                      t_keep: np.ndarray, timing: Mapping[str, Any]) -> dict[str, np.ndarray] | None:
    """DIR/summary.csv (one row per run, its `status`), DIR/altitude_envelope.csv and
    DIR/timing.json; returns the envelope."""
    out.mkdir(parents=True, exist_ok=True)
    names = list(fr.UNCERTAIN)
    cols = (["run"] + names + ["ceiling_m", "float_alt_m", "max_dP_SP_Pa", "status",
                               "worker_pid", "worker_instantiations"])
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([r["run"]] + [repr(r[k]) for k in names]
                       + [f"{r[k]:.3f}" for k in ("ceiling_m", "float_alt_m", "max_dP_SP_Pa")]
                       + [r["status"], r["pid"], r["instantiations"]])
    env = envelope(z_runs)
    if env is not None:
        with open(out / "altitude_envelope.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time_s"] + [f"z_{k}_m" for k in env])
            for i, t in enumerate(t_keep):
                w.writerow([f"{t:g}"] + [f"{env[k][i]:.3f}" for k in env])
    (out / "timing.json").write_text(json.dumps(timing, indent=2) + "\n")
    return env


# --- sensitivity ----------------------------------------------------------------------------

# The gas-temperature perturbation (the paper's 2-3 degC): T_offset shifts the whole air
# temperature profile, and the gas temperatures with it.
T_OFFSET_DELTA = 3.0  # K

SENSITIVITY_COLUMNS = ["parameter", "unit", "nominal", "low", "high", "float_alt_low_m", "float_alt_high_m",
                       "dz_float_low_m", "dz_float_high_m", "dz_float_dp", "ceiling_low_m", "ceiling_high_m",
                       "status"]


def perturbations(nominal: Mapping[str, float]) -> list[tuple[str, str, float, float]]:
    """(name, unit, low, high) for every parameter: +-1 sd, and T_offset +-3 K."""
    out = []
    for name, spec in fr.UNCERTAIN.items():
        lo, hi = fr.bounds(name, nominal[name], 1.0)
        out.append((name, spec["unit"], lo, hi))
    t = nominal["T_offset"]
    out.append(("T_offset", "K", t - T_OFFSET_DELTA, t + T_OFFSET_DELTA))
    return out


def sensitivity(fmu: str | os.PathLike[str], stop: float, step: float) -> tuple[dict[str, float], list[Row]]:
    """One-at-a-time finite differences of the float altitude and the ceiling: the
    nominal flight's metrics and a row per perturbation (`status` "ok", "burst at ..." or
    "failed: ...")."""
    nominal = fr.nominal_values(fmu)

    def metrics(params: Mapping[str, float]) -> dict[str, float]:
        return fr.flight_metrics(fr.run_flight(params, stop, step, fmu_path=fmu))

    base = metrics({})
    rows = []
    for name, unit, lo, hi in perturbations(nominal):
        row: Row = {"parameter": name, "unit": unit, "nominal": nominal[name], "low": lo, "high": hi}
        try:
            m_lo, m_hi = metrics({name: lo}), metrics({name: hi})
        except fr.Burst as e:
            row["status"] = f"burst at t = {e.t:.0f} s: {e}"
            rows.append(row)
            continue
        except fr.RunError as e:
            row["status"] = f"failed: {e}"
            rows.append(row)
            continue
        row.update({
            "float_alt_low_m": m_lo["float_alt_m"], "float_alt_high_m": m_hi["float_alt_m"],
            "dz_float_low_m": m_lo["float_alt_m"] - base["float_alt_m"],
            "dz_float_high_m": m_hi["float_alt_m"] - base["float_alt_m"],
            "dz_float_dp": (m_hi["float_alt_m"] - m_lo["float_alt_m"]) / (hi - lo),
            "ceiling_low_m": m_lo["ceiling_m"], "ceiling_high_m": m_hi["ceiling_m"],
            "status": "ok"})
        rows.append(row)
    return base, rows


def swing(r: Mapping[str, Any]) -> float:
    """The total swing of the float altitude of a sensitivity row (-1 unless ok)."""
    if r["status"] != "ok":
        return -1.0
    return abs(r["dz_float_high_m"] - r["dz_float_low_m"])
