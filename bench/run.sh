#!/usr/bin/env bash
# Times `coco query` (release build) and ProbLog 2 on the same programs and prints a table with the ratio.
#
# The programs: noisy-OR of k = 20, 40, 100 facts (`0.1::f1. ... q :- f1. q :- f2. ...`, written to a
# temporary folder, the same text runtime/benches/inference.rs builds) and bench/programs/graph_20_17.pl.
# Each tool runs each program once, as a fresh process (so the times include start-up: ProbLog's Python
# import, our binary's load), measured with the shell's clock. ProbLog is the `problog` command, or the
# Python API when only the module is importable; without either the ProbLog column says it was skipped.
# (The scratch venv of bench/scale.sh, /tmp/plvenv/bin/problog, is used when `problog` is not on the PATH.)
# bench/scale.sh is the larger table (grids, chains, noisy-OR, long disjunctions, time and peak memory).
#
#   bench/run.sh            # from the workspace root
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
cargo build --release -p coco-cli --bin coco >/dev/null 2>&1 || cargo build --release -p coco-cli --bin coco
coco="${CARGO_TARGET_DIR:-$root/target}/release/coco"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

for k in 20 40 100; do
    file="$work/noisy_or_$k.pl"
    : >"$file"
    for i in $(seq 1 "$k"); do echo "0.1::f$i." >>"$file"; done
    for i in $(seq 1 "$k"); do echo "q :- f$i." >>"$file"; done
    echo "query(q)." >>"$file"
done
programs=("$work/noisy_or_20.pl" "$work/noisy_or_40.pl" "$work/noisy_or_100.pl" "$root/bench/programs/graph_20_17.pl")

problog_bin="$(command -v problog || echo /tmp/plvenv/bin/problog)"
if [ -x "$problog_bin" ] && "$problog_bin" --version >/dev/null 2>&1; then
    problog_mode=cli
elif python3 -c "import problog" >/dev/null 2>&1; then
    problog_mode=api
else
    problog_mode=none
fi

run_problog() {
    case "$problog_mode" in
        cli) "$problog_bin" "$1" ;;
        api) python3 -c "import sys
from problog.program import PrologString
from problog import get_evaluatable
get_evaluatable().create_from(PrologString(open(sys.argv[1]).read())).evaluate()" "$1" ;;
    esac
}

# Seconds (with milliseconds) that the command takes; its output is discarded.
seconds() {
    local start end
    start=$(date +%s.%N)
    "$@" >/dev/null
    end=$(date +%s.%N)
    echo "$start $end" | awk '{ printf "%.3f", $2 - $1 }'
}

printf '%-20s %12s %12s %10s\n' program "coco (s)" "problog (s)" ratio
for file in "${programs[@]}"; do
    name="$(basename "$file" .pl)"
    ours=$(seconds "$coco" query "$file")
    if [ "$problog_mode" = none ]; then
        printf '%-20s %12s %12s %10s\n' "$name" "$ours" "skipped" "-"
        continue
    fi
    theirs=$(seconds run_problog "$file")
    ratio=$(echo "$theirs $ours" | awk '{ if ($2 > 0) printf "%.1fx", $1 / $2; else print "-" }')
    printf '%-20s %12s %12s %10s\n' "$name" "$ours" "$theirs" "$ratio"
done
if [ "$problog_mode" = none ]; then
    echo "ProbLog not installed, skipped (pip install problog)"
fi
