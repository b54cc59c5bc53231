"""Reading `envlight dataset` shards (docs/DESIGN.md) with numpy alone, plus train-time mirroring.

Per split S: S_frames.npy uint8 [N,192,256,3] sRGB, S_sh.npy f32 [N,27], S_irr.npy f32 [N,512,3]
(directly integrated irradiance at manifest['normals']), S_luv.npy f16 [N,48,64,3], S_meta.npy f32 [N,8],
S_clip.npy f32 [N,4] (clipped fraction, mean true radiance R, G, B behind the clipped pixels; older
shards without it read as "no clipped pixels", so the clip loss ignores them).
"""
import json
import os

import numpy as np
import torch
import torch.nn.functional as F

from . import sh as shmod


def load_manifest(root):
    with open(os.path.join(root, "manifest.json")) as f:
        return json.load(f)


def resize_frames(frames_u8: np.ndarray, h: int, w: int, chunk: int = 512) -> torch.Tensor:
    """[N,H0,W0,3] uint8 -> [N,3,h,w] uint8 (sRGB), to be divided by 255 for the model.

    Downscaling is an area (box) filter, exact for the integer factors 2 and 4 used by the
    ladder (256x192 -> 128x96 / 64x48); the Rust side (frame::to_model_input) should resize
    the same way for the model to see what it was trained on.
    """
    n = frames_u8.shape[0]
    out = torch.empty((n, 3, h, w), dtype=torch.uint8)
    for s in range(0, n, chunk):
        x = torch.from_numpy(np.array(frames_u8[s:s + chunk])).permute(0, 3, 1, 2)
        if x.shape[-2:] != (h, w):
            # like frame.rs (fast_image_resize Box convolution on 8-bit pixels): average, round to u8
            x = torch.round(F.interpolate(x.float(), size=(h, w), mode="area")).clamp(0, 255).to(torch.uint8)
        out[s:s + chunk] = x
    return out


_LUT = shmod.srgb_to_linear(torch.arange(256, dtype=torch.float64) / 255.0)


def frame_mean_linear(frames_u8: np.ndarray, chunk: int = 256) -> torch.Tensor:
    """Mean linear (sRGB-decoded) colour of each full-size frame, [N, 3], via per-frame histograms."""
    n = frames_u8.shape[0]
    out = torch.empty((n, 3), dtype=torch.float32)
    for s in range(0, n, chunk):
        f = torch.from_numpy(np.array(frames_u8[s:s + chunk]))  # [b, H, W, 3] u8
        b = f.shape[0]
        v = f.reshape(b, -1, 3).permute(0, 2, 1).long()  # [b, 3, P]
        keys = (torch.arange(b * 3).view(b, 3, 1) * 256 + v).flatten()
        counts = torch.bincount(keys, minlength=b * 3 * 256).view(b, 3, 256).double()
        out[s:s + b] = ((counts @ _LUT) / v.shape[-1]).float()
    return out


def load_frames_cached(root, split, n, input_hw):
    """Resized frames + gray-world statistic, cached as ROOT/cache/SPLIT_HxW_N.pt (atomic write)."""
    h, w = input_hw
    cdir = os.path.join(root, "cache")
    path = os.path.join(cdir, f"{split}_{h}x{w}_{n}.pt")
    src = os.path.join(root, f"{split}_frames.npy")
    if os.path.exists(path) and os.path.getmtime(path) >= os.path.getmtime(src):
        d = torch.load(path)
        return d["x"], d["mean_lin"]
    frames = np.load(src, mmap_mode="r")[:n]
    x = resize_frames(frames, h, w)
    m = frame_mean_linear(frames)
    try:
        os.makedirs(cdir, exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        torch.save({"x": x, "mean_lin": m}, tmp)
        os.replace(tmp, path)
    except OSError:
        pass
    return x, m


class Split:
    """One split held in memory at the model's input size."""

    def __init__(self, root, split, input_hw, want_luv=False, limit=None, rank_slice=None):
        p = lambda name: os.path.join(root, f"{split}_{name}.npy")
        if not os.path.exists(p("sh")):
            raise FileNotFoundError(f"{root}: split '{split}' has no shards ({p('sh')})")
        man = load_manifest(root)
        self.normals = torch.tensor(np.asarray(man["normals"], dtype=np.float32))
        sh = np.load(p("sh"), mmap_mode="r")
        n = sh.shape[0] if limit is None else min(limit, sh.shape[0])
        idx = np.arange(n)
        self.index = idx
        self.sh = torch.from_numpy(np.array(sh[:n], dtype=np.float32))
        self.irr = torch.from_numpy(np.array(np.load(p("irr"), mmap_mode="r")[:n], dtype=np.float32))
        self.meta = torch.from_numpy(np.array(np.load(p("meta"), mmap_mode="r")[:n], dtype=np.float32))
        # Mirroring a frame does not change which pixels clip or the radiance behind them.
        self.clip = (torch.from_numpy(np.array(np.load(p("clip"), mmap_mode="r")[:n], dtype=np.float32))
                     if os.path.exists(p("clip")) else torch.zeros(n, 4))
        self.x, self.frame_mean_lin = load_frames_cached(root, split, n, input_hw)
        self.luv = None
        if want_luv:
            # LUV normalised to ~unit range: L/100, u/100, v/100
            self.luv = torch.from_numpy(np.array(np.load(p("luv"), mmap_mode="r")[:n], dtype=np.float32)).permute(0, 3, 1, 2) / 100.0
        views = [v for v in man.get("views", []) if v.get("split") == split]
        self.panorama = [v.get("panorama", "?") for v in views][:n] if len(views) >= n else ["?"] * n
        # Irradiance beyond band 2 (bands >= 4; A_3 = 0): kept so mirrored targets stay near-exact.
        m = shmod.irradiance_matrix(self.normals, 2)
        self.residual = self.irr - torch.einsum("bck,nk->bnc", self.sh.view(-1, 3, 9), m)
        mirrored = self.normals * torch.tensor([-1.0, 1.0, 1.0])
        self.mirror_perm = torch.cdist(mirrored, self.normals).argmin(dim=1)
        self.irr_matrix = m

    def __len__(self):
        return self.x.shape[0]

    def every(self, k):
        """Keep every k-th view (all panoramas, fewer views each): a cheaper validation pass for
        slow nets. Returns self."""
        if k > 1:
            keep = torch.arange(0, len(self), k)
            for name in ("sh", "irr", "meta", "x", "frame_mean_lin", "clip", "residual"):
                setattr(self, name, getattr(self, name)[keep])
            self.panorama = [self.panorama[i] for i in keep.tolist()]
            self.index = self.index[keep.numpy()]
        return self

    def batch(self, idx: torch.Tensor, mirror: torch.Tensor = None):
        """Batch at indices; `mirror` (bool [B]) flips frames horizontally with exact SH."""
        x = self.x[idx].float() / 255.0
        sh = self.sh[idx]
        irr = self.irr[idx]
        luv = self.luv[idx] if self.luv is not None else None
        if mirror is not None and bool(mirror.any()):
            m = mirror
            x[m] = x[m].flip(-1)
            sh_m = shmod.mirror_x(sh[m])
            sh = sh.clone()
            sh[m] = sh_m
            irr = irr.clone()
            irr[m] = torch.einsum("bck,nk->bnc", sh_m.view(-1, 3, 9), self.irr_matrix) + self.residual[idx[m]][:, self.mirror_perm]
            if luv is not None:
                luv = luv.clone()
                luv[m] = luv[m].flip(-1)
        return x, sh, irr, luv


class ConcatSplit:
    """Several train splits (e.g. real and synthetic views) as one; same interface as Split.

    All parts must share the normal set (every `envlight dataset` run uses the same 512
    Fibonacci normals), so irradiance targets are comparable.
    """

    def __init__(self, parts):
        for p in parts[1:]:
            if not torch.equal(p.normals, parts[0].normals):
                raise ValueError("datasets were written with different normal sets")
        self.parts = parts
        self.normals = parts[0].normals
        self.irr_matrix = parts[0].irr_matrix
        cat = lambda name: torch.cat([getattr(p, name) for p in parts])
        self.sh, self.irr, self.meta, self.x, self.clip = cat("sh"), cat("irr"), cat("meta"), cat("x"), cat("clip")
        self.frame_mean_lin, self.residual = cat("frame_mean_lin"), cat("residual")
        self.luv = cat("luv") if all(p.luv is not None for p in parts) else None
        self.panorama = [n for p in parts for n in p.panorama]
        self.mirror_perm = parts[0].mirror_perm
        self.index = np.arange(self.x.shape[0])

    __len__ = Split.__len__
    batch = Split.batch
