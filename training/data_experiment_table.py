"""Table of the data experiment (training/data_experiment.sh): Rust-evaluator metrics on the real
validation panoramas per training-data arm, mean over seeds with the seed-to-seed range, and the
keep/drop decision of the default recipe.

Decision rule (issue 7): an arm is kept only if it lowers the validation mean nrmse of `real` by
at least 5% beyond the spread, i.e. nrmse(real) - nrmse(arm) >= 0.05 * nrmse(real) + spread, with
spread = the larger seed-to-seed range (max - min) of the two arms.

    python -m training.data_experiment_table runs/eval_exp_*.json --out runs/data_experiment.md
"""
import argparse
import json
import os
import re
from collections import defaultdict

ARMS = [("real", "real panoramas only"), ("aug", "real + exact augmentations"),
        ("synth", "real + synthetic (mixed)"), ("all", "real + augmentations + synthetic")]
METRICS = [("nrmse", "mean"), ("nrmse", "median"), ("si_nrmse", "median"), ("chroma_deg", "median"), ("dir_deg", "median")]


def load(paths):
    runs = defaultdict(dict)  # arm -> seed -> metrics
    base = None
    for p in paths:
        m = re.search(r"eval_exp_([a-z]+)_s(\d+)\.json$", os.path.basename(p))
        if not m:
            continue
        d = json.load(open(p))
        by = {x["method"]: x for x in d["methods"]}
        runs[m.group(1)][int(m.group(2))] = by["cnn"]
        base = base or by
        n_views = len(d["views"])
    return runs, base, n_views


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("reports", nargs="+")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    runs, base, n_views = load(a.reports)

    def stat(arm, metric, agg):
        v = [r[metric][agg] if isinstance(r[metric], dict) else r[metric] for r in runs[arm].values()]
        return sum(v) / len(v), (max(v) - min(v)) if len(v) > 1 else float("nan"), len(v)

    lines = [f"Rust evaluator (`envlight eval`, deringing on), {n_views} fresh views of the 18 real validation panoramas; "
             "mean over seeds, ± = seed-to-seed range (max − min).", "",
             "| training data | seeds | " + " | ".join(f"{m} {g}" for m, g in METRICS) + " | Δ mean nrmse vs real | decision |",
             "|---|---|" + "---|" * len(METRICS) + "---|---|"]
    real = stat("real", "nrmse", "mean") if "real" in runs else None
    for arm, label in ARMS:
        if arm not in runs:
            continue
        cells = []
        for metric, agg in METRICS:
            mu, rng, n = stat(arm, metric, agg)
            cells.append(f"{mu:.4f} ± {rng:.4f}" if metric.endswith("nrmse") else f"{mu:.2f} ± {rng:.2f}")
        if arm == "real" or real is None:
            delta, decision = "—", "baseline"
        else:
            mu, rng, _ = stat(arm, "nrmse", "mean")
            spread = max(rng, real[1])
            gain = real[0] - mu
            delta = f"{-gain / real[0] * 100:+.1f}%"
            need = 0.05 * real[0] + spread
            decision = "keep" if gain >= need else f"drop (needs −{need / real[0] * 100:.1f}%)"
        lines.append(f"| {label} (`{arm}`) | {len(runs[arm])} | " + " | ".join(cells) + f" | {delta} | {decision} |")
    lines.append("")
    for b in ("gray_world", "classical"):
        if b in base:
            m = base[b]
            lines.append(f"Baseline {b}: nrmse mean {m['nrmse']['mean']:.4f}, median {m['nrmse']['median']:.4f}, "
                         f"si_nrmse median {m['si_nrmse']['median']:.4f}, chroma median {m['chroma_deg']['median']:.2f}°, "
                         f"dir median {m['dir_deg']['median']:.2f}°.")
    md = "\n".join(lines) + "\n"
    if a.out:
        open(a.out, "w").write(md)
    print(md)


if __name__ == "__main__":
    main()
