"""Shared helpers for the end-to-end suite (tests/e2e).

The suite tests the packaged FMUs that `cargo run --release -p fmu-build` writes to
target/fmu (AEROBOT_FMU_DIR overrides the folder). Each FMU is extracted once per session;
tests drive it through fmpy's FMU2Slave (the `Instance` wrapper below), through fmpy's
high-level `simulate_fmu`, through libcosimpy and through the command-line tools.
"""

from __future__ import annotations

import math
import os
import re
import sys
import threading
import zipfile
from concurrent.futures import ThreadPoolExecutor
from ctypes import CFUNCTYPE, c_char_p, c_int, c_void_p, cast, string_at
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2Real,
    fmi2ValueReference,
    fmi2Integer,
)
from fmpy import calloc, free

ROOT = Path(__file__).resolve().parents[1]
# The checkout's own package (src/python), before any installed copy: the suite tests this tree.
sys.path.insert(0, str(ROOT / "src" / "python"))
FMU_DIR = Path(os.environ.get("AEROBOT_FMU_DIR", ROOT / "target" / "fmu"))
NEVADA_FMU = FMU_DIR / "aerobot.fmu"
VENUS_FMU = FMU_DIR / "aerobot-venus.fmu"
ENVIRONMENT_FMU = FMU_DIR / "environment.fmu"
ENVIRONMENT_VENUS_FMU = FMU_DIR / "environment-venus.fmu"
CONTROLLER_FMU = FMU_DIR / "controller.fmu"

STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]
fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal = range(5)


# --- the FMU files ---------------------------------------------------------------------------


@dataclass
class Fmu:
    """An FMU extracted once per session, with its parsed model description."""

    path: Path
    unzipdir: str
    md: object
    variables: dict = field(default_factory=dict)

    @property
    def guid(self) -> str:
        return self.md.guid

    @property
    def model_identifier(self) -> str:
        return self.md.coSimulation.modelIdentifier

    def var(self, name):
        try:
            return self.variables[name]
        except KeyError:
            raise AssertionError(f"{self.path.name}: no variable named {name!r}") from None

    def vr(self, name) -> int:
        return self.var(name).valueReference

    def outputs(self) -> list[str]:
        """The Real outputs (Boolean flags are read with get())."""
        return [v.name for v in self.md.modelVariables
                if v.causality == "output" and v.type == "Real"]

    def start(self, name):
        """The start value from modelDescription.xml, converted to its Python type."""
        v = self.var(name)
        if v.type == "Real":
            return float(v.start)
        if v.type in ("Integer", "Enumeration"):
            return int(v.start)
        if v.type == "Boolean":
            return str(v.start).lower() in ("true", "1")
        return v.start

    def extract_copy(self, target: Path) -> str:
        """A second, independent extraction (another copy of the shared library on disk)."""
        return extract(str(self.path), unzipdir=str(target))


def _load(path: Path, tmp_path_factory) -> Fmu:
    if not path.is_file():
        pytest.fail(
            f"{path} does not exist: build it with `cargo run --release -p fmu-build` "
            "(scripts/test does this)",
            pytrace=False,
        )
    unzipdir = extract(str(path), unzipdir=str(tmp_path_factory.mktemp(path.stem)))
    md = read_model_description(str(path), validate=False)
    return Fmu(path=path, unzipdir=unzipdir, md=md,
               variables={v.name: v for v in md.modelVariables})


def fmu_fixture(path: Path):
    """A session fixture of the FMU at `path`, extracted once."""

    @pytest.fixture(scope="session")
    def fixture(tmp_path_factory) -> Fmu:
        return _load(path, tmp_path_factory)

    return fixture


nevada = fmu_fixture(NEVADA_FMU)
venus = fmu_fixture(VENUS_FMU)
environment = fmu_fixture(ENVIRONMENT_FMU)
environment_venus = fmu_fixture(ENVIRONMENT_VENUS_FMU)
controller = fmu_fixture(CONTROLLER_FMU)


# --- one FMU instance through fmpy's low-level API ------------------------------------------


@dataclass
class LogRecord:
    env: int | None
    instance: str
    status: int
    category: str
    message: str

    def __str__(self):
        return f"[{STATUS[self.status] if 0 <= self.status < 6 else self.status}] " \
               f"{self.instance} {self.category}: {self.message}"


# The logger is variadic: fmi2CallbackLogger(env, instanceName, status, category, message, ...).
# fmpy formats it through a native proxy that keeps ONE Python target per process (the last
# struct it was given), which mixes up the logs of several instances and crashes once that
# target is garbage-collected. So the tests take the first variadic argument themselves: on
# linux64 (x86-64 System V, and AArch64) variadic pointer arguments travel in the same
# registers as fixed ones, so a 6-argument callback receives it.
_LOGGER6 = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_void_p)


def _format(fmt: bytes, arg: int | None) -> str:
    """printf for the formats FMUs use for already formatted text ("%s"); other formats are
    kept as they are (their arguments cannot be read safely)."""
    if fmt is None:
        return ""
    conversions = re.findall(rb"%[^%]", fmt.replace(b"%%", b""))
    if conversions == [b"%s"] and arg:
        fmt = fmt.replace(b"%%", b"\x00").replace(b"%s", string_at(arg), 1).replace(b"\x00", b"%")
    elif not conversions:
        fmt = fmt.replace(b"%%", b"%")
    return fmt.decode("utf-8", "replace")


def make_callbacks(records: list, env: int | None = None) -> fmi2CallbackFunctions:
    """fmi2CallbackFunctions whose logger appends a LogRecord to `records` (this instance's)."""

    def logger(component_environment, instance_name, status, category, fmt, arg):
        records.append(LogRecord(
            env=component_environment,
            instance=(instance_name or b"").decode("utf-8", "replace"),
            status=status,
            category=(category or b"").decode("utf-8", "replace"),
            message=_format(fmt, arg),
        ))

    thunk = _LOGGER6(logger)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = cast(thunk, fmi2CallbackLoggerTYPE)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    callbacks.componentEnvironment = env
    # keep the thunks alive as long as the struct
    callbacks._keepalive = (thunk, logger)
    return callbacks


def status_of(call) -> int:
    """Run an fmpy call and return the FMI status (fmpy raises for > fmi2Warning)."""
    try:
        res = call()
    except FMICallException as e:
        return e.status
    # fmpy's wrappers return a status, a value or None; only a bare status is a status
    return res if type(res) is int else fmi2OK


class Instance:
    """One aerobot instance through fmpy's FMU2Slave, with its log captured."""

    def __init__(self, fmu: Fmu, name: str = "aerobot", unzipdir: str | None = None,
                 logging_on: bool = True, guid: str | None = None, env: int | None = None,
                 instantiate: bool = True):
        self.fmu = fmu
        self.log: list[LogRecord] = []
        self.slave = FMU2Slave(guid=guid or fmu.guid, modelIdentifier=fmu.model_identifier,
                               unzipDirectory=unzipdir or fmu.unzipdir, instanceName=name)
        self.callbacks = make_callbacks(self.log, env)
        self.time = 0.0
        if instantiate:
            self.slave.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
            if logging_on:
                # every category but the per-call trace (thousands of records per flight)
                quiet = [c.name for c in fmu.md.logCategories
                         if c.name not in ("logFmiCalls", "logAll")]
                self.slave.setDebugLogging(True, quiet)

    # variables by name ------------------------------------------------------------------
    def set(self, name: str, value):
        """Set one variable; raises FMICallException on fmi2Error. Returns the status."""
        return self.set_status(name, value, raise_on_error=True)

    def set_status(self, name: str, value, raise_on_error: bool = False) -> int:
        v = self.fmu.var(name)
        vr = (fmi2ValueReference * 1)(v.valueReference)
        s = self.slave
        if v.type == "Real":
            call = lambda: s.fmi2SetReal(s.component, vr, 1, (fmi2Real * 1)(float(value)))
        elif v.type in ("Integer", "Enumeration"):
            call = lambda: s.fmi2SetInteger(s.component, vr, 1, (fmi2Integer * 1)(int(value)))
        elif v.type == "Boolean":
            call = lambda: s.fmi2SetBoolean(s.component, vr, 1, (fmi2Boolean * 1)(1 if value else 0))
        else:
            call = lambda: s.setString([v.valueReference], [value])
        if raise_on_error:
            res = call()
            return fmi2OK if res is None else int(res)
        return status_of(call)

    def set_many(self, values: dict):
        for k, val in values.items():
            self.set(k, val)

    def get(self, name: str):
        v = self.fmu.var(name)
        if v.type == "Real":
            return self.slave.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.slave.getInteger([v.valueReference])[0]
        if v.type == "Boolean":
            return bool(self.slave.getBoolean([v.valueReference])[0])
        return self.slave.getString([v.valueReference])[0].decode()

    def get_reals(self, names) -> np.ndarray:
        return np.array(self.slave.getReal([self.fmu.vr(n) for n in names]))

    # life cycle --------------------------------------------------------------------------
    def initialize(self, params: dict | None = None, inputs: dict | None = None,
                   start_time: float = 0.0, tolerance: float | None = None):
        try:
            self.slave.setupExperiment(tolerance=tolerance, startTime=start_time)
            self.set_many(params or {})
            self.set_many(inputs or {})
            self.slave.enterInitializationMode()
            self.slave.exitInitializationMode()
        except FMICallException as e:
            tail = "\n".join(str(r) for r in self.log[-5:] if r.status > 0)
            raise AssertionError(f"initialization failed ({e}); the FMU said:\n{tail}") from e
        self.time = start_time
        return self

    def step(self, dt: float):
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=dt)
        self.time += dt

    def messages(self, min_status: int = fmi2OK) -> list[str]:
        return [r.message for r in self.log if r.status >= min_status]

    def free(self):
        try:
            self.slave.terminate()
        except FMICallException:
            pass
        self.slave.freeInstance()

    # `with Instance(fmu) as inst:` frees the instance however the block ends
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()


def in_threads(fmu: Fmu, fly, args: list) -> list:
    """fly(inst, arg) for each arg, each on a fresh instance in a thread of its own, all
    started at once (as container FMUs and parallel masters do); the instances are freed."""
    instances = [Instance(fmu, name=f"thread-{k}") for k in range(len(args))]
    barrier = threading.Barrier(len(instances))

    def go(inst, arg):
        barrier.wait()
        return fly(inst, arg)

    try:
        with ThreadPoolExecutor(max_workers=len(instances)) as pool:
            return list(pool.map(go, instances, args))
    finally:
        for inst in instances:
            inst.free()


def on_a_new_thread(call):
    """call() on a thread of its own (an instance carried on by another thread); its result."""
    out = {}
    th = threading.Thread(target=lambda: out.update(result=call()))
    th.start()
    th.join()
    return out["result"]


def grid(t_end: float, dt: float) -> np.ndarray:
    """Communication points 0, dt, ..., t_end (t_end a multiple of dt)."""
    n = int(round(t_end / dt))
    assert abs(n * dt - t_end) < 1e-9 * max(1.0, t_end), "t_end must be a multiple of dt"
    return np.arange(n + 1) * dt


def run(inst: Instance, t_end: float, dt: float, names: list[str],
        inputs=None) -> dict[str, np.ndarray]:
    """Step an initialized instance from its current time to t_end (relative), recording
    `names` at every communication point including the first. `inputs(t, inst)` may return a
    dict of input values to set before the step that starts at t."""
    times = inst.time + grid(t_end, dt)
    rows = np.empty((len(times), len(names)))
    rows[0] = inst.get_reals(names)
    for i in range(1, len(times)):
        if inputs is not None:
            values = inputs(times[i - 1], inst)
            if values:
                inst.set_many(values)
        # communication points as multiples of dt, so different step sizes hit common times
        try:
            inst.slave.doStep(currentCommunicationPoint=times[i - 1],
                              communicationStepSize=times[i] - times[i - 1])
        except FMICallException as e:
            tail = "\n".join(str(r) for r in inst.log[-5:] if r.status > 0)
            raise AssertionError(f"doStep at t = {times[i - 1]} failed ({e}); the FMU said:\n{tail}") from e
        inst.time = times[i]
        rows[i] = inst.get_reals(names)
    out = {n: rows[:, k] for k, n in enumerate(names)}
    out["time"] = times
    return out


_FLIGHTS: dict = {}  # (fmu, params, start inputs, dt) -> the longest run so far, all Real outputs


def flight(fmu: Fmu, params: dict | None = None, t_end: float = 7200.0, dt: float = 1.0,
           names: list[str] | None = None, inputs=None, start_inputs: dict | None = None,
           name: str = "aerobot") -> dict[str, np.ndarray]:
    """A whole run of a fresh instance: instantiate, initialize with params, step, free.

    Runs without time-varying inputs are deterministic functions of (FMU, parameters, start
    inputs, step), so they are kept for the session and a shorter request is served from a
    longer run's first samples (an initialization costs seconds; the steps are cheap)."""
    names = list(names or fmu.outputs())
    key = None
    if inputs is None and name == "aerobot":
        key = (str(fmu.path), tuple(sorted((params or {}).items())),
               tuple(sorted((start_inputs or {}).items())), dt)
        done = _FLIGHTS.get(key)
        n = int(round(t_end / dt)) + 1
        if done is not None and len(done["time"]) >= n:
            return {k: done[k][:n].copy() for k in ("time", *names)}
        names_run = fmu.outputs()
    else:
        names_run = names
    inst = Instance(fmu, name=name)
    try:
        inst.initialize(params, start_inputs)
        res = run(inst, t_end, dt, names_run, inputs)
    finally:
        inst.free()
    if key is not None:
        _FLIGHTS[key] = res
    return {k: res[k].copy() for k in ("time", *names)}


def read_result_csv(path) -> dict[str, np.ndarray]:
    """A CSV written by `fmpy simulate --output-file` (fmpy's own read_csv cannot read the
    True/False that it writes for Boolean outputs)."""
    import csv
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0]
    conv = {"True": 1.0, "False": 0.0}
    data = np.array([[conv[x] if x in conv else float(x) for x in r] for r in rows[1:]])
    return {n: data[:, k] for k, n in enumerate(names)}


def assert_all_finite(values: dict[str, np.ndarray], where: str = ""):
    bad = [k for k, v in values.items() if not np.all(np.isfinite(v))]
    assert not bad, f"non-finite values {where}in: {bad}"


# --- US Standard Atmosphere 1976 (independent Python implementation for the tests) -------------

_R_EARTH = 6356766.0          # m, US 1976 effective earth radius for geopotential altitude
_G0 = 9.80665                 # m/s2
_R_AIR = 8314.32 / 28.9644    # J/(kg K), US 1976 gas constant and molar mass of air
_LAYERS = [  # base geopotential altitude m, base temperature K, lapse rate K/m
    (0.0, 288.15, -0.0065), (11000.0, 216.65, 0.0), (20000.0, 216.65, 0.001),
    (32000.0, 228.65, 0.0028), (47000.0, 270.65, 0.0), (51000.0, 270.65, -0.0028),
    (71000.0, 214.65, -0.002), (84852.0, 186.946, 0.0),
]


def _layer_pressures():
    p = [101325.0]
    for (h0, t0, a), (h1, _, _) in zip(_LAYERS[:-1], _LAYERS[1:]):
        if a == 0.0:
            p.append(p[-1] * math.exp(-_G0 * (h1 - h0) / (_R_AIR * t0)))
        else:
            p.append(p[-1] * ((t0 + a * (h1 - h0)) / t0) ** (-_G0 / (_R_AIR * a)))
    return p


_P_BASE = _layer_pressures()


def us1976(z: float) -> tuple[float, float]:
    """(pressure Pa, temperature K) at geometric altitude z [m], 0..86 km (and a little below 0)."""
    h = _R_EARTH * z / (_R_EARTH + z)
    i = max(k for k, layer in enumerate(_LAYERS) if h >= layer[0] or k == 0)
    h0, t0, a = _LAYERS[i]
    t = t0 + a * (h - h0)
    if a == 0.0:
        p = _P_BASE[i] * math.exp(-_G0 * (h - h0) / (_R_AIR * t0))
    else:
        p = _P_BASE[i] * (t / t0) ** (-_G0 / (_R_AIR * a))
    return p, t


# --- SSP -------------------------------------------------------------------------------------

SSD_NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}


def write_ssp(path: Path, fmu_path: Path, components: dict[str, dict[str, float]],
              outputs: list[str], step: float, stop: float) -> Path:
    """An SSP 1.0 archive with one FMU and several components (instances) of it, each with its
    own inline parameter set of Real values, each exposing `outputs` as connectors."""
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS["ssd"]}" '
        f'xmlns:ssc="{SSD_NS["ssc"]}" xmlns:ssv="{SSD_NS["ssv"]}" '
        'xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" '
        'name="two-aerobots" version="1.0">',
        '  <ssd:System name="system">',
        '    <ssd:Elements>',
    ]
    for name, params in components.items():
        lines += [
            f'      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" '
            f'source="resources/{fmu_path.name}">',
            '        <ssd:Connectors>',
        ]
        lines += [f'          <ssd:Connector name="{o}" kind="output"><ssc:Real/></ssd:Connector>'
                  for o in outputs]
        lines += [
            '        </ssd:Connectors>',
            '        <ssd:ParameterBindings>',
            '          <ssd:ParameterBinding>',
            '            <ssd:ParameterValues>',
            f'              <ssv:ParameterSet version="1.0" name="{name}-parameters">',
            '                <ssv:Parameters>',
        ]
        lines += [f'                  <ssv:Parameter name="{k}"><ssv:Real value="{v!r}"/></ssv:Parameter>'
                  for k, v in params.items()]
        lines += [
            '                </ssv:Parameters>',
            '              </ssv:ParameterSet>',
            '            </ssd:ParameterValues>',
            '          </ssd:ParameterBinding>',
            '        </ssd:ParameterBindings>',
            '      </ssd:Component>',
        ]
    lines += [
        '    </ssd:Elements>',
        '  </ssd:System>',
        f'  <ssd:DefaultExperiment startTime="0.0" stopTime="{stop!r}">',
        '    <ssd:Annotations>',
        '      <ssc:Annotation type="com.opensimulationplatform">',
        f'        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{step!r}"/></osp:Algorithm>',
        '      </ssc:Annotation>',
        '    </ssd:Annotations>',
        '  </ssd:DefaultExperiment>',
        '</ssd:SystemStructureDescription>',
    ]
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", "\n".join(lines) + "\n")
        z.write(fmu_path, f"resources/{fmu_path.name}")
    return path


def nonfinite_message_ok(message: str, name: str, kind: str) -> bool:
    """Does a log message name the variable and the non-finite value ('nan' or 'inf')?"""
    m = message.lower()
    return name.lower() in m and kind in m
