"""Networks: the paper replica (SqueezeNet 1.1 + FC 2048-1024 head + LUV decoder), a ladder
of compact depthwise-separable nets and (training/effnet.py) the EfficientNet-Lite0 teacher.
Every model maps sRGB/255 NCHW -> raw output y [B, K]; `encoding.py` turns y into SH. Input
normalisation is inside the graph. Optional second output `clip` (models.ClipHead).
"""
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from . import encoding as enc


class Normalize(nn.Module):
    """sRGB/255 in [0,1] -> roughly zero-mean unit-variance (fixed constants, exported in-graph)."""

    def __init__(self):
        super().__init__()
        self.register_buffer("mean", torch.tensor([0.45, 0.43, 0.40]).view(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor([0.27, 0.26, 0.27]).view(1, 3, 1, 1))

    def forward(self, x):
        return (x - self.mean) / self.std


# sRGB decoding above the knee, ((x + 0.055) / 1.055)^2.4, as a degree-5 polynomial fitted for
# relative error on the 8-bit levels 11..255 (max 0.10%, checked in training/tests/test_models.py).
SRGB_POLY = (0.0009079, 0.0331686, 0.5144092, 0.6872109, -0.3382265, 0.1029703)


def srgb_to_linear(x):
    """sRGB/255 -> linear for the in-graph frame statistics: exact below the knee (x / 12.92), a
    polynomial above it (0.1% at most). In ONNX Runtime, Pow over the frame cost about 0.2 ms of
    the 0.5 ms budget at 64x48 (a 256-entry Gather as much); a dozen elementwise Mul/Add cost ~1/3
    of that. training/sh.py keeps the exact curve for losses and metrics."""
    c = SRGB_POLY
    p = c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))))
    return torch.where(x <= 0.04045, x / 12.92, p)


class GrayPrior(nn.Module):
    """Frame statistics in linear light, computed in the graph and given to the head.

    mode 1: log of the frame's mean linear colour g (the gray-world statistic) is appended to
            the head's input, and (log_scale) log mean(g) is added to y[0]: the net predicts the
            intensity *relative to* what the auto-exposed frame shows.
    mode 2: mode 1 + a 6x8 linear-light thumbnail (divided by mean(g), log) appended to the
            head's input - where the bright regions are, in linear units, which sRGB conv features
            with clipped activations see poorly - and (log_scale) each channel's shape multiplied
            by the gray-world chroma g_c / mean(g), so the net learns corrections to gray-world
            colour instead of colour from scratch.
    """

    def __init__(self, skip_scale, mode=2):
        super().__init__()
        self.skip_scale = skip_scale
        self.mode = mode
        self.thumb = AdaptiveAvgPool((6, 8))

    def extra_dim(self):
        return 3 + (144 if self.mode >= 2 else 0)

    def forward(self, x):
        lin = srgb_to_linear(x)
        g = lin.mean(dim=(2, 3))
        gm = g.mean(dim=1, keepdim=True)
        feats = [torch.log(g + 1e-3)]
        if self.mode >= 2:
            t = self.thumb(lin) / (gm.view(-1, 1, 1, 1) + 1e-3)
            feats.append(torch.log(t + 1e-2).flatten(1))
        return torch.cat(feats, 1), (g, gm)

    def apply(self, y, stats):
        if not self.skip_scale:
            return y
        g, gm = stats
        y0 = y[:, :1] + torch.log(gm + 1e-3)
        shape = y[:, 1:]
        if self.mode >= 2:
            n = shape.shape[1] // 3
            chroma = (g + 1e-3) / (gm + 1e-3)  # [B, 3]
            shape = (shape.view(-1, 3, n) * chroma.unsqueeze(-1)).flatten(1)
        return torch.cat([y0, shape], dim=1)


def pooling_matrix(h, w, oh, ow):
    """[h*w, oh*ow] float32: column (i, j) averages the bin [floor(i*h/oh), ceil((i+1)*h/oh)) x
    [floor(j*w/ow), ceil((j+1)*w/ow)) of a row-major h x w plane - torch's adaptive bins."""
    p = np.zeros((h, w, oh, ow), np.float64)
    for i in range(oh):
        h0, h1 = (i * h) // oh, -((-(i + 1) * h) // oh)
        for j in range(ow):
            w0, w1 = (j * w) // ow, -((-(j + 1) * w) // ow)
            p[h0:h1, w0:w1, i, j] = 1.0 / ((h1 - h0) * (w1 - w0))
    return p.reshape(h * w, oh * ow).astype(np.float32)


class AdaptiveAvgPool(nn.Module):
    """nn.AdaptiveAvgPool2d in a form that exports to ONNX for any input size (the torchscript
    exporter only handles output sizes that divide the input) as whole-tensor ops: one
    AveragePool where the bins divide the map, else the map's flattened planes times a constant
    pooling matrix (one MatMul; `pooling_matrix`). Exports before issue #27 spelt each bin as
    Slice + ReduceMean and stacked them with Unsqueeze + Concat: 60 tiny nodes that cost ONNX
    Runtime more than the convolutions (`training/compact_graph.py` rewrites such files)."""

    def __init__(self, out_hw):
        super().__init__()
        self.oh, self.ow = out_hw

    def forward(self, x):
        c, h, w = int(x.shape[-3]), int(x.shape[-2]), int(x.shape[-1])
        if h % self.oh == 0 and w % self.ow == 0:
            if (h, w) == (self.oh, self.ow):
                return x
            return F.avg_pool2d(x, (h // self.oh, w // self.ow))
        p = torch.from_numpy(pooling_matrix(h, w, self.oh, self.ow)).to(device=x.device, dtype=x.dtype)
        return (x.reshape(-1, c, h * w) @ p).reshape(-1, c, self.oh, self.ow)


# ---------------------------------------------------------------- paper replica: SqueezeNet 1.1
class Fire(nn.Module):
    def __init__(self, cin, squeeze, e1, e3):
        super().__init__()
        self.squeeze = nn.Conv2d(cin, squeeze, 1)
        self.e1 = nn.Conv2d(squeeze, e1, 1)
        self.e3 = nn.Conv2d(squeeze, e3, 3, padding=1)

    def forward(self, x):
        s = F.relu(self.squeeze(x), inplace=True)
        return torch.cat([F.relu(self.e1(s), inplace=True), F.relu(self.e3(s), inplace=True)], 1)


def squeezenet11_features():
    """torchvision.models.squeezenet1_1().features, written out (no pretrained weights)."""
    return nn.Sequential(
        nn.Conv2d(3, 64, 3, stride=2), nn.ReLU(inplace=True),
        nn.MaxPool2d(3, 2, ceil_mode=True),
        Fire(64, 16, 64, 64), Fire(128, 16, 64, 64),
        nn.MaxPool2d(3, 2, ceil_mode=True),
        Fire(128, 32, 128, 128), Fire(256, 32, 128, 128),
        nn.MaxPool2d(3, 2, ceil_mode=True),
        Fire(256, 48, 192, 192), Fire(384, 48, 192, 192), Fire(384, 64, 256, 256), Fire(512, 64, 256, 256),
    )


class LuvDecoder(nn.Module):
    """Training-only auxiliary head: latent feature map -> the view in CIELUV at 64x48 (paper Sec. 3.2)."""

    def __init__(self, cin, mid=64):
        super().__init__()
        self.proj = nn.Sequential(nn.Conv2d(cin, mid, 1), nn.ReLU(inplace=True))
        self.refine = nn.Sequential(nn.Conv2d(mid, mid, 3, padding=1), nn.ReLU(inplace=True), nn.Conv2d(mid, 3, 3, padding=1))

    def forward(self, f):
        y = self.proj(f)
        y = F.interpolate(y, size=(48, 64), mode="bilinear", align_corners=False)
        return self.refine(y)


class PaperReplica(nn.Module):
    """SqueezeNet 1.1 features -> pool 2x2 (2048) -> FC 2048 -> FC 1024 -> K, ReLU + dropout.

    The paper gives the head widths (2048, 1024, 27) but not how the latent is flattened; a 2x2
    average pool of the 512-channel map gives 2048 inputs and keeps coarse spatial layout.
    """

    def __init__(self, out_dim, dropout=0.5, luv=True, prior=None):
        super().__init__()
        self.norm = Normalize()
        self.features = squeezenet11_features()
        self.pool = AdaptiveAvgPool((2, 2))
        self.prior = prior
        self.head = nn.Sequential(
            nn.Linear(2048 + (prior.extra_dim() if prior else 0), 2048), nn.ReLU(inplace=True), nn.Dropout(dropout),
            nn.Linear(2048, 1024), nn.ReLU(inplace=True), nn.Dropout(dropout), nn.Linear(1024, out_dim))
        self.luv = LuvDecoder(512) if luv else None

    clip_head = None

    def forward(self, x, with_luv=False, with_aux=False):
        f = self.features(self.norm(x))
        z = torch.flatten(self.pool(f), 1)
        if self.prior is not None:
            feats, stats = self.prior(x)
            y = self.prior.apply(self.head(torch.cat([z, feats], 1)), stats)
        else:
            y = self.head(z)
        if with_aux:
            return y, {"feat": z, "clip": None, "luv": self.luv(f) if (with_luv and self.luv is not None) else None}
        if with_luv and self.luv is not None:
            return y, self.luv(f)
        return y


# ---------------------------------------------------------------- compact ladder
def conv_bn(cin, cout, k, s, groups=1):
    return nn.Sequential(nn.Conv2d(cin, cout, k, s, k // 2, groups=groups, bias=False), nn.BatchNorm2d(cout), nn.ReLU6(inplace=True))


class DSBlock(nn.Module):
    """Depthwise-separable block (MobileNet v1) with a residual when shapes match."""

    def __init__(self, cin, cout, stride):
        super().__init__()
        self.dw = conv_bn(cin, cin, 3, stride, groups=cin)
        self.pw = nn.Sequential(nn.Conv2d(cin, cout, 1, bias=False), nn.BatchNorm2d(cout))
        self.res = stride == 1 and cin == cout

    def forward(self, x):
        y = self.pw(self.dw(x))
        return F.relu6(y + x if self.res else y)


# (channels, stride) after the stem; total stride 32
LADDER_PLAN = [(32, 2), (64, 2), (64, 1), (128, 2), (128, 1), (256, 2), (256, 1)]


def _ch(c, width):
    return max(8, int(round(c * width / 8.0)) * 8)


class ClipHead(nn.Module):
    """Second output `clip` [B, 3]: log of the mean true linear radiance (SH contract units,
    1 = full white) behind the frame's clipped pixels (docs/DESIGN.md). Unbounded: a pixel clips
    when any one channel saturates, so the other channels' means can lie below 1."""

    def __init__(self, cin, mid=64):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(cin, mid), nn.ReLU(inplace=True), nn.Linear(mid, 3))

    def forward(self, h):
        return self.net(h)


class LightingNet(nn.Module):
    """features -> 3x4 spatial average pool -> FC head, with the in-graph frame statistics
    (GrayPrior), an optional clip head and the training-only LUV decoder.

    The 3x4 pool (rather than a global one) keeps where in the frame bright regions are, which is
    what light direction depends on. `forward(x)` returns y; `forward(x, with_aux=True)` returns
    (y, aux) with aux["feat"] (the pooled feature map of `feat_index`, for feature distillation),
    aux["clip"] and aux["luv"] (None when the model has no such head).
    """

    def __init__(self, norm, features, channels, out_dim, head=256, dropout=0.2, luv=False, prior=None, clip=False,
                 luv_mid=32, feat_index=None):
        super().__init__()
        self.norm = norm
        self.features = features
        self.pool = AdaptiveAvgPool((3, 4))
        self.prior = prior
        d = channels * 12 + (prior.extra_dim() if prior else 0)
        self.head = nn.Sequential(nn.Linear(d, head), nn.ReLU(inplace=True), nn.Dropout(dropout), nn.Linear(head, out_dim))
        self.clip_head = ClipHead(d) if clip else None
        self.luv = LuvDecoder(channels, luv_mid) if luv else None
        self.feat_index = feat_index

    def forward(self, x, with_luv=False, with_aux=False):
        xn = self.norm(x)
        if self.feat_index is None:
            f = self.features(xn)
            mid = f
        else:
            mid = self.features[: self.feat_index](xn)
            f = self.features[self.feat_index:](mid)
        z = torch.flatten(self.pool(f), 1)
        if self.prior is not None:
            feats, stats = self.prior(x)
            h = torch.cat([z, feats], 1)
            y = self.prior.apply(self.head(h), stats)
        else:
            h = z
            y = self.head(z)
        if with_aux:
            feat = z if mid is f else torch.flatten(self.pool(mid), 1)
            return y, {"feat": feat, "clip": self.clip_head(h) if self.clip_head is not None else None,
                       "luv": self.luv(f) if (with_luv and self.luv is not None) else None}
        if with_luv and self.luv is not None:
            return y, self.luv(f)
        return y


class CompactNet(LightingNet):
    """Stem conv 3x3/2 + depthwise-separable blocks (stride 32), 3x4 spatial pool, FC head.
    `plan` overrides LADDER_PLAN (the student ladder); the stride-16 map (for feature
    distillation) is the output of the last block at stride 16."""

    def __init__(self, out_dim, width=1.0, head=256, dropout=0.2, luv=False, prior=None, clip=False, plan=None):
        plan = plan or LADDER_PLAN
        c0 = _ch(16, width)
        layers = [conv_bn(3, c0, 3, 2)]
        cin, stride, feat_index = c0, 2, None
        for c, s in plan:
            cout = _ch(c, width)
            layers.append(DSBlock(cin, cout, s))
            cin, stride = cout, stride * s
            if stride == 16:
                feat_index = len(layers)
        self.feat_channels = layers[feat_index - 1].pw[0].out_channels if feat_index else cin
        super().__init__(Normalize(), nn.Sequential(*layers), cin, out_dim, head=head, dropout=dropout, luv=luv,
                         prior=prior, clip=clip, feat_index=feat_index if feat_index != len(layers) else None)


# Student ladder: (channels, stride) plans after the stem. `s16` stops at total stride 16 (its 3x4
# pool at 64x48 is the whole stride-16 map), dropping the two stride-32 blocks that cost most of
# the compact net's time at 64x48 while seeing a 2x2 map.
PLANS = {"base": LADDER_PLAN, "s16": [(32, 2), (64, 2), (64, 1), (128, 2), (128, 1)],
         "s16w": [(32, 2), (64, 2), (64, 1), (160, 2), (160, 1), (160, 1)]}


def build(arch, out_dim, width=1.0, dropout=None, luv=False, prior=0, skip_scale=False, clip=False, plan="base",
          cut=16, pretrained=True, head=256):
    pr = GrayPrior(skip_scale, int(prior)) if prior else None
    if arch == "replica":
        return PaperReplica(out_dim, dropout=0.5 if dropout is None else dropout, luv=luv, prior=pr)
    if arch == "compact":
        return CompactNet(out_dim, width=width, head=head, dropout=0.2 if dropout is None else dropout, luv=luv, prior=pr,
                          clip=clip, plan=PLANS[plan])
    if arch == "lite0":
        from . import effnet
        return effnet.Lite0Teacher(out_dim, cut=cut, pretrained=pretrained, head=head,
                                   dropout=0.2 if dropout is None else dropout, luv=luv, prior=pr, clip=clip)
    raise ValueError(f"unknown arch {arch!r} (replica | compact | lite0)")


class Exported(nn.Module):
    """What goes into the ONNX file: model (no LUV decoder) + the in-graph part of the encoding;
    with a clip head, the tuple (sh, clip)."""

    def __init__(self, model, encoder):
        super().__init__()
        self.model = model
        self.encoder = encoder

    def forward(self, frame):
        if getattr(self.model, "clip_head", None) is not None:
            y, aux = self.model(frame, with_aux=True)
            return self.encoder.graph_output(y), aux["clip"]
        return self.encoder.graph_output(self.model(frame))


def count_params(m, exclude_luv=True):
    return sum(p.numel() for n, p in m.named_parameters() if not (exclude_luv and n.startswith("luv.")))


def count_flops(model, hw):
    """Multiply-accumulates of conv/linear layers for one frame (hooks; excludes the LUV decoder)."""
    macs = [0]

    def conv_hook(mod, inp, out):
        k = mod.kernel_size[0] * mod.kernel_size[1] * (mod.in_channels // mod.groups)
        macs[0] += out.numel() // out.shape[0] * k

    def lin_hook(mod, inp, out):
        macs[0] += mod.in_features * mod.out_features

    hooks = []
    for n, m in model.named_modules():
        if n.startswith("luv"):
            continue
        if isinstance(m, nn.Conv2d):
            hooks.append(m.register_forward_hook(conv_hook))
        elif isinstance(m, nn.Linear):
            hooks.append(m.register_forward_hook(lin_hook))
    was = model.training
    model.eval()
    with torch.no_grad():
        model(torch.zeros(1, 3, *hw))
    model.train(was)
    for h in hooks:
        h.remove()
    return macs[0]
