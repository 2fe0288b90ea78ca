#!/usr/bin/env bash
# The doubt step on the real testbed flights (release build): trains the flow and the Gaussian baseline
# on the promis-* folders, scores both on the coco-fixed-* flights they never saw (mean log-likelihood per
# row, overall and per speed), prints the fitted median error per speed against the README's empirical
# 0.09 / 0.19 / 0.39 m, and times `coco eval --doubt` (fft and mc) on the 300 x 300 testbed landscape.
# Needs ../shared/data/coco-testbed beside the workspace; prints why and exits 0 when it is absent.
#
#   bench/doubt.sh            # from the workspace root; writes into a temporary folder
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
flights="$root/../shared/data/coco-testbed/flights"
if [ ! -d "$flights" ]; then
    echo "skipped: $flights does not exist"
    exit 0
fi
cd "$root"
cargo build --release -p coco-cli --bin coco >/dev/null 2>&1 || cargo build --release -p coco-cli --bin coco
coco="${CARGO_TARGET_DIR:-$root/target}/release/coco"
work="${DOUBT_BENCH_DIR:-$(mktemp -d)}"
program="$root/examples/testbed/testbed.coco"
train=("$flights"/promis-0.2 "$flights"/promis-0.5 "$flights"/promis-1.0)
held_out=("$flights"/coco-fixed-0.2 "$flights"/coco-fixed-0.5 "$flights"/coco-fixed-1.0)

for model in gaussian flow; do
    lr=1e-3; [ "$model" = gaussian ] && lr=2e-2
    start=$(date +%s.%N)
    "$coco" doubt fit "${train[@]}" --program "$program" --feature controller=tuning_0 \
        --model "$model" --learning-rate "$lr" --seed 0 -o "$work/$model.safetensors" | tail -2
    end=$(date +%s.%N)
    echo "$model: trained in $(echo "$end - $start" | bc) s"
    echo "$model on the held-out coco-fixed-* flights:"
    "$coco" doubt score "$work/$model.safetensors" "${held_out[@]}" --feature controller=tuning_0
done

echo "fitted median error (flow), heading 0 and others; empirical 0.09 / 0.19 / 0.39 m:"
"$coco" doubt show "$work/flow.safetensors" --theta controller=tuning_0 -o "$work/flow-density.png"
"$coco" doubt show "$work/gaussian.safetensors" --theta controller=tuning_0 -o "$work/gaussian-density.png" >/dev/null

map="$root/examples/testbed/testbed.geojson"
"$coco" eval "$program" --map "$map" -o "$work/testbed.png" 2>&1 | tail -1
for method in fft mc; do
    "$coco" eval "$program" --map "$map" --doubt "$work/flow.safetensors" \
        --theta controller=tuning_0,velocity=1.0,heading=0 --doubt-method "$method" \
        -o "$work/testbed-doubt-$method.png" 2>&1 | tail -2
done
echo "pictures in $work"
