"""Sensitivity of the Nevada flight's float altitude to each uncertain parameter (tornado chart).

One-at-a-time finite differences over runs of target/fmu/aerobot.fmu: every parameter of
aerobot_fmu.runner.UNCERTAIN (the Monte Carlo's, examples/README.md) is set to its value one
standard deviation below and above the FMU's start value, the others held at theirs; plus
the air temperature offset T_offset +-3 K, because the paper found the altitude profile
"markedly changed if the temperature-altitude spline fit varies by even 2-3 degC"
(Section IV): the helium's buoyancy follows the gas temperature, and the gases track the
air within their thermal time constant, so a few kelvin of temperature error is a
parameter like any other here.

For each parameter: the float altitude (mean of the last 30 min) and the ceiling at the
low and high value, the swings against the nominal flight, and the central-difference
derivative d(float altitude)/d(parameter) over that +-1 sd interval. Writes DIR/sensitivity.csv
and DIR/tornado.png (bars sorted by total swing).

    python examples/sensitivity.py [--out out/sensitivity] [--fmu target/fmu/aerobot.fmu]
"""

import argparse
import csv
import math
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src" / "python"))  # this checkout's package
from aerobot_fmu import campaigns, plots  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default="target/fmu/aerobot.fmu")
    ap.add_argument("--out", default="out/sensitivity")
    ap.add_argument("--hours", type=float, default=2.0, help="flight duration [h]")
    ap.add_argument("--step", type=float, default=10.0, help="communication step [s]")
    args = ap.parse_args()
    for name in ("hours", "step"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            ap.error(f"--{name} must be a positive number, got {v}")
    if not pathlib.Path(args.fmu).is_file():
        ap.error(f"--fmu {args.fmu}: no such file (build it: cargo run --release -p fmu-build)")

    stop = args.hours * 3600.0
    tic = time.perf_counter()
    base, rows = campaigns.sensitivity(args.fmu, stop, args.step)
    wall = time.perf_counter() - tic

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cols = campaigns.SENSITIVITY_COLUMNS
    with open(out / "sensitivity.csv", "w", newline="") as f:
        f.write(f"# nominal flight: float altitude {base['float_alt_m']:.3f} m, ceiling "
                f"{base['ceiling_m']:.3f} m ({args.hours:g} h, {args.step:g} s steps)\n")
        w = csv.DictWriter(f, fieldnames=cols, restval="")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    plots.tornado(out / "tornado.png", rows, base, args.hours)

    print(f"{1 + 2 * len(rows)} FMU runs in {wall:.1f} s; nominal float altitude "
          f"{base['float_alt_m']:.0f} m")
    for r in sorted(rows, key=campaigns.swing, reverse=True):
        if r["status"] != "ok":
            print(f"  {r['parameter']:17s} {r['status']}")
            continue
        print(f"  {r['parameter']:17s} {r['low']:.4g} .. {r['high']:.4g} {r['unit']:3s}: "
              f"{r['dz_float_low_m']:+7.0f} / {r['dz_float_high_m']:+7.0f} m  "
              f"(d z_float/d p = {r['dz_float_dp']:.4g} m/{r['unit']})")
    print(f"wrote {out / 'sensitivity.csv'}, {out / 'tornado.png'}")


if __name__ == "__main__":
    main()
