"""A complete input signal for fmpy's simulate_fmu.

fmpy warns once for every input of the model that the `input` array has no column for
("missing input"). `input_signals` gives every input a column: its start value from the
model description, replaced by the columns the caller sets.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
from fmpy import read_model_description

from .system import PathArg


def input_signals(fmu: PathArg, time: Sequence[float], **columns: Sequence[float]) -> np.ndarray:
    """A structured array with `time` and one float column per input of `fmu`: the
    columns given as keyword arguments (one value per time), every other input held at
    its start value. Raises ValueError for a name that is not an input."""
    md = read_model_description(str(fmu))
    inputs = {v.name: v for v in md.modelVariables if v.causality == "input"}
    unknown = sorted(set(columns) - set(inputs))
    if unknown:
        raise ValueError(f"{md.modelName} has no input {', '.join(map(repr, unknown))} "
                         f"(inputs: {', '.join(inputs)})")
    t = np.asarray(time, dtype=float)
    sig = np.empty(t.size, dtype=[("time", float)] + [(n, float) for n in inputs])
    sig["time"] = t
    for name, v in inputs.items():
        given: Mapping[str, Sequence[float]] = columns
        if name in given:
            col = np.asarray(given[name], dtype=float)
            if col.shape != t.shape:
                raise ValueError(f"{name}: {col.size} values for {t.size} times")
            sig[name] = col
        else:
            start = v.start if v.start is not None else 0.0
            sig[name] = float(start in (True, "true")) if v.type == "Boolean" else float(start)
    return sig
