"""Table of the data experiment (training/experiments/data_experiment.sh): Rust-evaluator metrics on the real
validation panoramas per training-data arm, mean over seeds with the seed-to-seed spread, and the
keep/drop decision of the default recipe.

Decision rule (issue 7: keep an arm only if it lowers validation nrmse "by at least 5% beyond the
spread"): with m = mean over seeds of the mean nrmse,

    keep  iff  m(real) - m(arm) >= 0.05 * m(real) + SE,   SE = sqrt(s_real^2/n_real + s_arm^2/n_arm)

where s is the sample standard deviation over seeds, so SE is the standard error of the
difference of the two means. The stricter variant with the spread taken as the larger
seed-to-seed range (max - min) of the two arms is reported alongside.

    python -m training.experiments.data_experiment_table runs/eval_exp_*.json --out runs/data_experiment.md
"""
import argparse
import math
import os
import re
from collections import defaultdict

from training.experiments.reporting import load_report, mean_std_range, method_stats, write_markdown

ARMS = [("real", "real panoramas only"), ("aug", "real + exact augmentations"),
        ("synth", "real + synthetic, mixed (600 panoramas)"), ("all", "real + augmentations + synthetic"),
        ("synth3", "real + 3x synthetic (1,800 panoramas)")]
METRICS = [("nrmse", "mean"), ("nrmse", "median"), ("si_nrmse", "median"), ("chroma_deg", "median"), ("dir_deg", "median")]


def load(paths):
    runs = defaultdict(dict)  # arm -> seed -> metrics
    base, n_views = None, 0
    for p in paths:
        m = re.search(r"eval_exp_([a-z0-9]+)_s(\d+)\.json$", os.path.basename(p))
        if not m:
            continue
        d = load_report(p)
        by = method_stats(d)
        runs[m.group(1)][int(m.group(2))] = by["cnn"]
        base = base or by
        n_views = len(d["views"])
    return runs, base, n_views


def values(runs, arm, metric="nrmse", agg="mean"):
    return [r[metric][agg] for _, r in sorted(runs[arm].items())]


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("reports", nargs="+")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    runs, base, n_views = load(a.reports)
    lines = [f"Rust evaluator (`envlight eval`, deringing on), {n_views} fresh views of the 18 real validation panoramas. "
             "Each cell: mean over seeds ± sample standard deviation over seeds.", "",
             "| training data | seeds | " + " | ".join(f"{m} {g}" for m, g in METRICS)
             + " | per-seed mean nrmse | Δ vs real | needed (5% + SE) | decision | range rule |",
             "|---|---|" + "---|" * len(METRICS) + "---|---|---|---|---|"]
    real = mean_std_range(values(runs, "real")) if "real" in runs else None
    n_real = len(runs.get("real", {}))
    for arm, label in ARMS:
        if arm not in runs:
            continue
        cells = []
        for metric, agg in METRICS:
            mu, sd, _ = mean_std_range(values(runs, arm, metric, agg))
            fmt = "{:.4f}" if metric.endswith("nrmse") else "{:.2f}"
            cells.append(fmt.format(mu) + ("" if math.isnan(sd) else " ± " + fmt.format(sd)))
        per_seed = ", ".join(f"{v:.3f}" for v in values(runs, arm))
        if arm == "real" or real is None:
            delta = need_s = "—"
            decision = range_rule = "baseline"
        else:
            mu, sd, rng = mean_std_range(values(runs, arm))
            n = len(runs[arm])
            gain = real[0] - mu
            delta = f"{-gain / real[0] * 100:+.1f}%"
            if min(n, n_real) < 2:
                need_s, decision, range_rule = "—", "undecided (needs >= 2 seeds)", "—"
            else:
                se = math.sqrt(real[1] ** 2 / n_real + sd ** 2 / n)
                need = 0.05 * real[0] + se
                need_s = f"−{need / real[0] * 100:.1f}%"
                decision = "**keep**" if gain >= need else "drop"
                need_r = 0.05 * real[0] + max(rng, real[2])
                range_rule = f"{'keep' if gain >= need_r else 'drop'} (needs −{need_r / real[0] * 100:.1f}%)"
        lines.append(f"| {label} (`{arm}`) | {len(runs[arm])} | " + " | ".join(cells)
                     + f" | {per_seed} | {delta} | {need_s} | {decision} | {range_rule} |")
    lines.append("")
    for b in ("gray_world", "classical"):
        if base and b in base:
            m = base[b]
            lines.append(f"Baseline {b}: nrmse mean {m['nrmse']['mean']:.4f}, median {m['nrmse']['median']:.4f}, "
                         f"si_nrmse median {m['si_nrmse']['median']:.4f}, chroma median {m['chroma_deg']['median']:.2f}°, "
                         f"dir median {m['dir_deg']['median']:.2f}°.")
    write_markdown(lines, a.out)


if __name__ == "__main__":
    main()
