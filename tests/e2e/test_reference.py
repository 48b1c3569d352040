"""Every FMU reproduces, to the bit, the reference results it carries.

Each FMU ships its reference in extra/org.fmi-standard.fmi-ls-ref/ (the FMI layered
standard for related files, as the Modelica Reference-FMUs do): the manifest
fmi-ls-manifest.xml, the CSV of role `result` and the settings that made it (role
`configuration`). The test reads all three out of the FMU, runs fmpy's simulate_fmu with
those settings and requires every column equal to the bit. The references are written
by scripts/reference from fmu-build/reference/ (docs/architecture.md); a change of
behaviour made on purpose regenerates them in the commit that says why.
"""

from __future__ import annotations

import csv
import io
import json
import posixpath
import sys
import xml.etree.ElementTree as ET
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description

from conftest import FMU_DIR, ROOT

sys.path.insert(0, str(ROOT / "scripts"))
from reference import simulate  # noqa: E402 (the run that wrote the references)

FMUS = ["aerobot", "aerobot-venus", "environment", "environment-venus", "controller"]
LS = "extra/org.fmi-standard.fmi-ls-ref/"
NS = "{http://fmi-standard.org/fmi-ls-manifest}"
REGENERATE = ("If the change of behaviour is intended, regenerate the references with "
              "scripts/reference and commit them with the change, saying why it changes the "
              "results.")


def read_reference(path):
    """(settings, header, rows) of the FMU at `path`, found through its LS-REF manifest."""
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        assert LS + "fmi-ls-manifest.xml" in names, (
            f"{path.name} carries no {LS}fmi-ls-manifest.xml; write the references with "
            f"scripts/reference")
        root = ET.fromstring(z.read(LS + "fmi-ls-manifest.xml"))
        assert root.tag == "fmiReferences", root.tag
        assert root.get(NS + "fmi-ls-name") == "org.fmi-standard.fmi-ls-ref"
        assert root.get(NS + "fmi-ls-version") == "1.0.0-alpha.1"
        assert root.get(NS + "fmi-ls-description") == (
            "Layered Standard providing information on related files included in an FMU.")
        related = {r.get("role"): r for r in root.findall("Related")}
        assert set(related) == {"result", "configuration"}, set(related)
        assert related["result"].get("type") == "text/csv"
        assert related["configuration"].get("type") == "application/json"
        # Relative URIs resolve against the manifest's folder.
        files = {}
        for role, r in related.items():
            member = posixpath.normpath(LS + r.get("source"))
            assert member in names, f"{path.name}: the manifest's {role} {member} is not in the FMU"
            files[role] = z.read(member).decode("utf-8")
    settings = json.loads(files["configuration"])
    table = list(csv.reader(io.StringIO(files["result"])))
    return settings, table[0], table[1:]


def columns(header, rows, types):
    """The CSV as numpy columns of the types the simulation gives (float64, int, bool)."""
    out = {}
    for j, name in enumerate(header):
        text = [r[j] for r in rows]
        t = "Real" if name == "time" else types[name]
        if t == "Real":
            out[name] = np.array([float(x) for x in text], dtype=np.float64)
        elif t == "Boolean":
            assert set(text) <= {"true", "false"}, (name, set(text))
            out[name] = np.array([x == "true" for x in text], dtype=bool)
        else:
            out[name] = np.array([int(x) for x in text], dtype=np.int64)
    return out


def first_difference(name, reference, simulated, times, fmu):
    """None when the columns are equal to the bit, else a message naming the first
    difference (time, both values) and how to regenerate."""
    if reference.shape != simulated.shape:
        return f"{fmu}: {name}: {len(simulated)} values, the reference has {len(reference)}. {REGENERATE}"
    if reference.dtype == np.float64:
        # Bit patterns: -0.0 is not 0.0 and a NaN equals the same NaN.
        a, b = reference.view(np.uint64), np.ascontiguousarray(simulated, dtype=np.float64).view(np.uint64)
    else:
        a, b = reference, simulated.astype(reference.dtype)
    if np.array_equal(a, b):
        return None
    i = int(np.flatnonzero(a != b)[0])
    n = int(np.count_nonzero(a != b))
    return (f"{fmu}: column {name!r} first differs at time {times[i].item()!r} s: reference "
            f"{reference[i].item()!r}, simulated {simulated[i].item()!r} ({n} of {len(a)} values "
            f"differ). {REGENERATE}")


def compare(reference, result, fmu):
    """The first differing column's message, in the CSV's column order, or None."""
    times = reference["time"]
    for name, ref in reference.items():
        message = first_difference(name, ref, result[name], times, fmu)
        if message:
            return message
    return None


@pytest.mark.parametrize("stem", FMUS)
def test_fmu_reproduces_its_reference_to_the_bit(stem):
    path = FMU_DIR / f"{stem}.fmu"
    settings, header, rows = read_reference(path)
    if settings["platform"] != fmpy.platform:
        pytest.skip(f"the reference was made on {settings['platform']}; the platforms' C "
                    f"runtimes (libm) differ in the last bits (docs/platforms.md)")
    md = read_model_description(str(path))
    assert settings["fmu"] == path.name
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert header == ["time", *settings["outputs"]], "the CSV's columns are the settings' outputs"
    missing = sorted(set(outputs) - set(settings["outputs"]))
    assert not missing, f"{path.name}: outputs without a reference: {missing}. {REGENERATE}"

    result = simulate(path, settings)
    types = {v.name: v.type for v in md.modelVariables}
    reference = columns(header, rows, types)
    message = compare(reference, result, path.name)
    if message and settings["fmpy_version"] != fmpy.__version__:
        message += (f" (the reference was made with fmpy {settings['fmpy_version']}, this is "
                    f"{fmpy.__version__})")
    assert message is None, message
    assert len(result) == len(rows) > 50, "the reference follows the whole experiment"


def test_one_ulp_is_a_difference():
    """The comparison catches the smallest change of a Real, and a flipped flag, and
    names the column, the time and both values."""
    settings, header, rows = read_reference(FMU_DIR / "aerobot.fmu")
    md = read_model_description(str(FMU_DIR / "aerobot.fmu"))
    types = {v.name: v.type for v in md.modelVariables}
    reference = columns(header, rows, types)
    assert compare(reference, {k: v.copy() for k, v in reference.items()}, "aerobot.fmu") is None

    perturbed = {k: v.copy() for k, v in reference.items()}
    z = perturbed["z"]
    z[40] = np.nextafter(z[40], np.inf)
    message = compare(reference, perturbed, "aerobot.fmu")
    assert message is not None and "column 'z'" in message, message
    assert f"at time {reference['time'][40].item()!r} s" in message, message
    assert repr(reference["z"][40].item()) in message and repr(z[40].item()) in message, message
    assert "1 of" in message and "scripts/reference" in message, message

    flags = {k: v.copy() for k, v in reference.items()}
    flags["sun_up"][-1] = not flags["sun_up"][-1]
    message = compare(reference, flags, "aerobot.fmu")
    assert message is not None and "column 'sun_up'" in message, message

    # Signed zero is a difference to the bit.
    zero = {k: v.copy() for k, v in reference.items()}
    assert reference["time"][0] == 0.0
    zero["time"][0] = -0.0
    assert "column 'time'" in (compare(reference, zero, "aerobot.fmu") or ""), "-0.0 vs 0.0"
