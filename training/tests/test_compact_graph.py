"""training/compact_graph.py and the export form it stands for (issue #27): a small network exported
the way the shipped model was (pooling bins as Slice + ReduceMean) and rewritten gives the same
outputs as the same network exported by today's models.py, in the same few whole-tensor ops."""
import collections

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch
from onnx import helper, numpy_helper

from training import compact_graph, encoding, export, models


def _slice_pooling(self, x):
    """AdaptiveAvgPool.forward as it was before issue #27: every bin a slice and a mean."""
    h, w = int(x.shape[-2]), int(x.shape[-1])
    rows = []
    for i in range(self.oh):
        h0, h1 = (i * h) // self.oh, -((-(i + 1) * h) // self.oh)
        cols = []
        for j in range(self.ow):
            w0, w1 = (j * w) // self.ow, -((-(j + 1) * w) // self.ow)
            cols.append(x[:, :, h0:h1, w0:w1].mean(dim=(2, 3)))
        rows.append(torch.stack(cols, dim=-1))
    return torch.stack(rows, dim=-2)


def _net():
    torch.manual_seed(3)
    enc = encoding.build("log_scale", 9)
    model = models.build("compact", enc.out_dim(), width=0.5, prior=2, skip_scale=True, pretrained=False).eval()
    return models.Exported(model, enc).eval()


def _export_raw(net, path):
    """torch.onnx.export as training/export.py calls it, without the rewrite."""
    torch.onnx.export(net, (torch.rand(2, 3, 48, 64),), path, input_names=["frame"], output_names=["sh"],
                      dynamic_axes={"frame": {0: "N"}, "sh": {0: "N"}}, opset_version=export.OPSET,
                      do_constant_folding=True, dynamo=False)
    return onnx.load(path)


def _run(model_or_path, x):
    data = model_or_path.SerializeToString() if isinstance(model_or_path, onnx.ModelProto) else model_or_path
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    sess = ort.InferenceSession(data, so, providers=["CPUExecutionProvider"])
    return sess.run(None, compact_graph.feeds(sess, x))[0]


def _ops(m):
    return collections.Counter(n.op_type for n in m.graph.node)


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
    d = tmp_path_factory.mktemp("exports")
    net = _net()
    new_raw = _export_raw(net, str(d / "new_raw.onnx"))
    new = export._to_onnx(net, torch.rand(2, 3, 48, 64), str(d / "new.onnx"), {"sh": 28})
    original = models.AdaptiveAvgPool.forward
    models.AdaptiveAvgPool.forward = _slice_pooling
    try:
        old = _export_raw(net, str(d / "old.onnx"))
    finally:
        models.AdaptiveAvgPool.forward = original
    with torch.no_grad():
        frames = compact_graph.test_frames(48, 64)
        torch_out = {k: net(torch.from_numpy(v)).numpy() for k, v in frames.items()}
    return {"old": old, "new_raw": new_raw, "new": new, "torch": torch_out, "frames": frames}


def test_the_rewrite_of_a_slice_export_matches_it(exports):
    old = exports["old"]
    new, done = compact_graph.rewrite(old)
    assert _ops(old)["Slice"] >= 12 and _ops(old)["ReduceMean"] >= 50, _ops(old)
    assert done["pooling regions"] == 2 and done["poolings folded into a Gemm"] == 1, done
    assert _ops(new)["Slice"] <= 2 and _ops(new)["ReduceMean"] <= 2 and _ops(new)["AveragePool"] == 1, _ops(new)
    assert compact_graph.count_nodes(new) < compact_graph.count_nodes(old) / 4
    assert [p.key for p in new.metadata_props] == [p.key for p in old.metadata_props]
    for name, x in exports["frames"].items():
        a, b = _run(old, x), _run(new, x)
        assert np.max(np.abs(a - b)) <= 1e-6 * max(1.0, float(np.max(np.abs(a)))), name


def test_todays_export_has_the_rewritten_form_and_the_same_outputs(exports):
    new_raw, new = exports["new_raw"], exports["new"]
    # models.AdaptiveAvgPool exports one MatMul (3x4 bins of a 2x2 map) and one AveragePool (6x8
    # of 48x64), no bin by bin slices; export.py then folds the MatMul into the head's Gemm.
    assert _ops(new_raw)["MatMul"] == 1 and _ops(new_raw)["AveragePool"] == 1 and _ops(new_raw)["ReduceMean"] <= 2
    rewritten_old, _ = compact_graph.rewrite(exports["old"])
    assert _ops(new) == _ops(rewritten_old), (_ops(new), _ops(rewritten_old))
    for name, x in exports["frames"].items():
        a, b, t = _run(rewritten_old, x), _run(new, x), exports["torch"][name]
        scale = max(1.0, float(np.max(np.abs(t))))
        assert np.max(np.abs(a - b)) <= 1e-6 * scale and np.max(np.abs(b - t)) <= export.TOL * scale, name


def test_pow_by_a_fractional_constant_becomes_exp_log_with_the_same_values():
    x = helper.make_tensor_value_info("frame", onnx.TensorProto.FLOAT, [None, 3, 4, 4])
    y = helper.make_tensor_value_info("sh", onnx.TensorProto.FLOAT, [None, 3, 4, 4])
    nodes = [helper.make_node("Pow", ["frame", "e"], ["sh"])]
    g = helper.make_graph(nodes, "pow", [x], [y], [numpy_helper.from_array(np.array(2.4, np.float32), "e")])
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)], ir_version=8)
    new, done = compact_graph.rewrite(m)
    assert done["powers as exp-log"] == 1 and "Pow" not in _ops(new)
    v = np.concatenate([np.linspace(0, 1, 24, dtype=np.float32), np.array([-1, 2, 10, np.inf, 0, 1e-30, 1e-5, 0.5] * 3,
                                                                          np.float32)]).reshape(1, 3, 4, 4)
    a, b = _run(m, v), _run(new, v)
    # exp(c·ln x) is off by about |c·ln x| ulps: 2e-6 relative at x = 1e-5, 3.5e-7 on the shipped
    # model's inputs to its Pow (x >= 0.09, the sRGB curve's upper branch).
    np.testing.assert_allclose(b, a, rtol=2.5e-6, atol=0)


def _decode_model(poly):
    """frame -> the sRGB decode (the exact curve as the shipped model spells it, or today's
    polynomial, models.srgb_to_linear) -> its mean over H, W [N, 3] as `sh`."""
    x = helper.make_tensor_value_info("frame", onnx.TensorProto.FLOAT, [None, 3, 8, 8])
    y = helper.make_tensor_value_info("sh", onnx.TensorProto.FLOAT, [None, 3])
    c = {"knee": 0.04045, "slope": 12.92, "zero": 0.0, "off": 0.055, "den": 1.055, "gamma": 2.4}
    nodes = [helper.make_node("LessOrEqual", ["frame", "knee"], ["low"]), helper.make_node("Div", ["frame", "slope"], ["lin_low"])]
    if poly:
        coeffs = models.SRGB_POLY
        c.update({f"p{k}": v for k, v in enumerate(coeffs)})
        acc = f"p{len(coeffs) - 1}"
        for k in reversed(range(len(coeffs) - 1)):
            nodes += [helper.make_node("Mul", [acc, "frame"], [f"m{k}"]), helper.make_node("Add", [f"m{k}", f"p{k}"], [f"a{k}"])]
            acc = f"a{k}"
        high = acc
    else:
        nodes += [helper.make_node("Clip", ["frame", "zero", ""], ["clipped"]), helper.make_node("Add", ["clipped", "off"], ["shifted"]),
                  helper.make_node("Div", ["shifted", "den"], ["scaled"]), helper.make_node("Pow", ["scaled", "gamma"], ["high"])]
        high = "high"
    nodes += [helper.make_node("Where", ["low", "lin_low", high], ["lin"]),
              helper.make_node("ReduceMean", ["lin"], ["sh"], axes=[2, 3], keepdims=0)]
    inits = [numpy_helper.from_array(np.array(v, np.float32), k) for k, v in c.items()]
    g = helper.make_graph(nodes, "decode", [x], [y], inits)
    return helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)], ir_version=8)


def test_an_exact_srgb_decode_becomes_the_linear_input_and_a_polynomial_one_stays():
    exact, poly = _decode_model(False), _decode_model(True)
    new, done = compact_graph.rewrite(exact)
    assert done["sRGB decodes as the linear input"] == 1, done
    assert [i.name for i in new.graph.input] == ["frame", compact_graph.LINEAR_INPUT]
    assert not {"Log", "Exp", "Pow", "Where"} & set(_ops(new)), _ops(new)
    rng = np.random.default_rng(1)
    for x in (rng.random((4, 3, 8, 8), dtype=np.float32), np.round(rng.random((4, 3, 8, 8)) * 255).astype(np.float32) / 255):
        np.testing.assert_allclose(_run(new, x), _run(exact, x), rtol=0, atol=1e-6)
    kept, done = compact_graph.rewrite(poly)
    assert done["sRGB decodes as the linear input"] == 0 and [i.name for i in kept.graph.input] == ["frame"], done


def test_the_shipped_model_is_in_the_rewritten_form():
    m = onnx.load(compact_graph.SHIPPED)
    ops = _ops(m)
    assert ops["Slice"] <= 2 and ops["ReduceMean"] <= 2 and ops["Unsqueeze"] <= 3 and "Pow" not in ops, ops
    # Its frame statistics read the library's decode (pass 4): no Where / Exp over the frame left.
    assert [i.name for i in m.graph.input] == ["frame", compact_graph.LINEAR_INPUT] and "Where" not in ops, ops
    again, done = compact_graph.rewrite(m)
    assert sum(done.values()) == 0 and compact_graph.count_nodes(again) == compact_graph.count_nodes(m)
