"""Monte Carlo campaign of the Nevada flight on Dask: uncertain free lift, drag, convection, ZP optics.

Samples the uncertain parameters of aerobot_fmu.runner.UNCERTAIN (distributions justified in
examples/README.md) around the FMU's own start values, runs one flight of target/fmu/aerobot.fmu
per sample and writes

* DIR/summary.csv: one row per run: the sampled values, the ceiling (maximum altitude), the
  float altitude (mean altitude over the last 30 min of the flight), the maximum SP gauge
  pressure, `status` ("ok", "burst at t = <s> s: ..." when the SP burst ended the flight, or
  "failed: <the FMU's error message>"), and the worker process
  and its instantiation count (1 per worker: instances are reused with fmi2Reset);
* DIR/altitude_envelope.csv: min, 5/50/95 % and max altitude over the successful runs in time;
* DIR/summary.png: histograms of the samples and results, and the altitude envelopes;
* DIR/timing.json: runs, wall time and runs per second.

The engine is dask.distributed: an embedded LocalCluster (--workers, one thread each) by
default, or an existing cluster with --scheduler ADDRESS; a task runs --batch cases (default
10: a flight costs about 10 ms, as much as Dask's own work per task). The FMU travels to the workers as
bytes (scattered once), so they need not see the client's files; each worker process
extracts it once and keeps one instance. --serial runs the same cases in this process
instead (the throughput baseline). A run that fails is a row with its error, never a crash
of the campaign; --inject-failure K gives run K an impossible free lift to show that.

    python examples/monte_carlo.py --runs 200 --out out/mc [--scheduler tcp://HOST:PORT] [--seed 1]
"""

import argparse
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src" / "python"))  # this checkout's package
from aerobot_fmu import campaigns as mc  # noqa: E402
from aerobot_fmu import plots  # noqa: E402
from aerobot_fmu import runner as fr  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, required=True)
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--scheduler", help="address of an existing Dask scheduler")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fmu", default="target/fmu/aerobot.fmu")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    ap.add_argument("--batch", type=int, default=10,
                    help="runs per Dask task (a run costs about 10 ms, a task about as much)")
    ap.add_argument("--serial", action="store_true", help="run in this process, no Dask")
    ap.add_argument("--hours", type=float, default=2.0, help="flight duration [h]")
    ap.add_argument("--step", type=float, default=10.0, help="communication step [s]")
    ap.add_argument("--envelope-step", type=float, default=60.0,
                    help="time resolution of the altitude envelope [s]")
    ap.add_argument("--inject-failure", type=int, action="append", default=[], metavar="K",
                    help=f"give run K an impossible free lift ({mc.IMPOSSIBLE_FREE_LIFT:g} kg)")
    args = ap.parse_args()
    for name in ("runs", "workers", "batch"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be at least 1, got {getattr(args, name)}")
    for name in ("hours", "step", "envelope_step"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            ap.error(f"--{name.replace('_', '-')} must be a positive number, got {v}")
    if args.serial and args.scheduler:
        ap.error("--serial and --scheduler exclude each other")
    if not pathlib.Path(args.fmu).is_file():
        ap.error(f"--fmu {args.fmu}: no such file (build it: cargo run --release -p fmu-build)")

    stop_time = args.hours * 3600.0
    keep_every = max(1, int(round(args.envelope_step / args.step)))
    nominal = fr.nominal_values(args.fmu)
    try:
        cases = mc.make_cases(nominal, args.runs, args.seed, args.inject_failure)
    except ValueError as e:
        raise SystemExit(f"error: {e}")

    if args.serial:
        results, wall, startup, n_workers = mc.run_serial(cases, args.fmu, stop_time, args.step, keep_every)
    else:
        results, wall, startup, n_workers = mc.run_dask(cases, args.fmu, stop_time, args.step, keep_every,
                                                        batch=args.batch, scheduler=args.scheduler,
                                                        workers=args.workers)
    rows = [r for r, _ in results]
    z_runs = [z for _, z in results]
    t_keep = (np.arange(int(round(stop_time / args.step)) + 1) * args.step)[::keep_every]
    mode = ("serial" if args.serial else
            f"{'scheduler ' + args.scheduler if args.scheduler else 'LocalCluster'}, "
            f"{n_workers} workers")
    timing = {"mode": mode, "runs": len(rows), "batch": None if args.serial else args.batch, "wall_s": wall, "startup_s": startup,
              "runs_per_second": len(rows) / wall, "flight_s": stop_time, "step_s": args.step,
              "processes": len({r["pid"] for r in rows}),
              "instantiations": sum({r["pid"]: r["instantiations"] for r in rows}.values())}
    out = pathlib.Path(args.out)
    env = mc.write_monte_carlo(out, rows, z_runs, t_keep, timing)
    plots.monte_carlo(out / "summary.png", rows, env, t_keep, timing, list(fr.UNCERTAIN), plots.fmu_rating(args.fmu))
    failed = [r for r in rows if r["status"] != "ok"]
    burst = [r for r in failed if r["status"].startswith("burst")]
    fl = np.array([r["float_alt_m"] for r in rows if r["status"] == "ok"])
    print(f"{len(rows)} runs ({mode}) in {wall:.1f} s: {timing['runs_per_second']:.2f} runs/s "
          f"(+{startup:.1f} s cluster start); {len(failed) - len(burst)} failed, {len(burst)} burst; "
          f"{timing['instantiations']} instantiations in {timing['processes']} processes")
    if fl.size:
        print(f"float altitude: mean {fl.mean():.0f} m, 5-95 % {np.percentile(fl, 5):.0f}-"
              f"{np.percentile(fl, 95):.0f} m")
    for r in failed:
        print(f"run {r['run']}: {r['status']}")
    print(f"wrote {out / 'summary.csv'}, {out / 'summary.png'}")


if __name__ == "__main__":
    main()
