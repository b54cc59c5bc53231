"""Where a method's nrmse comes from: the overall scale (how much light) or the shape (where it
comes from and in what colour), from an `envlight eval --json` report.

For every view and method it recomputes the irradiance at 512 Fibonacci normals from the L2 SH
(SH contract: src/sh.rs; basis and band factors from training/sh.py) and reports

* ``plain``    nrmse of the prediction against the ground truth's L2 irradiance;
* ``gt_scale`` the prediction rescaled so its mean luminance irradiance (the DC term) equals the
               truth's: what is left is the shape error;
* ``gt_shape`` the truth rescaled to the prediction's mean luminance: the error a perfect shape
               would still make with this method's scale;
* ``si``       the best non-negative scalar fit (the evaluator's si_nrmse, on L2 irradiance).

The reference is the ground truth's L2 irradiance, not the evaluator's directly integrated one,
so ``plain`` differs from the report's nrmse by at most the L2 truncation (the report's
``oracle_l2`` row, about 0.04). Usage:

    python3 -m training.experiments.error_decomposition runs/eval16_NAME.json [--methods cnn,gray_world,classical]
"""
import argparse

import numpy as np
import torch

from training import metrics as M
from training import sh as shmod
from training.experiments.reporting import load_report

LUMA = torch.tensor([0.2126, 0.7152, 0.0722], dtype=torch.float64)


def decompose(pred, gt, normals):
    """pred, gt [V, 27], normals [N, 3] -> dict of per-view [V] numpy arrays (see the module docs)."""
    sp, sg = (torch.as_tensor(x, dtype=torch.float64).view(-1, 3, 9) for x in (pred, gt))
    n = torch.as_tensor(normals, dtype=torch.float64)
    ep, eg = shmod.irradiance(sp, n), shmod.irradiance(sg, n)
    dc_p, dc_g = sp[:, :, 0] @ LUMA, sg[:, :, 0] @ LUMA
    k = (dc_g / torch.where(dc_p.abs() > 1e-30, dc_p, torch.full_like(dc_p, 1e-30))).view(-1, 1, 1)
    out = {
        "plain": M.nrmse(ep, eg),
        "gt_scale": M.nrmse(ep * k, eg),
        "gt_shape": M.nrmse(eg / torch.where(k == 0, torch.full_like(k, 1e-30), k), eg),
        "si": M.si_nrmse(ep, eg),
        "log2_scale": -torch.log2(k.abs().view(-1)),
    }
    return {key: v.numpy() for key, v in out.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("report")
    ap.add_argument("--methods", default="cnn,gray_world,classical")
    a = ap.parse_args(argv)
    r = load_report(a.report)
    normals = shmod.fibonacci_sphere(512).astype(np.float64)
    gt = np.array([v["gt_sh"] for v in r["views"]], dtype=np.float64)
    print(f"{a.report}: {len(gt)} views; irradiance from L2 SH at 512 normals (see module docs)\n")
    print("| method | nrmse median / mean | with the true scale (shape error) | with the true shape (scale error) "
          "| si median | log2(pred/true mean) median, std |")
    print("|---|---|---|---|---|---|")
    for name in a.methods.split(","):
        pred = np.array([v["predictions"][name] for v in r["views"]], dtype=np.float64)
        d = decompose(pred, gt, normals)
        f = lambda x: f"{np.median(x):.3f} / {np.mean(x):.3f}"
        print(f"| {name} | {f(d['plain'])} | {f(d['gt_scale'])} | {f(d['gt_shape'])} | {np.median(d['si']):.3f} "
              f"| {np.median(d['log2_scale']):+.2f}, {np.std(d['log2_scale']):.2f} |")


if __name__ == "__main__":
    main()
