"""The sources and docs are maintained reference, not a log (tests/README.md).

Code, docs and tests say what is required and where it is documented (docs/requirements.md
and the doc sections), never a tracker's issue number or a commit hash: a reader cannot
follow either, and both go stale while the text stays. Git has the history. These checks
read the tracked files (`git ls-files`) and need no FMU.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# Where the rule holds: the folders and files of code, docs, tests and packaging.
CHECKED = ["src", "docs", "tests", "examples", "fmu-build", "modelDescription", "scripts",
           "presets", "fuzz", "benches", "README.md"]

ISSUE = re.compile(r"issue [0-9]", re.IGNORECASE)
# A word of 7 to 40 hex digits with at least one letter and one digit: an abbreviated or a
# full commit hash (a decimal number has no letter, a word no digit; the lookarounds leave
# out the digits of 3.24859e14 and the groups of a GUID).
HASH = re.compile(r"(?<![\w.{-])(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}(?![\w}-])")


def tracked(*paths: str) -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--", *paths], cwd=ROOT, check=True,
                             capture_output=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: no tracked files to read")
    files = [ROOT / p for p in out.decode().split("\0") if p]
    return [f for f in files if f.is_file()]


def hits(files: list[Path], pattern: re.Pattern) -> list[str]:
    """`file:line: text` for every line of a text file that matches."""
    found = []
    for f in files:
        try:
            text = f.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue  # binary (baked tables, images)
        for n, line in enumerate(text.splitlines(), 1):
            if pattern.search(line):
                found.append(f"{f.relative_to(ROOT)}:{n}: {line.strip()[:120]}")
    return found


def test_no_issue_numbers_in_code_docs_or_tests():
    files = [f for f in tracked(*CHECKED) if f.name != Path(__file__).name]
    assert files, "git ls-files found no tracked files"
    found = hits(files, ISSUE)
    assert not found, ("say the requirement or the doc section instead of the issue number:\n"
                       + "\n".join(found))


def test_no_commit_hashes_in_docs():
    files = [f for f in tracked(*CHECKED) if f.suffix == ".md"]
    assert files, "git ls-files found no docs"
    found = hits(files, HASH)
    assert not found, ("say what was measured, not the commit it was measured at:\n"
                       + "\n".join(found))


# The house rule "small files with one concern" (docs/architecture.md): no source over this.
MAX_SOURCE_LINES = 800


def test_no_source_file_over_800_lines():
    files = [f for f in tracked(".") if f.suffix in (".rs", ".py", ".c", ".h")]
    assert files, "git ls-files found no sources"
    long = [f"{f.relative_to(ROOT)}: {n} lines" for f in files
            if (n := len(f.read_text(encoding="utf-8").splitlines())) > MAX_SOURCE_LINES]
    assert not long, "split these by concern:\n" + "\n".join(long)


def module_cycles(sources: dict[str, str]) -> list[str]:
    """The pairs of top-level modules of one crate that reach each other through `crate::`
    paths, from the text of each source file by its repository path (a module's own files
    are `src/<module>.rs` and `src/<module>/...`)."""
    crates: dict[str, dict[str, set[str]]] = {}
    for rel, text in sources.items():
        if "/src/" not in rel:
            continue
        crate, inner = rel.split("/src/", 1)
        parts = inner.removesuffix(".rs").split("/")
        if parts[-1] in ("lib", "main", "mod"):
            parts = parts[:-1]
        if not parts:
            continue
        edges = crates.setdefault(crate, {}).setdefault(parts[0], set())
        edges.update(m for m in re.findall(r"crate::([a-z_0-9]+)", text) if m != parts[0])
    found = []
    for crate, graph in crates.items():
        def reaches(a: str, b: str) -> bool:
            seen, todo = set(), [a]
            while todo:
                for n in graph.get(todo.pop(), ()):
                    if n == b:
                        return True
                    if n not in seen:
                        seen.add(n)
                        todo.append(n)
            return False
        found += [f"{crate}: {a} <-> {b}" for a in graph for b in graph[a] if a < b and reaches(b, a)]
    return found


def test_no_import_cycle_between_modules():
    sources = {f.relative_to(ROOT).as_posix(): f.read_text(encoding="utf-8")
               for f in tracked(".") if f.suffix == ".rs"}
    assert sources, "git ls-files found no Rust sources"
    found = module_cycles(sources)
    assert not found, "a module may not import one that imports it:\n" + "\n".join(found)
    # The check sees a cycle where there is one.
    probe = {"x/src/a.rs": "use crate::b::B;", "x/src/b/mod.rs": "use crate::c::C;", "x/src/c.rs": ""}
    assert module_cycles(probe) == []
    assert module_cycles({**probe, "x/src/c.rs": "crate::a::f();"}) == ["x: a <-> b", "x: b <-> c"]
