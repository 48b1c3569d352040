"""An aerobot flown open loop: the caller gives vent_cmd and pump_cmd at every step.

Two ways to give the aerobot its environment (docs/system.md):

* `Flight.builtin(fmu)`: the aerobot FMU alone with its built-in environment (the
  `environment = builtin` default), evaluated inside the FMU at its own position and time;
* `Flight.coupled(ssp)`: the aerobot and the environment FMU of an SSP system
  (target/ssp/<flight>-closed-loop.ssp), with the SSD's parameter bindings and its
  connections between the two, in a plain Gauss-Seidel loop: at each communication point
  the aerobot's position goes to the environment, the environment's outputs to the
  aerobot, then both step. The SSP's controller is left out.
"""

from __future__ import annotations

import shutil
from typing import Any, Mapping, Sequence

from .system import Connection, Instance, PathArg, exchange, initialize, instantiate

MEMBERS = ("aerobot", "environment")


class Flight:
    """Instances in initialization mode, exchanged and started; `step` flies them."""

    def __init__(self, inst: dict[str, Instance], conns: Sequence[Connection], tmp: str | None = None) -> None:
        self.inst, self.conns, self.tmp = inst, list(conns), tmp
        self.aerobot = inst["aerobot"]
        self.aerobot.set("vent_cmd", 0.0)
        self.aerobot.set("pump_cmd", 0.0)
        initialize(inst, conns, lambda i, n: i.get(n), lambda i, n, v: i.set(n, v))
        for i in inst.values():
            i.exit_initialization()
        outs = [v for v in self.aerobot.md.modelVariables if v.causality == "output"]
        self.outputs: list[str] = [v.name for v in outs]
        self._real = [v.valueReference for v in outs if v.type == "Real"]
        self._bool = [v.valueReference for v in outs if v.type == "Boolean"]
        self._int = [v.valueReference for v in outs if v.type in ("Integer", "Enumeration")]
        kinds = (("Real",), ("Boolean",), ("Integer", "Enumeration"))
        self._order = [n for t in kinds for n in (v.name for v in outs if v.type in t)]
        if len(self._order) != len(self.outputs):
            raise TypeError("aerobot outputs must be Real, Boolean, Integer or Enumeration")

    @classmethod
    def builtin(cls, fmu: PathArg, params: Mapping[str, Any] | None = None) -> "Flight":
        """The aerobot FMU alone, its start values overridden by `params` {name: value}."""
        bindings = {n: (None, v) for n, v in (params or {}).items()}
        return cls({"aerobot": Instance("aerobot", fmu, bindings, 0.0)}, [])

    @classmethod
    def coupled(cls, ssp: PathArg, params: Mapping[str, Any] | None = None, release: bool = True) -> "Flight":
        """The aerobot and the environment of an SSP system, coupled as its SSD says;
        `params` {name: value} override the aerobot's start values after the SSD's.
        `release=False` flies from the design point's own start (its preset's start_utc)
        instead of the system's release instant (the SSD's start_utc binding)."""
        inst, conns, tmp, _ = instantiate(ssp, MEMBERS, {"aerobot": dict(params or {})},
                                          drop=() if release else ("start_utc",), start=0.0)
        return cls(inst, conns, tmp)

    def get(self, name: str, component: str = "aerobot") -> float:
        return self.inst[component].get(name)

    def values(self) -> dict[str, float]:
        """Every aerobot output now, as a dict (Booleans as 0.0 / 1.0, Enumerations as their
        numbers), in `outputs` order."""
        fmu = self.aerobot.fmu
        ints = fmu.getInteger(self._int) if self._int else []
        got = dict(zip(self._order, [*fmu.getReal(self._real), *map(float, fmu.getBoolean(self._bool)),
                                     *map(float, ints)]))
        return {n: got[n] for n in self.outputs}

    def local_solar_time(self) -> float:
        """The local solar time [h] at the aerobot: the environment FMU's when coupled (the
        aerobot's own output is its built-in environment's, 0 with `environment = inputs`)."""
        return self.get("local_solar_time", "environment" if "environment" in self.inst else "aerobot")

    def step(self, t: float, h: float, vent: float, pump: float) -> None:
        """One communication step from t to t + h with the given commands."""
        for name in MEMBERS:  # Gauss-Seidel: the environment sees the aerobot at t
            if name in self.inst:
                exchange(self.inst, self.conns, name)
        self.aerobot.set("vent_cmd", float(vent))
        self.aerobot.set("pump_cmd", float(pump))
        for name in MEMBERS:
            if name in self.inst:
                self.inst[name].fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def free(self) -> None:
        """Frees the instances and removes the extracted files."""
        for i in self.inst.values():
            i.free()
        if self.tmp:
            shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self) -> "Flight":
        return self

    def __exit__(self, *exc: object) -> None:
        self.free()
