"""Table of training/experiments/attempts.sh: Rust-evaluator metrics per group of runs (mean +- sample sd over
seeds) and per-panorama paired comparisons (mean over each panorama's 16 views; t statistic over
the 18 validation panoramas; how many panoramas improve).

    python3 -m training.experiments.attempts_table --runs runs
"""
import argparse
import os

from training.experiments.reporting import load_report, mean_sd_cell, mean_std_range, paired, summary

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


COLS = ("nrmse_median", "nrmse_mean", "si_nrmse_median", "chroma_deg_median")


def load(runs, name):
    return load_report(os.path.join(runs, f"eval16_{name}.json"))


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
        cols = [[r[k] for r in rows] for k in COLS]
        print(f"| {label} | {len(rows)} | {mean_sd_cell(cols[0])} | {mean_sd_cell(cols[1])} | {mean_sd_cell(cols[2])} | "
              f"{mean_std_range(cols[3])[0]:.2f} | " + ", ".join(f"{v:.3f}" for v in cols[1]) + " |")
    print("\nPaired per panorama (candidate - reference, mean nrmse over each panorama's views):")
    for ref, cand in PAIRS:
        ra, rb = load(a.runs, ref), load(a.runs, cand)
        if ra is None or rb is None:
            continue
        d, t, better, n = paired(ra, rb)
        print(f"* {cand} vs {ref}: {d:+.4f} (t = {t:+.2f}), better on {better} of {n} panoramas")


if __name__ == "__main__":
    main()
