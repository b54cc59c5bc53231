"""The one reporting helper of the experiment scripts: reading `envlight eval --json` reports
(the Rust evaluator, the library's own inference path) and turning them into the numbers the
model card quotes: per-method summaries, the judged ratios, mean +- sd over seeds, paired
per-panorama comparisons and Markdown tables.

Report layout (lab/src/eval.rs): ``methods: [{method, nrmse: {mean, median, ...}, si_nrmse,
chroma_deg, dir_deg, neg}]`` and ``views: [{params: {panorama, ...}, gt_sh, predictions:
{method: sh27}, metrics: {method: {nrmse, si_nrmse, ...}}}]``.
"""
import collections
import json
import math
import os

import numpy as np

BASELINES = ("gray_world", "classical")
# issue 4's targets, as fractions of the better baseline (chroma in degrees, absolute)
TARGETS = {"nrmse_median": 0.6, "nrmse_mean": 0.8, "si_nrmse_median": 0.7, "chroma_deg_median": 4.0}


def load_report(path):
    """The parsed report, or None when the file does not exist (a run not done yet)."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def method_stats(report):
    """{method name: its summary record} of one report."""
    return {m["method"]: m for m in report["methods"]}


def summary(report, method="cnn"):
    """The report's own summary of one method as a flat dict (medians and means it computed)."""
    m = method_stats(report)[method]
    return {"nrmse_median": m["nrmse"]["median"], "nrmse_mean": m["nrmse"]["mean"],
            "si_nrmse_median": m["si_nrmse"]["median"], "chroma_deg_median": m["chroma_deg"]["median"],
            "neg": m.get("neg", float("nan"))}


def judged_ratios(report, method="cnn"):
    """(median nrmse, mean nrmse, median si_nrmse) of `method` over the better of gray-world and
    classical in the same report, the form of issue 4's targets."""
    s, base = summary(report, method), [summary(report, b) for b in BASELINES]
    return tuple(s[k] / min(b[k] for b in base) for k in ("nrmse_median", "nrmse_mean", "si_nrmse_median"))


def per_view(report, method="cnn", key="nrmse"):
    """[V] array of one per-view metric."""
    return np.array([v["metrics"][method][key] for v in report["views"]], dtype=np.float64)


def per_panorama(report, method="cnn", key="nrmse"):
    """{panorama: mean of the metric over its views}."""
    d = collections.defaultdict(list)
    for v in report["views"]:
        d[v["params"]["panorama"]].append(v["metrics"][method][key])
    return {p: float(np.mean(x)) for p, x in d.items()}


def paired(ref, cand, method="cnn", key="nrmse", cand_method=None):
    """Candidate - reference per panorama (means over each panorama's views): (mean difference,
    its t statistic, panoramas where the candidate is better, panoramas)."""
    pa, pb = per_panorama(ref, method, key), per_panorama(cand, cand_method or method, key)
    d = np.array([pb[p] - pa[p] for p in sorted(pa)])
    t = d.mean() / (d.std(ddof=1) / math.sqrt(len(d))) if len(d) > 1 and d.std(ddof=1) > 0 else float("nan")
    return float(d.mean()), float(t), int((d < 0).sum()), len(d)


def mean_std_range(values):
    """(mean, sample standard deviation, max - min); sd and range are NaN for one value."""
    v = list(values)
    mu = sum(v) / len(v)
    sd = math.sqrt(sum((x - mu) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
    return mu, sd, (max(v) - min(v)) if len(v) > 1 else float("nan")


def mean_sd_cell(values, fmt="{:.3f}"):
    """'mean ± sd' over seeds, or the single value."""
    mu, sd, _ = mean_std_range(values)
    return fmt.format(mu) + ("" if math.isnan(sd) else " ± " + fmt.format(sd))


def markdown_table(header, rows):
    """A Markdown table from a header list and rows of already formatted cells."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def write_markdown(lines, out=None):
    """Joins the lines of a Markdown report, writes it to `out` when given and prints it."""
    md = "\n".join(lines) + "\n"
    if out:
        with open(out, "w") as f:
            f.write(md)
    print(md)
