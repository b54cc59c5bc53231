"""Table of training/attempts.sh: Rust-evaluator metrics per group of runs (mean +- sample sd over
seeds) and per-panorama paired comparisons (mean over each panorama's 16 views; t statistic over
the 18 validation panoramas; how many panoramas improve).

    python3 -m training.attempts_table --runs runs
"""
import argparse
import collections
import json
import os

import numpy as np

from training.data_experiment_table import mean_std_range

GROUPS = [
    ("baseline rerun (`all`, 10 epochs)", ["base"]),
    ("+ chroma-angle loss, weight 1", ["chr1"]),
    ("+ chroma-angle loss, weight 3", ["chr3"]),
    ("`cast` synthetic views, 10 epochs", ["cast", "cast_s1", "cast_s2"]),
    ("`cast`, no synthetic indoor rooms", ["out_s0"]),
    ("`cast`, 20 epochs", ["long_s0", "long_s1", "long_s2"]),
    ("`cast`, 40 epochs", ["long40_s0", "long40_s1"]),
    ("`cast`, 80 epochs", ["long80_s0"]),
    ("`cast`, 20 epochs, weight EMA 0.998", ["ema20_s0", "ema20_s1", "ema20_s2"]),
]
# (reference, candidate): same seed, one change
PAIRS = [("cast", "long_s0"), ("cast", "long40_s0"), ("cast", "ema20_s0"), ("base", "chr3")]


def load(runs, name):
    p = os.path.join(runs, f"eval16_{name}.json")
    return json.load(open(p)) if os.path.exists(p) else None


def summary(r):
    """The report's own summary of the CNN: nrmse median and mean, si_nrmse and chroma medians."""
    c = next(x for x in r["methods"] if x["method"] == "cnn")
    return [c["nrmse"]["median"], c["nrmse"]["mean"], c["si_nrmse"]["median"], c["chroma_deg"]["median"]]


def per_panorama(r, key="nrmse"):
    d = collections.defaultdict(list)
    for v in r["views"]:
        d[v["params"]["panorama"]].append(v["metrics"]["cnn"][key])
    return {p: float(np.mean(x)) for p, x in d.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", default="runs")
    a = ap.parse_args(argv)
    print("| change | seeds | nrmse median | nrmse mean | si_nrmse median | chroma° median | per-seed mean nrmse |")
    print("|---|---|---|---|---|---|---|")
    for label, names in GROUPS:
        rows = [summary(r) for r in (load(a.runs, n) for n in names) if r is not None]
        if not rows:
            continue
        cols = list(zip(*rows))

        def cell(i):
            mu, sd, _ = mean_std_range(cols[i])
            return f"{mu:.3f} ± {sd:.3f}" if len(rows) > 1 else f"{mu:.3f}"

        print(f"| {label} | {len(rows)} | {cell(0)} | {cell(1)} | {cell(2)} | {mean_std_range(cols[3])[0]:.2f} | "
              + ", ".join(f"{v:.3f}" for v in cols[1]) + " |")
    print("\nPaired per panorama (candidate - reference, mean nrmse over each panorama's views):")
    for ref, cand in PAIRS:
        ra, rb = load(a.runs, ref), load(a.runs, cand)
        if ra is None or rb is None:
            continue
        pa, pb = per_panorama(ra), per_panorama(rb)
        d = np.array([pb[p] - pa[p] for p in sorted(pa)])
        t = d.mean() / (d.std(ddof=1) / np.sqrt(len(d)))
        print(f"* {cand} vs {ref}: {d.mean():+.4f} (t = {t:+.2f}), better on {int((d < 0).sum())} of {len(d)} panoramas")


if __name__ == "__main__":
    main()
