"""Stability of an ONNX model under a one-level change of every pixel (+1 and -1 of 255), on every
10th validation view: |nrmse(x +- 1) - nrmse(x)| (the issue asks < 0.01), and finiteness on hard
frames (black, white, saturated channels, noise).

    python -m training.experiments.stability --data data/ds1 --onnx model/envlight.onnx [more.onnx ...]
"""
import argparse

import numpy as np
import onnx
import onnxruntime as ort
import torch

from training import compact_graph
from training import data as datamod
from training import metrics as M
from training import report
from training import sh as shmod


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--data", required=True)
    p.add_argument("--onnx", nargs="+", required=True)
    p.add_argument("--every", type=int, default=10)
    a = p.parse_args(argv)
    split = None
    print("| model | views | max abs d nrmse | p99 | median | share > 0.01 | hard frames finite |")
    print("|---|---|---|---|---|---|---|")
    for path in a.onnx:
        m = onnx.load(path)
        meta = {q.key: q.value for q in m.metadata_props}
        dims = [d.dim_value for d in m.graph.input[0].type.tensor_type.shape.dim]
        h, w = dims[2], dims[3]
        split = datamod.Split(a.data, "val", (h, w))
        idx = np.arange(0, len(split), a.every)
        xu8 = split.x[idx].numpy().astype(np.int32)
        eg = split.irr[idx]
        sess = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
        run = lambda xu: report.decode_np(sess.run(["sh"], compact_graph.feeds(sess, (np.clip(xu, 0, 255) / 255.0).astype(np.float32)))[0], meta)
        nr = lambda y: M.nrmse(shmod.irradiance(torch.from_numpy(y).view(-1, 3, 9), split.normals), eg)
        n0 = nr(run(xu8))
        d = torch.maximum((nr(run(xu8 + 1)) - n0).abs(), (nr(run(xu8 - 1)) - n0).abs()).numpy()
        rng = np.random.default_rng(0)
        hard = [np.zeros((1, 3, h, w)), np.ones((1, 3, h, w)), rng.random((4, 3, h, w))]
        for c in range(3):
            x = np.zeros((1, 3, h, w)); x[:, c] = 1.0
            hard.append(x)
        finite = all(np.isfinite(sess.run(["sh"], compact_graph.feeds(sess, x.astype(np.float32)))[0]).all() for x in hard)
        if path == a.onnx[0]:
            def gw(xu):
                v = np.clip(xu, 0, 255) / 255.0
                lin = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).mean(axis=(2, 3))
                out = np.zeros((len(xu), 27), np.float32)
                out[:, [0, 9, 18]] = lin * (4 * np.pi * shmod.C0)
                return out
            g0 = nr(gw(xu8))
            dg = torch.maximum((nr(gw(xu8 + 1)) - g0).abs(), (nr(gw(xu8 - 1)) - g0).abs()).numpy()
            print(f"| gray-world (reference) | {len(idx)} | {dg.max():.4f} | {np.percentile(dg, 99):.4f} | {np.median(dg):.4f} | {(dg > 0.01).mean():.3f} | True |")
        print(f"| {path} | {len(idx)} | {d.max():.4f} | {np.percentile(d, 99):.4f} | {np.median(d):.4f} | {(d > 0.01).mean():.3f} | {finite} |", flush=True)


if __name__ == "__main__":
    main()
