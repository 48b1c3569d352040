"""Writes the reference results of the FMUs (run through scripts/reference).

For every FMU of fmu-build's default builds, simulates the freshly built
<fmu dir>/<stem>.fmu with fmpy's simulate_fmu and writes, in fmu-build/reference/:

- <stem>_out.csv: `time` and every output (causality output) at each output
  interval, Reals as Python's repr (the shortest text that reads back to the same
  double, so the comparison in tests/e2e/test_reference.py is to the bit), Integers and
  Enumerations as integers, Booleans as true/false;
- <stem>_settings.json: the settings that made it. start_time, stop_time,
  output_interval and relative_tolerance are read from the existing file (they are
  the reference's definition; a new FMU starts from its default experiment and the
  output interval of OUTPUT_INTERVAL); outputs, the fmpy version, the platform and the
  GUID are recorded from this run.

fmu-build packs both into each FMU's extra/org.fmi-standard.fmi-ls-ref/ (with the
layered standard's manifest), so the FMUs must be rebuilt afterwards: scripts/reference
does that. Only for a change of behaviour made on purpose: commit the new references
with the change that explains them.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import fmpy
from fmpy import read_model_description, simulate_fmu

ROOT = Path(__file__).resolve().parents[1]
REFERENCE_DIR = ROOT / "fmu-build" / "reference"

# The FMUs with a reference and, for one without settings yet, its output interval (s):
# enough points to follow the flight, few enough that the CSV stays small (it is zipped
# into the FMU). The FMUs integrate on their own internal step, so the communication
# step fmpy takes (the output interval) does not change the outputs.
OUTPUT_INTERVAL = {
    "aerobot": 60.0,  # 2 h: 121 rows
    "aerobot-venus": 600.0,  # 24 h: 145 rows
    "environment": 600.0,  # 24 h
    "environment-venus": 600.0,  # 24 h
    "controller": 60.0,  # 1 h
}

# The settings that define a reference (kept from the existing file); the rest of the
# file records how it was made.
DEFINITION = ("start_time", "stop_time", "output_interval", "relative_tolerance")


def text(value, type_: str) -> str:
    if type_ == "Real":
        return repr(float(value))
    if type_ == "Boolean":
        return "true" if bool(value) else "false"
    return str(int(value))


def settings_for(stem: str, md, old: dict | None) -> dict:
    if old is not None:
        definition = {k: old[k] for k in DEFINITION}
    else:
        de = md.defaultExperiment
        definition = {
            "start_time": float(de.startTime),
            "stop_time": float(de.stopTime),
            "output_interval": OUTPUT_INTERVAL[stem],
            "relative_tolerance": float(de.tolerance),
        }
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    return {
        "fmu": f"{stem}.fmu",
        "guid": md.guid,
        "simulator": "fmpy.simulate_fmu",
        "fmpy_version": fmpy.__version__,
        "platform": fmpy.platform,
        "fmi_type": "CoSimulation",
        **definition,
        "outputs": outputs,
        "regenerate": "scripts/reference (only for a change of behaviour made on purpose, "
                      "committed with the change that says why)",
    }


def simulate(fmu: Path, settings: dict):
    """fmpy's simulate_fmu of `fmu` as a reference's settings define it: the run that writes
    the reference here and the one tests/e2e/test_reference.py compares with it."""
    return simulate_fmu(
        str(fmu),
        start_time=settings["start_time"],
        stop_time=settings["stop_time"],
        output_interval=settings["output_interval"],
        relative_tolerance=settings["relative_tolerance"],
        output=settings["outputs"],
    )


def write(stem: str, fmu: Path) -> tuple[Path, Path]:
    md = read_model_description(str(fmu))
    settings_path = REFERENCE_DIR / f"{stem}_settings.json"
    old = json.loads(settings_path.read_text()) if settings_path.exists() else None
    s = settings_for(stem, md, old)
    result = simulate(fmu, s)
    types = {v.name: v.type for v in md.modelVariables}
    lines = [",".join(["time", *s["outputs"]])]
    for row in result:
        lines.append(",".join([repr(float(row["time"]))]
                              + [text(row[n], types[n]) for n in s["outputs"]]))
    csv_path = REFERENCE_DIR / f"{stem}_out.csv"
    REFERENCE_DIR.mkdir(parents=True, exist_ok=True)
    csv_path.write_text("\n".join(lines) + "\n")
    settings_path.write_text(json.dumps(s, indent=2) + "\n")
    return csv_path, settings_path


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu",
                    help="where the freshly built FMUs are (default target/fmu)")
    args = ap.parse_args(argv)
    for stem in OUTPUT_INTERVAL:
        fmu = args.fmu_dir / f"{stem}.fmu"
        if not fmu.is_file():
            print(f"reference: {fmu} is not built (cargo run --release -p fmu-build)", file=sys.stderr)
            return 1
        csv_path, settings_path = write(stem, fmu)
        print(f"reference: wrote {csv_path.relative_to(ROOT)} ({csv_path.stat().st_size} bytes) "
              f"and {settings_path.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
