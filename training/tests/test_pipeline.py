"""Synthetic shards in the DESIGN.md format -> train -> export (ONNX vs torch) -> report."""
import json
import os
import subprocess
import sys

import numpy as np
import onnx
import pytest
import torch

from training import compact_graph, data, distill, export, models, report, sh, train

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_fake_shards_follow_design(shards_dir):
    assert np.load(os.path.join(shards_dir, "train_frames.npy")).dtype == np.uint8
    assert np.load(os.path.join(shards_dir, "train_frames.npy")).shape[1:] == (192, 256, 3)
    assert np.load(os.path.join(shards_dir, "train_sh.npy")).shape[1:] == (27,)
    assert np.load(os.path.join(shards_dir, "train_irr.npy")).shape[1:] == (512, 3)
    assert np.load(os.path.join(shards_dir, "train_luv.npy")).dtype == np.float16
    assert np.load(os.path.join(shards_dir, "train_meta.npy")).shape[1:] == (8,)
    man = json.load(open(os.path.join(shards_dir, "manifest.json")))
    assert len(man["normals"]) == 512 and set(man["splits"]) >= {"train", "val"}


def test_mirror_batch(shards_dir):
    s = data.Split(shards_dir, "train", (96, 128))
    idx = torch.arange(4)
    x0, sh0, irr0, _ = s.batch(idx)
    x1, sh1, irr1, _ = s.batch(idx, torch.tensor([True, False, True, False]))
    assert torch.equal(x1[0], x0[0].flip(-1)) and torch.equal(x1[1], x0[1])
    assert torch.allclose(sh1[0], sh.mirror_x(sh0[0]))
    # mirrored irradiance at n == original at mirror(n) (up to the nearest-normal residual)
    nm = s.normals * torch.tensor([-1.0, 1.0, 1.0])
    direct = sh.irradiance(sh0[:1].view(1, 3, 9), nm)
    rel = (irr1[:1] - direct).norm() / direct.norm()
    assert float(rel) < 0.05


def test_train_export_report(shards_dir, tmp_path):
    out = str(tmp_path / "run")
    train.main(["--data", shards_dir, "--out", out, "--epochs", "2", "--batch-size", "16", "--input-size", "64x48",
                "--threads", "1", "--luv-weight", "0.2", "--width", "0.5"])
    for f in ["config.json", "metrics.json", "best.pt", "model.onnx", "summary.json", "model.onnx.json"]:
        assert os.path.exists(os.path.join(out, f)), f
    hist = json.load(open(os.path.join(out, "metrics.json")))
    assert len(hist) == 2 and np.isfinite(hist[-1]["val_nrmse_mean"])
    rep = json.load(open(os.path.join(out, "model.onnx.json")))
    assert rep["ok"] and rep["max_abs_diff_vs_torch"] <= 1e-4
    m = onnx.load(os.path.join(out, "model.onnx"))
    meta = {p.key: p.value for p in m.metadata_props}
    assert meta["envlight.encoding"] == "log_scale" and meta["envlight.sh_order"] == "2"
    assert [i.name for i in m.graph.input] == ["frame"] and [o.name for o in m.graph.output] == ["sh"]
    assert m.graph.input[0].type.tensor_type.shape.dim[0].dim_param  # dynamic batch
    assert m.opset_import[0].version >= 17
    assert m.graph.output[0].type.tensor_type.shape.dim[1].dim_value == 28  # static K (Rust checks it)
    assert not any(i.name.startswith("model.luv") for i in m.graph.initializer)  # no LUV decoder
    # the ONNX holds exactly the inference parameters (no training-only branch)
    info = json.load(open(os.path.join(out, "config.json")))
    n_onnx = sum(int(np.prod(i.dims)) for i in m.graph.initializer)
    assert n_onnx <= info["params"] + 64
    md = str(tmp_path / "report.md")
    report.main(["--data", shards_dir, "--runs", out, "--out", md, "--timing-runs", "5"])
    assert "gray-world" in open(md).read()
    # the shipped form: members averaged in SH space + gray-world blend, one linear-encoded graph
    comb = str(tmp_path / "comb.onnx")
    rep = export.export_combined([out, out], 0.6, comb)
    assert rep["ok"] and rep["output_dim"] == 27
    mc = onnx.load(comb)
    meta = {p.key: p.value for p in mc.metadata_props}
    assert meta["envlight.encoding"] == "linear" and mc.graph.output[0].type.tensor_type.shape.dim[1].dim_value == 27
    import onnxruntime as ort
    sess = ort.InferenceSession(comb, providers=["CPUExecutionProvider"])
    single = ort.InferenceSession(os.path.join(out, "model.onnx"), providers=["CPUExecutionProvider"])
    x = np.random.default_rng(0).random((3, 3, 48, 64), dtype=np.float32)
    y = sess.run(["sh"], compact_graph.feeds(sess, x))[0]
    s1 = report.decode_np(single.run(["sh"], compact_graph.feeds(single, x))[0], meta | {"envlight.encoding": "log_scale"})
    # the graph's sRGB decoding (models.srgb_to_linear, within 0.1% of the exact curve)
    lin = models.srgb_to_linear(torch.from_numpy(x)).double().numpy().mean(axis=(2, 3))
    gw = np.zeros((3, 27), np.float32)
    gw[:, [0, 9, 18]] = lin * (4 * np.pi * sh.C0)
    assert np.allclose(y, 0.6 * s1 + 0.4 * gw, rtol=1e-4, atol=1e-5)


def test_sh_order_1_and_linear(shards_dir, tmp_path):
    out = str(tmp_path / "l1")
    train.main(["--data", shards_dir, "--out", out, "--epochs", "1", "--batch-size", "16", "--input-size", "64x48",
                "--threads", "1", "--sh-order", "1", "--encoding", "linear", "--width", "0.5", "--input-jitter", "3", "--pixel-noise", "1.5"])
    m = onnx.load(os.path.join(out, "model.onnx"))
    assert m.graph.output[0].type.tensor_type.shape.dim[1].dim_value == 12


def test_ddp_two_processes_gloo(shards_dir, tmp_path):
    """2 CPU processes on gloo for a few steps (what CI runs via training/smoke.sh)."""
    out = str(tmp_path / "ddp")
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=ROOT)
    cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc_per_node", "2", "--master_port", "29561", "-m", "training.train",
           "--data", shards_dir, "--out", out, "--epochs", "2", "--batch-size", "8", "--input-size", "64x48", "--threads", "1",
           "--width", "0.5", "--max-steps", "4"]
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    cfg = json.load(open(os.path.join(out, "config.json")))
    assert cfg["world_size"] == 2
    assert os.path.exists(os.path.join(out, "model.onnx"))


def test_ema_update_and_training(shards_dir, tmp_path):
    """update_ema is the exponential average (parameters and BatchNorm statistics), and a run with
    --ema checkpoints and exports the averaged weights."""
    a = torch.nn.Sequential(torch.nn.Linear(3, 2), torch.nn.BatchNorm1d(2))
    b = torch.nn.Sequential(torch.nn.Linear(3, 2), torch.nn.BatchNorm1d(2))
    b[1].running_mean.fill_(2.0)
    b[1].num_batches_tracked.fill_(7)
    want = [0.25 * pa + 0.75 * pb for pa, pb in zip(a.parameters(), b.parameters())]
    train.update_ema(a, b, 0.25)
    assert all(torch.allclose(p, w) for p, w in zip(a.parameters(), want))
    assert torch.allclose(a[1].running_mean, torch.full((2,), 1.5)) and int(a[1].num_batches_tracked) == 7
    out = str(tmp_path / "ema")
    train.main(["--data", shards_dir, "--out", out, "--epochs", "1", "--batch-size", "16", "--input-size", "64x48",
                "--threads", "1", "--width", "0.5", "--ema", "0.9"])
    rep = json.load(open(os.path.join(out, "model.onnx.json")))
    assert rep["ok"] and json.load(open(os.path.join(out, "config.json")))["config"]["ema"] == 0.9


def test_teacher_clip_head_and_distillation(shards_dir, tmp_path):
    """A lite0 teacher with the clip head exports `sh` + `clip`; its labels (views and mirrors)
    drive a student with feature distillation; the blended export keeps `clip`."""
    import onnxruntime as ort

    teacher = str(tmp_path / "teacher")
    train.main(["--data", shards_dir, "--out", teacher, "--arch", "lite0", "--pretrained", "0", "--input-size", "128x96",
                "--epochs", "1", "--batch-size", "8", "--max-steps", "2", "--threads", "1", "--clip-head", "1"])
    sess = ort.InferenceSession(os.path.join(teacher, "model.onnx"), providers=["CPUExecutionProvider"])
    assert [o.name for o in sess.get_outputs()] == ["sh", "clip"] and sess.get_outputs()[1].shape == ["N", 3]
    hist = json.load(open(os.path.join(teacher, "metrics.json")))
    assert np.isfinite(hist[-1]["val_clip_log_err_median"])  # fake shards have clipped views
    distill.main(["--teacher", teacher, "--data", shards_dir, "--name", "T", "--threads", "1"])
    labels = distill.load_labels([shards_dir], "T", "train", [48])
    # the mirrored labels are the teacher's answer for the flipped frame
    model, enc, _, _ = export.load_run(teacher)
    s = data.Split(shards_dir, "train", (96, 128))
    with torch.no_grad():
        y = model(s.x[:2].float().flip(-1) / 255.0)
    want = enc.decode(enc.graph_output(y)).flatten(1)
    sh_t, feat_t = distill.targets(labels, torch.arange(2), torch.tensor([True, False]))
    assert torch.allclose(sh_t[0], want[0], atol=1e-4) and torch.allclose(sh_t[1], labels["sh"][1])
    assert feat_t.shape == (2, 112 * 12)
    # --no-mirror: views only; mirrored views get the mirrored SH and no feature target
    distill.main(["--teacher", teacher, "--data", shards_dir, "--name", "T1", "--threads", "1", "--no-mirror"])
    one = distill.load_labels([shards_dir], "T1", "train", [48])
    assert torch.allclose(one["sh"], labels["sh"], atol=1e-5)
    assert torch.allclose(one["sh_mirror"], sh.mirror_x(one["sh"])) and torch.isnan(one["feat_mirror"]).all()
    student = str(tmp_path / "student")
    train.main(["--data", shards_dir, "--out", student, "--plan", "s16", "--input-size", "64x48", "--epochs", "1",
                "--batch-size", "16", "--threads", "1", "--clip-head", "1", "--teacher", "T", "--w-feat", "0.1"])
    last = json.load(open(os.path.join(student, "metrics.json")))[-1]
    assert last["train_kd"] > 0 and last["train_feat"] > 0 and last["train_clip"] > 0
    onnx_student = onnx.load(os.path.join(student, "model.onnx"))
    assert not any("adapter" in i.name for i in onnx_student.graph.initializer)  # training-only
    comb = str(tmp_path / "comb_clip.onnx")
    rep = export.export_combined([student], 0.7, comb)
    assert rep["ok"] and rep["outputs"] == ["sh", "clip"]


def test_clip_loss_ignores_views_without_clipped_pixels():
    cfg = train.parse_args(["--data", "x", "--out", "y", "--w-clip", "1.0"])
    loss = train.Loss(cfg, torch.from_numpy(sh.fibonacci_sphere(16)), 9)
    pred = torch.zeros(3, 3, requires_grad=True)
    gt = torch.tensor([[0.1, 2.0, 2.0, 2.0], [0.0, 0.0, 0.0, 0.0], [0.2, 1.0, 1.0, 1.0]])
    value, _ = loss.clip(pred, gt)
    value.backward()
    assert float(value.detach()) == pytest.approx(np.log(2.0) / 2)  # mean over the 2 clipped views
    assert torch.equal(pred.grad[1], torch.zeros(3))
