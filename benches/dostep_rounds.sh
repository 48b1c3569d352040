#!/usr/bin/env bash
# Timed doSteps of two builds of the aerobot FMU side by side (docs/performance.md, "Through
# the C ABI"): in each round, for each case, `dostep_timing` (median of 5 runs) of
# build A, then of build B, so that both see the same load. Prints one line per round, case
# and build: the medians in microseconds per step of held, held+get, change, change+get.
#
# Usage: benches/dostep_rounds.sh A_DIR B_DIR [A_VENUS_DIR B_VENUS_DIR]
#   *_DIR: extracted aerobot.fmu (unzip -d); *_VENUS_DIR: extracted aerobot-venus.fmu.
#   ROUNDS (7). Builds benches/dostep_timing.c into a temporary directory.
# Cases: Nevada with environment = inputs (2) and builtin (1); Venus with inputs.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# == 2 || $# == 4 ]] || { sed -n '2,10p' "$0" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cc -O2 -o "$tmp/dostep_timing" benches/dostep_timing.c -ldl
guid() { sed -n 's/.*guid="\([^"]*\)".*/\1/p' "$1/modelDescription.xml" | head -1; }
medians() { awk '/median/ { for (i = 1; i <= NF; i++) if ($i == "median") printf " %s", $(i + 1) }'; }
run() { # dir environment [resources]
    local dir=$1 env=$2
    if [[ $# == 3 ]]; then
        FMU_RESOURCES="file://$(cd "$dir" && pwd)/resources" "$tmp/dostep_timing" "$dir/binaries/linux64/aerobot.so" "$(guid "$dir")" "$env" 5
    else
        "$tmp/dostep_timing" "$dir/binaries/linux64/aerobot.so" "$(guid "$dir")" "$env" 5
    fi | medians
}
for r in $(seq 1 "${ROUNDS:-7}"); do
    echo "# round $r $(date -u +%T) load $(cut -d' ' -f1 /proc/loadavg)"
    for env in 2 1; do
        name=$([[ $env == 2 ]] && echo nevada-inputs || echo nevada-builtin)
        echo "$r $name A$(run "$1" $env)"
        echo "$r $name B$(run "$2" $env)"
    done
    if [[ $# == 4 ]]; then
        echo "$r venus-inputs A$(run "$3" 2 venus)"
        echo "$r venus-inputs B$(run "$4" 2 venus)"
    fi
done
