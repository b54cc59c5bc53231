"""The `clip` output (docs/DESIGN.md): how accurate it is, and what it buys a world probe on turns.

    python3 -m training.experiments.clip_probe accuracy --data data/ds_real --onnx NAME=PATH ...
    python3 -m training.experiments.clip_probe turns --data data/ds_turn --onnx PATH [--views 1,3,6,12]

accuracy: on the validation views with clipped pixels, |log predicted - log true| of the mean
  radiance behind them (mean over RGB; median, mean, and the share within a factor 2), against
  two references that need no model: "as seen" (the clipped pixels' own decoded value, what a probe
  assumes without the output) and "prior" (one constant: the mean log target of the training views).
turns: a minimal stand-in for the world probe (another engineer's), to measure the output's effect
  before the probe exists. Each validation panorama of DATA (level views at random yaw, e.g.
  `ds_turn` of model_v2.sh) is a turn; after the first N views, every pixel of every frame is
  decoded to linear, brought to the first view's exposure (k0 / k_i, the exposure a camera API
  reports), splatted into a 64x32 world equirect map (mean per texel; unseen texels get the mean
  of the seen ones), the map is projected to SH and its irradiance compared with the exact
  irradiance of view 0 (S_irr, at the 512 normals, rotated to world space). Variants, differing only
  in the clipped pixels of each frame: "as seen" (their decoded value), "clip output" (rescaled per
  channel so that their mean is the model's exp(clip)), "oracle" (the same with the true S_clip
  mean: the best any mean-valued output can do). The CNN's own SH of view 0 is a reference row.
"""
import argparse
import collections
import json
import math
import os

import numpy as np
import onnx
import torch

from training import compact_graph
from training import data as datamod
from training import metrics as M
from training import report
from training import sh as shmod
from training.experiments.reporting import markdown_table

MAP_W, MAP_H = 64, 32
LUT = shmod.srgb_to_linear(torch.arange(256, dtype=torch.float64) / 255.0).numpy()


def run_onnx_both(path, root, split):
    """(sh27 [N,27], clip [N,3] or None) of an ONNX model on a split (box-resized frames, like Rust)."""
    import onnxruntime as ort

    m = onnx.load(path)
    meta = {p.key: p.value for p in m.metadata_props}
    dims = [d.dim_value for d in m.graph.input[0].type.tensor_type.shape.dim]
    frames = np.load(os.path.join(root, f"{split}_frames.npy"), mmap_mode="r")
    x = datamod.resize_frames(frames, dims[2], dims[3]).float().numpy() / 255.0
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    sess = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
    names = [o.name for o in sess.get_outputs()]
    outs = [sess.run(names, compact_graph.feeds(sess, x[s:s + 64])) for s in range(0, len(x), 64)]
    sh27 = report.decode_np(np.concatenate([o[names.index("sh")] for o in outs]), meta)
    clip = np.concatenate([o[names.index("clip")] for o in outs]) if "clip" in names else None
    return sh27, clip


# ------------------------------------------------------------------------------- geometry
def camera_rotation(yaw_deg, pitch_deg, roll_deg):
    """Camera-to-world R = R_y(yaw) R_x(-pitch) R_z(roll) (lab/src/dataset/view.rs camera_rotation)."""
    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    return ry(math.radians(yaw_deg)) @ rx(-math.radians(pitch_deg)) @ rz(math.radians(roll_deg))


def pixel_directions(hfov_deg, w=256, h=192):
    """Camera-space unit rays through the pixel centres, row 0 = top (lab/src/dataset/camera.rs render_linear)."""
    tx = math.tan(math.radians(hfov_deg) / 2)
    ty = tx * h / w
    xs = -tx + (np.arange(w) + 0.5) * 2 * tx / w
    ys = ty - (np.arange(h) + 0.5) * 2 * ty / h
    gx, gy = np.meshgrid(xs, ys)
    d = np.stack([gx, gy, np.ones_like(gx)], -1).reshape(-1, 3)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def texel_of(dirs):
    """World directions -> texel index of the MAP_W x MAP_H equirect map (centre column = +z)."""
    u = 0.5 + np.arctan2(dirs[:, 0], dirs[:, 2]) / (2 * math.pi)
    v = np.arctan2(np.hypot(dirs[:, 0], dirs[:, 2]), dirs[:, 1]) / math.pi
    i = np.clip((u * MAP_W).astype(int), 0, MAP_W - 1)
    j = np.clip((v * MAP_H).astype(int), 0, MAP_H - 1)
    return j * MAP_W + i


def map_basis():
    """Per texel: SH basis [T, 9] times solid angle."""
    v = (np.arange(MAP_H) + 0.5) / MAP_H
    u = (np.arange(MAP_W) + 0.5) / MAP_W
    th, ph = np.meshgrid(v * math.pi, (u - 0.5) * 2 * math.pi, indexing="ij")
    d = np.stack([np.sin(th) * np.sin(ph), np.cos(th), np.sin(th) * np.cos(ph)], -1).reshape(-1, 3)
    dw = (2 * math.pi / MAP_W) * (math.pi / MAP_H) * np.sin(th).reshape(-1)
    return shmod.eval_basis(torch.from_numpy(d)).numpy() * dw[:, None]


def restore_clipped(lin, clipped, target_mean):
    """Rescale the clipped pixels per channel so that their mean is target_mean (RGB)."""
    out = lin.copy()
    if clipped.any():
        seen = lin[clipped].mean(0)
        out[clipped] *= np.asarray(target_mean) / np.maximum(seen, 1e-6)
    return out


def probe_sh(frames, rots, hfovs, scales, clip_means=None):
    """The probe's world SH27 [3, 9] from frames (u8 [192,256,3]) with camera-to-world rotations,
    horizontal FOVs, exposure scales (to the reference exposure) and optional per-frame
    clipped-region means (None = pixels as seen)."""
    acc, cnt = np.zeros((MAP_W * MAP_H, 3)), np.zeros(MAP_W * MAP_H)
    for i, (f, r, hfov, s) in enumerate(zip(frames, rots, hfovs, scales)):
        lin = LUT[f.reshape(-1, 3)]
        if clip_means is not None and clip_means[i] is not None:
            lin = restore_clipped(lin, (f.reshape(-1, 3) == 255).any(1), clip_means[i])
        t = texel_of(pixel_directions(hfov) @ r.T)
        for c in range(3):
            acc[:, c] += np.bincount(t, weights=lin[:, c] * s, minlength=len(cnt))
        cnt += np.bincount(t, minlength=len(cnt))
    seen = cnt > 0
    rad = np.zeros_like(acc)
    rad[seen] = acc[seen] / cnt[seen, None]
    rad[~seen] = rad[seen].mean(0)  # unseen: the mean of what was seen
    return (rad.T @ map_basis()).astype(np.float64)  # [3, 9]


def turns(a):
    split = datamod.Split(a.data, "val", (48, 64))
    man = datamod.load_manifest(a.data)
    views = [v for v in man["views"] if v["split"] == "val"]
    frames = np.load(os.path.join(a.data, "val_frames.npy"), mmap_mode="r")
    sh_cnn, clip = run_onnx_both(a.onnx, a.data, "val")
    if clip is None:
        raise SystemExit(f"{a.onnx} has no `clip` output")
    by = collections.defaultdict(list)
    for i, v in enumerate(views):
        by[v["panorama"]].append(i)
    normals = split.normals.double()
    ns = [int(n) for n in a.views.split(",")]
    res = collections.defaultdict(list)
    for pano, idx in sorted(by.items()):
        v0 = views[idx[0]]
        r0 = camera_rotation(v0["yaw_deg"], v0["pitch_deg"], v0["roll_deg"])
        k0 = v0["exposure"]
        eg = split.irr[idx[0]].double().unsqueeze(0)  # exact, camera space of view 0
        world_n = normals @ torch.from_numpy(r0.T)  # R0 n for each camera-space normal n
        ep = shmod.irradiance(torch.from_numpy(sh_cnn[idx[0]]).double().view(1, 3, 9), normals)
        res[("cnn SH of view 0", 1)].append((float(M.nrmse(ep, eg)), float(ep.mean() / eg.mean())))
        for n in ns:
            use = idx[:n]
            fr = [np.array(frames[i]) for i in use]
            rots = [camera_rotation(views[i]["yaw_deg"], views[i]["pitch_deg"], views[i]["roll_deg"]) for i in use]
            hf = [views[i]["hfov_deg"] for i in use]
            sc = [k0 / views[i]["exposure"] for i in use]
            variants = {"as seen": None,
                        "clip output": [np.exp(clip[i]) if split.clip[i, 0] > 0 else None for i in use],
                        "oracle clip mean": [split.clip[i, 1:].numpy() if split.clip[i, 0] > 0 else None for i in use]}
            for name, cm in variants.items():
                s = probe_sh(fr, rots, hf, sc, cm)
                e = shmod.irradiance(torch.from_numpy(s).view(1, 3, 9), world_n)
                res[(name, n)].append((float(M.nrmse(e, eg)), float(e.mean() / eg.mean())))
    rows = []
    for (name, n), vals in sorted(res.items(), key=lambda t: (t[0][1], t[0][0])):
        nr = np.array([v[0] for v in vals])
        ratio = np.log2(np.array([v[1] for v in vals]))
        rows.append([n, name, len(vals), f"{np.median(nr):.3f}", f"{nr.mean():.3f}", f"{np.median(ratio):+.2f}",
                     f"{ratio.std():.2f}"])
    md = (f"Turns of `{a.data}` ({len(by)} panoramas), model `{a.onnx}`; irradiance nrmse against view 0's exact "
          "irradiance, log2(probe / true mean irradiance).\n\n"
          + markdown_table(["views", "clipped pixels", "turns", "nrmse median", "nrmse mean", "log2 energy median",
                            "log2 energy sd"], rows))
    return md


def accuracy(a):
    split = datamod.Split(a.data, "val", (48, 64))
    has = split.clip[:, 0] > 0
    tgt = torch.log(split.clip[has, 1:].clamp_min(1e-6))
    frames = np.load(os.path.join(a.data, "val_frames.npy"), mmap_mode="r")
    seen = []
    for i in torch.nonzero(has).view(-1).tolist():
        f = np.array(frames[i]).reshape(-1, 3)
        seen.append(LUT[f[(f == 255).any(1)]].mean(0))
    prior = None
    for root in a.prior_data:
        c = torch.from_numpy(np.load(os.path.join(root, "train_clip.npy")))
        c = c[c[:, 0] > 0]
        prior = torch.log(c[:, 1:].clamp_min(1e-6)) if prior is None else torch.cat([prior, torch.log(c[:, 1:].clamp_min(1e-6))])
    refs = {"as seen (clipped value)": torch.log(torch.from_numpy(np.array(seen)).clamp_min(1e-6)).float()}
    if prior is not None:
        refs["prior (training mean)"] = prior.mean(0).expand_as(tgt)
    for spec in a.onnx:
        name, path = spec.split("=", 1)
        _, clip = run_onnx_both(path, a.data, "val")
        refs[name] = torch.from_numpy(clip[has.numpy()])
    rows = []
    for name, pred in refs.items():
        err = (pred.float() - tgt).abs().mean(1).numpy()
        bias = (pred.float() - tgt).mean(1).numpy()
        rows.append([name, f"{np.median(err):.3f}", f"{err.mean():.3f}", f"{math.exp(np.median(err)):.2f}x",
                     f"{(err < math.log(2)).mean():.2f}", f"{np.median(bias):+.3f}"])
    frac = split.clip[has, 0]
    md = (f"`{a.data}` val: {int(has.sum())} of {len(split)} views have clipped pixels (median share of the frame "
          f"{float(frac.median()):.4f}); true log mean radiance behind them: median {float(tgt.mean(1).median()):.2f}, "
          f"p90 {float(np.percentile(tgt.mean(1).numpy(), 90)):.2f}. Error = |log pred - log true|, mean over RGB.\n\n"
          + markdown_table(["clip estimate", "|dlog| median", "|dlog| mean", "factor (median)", "within 2x",
                            "bias median"], rows))
    return md


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    pa = sub.add_parser("accuracy")
    pa.add_argument("--data", required=True)
    pa.add_argument("--onnx", nargs="*", default=[], help="NAME=PATH")
    pa.add_argument("--prior-data", nargs="*", default=[], help="training shards for the constant prior")
    pt = sub.add_parser("turns")
    pt.add_argument("--data", required=True)
    pt.add_argument("--onnx", required=True)
    pt.add_argument("--views", default="1,3,6,12")
    for q in (pa, pt):
        q.add_argument("--out", default=None)
    a = p.parse_args(argv)
    md = accuracy(a) if a.cmd == "accuracy" else turns(a)
    if a.out:
        with open(a.out, "w") as f:
            f.write(md)
    print(md)


if __name__ == "__main__":
    main()
