"""Export a trained run to one self-contained ONNX file (opset 17, dynamic batch, no LUV decoder).

    python -m training.export --run runs/compact128 [--out model/envlight.onnx]

Input `frame` float32 [N,3,H,W] (sRGB/255), output `sh` float32 [N,K] and, for runs trained with
--clip-head, the second output `clip` float32 [N,3] (docs/DESIGN.md); metadata_props carry
`envlight.encoding` and `envlight.sh_order` (docs/DESIGN.md). The file is checked against
PyTorch with onnxruntime (max abs difference <= 1e-4) and the result goes to OUT.json.
"""
import argparse
import json
import os
import warnings

import numpy as np
import onnx
import torch

from . import compact_graph
from . import encoding as encmod
from . import models
from . import sh as shmod

OPSET = 17
TOL = 1e-4


def load_run(run_dir, which="best.pt"):
    ck = torch.load(os.path.join(run_dir, which), map_location="cpu", weights_only=False)
    info = ck["info"]
    cfg = info["config"]
    n = shmod.n_coeffs(cfg["sh_order"])
    encoder = encmod.build(cfg["encoding"], n)
    encoder.load_state_dict(ck["encoder"])
    # pretrained=False: the weights come from the checkpoint, the ImageNet file is not needed here.
    model = models.build(cfg["arch"], encoder.out_dim(), width=cfg["width"], dropout=cfg["dropout"], luv=False,
                         prior=int(cfg.get("gray_prior", 0)), skip_scale=cfg["encoding"] == "log_scale",
                         clip=bool(cfg.get("clip_head", 0)), plan=cfg.get("plan", "base"), cut=cfg.get("cut", 16),
                         pretrained=False, head=cfg.get("head", 256))
    state = {k: v for k, v in ck["model"].items() if not k.startswith("luv.")}
    model.load_state_dict(state)
    model.eval()
    encoder.eval()
    return model, encoder, info, ck.get("epoch")


def export_run(run_dir, out_path, which="best.pt"):
    import onnxruntime as ort

    model, encoder, info, epoch = load_run(run_dir, which)
    cfg = info["config"]
    w, h = (int(v) for v in cfg["input_size"].lower().split("x"))
    net = models.Exported(model, encoder).eval()
    gen = torch.Generator().manual_seed(0)
    dummy = torch.rand(2, 3, h, w, generator=gen)
    tmp = out_path + ".tmp"
    m = _to_onnx(net, dummy, tmp, {"sh": encoder.out_dim(), "clip": 3} if model.clip_head is not None else {"sh": encoder.out_dim()})
    meta = {
        "envlight.encoding": encoder.onnx_name,
        "envlight.sh_order": str(cfg["sh_order"]),
        "envlight.arch": cfg["arch"],
        "envlight.width": str(cfg["width"]),
        "envlight.input_size": cfg["input_size"],
        "envlight.train_encoding": cfg["encoding"],
        "envlight.run": os.path.basename(os.path.normpath(run_dir)),
        "envlight.epoch": str(epoch),
    }
    _save_onnx(m, meta, tmp, out_path)
    for init in m.graph.initializer:
        assert init.data_location != onnx.TensorProto.EXTERNAL, "external data in export"

    sess = ort.InferenceSession(out_path, providers=["CPUExecutionProvider"])
    names = [o.name for o in sess.get_outputs()]
    probes = {
        "random_b5": torch.rand(5, 3, h, w, generator=gen),
        "black": torch.zeros(1, 3, h, w),
        "white": torch.ones(1, 3, h, w),
        "red": torch.cat([torch.ones(1, 1, h, w), torch.zeros(1, 2, h, w)], 1),
    }
    max_diff = _max_abs_diff(net, sess, names, probes)
    return _write_report(out_path, max_diff, meta, h, w, names, output_dim=encoder.out_dim())


def _to_onnx(net, dummy, path, outputs):
    """torch -> ONNX with the outputs `outputs` ({name: K}), each pinned to [N, K]: reshapes in the
    graph can hide the static K from the exporter, and the Rust loader checks it (the values are
    verified against torch by the callers). The graph then goes through compact_graph.rewrite."""
    warnings.filterwarnings("ignore", message="Converting a tensor to a Python integer")
    names = list(outputs)
    torch.onnx.export(net, (dummy,), path, input_names=["frame"], output_names=names,
                      dynamic_axes={"frame": {0: "N"}, **{n: {0: "N"} for n in names}}, opset_version=OPSET,
                      do_constant_folding=True, dynamo=False)
    m = onnx.load(path)
    for out in m.graph.output:
        shape = out.type.tensor_type.shape
        del shape.dim[:]
        shape.dim.add().dim_param = "N"
        shape.dim.add().dim_value = outputs[out.name]
    # Whole-tensor ops for what the exporter spells out (training/compact_graph.py; issue #27).
    m, _ = compact_graph.rewrite(m)
    return m


def _save_onnx(m, meta, tmp, out_path):
    """Sets the metadata_props `meta` ({key: value}) and the producer of the exported model `m`,
    checks it and saves it as one self-contained file at `out_path`; removes the exporter's `tmp`."""
    del m.metadata_props[:]
    for k, v in meta.items():
        p = m.metadata_props.add()
        p.key, p.value = k, v
    m.producer_name = "envlight-training"
    onnx.checker.check_model(m)
    onnx.save_model(m, out_path, save_as_external_data=False)
    os.remove(tmp)


def _max_abs_diff(net, sess, names, probes):
    """Max |onnxruntime - torch| over all outputs `names` of the probe inputs `probes` ({name:
    frame}); asserts each output's shape matches and its values are finite."""
    max_diff = 0.0
    with torch.no_grad():
        for name, x in probes.items():
            refs = net(x)
            refs = refs if isinstance(refs, tuple) else (refs,)
            for ref, got in zip(refs, sess.run(names, compact_graph.feeds(sess, x.numpy()))):
                ref = ref.numpy()
                assert got.shape == ref.shape, (name, got.shape, ref.shape)
                assert np.all(np.isfinite(got)), name
                max_diff = max(max_diff, float(np.max(np.abs(got - ref))))
    return max_diff


def _write_report(out_path, max_diff, meta, h, w, names, label="", **extra):
    """Writes the export's check to OUT.json (the `extra` entries after "input", in order), prints
    it and exits when the ONNX outputs differ from torch by more than TOL; returns the report."""
    ok = max_diff <= TOL
    report = {"onnx": out_path, "bytes": os.path.getsize(out_path), "opset": OPSET, "max_abs_diff_vs_torch": max_diff,
              "tolerance": TOL, "ok": ok, "metadata": meta, "input": [None, 3, h, w], **extra, "outputs": names}
    with open(out_path + ".json", "w") as f:
        json.dump(report, f, indent=2)
    print(f"[export] {label}{out_path}: {report['bytes']} bytes, max |onnx - torch| = {max_diff:.2e} ({'ok' if ok else 'FAIL'})", flush=True)
    if not ok:
        raise SystemExit(f"export mismatch {max_diff} > {TOL}")
    return report


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", required=True)
    p.add_argument("--out", default=None, help="default RUN/model.onnx")
    p.add_argument("--checkpoint", default="best.pt")
    p.add_argument("--ensemble", nargs="*", default=None, help="more runs to average with --run in SH space (one graph)")
    p.add_argument("--cnn-weight", type=float, default=1.0, help="w in sh = w*cnn + (1-w)*gray_world (1 = no blend)")
    a = p.parse_args(argv)
    if a.ensemble is not None or a.cnn_weight < 1.0:
        export_combined([a.run] + list(a.ensemble or []), a.cnn_weight, a.out or os.path.join(a.run, "combined.onnx"))
    else:
        export_run(a.run, a.out or os.path.join(a.run, "model.onnx"), a.checkpoint)



class Combined(torch.nn.Module):
    """Several trained runs (same input size) averaged in SH space, optionally blended with the
    gray-world estimate: sh = w * mean_k(sh_k) + (1 - w) * sh_gray_world, where sh_gray_world is the
    frame's mean linear colour as constant radiance (L0 only). Exported with encoding `linear`.
    Members with a clip head contribute the mean of their `clip` outputs as the second output."""

    def __init__(self, members, gw_weight):
        super().__init__()
        self.members = torch.nn.ModuleList(members)
        self.w = float(gw_weight)

    def has_clip(self):
        return any(m.model.clip_head is not None for m in self.members)

    def forward(self, frame):
        acc, clips = None, []
        for m in self.members:
            out = m(frame)
            if isinstance(out, tuple):
                out, c = out
                clips.append(c)
            s = m.encoder.decode(out)  # [B, 3, n]
            if s.shape[-1] < 9:
                s = torch.nn.functional.pad(s, (0, 9 - s.shape[-1]))
            acc = s if acc is None else acc + s
        sh = acc / len(self.members)
        if self.w < 1.0:
            g = models.srgb_to_linear(frame).mean(dim=(2, 3))  # [B, 3]
            gw = torch.nn.functional.pad((g * (4.0 * np.pi * shmod.C0)).unsqueeze(-1), (0, 8))
            sh = self.w * sh + (1.0 - self.w) * gw
        if clips:
            return sh.flatten(1), sum(clips) / len(clips)
        return sh.flatten(1)


def export_combined(runs, gw_weight, out_path):
    import onnxruntime as ort

    members, sizes, names = [], set(), []
    for r in runs:
        model, encoder, info, epoch = load_run(r)
        members.append(models.Exported(model, encoder).eval())
        sizes.add(info["config"]["input_size"])
        names.append(f"{os.path.basename(os.path.normpath(r))}@{epoch}")
    assert len(sizes) == 1, f"members need one input size, got {sizes}"
    w, h = (int(v) for v in sizes.pop().lower().split("x"))
    net = Combined(members, gw_weight).eval()
    gen = torch.Generator().manual_seed(0)
    tmp = out_path + ".tmp"
    m = _to_onnx(net, torch.rand(2, 3, h, w, generator=gen), tmp, {"sh": 27, "clip": 3} if net.has_clip() else {"sh": 27})
    meta = {"envlight.encoding": "linear", "envlight.sh_order": "2", "envlight.arch": "combined",
            "envlight.members": ",".join(names), "envlight.gray_world_blend": str(1.0 - gw_weight),
            "envlight.input_size": f"{w}x{h}"}
    _save_onnx(m, meta, tmp, out_path)
    sess = ort.InferenceSession(out_path, providers=["CPUExecutionProvider"])
    names = [o.name for o in sess.get_outputs()]
    probes = {"random_b5": torch.rand(5, 3, h, w, generator=gen), "black": torch.zeros(1, 3, h, w),
              "white": torch.ones(1, 3, h, w)}
    max_diff = _max_abs_diff(net, sess, names, probes)
    return _write_report(out_path, max_diff, meta, h, w, names, "combined ", output_dim=27, members=runs)


if __name__ == "__main__":
    main()
