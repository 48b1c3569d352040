#!/usr/bin/env bash
# Instruction counts (valgrind --tool=callgrind), which repeat on a shared, noisy machine
# where timings do not. See benches/README.md.
#
# 1. The model alone: 1000 cruise do_steps of 1 s (src/aerobot/physics/benches/cruise_profile.rs),
#    inputs unchanged and an input changing every step, each without and with reading the
#    outputs after every step; instructions per step.
# 2. The FMU driven by fmpy (benches/fmpy_overhead.py --only CASE): the same Python process
#    run with 0 and with N timed steps after the same warm-up; the difference over N is the
#    instructions per master-loop step (Python + fmpy + FMI layer + model), per case.
#
# Usage: benches/callgrind.sh [model|fmu|all] (default all). Needs valgrind; FMUs as in
# benches/README.md. CARGO_TARGET_DIR is honoured (default target/).
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
python=${PYTHON:-.venv/bin/python}
command -v valgrind >/dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

collected() { # the instruction count of a callgrind run's log
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$1"
}

if [[ $what == model || $what == all ]]; then
    bin=$(cargo bench -p aerobot-physics --bench cruise_profile --no-run --message-format=json 2>/dev/null |
        sed -n 's/.*"executable":"\([^"]*cruise_profile[^"]*\)".*/\1/p' | tail -1)
    [[ -x $bin ]] || { echo "cannot build the cruise_profile bench" >&2; exit 1; }
    echo "== model: 1000 cruise do_steps of 1 s (Nevada, after 1 h), instructions per step =="
    for mode in same drift same+get drift+get; do
        valgrind --tool=callgrind --toggle-collect='*cruise_profile::measured*' \
            --callgrind-out-file="$tmp/model.$mode" "$bin" 1000 1 "$mode" >"$tmp/out" 2>"$tmp/log"
        n=$(collected "$tmp/log")
        printf '  %-6s %9d instructions per do_step   (%s)\n' "$mode" $((n / 1000)) "$(cat "$tmp/out")"
        # Where they go: the largest inclusive costs below do_step.
        callgrind_annotate --inclusive=yes "$tmp/model.$mode" 2>/dev/null |
            grep -E 'Ctx::evaluate|compute_outputs|Dopri5.*step|ShapeModel::eval |heat_flows|write_inputs|pow@@' |
            sed -E 's/ \[.*//; s/\?\?\?://; s/^ */    /' | head -8
    done
fi

if [[ $what == fmu || $what == all ]]; then
    steps=${STEPS:-2000}
    echo "== FMU via fmpy FMU2Slave: instructions per master-loop step (doStep + getReal of 10, 1 s steps, after 3600 steps) =="
    declare -A per
    for case in "trivial get" "aerobot get" "trivial set+get" "aerobot set+get"; do
        counts=()
        for n in 0 "$steps"; do
            PYTHONHASHSEED=0 valgrind --tool=callgrind --callgrind-out-file="$tmp/fmu.out" \
                "$python" benches/fmpy_overhead.py --skip-simulate --only "$case" --warmup 3600 \
                --rounds 1 --steps "$n" >/dev/null 2>"$tmp/log"
            counts+=("$(collected "$tmp/log")")
        done
        per[$case]=$(((counts[1] - counts[0]) / steps))
        printf '  %-16s %9d instructions per step\n' "$case" "${per[$case]}"
    done
    for mode in get set+get; do
        awk -v a="${per[aerobot $mode]}" -v b="${per[trivial $mode]}" -v m="$mode" \
            'BEGIN { printf "  %-8s aerobot/trivial: %.2f\n", m, a / b }'
    done
fi
