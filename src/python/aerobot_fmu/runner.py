"""Runs of the Nevada flight for the campaigns (Monte Carlo, sensitivity, calibration).

One place for what the three share: the uncertain parameters and their sampling
distributions (justified in examples/README.md), the flight that is run, and a per-process
cache that extracts the FMU once and instantiates it once, then reuses the instance with
fmi2Reset for every run (FMI 2.0 section 2.1.6: reset returns the instance to the state it
had after fmi2Instantiate, so start values and initialization are done anew each run).

A run returns the trajectory (time, altitude, SP gauge, SP absolute pressure) at every
communication point, or raises `RunError` with the FMU's own error message (`Burst`, with
the trajectory flown, when the SP burst ended the flight). The cache lives in the Dask
worker process and survives from task to task.
"""

from __future__ import annotations

import ctypes
import hashlib
import math
import os
import pathlib
import tempfile
import threading
from typing import Any, Mapping, Sequence

import numpy as np

Trajectory = dict[str, np.ndarray]
Row = dict[str, Any]

# --- the uncertain parameters ---------------------------------------------------------------
#
# name: FMU variable; kind: "normal" (absolute sd) or "lognormal" (sd of ln); every draw is
# truncated at +-2 sd (a measured quantity is never off by more than its stated bound).
# The centre is the FMU's own start value (the design point), read from the FMU.
UNCERTAIN: dict[str, dict[str, Any]] = {
    # Free lift: the paper (Section IV) reports measurement uncertainties "of order 300 g"
    # in the groundwinds; 2 sd = 300 g.
    "free_lift0": {"kind": "normal", "sd": 0.15, "unit": "kg"},
    # Drag coefficients: from an indoor calibration and ellipsoid data (Section III.B.3),
    # no stated error; 15 % (2 sd = 30 %) covers the spread of bluff-body data at these
    # Reynolds numbers.
    "Cd_top": {"kind": "lognormal", "sd": 0.15, "unit": "1"},
    "Cd_side": {"kind": "lognormal", "sd": 0.15, "unit": "1"},
    # Convection: the paper names heat transfer as the largest source of sensitivity
    # (Section IV); textbook correlations scatter by tens of per cent, so a factor
    # exp(0.3) = 1.35 at 1 sd (0.55..1.8 at the bounds).
    "convection_scale": {"kind": "lognormal", "sd": 0.3, "unit": "1"},
    # ZP film optical properties, measured 0.08 / 0.52 (Section II.A) on a coupon: the
    # flight film differs by handling, creases and soiling.
    "alpha_ZP": {"kind": "normal", "sd": 0.02, "unit": "1"},
    "eps_ZP": {"kind": "normal", "sd": 0.05, "unit": "1"},
}

TRUNCATE_SD = 2.0


def nominal_values(fmu_path: str | os.PathLike[str]) -> dict[str, float]:
    """The FMU's start values of the uncertain parameters (and of every Real parameter)."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path))
    return {
        v.name: float(v.start)
        for v in md.modelVariables
        if v.causality == "parameter" and v.type == "Real"
    }


def bounds(name: str, centre: float, n_sd: float = 1.0) -> tuple[float, float]:
    """The value n_sd standard deviations below and above `centre` for parameter `name`."""
    spec = UNCERTAIN[name]
    if spec["kind"] == "normal":
        return centre - n_sd * spec["sd"], centre + n_sd * spec["sd"]
    return centre * math.exp(-n_sd * spec["sd"]), centre * math.exp(n_sd * spec["sd"])


def sample(rng: np.random.Generator, nominal: Mapping[str, float], n: int) -> dict[str, np.ndarray]:
    """n draws of every uncertain parameter, as a dict of arrays (truncated at +-2 sd)."""
    out = {}
    for name, spec in UNCERTAIN.items():
        z = rng.standard_normal(n)
        bad = np.abs(z) > TRUNCATE_SD
        while bad.any():  # rejection: exact truncated normal
            z[bad] = rng.standard_normal(bad.sum())
            bad = np.abs(z) > TRUNCATE_SD
        c = nominal[name]
        out[name] = c + spec["sd"] * z if spec["kind"] == "normal" else c * np.exp(spec["sd"] * z)
    return out


# --- the flight -----------------------------------------------------------------------------

FLOAT_WINDOW = 1800.0  # s: the float altitude is the mean altitude over the last 30 min


def flight_metrics(traj: Trajectory, float_window: float = FLOAT_WINDOW) -> dict[str, float]:
    """Ceiling (max altitude), float altitude (mean over the last `float_window` s, or the
    whole flight if shorter) and the maximum SP gauge pressure of one trajectory."""
    t, z = traj["time"], traj["z"]
    late = t >= t[-1] - float_window
    return {
        "ceiling_m": float(z.max()),
        "float_alt_m": float(z[late].mean()),
        "max_dP_SP_Pa": float(traj["dP_SP"].max()),
    }


class RunError(Exception):
    """A run that failed in the FMU; the message is the FMU's own (from its logger)."""


class Burst(RunError):
    """The SP burst ended the flight (the FMU's terminal event, fmi2Discard with
    fmi2Terminated): `t` is the burst time, `trajectory` the flight up to it."""

    def __init__(self, message: str, t: float, trajectory: Trajectory) -> None:
        super().__init__(message)
        self.t = t
        self.trajectory = trajectory


_cache = threading.local()  # per worker thread: one FMU instance is not thread-safe
_unzip = {}  # digest -> unzip directory, per process
_unzip_lock = threading.Lock()


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


class _Runner:
    """One extracted FMU and one instance of it, reused with fmi2Reset."""

    def __init__(self, unzipdir: str) -> None:
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
        from fmpy import calloc, free

        self.md = read_model_description(os.path.join(unzipdir, "modelDescription.xml"))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.messages = []

        def logger(_env, _name, status, _category, message):
            if status >= 2:  # fmi2Discard, fmi2Error, fmi2Fatal: what the run's status column reports
                self.messages.append(message.decode("utf-8", "replace"))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:  # fmpy's C proxy formats the variadic message before calling `logger`
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(cb))
        except Exception:  # noqa: BLE001 - without it the message is the bare format
            pass
        self._callbacks = cb  # keep the ctypes objects alive for the instance's life
        self._logger = logger
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="campaign",
        )
        self.fmu.instantiate(callbacks=cb)
        self.instantiations = 1
        self.runs = 0
        self.fresh = True
        self.vr_out = [self.var[n].valueReference for n in ("z", "dP_SP", "P_SP")]

    def _reinstantiate(self) -> None:
        try:
            self.fmu.freeInstance()
        except Exception:  # noqa: BLE001 - the instance is being replaced anyway
            pass
        self.fmu.instantiate(callbacks=self._callbacks)
        self.instantiations += 1
        self.fresh = True

    def run(self, params: Mapping[str, float], stop_time: float, step: float) -> Trajectory:
        for name, value in params.items():
            if name not in self.var:
                raise RunError(f"unknown FMU variable {name!r}")
            if not math.isfinite(value):
                raise RunError(f"{name} = {value!r} is not a finite number")
        if not self.fresh:
            try:
                self.fmu.reset()
            except Exception:  # noqa: BLE001 - after fmi2Fatal only a new instance helps
                self._reinstantiate()
        self.fresh = False
        self.runs += 1
        self.messages.clear()
        fmu = self.fmu
        n = int(round(stop_time / step))
        out = np.empty((n + 1, 3))
        t, k = 0.0, 0
        try:
            fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
            vrs = [self.var[k].valueReference for k in params]
            fmu.setReal(vrs, [float(x) for x in params.values()])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            out[0] = fmu.getReal(self.vr_out)
            for k in range(n):
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                t = (k + 1) * step
                out[k + 1] = fmu.getReal(self.vr_out)
        except Exception as e:  # noqa: BLE001 - the FMU's message is the useful part
            why = "; ".join(self.messages) or str(e)
            if self._burst():
                t_burst = self.fmu.getRealStatus(2)  # fmi2LastSuccessfulTime: the burst
                raise Burst(why, t_burst, self._trajectory(out[:k + 1], step)) from None
            raise RunError(f"t = {t:g} s: {why}") from None
        return self._trajectory(out, step)

    def _burst(self) -> bool:
        try:
            return bool(self.fmu.getBoolean([self.var["sp_burst"].valueReference])[0])
        except Exception:  # noqa: BLE001 - an FMU in error answers nothing: not a burst
            return False

    @staticmethod
    def _trajectory(out: np.ndarray, step: float) -> Trajectory:
        return {"time": np.arange(len(out)) * step, "z": out[:, 0], "dP_SP": out[:, 1], "P_SP": out[:, 2]}


def _runner_for(fmu_bytes: bytes | None = None, fmu_path: str | os.PathLike[str] | None = None) -> _Runner:
    """This thread's runner for the FMU given by its bytes (a Dask cluster whose workers
    may not see the client's files) or by its path; extracted once per process."""
    if fmu_bytes is None:
        if fmu_path is None:
            raise ValueError("give fmu_bytes or fmu_path")
        fmu_bytes = pathlib.Path(fmu_path).read_bytes()
    key = _digest(fmu_bytes)
    runners = getattr(_cache, "runners", None)
    if runners is None:
        runners = _cache.runners = {}
    if key not in runners:
        from fmpy import extract

        with _unzip_lock:
            if key not in _unzip:
                tmp = pathlib.Path(tempfile.mkdtemp(prefix="aerobot-campaign-"))
                fmu_file = tmp / "aerobot.fmu"
                fmu_file.write_bytes(fmu_bytes)
                _unzip[key] = extract(str(fmu_file), unzipdir=str(tmp / "unzipped"))
        runners[key] = _Runner(_unzip[key])
    return runners[key]


def run_flight(params: Mapping[str, float], stop_time: float, step: float, fmu_bytes: bytes | None = None,
               fmu_path: str | os.PathLike[str] | None = None) -> Trajectory:
    """One flight with the given parameter values: the trajectory {time, z, dP_SP, P_SP}
    at every communication point. Raises RunError (Burst when the SP burst)."""
    return _runner_for(fmu_bytes, fmu_path).run(params, stop_time, step)


def run_case(case: Mapping[str, float], stop_time: float, step: float, fmu_bytes: bytes | None = None,
             fmu_path: str | os.PathLike[str] | None = None, keep_every: int = 1) -> tuple[Row, np.ndarray | None]:
    """A campaign task: never raises. Returns the case's parameter values, the metrics,
    `status` ("ok", "burst at t = <s> s: <message>" with the metrics of the flight up to
    the burst but no float altitude, or "failed: <message>"), the altitude every
    `keep_every` points (None unless ok), and which process and how many instantiations
    served it."""
    params = {k: v for k, v in case.items() if k != "run"}
    row = dict(case)
    runner = None
    try:
        runner = _runner_for(fmu_bytes, fmu_path)
        traj = runner.run(params, stop_time, step)
        row.update(flight_metrics(traj))
        row["status"] = "ok"
        z = traj["z"][::keep_every]
    except Burst as e:
        row.update(flight_metrics(e.trajectory))
        row["float_alt_m"] = math.nan  # the flight did not last
        row["status"] = f"burst at t = {e.t:.0f} s: {e}"
        z = None
    except Exception as e:  # noqa: BLE001 - a failed run is a row, not a crashed campaign
        row.update({"ceiling_m": math.nan, "float_alt_m": math.nan, "max_dP_SP_Pa": math.nan})
        row["status"] = f"failed: {e}"
        z = None
    row["pid"] = os.getpid()
    row["instantiations"] = runner.instantiations if runner else 0
    return row, z


def run_cases(cases: Sequence[Mapping[str, float]], stop_time: float, step: float, fmu_bytes: bytes | None = None,
              fmu_path: str | os.PathLike[str] | None = None,
              keep_every: int = 1) -> list[tuple[Row, np.ndarray | None]]:
    """A campaign task of several cases, one after the other on this thread's instance:
    the list of `run_case` results. A flight costs some 10 ms, of the order of Dask's own
    cost per task, so a task of a few cases keeps the workers busy."""
    return [run_case(c, stop_time, step, fmu_bytes, fmu_path, keep_every) for c in cases]
