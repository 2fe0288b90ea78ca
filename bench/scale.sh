#!/usr/bin/env bash
# Inference at scale, beside ProbLog: time and peak memory of `coco query` (release build) and of ProbLog 2
# on the same generated programs, one fresh process per run (start-up included), measured with GNU time.
#
# The programs (written to a temporary folder):
#   grid_N      two-terminal reliability on an N x N grid, N = 3..7: one `0.6::e(a,b).` per undirected edge,
#               `link/2` both ways, `path/2` by linear recursion, query path(corner, opposite corner);
#   graph_20_17 bench/programs/graph_20_17.pl (20 edges on 8 nodes with cycles, 17 rules, 7 queries);
#   noisy_or_K  K = 10 .. 10^4 independent causes of one atom;
#   chain_K     K = 10^3 .. 10^5 rules `cI :- cJ, fI.` in a row, each step with its own fact;
#   disj_K      K = 10^3, 10^4, 10^5 rules `q :- xI, xJ.` (J = I + 1): one long connected disjunction;
#   nl_*_K      non-linear transitive closure from one source over plain edges (chain, ring, random);
#   edges_40_*  reachability over 40 probabilistic edges on 10 nodes: one pair, and all 100 pairs.
# ProbLog is $PROBLOG, else `problog` on the PATH, else /tmp/plvenv/bin/problog (make it with
# `python3 -m venv /tmp/plvenv && /tmp/plvenv/bin/pip install problog pysdd`); without it its columns say
# "skipped". Every run is cut at $BENCH_TIMEOUT seconds (default 300) and then shows "> T s".
#
#   bench/scale.sh                  # from anywhere in the workspace
#   BENCH_ONLY=grid bench/scale.sh  # only the programs whose name contains "grid"
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
target="${CARGO_TARGET_DIR:-$root/target}"
cargo build --release -p coco-cli --bin coco >/dev/null 2>&1 || cargo build --release -p coco-cli --bin coco
coco="$target/release/coco"
timeout_s="${BENCH_TIMEOUT:-300}"
only="${BENCH_ONLY:-}"

problog="${PROBLOG:-}"
if [ -z "$problog" ]; then
    if command -v problog >/dev/null 2>&1; then
        problog="$(command -v problog)"
    elif [ -x /tmp/plvenv/bin/problog ]; then
        problog=/tmp/plvenv/bin/problog
    fi
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

grid() {
    local n=$1 file="$work/grid_$1.pl"
    : >"$file"
    for ((i = 0; i < n; i++)); do
        for ((j = 0; j < n; j++)); do
            if ((j + 1 < n)); then echo "0.6::e(n${i}_${j},n${i}_$((j + 1)))." >>"$file"; fi
            if ((i + 1 < n)); then echo "0.6::e(n${i}_${j},n$((i + 1))_${j})." >>"$file"; fi
        done
    done
    cat >>"$file" <<EOF
link(X,Y) :- e(X,Y).
link(X,Y) :- e(Y,X).
path(X,Y) :- link(X,Y).
path(X,Y) :- link(X,Z), path(Z,Y).
query(path(n0_0,n$((n - 1))_$((n - 1)))).
EOF
    echo "$file"
}

noisy_or() {
    local k=$1 file="$work/noisy_or_$1.pl"
    awk -v k="$k" 'BEGIN { for (i = 1; i <= k; i++) print "0.1::f" i "."; for (i = 1; i <= k; i++) print "q :- f" i "."; print "query(q)." }' >"$file"
    echo "$file"
}

chain() {
    local k=$1 file="$work/chain_$1.pl"
    awk -v k="$k" 'BEGIN { print "c0."; for (i = 1; i <= k; i++) { print "0.999::f" i "."; print "c" i " :- c" i - 1 ", f" i "." } print "query(c" k ")." }' >"$file"
    echo "$file"
}

disjunction() {
    local k=$1 file="$work/disj_$1.pl"
    awk -v k="$k" 'BEGIN { for (i = 1; i <= k + 1; i++) print "0.5::x" i "."; for (i = 1; i <= k; i++) print "q :- x" i ", x" i + 1 "."; print "query(q)." }' >"$file"
    echo "$file"
}

# Non-linear transitive closure (`path(X,Y) :- path(X,Z), path(Z,Y).`, two self calls) from one source, on
# plain edges (grounding only: every formula is true): a chain of K nodes, a ring of K nodes (every call
# variant in one cycle) and a seeded random digraph of K nodes and 3K edges.
nonlinear() {
    local shape=$1 k=$2 file="$work/nl_$1_$2.pl"
    awk -v k="$k" -v shape="$shape" 'BEGIN {
        if (shape == "chain") for (i = 0; i < k; i++) print "edge(n" i ", n" i + 1 ")."
        if (shape == "ring") for (i = 0; i < k; i++) print "edge(n" i ", n" (i + 1) % k ")."
        if (shape == "rand") { s = 12345; for (e = 0; e < 3 * k; e++) {
            s = (s * 1103515245 + 12345) % 2147483648; a = int(s / 65536) % k
            s = (s * 1103515245 + 12345) % 2147483648; b = int(s / 65536) % k
            if (a != b) print "edge(n" a ", n" b ")." } }
        print "path(X, Y) :- edge(X, Y)."; print "path(X, Y) :- path(X, Z), path(Z, Y)."; print "query(path(n0, Y))." }' >"$file"
    echo "$file"
}

# Reachability over 40 probabilistic edges on 10 nodes (node i to i+1, i+2, i+3, i+7 mod 10): one pair
# (`query(path(n0, n5))`) and all 100 pairs (`query(path(X, Y))`: ten cyclic components, one per target).
edges40() {
    local which=$1 query=$2 file="$work/edges_40_$1.pl"
    awk -v query="$query" 'BEGIN { for (i = 0; i < 10; i++) { split("1 2 3 7", steps, " "); for (s = 1; s <= 4; s++) print "0.5::edge(n" i ", n" (i + steps[s]) % 10 ")." }
             print "path(X, Y) :- edge(X, Y)."; print "path(X, Y) :- edge(X, Z), path(Z, Y)."; print "query(" query ")." }' >"$file"
    echo "$file"
}

programs=()
for n in 3 4 5 6 7; do programs+=("$(grid "$n")"); done
programs+=("$root/bench/programs/graph_20_17.pl")
for k in 10 100 1000 10000; do programs+=("$(noisy_or "$k")"); done
for k in 1000 10000 100000; do programs+=("$(chain "$k")"); done
for k in 1000 10000 100000; do programs+=("$(disjunction "$k")"); done
for k in 100 200; do programs+=("$(nonlinear chain "$k")"); done
for k in 50 100; do programs+=("$(nonlinear ring "$k")"); done
for k in 100 200; do programs+=("$(nonlinear rand "$k")"); done
programs+=("$(edges40 one 'path(n0, n5)')" "$(edges40 all 'path(X, Y)')")

# Prints "seconds peak_MB status" for one run; status is ok, timeout or error.
measure() {
    local log="$work/time.log" status=ok
    if ! /usr/bin/time -f "%e %M" -o "$log" timeout "$timeout_s" "$@" >"$work/out.txt" 2>"$work/err.txt"; then
        status=error
        if grep -q "Command exited with non-zero status 124" "$log"; then status=timeout; fi
    fi
    local seconds kb
    seconds=$(tail -1 "$log" | awk '{ print $1 }')
    kb=$(tail -1 "$log" | awk '{ print $2 }')
    echo "$seconds $((kb / 1024)) $status"
}

cell() {
    # seconds, MB, status -> "1.23 s 45 MB" or "> 300 s" or "error"
    case "$3" in
        ok) printf '%8s s %6s MB' "$1" "$2" ;;
        timeout) printf '%8s   %9s' "> ${timeout_s} s" "" ;;
        *) printf '%8s   %9s' "error" "" ;;
    esac
}

printf '%-14s | %-21s | %-21s | %-21s | %s\n' program coco "coco baseline" problog "speed-up"
printf '%-14s-+-%-21s-+-%-21s-+-%-21s-+-%s\n' -------------- --------------------- --------------------- --------------------- --------
for file in "${programs[@]}"; do
    name="$(basename "$file" .pl)"
    if [ -n "$only" ] && [[ "$name" != *"$only"* ]]; then continue; fi
    # Every program runs with the command line's default budgets (no flag).
    read -r ours_s ours_mb ours_status < <(measure "$coco" query "$file")
    ours_cell="$(cell "$ours_s" "$ours_mb" "$ours_status")"
    if [ "$ours_status" = error ]; then
        # An over-budget compilation is an error with a diagnostic: its code, time and memory, and its line.
        ours_cell="$(printf '%-21s' "$(grep -m1 -oE 'E[0-9]{4}' "$work/err.txt" || echo error) in ${ours_s} s, ${ours_mb} MB")"
        ours_note=" ($(grep -m1 -E 'error' "$work/err.txt" | cut -c1-60))"
    else
        ours_note=""
    fi
    # The same program with an older coco (`$COCO_BASELINE`), when set: before and after in one run.
    base=skipped
    if [ -n "${COCO_BASELINE:-}" ]; then
        read -r b_s b_mb b_status < <(measure "$COCO_BASELINE" query "$file")
        base="$(cell "$b_s" "$b_mb" "$b_status")"
        if [ "$b_status" = error ]; then base="$(printf '%-21s' "$(grep -m1 -oE 'E[0-9]{4}' "$work/err.txt" || echo error) in ${b_s} s, ${b_mb} MB")"; fi
    fi
    if [ -z "$problog" ]; then
        printf '%-14s | %s | %-21s | %-21s | %s%s\n' "$name" "$ours_cell" "$base" skipped - "$ours_note"
        continue
    fi
    read -r theirs_s theirs_mb theirs_status < <(measure "$problog" "$file")
    ratio=-
    if [ "$ours_status" = ok ] && [ "$theirs_status" = ok ]; then
        ratio=$(echo "$theirs_s $ours_s" | awk '{ if ($2 > 0) printf "%.0fx", $1 / $2; else print ">100x" }')
    elif [ "$ours_status" = ok ] && [ "$theirs_status" = timeout ]; then
        ratio=$(echo "$timeout_s $ours_s" | awk '{ if ($2 > 0) printf "> %.0fx", $1 / $2; else print "> 100x" }')
    fi
    printf '%-14s | %s | %-21s | %s | %s%s\n' "$name" "$ours_cell" "$base" \
        "$(cell "$theirs_s" "$theirs_mb" "$theirs_status")" "$ratio" "$ours_note"
done

# The budget reproducers of issue 14 (the programs of tests/reliability.rs): runaway groundings that must end
# with E0406 (and a StaR Map that must be refused before it is sampled) within seconds and under 2 GB, with
# the default budget fitted to the machine. ProbLog, and `$COCO_BASELINE` (an older coco binary) when set,
# are cut at $BUDGET_TIMEOUT seconds (default 20); the exit code of coco is shown with its first error line.
budget_timeout="${BUDGET_TIMEOUT:-20}"
reproducer() {
    local file="$work/$1.pl"
    printf '%b' "$2" >"$file"
    echo "$file"
}
budget_programs=(
    "$(reproducer succ_call 'p(X) :- p(s(X)).\nquery(p(a)).\n')"
    "$(reproducer peano 'nat(0).\nnat(s(X)) :- nat(X).\nquery(nat(X)).\n')"
    "$(reproducer lists 'l([]).\nl([a|T]) :- l(T).\nquery(l(X)).\n')"
    "$(reproducer count 'count(0).\ncount(N) :- count(M), N is M+1.\nquery(count(X)).\n')"
    "$(reproducer between3 'a :- between(1,1000,X), between(1,1000,Y), between(1,1000,Z).\nquery(a).\n')"
    "$(reproducer between3_open 'a(X,Y,Z) :- between(1,1000,X), between(1,1000,Y), between(1,1000,Z).\nquery(a(X,Y,Z)).\n')"
)
edges="$work/edges_40.pl"
awk 'BEGIN { for (i = 0; i < 10; i++) { split("1 2 3 7", steps, " "); for (s = 1; s <= 4; s++) print "0.5::edge(n" i ", n" (i + steps[s]) % 10 ")." }
             print "path(X, Y) :- edge(X, Y)."; print "path(X, Y) :- edge(X, Z), path(Z, Y)."; print "query(path(X, Y))." }' >"$edges"
budget_programs+=("$edges")
body="$work/body_100000.pl"
awk 'BEGIN { for (i = 0; i < 100000; i++) print "0.5::b" i "."; printf "a :- b0"; for (i = 1; i < 100000; i++) printf ", b" i; print "."; print "query(a)." }' >"$body"
budget_programs+=("$body")
if [ -z "$only" ] || [[ "budgets" == *"$only"* ]]; then
    echo
    printf '%-14s | %-21s | %-21s | %-21s | %s\n' program coco "coco baseline" problog "coco's first error"
    printf '%-14s-+-%-21s-+-%-21s-+-%-21s-+-%s\n' -------------- --------------------- --------------------- --------------------- ------------------
    full_timeout="$timeout_s"
    for file in "${budget_programs[@]}"; do
        name="$(basename "$file" .pl)"
        read -r ours_s ours_mb ours_status < <(measure "$coco" query "$file")
        if [ "$ours_status" = error ]; then ours_status=ok; fi
        first="$(grep -m1 -E '^error' "$work/err.txt" | cut -c1-50 || true)"
        timeout_s="$budget_timeout"
        base="skipped"
        if [ -n "${COCO_BASELINE:-}" ]; then
            read -r b_s b_mb b_status < <(measure "$COCO_BASELINE" query "$file")
            if [ "$b_status" = error ]; then b_status=ok; fi
            base="$(cell "$b_s" "$b_mb" "$b_status")"
        fi
        theirs="skipped"
        if [ -n "$problog" ]; then
            read -r t_s t_mb t_status < <(measure "$problog" "$file")
            theirs="$(cell "$t_s" "$t_mb" "$t_status")"
        fi
        timeout_s="$full_timeout"
        printf '%-14s | %s | %-21s | %-21s | %s\n' "$name" "$(cell "$ours_s" "$ours_mb" "$ours_status")" "$base" "$theirs" "${first:-none (exit 0)}"
    done
fi
echo
echo "load: $(uptime)"
echo "machine: $(uname -srm), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
if [ -z "$problog" ]; then echo "ProbLog not installed, skipped (see the header of this script)"; fi
