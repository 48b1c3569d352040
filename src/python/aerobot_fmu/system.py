"""An SSP system as the masters see it: the SSD's experiment, components, bindings and
connections, one FMU instance, and the initialization exchange between instances.

fmu-build writes every SSD of target/ssp (docs/system.md): each component's parameter
bindings inline, the connections, the DefaultExperiment (start and stop) and the
communication step as libcosim's `FixedStepAlgorithm` annotation.
"""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence, Union

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

PathArg = Union[str, "PathLike[str]"]

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
}

# A connection: (start element, start connector, end element, end connector).
Connection = tuple[str, str, str, str]
# A binding: (SSV type name, value); the type is None where the caller gives a bare value.
Binding = tuple[Union[str, None], Any]

# The evaluation order of a communication step: the aerobot's outputs feed the
# environment and the controller first.
ORDER = ("aerobot", "environment", "controller")


@dataclass
class Component:
    """One SSD component: its FMU inside the SSP archive and its parameter bindings."""

    source: str
    bindings: dict[str, Binding] = field(default_factory=dict)


def _ssd(ssp: PathArg) -> ET.Element:
    with zipfile.ZipFile(ssp) as z:
        return ET.fromstring(z.read("SystemStructure.ssd"))


def experiment(ssp: PathArg) -> tuple[float, float]:
    """The SSD's DefaultExperiment (start, stop) [s]."""
    e = _ssd(ssp).find("ssd:DefaultExperiment", NS)
    if e is None:
        raise ValueError(f"{ssp}: the SSD has no DefaultExperiment")
    return float(e.get("startTime", 0.0)), float(e.get("stopTime", 0.0))


def step_size(ssp: PathArg) -> float:
    """The communication step [s] the SSD carries as libcosim's FixedStepAlgorithm
    annotation (SSP 1.0 has no step of its own)."""
    steps = [float(e.get("baseStepSize")) for e in _ssd(ssp).iter() if e.tag.endswith("}FixedStepAlgorithm")]
    if not steps:
        raise ValueError(f"{ssp}: the SSD has no FixedStepAlgorithm annotation; give step_size")
    return steps[0]


_CONVERT: dict[str, Callable[[str], Any]] = {"Real": float, "Boolean": lambda x: x == "true", "String": str}


def read_system(ssp: PathArg) -> tuple[dict[str, Component], list[Connection]]:
    """The SSD's components (name -> Component) and connections."""
    root = _ssd(ssp)
    comps: dict[str, Component] = {}
    for c in root.iterfind("ssd:System/ssd:Elements/ssd:Component", NS):
        bindings: dict[str, Binding] = {}
        for p in c.iterfind(".//ssv:Parameter", NS):
            v = list(p)[0]
            kind = v.tag.split("}")[1]
            bindings[p.get("name", "")] = (kind, _CONVERT.get(kind, int)(v.get("value", "")))
        comps[c.get("name", "")] = Component(source=c.get("source", ""), bindings=bindings)
    conns = [(k.get("startElement", ""), k.get("startConnector", ""), k.get("endElement", ""),
              k.get("endConnector", ""))
             for k in root.iterfind("ssd:System/ssd:Connections/ssd:Connection", NS)]
    return comps, conns


class Instance:
    """One FMU instantiated by fmpy, left in initialization mode with `bindings` set
    (the caller exchanges the connections, then calls `exit_initialization`)."""

    def __init__(self, name: str, fmu_path: PathArg, bindings: Mapping[str, Binding], start: float) -> None:
        self.name = name
        self.md = read_model_description(str(fmu_path))
        self.dir = extract(str(fmu_path))
        self.vr = {v.name: v for v in self.md.modelVariables}
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=start)
        for n, (_, v) in bindings.items():
            self.set(n, v)
        self.fmu.enterInitializationMode()

    def set(self, name: str, value: Any) -> None:
        """Sets a variable by name, converting to its FMI type."""
        if name not in self.vr:
            raise ValueError(f"{self.md.modelName} has no variable {name!r}")
        v = self.vr[name]
        if v.type == "Real":
            self.fmu.setReal([v.valueReference], [float(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean([v.valueReference], [bool(value)])
        elif v.type == "String":
            self.fmu.setString([v.valueReference], [str(value)])
        else:
            self.fmu.setInteger([v.valueReference], [int(value)])

    def get(self, name: str) -> float:
        """A variable's value as a float (Booleans 0.0 / 1.0, Enumerations their number)."""
        v = self.vr[name]
        if v.type == "Real":
            return self.fmu.getReal([v.valueReference])[0]
        if v.type == "Boolean":
            return float(self.fmu.getBoolean([v.valueReference])[0])
        return float(self.fmu.getInteger([v.valueReference])[0])

    def exit_initialization(self) -> None:
        self.fmu.exitInitializationMode()

    def free(self) -> None:
        """Terminates and frees the instance and removes its extracted FMU."""
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def initialize(inst: Mapping[str, Any], conns: Sequence[Connection], get: Callable[[Any, str], Any],
               set_: Callable[[Any, str, Any], None]) -> None:
    """The exchange in initialization mode: the environment at the aerobot's release
    position, the aerobot's initial state in that atmosphere, the controller's commands for
    it. Two passes, so every input sees outputs computed from connected inputs."""
    for _ in range(2):
        for name in ("environment", "aerobot", "controller"):
            for s_el, s_c, e_el, e_c in conns:
                if e_el == name and name in inst and s_el in inst:
                    set_(inst[e_el], e_c, get(inst[s_el], s_c))


def exchange(inst: Mapping[str, Instance], conns: Sequence[Connection], name: str) -> None:
    """Sets every input of component `name` from the output connected to it."""
    for s_el, s_c, e_el, e_c in conns:
        if e_el == name and s_el in inst:
            inst[name].set(e_c, inst[s_el].get(s_c))


def instantiate(ssp: PathArg, members: Sequence[str] | None = None,
                overrides: Mapping[str, Mapping[str, Any]] | None = None,
                drop: Sequence[str] = (), start: float | None = None
                ) -> tuple[dict[str, Instance], list[Connection], str, float]:
    """Extracts the SSP and instantiates its components (or only `members`), in
    initialization mode with the SSD's bindings, without binding names in `drop`, then
    `overrides` {component: {name: value}}, from `start` (default the SSD's start time).
    Returns the instances, the connections among them, the extraction directory (the
    caller removes it) and the start time."""
    comps, conns = read_system(ssp)
    names = [n for n in comps if members is None or n in members]
    conns = [c for c in conns if c[0] in names and c[2] in names]
    if start is None:
        start = experiment(ssp)[0]
    tmp = extract(str(ssp))
    inst: dict[str, Instance] = {}
    try:
        for n in names:
            b = {k: v for k, v in comps[n].bindings.items() if k not in drop}
            b.update({k: (None, v) for k, v in (overrides or {}).get(n, {}).items()})
            inst[n] = Instance(n, Path(tmp) / comps[n].source, b, start)
    except Exception:
        for i in inst.values():
            i.free()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return inst, conns, tmp, start


def component_value(ssp: PathArg, component: str, name: str) -> float | None:
    """A component's value of `name`: the SSD's binding, else the start value in its FMU's
    model description (None if it has neither)."""
    comps, _ = read_system(ssp)
    b = comps[component].bindings.get(name)
    if b is not None:
        return float(b[1])
    with zipfile.ZipFile(ssp) as z, zipfile.ZipFile(z.open(comps[component].source)) as fmu:
        md = ET.fromstring(fmu.read("modelDescription.xml"))
    for v in md.iter("ScalarVariable"):
        if v.get("name") == name:
            for t in v:
                if t.get("start") is not None:
                    return float(t.get("start", ""))
    return None
