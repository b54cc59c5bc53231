"""The issue-#23 table of `envlight eval-turns --json` files: per variant and turn, at the last
frame, the fused median nrmse, its 80th percentile, the median |ln-scale| (ln of the estimate's
mean irradiance over the truth's), the median si_nrmse and the median chroma error, with the
single-frame median and the ratio. Several files (turn seeds) are pooled per row and also
shown one by one in `--per-file`.

    python3 -m training.experiments.turns_table runs/turns_s1.json runs/turns_s2.json
"""

import argparse
import json
from collections import defaultdict

import numpy as np


def rows(paths):
    groups = defaultdict(list)
    for p in paths:
        for t in json.load(open(p))["turns"]:
            groups[(t["variant"], t["spec"])].append(t)
    return groups


def line(ts):
    f = np.array([t["fused"][-1] for t in ts])
    s = np.array([t["single"][-1] for t in ts])
    ln_scale = np.array([-t["fused_ln_energy"][-1] for t in ts])
    si = np.array([t["fused_si"][-1] for t in ts])
    ch = np.array([t["fused_chroma"][-1] for t in ts])
    jit = np.array([t["jitter"]["fused"] for t in ts])
    jit_si = np.array([t["jitter"]["fused_si"] for t in ts])
    neg = sum(t["negative"] for t in ts)
    return (f"| {len(ts)} | {np.median(f):.3f} | {np.percentile(f, 80):.3f} | {np.median(np.abs(ln_scale)):.2f} "
            f"| {np.median(ln_scale):+.2f} | {np.median(si):.3f} | {np.median(ch):.1f}° | {np.median(s):.3f} "
            f"| {np.median(f) / np.median(s):.2f}× | {np.median(jit):.3f} ({np.median(jit_si):.3f}) | {neg} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("json", nargs="+")
    ap.add_argument("--per-file", action="store_true")
    a = ap.parse_args()
    head = ("| variant | turn | n | fused median | 80th pct | median \\|ln-scale\\| | median ln-scale | si | chroma "
            "| single median | ratio | jitter (si) | neg |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    sets = [[p] for p in a.json] if a.per_file else [a.json]
    for paths in sets:
        if a.per_file:
            print(f"\n{paths[0]}")
        print(head)
        for (v, spec), ts in sorted(rows(paths).items()):
            print(f"| {v} | {spec} " + line(ts))


if __name__ == "__main__":
    main()
