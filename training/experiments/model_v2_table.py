"""Tables of training/experiments/model_v2.sh: the teacher ablation (ImageNet init vs scratch, same
schedule and batches), the distillation table (student with GT only / + teacher outputs / +
teacher features) and the candidates against the shipped model, from the Rust evaluator's
reports (runs/eval16_NAME.json) and each run's own records (metrics.json, summary.json).

    python3 -m training.experiments.model_v2_table --runs runs [--seeds 0,1,2] [--timings runs/bench_v2.json]

--timings (the --json of `envlight bench-models`) adds the per-call cost table: end to end at a
256x192 frame, the CNN alone (`Model::run`), the rest (conversion, resize, decoding, deringing),
and the simple model of running the CNN on every k-th frame only, once a world probe covers the
room: cost per frame = rest + CNN / k (the probe's own per-frame cost is the world-probe
engineer's and is added when the two are combined).
"""
import argparse
import json
import os

from training.experiments.reporting import (judged_ratios, load_report, markdown_table, mean_sd_cell, paired,
                                            summary)

TEACHERS = [("EfficientNet-Lite0 /16, ImageNet init", "v2_t_pre"), ("same network from scratch", "v2_t_scr")]
STUDENTS = [("student, ground truth only", "v2_s_gt"), ("+ teacher's irradiance (w_kd 1)", "v2_s_kd"),
            ("+ teacher's irradiance and pooled stride-16 features (w_feat 0.1)", "v2_s_kdf")]
KEYS = ("nrmse_median", "nrmse_mean", "si_nrmse_median", "chroma_deg_median")


def run_record(runs, name):
    """(summary.json, metrics.json) of a run, or (None, None)."""
    d = os.path.join(runs, name)
    if not os.path.exists(os.path.join(d, "summary.json")):
        return None, None
    return json.load(open(os.path.join(d, "summary.json"))), json.load(open(os.path.join(d, "metrics.json")))


def group_rows(runs, groups, seeds, ref_prefix=None):
    rows = []
    for label, prefix in groups:
        names = [f"{prefix}_s{s}" for s in seeds]
        reps = {n: load_report(os.path.join(runs, f"eval16_{n}.json")) for n in names}
        reps = {n: r for n, r in reps.items() if r is not None}
        if not reps:
            continue
        summ = [summary(r) for r in reps.values()]
        recs = [run_record(runs, n) for n in reps]
        minutes = [s["train_minutes"] for s, _ in recs if s]
        clip = [m[s["best_epoch"]].get("val_clip_log_err_median") for s, m in recs if s]
        clip = [c for c in clip if c is not None]
        pair = ""
        if ref_prefix and prefix != ref_prefix:
            ds = []
            for n, r in reps.items():
                ref = load_report(os.path.join(runs, f"eval16_{ref_prefix}_s{n.rsplit('_s', 1)[1]}.json"))
                if ref is not None:
                    ds.append(paired(ref, r))
            if ds:
                pair = "; ".join(f"{d:+.3f} (t {t:+.1f}, {b}/{k})" for d, t, b, k in ds)
        rows.append([label, len(reps)] + [mean_sd_cell([s[k] for s in summ], "{:.3f}" if "nrmse" in k else "{:.2f}")
                                          for k in KEYS]
                    + [", ".join(f"{s['nrmse_mean']:.3f}" for s in summ),
                       mean_sd_cell(clip, "{:.3f}") if clip else "", f"{sum(minutes) / len(minutes):.1f}" if minutes else "",
                       pair])
    return rows


def convergence(runs, seeds):
    """Per seed: the first training step at which the pretrained teacher's validation mean nrmse
    reaches the scratch teacher's best (the "how much sooner" of the issue's study)."""
    out = []
    for s in seeds:
        sp, mp = run_record(runs, f"v2_t_pre_s{s}")
        ss, ms = run_record(runs, f"v2_t_scr_s{s}")
        if not (sp and ss):
            continue
        target = ss["best_val_nrmse_mean"]
        reach = next((h["step"] for h in mp if h["val_nrmse_mean"] <= target), None)
        best_step = next(h["step"] for h in ms if h["epoch"] == ss["best_epoch"])
        out.append(f"seed {s}: scratch best {target:.4f} at step {best_step}; pretrained reaches it at step "
                   f"{reach if reach is not None else 'never'} (pretrained best {sp['best_val_nrmse_mean']:.4f})")
    return out


def cost_table(timings, ks=(1, 2, 4, 8, 16)):
    rows = []
    for t in timings:
        e2e = t["at_256x192"]["median_ms"]
        run = t.get("model_run_only")
        if run is None:
            rows.append([t["name"], f"{e2e:.3f}", "–", f"{e2e:.3f}"] + [f"{e2e:.3f}"] * len(ks))
            continue
        cnn = run["median_ms"]
        rest = max(e2e - cnn, 0.0)
        rows.append([t["name"], f"{e2e:.3f}", f"{cnn:.3f}", f"{rest:.3f}"] + [f"{rest + cnn / k:.3f}" for k in ks])
    return markdown_table(["model", "end to end ms", "CNN alone", "rest"] + [f"CNN every {k}" for k in ks], rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--candidates", nargs="*", default=[], help="NAME=LABEL of eval16_NAME.json to list with ratios")
    ap.add_argument("--timings", default=None, help="bench-models --json output")
    a = ap.parse_args(argv)
    seeds = a.seeds.split(",")
    head = ["network", "seeds", "nrmse median", "nrmse mean", "si_nrmse median", "chroma° median", "per-seed mean nrmse",
            "clip |dlog| median (val)", "train min", "paired vs first row, per panorama: Δ mean nrmse (t, better/18)"]
    print("Teachers (Rust evaluator, 288 views of the 18 validation panoramas; mean ± sd over seeds):\n")
    print(markdown_table(head, group_rows(a.runs, TEACHERS, seeds, "v2_t_pre")))
    for line in convergence(a.runs, seeds):
        print("* " + line)
    print("\nStudents (compact s16, 64x48):\n")
    print(markdown_table(head, group_rows(a.runs, STUDENTS, seeds, "v2_s_gt")))
    if a.candidates:
        rows = []
        for spec in a.candidates:
            name, label = spec.split("=", 1)
            r = load_report(os.path.join(a.runs, f"eval16_{name}.json"))
            if r is None:
                continue
            s = summary(r)
            rows.append([label] + [f"{s[k]:.3f}" if "nrmse" in k else f"{s[k]:.2f}" for k in KEYS]
                        + [f"{s['neg']:.3f}"] + [f"{x:.2f}" for x in judged_ratios(r)])
        print("\nCandidates (ratios to the better of gray-world and classical):\n")
        print(markdown_table(["model", "nrmse median", "nrmse mean", "si_nrmse median", "chroma° median", "neg",
                              "med ratio", "mean ratio", "si ratio"], rows))
    if a.timings:
        print("\nPer-call cost at a 256x192 frame (medians, one ORT thread) and the CNN run on every k-th frame:\n")
        print(cost_table(json.load(open(a.timings))))


if __name__ == "__main__":
    main()
