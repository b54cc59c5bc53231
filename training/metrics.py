"""Evaluation metrics, same definitions as `envlight eval` (issue 3 / README):

* nrmse    = ||E_pred - E_gt||_2 / ||E_gt||_2 over the 512 normals x RGB, E_gt = the dataset's
             directly-integrated irradiance (no SH truncation).
* si_nrmse = the same after the best non-negative scalar fit s* = max(0, <E_p,E_g>/<E_p,E_p>).
* chroma_deg = angle between the mean RGB irradiance vectors of prediction and truth.
* sh_mse   = mean over the 27 coefficients of (pred - gt)^2.
* neg      = prediction's irradiance < 0 at any of the normals (Rust checks a dense sphere).
* clip_log_err = |log predicted - log true| of the mean radiance behind the frame's clipped pixels
             (the model's optional `clip` output vs S_clip.npy), mean over RGB, only for views
             that have clipped pixels.
"""
import math

import numpy as np
import torch

EPS = 1e-12


def nrmse(ep, eg):
    """ep, eg [B, N, 3] -> [B]."""
    return (ep - eg).flatten(1).norm(dim=1) / eg.flatten(1).norm(dim=1).clamp_min(EPS)


def si_scale(ep, eg):
    num = (ep * eg).flatten(1).sum(1)
    den = (ep * ep).flatten(1).sum(1).clamp_min(EPS)
    return (num / den).clamp_min(0.0)


def si_nrmse(ep, eg):
    s = si_scale(ep, eg).view(-1, 1, 1)
    return nrmse(s * ep, eg)


def chroma_deg(ep, eg):
    a = ep.mean(1)
    b = eg.mean(1)
    cos = (a * b).sum(1) / (a.norm(dim=1) * b.norm(dim=1)).clamp_min(EPS)
    return torch.rad2deg(torch.acos(cos.clamp(-1.0, 1.0)))


def chroma_rad(ep, eg):
    """chroma_deg in radians as a training loss: atan2(|a x b|, a.b) keeps a finite gradient near
    0 (acos of a clamped cosine does not), and the small eps inside the norm keeps it at exactly 0."""
    a = ep.mean(1)
    b = eg.mean(1)
    cross = torch.linalg.cross(a, b, dim=1)
    return torch.atan2((cross * cross).sum(1).add(EPS).sqrt(), (a * b).sum(1))


def clip_log_error(pred_log, clip_target):
    """pred_log [B, 3] (the `clip` output), clip_target [B, 4] (S_clip rows) -> (error [B], mask [B]):
    the mask marks views with clipped pixels; elsewhere the output is unconstrained."""
    mask = clip_target[:, 0] > 0
    err = (pred_log - torch.log(clip_target[:, 1:].clamp_min(1e-6))).abs().mean(1)
    return err, mask


def all_metrics(ep, eg, shp=None, shg=None):
    out = {
        "nrmse": nrmse(ep, eg),
        "si_nrmse": si_nrmse(ep, eg),
        "chroma_deg": chroma_deg(ep, eg),
        "neg": (ep.flatten(1).min(1).values < 0).float(),
    }
    if shp is not None:
        out["sh_mse"] = ((shp - shg) ** 2).flatten(1).mean(1)
    return out


def summarize(per_view):
    """dict of [V] tensors -> {metric_mean, metric_median, metric_p25, metric_p75}."""
    s = {}
    for k, v in per_view.items():
        v = v.double().cpu().numpy()
        s[f"{k}_mean"] = float(np.mean(v))
        s[f"{k}_median"] = float(np.median(v))
        if k in ("nrmse", "sh_mse", "si_nrmse"):
            s[f"{k}_p25"] = float(np.percentile(v, 25))
            s[f"{k}_p75"] = float(np.percentile(v, 75))
    return s
