#!/usr/bin/env python3
"""aerobot.fmu against a trivial FMU, both driven by fmpy (docs/requirements.md section 7: "driven by
fmpy, a simulation of the FMU is nearly as fast as the same number of steps of a trivial
FMU").

The trivial FMU is the fmi2 layer's test model (a first-order lag, one exp per step),
packaged by `cargo run -p fmu-build --example trivial_fmu`; both FMUs go through the same
FMI layer, so the difference is the aerobot's physics. See benches/README.md.

Part 1, the loop a master runs, with fmpy's FMU2Slave: per communication step of 1 s a
doStep and one getReal of 10 outputs ("get"), and the same with a setReal of one input
before it whose value changes every step ("set+get": the aerobot must then restart its
integrator from the communication point). Every FMU is instantiated and initialized once,
then advanced --warmup steps untimed (the aerobot's ascent: the comparison is about
cruise), then timed in rounds of --steps steps, interleaved A, B, C, D, A, B, ... so that a
noisy neighbour hits all cases alike. Printed: median time per step over the rounds for
each case and the ratio aerobot/trivial, both of the medians and the median of the
per-round ratios (each taken side by side), in wall-clock time and in the CPU time of the
process (the steadier one on a loaded machine).

Part 2, `fmpy.simulate_fmu` of the default 2-hour flight (7200 steps of 1 s) for both FMUs
(the aerobot twice: recording all its outputs, fmpy's default, and only 3 like the
trivial FMU), interleaved, from the extracted FMU directories (extraction is not timed; XML parsing,
validation, instantiation, initialization, the steps and the recording are). The
aerobot's instantiation + initialization (which builds the shape table) is timed on its
own as well, since it dominates a run this short.

Usage: benches/fmpy_overhead.py [--aerobot <target>/fmu/aerobot.fmu]
       [--trivial <target>/bench/trivial.fmu] [--steps 2000] [--rounds 7] [--warmup 3600]
       [--sim-rounds 5]
"""

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import time

import fmpy
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
# Where fmu-build writes the FMUs: <target>/fmu, <target> = $CARGO_TARGET_DIR or target/.
_TARGET = os.environ.get("CARGO_TARGET_DIR")
FMU_DIR = os.path.join(os.path.abspath(_TARGET) if _TARGET else os.path.join(ROOT, "target"), "fmu")

# The ~10 outputs a master reads every step.
AEROBOT_OUTPUTS = ["z", "v_z", "lat", "lon", "T_ZP", "T_SP", "m_ZP", "m_SP", "dP_SP", "free_lift"]
# The lag has fewer Real variables; 10 Real value references all the same (y twice via
# its alias, then parameters and the constant), so that getReal moves as many values.
TRIVIAL_OUTPUTS = ["y", "y_out_alias", "k", "tau", "u", "y_limit", "panic_at", "x0", "c3", "y_start"]
# The input a "set+get" master writes every step, and its base value.
AEROBOT_INPUT = ("E_solar_direct", 800.0)
TRIVIAL_INPUT = ("u", 0.5)


class Case:
    """One FMU instance and the loop that drives it."""

    def __init__(self, label, unzipped, outputs, set_input):
        self.label = label
        md = read_model_description(unzipped, validate=False)
        vrs = {v.name: v.valueReference for v in md.modelVariables}
        self.out_vrs = [vrs[n] for n in outputs]
        self.in_vr = [vrs[set_input[0]]] if set_input else None
        self.in_base = set_input[1] if set_input else None
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipped,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=label.replace(" ", "_"),
        )
        t0, c0 = time.perf_counter(), time.process_time()
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.init_seconds = time.perf_counter() - t0
        self.init_cpu = time.process_time() - c0
        self.t = 0.0
        self.k = 0

    def run(self, n, dt=1.0):
        """n communication steps; returns (wall time, CPU time of this process) in seconds."""
        fmu, out_vrs, in_vr = self.fmu, self.out_vrs, self.in_vr
        t, k = self.t, self.k
        start, cpu = time.perf_counter(), time.process_time()
        if in_vr is None:
            for _ in range(n):
                fmu.doStep(t, dt)
                t += dt
                fmu.getReal(out_vrs)
        else:
            base = self.in_base
            for _ in range(n):
                k += 1
                # A small drift (0.001 per step, at most 1): a changed value every step,
                # within range and physically harmless for both models.
                fmu.setReal(in_vr, [base + 0.001 * (k % 1000)])
                fmu.doStep(t, dt)
                t += dt
                fmu.getReal(out_vrs)
        elapsed = (time.perf_counter() - start, time.process_time() - cpu)
        self.t, self.k = t, k
        return elapsed

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def us(seconds):
    return f"{seconds * 1e6:8.2f} us"


def summary(per_step, cases, clock):
    """Medians per step of one clock (index 0 wall, 1 CPU), and the aerobot/trivial ratios."""
    name = ["wall", "CPU"][clock]
    print(f"  {name} time: median per step over the rounds (min .. max):")
    for c in cases:
        v = [x[clock] for x in per_step[c.label]]
        print(f"    {c.label:16s} {us(statistics.median(v))}   ({us(min(v)).strip()} .. {us(max(v)).strip()})")
    for mode in ["get", "set+get"]:
        a = [x[clock] for x in per_step[f"aerobot {mode}"]]
        b = [x[clock] for x in per_step[f"trivial {mode}"]]
        ratios = [x / y for x, y in zip(a, b)]
        extra = statistics.median(a) - statistics.median(b)
        print(f"    {mode:8s} aerobot/trivial: ratio of medians {statistics.median(a) / statistics.median(b):.2f}, "
              f"median of per-round ratios {statistics.median(ratios):.2f} "
              f"({min(ratios):.2f} .. {max(ratios):.2f}); aerobot {us(extra).strip()} more per step")


def part1(dirs, args):
    print(f"== Part 1: FMU2Slave loop, {args.rounds} interleaved rounds of {args.steps} doSteps "
          f"of 1 s after {args.warmup} untimed steps ==")
    cases = [
        Case("trivial get", dirs["trivial"], TRIVIAL_OUTPUTS, None),
        Case("aerobot get", dirs["aerobot"], AEROBOT_OUTPUTS, None),
        Case("trivial set+get", dirs["trivial"], TRIVIAL_OUTPUTS, TRIVIAL_INPUT),
        Case("aerobot set+get", dirs["aerobot"], AEROBOT_OUTPUTS, AEROBOT_INPUT),
    ]
    if args.only:
        cases = [c for c in cases if c.label == args.only]
        if not cases:
            sys.exit(f"--only {args.only}: no such case")
    for c in cases:
        print(f"  {c.label:16s} instantiate + initialize: {c.init_seconds * 1e3:9.2f} ms wall, "
              f"{c.init_cpu * 1e3:9.2f} ms CPU")
    if args.warmup > 0:
        print(f"  warm-up, the first {args.warmup} steps (one pass, not interleaved):")
        for c in cases:
            wall, cpu = c.run(args.warmup)
            print(f"    {c.label:16s} {us(wall / args.warmup)} wall, {us(cpu / args.warmup)} CPU per step")
    if args.rounds == 0 or args.steps == 0:
        return
    per_step = {c.label: [] for c in cases}
    for _ in range(args.rounds):
        for c in cases:
            wall, cpu = c.run(args.steps)
            per_step[c.label].append((wall / args.steps, cpu / args.steps))
    if len(cases) == 4:
        summary(per_step, cases, 0)
        summary(per_step, cases, 1)
    for c in cases:
        c.close()


def part2(dirs, args):
    print(f"== Part 2: fmpy.simulate_fmu, 7200 steps of 1 s (stop time 7200 s), "
          f"{args.sim_rounds} interleaved rounds ==")
    mds = {k: read_model_description(d) for k, d in dirs.items()}
    # name -> (directory, outputs to record: None = all, fmpy's default)
    runs = {"aerobot": (dirs["aerobot"], None), "aerobot3": (dirs["aerobot"], AEROBOT_OUTPUTS[:3]),
            "trivial": (dirs["trivial"], None)}
    times = {k: [] for k in runs}
    init = []
    for _ in range(args.sim_rounds):
        for k, (d, output) in runs.items():
            md = mds["trivial" if k == "trivial" else "aerobot"]
            start, cpu = time.perf_counter(), time.process_time()
            r = fmpy.simulate_fmu(d, start_time=0.0, stop_time=7200.0, step_size=1.0,
                                  output_interval=1.0, model_description=md, output=output)
            times[k].append((time.perf_counter() - start, time.process_time() - cpu))
            assert len(r) == 7201, (k, len(r))
        init.append(Case("aerobot init", dirs["aerobot"], AEROBOT_OUTPUTS, None))
        init[-1].close()
    all_out = {k: len([v for v in md.modelVariables if v.causality == "output" and v.type != "String"])
               for k, md in mds.items()}
    n_out = {"aerobot": all_out["aerobot"], "aerobot3": 3, "trivial": all_out["trivial"]}
    for clock, name in [(0, "wall"), (1, "CPU")]:
        med = {k: statistics.median([x[clock] for x in v]) for k, v in times.items()}
        print(f"  {name} time:")
        for k in runs:
            v = [x[clock] for x in times[k]]
            print(f"    {k:8s} simulate_fmu median {med[k] * 1e3:9.1f} ms  "
                  f"({min(v) * 1e3:.1f} .. {max(v) * 1e3:.1f}), records {n_out[k]} outputs per step")
        init_s = statistics.median([[c.init_seconds, c.init_cpu][clock] for c in init])
        print(f"    aerobot instantiate + initialize alone (FMU2Slave, median of {len(init)}): "
              f"{init_s * 1e3:.1f} ms")
        for k in ["aerobot", "aerobot3"]:
            ratios = [a[clock] / b[clock] for a, b in zip(times[k], times["trivial"])]
            less = med[k] - init_s
            print(f"    {k:8s}/trivial: ratio of medians {med[k] / med['trivial']:.2f}, "
                  f"median of per-round ratios {statistics.median(ratios):.2f}; less the initialization: "
                  f"{less * 1e3:.1f} ms, {less / med['trivial']:.2f} x trivial")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--aerobot", default=os.path.join(FMU_DIR, "aerobot.fmu"))
    ap.add_argument("--trivial", default=os.path.join(os.path.dirname(FMU_DIR), "bench", "trivial.fmu"))
    ap.add_argument("--steps", type=int, default=2000, help="doSteps per round (part 1)")
    ap.add_argument("--rounds", type=int, default=7, help="interleaved rounds (part 1)")
    ap.add_argument("--warmup", type=int, default=3600, help="untimed doSteps before the rounds")
    ap.add_argument("--sim-rounds", type=int, default=5, help="interleaved simulate_fmu runs (part 2)")
    ap.add_argument("--skip-simulate", action="store_true", help="part 1 only")
    ap.add_argument("--only", help="part 1 with this case only (e.g. 'aerobot get'), no summary; "
                    "for instruction counts, see benches/callgrind.sh")
    args = ap.parse_args()
    for path in (args.aerobot, args.trivial):
        if not os.path.isfile(path):
            sys.exit(f"{path}: not found (see benches/README.md for how to build it)")
    print(f"python {sys.version.split()[0]}, fmpy {fmpy.__version__}, {os.cpu_count()} CPUs, "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    tmp = tempfile.mkdtemp(prefix="fmpy_overhead_")
    try:
        dirs = {k: fmpy.extract(p, os.path.join(tmp, k)) for k, p in
                [("aerobot", args.aerobot), ("trivial", args.trivial)]}
        part1(dirs, args)
        if not args.skip_simulate:
            part2(dirs, args)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
