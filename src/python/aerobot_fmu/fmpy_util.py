"""Small reads of a model description."""

from __future__ import annotations

from typing import Any

from fmpy import read_model_description


def start_value(fmu: Any, name: str) -> float | None:
    """The start value of variable `name` of an FMU, as a float (None if it has none)."""
    for v in read_model_description(str(fmu)).modelVariables:
        if v.name == name and v.start is not None:
            return float(v.start)
    return None


def guid(fmu: Any) -> str:
    """The FMU's GUID."""
    return read_model_description(str(fmu)).guid
