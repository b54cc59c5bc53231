import json
import os

import numpy as np
import onnx
import pytest
import torch

from training import encoding, models, report


@pytest.mark.parametrize("hw", [(48, 64), (96, 128), (192, 256), (11, 15), (2, 2)])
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
