"""Writes the documented numbers and figures from fresh runs of the FMUs (run through
scripts/docs).

Every number in the docs that a command produces sits in a generated block,

    <!-- docs:NAME -->
    text
    <!-- /docs:NAME -->

in README.md, examples/README.md or docs/*.md. This script flies the examples' flights and
campaigns at their documented settings (the campaigns seeded), runs the environment crate's
table example and the SSP systems in the masters, renders each block's text
and writes it between its markers, writes the figures to docs/figures/ and the shipped
synthetic telemetry to examples/data/. With --check it writes nothing in the tree: it
renders everything into a temporary folder and fails, listing them, when a block's text,
a figure's pixels or the telemetry differ from the committed ones, when a block has no
generator or a generated block no place in the docs, or a figure is not shown in them.
"""

from __future__ import annotations

import argparse
import difflib
import pathlib
import re
import shutil
import sys
import tempfile
import textwrap
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "python"))  # this checkout's package
sys.path.insert(0, str(ROOT / "scripts"))

import docs_campaigns  # noqa: E402
import docs_environment  # noqa: E402
import docs_flights  # noqa: E402
import docs_systems  # noqa: E402
import docs_venus  # noqa: E402

FIGURES = ROOT / "docs" / "figures"
BLOCK = re.compile(r"<!-- docs:([\w-]+) -->\n(.*?)\n?<!-- /docs:\1 -->", re.S)


def doc_files() -> list[pathlib.Path]:
    return [ROOT / "README.md", ROOT / "examples" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def generate(fmu_dir: pathlib.Path, figures: pathlib.Path, telemetry: pathlib.Path) -> dict[str, str]:
    """Every block's text; writes the figures into `figures` and the telemetry to `telemetry`."""
    blocks: dict[str, str] = {}
    steps = [
        ("default flight", lambda: docs_flights.default_flight(fmu_dir, figures)),
        ("Nevada vent and pump", lambda: docs_flights.nevada_vent_pump(fmu_dir, figures)),
        ("Venus 25 days", lambda: docs_venus.venus(fmu_dir, figures)),
        ("closed loop", lambda: docs_flights.closed_loop(fmu_dir, figures)),
        ("Monte Carlo", lambda: docs_campaigns.monte_carlo(fmu_dir, figures)),
        ("sensitivity", lambda: docs_campaigns.sensitivity(fmu_dir, figures)),
        ("telemetry", lambda: docs_campaigns.telemetry(fmu_dir, telemetry) or {}),
        ("calibration", lambda: docs_campaigns.calibration(fmu_dir, figures, telemetry)),
        ("environment table", lambda: docs_environment.environment(ROOT)),
        ("systems in the masters", lambda: docs_systems.masters(fmu_dir)),
    ]
    for what, run in steps:
        tic = time.perf_counter()
        blocks.update({name: wrap(text) for name, text in run().items()})
        print(f"docs: {what} ({time.perf_counter() - tic:.1f} s)", flush=True)
    return blocks


def wrap(block: str, width: int = 92) -> str:
    """Wraps a block's paragraphs and bullets as the docs are wrapped; tables as they are."""
    out = []
    for line in block.split("\n"):
        if not line or line.startswith("|"):
            out.append(line)
            continue
        indent = "  " if line.startswith("- ") else ""
        out.append(textwrap.fill(line, width, subsequent_indent=indent, break_long_words=False,
                                 break_on_hyphens=False))
    return "\n".join(out)


def render(text: str, blocks: dict[str, str]) -> str:
    return BLOCK.sub(lambda m: f"<!-- docs:{m[1]} -->\n{blocks.get(m[1], m[2])}\n<!-- /docs:{m[1]} -->", text)


def check_blocks(blocks: dict[str, str]) -> list[str]:
    problems, seen = [], set()
    for f in doc_files():
        text = f.read_text()
        for m in BLOCK.finditer(text):
            name, old = m[1], m[2]
            seen.add(name)
            if name not in blocks:
                problems.append(f"{f.relative_to(ROOT)}: block {name} has no generator in scripts/docs")
            elif old != blocks[name]:
                diff = difflib.unified_diff(old.splitlines(), blocks[name].splitlines(), "documented", "fresh run",
                                            lineterm="", n=0)
                problems.append(f"{f.relative_to(ROOT)}: block {name} differs from a fresh run:\n    "
                                + "\n    ".join(list(diff)[2:]))
    problems += [f"block {n} is generated but in no document" for n in sorted(set(blocks) - seen)]
    return problems


def check_figures(fresh: pathlib.Path) -> list[str]:
    import matplotlib.image as mpimg
    import numpy as np

    shown = "".join(f.read_text() for f in doc_files())
    problems = []
    for png in sorted(fresh.glob("*.png")):
        committed = FIGURES / png.name
        rel = committed.relative_to(ROOT)
        if not committed.is_file():
            problems.append(f"{rel}: missing (run scripts/docs)")
            continue
        a, b = mpimg.imread(png), mpimg.imread(committed)
        if a.shape != b.shape or not np.array_equal(a, b):
            problems.append(f"{rel}: differs from a fresh run")
        if f"figures/{png.name}" not in shown:
            problems.append(f"{rel}: shown in no document")
    return problems


def check_files(fresh: pathlib.Path, committed: pathlib.Path) -> list[str]:
    out = []
    for suffix in (".csv", ".json"):
        a, b = fresh.with_suffix(suffix), committed.with_suffix(suffix)
        if not b.is_file() or a.read_text() != b.read_text():
            out.append(f"{b.relative_to(ROOT)}: differs from what today's FMU makes (run scripts/docs)")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with a fresh run, write nothing")
    ap.add_argument("--fmu-dir", type=pathlib.Path, default=ROOT / "target" / "fmu",
                    help="the FMUs (the SSPs are in its sibling ssp/)")
    args = ap.parse_args(argv)
    fmu_dir = args.fmu_dir.resolve()
    if not (fmu_dir / "aerobot.fmu").is_file():
        ap.error(f"{fmu_dir}/aerobot.fmu: no such file (build it: cargo run --release -p fmu-build)")
    telemetry = ROOT / docs_campaigns.TELEMETRY
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="aerobot-docs-"))
    try:
        figures = tmp / "figures" if args.check else FIGURES
        figures.mkdir(parents=True, exist_ok=True)
        fresh_telemetry = tmp / telemetry.name if args.check else telemetry
        blocks = generate(fmu_dir, figures, fresh_telemetry)
        if args.check:
            problems = check_blocks(blocks) + check_figures(figures) + check_files(fresh_telemetry, telemetry)
            for p in problems:
                print(f"docs: {p}", file=sys.stderr)
            if problems:
                print(f"docs: {len(problems)} stale (scripts/docs rewrites them)", file=sys.stderr)
                return 1
            print(f"docs: {len(blocks)} blocks, {len(list(figures.glob('*.png')))} figures and the telemetry "
                  "match a fresh run")
            return 0
        for f in doc_files():
            text = f.read_text()
            new = render(text, blocks)
            if new != text:
                f.write_text(new)
                print(f"docs: wrote {f.relative_to(ROOT)}")
        return 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
