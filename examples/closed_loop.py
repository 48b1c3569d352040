"""Closed loop: the altitude-hold controller holding a sequence of target altitudes.

aerobot_fmu.fly_targets, a plain fmpy master loop over target/fmu/aerobot(-venus).fmu and target/fmu/controller.fmu
(and target/fmu/environment.fmu with --environment): Gauss-Seidel coupling, each
communication step reads the aerobot's z and dP_SP at t, gives them and the target to the
controller, gives its commands to the aerobot, then steps every FMU from t to t + h.
The controller's parameters and the aerobot's are those of the SSP system of the same
flight (target/ssp/<flight>-hold.ssp or -closed-loop.ssp), read from its SSD, so the loop
and the SSP masters fly the same system.

Writes <out>.csv (time, target, every connector) and <out>.png (altitude with the target
and the deadband, SP gauge, commands).

    python examples/closed_loop.py --flight nevada|venus [--environment] [--out out/closed-loop-nevada]
"""

import argparse
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src" / "python"))  # this checkout's package
from aerobot_fmu import fly_targets, plots, read_system  # noqa: E402
from aerobot_fmu.masters import CLOSED_LOOP_FLIGHTS, CLOSED_LOOP_RECORD  # noqa: E402
from aerobot_fmu.system import component_value  # noqa: E402

# The recorded connectors, with the flags that mark a landing and the burst.
RECORD = CLOSED_LOOP_RECORD + ("aerobot.on_ground", "aerobot.sp_burst")
FLIGHTS = CLOSED_LOOP_FLIGHTS


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--flight", choices=sorted(FLIGHTS), default="nevada")
    ap.add_argument("--environment", action="store_true", help="fly <flight>-closed-loop.ssp (with environment.fmu)")
    ap.add_argument("--ssp", help="the SSP file (default target/ssp/<flight>-hold.ssp or -closed-loop.ssp)")
    ap.add_argument("--stop", type=float)
    ap.add_argument("--targets", help="the target sequence as t:z pairs [s:m], e.g. 0:1800,7200:2300 "
                    "(default: the flight's own)")
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    f = dict(FLIGHTS[a.flight])
    if a.targets:
        f["targets"] = [tuple(float(x) for x in pair.split(":")) for pair in a.targets.split(",")]
    ssp = a.ssp or f"target/ssp/{a.flight}-{'closed-loop' if a.environment else 'hold'}.ssp"
    out = pathlib.Path(a.out or f"out/closed-loop-{a.flight}")
    out.parent.mkdir(parents=True, exist_ok=True)
    r = fly_targets(ssp, f["targets"], a.stop or f["stop"], f["step"], RECORD)
    np.savetxt(str(out) + ".csv", r, delimiter=",", header=",".join(r.dtype.names), comments="")
    deadband = read_system(ssp)[0]["controller"].bindings["deadband"][1]
    title = f"{pathlib.Path(ssp).name}: closed loop, {f['step']:g} s steps (Gauss-Seidel)"
    plots.closed_loop(r, deadband, component_value(ssp, "aerobot", "dP_SP_max"), title, str(out) + ".png")
    for (t0, zt), t1 in zip(f["targets"], [t for t, _ in f["targets"][1:]] + [r["time"][-1]]):
        m = (r["time"] >= t0 + 0.5 * (t1 - t0)) & (r["time"] <= t1)
        print(f"target {zt:.0f} m from {t0:.0f} s: last half z {r['aerobot.z'][m].min():.0f}..{r['aerobot.z'][m].max():.0f} m")
    print(f"wrote {out}.csv, {out}.png")


if __name__ == "__main__":
    sys.exit(main())
