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

A second fixture, tests/fixtures/mean_color_log_scale.onnx, exercises the `log_scale` output
encoding: sh [N,28] with sh[:,0] = ln 2 and sh[:,1+c*9] = mean(frame[c]) / 2, so the decoded
SH (exp(y0) * y[1:]) equals the first fixture's output.

A third, tests/fixtures/mean_color_clip.onnx, is the first plus the optional second output
`clip` float32 [N, 3] = max over the pixels of frame[c] (a closed form for the two-output path).

A fourth, tests/fixtures/mean_linear.onnx, takes the optional second input `linear` (the frame
sRGB-decoded by the library): sh[c*9 + 0] = mean of linear[c], sh[c*9 + 1] = mean of frame[c].
It has no envlight.encoding entry (the default, linear), so the only bytes "linear" in the file
are the input's name, and a test can rename it by patching them.
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

H, W = 48, 64


LN2 = np.float32(np.log(2.0))


def build(log_scale: bool = False, clip: bool = False) -> onnx.ModelProto:
    frame = helper.make_tensor_value_info("frame", TensorProto.FLOAT, ["N", 3, H, W])
    k = 28 if log_scale else 27
    sh = helper.make_tensor_value_info("sh", TensorProto.FLOAT, ["N", k])
    select = np.zeros((3, k), dtype=np.float32)
    bias = np.zeros((k,), dtype=np.float32)
    for c in range(3):
        if log_scale:
            select[c, 1 + c * 9] = 0.5
        else:
            select[c, c * 9] = 1.0
    if log_scale:
        bias[0] = LN2
    sel = numpy_helper.from_array(select, name="select")
    nodes = [
        # opset 17: ReduceMean takes its axes as an attribute (input form arrived in opset 18).
        helper.make_node("ReduceMean", ["frame"], ["mean"], axes=[2, 3], keepdims=0, name="mean_hw"),
        helper.make_node("MatMul", ["mean", "select"], ["sh0" if log_scale else "sh"], name="to_sh"),
    ]
    initializers = [sel]
    if log_scale:
        nodes.append(helper.make_node("Add", ["sh0", "bias"], ["sh"], name="log_scale"))
        initializers.append(numpy_helper.from_array(bias, name="bias"))
    outputs = [sh]
    if clip:
        # The only place the name occurs, so a test can rename it by patching the bytes.
        nodes.append(helper.make_node("ReduceMax", ["frame"], ["clip"], axes=[2, 3], keepdims=0, name="max_hw"))
        outputs.append(helper.make_tensor_value_info("clip", TensorProto.FLOAT, ["N", 3]))
    graph = helper.make_graph(nodes, "envlight_mean_color_fixture", [frame], outputs, initializer=initializers)
    model = helper.make_model(
        graph,
        opset_imports=[helper.make_opsetid("", 17)],
        producer_name="envlight/scripts/make_fixture_model.py",
        doc_string="Analytic envlight test fixture: sh[c*9+0] = mean of frame[c]; other coefficients 0.",
    )
    model.ir_version = 8
    encoding = "log_scale" if log_scale else "linear"
    helper.set_model_props(model, {"envlight.encoding": encoding, "envlight.sh_order": "2"})
    onnx.checker.check_model(model, full_check=True)
    return model


def build_linear() -> onnx.ModelProto:
    frame = helper.make_tensor_value_info("frame", TensorProto.FLOAT, ["N", 3, H, W])
    linear = helper.make_tensor_value_info("linear", TensorProto.FLOAT, ["N", 3, H, W])
    sh = helper.make_tensor_value_info("sh", TensorProto.FLOAT, ["N", 27])
    select = np.zeros((6, 27), dtype=np.float32)
    for c in range(3):
        select[c, c * 9] = 1.0
        select[3 + c, c * 9 + 1] = 1.0
    nodes = [
        helper.make_node("ReduceMean", ["linear"], ["mean_lin"], axes=[2, 3], keepdims=0, name="mean_lin_hw"),
        helper.make_node("ReduceMean", ["frame"], ["mean_srgb"], axes=[2, 3], keepdims=0, name="mean_srgb_hw"),
        helper.make_node("Concat", ["mean_lin", "mean_srgb"], ["means"], axis=1, name="both"),
        helper.make_node("MatMul", ["means", "select"], ["sh"], name="to_sh"),
    ]
    graph = helper.make_graph(nodes, "envlight_mean_linear_fixture", [frame, linear], [sh],
                              initializer=[numpy_helper.from_array(select, name="select")])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)],
                              producer_name="envlight/scripts/make_fixture_model.py",
                              doc_string="Analytic envlight test fixture: the optional second input.")
    model.ir_version = 8
    helper.set_model_props(model, {"envlight.sh_order": "2"})
    onnx.checker.check_model(model, full_check=True)
    return model


def saved_session(model: onnx.ModelProto, out: str):
    """Saves `model` to `out` and returns an onnxruntime session of it for the self-check, or None
    when onnxruntime is not installed (it is not needed to build the file)."""
    onnx.save(model, out)
    try:
        import onnxruntime as ort
    except ImportError:
        print(f"wrote {out} (onnxruntime not installed; skipped the self-check)")
        return None
    return ort.InferenceSession(out, providers=["CPUExecutionProvider"])


def passed(out: str) -> None:
    import onnxruntime as ort

    print(f"wrote {out} ({os.path.getsize(out)} bytes); onnxruntime {ort.__version__} self-check passed")


def check_linear(model: onnx.ModelProto, out: str) -> None:
    sess = saved_session(model, out)
    if sess is None:
        return
    x = np.random.default_rng(0).random((2, 3, H, W), dtype=np.float32)
    lin = x ** 2
    y = sess.run(["sh"], {"frame": x, "linear": lin})[0]
    assert np.allclose(y[:, 0::9], lin.mean(axis=(2, 3)), atol=1e-6)
    assert np.allclose(y[:, 1::9], x.mean(axis=(2, 3)), atol=1e-6)
    passed(out)


def main() -> int:
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "tests", "fixtures")
    os.makedirs(out_dir, exist_ok=True)
    for log_scale in (False, True):
        name = "mean_color_log_scale.onnx" if log_scale else "mean_color.onnx"
        check(build(log_scale), os.path.join(out_dir, name), log_scale)
    check(build(clip=True), os.path.join(out_dir, "mean_color_clip.onnx"), False, clip=True)
    check_linear(build_linear(), os.path.join(out_dir, "mean_linear.onnx"))
    return 0


def check(model: onnx.ModelProto, out: str, log_scale: bool, clip: bool = False) -> None:
    sess = saved_session(model, out)
    if sess is None:
        return
    x = np.random.default_rng(0).random((2, 3, H, W), dtype=np.float32)
    y = sess.run(["sh"], {"frame": x})[0]
    if log_scale:
        y = np.exp(y[:, :1]) * y[:, 1:]
    want = np.zeros((2, 27), dtype=np.float32)
    for c in range(3):
        want[:, c * 9] = x[:, c].mean(axis=(1, 2))
    assert y.shape == (2, 27), y.shape
    assert np.allclose(y, want, atol=1e-6), np.abs(y - want).max()
    if clip:
        c = sess.run(["clip"], {"frame": x})[0]
        assert np.array_equal(c, x.max(axis=(2, 3))), c
    passed(out)


if __name__ == "__main__":
    sys.exit(main())
