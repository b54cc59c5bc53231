"""envlight training pipeline: data (envlight dataset shards), models, losses, train/export/report.

Entry points (one per step):
    python -m training.train   --data data/ds1 --out runs/NAME [...]
    python -m training.export  --run runs/NAME [--out model/envlight.onnx]
    python -m training.report  --runs runs/* --data data/ds1 --out runs/report.md
See docs/training.md and model/MODEL_CARD.md.
"""
