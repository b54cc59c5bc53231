"""Quick speed table for the ladder (untrained weights): ONNX Runtime latency on one thread
(batch 1, Python) and PyTorch training throughput on this CPU. Used to size the training budget;
the official end-to-end timings come from `envlight bench-models`.

    python -m training.experiments.speed [--train-steps 3]
"""
import argparse
import os
import tempfile
import time
import warnings

import numpy as np
import torch

from training import encoding, models

LADDER = [("compact", 0.5, "64x48"), ("compact", 1.0, "64x48"), ("compact", 0.5, "128x96"), ("compact", 0.75, "128x96"),
          ("compact", 1.0, "128x96"), ("compact", 1.5, "128x96"), ("compact", 1.0, "256x192"), ("replica", 1.0, "256x192")]


def main(argv=None):
    import onnxruntime as ort

    p = argparse.ArgumentParser()
    p.add_argument("--train-steps", type=int, default=3)
    p.add_argument("--runs", type=int, default=200)
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args(argv)
    torch.set_num_threads(a.threads)
    warnings.filterwarnings("ignore")
    print("| arch | width | input | params | MMACs | ORT ms median (1 thr) | train img/s (bs 64) |")
    print("|---|---|---|---|---|---|---|")
    for arch, width, size in LADDER:
        w, h = (int(v) for v in size.split("x"))
        enc = encoding.build("log_scale", 9)
        m = models.build(arch, enc.out_dim(), width=width, prior=True, skip_scale=True).eval()
        net = models.Exported(m, enc).eval()
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "m.onnx")
            torch.onnx.export(net, (torch.rand(1, 3, h, w),), path, input_names=["frame"], output_names=["sh"],
                              dynamic_axes={"frame": {0: "N"}}, opset_version=17, dynamo=False)
            so = ort.SessionOptions()
            so.intra_op_num_threads = 1
            so.inter_op_num_threads = 1
            s = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
            x = np.random.rand(1, 3, h, w).astype(np.float32)
            for _ in range(20):
                s.run(None, {"frame": x})
            ts = []
            for _ in range(a.runs):
                t = time.perf_counter()
                s.run(None, {"frame": x})
                ts.append(time.perf_counter() - t)
        m.train()
        m = m.to(memory_format=torch.channels_last)
        opt = torch.optim.AdamW(m.parameters(), 1e-3)
        xb = torch.rand(64, 3, h, w).contiguous(memory_format=torch.channels_last)
        t0 = None
        for i in range(a.train_steps + 1):
            if i == 1:
                t0 = time.perf_counter()
            loss = m(xb).square().mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
        ips = 64 * a.train_steps / (time.perf_counter() - t0)
        print(f"| {arch} | {width} | {size} | {models.count_params(m)/1e6:.2f}M | {models.count_flops(m, (h, w))/1e6:.1f} | "
              f"{np.median(ts)*1e3:.3f} | {ips:.0f} |", flush=True)


if __name__ == "__main__":
    main()
