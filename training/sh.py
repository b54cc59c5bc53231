"""The SH contract of src/sh.rs, mirrored in torch/numpy for losses and metrics.

Layout: packed[c*9 + i], channel c in (R, G, B), basis i in the order
    1, y, z, x, xy, yz, 3z^2-1, xz, x^2-y^2
with the real-SH normalisation constants below and no Condon-Shortley sign. Axes are
Unity camera space (+x right, +y up, +z forward). Coefficients are projections of linear
radiance; irradiance is E(n) = sum_l A_l c_i Y_i(n), A = (pi, 2pi/3, pi/4) (Ramamoorthi &
Hanrahan 2001). Cross-checked against the Rust implementation by training/tests/test_sh.py
(via `envlight project-sh` and the dataset's own SH/irradiance arrays when available).
"""
import math

import numpy as np
import torch

# Y_00 = 1/(2 sqrt(pi)); Y_1m = sqrt(3/(4pi)); Y_2,{-2,-1,1} = sqrt(15/(4pi));
# Y_20 = sqrt(5/(16pi)) (times 3z^2-1); Y_22 = sqrt(15/(16pi)) (times x^2-y^2).
C0 = 0.5 / math.sqrt(math.pi)            # 0.282095
C1 = math.sqrt(3.0 / (4.0 * math.pi))    # 0.488603
C2 = math.sqrt(15.0 / (4.0 * math.pi))   # 1.092548
C20 = math.sqrt(5.0 / (16.0 * math.pi))  # 0.315392
C22 = math.sqrt(15.0 / (16.0 * math.pi))  # 0.546274

# Convolution with the clamped cosine (band factors), per basis index 0..15.
IRRADIANCE_BAND_FACTORS = (math.pi, 2.0 * math.pi / 3.0, math.pi / 4.0, 0.0)
BAND_OF_INDEX = [0, 1, 1, 1, 2, 2, 2, 2, 2]
# Basis indices that are odd in x (negated by a horizontal mirror x -> -x): x, xy, xz.
MIRROR_X_SIGNS = np.array([1, 1, 1, -1, -1, 1, 1, -1, 1], dtype=np.float32)


def n_coeffs(order: int) -> int:
    """Coefficients per channel for SH order `order` (bands 0..order)."""
    return (order + 1) ** 2


def eval_basis(d: torch.Tensor) -> torch.Tensor:
    """Basis functions 0..8 at unit directions d[..., 3] -> [..., 9]."""
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    one = torch.ones_like(x)
    return torch.stack([
        C0 * one,
        C1 * y, C1 * z, C1 * x,
        C2 * x * y, C2 * y * z, C20 * (3.0 * z * z - 1.0), C2 * x * z, C22 * (x * x - y * y),
    ], dim=-1)


def irradiance_matrix(normals: torch.Tensor, order: int = 2) -> torch.Tensor:
    """M[n, i] = A_l(i) Y_i(normal n), for i < (order+1)^2 (order <= 2): E = sh @ M^T."""
    k = n_coeffs(order)
    y = eval_basis(normals)[:, :k]
    a = torch.tensor([IRRADIANCE_BAND_FACTORS[b] for b in BAND_OF_INDEX[:k]], dtype=y.dtype)
    return y * a


def irradiance(sh: torch.Tensor, normals: torch.Tensor, order: int = 2) -> torch.Tensor:
    """sh [B, 3, k] (k = 4 or 9) -> irradiance [B, N, 3] at normals [N, 3]."""
    m = irradiance_matrix(normals, order).to(sh)
    return torch.einsum("bck,nk->bnc", sh, m)


def mirror_x(sh: torch.Tensor) -> torch.Tensor:
    """Horizontal mirror of SH [..., 3, 9] or packed [..., 27]: negate basis odd in x."""
    s = torch.from_numpy(MIRROR_X_SIGNS).to(sh)
    if sh.shape[-1] == 27:
        return sh * s.repeat(3)
    return sh * s[: sh.shape[-1]]


def fibonacci_sphere(n: int) -> np.ndarray:
    """Reference Fibonacci sphere (only used for synthetic data; real data uses the manifest's normals)."""
    i = np.arange(n, dtype=np.float64) + 0.5
    y = 1.0 - 2.0 * i / n
    r = np.sqrt(np.maximum(0.0, 1.0 - y * y))
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    return np.stack([r * np.sin(phi), y, r * np.cos(phi)], axis=1).astype(np.float32)


def srgb_to_linear(v: torch.Tensor) -> torch.Tensor:
    """IEC 61966-2-1 sRGB decoding of values in [0, 1]."""
    return torch.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
