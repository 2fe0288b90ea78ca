#!/usr/bin/env bash
# CoCo beside its peers on the same inputs, and how it scales: prints `measure | CoCo | peer | ratio`.
#
# 1. `cargo bench -p coco-eval --bench compare -- table` (runtime/eval/benches/compare.rs) measures the
#    testbed circuit over 90,000 and 1,440,000 cells, the discrete variant, the incremental
#    `Landscape::update` of velocity(z) and StaR Maps of 25..2,500 features, each beside its baseline
#    measured in the same process (the previous kernel, a full re-evaluation, one thread), and writes the
#    testbed StaR Map's columns for the peers.
#    Then `compare -- stages`: where the time of the 1.44 M-cell landscape goes, with the scheduler's
#    on-core and waiting times (how much of a figure was other processes' work) and one idle core's time
#    estimated from short runs. COMPARE_QUIET_WAIT=N waits up to N s for a quiet machine first.
# 2. Resin (pyresin), when importable by $RESIN_PYTHON (default /tmp/resinvenv/bin/python; make it with
#    `python3 -m venv /tmp/resinvenv && /tmp/resinvenv/bin/pip install pyresin numpy`), runs the same
#    constitution on those columns (bench/resin_testbed.py): `full_update`, the discrete variant, and its
#    reactive `update()` after a new velocity distribution.
# 3. ProbLog 2 ($PROBLOG_PYTHON, default /tmp/plvenv/bin/python with problog and pysdd) answers the
#    discrete testbed at one cell; CoCo's figure for it is compiling plus evaluating that cell.
# 4. ProMis ($PROMIS_PYTHON, default /tmp/promisvenv/bin/python; `pip install promis`, about 6 GB with
#    its CUDA torch wheels) samples the testbed's StaR Map (bench/promis_testbed.py) at the grids in
#    $COMPARE_PROMIS_GRIDS (default "50 100"; 300 x 300 takes minutes), beside two whole `coco eval`
#    processes of the same map and grid; the grid means of both fields are printed to show they agree.
# 5. The scaling table: grids 150..1200 (250 features) and 25..2,500 features (300 x 300), StaR Map and
#    landscape seconds and peak memory (GNU time), one fresh process per row.
#
# Every time is a median. The machine line (CPU, cores, load) is printed first: on a shared machine the
# load average says how far to trust the thread scaling. bench/README.md keeps the last table.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_INCREMENTAL=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# With COMPARE_QUIET_WAIT=N, wait up to N seconds for a quiet moment first: two consecutive 5-second
# windows in which the cores were at least 80% idle (/proc/stat), so that thread scaling can be judged.
idle_percent() {
    read -r _ u1 n1 s1 i1 w1 q1 sq1 st1 _ </proc/stat
    sleep 5
    read -r _ u2 n2 s2 i2 w2 q2 sq2 st2 _ </proc/stat
    busy=$(((u2 - u1) + (n2 - n1) + (s2 - s1) + (q2 - q1) + (sq2 - sq1) + (st2 - st1)))
    idle=$(((i2 - i1) + (w2 - w1)))
    echo $((100 * idle / (busy + idle + 1)))
}
if [ "${COMPARE_QUIET_WAIT:-0}" -gt 0 ]; then
    waited=0 quiet=0
    while [ "$waited" -lt "$COMPARE_QUIET_WAIT" ] && [ "$quiet" -lt 2 ]; do
        if [ "$(idle_percent)" -ge 80 ]; then quiet=$((quiet + 1)); else quiet=0; fi
        waited=$((waited + 5))
    done
    [ "$quiet" -ge 2 ] && echo "(waited ${waited} s for a quiet moment)" || echo "(no quiet moment within ${waited} s: running anyway)"
fi

cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//' || echo unknown)
echo "machine: $(uname -sr), $cpu, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) before"
echo

cargo bench -q -p coco-eval --bench compare --no-run >/dev/null 2>&1 || cargo bench -p coco-eval --bench compare --no-run
COCO_COMPARE_EXPORT="$work" cargo bench -q -p coco-eval --bench compare -- table >"$work/coco.tsv" 2>"$work/coco.err" || {
    cat "$work/coco.err" >&2
    exit 1
}
cargo bench -q -p coco-eval --bench compare -- stages >"$work/stages.tsv" 2>>"$work/coco.err"
load_after_coco=$(cut -d' ' -f1-3 /proc/loadavg)

resin_python=${RESIN_PYTHON:-/tmp/resinvenv/bin/python}
: >"$work/resin.tsv"
if [ -x "$resin_python" ] && "$resin_python" -c 'import resin, numpy' 2>/dev/null; then
    "$resin_python" bench/resin_testbed.py "$work" >"$work/resin.tsv"
    resin_note="Resin $("$resin_python" -c 'import importlib.metadata as m; print(m.version("pyresin"))')"
else
    resin_note="Resin: not installed (no 'import resin' in $resin_python), its rows are empty"
fi

problog_python=${PROBLOG_PYTHON:-/tmp/plvenv/bin/python}
: >"$work/problog.tsv"
if [ -x "$problog_python" ] && "$problog_python" -c 'import problog' 2>/dev/null; then
    "$problog_python" - >"$work/problog.tsv" <<'EOF'
import time
from problog.program import PrologString
from problog import get_evaluatable
# The discrete testbed at one cell: P(over red) = 0.2, P(over green) = 0.1, P(over yellow) = 0.05 and
# P(velocity < 0.8) = Phi(5) as a fact (ProbLog has no normal distributions).
text = """0.2::over_red. 0.1::over_green. 0.05::over_yellow. 0.9999997133484281::slow.
rule_1 :- \\+ over_red. rule_2 :- \\+ over_yellow. rule_3 :- \\+ over_green. rule_3 :- slow.
constitution :- rule_1, rule_2, rule_3. query(constitution)."""
times = []
for _ in range(7):
    start = time.perf_counter()
    result = get_evaluatable().create_from(PrologString(text)).evaluate()
    times.append(time.perf_counter() - start)
times.sort()
print(f"point_discrete\t{times[len(times) // 2]:.6f}\t{list(result.values())[0]:.12f}")
EOF
    problog_note="ProbLog $("$problog_python" -c 'import importlib.metadata as m; print(m.version("problog"))')"
else
    problog_note="ProbLog: not installed (no 'import problog' in $problog_python)"
fi

# ProMis: its StaR Map of the testbed (bench/promis_testbed.py) beside CoCo's whole `coco eval` process
# (StaR Map, compile and landscape) of the same map and grid, for the two relations it reads. ProMis's
# landscape step needs DC-ProbLog, which no PyPI release ships (see the script), so it is not timed.
promis_python=${PROMIS_PYTHON:-/tmp/promisvenv/bin/python}
promis_grids=${COMPARE_PROMIS_GRIDS:-50 100}
: >"$work/promis.tsv"
if [ -x "$promis_python" ] && "$promis_python" -c 'import importlib.metadata as m; m.version("promis")' 2>/dev/null; then
    "$promis_python" bench/promis_testbed.py examples/testbed/testbed.geojson 25 $promis_grids >"$work/promis.tsv" 2>"$work/promis.err" || {
        cat "$work/promis.err" >&2
        exit 1
    }
    promis_note="ProMis $("$promis_python" -c 'import importlib.metadata as m; print(m.version("promis"))') (StaR Map only)"
    cargo build -q --release -p coco-cli
    printf 'constitution(X, _) :- over(X, red).\n' >"$work/red.coco"
    printf 'constitution(X, _) :- distance(X, yellow) > 0.1.\n' >"$work/far.coco"
    : >"$work/coco_promis.tsv"
    for n in $promis_grids; do
        times=()
        for _ in 1 2 3; do
            start=$(date +%s.%N)
            for q in red far; do
                target/release/coco eval "$work/$q.coco" --map examples/testbed/testbed.geojson --grid "${n}x${n}" -q -o "$work/$q.csv"
            done
            times+=("$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.6f", b - a }')")
        done
        median=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
        mean() { awk -F, 'NR > 1 { s += $3; n++ } END { printf "%.6f", s / n }' "$1"; }
        printf 'starmap_testbed_%s\t%s\t%s\t%s\n' "$n" "$median" "$(mean "$work/red.csv")" "$(mean "$work/far.csv")" >>"$work/coco_promis.tsv"
    done
    # The doubt step: ProMis's apply_doubt (bench/promis_doubt.py; its flow trained briefly on samples of
    # CoCo's bundled doubt model) beside `coco eval --doubt --doubt-method mc` with as many samples.
    doubt_grid=${COMPARE_PROMIS_DOUBT_GRID:-100} doubt_samples=100
    theta=controller=tuning_0,velocity=0.5,heading=0
    model=examples/testbed/doubt/doubt.safetensors
    target/release/coco eval examples/testbed/testbed.coco --map examples/testbed/testbed.geojson \
        --grid "${doubt_grid}x${doubt_grid}" -q -o "$work/landscape.csv"
    target/release/coco doubt sample "$model" --theta "$theta" -n 2000 -o "$work/errors.csv" >/dev/null
    "$promis_python" bench/promis_doubt.py "$work/landscape.csv" "$work/errors.csv" "$doubt_samples" \
        "$work/promis_doubt.csv" >"$work/promis_doubt.tsv" 2>>"$work/promis.err"
    times=()
    for _ in 1 2 3; do
        start=$(date +%s.%N)
        target/release/coco eval examples/testbed/testbed.coco --map examples/testbed/testbed.geojson \
            --grid "${doubt_grid}x${doubt_grid}" --doubt "$model" --theta "$theta" --doubt-method mc \
            --doubt-samples "$doubt_samples" -q -o "$work/coco_doubt.csv"
        times+=("$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.6f", b - a }')")
    done
    coco_doubt=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
else
    promis_note="ProMis: not installed"
fi

echo "peers: $resin_note; $problog_note; $promis_note"
echo
peer() { awk -F'\t' -v m="$1" '$1 == m { print $2 }' "$2"; }
row() { # measure coco_seconds peer_seconds peer_name
    awk -v m="$1" -v c="$2" -v p="$3" -v n="$4" 'BEGIN {
        if (p == "" || p == "nan" || p == "NaN") { printf "| %-26s | %10.3f ms | %-34s | %8s |\n", m, c * 1000, n ": -", "-"; exit }
        printf "| %-26s | %10.3f ms | %-34s | %7.2fx |\n", m, c * 1000, sprintf("%s %.3f ms", n, p * 1000), p / c }'
}
echo "| measure                    |          CoCo | peer                               |    ratio |"
echo "|----------------------------|---------------|------------------------------------|----------|"
while IFS=$'\t' read -r measure coco baseline baseline_name; do
    row "$measure" "$coco" "$baseline" "$baseline_name"
    base=${measure%_[12]t}
    case "$measure" in
        circuit_90k_2t | circuit_1440k_2t | discrete_1440k_2t)
            [ "$baseline_name" = "previous kernel" ] || continue
            row "$measure" "$coco" "$(peer "$base" "$work/resin.tsv")" "Resin full_update" ;;
        update_velocity_90k_2t) row "$measure" "$coco" "$(peer update_velocity_90k "$work/resin.tsv")" "Resin update()" ;;
        point_discrete) row "$measure" "$coco" "$(peer point_discrete "$work/problog.tsv")" "ProbLog 2" ;;
    esac
done <"$work/coco.tsv"

if [ -s "$work/promis.tsv" ]; then
    echo
    echo "The testbed's StaR Map (25 samples; over red, distance to yellow) beside ProMis: CoCo's figure is two whole"
    echo "\`coco eval\` processes (StaR Map, compile, landscape, writing the CSV), ProMis's its StaRMap.sample alone."
    echo "The means over the grid show both computed the same field (ProMis's sampling is unseeded):"
    echo
    echo "| measure                    |          CoCo | ProMis                             |    ratio | mean P(over red) CoCo / ProMis | mean P(distance > 0.1) CoCo / ProMis |"
    echo "|----------------------------|---------------|------------------------------------|----------|------------------|------------------|"
    join -t $'\t' <(sort "$work/coco_promis.tsv") <(sort "$work/promis.tsv") | sort -t_ -k3 -g |
        awk -F'\t' '{ printf "| %-26s | %10.3f ms | %-34s | %7.0fx | %.4f / %.4f | %.4f / %.4f |\n", $1, $2 * 1000, sprintf("StaRMap.sample %.3f s", $5), $5 / $2, $3, $6, $4, $7 }'
    echo
    echo "The doubt step over ${doubt_grid} x ${doubt_grid} cells, ${doubt_samples} error samples per cell: CoCo's figure is a whole"
    echo "\`coco eval --doubt --doubt-method mc\` process (StaR Map, landscape and calibration), ProMis's its"
    echo "ConstitutionalController.apply_doubt alone on CoCo's landscape. Both are ${doubt_samples}-sample Monte Carlo"
    echo "estimates with their own samples, so single cells differ by sampling noise; the grid means agree:"
    echo
    paste -d, <(cut -d, -f3 "$work/coco_doubt.csv") <(cut -d, -f3 "$work/promis_doubt.csv") | awk -F, -v c="$coco_doubt" -v p="$(cut -f2 "$work/promis_doubt.tsv")" -v n="$doubt_grid" '
        NR > 1 { d = $1 - $2; s += (d < 0 ? -d : d); a += $1; b += $2; k++ }
        END {
            print "| measure                    |          CoCo | ProMis                             |    ratio | mean P CoCo / ProMis | mean abs difference |"
            print "|----------------------------|---------------|------------------------------------|----------|----------------------|---------------------|"
            printf "| doubt_mc_%-17s | %10.3f ms | %-34s | %7.0fx | %.4f / %.4f | %.4f |\n", n, c * 1000, sprintf("apply_doubt %.3f s", p), p / c, a / k, b / k, s / k }'
fi

echo
echo "load average after the CoCo measures: $load_after_coco"
echo
echo "Where the time of circuit_1440k goes (compare -- stages; wall = median, fastest = best run; on core"
echo "and waiting = the process's threads' time on a core and waiting for one, from the scheduler; the"
echo "idle_core rows: one core, every 16,384-cell slice's fastest of 15 runs, summed):"
echo
echo "| stage                          | threads |    wall   |  fastest  |  on core  |  waiting  |"
echo "|--------------------------------|---------|-----------|-----------|-----------|-----------|"
awk -F'\t' '{ printf "| %-30s | %7s | %6.2f ms | %6.2f ms | %6.2f ms | %6.2f ms |\n", $1, $2, $3 * 1000, $4 * 1000, $5 * 1000, $6 * 1000 }' "$work/stages.tsv"

echo
echo "Scaling (one process per row; StaR Map of the three testbed relations, 25 samples):"
echo
echo "| grid      | features | StaR Map  | landscape  | peak memory |"
echo "|-----------|----------|-----------|------------|-------------|"
bench_binary=$(ls -t "${CARGO_TARGET_DIR:-target}"/release/deps/compare-* 2>/dev/null | grep -v '\.d$' | head -1)
for spec in "150 250" "300 250" "600 250" "1200 250" "300 25" "300 2500"; do
    set -- $spec
    /usr/bin/time -f '%M' -o "$work/mem" "$bench_binary" scale "$1" "$2" >"$work/scale" 2>/dev/null
    awk -F'\t' -v mem="$(cat "$work/mem")" '{ printf "| %4s x %-4s | %8s | %7.3f s | %8.2f ms | %8.0f MB |\n", $2, $2, $3, $4, $5 * 1000, mem / 1024 }' "$work/scale"
done
echo
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
