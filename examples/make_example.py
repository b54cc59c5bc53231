#!/usr/bin/env python3
"""Render the bundled example frame (examples/frame.png) from a CC0 HDR panorama.

One 256x192 perspective view (75 deg horizontal FOV) of an equirectangular panorama in
../shared/hdri, exposed so that the median luminance is 0.18, clipped and sRGB-encoded.
Conventions follow the SH contract (src/sh.rs): camera +x right, +y up, +z forward;
equirect centre column faces +z, longitude grows toward +x, top row is +y.

Only numpy and the standard library are used (own RGBE reader, own PNG writer), so the
script runs on a bare Python. Usage:
    python3 examples/make_example.py [--hdri ../shared/hdri/NAME.hdr] [--yaw DEG] [--pitch DEG] [--out examples/frame.png]
"""
import argparse
import math
import os
import struct
import zlib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_HDRI = os.path.join(HERE, "..", "..", "shared", "hdri", "courtyard.hdr")


def read_rgbe(path):
    """Radiance .hdr (RGBE, flat or new-style RLE, -Y H +X W) -> float32 [H, W, 3] linear."""
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    while True:  # header lines until the empty line
        end = data.index(b"\n", pos)
        line = data[pos:end]
        pos = end + 1
        if line.strip() == b"":
            break
        if line.startswith(b"FORMAT=") and b"32-bit_rle_rgbe" not in line:
            raise ValueError("unsupported FORMAT " + line.decode())
    end = data.index(b"\n", pos)
    res = data[pos:end].split()
    pos = end + 1
    if res[0] != b"-Y" or res[2] != b"+X":
        raise ValueError("unsupported orientation " + repr(res))
    h, w = int(res[1]), int(res[3])
    buf = np.frombuffer(data, dtype=np.uint8, offset=pos)
    out = np.empty((h, w, 4), dtype=np.uint8)
    p = 0
    for y in range(h):
        if 8 <= w < 32768 and buf[p] == 2 and buf[p + 1] == 2 and (buf[p + 2] & 0x80) == 0:
            if (int(buf[p + 2]) << 8 | int(buf[p + 3])) != w:
                raise ValueError("bad RLE scanline width")
            p += 4
            for c in range(4):
                x = 0
                while x < w:
                    n = int(buf[p])
                    p += 1
                    if n > 128:
                        n -= 128
                        out[y, x:x + n, c] = buf[p]
                        p += 1
                    else:
                        out[y, x:x + n, c] = buf[p:p + n]
                        p += n
                    x += n
        else:  # flat scanline
            out[y] = buf[p:p + 4 * w].reshape(w, 4)
            p += 4 * w
    e = out[..., 3].astype(np.int32)
    scale = np.where(e == 0, 0.0, np.ldexp(1.0, e - 136)).astype(np.float64)
    rgb = (out[..., :3].astype(np.float64) + 0.5) * scale[..., None]
    rgb[e == 0] = 0.0
    return rgb.astype(np.float32)


def render_view(pano, width, height, hfov_deg, yaw_deg, pitch_deg):
    """Perspective view; camera-to-world = yaw (about +y, toward +x) then pitch (up positive)."""
    ph, pw, _ = pano.shape
    t = math.tan(math.radians(hfov_deg) / 2)
    xs = ((np.arange(width) + 0.5) / width * 2 - 1) * t
    ys = -((np.arange(height) + 0.5) / height * 2 - 1) * t * height / width
    x, y = np.meshgrid(xs, ys)
    d = np.stack([x, y, np.ones_like(x)], axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    p, yw = math.radians(pitch_deg), math.radians(yaw_deg)
    rx = np.array([[1, 0, 0], [0, math.cos(p), math.sin(p)], [0, -math.sin(p), math.cos(p)]])
    ry = np.array([[math.cos(yw), 0, math.sin(yw)], [0, 1, 0], [-math.sin(yw), 0, math.cos(yw)]])
    d = d @ (ry @ rx).T
    u = 0.5 + np.arctan2(d[..., 0], d[..., 2]) / (2 * math.pi)
    v = np.arccos(np.clip(d[..., 1], -1, 1)) / math.pi
    # bilinear, horizontal wrap, vertical clamp
    fx, fy = u * pw - 0.5, v * ph - 0.5
    x0, y0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
    ax, ay = (fx - x0)[..., None], (fy - y0)[..., None]
    x1 = (x0 + 1) % pw
    x0 = x0 % pw
    y1 = np.clip(y0 + 1, 0, ph - 1)
    y0 = np.clip(y0, 0, ph - 1)
    top = pano[y0, x0] * (1 - ax) + pano[y0, x1] * ax
    bot = pano[y1, x0] * (1 - ax) + pano[y1, x1] * ax
    return top * (1 - ay) + bot * ay


def srgb_encode(lin):
    lin = np.clip(lin, 0.0, 1.0)
    return np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * np.power(lin, 1 / 2.4) - 0.055)


def write_png(path, rgb8):
    h, w, _ = rgb8.shape
    raw = b"".join(b"\x00" + rgb8[y].tobytes() for y in range(h))

    def chunk(tag, payload):
        return struct.pack(">I", len(payload)) + tag + payload + struct.pack(">I", zlib.crc32(tag + payload) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hdri", default=DEFAULT_HDRI)
    ap.add_argument("--yaw", type=float, default=0.0)
    ap.add_argument("--pitch", type=float, default=0.0)
    ap.add_argument("--hfov", type=float, default=75.0)
    ap.add_argument("--out", default=os.path.join(HERE, "frame.png"))
    a = ap.parse_args()
    pano = read_rgbe(a.hdri)
    view = render_view(pano, 256, 192, a.hfov, a.yaw, a.pitch)
    lum = 0.2126 * view[..., 0] + 0.7152 * view[..., 1] + 0.0722 * view[..., 2]
    k = 0.18 / max(float(np.median(lum)), 1e-12)
    rgb8 = np.round(srgb_encode(view * k) * 255).astype(np.uint8)
    write_png(a.out, rgb8)
    print(f"wrote {a.out}: {os.path.basename(a.hdri)} yaw {a.yaw} pitch {a.pitch} hfov {a.hfov} exposure {k:.6g}")


if __name__ == "__main__":
    main()
