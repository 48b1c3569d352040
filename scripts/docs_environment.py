"""docs/environment.md's tables from the output of the environment crate's example
(scripts/docs): `cargo run --release -p environment-physics --example environment_table`,
quoted as it prints them (its own rounding)."""

from __future__ import annotations

import pathlib
import subprocess

COMMAND = ["cargo", "run", "--release", "-q", "-p", "environment-physics", "--example", "environment_table"]
COLUMNS = ["t", "z", "lst", "zenith", "beam", "diffuse", "sol_up", "ir_up", "ir_down", "wind", "T", "T_free"]


def table(root: pathlib.Path) -> dict[str, list[dict[str, str]]]:
    """The example's rows by planet ("Earth", "Venus"), each {column: printed text}."""
    out = subprocess.run(COMMAND, cwd=root, check=True, capture_output=True, text=True).stdout
    planets: dict[str, list[dict[str, str]]] = {}
    for section in out.strip().split("\n\n"):
        title, _head, *rows = section.splitlines()
        planets[title.split(",")[0]] = [dict(zip(COLUMNS, r.split())) for r in rows]
    return planets


def at(rows: list[dict[str, str]], t: str, zs: list[str]) -> list[dict[str, str]]:
    return [next(r for r in rows if r["t"] == t and r["z"] == z) for z in zs]


def joined(rows: list[dict[str, str]], col: str) -> str:
    """One value when every altitude has it, else each altitude's, as the tables write them."""
    vals = [r[col] for r in rows]
    return vals[0] if len(set(vals)) == 1 else " / ".join(vals)


def air(rows: list[dict[str, str]]) -> str:
    zs = ["1.3", "1.4", "2.4", "3.8"]
    labels = {"0.00": "{lst} (sunrise, t = 0)"}
    notes = {("4.50", "1.3"): "mixed", ("7.29", "2.4"): "mixed, free {T_free}"}  # where the mixed layer shows
    lines = ["| LST [h] | " + " | ".join(f"{z} km" for z in zs) + " |", "|---|---|---|---|---|"]
    for t in ["0.00", "3.00", "4.50", "7.29", "10.00", "19.25"]:
        cells = []
        for r in at(rows, t, zs):
            note = "free" if r["T"] == r["T_free"] else notes.get((t, r["z"]), "")
            cells.append(r["T"] + (f" ({note.format(**r)})" if note else ""))
        lines.append(f"| {labels.get(t, '{lst}').format(lst=at(rows, t, zs)[0]['lst'])} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def earth(rows: list[dict[str, str]]) -> str:
    lines = ["| t [h] | LST [h] | zenith [deg] | z [km] | beam | diffuse | up (sol) | IR up | IR down |",
             "|---|---|---|---|---|---|---|---|---|"]
    for t in ["0.00", "3.00", "7.29", "19.25"]:
        rs = at(rows, t, ["1.3", "2.4", "3.8"])
        cols = ["lst", "zenith", "z", "beam", "diffuse", "sol_up", "ir_up", "ir_down"]
        lines.append(f"| {float(t):g} | " + " | ".join(joined(rs, c) for c in cols) + " |")
    return "\n".join(lines)


def venus(rows: list[dict[str, str]]) -> str:
    zs = ["52.0", "55.0", "58.0", "62.0"]
    by_lst = {r["lst"]: r["t"] for r in rows}

    def row(label: str, rs: list[dict[str, str]]) -> str:
        for r in rs:
            r["km"], r["wind_east"] = f"{float(r['z']):g}", r["wind"].split("/")[0]
        return f"| {label} | " + " | ".join(joined(rs, c) for c in
                                           ["km", "diffuse", "sol_up", "ir_up", "ir_down", "wind_east"]) + " |"

    night = at(rows, by_lst["18.00"], zs)
    return "\n".join([
        "| LST | z [km] | down | up | IR up | IR down | wind E [m/s] |",
        "|---|---|---|---|---|---|---|",
        row("12 h", at(rows, by_lst["12.00"], zs)),
        row("10 h", at(rows, by_lst["10.00"], ["55.0"])),
        f"| 18 h to 6 h | any | {joined(night, 'diffuse')} | {joined(night, 'sol_up')} | as at noon | as at noon | |",
    ])


def environment(root: pathlib.Path) -> dict[str, str]:
    planets = table(root)
    return {"environment-air": air(planets["Earth"]), "environment-earth": earth(planets["Earth"]),
            "environment-venus": venus(planets["Venus"])}
