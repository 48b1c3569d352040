"""The documented numbers and figures are those of today's FMUs (README.md, "Two commands").

`scripts/docs --check` flies the examples' flights and campaigns at their documented
settings (the campaigns seeded, the Monte Carlo serially: the same rows as on Dask), runs
the environment crate's table example and the SSP systems in libcosim, and fails when a generated block of README.md, examples/README.md or docs/*.md, a figure of
docs/figures/ or the shipped synthetic telemetry differs from the fresh run. About 30 s.
"""

from __future__ import annotations

import re
import subprocess
import sys

from conftest import FMU_DIR, ROOT


def test_documented_numbers_figures_and_telemetry_match_a_fresh_run():
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "docs.py"), "--check", "--fmu-dir", str(FMU_DIR)],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, f"scripts/docs --check failed (run scripts/docs):\n{r.stderr[-4000:]}"
    assert "match a fresh run" in r.stdout


def test_at_least_six_figures_are_shown_in_the_docs():
    docs = [ROOT / "README.md", ROOT / "examples" / "README.md", *(ROOT / "docs").glob("*.md")]
    shown = {m for f in docs for m in re.findall(r"figures/([\w-]+\.png)", f.read_text())}
    on_disk = {p.name for p in (ROOT / "docs" / "figures").glob("*.png")}
    assert len(shown & on_disk) >= 6, f"figures shown and present: {sorted(shown & on_disk)}"
    assert shown <= on_disk, f"shown but missing: {sorted(shown - on_disk)}"
