#!/usr/bin/env python3
"""Builds the analytic ONNX test fixture tests/fixtures/mean_color.onnx (see docs/DESIGN.md).

Contract (the envlight model I/O contract, `linear` encoding, SH order 2):
  input  `frame`: float32 [N, 3, 48, 64]  (sRGB-encoded values / 255, RGB, row 0 = top)
  output `sh`:    float32 [N, 27]         sh[c*9 + 0] = mean over the 48x64 pixels of frame[c],
                                          the other 26 coefficients are exactly 0.
Because the output is known in closed form, tests can assert exact numbers through the whole
path (frame layouts, resize, normalisation, ONNX Runtime, decoding) without a trained network.

Graph: ReduceMean over H, W (keepdims=0) -> m [N,3]; MatMul with a constant 3x27 selection matrix
(ones at [c, c*9]) -> sh [N,27]. Only the `onnx` package is needed (no torch). Deterministic:
running it twice gives identical bytes.
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

H, W = 48, 64


def build() -> onnx.ModelProto:
    frame = helper.make_tensor_value_info("frame", TensorProto.FLOAT, ["N", 3, H, W])
    sh = helper.make_tensor_value_info("sh", TensorProto.FLOAT, ["N", 27])
    select = np.zeros((3, 27), dtype=np.float32)
    for c in range(3):
        select[c, c * 9] = 1.0
    sel = numpy_helper.from_array(select, name="select")
    nodes = [
        # opset 17: ReduceMean takes its axes as an attribute (input form arrived in opset 18).
        helper.make_node("ReduceMean", ["frame"], ["mean"], axes=[2, 3], keepdims=0, name="mean_hw"),
        helper.make_node("MatMul", ["mean", "select"], ["sh"], name="to_sh"),
    ]
    graph = helper.make_graph(nodes, "envlight_mean_color_fixture", [frame], [sh], initializer=[sel])
    model = helper.make_model(
        graph,
        opset_imports=[helper.make_opsetid("", 17)],
        producer_name="envlight/scripts/make_fixture_model.py",
        doc_string="Analytic envlight test fixture: sh[c*9+0] = mean of frame[c]; other coefficients 0.",
    )
    model.ir_version = 8
    helper.set_model_props(model, {"envlight.encoding": "linear", "envlight.sh_order": "2"})
    onnx.checker.check_model(model, full_check=True)
    return model


def main() -> int:
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "tests", "fixtures", "mean_color.onnx")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    model = build()
    onnx.save(model, out)
    # Self-check with onnxruntime when it is installed (it is not needed to build the file).
    try:
        import onnxruntime as ort
    except ImportError:
        print(f"wrote {out} (onnxruntime not installed; skipped the self-check)")
        return 0
    sess = ort.InferenceSession(out, providers=["CPUExecutionProvider"])
    x = np.random.default_rng(0).random((2, 3, H, W), dtype=np.float32)
    y = sess.run(["sh"], {"frame": x})[0]
    want = np.zeros((2, 27), dtype=np.float32)
    for c in range(3):
        want[:, c * 9] = x[:, c].mean(axis=(1, 2))
    assert y.shape == (2, 27), y.shape
    assert np.allclose(y, want, atol=1e-6), np.abs(y - want).max()
    print(f"wrote {out} ({os.path.getsize(out)} bytes); onnxruntime {ort.__version__} self-check passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
