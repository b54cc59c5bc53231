#!/usr/bin/env python3
"""Builds the models of the resource-bound tests (tests/c/hardening.c, tests/model_files.rs) into
tests/c/models/. Each satisfies the envlight model I/O contract except for the one property it
tests, so that property alone decides the status:

  input_1024.onnx     input [1, 3, 1024, 1024]: the largest accepted input (loads, runs)
  input_1025.onnx     input [1, 3, 1025, 1025]: over the 1024 bound -> ENVLIGHT_ERR_INVALID_ARGUMENT
  input_8192.onnx     input [1, 3, 8192, 8192]: the audit's 1 GB-per-caller input -> INVALID_ARGUMENT
  external_data.onnx  the 3x27 weight stored in "weights.bin" (ONNX external data) -> MODEL_INVALID,
                      even when ./weights.bin exists (ONNX Runtime would read it from the working
                      directory)

Graph (as tests/fixtures/mean_color.onnx): ReduceMean over H, W -> MatMul with a 3x27 selection.
Only the `onnx` package is needed; deterministic (same bytes every run).
Usage: python3 tests/c/make_bound_models.py [OUT_DIR]
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper


def build(h: int, w: int, external: bool = False) -> onnx.ModelProto:
    frame = helper.make_tensor_value_info("frame", TensorProto.FLOAT, [1, 3, h, w])
    sh = helper.make_tensor_value_info("sh", TensorProto.FLOAT, [1, 27])
    select = np.zeros((3, 27), dtype=np.float32)
    for c in range(3):
        select[c, c * 9] = 1.0
    if external:
        sel = TensorProto(name="select", data_type=TensorProto.FLOAT, dims=[3, 27])
        sel.data_location = TensorProto.EXTERNAL
        for k, v in (("location", "weights.bin"), ("length", str(select.nbytes))):
            e = sel.external_data.add()
            e.key, e.value = k, v
    else:
        sel = numpy_helper.from_array(select, name="select")
    nodes = [
        helper.make_node("ReduceMean", ["frame"], ["mean"], axes=[2, 3], keepdims=0, name="mean_hw"),
        helper.make_node("MatMul", ["mean", "select"], ["sh"], name="to_sh"),
    ]
    graph = helper.make_graph(nodes, "envlight_bound_fixture", [frame], [sh], initializer=[sel])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)],
                              producer_name="envlight/tests/c/make_bound_models.py")
    model.ir_version = 8
    helper.set_model_props(model, {"envlight.encoding": "linear", "envlight.sh_order": "2"})
    if not external:
        onnx.checker.check_model(model, full_check=True)
    return model


def main() -> int:
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "models")
    os.makedirs(out, exist_ok=True)
    for name, model in (("input_1024.onnx", build(1024, 1024)), ("input_1025.onnx", build(1025, 1025)),
                        ("input_8192.onnx", build(8192, 8192)), ("external_data.onnx", build(48, 64, True))):
        with open(os.path.join(out, name), "wb") as f:
            f.write(model.SerializeToString())
    return 0


if __name__ == "__main__":
    sys.exit(main())
