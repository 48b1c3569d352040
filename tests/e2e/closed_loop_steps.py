"""The closed loop's deviation from each target after settling, per communication step and
master: the measurements behind the controller's rate filter (docs/controller.md, "Step
size and coupling"). Not a test (slow); a measurement:

    .venv/bin/python tests/e2e/closed_loop_steps.py [--ssp-dir target/ssp] [--flight venus]
        [--kind closed-loop] [--steps 30,60,120] [--set rate_time_constant=0]

For each step it flies the flight's target sequence (aerobot_fmu's CLOSED_LOOP_FLIGHTS) with
the plain fmpy loop (Gauss-Seidel) and libcosim (Jacobi) and prints, per target, the
largest |z - target| over the last half of its interval and the number of transfers
(vent or pump) started there. --set overrides controller parameters in both masters.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent), str(HERE.parents[1] / "src" / "python")]
import test_system  # noqa: E402
from aerobot_fmu import fly_targets  # noqa: E402
from aerobot_fmu.masters import CLOSED_LOOP_FLIGHTS as FLIGHTS  # noqa: E402


def settled(t, targets, stop):
    ends = [t0 for t0, _ in targets[1:]] + [stop]
    return [((t >= t0 + test_system.SETTLE * (t1 - t0)) & (t <= t1), zt) for (t0, zt), t1 in zip(targets, ends)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ssp-dir", default=str(test_system.SSP_DIR))
    ap.add_argument("--flight", choices=sorted(FLIGHTS), default="venus")
    ap.add_argument("--kind", choices=["hold", "closed-loop"], default="closed-loop")
    ap.add_argument("--steps", default="30,60,120")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    a = ap.parse_args(argv)
    over = {}
    for kv in a.set:
        name, _, value = kv.partition("=")
        try:
            over[name] = float(value)
        except ValueError:
            ap.error(f"--set {kv!r}: expected NAME=NUMBER")
    f = FLIGHTS[a.flight]
    path = Path(a.ssp_dir) / f"{a.flight}-{a.kind}.ssp"
    for step in (float(s) for s in a.steps.split(",")):
        r = fly_targets(path, f["targets"], f["stop"], step, overrides={"controller": over})
        t_c, z_c, mode_c = test_system.cosim_ssp(path, f["stop"], step, targets=f["targets"], controller=over,
                                                 record_mode=True)
        for what, t, z, mode in (("plain loop", r["time"], r["aerobot.z"], r["controller.mode"]),
                                 ("libcosim", t_c, z_c, mode_c)):
            cells = []
            for m, zt in settled(t, f["targets"], f["stop"]):
                starts = int(np.sum((mode[m][1:] != 0) & (mode[m][1:] != mode[m][:-1])))
                cells.append(f"{zt / 1000:g} km: {np.max(np.abs(z[m] - zt)):.0f} m, {starts} transfers")
            print(f"{a.flight}-{a.kind} {what} {step:g} s: " + "; ".join(cells), flush=True)


if __name__ == "__main__":
    main()
