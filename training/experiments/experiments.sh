#!/usr/bin/env bash
# The experiments behind model/MODEL_CARD.md, as run on the 2-core CPU machine (shared with other
# jobs; up to three runs in parallel, one torch thread each). Data:
#   target/release/envlight dataset --panoramas ../shared/hdri --out data/ds1 \
#       --views-per-panorama 130 --seed 1 --split-fractions 0.85,0.15
# Usage: training/experiments/experiments.sh final|jitter|ablations|replica|ladder|ship
set -euo pipefail
cd "$(dirname "$0")/../.."
D=data/ds1
T="python3 -m training.train --data $D --threads 1 --seed 0"
B="--arch compact --width 1.0 --input-size 64x48 --epochs 4 --max-minutes 6.5"   # short ablation budget
case "${1:-}" in
final)  # the shipped model: compact w1.0 at 64x48, log_scale, irradiance loss, frame statistics (gray-prior 2)
    $T --out runs/final64 --arch compact --width 1.0 --input-size 64x48 --epochs 10 --max-minutes 28 ;;
jitter)  # two more members trained with input jitter (+-3 levels, 1.5-level pixel noise), for stability
    for s in 0 1; do $T --out runs/j64_s$s --seed $s --arch compact --width 1.0 --input-size 64x48 --epochs 6 --max-minutes 13 --input-jitter 3 --pixel-noise 1.5; done ;;
ship)   # what ships: final64 + j64_s0 + j64_s1 averaged in SH space, blended 0.6 / 0.4 with gray-world
    python3 -m training.experiments.blend_select --data $D --runs runs/final64 runs/c64_w1_p2 runs/j64_s0 runs/j64_s1
    python3 -m training.export --run runs/final64 --ensemble runs/j64_s0 runs/j64_s1 --cnn-weight 0.6 --out model/envlight.onnx ;;
ablations)
    $T --out runs/c64_w1_p2 $B                                         # base (= final config, short budget)
    $T --out runs/abl_linear $B --encoding linear                      # encoding: plain linear output
    $T --out runs/abl_noirr $B --w-irr 0 --w-si 0 --w-sh 1             # loss: normalised SH MSE + log term, no irradiance loss
    $T --out runs/abl_paper $B --encoding softsign --gray-prior 0 --w-irr 0 --w-si 0 --w-log 0 --w-neg 0 --w-sh 1 --sh-loss raw  # paper-style: softsign head, raw SH MSE
    $T --out runs/abl_l1 $B --sh-order 1                               # SH order 1 (12 numbers)
    $T --out runs/c64_w1 $B --gray-prior 1                             # frame statistics: mean colour only
    ;;
replica)  # paper replica (SqueezeNet 1.1 + FC 2048-1024 + LUV decoder, alpha = 0.9), short fixed budget
    $T --out runs/replica --arch replica --input-size 256x192 --epochs 1 --max-minutes 12 --lr 3e-4 --luv-weight 0.1 --gray-prior 0 --batch-size 32 ;;
ladder)
    $T --out runs/c128_w1 --arch compact --width 1.0 --input-size 128x96 --epochs 10 --max-minutes 40 --gray-prior 1 ;;
*) echo "usage: $0 final|jitter|ablations|replica|ladder|ship"; exit 2 ;;
esac
