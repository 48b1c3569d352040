#!/usr/bin/env python3
"""The cost targets of docs/performance.md ("The targets side by side"), each printed with
its limit. Opt-in: not part of the test suite (timings are not asserted in tests).

1. A 2-hour `fmpy.simulate_fmu` of aerobot.fmu (defaults, 7200 steps of 1 s, one output
   recorded) against the trivial FMU, both from their .fmu files (extraction, loading,
   initialization and the steps all timed), in three interleaved pairs: the median of the
   per-pair ratios, limit 1.2, in wall and in process CPU time.
2. The native cruise doStep through the C ABI (benches/dostep_timing.c with PER_STEP=1:
   `environment = inputs`, 3600 untimed steps of 1 s into cruise, then each of the next 3600
   doSteps timed alone, the median over them; the median of --runs runs): inputs held,
   limit 0.3 us; one input changing every step, limit 1.0 us.

Usage: benches/targets.py [--aerobot <target>/fmu/aerobot.fmu] [--trivial <target>/bench/trivial.fmu]
       [--runs 3]   (the FMUs as in benches/README.md; needs a C compiler)
"""

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile

import fmpy

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
_TARGET = os.environ.get("CARGO_TARGET_DIR")
FMU_DIR = os.path.join(os.path.abspath(_TARGET) if _TARGET else os.path.join(ROOT, "target"), "fmu")


def verdict(value, limit):
    return "met" if value <= limit else "NOT met"


def simulate_pairs(aerobot, trivial, pairs=3):
    """Median aerobot/trivial ratio of interleaved simulate_fmu pairs, (wall, CPU)."""
    ratios = ([], [])
    for _ in range(pairs):
        took = []
        for path, output in [(aerobot, ["z"]), (trivial, ["y"])]:
            start, cpu = time.perf_counter(), time.process_time()
            r = fmpy.simulate_fmu(path, start_time=0.0, stop_time=7200.0, step_size=1.0,
                                  output_interval=1.0, output=output)
            took.append((time.perf_counter() - start, time.process_time() - cpu))
            assert len(r) == 7201, (path, len(r))
        for clock in (0, 1):
            ratios[clock].append(took[0][clock] / took[1][clock])
    return tuple(statistics.median(r) for r in ratios)


def native_medians(aerobot, runs, tmp):
    """Median doStep [us] held and changing, from dostep_timing with PER_STEP=1."""
    exe = os.path.join(tmp, "dostep_timing")
    subprocess.run(["cc", "-O2", "-o", exe, os.path.join(ROOT, "benches", "dostep_timing.c"), "-ldl"], check=True)
    unzipped = os.path.join(tmp, "aerobot")
    zipfile.ZipFile(aerobot).extractall(unzipped)
    with open(os.path.join(unzipped, "modelDescription.xml")) as f:
        guid = re.search(r'guid="([^"]*)"', f.read()).group(1)
    lib = os.path.join(unzipped, "binaries", "linux64", "aerobot.so")
    out = {}
    for case, name in [("0", "held"), ("2", "change")]:
        env = dict(os.environ, PER_STEP="1", CASE=case)
        text = subprocess.run([exe, lib, guid, "2", str(runs), "3600", "3600"], env=env, check=True,
                              capture_output=True, text=True).stdout
        out[name] = float(re.search(rf"^{name} .* median ([0-9.]+)", text, re.M).group(1))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--aerobot", default=os.path.join(FMU_DIR, "aerobot.fmu"))
    ap.add_argument("--trivial", default=os.path.join(os.path.dirname(FMU_DIR), "bench", "trivial.fmu"))
    ap.add_argument("--runs", type=int, default=3, help="dostep_timing runs (the median is taken)")
    args = ap.parse_args()
    for path in (args.aerobot, args.trivial):
        if not os.path.isfile(path):
            sys.exit(f"{path}: not found (see benches/README.md for how to build it)")
    print(f"fmpy {fmpy.__version__}, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    wall, cpu = simulate_pairs(args.aerobot, args.trivial)
    print(f"simulate_fmu 2 h, aerobot/trivial (median of 3 pairs): wall {wall:.2f}, CPU {cpu:.2f}; "
          f"limit 1.2: wall {verdict(wall, 1.2)}, CPU {verdict(cpu, 1.2)}")
    with tempfile.TemporaryDirectory(prefix="targets_") as tmp:
        us = native_medians(args.aerobot, args.runs, tmp)
    print(f"native cruise doStep, inputs held:       median {us['held']:.3f} us; limit 0.3 us: "
          f"{verdict(us['held'], 0.3)}")
    print(f"native cruise doStep, one input changing: median {us['change']:.3f} us; limit 1.0 us: "
          f"{verdict(us['change'], 1.0)}")


if __name__ == "__main__":
    main()
