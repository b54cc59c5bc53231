#!/usr/bin/env bash
# The "five more attempts" of model/MODEL_CARD.md ("Where the error is, and five more attempts that
# did not close the gap"): the shipped architecture (compact w1.0, 64x48) on `all`-style data with
# one change each, evaluated by the Rust evaluator on the same 288 validation views, then a table
# (mean +- sd over seeds) and per-panorama paired comparisons.
#   base      the shipped recipe (data/ds_aug + data/ds_synth), 10 epochs
#   chr1/chr3 + chroma-angle loss (--w-chroma 1 / 3)
#   cast      synthetic views with the evaluator's mirror and colour cast (data/ds_synth_cast);
#             the 20+-epoch runs stop early on validation views with the evaluator's augmentations
#             (data/ds_real_ev), the 10-epoch ones on plain views (data/ds_real) - as they were run
#   out       cast, with 300 outdoor-only synthetic scenes instead (no synthetic rooms)
#   long/long40/long80   cast, 20 / 40 / 80 epochs
#   ema20     cast, 20 epochs, weight EMA 0.998
# Needs the data of training/experiments/data_experiment.sh (`data` step). About 3 minutes per 10 epochs per run
# on this 2-core machine, two runs at a time; all of it is about 1.5 hours.
# Usage: training/experiments/attempts.sh data | train | blend | table | all
# (blend: the best candidates with 0.2 gray-world, and the shipped model's report for
#  python3 -m training.experiments.error_decomposition runs/eval16_shipped.json)
set -euo pipefail
cd "$(dirname "$0")/../.."
E=${ENVLIGHT_BIN:-target/release/envlight}
RT=third_party/onnxruntime/lib/libonnxruntime.so

data() {
  [ -d data/ds_synth_cast ] || $E dataset --panoramas data/synth_pano --out data/ds_synth_cast --views-per-panorama 20 \
      --seed 1 --split-fractions 1,0 --splits train --translation 0 --mirror-prob 0.5 --color-cast 0.2 --quiet
  [ -d data/ds_real_ev ] || $E dataset --panoramas ../shared/hdri --out data/ds_real_ev --views-per-panorama 130 \
      --seed 1 --split-fractions 0.85,0.15 --splits val --quiet
  [ -d data/synth_out ] || $E synth --out data/synth_out --count 300 --seed 3 --width 512 --indoor-fraction 0 \
      --outdoor-pool ../shared/hdri --pool-split train --pool-seed 1 --pool-split-fractions 0.85,0.15 --quiet
  [ -d data/ds_synth_out ] || $E dataset --panoramas data/synth_out --out data/ds_synth_out --views-per-panorama 20 \
      --seed 1 --split-fractions 1,0 --splits train --translation 0 --mirror-prob 0.5 --color-cast 0.2 --quiet
}

# name seed synthetic-data val-data extra-args...
RUNS=(
  "base 0 data/ds_synth data/ds_real"
  "chr1 0 data/ds_synth data/ds_real --w-chroma 1"
  "chr3 0 data/ds_synth data/ds_real --w-chroma 3"
  "cast 0 data/ds_synth_cast data/ds_real"
  "cast_s1 1 data/ds_synth_cast data/ds_real"
  "cast_s2 2 data/ds_synth_cast data/ds_real"
  "out_s0 0 data/ds_synth_out data/ds_real"
  "long_s0 0 data/ds_synth_cast data/ds_real_ev --epochs 20"
  "long_s1 1 data/ds_synth_cast data/ds_real_ev --epochs 20"
  "long_s2 2 data/ds_synth_cast data/ds_real_ev --epochs 20"
  "long40_s0 0 data/ds_synth_cast data/ds_real_ev --epochs 40"
  "long40_s1 1 data/ds_synth_cast data/ds_real_ev --epochs 40"
  "long80_s0 0 data/ds_synth_cast data/ds_real_ev --epochs 80"
  "ema20_s0 0 data/ds_synth_cast data/ds_real_ev --epochs 20 --ema 0.998"
  "ema20_s1 1 data/ds_synth_cast data/ds_real_ev --epochs 20 --ema 0.998"
  "ema20_s2 2 data/ds_synth_cast data/ds_real_ev --epochs 20 --ema 0.998"
)

one() {
  local name=$1 seed=$2 syn=$3 val=$4
  shift 4
  if [ ! -f runs/$name/model.onnx ]; then
    python3 -m training.train --data data/ds_aug $syn --val-data $val --out runs/$name --arch compact --width 1.0 \
        --input-size 64x48 --epochs 10 --epoch-steps 200 --patience 100 --threads 1 --mirror-prob 0.5 --seed $seed \
        "$@" > runs/$name.log 2>&1
  fi
  [ -f runs/eval16_$name.json ] || $E eval --panoramas ../shared/hdri --split val --split-fractions 0.85,0.15 --seed 1 \
      --views 16 --prior-sh data/ds_real/train_sh.npy --runtime $RT --model runs/$name/model.onnx \
      --json runs/eval16_$name.json --quiet > /dev/null
}

train() {
  mkdir -p runs
  local running=0
  for r in "${RUNS[@]}"; do
    one $r &
    running=$((running + 1))
    if [ $running -ge ${PARALLEL:-2} ]; then wait -n; running=$((running - 1)); fi
  done
  wait
}

blend() {
  # The best candidates blended like the shipped net (0.2 gray-world), against the shipped model.
  mkdir -p runs/cand
  for r in long40_s0 ema20_s0; do
    python3 -m training.export --run runs/$r --cnn-weight 0.8 --out runs/cand/${r}_w0.8.onnx > /dev/null 2>&1
    $E eval --panoramas ../shared/hdri --split val --split-fractions 0.85,0.15 --seed 1 --views 16 \
        --prior-sh data/ds_real/train_sh.npy --runtime $RT --model runs/cand/${r}_w0.8.onnx --quiet | grep '^| cnn'
  done
  $E eval --panoramas ../shared/hdri --split val --split-fractions 0.85,0.15 --seed 1 --views 16 \
      --prior-sh data/ds_real/train_sh.npy --runtime $RT --model model/envlight.onnx --json runs/eval16_shipped.json --quiet
}

table() {
  python3 -m training.experiments.attempts_table --runs runs
}

case "${1:-}" in
  data) data ;;
  train) train ;;
  blend) blend ;;
  table) table ;;
  all) data; train; blend; table ;;
  *) echo "usage: $0 data|train|blend|table|all"; exit 2 ;;
esac
