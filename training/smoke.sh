#!/usr/bin/env bash
# CI smoke test for the training pipeline: synthetic shards in the DESIGN.md format, 2 CPU
# processes on gloo (torchrun) for a few steps, then export (ONNX checked against PyTorch) and
# the report. Well under a minute on 2 cores. Usage: training/smoke.sh [WORKDIR]
set -euo pipefail
cd "$(dirname "$0")/.."
W="${1:-$(mktemp -d)}"
export OMP_NUM_THREADS=1
python3 -m training.fake_shards --out "$W/data" --train 48 --val 16
python3 -m torch.distributed.run --nproc_per_node 2 --master_port "${SMOKE_PORT:-29571}" -m training.train \
  --data "$W/data" --out "$W/run" --epochs 2 --batch-size 8 --input-size 64x48 --width 0.5 --threads 1 --max-steps 6
python3 -m training.export --run "$W/run" --out "$W/run/model_reexport.onnx"
python3 -m training.report --data "$W/data" --runs "$W/run" --out "$W/report.md" --timing-runs 5
test -s "$W/run/model.onnx" && test -s "$W/run/metrics.json" && test -s "$W/report.md"
echo "training smoke OK ($W)"
