"""A partner's design point builds its whole system (docs/system.md, "A partner's design
point"): `fmu-build --preset partner.toml --out DIR` writes the aerobot, its environment
(the preset's site), the controller (its ratings) and the SSPs bound to the preset, whose
shared values agree, each described by the preset, and the closed loop flies in libcosim.
A bad preset string fails the build naming it."""

import json
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from conftest import FMU_DIR, ROOT, SSD_NS as NS, Instance, _load

RUNNER = Path(__file__).with_name("master_run.py")
# presets/nevada.toml with the partner's ground, payload, free lift and SP rating (which
# the controller must carry: the shared controller.fmu has the Nevada 14 kPa).
CHANGES = {
    "z_ground = 1300.0": "z_ground = 1600.0",
    "z0 = 1300.0": "z0 = 1600.0",
    "m_payload = 26.5": "m_payload = 30.0",
    "free_lift0 = 0.42": "free_lift0 = 0.6",
    "dp_sp_max = 14000.0": "dp_sp_max = 16000.0",
    'name = "Nevada prototype"': 'name = "Partner design"',
}


def partner_preset(folder, changes=CHANGES):
    text = (ROOT / "presets" / "nevada.toml").read_text()
    for old, new in changes.items():
        assert old in text, old
        text = text.replace(old, new)
    path = folder / "partner.toml"
    path.write_text(text)
    return path


def fmu_build(preset, out):
    return subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "fmu-build", "--", "--skip-cargo",
         "--preset", str(preset), "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    folder = tmp_path_factory.mktemp("partner")
    out = folder / "out"
    p = fmu_build(partner_preset(folder), out)
    assert p.returncode == 0, p.stderr[-3000:]
    return out


def model_description(data):
    with zipfile.ZipFile(data) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def starts(root):
    """Start values by variable name (as the XML writes them)."""
    out = {}
    for v in root.iter("ScalarVariable"):
        start = next(iter(v)).get("start")
        if start is not None:
            out[v.get("name")] = start
    return out


def parameters(root):
    return {v.get("name") for v in root.iter("ScalarVariable") if v.get("causality") == "parameter"}


def ssd(path):
    with zipfile.ZipFile(path) as z:
        return ET.fromstring(z.read("SystemStructure.ssd")), {n: z.read(n) for n in z.namelist()}


def bindings(root, component):
    c = root.find(f"ssd:System/ssd:Elements/ssd:Component[@name='{component}']", NS)
    return {p.get("name"): next(iter(p)).get("value") for p in c.iterfind(".//ssv:Parameter", NS)}


def test_the_system_is_written_and_named_after_the_preset(system):
    names = sorted(p.name for p in system.iterdir())
    assert names == ["partner-closed-loop.ssp", "partner-controller.fmu", "partner-coupled.fmu",
                     "partner-environment.fmu", "partner-hold.ssp", "partner.fmu"]
    # Each FMU's description is its model's, then the preset's name and description.
    for fmu in ["partner.fmu", "partner-environment.fmu", "partner-controller.fmu", "partner-coupled.fmu"]:
        text = model_description(system / fmu).get("description")
        assert "design point: Partner design" in text and "The JPL/Aerostar subscale" in text, (fmu, text)


def test_the_controller_carries_the_presets_ratings(system):
    a = starts(model_description(system / "partner.fmu"))
    root = model_description(system / "partner-controller.fmu")
    c = starts(root)
    assert float(c["dP_SP_max"]) == float(a["dP_SP_max"]) == 16000.0
    assert float(c["dP_SP_min"]) == float(a["dP_vent_linear"])
    # The binary loads the same values from its resources, and its GUID follows them.
    with zipfile.ZipFile(system / "partner-controller.fmu") as z:
        assert "resources/start-values.bin" in z.namelist()
    shared = model_description(FMU_DIR / "controller.fmu")
    assert root.get("guid") != shared.get("guid")


def test_the_controller_binary_starts_from_the_ratings(system, tmp_path_factory):
    fmu = _load(system / "partner-controller.fmu", tmp_path_factory)
    with Instance(fmu, name="controller").initialize() as inst:
        assert inst.get("dP_SP_max") == 16000.0
        assert inst.get("dP_SP_min") == fmu.start("dP_SP_min")


def test_the_aerobot_and_its_environment_share_the_site(system):
    aerobot = model_description(system / "partner.fmu")
    env = model_description(system / "partner-environment.fmu")
    a, e = starts(aerobot), starts(env)
    assert (float(a["z_ground"]), float(a["m_payload"]), float(a["free_lift0"])) == (1600.0, 30.0, 0.6)
    shared = parameters(aerobot) & parameters(env)
    assert {"planet", "T_offset", "z_ground", "start_utc", "ground_albedo", "T_air_max",
            "wind_east_ref", "local_solar_time0"} <= shared
    for name in shared:
        assert a[name] == e[name], name
    # The environment starts where the aerobot is released.
    assert (e["z"], e["lat"], e["lon"]) == (a["z0"], a["lat0"], a["lon0"])


def test_the_systems_bind_the_preset_and_carry_its_fmus(system):
    a = starts(model_description(system / "partner.fmu"))
    controller = starts(model_description(system / "partner-controller.fmu"))
    for name in ["partner-hold", "partner-closed-loop"]:
        root, files = ssd(system / f"{name}.ssp")
        c = bindings(root, "controller")
        # The controller's ratings are the aerobot's (and its own start values), its target
        # as far above the ground as the Nevada flight's (1800 m over 1300 m).
        assert float(c["dP_SP_max"]) == float(a["dP_SP_max"]) == float(controller["dP_SP_max"])
        assert float(c["dP_SP_min"]) == float(a["dP_vent_linear"]) == float(controller["dP_SP_min"])
        assert float(c["z_target"]) == 2100.0
        assert files["resources/partner-controller.fmu"] == (system / "partner-controller.fmu").read_bytes()
    root, files = ssd(system / "partner-closed-loop.ssp")
    e = bindings(root, "environment")
    assert (float(e["T_offset"]), float(e["z_ground"])) == (float(a["T_offset"]), 1600.0)
    assert e["start_utc"] == bindings(root, "aerobot")["start_utc"]
    assert files["resources/partner-environment.fmu"] == (system / "partner-environment.fmu").read_bytes()
    assert files["resources/partner-coupled.fmu"] == (system / "partner-coupled.fmu").read_bytes()


def test_the_closed_loop_flies_in_libcosim(system):
    p = subprocess.run([sys.executable, str(RUNNER), "libcosim", str(system / "partner-closed-loop.ssp")],
                       capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]
    result = json.loads(next(line for line in reversed(p.stdout.splitlines()) if line.startswith("{")))
    assert math.isfinite(result["z"]) and math.isfinite(result["z_max"]), result
    assert 1600.0 < result["z"] < 4000.0, result


def test_a_bad_start_utc_fails_the_build_naming_it(tmp_path):
    changes = {**CHANGES, 'start_utc = "2022-07-16T12:45:00Z"': 'start_utc = "yesterday"'}
    out = tmp_path / "out"
    p = fmu_build(partner_preset(tmp_path, changes), out)
    assert p.returncode != 0
    assert "start_utc" in p.stderr and "yesterday" in p.stderr, p.stderr[-2000:]
    assert not out.exists() or not os.listdir(out), "a file was written"
