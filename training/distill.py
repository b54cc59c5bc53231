"""Distillation labels: a trained teacher run labels the views of `envlight dataset` shards with
its SH (decoded SH27) and its pooled feature vector (for the teacher: the 3x4 average pool of the
stride-16 map), for every view and for its horizontal mirror (the student's train-time mirror
then gets the teacher's answer for the mirrored frame, not an approximation of it).

    python3 -m training.distill --teacher runs/teacher --data data/ds_aug data/ds_synth --name T

writes DATA/teacher/NAME/{S_sh.npy f32 [N,27], S_sh_mirror.npy, S_feat.npy f16 [N,F],
S_feat_mirror.npy, info.json}. `python3 -m training.train ... --teacher NAME` reads them back
(`load_labels`) for every --data folder, in the same order as the views.

`--no-mirror` halves the cost (the teacher's forward pass dominates on a CPU): only the views are
labelled; a mirrored view then gets the mirrored SH of the teacher's answer (`sh.mirror_x`, exact
for a mirror-equivariant teacher, approximate for a trained one) and no feature target.
"""
import argparse
import json
import os
import time

import numpy as np
import torch

from . import data as datamod
from . import export
from . import sh as shmod


def label_dir(root, name):
    return os.path.join(root, "teacher", name)


@torch.inference_mode()
def teacher_outputs(model, encoder, x_u8, batch=128, mirror=True):
    """x_u8 [N,3,H,W] uint8 at the teacher's input size -> {"sh": [N,27] f32, "feat": [N,F] f16}
    for the frames and (mirror) "sh_mirror", "feat_mirror" for their mirrors."""
    out = {"sh": [], "feat": []} | ({"sh_mirror": [], "feat_mirror": []} if mirror else {})
    for s in range(0, x_u8.shape[0], batch):
        x = (x_u8[s:s + batch].float() / 255.0).contiguous(memory_format=torch.channels_last)
        for suffix, xi in (("", x), ("_mirror", x.flip(-1)))[: 2 if mirror else 1]:
            y, aux = model(xi, with_aux=True)
            sh = encoder.decode(encoder.graph_output(y))
            sh = torch.nn.functional.pad(sh, (0, 9 - sh.shape[-1])).flatten(1)
            out["sh" + suffix].append(sh.float())
            out["feat" + suffix].append(aux["feat"].half())
    return {k: torch.cat(v).numpy() for k, v in out.items()}


def label(run_dir, root, name, split="train", batch=128, mirror=True):
    model, encoder, info, epoch = export.load_run(run_dir)
    model = model.to(memory_format=torch.channels_last)
    w, h = (int(v) for v in info["config"]["input_size"].lower().split("x"))
    n = np.load(os.path.join(root, f"{split}_sh.npy"), mmap_mode="r").shape[0]
    x, _ = datamod.load_frames_cached(root, split, n, (h, w))
    t0 = time.time()
    out = teacher_outputs(model, encoder, x, batch, mirror)
    d = label_dir(root, name)
    os.makedirs(d, exist_ok=True)
    for k, v in out.items():
        np.save(os.path.join(d, f"{split}_{k}.npy"), v)
    meta = {"teacher_run": run_dir, "epoch": epoch, "input_size": info["config"]["input_size"], "views": n, "mirror": mirror,
            "feat_dim": int(out["feat"].shape[1]), "seconds": time.time() - t0}
    with open(os.path.join(d, "info.json"), "w") as f:
        json.dump(meta, f, indent=2)
    print(f"[distill] {root}/{split}: {n} views{' (+ mirrors)' if mirror else ''} labelled by {run_dir} in {meta['seconds']:.0f} s", flush=True)
    return meta


def load_labels(roots, name, split, counts):
    """Labels of `name` for the first counts[i] views of each root, concatenated (torch tensors).
    Label sets written with --no-mirror get sh_mirror = mirror_x(sh) and feat_mirror = NaN."""
    parts = {k: [] for k in ("sh", "sh_mirror", "feat", "feat_mirror")}
    for root, n in zip(roots, counts):
        d = label_dir(root, name)
        got = {}
        for k in parts:
            path = os.path.join(d, f"{split}_{k}.npy")
            if not os.path.exists(path) and k.endswith("_mirror"):
                continue
            a = np.load(path, mmap_mode="r")
            if a.shape[0] < n:
                raise ValueError(f"{d}: {a.shape[0]} labelled views, {n} needed")
            got[k] = torch.from_numpy(np.array(a[:n], dtype=np.float32))
        got.setdefault("sh_mirror", shmod.mirror_x(got["sh"]))
        got.setdefault("feat_mirror", torch.full_like(got["feat"], float("nan")))
        for k in parts:
            parts[k].append(got[k])
    return {k: torch.cat(v) for k, v in parts.items()}


def targets(labels, idx, mirror):
    """Teacher SH27 and features for a batch (the mirrored frame's labels where mirror is set);
    feature rows are NaN where the label set has no mirrored features (the loss skips them)."""
    m = mirror.view(-1, 1) if mirror is not None else torch.zeros(len(idx), 1, dtype=torch.bool)
    sh = torch.where(m, labels["sh_mirror"][idx], labels["sh"][idx])
    feat = torch.where(m, labels["feat_mirror"][idx], labels["feat"][idx])
    return sh, feat


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--teacher", required=True, help="teacher run directory (best.pt)")
    p.add_argument("--data", nargs="+", required=True)
    p.add_argument("--name", required=True, help="label set name, used by train --teacher NAME")
    p.add_argument("--split", default="train")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--batch", type=int, default=128)
    p.add_argument("--no-mirror", action="store_true", help="label the views only (see the module docs)")
    a = p.parse_args(argv)
    if a.threads > 0:
        torch.set_num_threads(a.threads)
    for root in a.data:
        label(a.teacher, root, a.name, a.split, a.batch, not a.no_mirror)


if __name__ == "__main__":
    main()
