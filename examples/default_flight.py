"""The default flight: the Nevada prototype released from 1300 m with 0.42 kg free lift.

Runs target/fmu/aerobot.fmu with fmpy for its default experiment (two hours, no inputs
given) and writes a CSV of every output and a PNG of altitude, SP pressure and the node
temperatures.

    python examples/default_flight.py [--fmu target/fmu/aerobot.fmu] [--out out/default-flight]
"""

import argparse
import pathlib
import sys

from fmpy import read_model_description, simulate_fmu
from fmpy.util import write_csv

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src" / "python"))  # this checkout's package
from aerobot_fmu import plots  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default="target/fmu/aerobot.fmu")
    ap.add_argument("--out", default="out/default-flight")
    args = ap.parse_args()

    md = read_model_description(args.fmu)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    res = simulate_fmu(args.fmu, output=outputs)

    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(str(out.with_suffix(".csv")), res)

    title = f"{md.modelName}: default flight ({float(md.defaultExperiment.stopTime):g} s)"
    plots.default_flight(res, title, out.with_suffix(".png"), plots.fmu_rating(args.fmu))
    z = res["z"]
    print(f"wrote {out.with_suffix('.csv')} and {out.with_suffix('.png')}: "
          f"launch {z[0]:.0f} m, max {z.max():.0f} m, final {z[-1]:.0f} m")


if __name__ == "__main__":
    main()
