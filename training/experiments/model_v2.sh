#!/usr/bin/env bash
# Model v2 (issue 13): an ImageNet-pretrained EfficientNet-Lite0 teacher against the same network
# from scratch, then a sub-millisecond student distilled from it, both with the `clip` output.
#   data      the shipped recipe's shards (data_experiment.sh data: ds_real, ds_aug, ds_synth, with
#             S_clip.npy) + the turn views of the clip/probe experiment (ds_turn)
#   teachers  lite0 cut at stride 16, 128x96, pretrained vs scratch, SEEDS, identical schedule
#   label     the best teacher labels every training view and its mirror (training.distill)
#   students  compact `s16` plan at 64x48 with the clip head: GT only / + teacher outputs /
#             + teacher features, SEEDS
#   eval      the Rust evaluator on every ONNX (runs/eval16_v2_*.json)
#   table     python3 -m training.experiments.model_v2_table
# Budget (this 2-core CPU machine, shared, 1 torch thread per run, 2 runs at a time): a teacher
# run is 400 steps of 32 views (~10-30 min, 10-20 views/s), a student run 2000 steps of 64 (the shipped recipe's budget, ~5-10 min).
# Usage: training/experiments/model_v2.sh data | teachers | label | students | eval | table | all
set -euo pipefail
cd "$(dirname "$0")/../.."
E=${ENVLIGHT_BIN:-target/release/envlight}
RT=third_party/onnxruntime/lib/libonnxruntime.so
SEEDS=${SEEDS:-"0 1 2"}
PAR=${PARALLEL:-2}
TRAIN="nice -n 5 python3 -m training.train --data data/ds_aug data/ds_synth --val-data data/ds_real --patience 100 --threads 1 --mirror-prob 0.5 --clip-head 1"
TEACHER="--arch lite0 --cut 16 --input-size 128x96 --epochs 4 --epoch-steps 100 --batch-size 32 --lr 1e-3 --val-every 5"
STUDENT="--arch compact --plan s16 --width 1.0 --input-size 64x48 --epochs 10 --epoch-steps 200 --batch-size 64"
TEACHER_RUN=${TEACHER_RUN:-runs/v2_t_pre_s0}

data() {
  # the shipped recipe's data (as in data_experiment.sh data, without its synth3 arm)
  local SPLIT="--seed 1 --split-fractions 0.85,0.15" PLAIN="--translation 0 --mirror-prob 0 --color-cast 0"
  [ -d data/ds_real ] || $E dataset --panoramas ../shared/hdri --out data/ds_real --views-per-panorama 130 $SPLIT \
      --splits train,val $PLAIN --quiet
  [ -d data/synth_pano ] || $E synth --out data/synth_pano --count 600 --seed 1 --width 512 --outdoor-pool ../shared/hdri \
      --pool-split train --pool-seed 1 --pool-split-fractions 0.85,0.15 --quiet
  [ -d data/ds_aug ] || $E dataset --panoramas ../shared/hdri --out data/ds_aug --views-per-panorama 130 $SPLIT \
      --splits train --translation 0.3 --translation-prob 0.5 --mirror-prob 0.5 --color-cast 0.2 --exposure-ev 0.5 \
      --light-edit-prob 0.5 --light-edit-scale 2 --light-edit-tint 0.15 --quiet
  [ -d data/ds_synth ] || $E dataset --panoramas data/synth_pano --out data/ds_synth --views-per-panorama 20 --seed 1 \
      --split-fractions 1,0 --splits train $PLAIN --quiet
  # turns for the clip/probe experiment: 12 level views (random yaw, pitch 0, hfov 75) per val panorama
  [ -d data/ds_turn ] || $E dataset --panoramas ../shared/hdri --out data/ds_turn --views-per-panorama 12 --seed 7 \
      --split-fractions 0.85,0.15 --splits val --pitch-range 0 --roll-range 0 --hfov 75,75 --translation 0 \
      --mirror-prob 0 --color-cast 0 --quiet
}

# Runs "NAME ARGS..." lines, PAR at a time, skipping finished ones.
pool() {
  local running=0
  while read -r name args; do
    [ -z "$name" ] && continue
    [ -f runs/$name/model.onnx ] && continue
    $TRAIN --out runs/$name $args > runs/$name.log 2>&1 &
    running=$((running + 1))
    if [ $running -ge $PAR ]; then wait -n; running=$((running - 1)); fi
  done
  wait
}

teachers() {
  mkdir -p runs
  for s in $SEEDS; do
    echo "v2_t_pre_s$s $TEACHER --pretrained 1 --seed $s"
    echo "v2_t_scr_s$s $TEACHER --pretrained 0 --seed $s"
  done | pool
}

label() {
  nice -n 5 python3 -m training.distill --teacher $TEACHER_RUN --data data/ds_aug data/ds_synth --name T --threads 2 ${LABEL_ARGS:-}
}

students() {
  for s in $SEEDS; do
    echo "v2_s_gt_s$s $STUDENT --seed $s"
    echo "v2_s_kd_s$s $STUDENT --seed $s --teacher T"
    echo "v2_s_kdf_s$s $STUDENT --seed $s --teacher T --w-feat 0.1"
  done | pool
}

evaluate() {
  for m in runs/v2_*/model.onnx runs/cand_v2/*.onnx; do
    [ -f "$m" ] || continue
    local name=$(basename $(dirname $m))
    [ "$name" = cand_v2 ] && name=$(basename $m .onnx)
    [ -f runs/eval16_$name.json ] && continue
    nice -n 5 $E eval --panoramas ../shared/hdri --split val --split-fractions 0.85,0.15 --seed 1 --views 16 \
        --prior-sh data/ds_real/train_sh.npy --runtime $RT --model $m --json runs/eval16_$name.json --quiet > /dev/null
  done
  [ -f runs/eval16_shipped.json ] || nice -n 5 $E eval --panoramas ../shared/hdri --split val --split-fractions 0.85,0.15 \
      --seed 1 --views 16 --prior-sh data/ds_real/train_sh.npy --runtime $RT --model model/envlight.onnx \
      --json runs/eval16_shipped.json --quiet > /dev/null
}

table() {
  python3 -m training.experiments.model_v2_table --runs runs
}

case "${1:-}" in
  data) data ;;
  teachers) teachers ;;
  label) label ;;
  students) students ;;
  eval) evaluate ;;
  table) table ;;
  all) data; teachers; label; students; evaluate; table ;;
  *) echo "usage: $0 data|teachers|label|students|eval|table|all"; exit 2 ;;
esac
