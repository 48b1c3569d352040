"""docs/system.md's numbers from running the SSP systems in the masters (scripts/docs):
each system's default experiment in libcosim, and the
closed loops again with a binding added on the environment, as tests/e2e/test_masters.py
runs them (its tests/e2e/master_run.py)."""

from __future__ import annotations

import importlib.util
import pathlib
import tempfile

import aerobot_fmu

SYSTEMS = ["nevada-hold", "nevada-closed-loop", "venus-hold", "venus-closed-loop"]
BINDINGS = {"nevada-closed-loop": "environment.ground_albedo=0.9",
            "venus-closed-loop": "environment.local_solar_time0=12"}


def _master_run():
    # the tests' libcosim run and copy-with-bindings of an SSP: the docs run as they do
    path = pathlib.Path(__file__).resolve().parents[1] / "tests" / "e2e" / "master_run.py"
    spec = importlib.util.spec_from_file_location("master_run", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


MASTER_RUN = _master_run()


def libcosim_z(ssp: pathlib.Path) -> tuple[float, float]:
    """The aerobot's altitude at the end of the default experiment and its highest, in libcosim
    (the tests' loop, which reads z alone: a third of simulate_system's time)."""
    start, stop = aerobot_fmu.experiment(ssp)
    return MASTER_RUN.libcosim(ssp, start, stop, aerobot_fmu.step_size(ssp))


def masters(fmu_dir: pathlib.Path) -> dict[str, str]:
    ssp_dir = fmu_dir.parent / "ssp"
    runs = {name: libcosim_z(ssp_dir / f"{name}.ssp") for name in SYSTEMS}
    bound = {}
    with tempfile.TemporaryDirectory(prefix="aerobot-docs-ssp-") as tmp:
        for name, binding in BINDINGS.items():
            bound[name] = libcosim_z(MASTER_RUN.with_bindings(ssp_dir / f"{name}.ssp", [binding], tmp))
    ends = ", ".join(f"{name} {z:.3f} m" for name, (z, _) in runs.items())
    (na, nb), (va, vb) = ((runs[n][1], bound[n][1]) for n in BINDINGS)
    text = f"""\
The four systems run as delivered in libcosim and ecos with every binding applied and no \
word about one (`tests/e2e/test_masters.py`, each run in a process of its own so that the \
masters' own logs are read): libcosim takes the step and the start from the SSD, ecos is \
given the SSD's step and applies every component's parameter set by its one name in one \
call. The two agree to the bit at the end of each system's default experiment (measured: \
{ends}). A binding on the environment moves the aerobot in both: a ground albedo of 0.9 on \
nevada-closed-loop {'raises' if nb > na else 'lowers'} its highest altitude from {na:.1f} to {nb:.1f} m; a local \
noon start (`local_solar_time0 = 12`) on venus-closed-loop from {va:.1f} to {vb:.1f} m. What \
each master needs, and where the systems give it:"""
    return {"system-masters": text}
