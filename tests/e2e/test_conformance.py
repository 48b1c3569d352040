"""FMI 2.0 conformance of the packaged FMUs (docs/requirements.md sections 2, 4 and 5).

fmpy validate and fmutool -check pass, all 34 FMI 2.0 functions are exported, the docs/requirements.md
contract variables exist with their units, types and causality, and what the XML says agrees
with what the binary does.
"""

import io
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from elftools.elf.elffile import ELFFile
from fmpy.validation import validate_fmu

from conftest import Instance

BIN = Path(sys.executable).parent

# FMI 2.0 standard, section 2.1 (common functions) and 4.2 (co-simulation functions).
FMI2_COMMON = [
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging",
    "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
    "fmi2Terminate", "fmi2Reset",
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString",
    "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString",
    "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
]
FMI2_CS = [
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
]
assert len(FMI2_COMMON) + len(FMI2_CS) == 34

# docs/requirements.md section 4: name -> (unit, causality). None: it gives no unit (a
# coefficient), so none or "1" is accepted; "1" means it writes [1].
INPUTS = {
    "pump_cmd": "1", "vent_cmd": "1",
    "E_solar_direct": "W/m2", "E_solar_up": "W/m2", "E_ir_up": "W/m2", "E_ir_down": "W/m2",
    "sun_zenith": "rad", "wind_east": "m/s", "wind_north": "m/s", "wind_up": "m/s",
    "P_atm_in": "Pa", "T_atm_in": "K",
}
PARAMETERS = {
    "T_offset": "K", "z_ground": "m", "R_SP": "m", "R_ZP_top": "m", "R_ZP_bottom": "m",
    "cone_half_angle": "rad", "m_payload": "kg", "areal_density_ZP": "kg/m2",
    "areal_density_SP": "kg/m2", "m_fittings": "kg", "alpha_ZP": None, "eps_ZP": None,
    "eps_SP": None, "gas_ir_emissivity": None, "convection_scale": "1", "Cd_top": None,
    "Cd_side": None, "Cm": None, "V_dot_pump": "m3/s", "d_vent": "m", "Cd_vent": None,
    "dP_SP_max": "Pa", "z0": "m", "free_lift0": "kg", "dP_SP0": "Pa", "lat0": "deg",
    "lon0": "deg",
}
OUTPUTS = {
    "z": "m", "v_z": "m/s", "lat": "deg", "lon": "deg", "v_east": "m/s", "v_north": "m/s",
    "T1": "K", "T2": "K", "T3": "K", "T4": "K", "T_ZP": "K", "T_SP": "K",
    "m_ZP": "kg", "m_SP": "kg", "P_SP": "Pa", "dP_SP": "Pa", "V_ZP": "m3", "V_total": "m3",
    "P_atm": "Pa", "T_atm": "K", "rho_atm": "kg/m3", "free_lift": "kg",
    "F_buoyancy": "N", "F_drag_z": "N", "mdot_pump": "kg/s", "mdot_vent": "kg/s",
    "pump_power": "W", "pump_energy": "J", "A_top": "m2", "A_side": "m2",
}
# Nevada defaults that docs/requirements.md section 4 states.
NEVADA_STARTS = {
    "T_offset": 20.0, "R_SP": 1.25, "R_ZP_top": 2.5, "R_ZP_bottom": 1.25,
    "cone_half_angle": 0.5235987755982988, "m_payload": 26.5, "alpha_ZP": 0.08,
    "eps_ZP": 0.52, "gas_ir_emissivity": 0.0, "convection_scale": 1.0, "Cd_top": 0.8,
    "Cd_side": 1.0, "Cm": 0.2, "d_vent": 0.007, "dP_SP_max": 14000.0, "z0": 1300.0,
    "free_lift0": 0.42,
}


@pytest.fixture(params=["nevada", "venus"])
def anyfmu(request):
    return request.getfixturevalue(request.param)


# Every FMU of the build, by its session fixture (which makes sure the file exists).
EVERY_FMU = ["nevada", "venus", "environment", "environment_venus", "controller"]


@pytest.mark.parametrize("which", EVERY_FMU)
def test_fmpy_validate_reports_no_problems(which, request):
    path = request.getfixturevalue(which).path
    assert validate_fmu(str(path)) == []
    cli = subprocess.run([str(BIN / "fmpy"), "validate", str(path)],
                         capture_output=True, text=True, timeout=120)
    assert cli.returncode == 0, cli.stdout + cli.stderr
    assert "No problems found" in cli.stdout


@pytest.mark.parametrize("which", EVERY_FMU)
def test_fmutool_check_exits_0(which, request):
    path = request.getfixturevalue(which).path
    cli = subprocess.run([str(BIN / "fmutool"), "-input", str(path), "-check"],
                         capture_output=True, text=True, timeout=120)
    out = cli.stdout + cli.stderr
    assert cli.returncode == 0, out
    assert "compliant with FMI-2.0" in out, out
    assert "ERROR" not in out, out


def test_all_34_functions_are_exported(anyfmu):
    with zipfile.ZipFile(anyfmu.path) as z:
        names = z.namelist()
        assert "binaries/linux64/aerobot.so" in names, names
        elf = ELFFile(io.BytesIO(z.read("binaries/linux64/aerobot.so")))
    dynsym = elf.get_section_by_name(".dynsym")
    exported = {s.name for s in dynsym.iter_symbols()
                if s["st_shndx"] != "SHN_UNDEF" and s["st_info"]["type"] == "STT_FUNC"
                and s["st_info"]["bind"] in ("STB_GLOBAL", "STB_WEAK")}
    missing = [f for f in FMI2_COMMON + FMI2_CS if f not in exported]
    assert not missing, f"not exported: {missing}"


def test_package_layout(anyfmu):
    with zipfile.ZipFile(anyfmu.path) as z:
        names = set(z.namelist())
        assert {"modelDescription.xml", "binaries/linux64/aerobot.so",
                "documentation/index.html"} <= names
        doc = z.read("documentation/index.html").decode("utf-8")
    # the documentation says what every contract variable means
    undocumented = [n for n in [*INPUTS, *PARAMETERS, *OUTPUTS, "planet",
                                "external_atmosphere", "external_convection"] if n not in doc]
    assert not undocumented, f"documentation/index.html does not mention {undocumented}"


def test_model_description_header(anyfmu):
    md = anyfmu.md
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.modelExchange is None
    cs = md.coSimulation
    assert cs.modelIdentifier == "aerobot"
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate
    assert cs.canSerializeFMUstate
    assert md.defaultExperiment is not None
    assert md.logCategories, "no LogCategories"
    # ModelStructure: every output listed, and initial unknowns given
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert [u.variable.name for u in md.outputs] == [v.name for v in outputs]
    assert md.initialUnknowns, "ModelStructure has no InitialUnknowns"


def test_nevada_default_experiment(nevada):
    e = nevada.md.defaultExperiment
    assert float(e.startTime or 0.0) == 0.0
    assert float(e.stopTime) == 7200.0


def test_contract_variables_units_and_causality(anyfmu):
    vs = anyfmu.variables
    units = {u.name for u in anyfmu.md.unitDefinitions}
    problems = []
    for table, causality in ((INPUTS, "input"), (PARAMETERS, "parameter"), (OUTPUTS, "output")):
        for name, unit in table.items():
            v = vs.get(name)
            if v is None:
                problems.append(f"{name}: missing")
                continue
            if v.causality != causality:
                problems.append(f"{name}: causality {v.causality}, expected {causality}")
            if v.type != "Real":
                problems.append(f"{name}: type {v.type}, expected Real")
            if unit is None:
                if v.unit not in (None, "1"):
                    problems.append(f"{name}: unit {v.unit!r}, expected none or '1'")
            elif v.unit != unit:
                problems.append(f"{name}: unit {v.unit!r}, expected {unit!r}")
            if causality != "output" and v.start is None:
                problems.append(f"{name}: no start value")
    # every unit used is defined
    for v in anyfmu.md.modelVariables:
        if v.unit is not None and v.unit not in units:
            problems.append(f"{v.name}: unit {v.unit!r} not in UnitDefinitions")
    assert not problems, "\n".join(problems)


def test_enumerations_and_boolean(anyfmu):
    vs = anyfmu.variables
    planet = vs["planet"]
    assert planet.causality == "parameter" and planet.type == "Enumeration"
    assert {i.name: int(i.value) for i in planet.declaredType.items} == {"Earth": 1, "Venus": 2}
    conv = vs["external_convection"]
    assert conv.causality == "parameter" and conv.type == "Enumeration"
    items = {int(i.value): i.name.lower() for i in conv.declaredType.items}
    assert set(items) == {1, 2} and "forced" in items[1] and "max" in items[2], items
    ext = vs["external_atmosphere"]
    assert ext.causality == "parameter" and ext.type == "Boolean"
    assert anyfmu.start("external_atmosphere") is False
    # max(forced, natural) by default (docs/model.md, "External convection": a float balloon
    # barely moves through the air)
    assert anyfmu.start("external_convection") == 2
    for name, items in [("environment", {1: "builtin", 2: "inputs"}),
                        ("thermal_init", {1: "equilibrium", 2: "air"})]:
        v = vs[name]
        assert v.causality == "parameter" and v.type == "Enumeration"
        assert {int(i.value): i.name for i in v.declaredType.items} == items
        assert anyfmu.start(name) == 1
    assert vs["start_utc"].type == "String" and vs["local_solar_time"].unit == "h"


def test_nevada_defaults(nevada):
    wrong = {k: (nevada.start(k), v) for k, v in NEVADA_STARTS.items()
             if abs(nevada.start(k) - v) > 1e-12 * max(1.0, abs(v))}
    assert not wrong, f"name: (start, requirements) {wrong}"
    assert nevada.start("planet") == 1


def test_venus_preset(venus):
    assert venus.start("planet") == 2
    # the 12.5 m upper diameter design with a 100 kg gondola (docs/requirements.md section 2)
    assert venus.start("R_ZP_top") == pytest.approx(6.25)
    assert venus.start("m_payload") >= 100.0
    assert venus.guid != "" and venus.guid is not None


def test_xml_start_values_are_what_the_binary_holds(anyfmu):
    """One source of truth: every start value in the XML is what fmi2Get returns."""
    with Instance(anyfmu) as inst:
        inst.slave.setupExperiment(startTime=0.0)
        inst.slave.enterInitializationMode()
        wrong = []
        for v in anyfmu.md.modelVariables:
            if v.start is None or v.causality not in ("parameter", "input"):
                continue
            got, want = inst.get(v.name), anyfmu.start(v.name)
            if got != want:
                wrong.append(f"{v.name} (vr {v.valueReference}): binary {got!r}, XML {want!r}")
        assert not wrong, "\n".join(wrong)


def test_platform_version_and_debug_logging(nevada):
    with Instance(nevada) as inst:
        assert inst.slave.getTypesPlatform() == "default"
        assert inst.slave.getVersion() == "2.0"
        categories = [c for c in nevada.md.logCategories]
        names = [getattr(c, "name", c) for c in categories]
        inst.slave.setDebugLogging(True, names)   # raises on fmi2Error
        inst.slave.setDebugLogging(False, [])
        inst.slave.setDebugLogging(True, [])
