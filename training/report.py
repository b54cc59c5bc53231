"""Validation report: every run's exported ONNX (through onnxruntime, i.e. the shipped artefact)
against Python baselines on the same views, as a Markdown table + JSON.

    python -m training.report --data data/ds1 --runs runs/a runs/b ... --out runs/report.md [--split val]

Baselines (same definitions as `envlight eval`): mean-SH prior of the training split; gray-world
(L0 only, the frame's mean linear colour as constant radiance: E = pi * mean); the L2 oracle (the
ground-truth SH27 itself). The classical visible-projection estimator lives in Rust only
(`envlight eval --method classical`). Latency here is onnxruntime in Python on one thread,
batch 1, median of --timing-runs (the official numbers come from `envlight bench-models`).
"""
import argparse
import json
import os
import time

import numpy as np
import onnx
import torch

from . import compact_graph
from . import data as datamod
from . import metrics as M
from . import sh as shmod

SHOW = ["nrmse_mean", "nrmse_median", "si_nrmse_median", "chroma_deg_median", "sh_mse_mean", "neg_mean"]


def decode_np(y, meta):
    """Mirror of the Rust decoder (docs/DESIGN.md): raw output [B,K] -> SH27 [B,27]."""
    enc = meta.get("envlight.encoding", "linear")
    order = int(meta.get("envlight.sh_order", "2"))
    n = (order + 1) ** 2
    if enc == "log_scale":
        y = np.exp(y[:, :1]) * y[:, 1:]
    y = y.reshape(-1, 3, n)
    out = np.zeros((y.shape[0], 3, 9), np.float32)
    out[:, :, : min(n, 9)] = y[:, :, :9]
    return out.reshape(-1, 27)


def run_onnx(path, split_root, split, frames_cache, timing_runs=200):
    import onnxruntime as ort

    m = onnx.load(path)
    meta = {p.key: p.value for p in m.metadata_props}
    shape = [d.dim_value for d in m.graph.input[0].type.tensor_type.shape.dim]
    h, w = shape[2], shape[3]
    key = (h, w)
    if key not in frames_cache:
        frames_cache[key] = datamod.resize_frames(np.load(os.path.join(split_root, f"{split}_frames.npy"), mmap_mode="r"), h, w).float().numpy() / 255.0
    x = frames_cache[key]
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    sess = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
    ys = [sess.run(["sh"], compact_graph.feeds(sess, x[s:s + 64]))[0] for s in range(0, len(x), 64)]
    y = np.concatenate(ys)
    one = compact_graph.feeds(sess, x[:1])  # decoded once: the library's decode is not the session's
    for _ in range(10):
        sess.run(["sh"], one)
    ts = []
    for _ in range(timing_runs):
        t = time.perf_counter()
        sess.run(["sh"], one)
        ts.append(time.perf_counter() - t)
    return decode_np(y, meta), meta, float(np.median(ts) * 1e3), f"{w}x{h}"


def evaluate_sh(sh27, split):
    sh27 = torch.from_numpy(np.array(sh27, np.float32))
    ep = shmod.irradiance(sh27.view(-1, 3, 9), split.normals, 2)
    return M.all_metrics(ep, split.irr, sh27, split.sh)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True)
    p.add_argument("--runs", nargs="+", default=[])
    p.add_argument("--split", default="val")
    p.add_argument("--out", required=True, help="Markdown path; JSON goes next to it")
    p.add_argument("--timing-runs", type=int, default=200)
    p.add_argument("--onnx", nargs="*", default=[], help="NAME=PATH of extra ONNX files (e.g. the shipped ensemble)")
    a = p.parse_args(argv)

    split = datamod.Split(a.data, a.split, (48, 64))
    rows = []
    train_sh = np.load(os.path.join(a.data, "train_sh.npy"))
    prior = np.broadcast_to(train_sh.mean(0, keepdims=True), split.sh.shape)
    gray = np.zeros((len(split), 27), np.float32)
    gray[:, [0, 9, 18]] = split.frame_mean_lin.numpy() * (4 * np.pi * shmod.C0)
    for name, shv in (("baseline: mean-SH prior (train)", prior), ("baseline: gray-world", gray), ("oracle: GT SH27 (L2 floor)", split.sh.numpy())):
        rows.append({"name": name, **M.summarize(evaluate_sh(shv, split))})
    cache = {}
    for r in a.runs:
        onnx_path = os.path.join(r, "model.onnx")
        if not os.path.exists(onnx_path):
            print(f"[report] skip {r}: no model.onnx")
            continue
        info = json.load(open(os.path.join(r, "config.json")))
        summ = json.load(open(os.path.join(r, "summary.json"))) if os.path.exists(os.path.join(r, "summary.json")) else {}
        sh27, meta, ms, size = run_onnx(onnx_path, a.data, a.split, cache, a.timing_runs)
        c = info["config"]
        rows.append({"name": os.path.basename(os.path.normpath(r)), "arch": c["arch"], "width": c["width"], "input": size,
                     "encoding": c["encoding"], "sh_order": c["sh_order"], "params": info["params"], "macs": info["macs"],
                     "ort_ms_1thread": ms, "train_min": summ.get("train_minutes"), "epochs": summ.get("epochs_run"),
                     "best_epoch": summ.get("best_epoch"), **M.summarize(evaluate_sh(sh27, split))})
    for spec in a.onnx:
        name, path = spec.split("=", 1)
        sh27, meta, ms, size = run_onnx(path, a.data, a.split, cache, a.timing_runs)
        m = onnx.load(path)
        n_params = sum(int(np.prod(i.dims)) for i in m.graph.initializer)
        rows.append({"name": name, "arch": meta.get("envlight.arch", ""), "input": size, "encoding": meta.get("envlight.encoding", ""),
                     "sh_order": meta.get("envlight.sh_order", ""), "params": n_params, "ort_ms_1thread": ms,
                     **M.summarize(evaluate_sh(sh27, split))})
    ref = {r["name"]: r for r in rows}
    gw = ref["baseline: gray-world"]
    lines = [f"Split `{a.split}` of `{a.data}`: {len(split)} views, {len(set(split.panorama))} panoramas. "
             f"Ratios are against gray-world (judged targets: median nrmse <= 0.6x, mean <= 0.8x, median si_nrmse <= 0.7x, chroma <= 4 deg).", "",
             "| model | input | enc | order | params | MMACs | ORT ms (1 thr, py) | train min | " + " | ".join(SHOW) + " | med nrmse / gw | mean nrmse / gw | med si / gw |",
             "|" + "---|" * (11 + len(SHOW))]
    for r in rows:
        cells = [r["name"], r.get("input", ""), r.get("encoding", ""), str(r.get("sh_order", "")),
                 f"{r['params']/1e6:.2f}M" if "params" in r else "", f"{r['macs']/1e6:.1f}" if "macs" in r else "",
                 f"{r['ort_ms_1thread']:.2f}" if "ort_ms_1thread" in r else "",
                 f"{r['train_min']:.1f}" if r.get("train_min") is not None else ""]
        cells += [f"{r[k]:.4g}" for k in SHOW]
        cells += [f"{r['nrmse_median']/gw['nrmse_median']:.2f}", f"{r['nrmse_mean']/gw['nrmse_mean']:.2f}", f"{r['si_nrmse_median']/gw['si_nrmse_median']:.2f}"]
        lines.append("| " + " | ".join(cells) + " |")
    md = "\n".join(lines) + "\n"
    with open(a.out, "w") as f:
        f.write(md)
    with open(os.path.splitext(a.out)[0] + ".json", "w") as f:
        json.dump(rows, f, indent=1)
    print(md)


if __name__ == "__main__":
    main()
