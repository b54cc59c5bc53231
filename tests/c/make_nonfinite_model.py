#!/usr/bin/env python3
"""Builds tests/c/nonfinite.onnx: a model that satisfies the envlight I/O contract but whose
output is never finite, so the C harness can check ENVLIGHT_ERR_INFERENCE end to end.

  input  `frame`: float32 [N, 3, 48, 64];  output `sh`: float32 [N, 27]
  sh = (mean over H, W of frame[c] selected into sh[c*9]) / 0  ->  +inf or NaN (0/0) everywhere.

Only the `onnx` package is needed; deterministic (same bytes every run).
Usage: python3 tests/c/make_nonfinite_model.py [OUT.onnx]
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
    nodes = [
        helper.make_node("ReduceMean", ["frame"], ["mean"], axes=[2, 3], keepdims=0, name="mean_hw"),
        helper.make_node("MatMul", ["mean", "select"], ["sel"], name="to_sh"),
        helper.make_node("Div", ["sel", "zero"], ["sh"], name="div_by_zero"),
    ]
    inits = [numpy_helper.from_array(select, name="select"),
             numpy_helper.from_array(np.zeros((1,), dtype=np.float32), name="zero")]
    graph = helper.make_graph(nodes, "envlight_nonfinite_fixture", [frame], [sh], initializer=inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)],
                              producer_name="envlight/tests/c/make_nonfinite_model.py",
                              doc_string="Test fixture: every output is inf or NaN.")
    model.ir_version = 8
    helper.set_model_props(model, {"envlight.encoding": "linear", "envlight.sh_order": "2"})
    onnx.checker.check_model(model, full_check=True)
    return model


def main() -> int:
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "nonfinite.onnx")
    onnx.save(build(), out)
    print(f"wrote {out} ({os.path.getsize(out)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
