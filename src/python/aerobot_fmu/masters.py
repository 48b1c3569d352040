"""Three masters over an SSP system of target/ssp, each with a proper initialization
exchange (docs/system.md, "Masters"):

* "gauss-seidel": a plain fmpy loop; at each communication point the aerobot's outputs go
  to the environment and the controller, their outputs to the aerobot, then every FMU steps;
* "fmpy": fmpy's own SSP master (Jacobi), with the SSD's bindings and the exchange that
  fmpy leaves out (it starts every connector at 0.0 and initializes each FMU alone);
* "libcosim": libcosimpy's fixed-step master (Jacobi), which applies the bindings and
  exchanges the connections itself.

`simulate_system` runs any of them and returns the same columns.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from .system import ORDER, PathArg, exchange, experiment, initialize, instantiate, read_system
from .system import step_size as ssd_step

MASTERS = ("gauss-seidel", "fmpy", "libcosim")

# The closed loop's default record: altitude, SP gauge and absolute pressure, commands, mode.
CLOSED_LOOP_RECORD = ("aerobot.z", "aerobot.dP_SP", "aerobot.P_SP", "controller.vent_cmd",
                      "controller.pump_cmd", "controller.mode")

# Target sequences (time [s after the SSD's DefaultExperiment start], target [m]) and
# communication steps [s]: the Nevada prototype released at local noon (the SSD's start:
# its two pumps cannot hold it through the morning's warming, and the afternoon's cooling
# spends the SP's reserve in about 3.5 h, docs/system.md), the Venus design across its
# 52-62 km band.
CLOSED_LOOP_FLIGHTS: dict[str, dict[str, Any]] = {
    "nevada": dict(targets=[(0.0, 1800.0), (7200.0, 2300.0)], stop=12600.0, step=1.0),
    "venus": dict(targets=[(0.0, 55000.0), (6 * 3600.0, 57000.0), (12 * 3600.0, 54000.0)], stop=18 * 3600.0, step=60.0),
}


def target_at(targets: Sequence[tuple[float, float]], t: float) -> float:
    """The target [m] of a sequence [(t0, z0), ...] at time t: the last whose t0 <= t."""
    z = targets[0][1]
    for t0, z0 in targets:
        if t >= t0:
            z = z0
    return z


def fly_targets(ssp: PathArg, targets: Sequence[tuple[float, float]], stop: float, step: float,
                record: Sequence[str] = CLOSED_LOOP_RECORD,
                overrides: Mapping[str, Mapping[str, Any]] | None = None) -> np.ndarray:
    """Flies the SSP's system with the Gauss-Seidel loop from the SSD's start time for
    `stop` seconds, the controller's z_target following `targets`; returns a structured
    array of `time` (seconds since that start), `z_target` and `record` at the start of
    every communication step (after the exchange, before the step). `overrides`
    {component: {name: value}} replace or add to the SSD's bindings."""
    inst, conns, tmp, start = instantiate(ssp, overrides=overrides)
    order = [n for n in ORDER if n in inst]
    initialize(inst, conns, lambda i, n: i.get(n), lambda i, n, v: i.set(n, v))
    for i in inst.values():
        i.exit_initialization()
    cols = [tuple(r.split(".", 1)) for r in record]
    rows, t, k = [], 0.0, 0
    try:
        while t < stop - 1e-9:
            zt = target_at(targets, t)
            inst["controller"].set("z_target", zt)
            for name in order:
                exchange(inst, conns, name)
            rows.append((t, zt) + tuple(inst[c].get(v) for c, v in cols))
            for name in order:
                inst[name].fmu.doStep(currentCommunicationPoint=start + t, communicationStepSize=step)
            k += 1
            t = k * step
    finally:
        for i in inst.values():
            i.free()
        shutil.rmtree(tmp, ignore_errors=True)
    return np.array(rows, dtype=[("time", float), ("z_target", float)] + [(r, float) for r in record])


def output_columns(ssp: PathArg) -> list[str]:
    """`<component>.<output>` for every output of every component, in SSD order."""
    comps, _ = read_system(ssp)
    tmp = extract(str(ssp))
    try:
        return [f"{n}.{v.name}" for n, c in comps.items()
                for v in read_model_description(str(Path(tmp) / c.source)).modelVariables
                if v.causality == "output"]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _gauss_seidel(ssp: PathArg, stop: float, step: float, cols: list[str]) -> np.ndarray:
    inst, conns, tmp, start = instantiate(ssp)
    order = [n for n in ORDER if n in inst] + [n for n in inst if n not in ORDER]
    names = [tuple(c.split(".", 1)) for c in cols]
    n = int(round(stop / step))
    out = np.empty((n, len(cols)))
    try:
        initialize(inst, conns, lambda i, v: i.get(v), lambda i, v, x: i.set(v, x))
        for i in inst.values():
            i.exit_initialization()
        for k in range(n):
            for name in order:
                exchange(inst, conns, name)
            for name in order:
                inst[name].fmu.doStep(currentCommunicationPoint=start + k * step, communicationStepSize=step)
            out[k] = [inst[c].get(v) for c, v in names]
    finally:
        for i in inst.values():
            i.free()
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def fmpy_parameter_set(ssp: PathArg) -> Any:
    """fmpy's simulate_ssp applies an SSD's parameter bindings only as a parameter set,
    with names prefixed by the component: this is the SSD's own, so prepared."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, find_components, read_ssd
    pset = ParameterSet(name="from-ssd")
    for comp in find_components(read_ssd(str(ssp)).system):
        for b in comp.parameterBindings:
            for values in b.parameterValues:
                for p in values.parameters:
                    pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=p.value))
    return pset


def fmpy_simulate_ssp(ssp: PathArg, stop: float, step: float, **kw: Any) -> np.ndarray:
    """fmpy's SSP master from the SSD's start time for `stop` seconds (the result's time is
    seconds since that start; each row holds the result of the step that starts at its
    time), with the SSD's bindings and an initialization exchange. fmpy initializes each
    FMU alone and starts every connector at 0.0: the aerobot would start from its own start
    atmosphere (then jump to the environment's at the first step) and read P_atm_in =
    T_atm_in = 0 on the first step (docs/system.md). Here every FMU stays in initialization
    mode until all are instantiated, the connections are exchanged as in the plain loop
    (`initialize`), and the connectors start from the FMUs' values. The stepping is
    fmpy's own (Jacobi)."""
    import fmpy.ssp.simulation as sim
    _, conns = read_system(ssp)
    names = {c[0] for c in conns if c[0]} | {c[2] for c in conns}
    pending = {}
    original = sim.instantiate_fmu

    def instantiate_fmu(component: Any, ssp_unzipdir: str, start_time: float, stop_time: Any = None,
                        parameter_set: Any = None) -> None:
        # fmpy's instantiate_fmu for FMI 2.0, without fmi2ExitInitializationMode
        fmu_filename = str(Path(ssp_unzipdir) / component.source)
        component.unzipdir = extract(fmu_filename)
        md = read_model_description(fmu_filename, validate=False)
        component.variables = {v.name: v for v in md.modelVariables}
        component.fmu = FMU2Slave(guid=md.guid, unzipDirectory=component.unzipdir,
                                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=component.name)
        component.fmu.instantiate()
        component.fmu.setupExperiment(startTime=start_time)
        if parameter_set is not None:
            # fmpy's set_parameters has no String (the release time, start_utc)
            for p in parameter_set.parameters:
                if p.name.startswith(component.name + "."):
                    name = p.name[len(component.name) + 1:]
                    if component.variables[name].type == "String":
                        component.fmu.setString([component.variables[name].valueReference], [p.value])
                    else:
                        sim.set_value(component, name, p.value)
        component.fmu.enterInitializationMode()
        pending[component.name] = component
        if set(pending) >= names:
            initialize(pending, conns, sim.get_value, sim.set_value)
            for c in pending.values():
                c.fmu.exitInitializationMode()
            for c in pending.values():
                for k in c.connectors:
                    if k.kind in ("input", "output"):
                        k.value = sim.get_value(c, k.name)

    sim.instantiate_fmu = instantiate_fmu
    start = experiment(ssp)[0]
    try:
        r = sim.simulate_ssp(str(ssp), start_time=start, stop_time=start + stop, step_size=step,
                             parameter_set=fmpy_parameter_set(ssp), **kw)
        r["time"] -= start
        return r
    finally:
        sim.instantiate_fmu = original


def _fmpy(ssp: PathArg, stop: float, step: float, cols: list[str]) -> np.ndarray:
    r = fmpy_simulate_ssp(ssp, stop, step)
    n = int(round(stop / step))
    return np.column_stack([r[c][:n].astype(float) if c in r.dtype.names else np.full(n, math.nan)
                            for c in cols])


def _libcosim(ssp: PathArg, stop: float, step: float, cols: list[str]) -> np.ndarray:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(step * 1e9)))
    obs = CosimObserver.create_last_value()
    if not ex.add_observer(obs):
        raise RuntimeError("libcosim refused the observer")
    readers = {CosimVariableType.REAL: obs.last_real_values, CosimVariableType.INTEGER: obs.last_integer_values,
               CosimVariableType.BOOLEAN: obs.last_boolean_values}
    where = []  # per column: (slave, reference, reader) or None (libcosim leaves Enumerations out)
    for c in cols:
        comp, name = c.split(".", 1)
        s = ex.slave_index_from_instance_name(comp)
        v = next((v for v in ex.slave_variables(s) if v.name.decode() == name), None)
        kind = None if v is None else CosimVariableType(v.type)
        where.append((s, v.reference, readers[kind]) if v is not None and kind in readers else None)
    n = int(round(stop / step))
    out = np.full((n, len(cols)), math.nan)
    for k in range(n):
        if not ex.step():
            raise RuntimeError(f"libcosim: step {k + 1} (t = {(k + 1) * step:g} s) failed")
        for j, w in enumerate(where):
            if w is not None:
                out[k, j] = float(w[2](w[0], [w[1]])[0])
    return out


_RUN = {"gauss-seidel": _gauss_seidel, "fmpy": _fmpy, "libcosim": _libcosim}


def simulate_system(ssp: PathArg, stop_time: float | None = None, step_size: float | None = None,
                    master: str = "gauss-seidel") -> np.ndarray:
    """Simulates an SSP system of target/ssp with one of the masters ("gauss-seidel",
    "fmpy", "libcosim"), each with the SSD's bindings and an initialization exchange.

    `stop_time` [s] is counted from the SSD's DefaultExperiment start (default: its stop
    minus its start); `step_size` [s] is the communication step (default: the SSD's
    FixedStepAlgorithm annotation). Returns a structured array with `time` (seconds since
    the start) and a float column `<component>.<output>` for every output of every
    component (Booleans 0.0 / 1.0, Enumerations their number; NaN where a master cannot
    read the variable: libcosim leaves Enumerations out), one row at the end of every
    communication step."""
    if master not in _RUN:
        raise ValueError(f"master {master!r}: expected one of {', '.join(MASTERS)}")
    start, stop = experiment(ssp)
    stop_time = stop - start if stop_time is None else float(stop_time)
    step = ssd_step(ssp) if step_size is None else float(step_size)
    if not (math.isfinite(step) and step > 0 and math.isfinite(stop_time) and stop_time >= step):
        raise ValueError(f"stop_time {stop_time:g} s and step_size {step:g} s: expected 0 < step <= stop")
    cols = output_columns(ssp)
    values = _RUN[master](ssp, stop_time, step, cols)
    n = values.shape[0]
    res = np.empty(n, dtype=[("time", float)] + [(c, float) for c in cols])
    res["time"] = (np.arange(n) + 1) * step
    for j, c in enumerate(cols):
        res[c] = values[:, j]
    return res
