"""Speed against error: joins `envlight bench-models` timings with `envlight eval` metrics.

For every model given as NAME=MODEL.onnx[:EVAL.json], this script
  1. times all models in ONE `envlight bench-models` run (ONNX Runtime, 1 intra-op thread,
     interleaved round-robin, full path RGBA8 frame -> SH27, median/p90/p99 over --runs runs),
  2. reads each model's validation metrics from its `envlight eval --json` report (nrmse etc.),
  3. writes a Markdown table and a PNG plot (latency on x, median nrmse on y, the Pareto front
     marked, the paper's 30.7 ms CPU / 4.4 ms GPU as reference lines).

Usage:
  python3 benches/speed_vs_error.py --out benches/results \
      shipped=model/envlight.onnx:runs/eval16_ship.json replica=runs/replica/model.onnx:runs/eval16_replica.json ...
The classical estimator is timed in the same run and its metrics come from the first report.
A model whose report is not at hand (e.g. the paper replica, retrained in an earlier session) can
be given as NAME=MODEL.onnx and --quoted NAME=MEDIAN,MEAN,SI,CHROMA: it is timed in this run and
its quoted metrics are marked as such in the table and the plot.
"""
import argparse
import json
import os
import subprocess
import sys

PAPER_CPU_MS = 30.7
PAPER_GPU_MS = 4.4


def parse_spec(s):
    name, rest = s.split("=", 1)
    model, _, ev = rest.partition(":")
    return name, model, (ev or None)


def metrics(eval_json, method):
    with open(eval_json) as f:
        rep = json.load(f)
    for m in rep["methods"]:
        if m["method"] == method:
            return m
    raise KeyError(f"{method} not in {eval_json}")


def pareto(points):
    """Indices of points not dominated in (latency, nrmse), both lower-is-better."""
    front = []
    for i, (x, y) in enumerate(points):
        if not any((x2 <= x and y2 <= y) and (x2 < x or y2 < y) for j, (x2, y2) in enumerate(points) if j != i):
            front.append(i)
    return front


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("models", nargs="+", help="NAME=MODEL.onnx[:EVAL.json]")
    ap.add_argument("--out", default="benches/results")
    ap.add_argument("--runs", type=int, default=500)
    ap.add_argument("--warmup", type=int, default=50)
    ap.add_argument("--envlight", default="target/release/envlight")
    ap.add_argument("--frame", default="examples/frame.png")
    ap.add_argument("--quoted", nargs="*", default=[], help="NAME=nrmse_median,nrmse_mean,si_median,chroma_median")
    args = ap.parse_args()
    quoted = {}
    for q in args.quoted:
        n, v = q.split("=", 1)
        a, b, c, d = (float(x) for x in v.split(","))
        quoted[n] = {"nrmse": {"median": a, "mean": b}, "si_nrmse": {"median": c}, "chroma_deg": {"median": d}}
    os.makedirs(args.out, exist_ok=True)
    specs = [parse_spec(s) for s in args.models]
    timing_json = os.path.join(args.out, "timings.json")
    cmd = [args.envlight, "bench-models", "--models", *[m for _, m, _ in specs], "--runs", str(args.runs),
           "--warmup", str(args.warmup), "--frame", args.frame, "--json", timing_json]
    print("$", " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True)
    with open(timing_json) as f:
        timings = json.load(f)
    by_path = {t["path"]: t for t in timings if t["path"]}
    classical_t = next(t for t in timings if t["name"] == "classical")

    rows = []
    first_eval = next((e for _, _, e in specs if e), None)
    for name, model, ev in specs:
        t = by_path[model]
        m = metrics(ev, "cnn") if ev else quoted.get(name)
        rows.append((name + (" (quoted metrics)" if name in quoted else ""), t, m))
    if first_eval:
        rows.append(("classical (no model)", classical_t, metrics(first_eval, "classical")))
        gw = metrics(first_eval, "gray_world")
    else:
        gw = None

    lines = [
        f"Full path RGBA8 frame → SH27 through `envlight_estimate`-equivalent `Estimator::estimate`, ONNX Runtime on 1 thread, "
        f"{args.runs} runs after {args.warmup} warm-up, all models interleaved in one process. "
        "Metrics: `envlight eval` on the validation panoramas (see each model's eval JSON).",
        "",
        "| model | input | median ms (256×192 frame) | p90 | p99 | median ms (frame at input size) | speed-up vs replica | nrmse median | nrmse mean | si_nrmse median | chroma° median |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    replica = next((t for n, t, _ in rows if n.startswith("replica")), None)
    for name, t, m in rows:
        a, b = t["at_256x192"], t["at_input_size"]
        sp = f"{replica['at_256x192']['median_ms'] / a['median_ms']:.1f}×" if replica else ""
        mm = (f"{m['nrmse']['median']:.3f} | {m['nrmse']['mean']:.3f} | {m['si_nrmse']['median']:.3f} | {m['chroma_deg']['median']:.2f}"
              if m else " | | | ")
        lines.append(f"| {name} | {t['input_width']}×{t['input_height']} | {a['median_ms']:.3f} | {a['p90_ms']:.3f} | {a['p99_ms']:.3f} | "
                     f"{b['median_ms']:.3f} | {sp} | {mm} |")
    if gw:
        lines.append(f"| gray-world (no model) | | | | | | | {gw['nrmse']['median']:.3f} | {gw['nrmse']['mean']:.3f} | "
                     f"{gw['si_nrmse']['median']:.3f} | {gw['chroma_deg']['median']:.2f} |")
    table = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "speed_vs_error.md"), "w") as f:
        f.write(table)
    print(table)

    pts = [(t["at_256x192"]["median_ms"], m["nrmse"]["median"], n) for n, t, m in rows if m]
    if pts:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        front = pareto([(x, y) for x, y, _ in pts])
        ax.scatter(xs, ys, color="tab:blue", zorder=3)
        fp = sorted((pts[i] for i in front), key=lambda p: p[0])
        ax.plot([p[0] for p in fp], [p[1] for p in fp], "--", color="tab:green", label="Pareto front", zorder=2)
        for x, y, n in pts:
            ax.annotate(n, (x, y), textcoords="offset points", xytext=(5, 4), fontsize=8)
        if gw:
            ax.axhline(gw["nrmse"]["median"], color="gray", lw=0.8, ls=":", label="gray-world nrmse")
        ax.axvline(PAPER_CPU_MS, color="tab:red", lw=1, label="paper: 30.7 ms CPU")
        ax.axvline(PAPER_GPU_MS, color="tab:orange", lw=1, label="paper: 4.4 ms GPU")
        ax.set_xscale("log")
        ax.set_xlabel("latency, median ms per 256×192 frame (1 CPU thread, log scale)")
        ax.set_ylabel("median nrmse (validation views)")
        ax.set_title("envlight: speed against error")
        ax.legend(fontsize=8, loc="best")
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "speed_vs_error.png"))
        print(f"wrote {args.out}/speed_vs_error.png", file=sys.stderr)


if __name__ == "__main__":
    main()
