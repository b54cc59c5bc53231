import json
import os

import numpy as np
import onnx
import pytest
import torch

from training import encoding, models, report


@pytest.mark.parametrize("hw", [(48, 64), (96, 128), (192, 256), (11, 15), (2, 2), (3, 4), (6, 8)])
def test_adaptive_pool_matches_torch(hw):
    x = torch.randn(2, 5, *hw)
    for out in [(2, 2), (3, 4)]:
        assert torch.allclose(models.AdaptiveAvgPool(out)(x), torch.nn.functional.adaptive_avg_pool2d(x, out), atol=1e-6)


@pytest.mark.parametrize("arch,hw", [("compact", (48, 64)), ("compact", (96, 128)), ("compact", (192, 256)), ("replica", (192, 256))])
def test_output_shapes(arch, hw):
    for name in ["log_scale", "linear", "softsign"]:
        for n in (4, 9):
            enc = encoding.build(name, n)
            m = models.build(arch, enc.out_dim(), width=0.5, luv=True).eval()
            with torch.no_grad():
                y, luv = m(torch.rand(2, 3, *hw), with_luv=True)
            assert y.shape == (2, 1 + 3 * n if name == "log_scale" else 3 * n)
            assert luv.shape == (2, 3, 48, 64)
            assert enc.decode(enc.graph_output(y)).shape == (2, 3, n)


def test_paper_replica_shape():
    m = models.PaperReplica(27, luv=False)
    lin = [l for l in m.head if isinstance(l, torch.nn.Linear)]
    assert [l.out_features for l in lin] == [2048, 1024, 27]
    # SqueezeNet 1.1 features: 722,496 parameters (torchvision's count)
    assert sum(p.numel() for p in m.features.parameters()) == 722496


def test_numpy_decoder_mirrors_torch():
    torch.manual_seed(0)
    for name in ["log_scale", "linear"]:
        for order in (1, 2):
            n = (order + 1) ** 2
            enc = encoding.build(name, n)
            g = enc.graph_output(torch.randn(4, enc.out_dim()))
            ref = torch.zeros(4, 3, 9)
            ref[:, :, :n] = enc.decode(g)
            got = report.decode_np(g.numpy(), {"envlight.encoding": enc.onnx_name, "envlight.sh_order": str(order)})
            assert np.allclose(got, ref.view(4, 27).numpy(), rtol=1e-5, atol=1e-6)


def test_log_scale_clamps_exponent():
    enc = encoding.build("log_scale", 9)
    g = enc.graph_output(torch.tensor([[1e4] + [1.0] * 27]))
    assert torch.isfinite(enc.decode(g)).all()


def test_fast_srgb_decoding_is_within_a_tenth_of_a_percent():
    from training import sh

    x = torch.arange(256, dtype=torch.float32) / 255.0
    exact = sh.srgb_to_linear(x.double())
    fast = models.srgb_to_linear(x).double()
    assert fast[0] == 0 and float(((fast - exact).abs() / exact.clamp_min(1e-12))[1:].max()) < 1.1e-3


def test_lite0_checkpoint_loads_strictly_and_is_cut_at_stride_16():
    from training import effnet

    full = effnet.load_pretrained(effnet.EfficientNetLite0())  # strict=True inside
    assert full._fc.out_features == 1000
    bb = effnet.Lite0Backbone(cut=16, pretrained=True)
    assert torch.equal(bb._blocks[10]._project_conv.weight, full._blocks[10]._project_conv.weight)
    with torch.no_grad():
        f = bb(torch.rand(1, 3, 96, 128))
    assert f.shape == (1, 112, 6, 8)
    t = models.build("lite0", 28, prior=2, skip_scale=True, clip=True, pretrained=False).eval()
    with torch.no_grad():
        y, aux = t(torch.rand(2, 3, 96, 128), with_aux=True)
    assert y.shape == (2, 28) and aux["clip"].shape == (2, 3) and aux["feat"].shape == (2, 112 * 12)


def test_student_plan_s16_exposes_its_stride_16_features():
    m = models.build("compact", 28, prior=2, skip_scale=True, plan="s16").eval()
    assert m.feat_index is None  # s16 ends at stride 16: the pooled output is the feature
    with torch.no_grad():
        y, aux = m(torch.rand(1, 3, 48, 64), with_aux=True)
    assert aux["feat"].shape == (1, 128 * 12) and aux["clip"] is None
    base = models.build("compact", 28, prior=2, skip_scale=True)
    assert base.feat_index == 6 and base.feat_channels == 128
