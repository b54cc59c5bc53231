"""Summarise `envlight eval --json` reports (Rust evaluator, through the real C/Rust inference
path incl. deringing) as the judged ratios against gray-world and classical.

    python -m training.experiments.rust_eval_table runs/eval_*.json [--out runs/rust_eval.md]
"""
import argparse
import os

from training.experiments.reporting import BASELINES, load_report, write_markdown


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("reports", nargs="+")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    rows, base = [], None
    for path in a.reports:
        d = load_report(path)
        for m in d["methods"]:
            name = m["method"] if m["method"] != "cnn" else f"cnn ({os.path.basename(path)})"
            if m["method"] in ("gray_world", "classical", "mean_prior", "oracle_l2") and any(r[0] == m["method"] for r in rows):
                continue
            rows.append((name, m))
        n_views = len(d["views"])
    base = [dict(rows)[b] for b in BASELINES]
    lines = [f"{n_views} views per report. Ratios: value / min(gray-world, classical) (judged: med nrmse <= 0.6, mean nrmse <= 0.8, med si <= 0.7; chroma med <= 4 deg).", "",
             "| method | nrmse median | nrmse mean | si_nrmse median | chroma_deg median | neg | med nrmse ratio | mean nrmse ratio | med si ratio |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, m in rows:
        r1, r2, r3 = (m[k][a] / min(b[k][a] for b in base)
                      for k, a in (("nrmse", "median"), ("nrmse", "mean"), ("si_nrmse", "median")))
        lines.append(f"| {name} | {m['nrmse']['median']:.4f} | {m['nrmse']['mean']:.4f} | {m['si_nrmse']['median']:.4f} | "
                     f"{m['chroma_deg']['median']:.2f} | {m['neg']:.3f} | {r1:.2f} | {r2:.2f} | {r3:.2f} |")
    write_markdown(lines, a.out)


if __name__ == "__main__":
    main()
