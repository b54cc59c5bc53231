"""training/sh.py against closed forms, and against the Rust implementation where available."""
import json
import math
import os
import shutil
import subprocess

import numpy as np
import pytest
import torch

from training import sh

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_constants_match_contract():
    # src/sh.rs / the guide: 0.282095, 0.488603, 1.092548, 0.315392, 0.546274
    assert sh.C0 == pytest.approx(0.282095, abs=1e-6)
    assert sh.C1 == pytest.approx(0.488603, abs=1e-6)
    assert sh.C2 == pytest.approx(1.092548, abs=1e-6)
    assert sh.C20 == pytest.approx(0.315392, abs=1e-6)
    assert sh.C22 == pytest.approx(0.546274, abs=1e-6)


def _quadrature(n=200_000):
    d = torch.from_numpy(sh.fibonacci_sphere(n)).double()
    return d, 4 * math.pi / n


def test_basis_orthonormal():
    d, w = _quadrature()
    y = sh.eval_basis(d)
    g = (y.T @ y) * w
    assert torch.allclose(g, torch.eye(9, dtype=g.dtype), atol=2e-3)


def test_basis_order_and_axes():
    y = sh.eval_basis(torch.tensor([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]))
    # +x lights basis 3 (x), +y basis 1 (y), +z basis 2 (z)
    assert y[0, 3] == pytest.approx(sh.C1) and y[0, 1] == 0 and y[0, 2] == 0
    assert y[1, 1] == pytest.approx(sh.C1) and y[2, 2] == pytest.approx(sh.C1)
    assert y[2, 6] == pytest.approx(2 * sh.C20)  # 3z^2-1 at z=1
    assert y[0, 8] == pytest.approx(sh.C22) and y[1, 8] == pytest.approx(-sh.C22)


def test_irradiance_of_constant_radiance_is_pi():
    c = torch.zeros(1, 3, 9)
    c[:, :, 0] = 4 * math.pi * sh.C0  # projection of L = 1
    e = sh.irradiance(c, torch.from_numpy(sh.fibonacci_sphere(64)))
    assert torch.allclose(e, torch.full_like(e, math.pi), atol=1e-5)


def test_irradiance_matches_cosine_integral():
    torch.manual_seed(0)
    c = torch.randn(1, 3, 9, dtype=torch.float64)
    d, w = _quadrature()
    rad = torch.einsum("bck,nk->bnc", c, sh.eval_basis(d))  # [1, Nq, 3]
    normals = torch.from_numpy(sh.fibonacci_sphere(16)).double()
    cos = torch.clamp(normals @ d.T, min=0)  # [16, Nq]
    ref = torch.einsum("mn,bnc->bmc", cos, rad) * w
    got = sh.irradiance(c, normals)
    assert torch.allclose(got, ref, atol=2e-3 * ref.abs().max())


def test_mirror_is_exact():
    torch.manual_seed(1)
    c = torch.randn(2, 27)
    d = torch.nn.functional.normalize(torch.randn(100, 3), dim=1)
    dm = d * torch.tensor([-1.0, 1.0, 1.0])
    f = torch.einsum("bck,nk->bnc", c.view(2, 3, 9), sh.eval_basis(dm))
    g = torch.einsum("bck,nk->bnc", sh.mirror_x(c).view(2, 3, 9), sh.eval_basis(d))
    assert torch.allclose(f, g, atol=1e-5)


def _envlight():
    p = os.path.join(ROOT, "target", "release", "envlight")
    return p if os.path.exists(p) else shutil.which("envlight")


def test_cross_check_rust_project_sh():
    """`envlight project-sh` (Rust) vs a numpy projection of the same panorama at yaw=pitch=0."""
    exe = _envlight()
    hdri = os.path.join(ROOT, "..", "shared", "hdri", "courtyard.hdr")
    if exe is None or not os.path.exists(hdri):
        pytest.skip("needs target/release/envlight and ../shared/hdri")
    r = subprocess.run([exe, "project-sh", hdri, "--yaw", "0", "--pitch", "0", "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"project-sh not available: {r.stderr.strip()[:200]}")
    out = json.loads(r.stdout)
    rust = np.asarray(out["sh"] if isinstance(out, dict) else out, dtype=np.float64).reshape(27)
    img = _read_rgbe(hdri)
    ref = _project_equirect(img)
    assert np.allclose(rust, ref.reshape(27), rtol=1e-3, atol=1e-4 * np.abs(ref).max())


def test_cross_check_dataset_irradiance():
    """The dataset's SH27 through training/sh.py vs its directly integrated irradiance (S_irr)."""
    root = os.environ.get("ENVLIGHT_DATASET", os.path.join(ROOT, "data", "ds1"))
    if not os.path.exists(os.path.join(root, "val_sh.npy")):
        pytest.skip("no real dataset (set ENVLIGHT_DATASET)")
    man = json.load(open(os.path.join(root, "manifest.json")))
    normals = torch.tensor(man["normals"], dtype=torch.float32)
    s = torch.from_numpy(np.load(os.path.join(root, "val_sh.npy"))[:200])
    e = torch.from_numpy(np.load(os.path.join(root, "val_irr.npy"))[:200])
    ep = sh.irradiance(s.view(-1, 3, 9), normals)
    err = (ep - e).flatten(1).norm(dim=1) / e.flatten(1).norm(dim=1)
    # only bands >= 4 are missing from SH27 (A_3 = 0): a few percent at most
    assert float(err.median()) < 0.05, float(err.median())


def _read_rgbe(path):
    """Minimal Radiance RGBE reader (new-style RLE), for the cross-check only."""
    with open(path, "rb") as f:
        data = f.read()
    i = data.index(b"\n\n") + 2
    j = data.index(b"\n", i)
    dims = data[i:j].split()
    h, w = int(dims[1]), int(dims[3])
    p = j + 1
    out = np.zeros((h, w, 4), np.uint8)
    buf = np.frombuffer(data, np.uint8)
    for y in range(h):
        assert buf[p] == 2 and buf[p + 1] == 2
        p += 4
        for c in range(4):
            x = 0
            while x < w:
                n = int(buf[p]); p += 1
                if n > 128:
                    n -= 128
                    out[y, x:x + n, c] = buf[p]; p += 1
                else:
                    out[y, x:x + n, c] = buf[p:p + n]; p += n
                x += n
    e = out[..., 3].astype(np.int32)
    scale = np.where(e > 0, np.ldexp(1.0, e - 136), 0.0)
    return out[..., :3].astype(np.float64) * scale[..., None]


def _project_equirect(img):
    h, w, _ = img.shape
    v = (np.arange(h) + 0.5) / h
    u = (np.arange(w) + 0.5) / w
    theta = v * np.pi  # from +y
    phi = (u - 0.5) * 2 * np.pi  # 0 -> +z, grows toward +x
    st, ct = np.sin(theta), np.cos(theta)
    x = st[:, None] * np.sin(phi)[None]
    y = np.repeat(ct[:, None], w, 1)
    z = st[:, None] * np.cos(phi)[None]
    d = torch.from_numpy(np.stack([x, y, z], -1).reshape(-1, 3))
    basis = sh.eval_basis(d).numpy()
    # exact solid angle of each pixel row
    t0 = np.arange(h) / h * np.pi
    t1 = (np.arange(h) + 1) / h * np.pi
    dw = (np.cos(t0) - np.cos(t1)) * (2 * np.pi / w)
    wts = np.repeat(dw[:, None], w, 1).reshape(-1)
    return np.einsum("nc,nk,n->ck", img.reshape(-1, 3), basis, wts)


def test_chroma_loss_matches_metric_and_has_gradient():
    """The chroma training loss is the judged chroma_deg in radians, with finite gradients even
    when prediction and truth agree exactly (where d/dx acos is infinite)."""
    from training import metrics as M

    g = torch.Generator().manual_seed(0)
    eg = torch.rand(8, 512, 3, generator=g) * 5
    ep = (eg * torch.tensor([1.1, 1.0, 0.8])).requires_grad_()
    assert torch.allclose(torch.rad2deg(M.chroma_rad(ep, eg)), M.chroma_deg(ep, eg), atol=1e-3)
    # a pure intensity change has no chroma error
    same = (eg * 3.0).requires_grad_()
    assert M.chroma_rad(same, eg).max().item() < 1e-4
    M.chroma_rad(same, eg).sum().backward()
    assert torch.isfinite(same.grad).all()


def test_error_decomposition_separates_scale_and_shape():
    """A prediction twice as bright as the truth is all scale error (shape error 0, log2 +1); a
    correctly-scaled constant (gray-world-like) prediction of a directional light is all shape."""
    from training.experiments.error_decomposition import decompose

    rng = np.random.default_rng(0)
    gt = rng.normal(size=(4, 27)) * 0.1
    gt.reshape(4, 3, 9)[:, :, 0] = 1.0  # positive DC
    normals = sh.fibonacci_sphere(512).astype(np.float64)
    d = decompose(2.0 * gt, gt, normals)
    assert np.allclose(d["plain"], 1.0) and np.allclose(d["gt_shape"], 1.0)
    assert np.allclose(d["gt_scale"], 0.0, atol=1e-9) and np.allclose(d["si"], 0.0, atol=1e-9)
    assert np.allclose(d["log2_scale"], 1.0)
    flat = np.zeros_like(gt)
    flat.reshape(4, 3, 9)[:, :, 0] = 1.0
    d = decompose(flat, gt, normals)
    assert np.allclose(d["log2_scale"], 0.0) and np.allclose(d["gt_shape"], 0.0, atol=1e-9)
    assert (d["gt_scale"] > 0.05).all()
