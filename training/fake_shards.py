"""A tiny synthetic dataset in the exact `envlight dataset` shard format (docs/DESIGN.md), for
tests and the CI smoke run. Each view's lighting is a random non-negative SH environment; the
frame is that radiance seen through a 75-degree perspective camera (exposure to a median of
~0.2, clipped, sRGB-encoded, 8-bit), so the mapping is learnable. Irradiance = SH irradiance
plus a small band-4-like residual so the "directly integrated" arrays differ from SH27.

    python -m training.fake_shards --out data/fake --train 64 --val 16
"""
import argparse
import json
import math
import os

import numpy as np
import torch

from . import sh as shmod

H, W = 192, 256


def _random_env(rng):
    """A sky-ish environment: ambient + one bright lobe, projected to SH (non-negative radiance)."""
    amb = rng.uniform(0.05, 0.5) * rng.uniform(0.7, 1.3, 3)
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    col = rng.uniform(0.5, 8.0) * rng.uniform(0.6, 1.4, 3)
    # clamped-cosine lobe max(0, d.w)^2 has bands 0..2 only; its SH via quadrature below
    return amb, d, col


def _project(amb, d, col, dirs, weights):
    rad = amb[None] + col[None] * np.maximum(0.0, dirs @ d)[:, None] ** 2
    y = shmod.eval_basis(torch.from_numpy(dirs)).numpy()
    return (rad[:, :, None] * y[:, None, :] * weights[:, None, None]).sum(0)  # [3, 9]


def make(out, n_train=64, n_val=16, n_test=0, seed=0):
    rng = np.random.default_rng(seed)
    os.makedirs(out, exist_ok=True)
    normals = shmod.fibonacci_sphere(512)
    # quadrature grid for projection
    nq = 4096
    qd = shmod.fibonacci_sphere(nq).astype(np.float64)
    qw = np.full(nq, 4 * math.pi / nq)
    # camera rays (hfov 75)
    f = 0.5 * W / math.tan(math.radians(75) / 2)
    xs = (np.arange(W) + 0.5 - W / 2) / f
    ys = -(np.arange(H) + 0.5 - H / 2) / f
    gx, gy = np.meshgrid(xs, ys)
    rays = np.stack([gx, gy, np.ones_like(gx)], -1)
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    m = shmod.irradiance_matrix(torch.from_numpy(normals), 2).numpy()
    views, splits = [], {"train": [], "val": [], "test": []}
    for split, count in (("train", n_train), ("val", n_val), ("test", n_test)):
        if count == 0:
            continue
        frames = np.zeros((count, H, W, 3), np.uint8)
        shs = np.zeros((count, 27), np.float32)
        irrs = np.zeros((count, 512, 3), np.float32)
        luvs = np.zeros((count, 48, 64, 3), np.float16)
        metas = np.zeros((count, 8), np.float32)
        clips = np.zeros((count, 4), np.float32)
        for i in range(count):
            amb, d, col = _random_env(rng)
            c = _project(amb, d, col, qd, qw)  # radiance SH of the environment
            r = rays.reshape(-1, 3)
            rad = (amb[None] + col[None] * np.maximum(0.0, r @ d)[:, None] ** 2).reshape(H, W, 3)
            k = 0.2 / max(np.median(rad.mean(-1)), 1e-6)
            c = c * k
            lin = np.clip(rad * k, 0.0, 1.0)
            srgb = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * lin ** (1 / 2.4) - 0.055)
            frames[i] = np.round(srgb * 255).astype(np.uint8)
            hit = (frames[i] == 255).any(-1)  # the clipping rule of docs/DESIGN.md
            if hit.any():
                clips[i] = [hit.mean(), *(rad * k)[hit].mean(0)]
            shs[i] = c.reshape(-1)
            irr = c @ m.T  # [3, 512]
            resid = 0.01 * irr.mean() * np.sin(3 * normals[:, 0] + 2 * normals[:, 1])[None]
            irrs[i] = (irr + resid).T
            luvs[i] = np.stack([srgb[::4, ::4].mean(-1) * 100, (srgb[::4, ::4, 0] - srgb[::4, ::4, 1]) * 50, (srgb[::4, ::4, 1] - srgb[::4, ::4, 2]) * 50], -1)
            metas[i] = [0, 0, 0, 75, k, 0.2, 0, 2.2]
            pano = f"synth_{split}_{i // 4:03d}"
            if pano not in splits[split]:
                splits[split].append(pano)
            views.append({"index": i, "split": split, "panorama": pano, "yaw_deg": 0, "pitch_deg": 0, "roll_deg": 0,
                          "hfov_deg": 75, "translation": [0, 0, 0], "exposure": float(k), "target_median": 0.2,
                          "mirror": False, "color_cast": [1, 1, 1], "gamma": 2.2})
        for name, arr in (("frames", frames), ("sh", shs), ("irr", irrs), ("luv", luvs), ("meta", metas), ("clip", clips)):
            np.save(os.path.join(out, f"{split}_{name}.npy"), arr)
    man = {"seed": seed, "generator_version": "training.fake_shards/1", "splits": splits, "normals": normals.tolist(), "views": views}
    with open(os.path.join(out, "manifest.json"), "w") as fh:
        json.dump(man, fh, indent=1)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True)
    p.add_argument("--train", type=int, default=64)
    p.add_argument("--val", type=int, default=16)
    p.add_argument("--test", type=int, default=0)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    make(a.out, a.train, a.val, a.test, a.seed)


if __name__ == "__main__":
    main()
