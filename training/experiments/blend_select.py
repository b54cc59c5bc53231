"""Choose the shipped combination on the validation split: for each subset of the given runs
(averaged in SH space) and each gray-world blend weight w, val metrics of
sh = w * mean(sh_runs) + (1 - w) * sh_gray_world. Selection = lowest mean of (mean nrmse,
median nrmse, median si_nrmse); the selected ONNX is then built by `training.export --ensemble`.
This is a small amount of model selection on the validation panoramas (documented in the card).

    python -m training.experiments.blend_select --data data/ds1 --runs runs/a runs/b ... [--out runs/blend.md]
"""
import argparse
import itertools
import os

import numpy as np
import torch

from training import data as datamod
from training import metrics as M
from training import report
from training import sh as shmod
from training.experiments.reporting import write_markdown


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--data", required=True)
    p.add_argument("--runs", nargs="+", required=True)
    p.add_argument("--weights", default="1.0,0.9,0.8,0.7,0.6,0.5")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    split = datamod.Split(a.data, "val", (48, 64))
    cache, preds = {}, {}
    for r in a.runs:
        sh27, meta, ms, size = report.run_onnx(os.path.join(r, "model.onnx"), a.data, "val", cache, timing_runs=5)
        preds[r] = torch.from_numpy(sh27)
    gw = torch.zeros(len(split), 27)
    gw[:, [0, 9, 18]] = split.frame_mean_lin * (4 * np.pi * shmod.C0)
    rows = []
    for k in range(1, len(a.runs) + 1):
        for combo in itertools.combinations(a.runs, k):
            avg = sum(preds[r] for r in combo) / len(combo)
            for w in (float(v) for v in a.weights.split(",")):
                sh = w * avg + (1 - w) * gw
                ep = shmod.irradiance(sh.view(-1, 3, 9), split.normals)
                s = M.summarize(M.all_metrics(ep, split.irr))
                score = (s["nrmse_mean"] + s["nrmse_median"] + s["si_nrmse_median"]) / 3
                rows.append((score, combo, w, s))
    rows.sort(key=lambda t: t[0])
    lines = ["| members | w (cnn) | nrmse mean | nrmse median | si median | chroma median | score |", "|---|---|---|---|---|---|---|"]
    for score, combo, w, s in rows[:15]:
        lines.append(f"| {' + '.join(os.path.basename(c) for c in combo)} | {w:.1f} | {s['nrmse_mean']:.4f} | {s['nrmse_median']:.4f} | "
                     f"{s['si_nrmse_median']:.4f} | {s['chroma_deg_median']:.2f} | {score:.4f} |")
    write_markdown(lines, a.out)


if __name__ == "__main__":
    main()
