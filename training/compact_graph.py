"""Rewrite an exported ONNX model so that ONNX Runtime runs whole-tensor ops instead of dozens of
tiny ones, with the same outputs (issue #27).

    python -m training.compact_graph --in model/envlight.onnx --out model/envlight.onnx

Exports made before `models.AdaptiveAvgPool` learnt its pooling matrix spell every pooling bin
that does not divide its feature map as a Slice + ReduceMean, and stack the bins back with
Unsqueeze + Concat: the shipped 64x48 model had 711 nodes, and ONNX Runtime spent most of a run
dispatching them (a small node costs about as much as a 1x1 convolution here). The passes:

1. **Spatial pooling regions.** A region is the set of Slice / ReduceMean / Unsqueeze / Concat
   nodes fed, through constants only, by one 4-D tensor X [N, C, H, W] and acting on its
   spatial axes alone. Each tensor the region hands to the rest of the graph is then a fixed
   linear map of X's H x W plane, the same for every (n, c): the map is read off by evaluating
   the region on the H*W one-hot planes. A map that is a regular k x l average becomes one
   AveragePool; any other becomes X reshaped to [N, C, H*W] times a constant [H*W, bins] matrix
   (one MatMul), reshaped to the region's shape unless every consumer flattens it anyway.
2. **Clean-up, to a fixed point:** `Gather(Shape(x), i)` of a static dimension and every node
   whose inputs are all constant become constants; a Slice that cuts exactly one input back out
   of a Concat becomes that input; Mul / Div by a constant 1 and Identity disappear; dead nodes
   and initializers go.

4. **The sRGB decode as an input.** A region of elementwise nodes fed by `frame` alone whose
   result is the exact sRGB decode of it (IEC 61966-2-1, as `src/colour.rs` decodes: checked on
   every 8-bit code and a sweep of [0, 1]) becomes a second graph input, `linear`, float32 of
   `frame`'s shape: the library decodes the frame by table lookup anyway, while the graph spent
   a Log and an Exp over every pixel on it (about a quarter of the shipped model's run). A
   polynomial decode (today's `models.srgb_to_linear`) is not the exact one and stays in the
   graph; the model I/O contract (docs/DESIGN.md) makes `linear` optional. Callers feed it with
   `feeds`.

Every pass keeps the arithmetic of what it replaces: bins of one value are that value, bins of
two are the same two products summed, and only the regular averages of pass 1 may sum in another
order. `check` runs both files in onnxruntime on random and real-looking frames (examples/frame.png
and synthetic lamps with clipped highlights) and fails above `TOL`. metadata_props, the opset and
the input/output names and shapes are kept.
"""
import argparse
import json
import os

import numpy as np
import onnx
from onnx import helper, numpy_helper, shape_inference
from onnx.reference import ReferenceEvaluator

TOL = 1e-6
LINEAR_INPUT = "linear"
ELEMENTWISE_OPS = {"Add", "Sub", "Mul", "Div", "Clip", "Log", "Exp", "Pow", "Sqrt", "Where", "LessOrEqual", "Less",
                   "Greater", "GreaterOrEqual", "Max", "Min", "Neg", "Abs"}
SHIPPED = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "model", "envlight.onnx")
REGION_OPS = {"Slice", "ReduceMean", "Unsqueeze", "Concat"}
PURE_OPS = {"Add", "Sub", "Mul", "Div", "Cast", "Concat", "Unsqueeze", "Squeeze", "Reshape", "Gather", "Slice",
            "Transpose", "ConstantOfShape", "Shape", "Range", "Neg", "Floor", "Identity", "Equal", "Where"}


class Graph:
    """A mutable view of an onnx GraphProto: nodes, constants (initializers and Constant nodes) and
    the producer / consumers of every tensor."""

    def __init__(self, model):
        self.model = model
        self.g = model.graph
        self.consts = {i.name: numpy_helper.to_array(i) for i in self.g.initializer}
        nodes = []
        for n in self.g.node:
            if n.op_type == "Constant" and len(n.attribute) == 1 and n.attribute[0].name == "value":
                self.consts[n.output[0]] = numpy_helper.to_array(n.attribute[0].t)
            else:
                nodes.append(n)
        self.nodes = nodes
        self.shapes = {}
        self.refresh_shapes()

    def refresh_shapes(self):
        m = self.to_model(prune=False)
        inferred = shape_inference.infer_shapes(m, strict_mode=False)
        self.shapes = {}
        for vi in list(inferred.graph.value_info) + list(inferred.graph.input) + list(inferred.graph.output):
            t = vi.type.tensor_type
            if t.HasField("shape"):
                self.shapes[vi.name] = [d.dim_value if d.HasField("dim_value") else None for d in t.shape.dim]

    def producer(self, name):
        for n in self.nodes:
            if name in n.output:
                return n
        return None

    def consumers(self, name):
        return [n for n in self.nodes if name in n.input]

    def outputs(self):
        return {o.name for o in self.g.output}

    def const(self, name):
        return self.consts.get(name) if name else None

    def rename_input(self, old, new):
        """Every consumer of `old` reads `new` instead (callers never rename a graph output)."""
        for n in self.nodes:
            for i, x in enumerate(n.input):
                if x == old:
                    n.input[i] = new

    def to_model(self, prune=True):
        if prune:
            self.prune()
        used = {x for n in self.nodes for x in n.input}
        inits = [numpy_helper.from_array(np.asarray(v), k) for k, v in self.consts.items() if k in used]
        g = helper.make_graph(self.nodes, self.g.name, list(self.g.input), list(self.g.output), inits)
        m = helper.make_model(g, opset_imports=list(self.model.opset_import), producer_name=self.model.producer_name,
                              producer_version=self.model.producer_version, ir_version=self.model.ir_version)
        for p in self.model.metadata_props:
            m.metadata_props.add().CopyFrom(p)
        return m

    def prune(self):
        """Drops nodes whose outputs nobody reads."""
        needed = set(self.outputs())
        keep = []
        for n in reversed(self.nodes):
            if any(o in needed for o in n.output):
                keep.append(n)
                needed.update(x for x in n.input if x)
        self.nodes = list(reversed(keep))


def _axes(g, node, rank):
    """The (non-negative) axes a Slice / ReduceMean / Unsqueeze / Concat node works on, or None
    when they are not constant."""
    if node.op_type == "Concat":
        a = helper.get_attribute_value(next(x for x in node.attribute if x.name == "axis"))
        return [a % rank]
    if node.op_type == "Slice":
        if len(node.input) < 4 or any(g.const(x) is None for x in node.input[1:]):
            return None
        return [int(a) % rank for a in g.const(node.input[3])]
    if node.op_type == "ReduceMean":
        attr = {a.name: helper.get_attribute_value(a) for a in node.attribute}
        axes = attr.get("axes")
        if axes is None and len(node.input) > 1:
            axes = g.const(node.input[1])
        return None if axes is None else [int(a) % rank for a in axes]
    if node.op_type == "Unsqueeze":
        axes = g.const(node.input[1]) if len(node.input) > 1 else None
        return None if axes is None else [int(a) % rank for a in axes]
    return None


def _spatial_region(g, x):
    """The pooling region fed by the 4-D tensor `x` (module docs, pass 1): its nodes in graph
    order and the region tensors read outside it."""
    shape = g.shapes.get(x)
    if not shape or len(shape) != 4 or None in shape[1:]:
        return [], []
    inside, nodes = {x}, []
    for n in g.nodes:
        if n.op_type not in REGION_OPS:
            continue
        data = [i for i in n.input[:1] if i] if n.op_type != "Concat" else list(n.input)
        if not data or not all(i in inside for i in data) or any(i in inside for i in n.input[1:] if n.op_type != "Concat"):
            continue
        in_rank = len(g.shapes.get(data[0]) or [])
        out_rank = len(g.shapes.get(n.output[0]) or [])
        if not in_rank or not out_rank:
            continue
        axes = _axes(g, n, out_rank if n.op_type == "Unsqueeze" else in_rank)
        if axes is None or any(a < 2 for a in axes):
            continue
        if n.op_type == "Slice" and any(int(s) != 1 for s in (g.const(n.input[4]) if len(n.input) > 4 else [1])):
            continue
        nodes.append(n)
        inside.add(n.output[0])
    if not any(n.op_type == "ReduceMean" for n in nodes):
        return [], []
    produced = {n.output[0] for n in nodes}
    outside_reads = {i for n in g.nodes if n not in nodes for i in n.input}
    exits = [t for t in (n.output[0] for n in nodes) if t in outside_reads or t in g.outputs()]
    return nodes, exits


def _region_matrix(g, x, nodes, exit_name):
    """The linear map of the region from one H x W plane of `x` to `exit_name`: [H*W, bins] and the
    exit's trailing shape, by evaluating the region on every one-hot plane."""
    _, _, h, w = g.shapes[x]
    needed = {exit_name}
    sub = []
    for n in reversed(nodes):
        if n.output[0] in needed:
            sub.append(n)
            needed.update(n.input)
    sub.reverse()
    consts = {k: v for k, v in g.consts.items() if k in needed}
    inp = helper.make_tensor_value_info(x, onnx.TensorProto.FLOAT, None)
    out = helper.make_tensor_value_info(exit_name, onnx.TensorProto.FLOAT, None)
    graph = helper.make_graph(sub, "region", [inp], [out], [numpy_helper.from_array(np.asarray(v), k) for k, v in consts.items()])
    model = helper.make_model(graph, opset_imports=list(g.model.opset_import))
    planes = np.eye(h * w, dtype=np.float32).reshape(h * w, 1, h, w)
    (y,) = ReferenceEvaluator(model).run(None, {x: planes})
    return y.reshape(h * w, -1), list(y.shape[2:])


def _regular_average(p, h, w, tail):
    """(kh, kw) when `p` is the k x l average pool of an H x W plane onto `tail` (= [H/kh, W/kw])."""
    if len(tail) != 2 or h % tail[0] or w % tail[1]:
        return None
    kh, kw = h // tail[0], w // tail[1]
    want = np.zeros_like(p)
    for i in range(h):
        for j in range(w):
            want[i * w + j, (i // kh) * tail[1] + j // kw] = 1.0 / (kh * kw)
    return (kh, kw) if np.allclose(p, want, rtol=0, atol=1e-7) else None


def pool_regions(g):
    """Pass 1 (module docs). Returns the number of regions rewritten."""
    done = 0
    for x in list(g.shapes):
        nodes, exits = _spatial_region(g, x)
        if not nodes:
            continue
        _, _, h, w = g.shapes[x]
        rewritten = False
        for e in exits:
            prod = g.producer(e)
            if prod.op_type == "ReduceMean" and prod.input[0] == x:
                continue  # already one op
            p, tail = _region_matrix(g, x, nodes, e)
            base = e + "/pooled"
            regular = _regular_average(p, h, w, tail)
            if regular:
                new = [helper.make_node("AveragePool", [x], [base], kernel_shape=list(regular), strides=list(regular))]
                result = base
            else:
                g.consts[base + "/plane_shape"] = np.array([0, 0, h * w], dtype=np.int64)
                g.consts[base + "/matrix"] = p.astype(np.float32)
                new = [helper.make_node("Reshape", [x, base + "/plane_shape"], [base + "/planes"]),
                       helper.make_node("MatMul", [base + "/planes", base + "/matrix"], [base])]
                flattened = all(c.op_type == "Flatten" and helper.get_attribute_value(c.attribute[0]) == 1
                                for c in g.consumers(e)) and e not in g.outputs()
                result = base
                if not flattened:
                    g.consts[base + "/shape"] = np.array([0, 0] + tail, dtype=np.int64)
                    new.append(helper.make_node("Reshape", [base, base + "/shape"], [base + "/shaped"]))
                    result = base + "/shaped"
            at = g.nodes.index(prod)
            g.nodes[at + 1:at + 1] = new
            g.rename_input(e, result)
            done += 1
            rewritten = True
        if rewritten:
            g.prune()
            g.refresh_shapes()
    return done


def _attr(node, name, default=None):
    for a in node.attribute:
        if a.name == name:
            return helper.get_attribute_value(a)
    return default


def pooling_into_gemm(g):
    """Pass 2 (module docs): a pooling MatMul whose result is only flattened into the rows of a
    Gemm (through a Concat along axis 1) becomes part of the Gemm's weights. Returns the number
    of MatMuls folded."""
    done = 0
    for mm in [n for n in g.nodes if n.op_type == "MatMul"]:
        p, planes = g.const(mm.input[1]), mm.input[0]
        reshape = g.producer(planes)
        if p is None or p.ndim != 2 or reshape is None or reshape.op_type != "Reshape":
            continue
        # Reshapes that only split the bins keep the flattened order (the new exports' form).
        pooled, mm_shape = mm.output[0], g.shapes.get(mm.output[0])
        while len(g.consumers(pooled)) == 1 and g.consumers(pooled)[0].op_type == "Reshape":
            shape = g.shapes.get(g.consumers(pooled)[0].output[0])
            if not shape or not mm_shape or shape[:2] != mm_shape[:2] or None in shape[1:]:
                break
            pooled = g.consumers(pooled)[0].output[0]
        flats = g.consumers(pooled)
        if len(flats) != 1 or flats[0].op_type != "Flatten" or _attr(flats[0], "axis", 1) != 1:
            continue
        flat = flats[0]
        cats = g.consumers(flat.output[0])
        if len(cats) != 1 or cats[0].op_type != "Concat" or _attr(cats[0], "axis") not in (1, -1):
            continue
        cat = cats[0]
        gemms = g.consumers(cat.output[0])
        if len(gemms) != 1 or gemms[0].op_type != "Gemm" or gemms[0].input[0] != cat.output[0]:
            continue
        gemm = gemms[0]
        w = g.const(gemm.input[1])
        if (w is None or _attr(gemm, "transA", 0) or not _attr(gemm, "transB", 0) or _attr(gemm, "alpha", 1.0) != 1.0
                or len(g.consumers(gemm.input[1])) != 1):
            continue
        widths = [(g.shapes.get(i) or [None, None])[1] for i in cat.input]
        src = g.shapes.get(reshape.input[0])
        if None in widths or not src or len(src) != 4 or None in src[1:]:
            continue
        c, hw, bins = src[1], src[2] * src[3], p.shape[1]
        k = list(cat.input).index(flat.output[0])
        o = sum(widths[:k])
        assert widths[k] == c * bins and p.shape[0] == hw, (widths[k], c, bins, p.shape)
        w64 = w.astype(np.float64)
        block = w64[:, o:o + c * bins].reshape(-1, c, bins) @ p.T.astype(np.float64)  # [out, C, H*W]
        folded = np.concatenate([w64[:, :o], block.reshape(w.shape[0], c * hw), w64[:, o + c * bins:]], axis=1)
        g.consts[gemm.input[1]] = folded.astype(np.float32)
        # The Concat now reads the plane itself, flattened: Flatten of [N, C, H, W] is [N, C*H*W]
        # in the same order as the reshaped planes.
        flat.input[0] = reshape.input[0]
        done += 1
    if done:
        g.prune()
        g.refresh_shapes()
    return done


def pow_as_exp_log(g):
    """Pass 3 (module docs): `Pow(x, c)` by a constant scalar `c` that is not an integer becomes
    `Exp(c · Log(x))`, the same function (both NaN below 0, 0 at 0), in vectorised kernels."""
    done = 0
    for n in [n for n in g.nodes if n.op_type == "Pow"]:
        c = g.const(n.input[1])
        if c is None or c.size != 1 or c.dtype != np.float32 or float(c) == round(float(c)):
            continue
        x, y = n.input[0], n.output[0]
        g.consts[y + "/exponent"] = np.asarray(float(c), np.float32)
        new = [helper.make_node("Log", [x], [y + "/log"]), helper.make_node("Mul", [y + "/log", y + "/exponent"], [y + "/scaled"]),
               helper.make_node("Exp", [y + "/scaled"], [y])]
        at = g.nodes.index(n)
        g.nodes[at:at + 1] = new
        done += 1
    if done:
        g.refresh_shapes()
    return done


def srgb_to_linear(x):
    """The sRGB decode of `x` in float32 (IEC 61966-2-1), as `src/colour.rs::srgb_to_linear` computes
    it: the values the library feeds as `linear`."""
    x = np.asarray(x, np.float32)
    knee = np.float32(0.04045)
    power = ((np.maximum(x, knee) + np.float32(0.055)) / np.float32(1.055)) ** np.float32(2.4)
    return np.where(x <= knee, x / np.float32(12.92), power).astype(np.float32)


def feeds(session, frame):
    """The inputs of an onnxruntime `session` for `frame` (sRGB / 255, NCHW float32): `frame`, and
    `linear` (pass 4) when the model takes it."""
    out = {"frame": frame}
    if any(i.name == LINEAR_INPUT for i in session.get_inputs()):
        out[LINEAR_INPUT] = srgb_to_linear(frame)
    return out


def decode_as_input(g):
    """Pass 4 (module docs). Returns the number of exits replaced by the `linear` input (0 or 1)."""
    inputs = [i.name for i in g.g.input]
    if inputs != ["frame"] or LINEAR_INPUT in g.shapes:
        return 0
    shape = g.shapes.get("frame")
    if not shape or len(shape) != 4 or shape[1] is None:
        return 0
    inside, region = {"frame"}, []
    for n in g.nodes:
        data = [i for i in n.input if i and g.const(i) is None]
        consts = [g.const(i) for i in n.input if i and g.const(i) is not None]
        if n.op_type in ELEMENTWISE_OPS and data and all(i in inside for i in data) and all(c.size == 1 for c in consts):
            region.append(n)
            inside.update(n.output)
    outside_reads = {i for n in g.nodes if n not in region for i in n.input}
    exits = [o for n in region for o in n.output if o in outside_reads and o not in g.outputs()]
    # Every 8-bit code, and a sweep of [0, 1] between them.
    x = np.concatenate([np.arange(256, dtype=np.float32) / np.float32(255), np.linspace(0, 1, 4097, dtype=np.float32)])
    want = srgb_to_linear(x)
    done = 0
    for e in exits:
        needed, sub = {e}, []
        for n in reversed(region):
            if any(o in needed for o in n.output):
                sub.append(n)
                needed.update(n.input)
        sub.reverse()
        consts = [numpy_helper.from_array(np.asarray(g.const(i)), i) for n in sub for i in n.input if i and g.const(i) is not None]
        graph = helper.make_graph(sub, "decode", [helper.make_tensor_value_info("frame", onnx.TensorProto.FLOAT, None)],
                                  [helper.make_tensor_value_info(e, onnx.TensorProto.FLOAT, None)], consts)
        try:
            (y,) = ReferenceEvaluator(helper.make_model(graph, opset_imports=list(g.model.opset_import))).run(
                None, {"frame": x.reshape(1, 1, 1, -1)})
        except Exception:  # noqa: BLE001 - not a float tensor of the frame's shape: not the decode
            continue
        y = np.asarray(y, np.float64).reshape(-1)
        if y.shape != want.shape or not np.all(np.abs(y - want) <= 1e-6 + 1e-5 * np.abs(want)):
            continue
        if not done:
            vi = onnx.ValueInfoProto()
            vi.CopyFrom(g.g.input[0])
            vi.name = LINEAR_INPUT
            g.g.input.append(vi)
        g.rename_input(e, LINEAR_INPUT)
        done += 1
    if done:
        g.prune()
        g.refresh_shapes()
    return min(done, 1)


def _fold_constants(g):
    changed = False
    for n in list(g.nodes):
        if n.op_type == "Shape":
            continue
        if n.op_type == "Gather" and (prod := g.producer(n.input[0])) is not None and prod.op_type == "Shape":
            dims = g.shapes.get(prod.input[0])
            idx = g.const(n.input[1])
            if dims is None or idx is None or len(prod.attribute):
                continue
            picked = np.asarray(dims, dtype=object)[np.asarray(idx)]
            if np.any(np.equal(picked, None)):
                continue
            g.consts[n.output[0]] = np.asarray(picked, dtype=np.int64)
            g.nodes.remove(n)
            changed = True
            continue
        if n.op_type not in PURE_OPS or not all(g.const(i) is not None for i in n.input if i):
            continue
        sub = helper.make_graph([n], "fold", [], [onnx.ValueInfoProto(name=o) for o in n.output],
                                [numpy_helper.from_array(np.asarray(g.const(i)), i) for i in n.input if i])
        outs = ReferenceEvaluator(helper.make_model(sub, opset_imports=list(g.model.opset_import))).run(None, {})
        for o, v in zip(n.output, outs):
            g.consts[o] = np.asarray(v)
        g.nodes.remove(n)
        changed = True
    return changed


def _slice_of_concat(g):
    changed = False
    for n in list(g.nodes):
        if n.op_type != "Slice" or n.output[0] in g.outputs():
            continue
        cat = g.producer(n.input[0])
        if cat is None or cat.op_type != "Concat" or any(g.const(i) is None for i in n.input[1:]):
            continue
        rank = len(g.shapes.get(n.input[0]) or [])
        if not rank:
            continue
        starts, ends, axes = (g.const(n.input[k]) for k in (1, 2, 3))
        steps = g.const(n.input[4]) if len(n.input) > 4 else np.ones_like(starts)
        axis = helper.get_attribute_value(cat.attribute[0]) % rank
        if len(axes) != 1 or int(axes[0]) % rank != axis or int(steps[0]) != 1:
            continue
        widths = [(g.shapes.get(i) or [None] * rank)[axis] for i in cat.input]
        if None in widths:
            continue
        total = sum(widths)
        s, e = int(starts[0]), int(ends[0])
        s, e = (s + total if s < 0 else s), min(e + total if e < 0 else e, total)
        edges = np.cumsum([0] + widths)
        for k, i in enumerate(cat.input):
            if edges[k] == s and edges[k + 1] == e:
                g.rename_input(n.output[0], i)
                g.nodes.remove(n)
                changed = True
                break
    return changed


def _identities(g):
    changed = False
    for n in list(g.nodes):
        if n.output[0] in g.outputs():
            continue
        one = None
        if n.op_type == "Identity":
            one = n.input[0]
        elif n.op_type in ("Mul", "Div"):
            c = g.const(n.input[1])
            if c is not None and c.size == 1 and float(c) == 1.0 and c.dtype == np.float32:
                out, inp = g.shapes.get(n.output[0]), g.shapes.get(n.input[0])
                if out is not None and out == inp:
                    one = n.input[0]
        if one is not None:
            g.rename_input(n.output[0], one)
            g.nodes.remove(n)
            changed = True
    return changed


def clean_up(g):
    """Pass 2 (module docs), to a fixed point."""
    while True:
        changed = _fold_constants(g)
        changed |= _slice_of_concat(g)
        changed |= _identities(g)
        g.prune()
        g.refresh_shapes()
        if not changed:
            return


def rewrite(model):
    """The rewritten copy of `model` (module docs) and the number of pooling regions replaced."""
    copy = onnx.ModelProto()
    copy.CopyFrom(model)
    g = Graph(copy)
    done = {"pooling regions": pool_regions(g), "poolings folded into a Gemm": pooling_into_gemm(g),
            "powers as exp-log": pow_as_exp_log(g)}
    clean_up(g)
    done["sRGB decodes as the linear input"] = decode_as_input(g)
    clean_up(g)
    m = g.to_model()
    onnx.checker.check_model(m)
    return m, done


def count_nodes(model, constants=True):
    """Nodes of the graph (`constants=False`: not counting Constant nodes, which ONNX Runtime
    turns into initializers when it loads the file)."""
    return sum(1 for n in model.graph.node if constants or n.op_type != "Constant")


def optimised_node_count(path):
    """Nodes left after ONNX Runtime's own optimiser (level ALL, as the library runs it)."""
    import tempfile

    import onnxruntime as ort

    so = ort.SessionOptions()
    so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    so.intra_op_num_threads = 1
    with tempfile.TemporaryDirectory() as d:
        so.optimized_model_filepath = os.path.join(d, "opt.onnx")
        ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
        return count_nodes(onnx.load(so.optimized_model_filepath))


def test_frames(h, w, seed=0):
    """Random and real-looking frames (sRGB/255, NCHW): uniform noise (as floats and as 8-bit
    codes), black, white, lamps clipped at 1.0 on shaded walls, and examples/frame.png when PIL
    can read it."""
    rng = np.random.default_rng(seed)
    frames = {"random": rng.random((32, 3, h, w), dtype=np.float32),
              "random 8-bit": np.round(rng.random((32, 3, h, w)) * 255).astype(np.float32) / 255,
              "black": np.zeros((1, 3, h, w), np.float32), "white": np.ones((1, 3, h, w), np.float32)}
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    lamps = []
    for k in range(6):
        cy, cx, r = rng.uniform(0, h), rng.uniform(0, w), rng.uniform(1, h / 3)
        wall = rng.uniform(0.02, 0.5) * (0.6 + 0.4 * yy / h)
        glow = np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / (2 * r * r))
        tint = rng.uniform(0.6, 1.0, 3)
        img = np.stack([np.clip(wall + 2.0 * glow * t, 0, 1) for t in tint])
        lamps.append(np.round(img * 255) / 255)
    frames["lamps"] = np.stack(lamps).astype(np.float32)
    png = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "examples", "frame.png")
    try:
        from PIL import Image

        im = Image.open(png).convert("RGB").resize((w, h), Image.BOX)
        frames["frame.png"] = (np.asarray(im, np.float32) / 255).transpose(2, 0, 1)[None].copy()
    except Exception:  # noqa: BLE001 - PIL is optional; the other frames still check the rewrite
        pass
    return frames


def check(old_path, new_path, tol=TOL):
    """Max |new - old| over every output and test frame, in onnxruntime (level ALL, one thread)."""
    import onnxruntime as ort

    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    a = ort.InferenceSession(old_path, so, providers=["CPUExecutionProvider"])
    b = ort.InferenceSession(new_path, so, providers=["CPUExecutionProvider"])
    _, _, h, w = a.get_inputs()[0].shape
    names = [o.name for o in a.get_outputs()]
    assert names == [o.name for o in b.get_outputs()], "outputs differ"
    worst, identical = 0.0, True
    for frames in test_frames(h, w).values():
        for x in np.split(frames, len(frames)) + [frames]:
            for ya, yb in zip(a.run(names, feeds(a, x)), b.run(names, feeds(b, x))):
                assert ya.shape == yb.shape and np.all(np.isfinite(yb))
                worst = max(worst, float(np.max(np.abs(ya - yb))))
                identical &= bool(np.array_equal(ya, yb))
    if worst > tol:
        raise SystemExit(f"rewritten model differs by {worst:.3g} > {tol}")
    return worst, identical


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--in", dest="inp", required=True)
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    old = onnx.load(a.inp)
    new, done = rewrite(old)
    tmp_old = a.out + ".before.onnx"
    onnx.save_model(old, tmp_old)
    onnx.save_model(new, a.out)
    try:
        worst, identical = check(tmp_old, a.out)
        report = {"in": a.inp, "out": a.out, "rewrites": done, "nodes": {"before": count_nodes(old), "after": count_nodes(new)},
                  "nodes_not_constant": {"before": count_nodes(old, False), "after": count_nodes(new, False)},
                  "nodes_after_ort_optimiser": {"before": optimised_node_count(tmp_old), "after": optimised_node_count(a.out)},
                  "max_abs_diff": worst, "bit_identical": identical, "tolerance": TOL}
    finally:
        os.remove(tmp_old)
    print(json.dumps(report, indent=2))
    return report


if __name__ == "__main__":
    main()
