"""ModelStructure/Outputs dependencies of every packaged FMU, against what the binaries do.

Every output declares `dependencies` (FMI 2.0 section 2.2.8; without it an output depends
on every input, and a master such as OMSimulator sees an algebraic loop between the aerobot
and its controller). The declaration is checked by probing: at a communication point, each
input is set to a different valid value and every output is read before the next doStep.
An output that changes must list that input; an output that lists an input must change for
some probe. The FMU state is restored before each probe, and the reference reading sets
the input again to its own value, so that only the input's value differs between the two
readings (the controller evaluates its law anew whenever an input is set).
"""

import math
import xml.etree.ElementTree as ET
import zipfile

import pytest

from conftest import (
    CONTROLLER_FMU,
    ENVIRONMENT_FMU,
    ENVIRONMENT_VENUS_FMU,
    NEVADA_FMU,
    VENUS_FMU,
    Instance,
    _load,
)

ALL_FMUS = [NEVADA_FMU, VENUS_FMU, ENVIRONMENT_FMU, ENVIRONMENT_VENUS_FMU, CONTROLLER_FMU]


def declared(path):
    """{output name: [input names] or None when the attribute is missing}, from the XML."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    variables = root.find("ModelVariables").findall("ScalarVariable")
    out = {}
    for u in root.find("ModelStructure/Outputs").findall("Unknown"):
        v = variables[int(u.get("index")) - 1]
        deps = u.get("dependencies")
        if deps is None:
            out[v.get("name")] = None
            continue
        names = [variables[int(i) - 1] for i in deps.split()]
        assert all(d.get("causality") == "input" for d in names), \
            f"{path.name}: {v.get('name')} depends on a variable that is not an input"
        assert [int(i) for i in deps.split()] == sorted(int(i) for i in deps.split()), \
            f"{path.name}: {v.get('name')}: dependencies not in ascending order"
        assert u.get("dependenciesKind") in (None, " ".join(["dependent"] * len(names)))
        out[v.get("name")] = sorted(d.get("name") for d in names)
    return out


@pytest.mark.parametrize("path", ALL_FMUS, ids=lambda p: p.name)
def test_every_output_declares_its_dependencies(path):
    if not path.is_file():
        pytest.fail(f"{path} does not exist: build it with `cargo run --release -p fmu-build`")
    deps = declared(path)
    assert deps, f"{path.name}: no outputs"
    missing = [name for name, d in deps.items() if d is None]
    assert not missing, f"{path.name}: outputs without a dependencies attribute: {missing}"


@pytest.mark.parametrize("path", [NEVADA_FMU, VENUS_FMU], ids=lambda p: p.name)
def test_aerobot_outputs_for_a_controller_are_not_fed_through(path):
    deps = declared(path)
    for name in ("z", "T_ZP", "dP_SP"):
        assert deps[name] == [], f"{path.name}: {name} depends on {deps[name]}"


def test_controller_declares_its_feedthrough():
    deps = declared(CONTROLLER_FMU)
    assert deps["vent_cmd"] == deps["pump_cmd"] == ["dP_SP", "z", "z_target"]
    assert deps["z_rate"] == ["z"]


# --- probing the binaries ------------------------------------------------------------------


def outputs_of(inst):
    return {name: inst.get(name) for name in inst.fmu.variables
            if inst.fmu.var(name).causality == "output"}


def same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def probe(inst, probes, observed):
    """For every (input, value) of `probes`, the outputs that change when the input is set to
    `value` instead of its current value, before any doStep; added to observed[output]."""
    s = inst.slave
    state = s.getFMUstate()
    try:
        for name, values in probes.items():
            s.setFMUstate(state)
            own = inst.get(name)
            inst.set(name, own)
            reference = outputs_of(inst)
            values = [v for v in values if v != own]
            assert values, f"no probe of {name} differs from its current value {own}"
            for value in values:
                s.setFMUstate(state)
                inst.set(name, value)
                for out, x in outputs_of(inst).items():
                    if not same(x, reference[out]):
                        observed.setdefault(out, set()).add(name)
        s.setFMUstate(state)
    finally:
        s.freeFMUstate(state)


def check(fmu, observed):
    deps = declared(fmu.path)
    undeclared = {o: sorted(i - set(deps[o])) for o, i in observed.items() if i - set(deps[o])}
    assert not undeclared, f"{fmu.path.name}: outputs change with inputs they do not list: {undeclared}"
    unseen = {o: sorted(set(d) - observed.get(o, set())) for o, d in deps.items()
              if set(d) - observed.get(o, set())}
    assert not unseen, f"{fmu.path.name}: declared dependencies no probe showed: {unseen}"


AEROBOT_PROBES = {
    "pump_cmd": [0.5, 1.0], "vent_cmd": [0.5, 1.0],
    "E_solar_direct": [0.0, 1200.0], "E_solar_up": [0.0, 300.0], "E_solar_down": [0.0, 200.0],
    "E_ir_up": [100.0, 500.0], "E_ir_down": [50.0, 400.0], "sun_zenith": [0.3, 2.0],
    "wind_east": [-7.0, 9.0], "wind_north": [-6.0, 8.0], "wind_up": [-1.0, 1.5],
    "P_atm_in": [80000.0, 90000.0], "T_atm_in": [290.0, 310.0], "dTdz_atm_in": [-0.008, 0.002],
}


@pytest.mark.parametrize("path", [NEVADA_FMU, VENUS_FMU], ids=lambda p: p.name)
@pytest.mark.parametrize("config", ["builtin", "inputs"])
def test_aerobot_outputs_depend_on_no_input(path, config, tmp_path_factory):
    """With the built-in environment and with every environment input read (environment =
    inputs, external_atmosphere): no input is fed through to any output."""
    fmu = _load(path, tmp_path_factory)
    with Instance(fmu) as inst:
        params = {}
        if config == "inputs":
            params = {"environment": 2, "external_atmosphere": True}
            if path == VENUS_FMU:
                # the Venus design point's atmosphere at its start, for the inputs
                env = Instance(fmu, name="reference")
                try:
                    env.initialize()
                    p, t = env.get("P_atm"), env.get("T_atm")
                finally:
                    env.free()
                params |= {"P_atm_in": p, "T_atm_in": t}
        inst.initialize(params)
        probes = dict(AEROBOT_PROBES)
        if path == VENUS_FMU:
            p, t = inst.get("P_atm"), inst.get("T_atm")
            probes |= {"P_atm_in": [0.95 * p, 1.05 * p], "T_atm_in": [t - 5.0, t + 5.0]}
        observed = {}
        probe(inst, probes, observed)  # after initialization, before the first step
        for _ in range(3):
            inst.step(1.0)
        probe(inst, probes, observed)
        check(fmu, observed)


@pytest.mark.parametrize("path", [ENVIRONMENT_FMU, ENVIRONMENT_VENUS_FMU], ids=lambda p: p.name)
def test_environment_outputs_depend_on_no_input(path, tmp_path_factory):
    """The outputs are evaluated by doStep for the position set before it."""
    fmu = _load(path, tmp_path_factory)
    with Instance(fmu, name="environment") as inst:
        inst.initialize()
        z, lat, lon = (inst.get(n) for n in ("z", "lat", "lon"))
        probes = {"z": [z - 500.0, z + 500.0], "lat": [lat - 2.0, lat + 3.0],
                  "lon": [lon - 4.0, lon + 5.0]}
        observed = {}
        probe(inst, probes, observed)
        inst.step(600.0)
        probe(inst, probes, observed)
        check(fmu, observed)
        # and a position set now is the one the next step evaluates
        before = inst.get("P_atm")
        inst.set("z", z + 500.0)
        assert inst.get("P_atm") == before
        inst.step(600.0)
        assert inst.get("P_atm") < before


def test_controller_feedthrough_matches_the_law(controller):
    """At a vent point and a pump point, before the first step and after steps (the rate
    estimate has a previous sample only then: z_rate is 0 before the first step, whatever
    z), the inputs that change each output are exactly those declared."""
    fmu = controller
    deadband, dp_min, dp_max = (fmu.start(n) for n in ("deadband", "dP_SP_min", "dP_SP_max"))
    z_target = 50_000.0
    dp = 0.5 * (dp_min + dp_max)
    observed = {}
    for side in (-1.0, 1.0):  # vent below the target, pump above it
        z = z_target + side * 0.75 * deadband
        probes = {
            # small moves (an unsaturated command, a believable rate), and across the target,
            # which ends the transfer (the mode)
            "z": [z - 0.05 * deadband, z + 0.05 * deadband, z - side * 0.8 * deadband],
            "z_target": [z_target - 0.05 * deadband, z_target + 0.05 * deadband,
                         z_target + side * 0.8 * deadband],
            # across the SP gauge limits, which gate venting and pumping
            "dP_SP": [dp_min - 1.0, dp_max + 1.0, dp + 1.0],
        }
        with Instance(fmu, name="controller") as inst:
            inst.initialize(inputs={"z": z, "dP_SP": dp, "z_target": z_target})
            assert inst.get("mode") == (1 if side < 0 else 2)
            before_first_step = {}
            probe(inst, probes, before_first_step)
            assert "z_rate" not in before_first_step
            for o, i in before_first_step.items():
                observed.setdefault(o, set()).update(i)
            for _ in range(3):
                inst.step(1.0)
            probe(inst, probes, observed)
    check(fmu, observed)
