#!/usr/bin/env bash
# The decisive data experiment of model/MODEL_CARD.md ("Does more light help?"): the shipped
# architecture (compact w1.0, 64x48, log_scale head, irradiance loss) trained with the same
# budget (10 epochs x 200 steps x 64 views, best-validation checkpoint) and validated on the same
# real panoramas, on four kinds of training data, three seeds each:
#   real   real panoramas only: rotations + auto-exposure, no augmentation
#   aug    real + exact augmentations: translation warp, mirror, white balance, exposure error,
#          light-source editing (dataset) + train-time mirror
#   synth  real + synthetic (envlight synth), mixed in one pool (about 1:1 in views)
#   all    aug + synth
#   synth3 real + three times as much synthetic data (ds_synth + ds_synth2: 1,800 panoramas)
# Then every run is evaluated by the Rust evaluator on fresh views of the 18 validation
# panoramas and summarised by training/experiments/data_experiment_table.py.
# Usage: training/experiments/data_experiment.sh data | train | eval | table | all
set -euo pipefail
cd "$(dirname "$0")/../.."
E=${ENVLIGHT_BIN:-target/release/envlight}
RT=third_party/onnxruntime/lib/libonnxruntime.so
SPLIT="--seed 1 --split-fractions 0.85,0.15"
PLAIN="--translation 0 --mirror-prob 0 --color-cast 0"
SEEDS=${SEEDS:-"0 1 2"}
BUDGET="--epochs 10 --epoch-steps 200 --patience 100 --threads 1"
ARCH="--arch compact --width 1.0 --input-size 64x48"

data() {
  $E synth --out data/synth_pano --count 600 --seed 1 --width 512 --outdoor-pool ../shared/hdri \
      --pool-split train --pool-seed 1 --pool-split-fractions 0.85,0.15 --quiet --preview data/synth_pano_preview.png
  $E dataset --panoramas ../shared/hdri --out data/ds_real --views-per-panorama 130 $SPLIT --splits train,val $PLAIN --quiet
  $E dataset --panoramas ../shared/hdri --out data/ds_aug --views-per-panorama 130 $SPLIT --splits train \
      --translation 0.3 --translation-prob 0.5 --mirror-prob 0.5 --color-cast 0.2 --exposure-ev 0.5 \
      --light-edit-prob 0.5 --light-edit-scale 2 --light-edit-tint 0.15 --quiet
  $E dataset --panoramas data/synth_pano --out data/ds_synth --views-per-panorama 20 --seed 1 --split-fractions 1,0 \
      --splits train $PLAIN --quiet
  $E synth --out data/synth_pano2 --count 1200 --seed 2 --width 512 --outdoor-pool ../shared/hdri \
      --pool-split train --pool-seed 1 --pool-split-fractions 0.85,0.15 --quiet
  $E dataset --panoramas data/synth_pano2 --out data/ds_synth2 --views-per-panorama 10 --seed 2 --split-fractions 1,0 \
      --splits train $PLAIN --quiet
}

arm_args() {
  case $1 in
    real)  echo "--data data/ds_real --mirror-prob 0" ;;
    aug)   echo "--data data/ds_aug --mirror-prob 0.5" ;;
    synth) echo "--data data/ds_real data/ds_synth --mirror-prob 0" ;;
    synth3) echo "--data data/ds_real data/ds_synth data/ds_synth2 --mirror-prob 0" ;;
    all)   echo "--data data/ds_aug data/ds_synth --mirror-prob 0.5" ;;
  esac
}

train() {
  # Two runs at a time (one torch thread each) on the 2-core machine.
  local jobs=()
  for s in $SEEDS; do
    for arm in ${ARMS:-real aug synth all}; do
      jobs+=("$arm $s")
    done
  done
  local running=0
  for j in "${jobs[@]}"; do
    set -- $j
    local out=runs/exp_${1}_s$2
    [ -f $out/model.onnx ] && continue
    python3 -m training.train $(arm_args $1) --val-data data/ds_real --out $out $ARCH $BUDGET --seed $2 > $out.log 2>&1 &
    running=$((running + 1))
    if [ $running -ge ${PARALLEL:-2} ]; then wait -n; running=$((running - 1)); fi
  done
  wait
}

evaluate() {
  for m in runs/exp_*/model.onnx; do
    local name=$(basename $(dirname $m))
    [ -f runs/eval_$name.json ] && continue
    $E eval --panoramas ../shared/hdri --split val --split-fractions 0.85,0.15 --seed 1 --views 16 \
        --prior-sh data/ds_real/train_sh.npy --runtime $RT --model $m --json runs/eval_$name.json --quiet
  done
}

case "${1:-}" in
  data) data ;;
  train) train ;;
  eval) evaluate ;;
  table) python3 -m training.experiments.data_experiment_table runs/eval_exp_*.json --out runs/data_experiment.md ;;
  all) data; train; evaluate; python3 -m training.experiments.data_experiment_table runs/eval_exp_*.json --out runs/data_experiment.md ;;
  *) echo "usage: $0 data|train|eval|table|all"; exit 2 ;;
esac
