"""The hidden-light model (issue #23): gradient-boosted trees on the clipped blobs' local
features, trained on `envlight clip-features` rows of the 100 training panoramas, exported to
the library's tree format (src/probe/forest.rs), and scored per blob and per frame.

    target/release/envlight clip-features --panoramas ../shared/hdri --out data/clip --views 120
    python3 -m training.clip_trees --data data/clip --out runs/clip_trees --export model/clip_trees.bin

Heads (every one a LightGBM model over the same features, fixed seeds, deterministic):
* `ln_lum`  - ln of the blob's mean true luminance in frame units (1 = full white), L2;
* `ln_rg`, `ln_bg` - ln R/G and ln B/G of the blob's mean true colour, L2;
* `far`     - log-odds that the blob is more than e^4 = 55x the clip level (the bright tail:
  the sun, sunlit windows, bare bulbs), binary log-loss;
* `ln_sd`   - ln of the expected |residual| of `ln_lum` (fit to the out-of-fold residuals of
  5 folds grouped by panorama), L2 on ln|r|.

The validation split (18 panoramas) is scored only, never fitted. The report (`OUT/report.json`,
printed as tables) gives the per-blob ln residual against a constant and the area rule, per
source size, and the per-frame energy recovered.
"""

import argparse
import json
import struct
import time
from pathlib import Path

import lightgbm as lgb
import numpy as np

LUM = np.array([0.2126, 0.7152, 0.0722])
FLOOR = 1e-4
FAR_LN = 4.0
SEED = 0
TINY = 4
FOLDS = 2

PARAMS = {
    "ln_lum": dict(objective="regression", num_leaves=31, learning_rate=0.05, n_estimators=160,
                   min_child_samples=40, subsample=0.8, subsample_freq=1, colsample_bytree=0.8),
    "ln_rg": dict(objective="regression", num_leaves=15, learning_rate=0.08, n_estimators=60,
                  min_child_samples=40, subsample=0.8, subsample_freq=1, colsample_bytree=0.8),
    "ln_bg": dict(objective="regression", num_leaves=15, learning_rate=0.08, n_estimators=60,
                  min_child_samples=40, subsample=0.8, subsample_freq=1, colsample_bytree=0.8),
    "far": dict(objective="binary", num_leaves=15, learning_rate=0.05, n_estimators=100,
                min_child_samples=40, subsample=0.8, subsample_freq=1, colsample_bytree=0.8),
    "ln_sd": dict(objective="regression", num_leaves=15, learning_rate=0.05, n_estimators=60,
                  min_child_samples=80, subsample=0.8, subsample_freq=1, colsample_bytree=0.8),
}
COMMON = dict(seed=SEED, deterministic=True, force_row_wise=True, num_threads=2, verbose=-1)


def load(data: Path, split: str):
    f = np.load(data / f"{split}_features.npy")
    t = np.load(data / f"{split}_targets.npy")
    g = np.load(data / f"{split}_groups.npy")
    return f, t, g


def targets(t):
    true = np.maximum(t[:, :3], FLOOR)
    y = np.log(np.maximum(true @ LUM, FLOOR))
    return {
        "ln_lum": y,
        "ln_rg": np.log(true[:, 0] / true[:, 1]),
        "ln_bg": np.log(true[:, 2] / true[:, 1]),
        "far": (y > FAR_LN).astype(np.float64),
    }


def fit(head, x, y, w=None):
    """One head, LightGBM's native API (no scikit-learn needed), deterministic."""
    p = dict(PARAMS[head])
    rounds = p.pop("n_estimators")
    p.update(COMMON)
    return lgb.train(p, lgb.Dataset(x, y, weight=w), num_boost_round=rounds)


def raw(model, x):
    """The raw score (what the exported trees sum to): log-odds for the binary head."""
    return model.predict(x, raw_score=True)


def grouped_folds(groups, k):
    panos = np.unique(groups[:, 0])
    rng = np.random.default_rng(SEED)
    rng.shuffle(panos)
    fold_of = {p: i % k for i, p in enumerate(panos)}
    return np.array([fold_of[p] for p in groups[:, 0]])


def area_rule_fit(f, y, names, w):
    """The area-rule family: ln Y linear in the log area (pixels and share of the frame),
    weighted like the trees."""
    cols = [names.index("ln_pixels"), names.index("ln_share")]
    a = np.c_[np.ones(len(f)), f[:, cols]]
    sw = np.sqrt(w)
    coef, *_ = np.linalg.lstsq(a * sw[:, None], y * sw, rcond=None)
    return lambda g: np.c_[np.ones(len(g)), g[:, cols]] @ coef


def frame_rule(f, names):
    """Today's probe rule: R = clamp(2 f^-0.5, 1, 1e5) of the frame's clipped share f."""
    share = np.exp(f[:, names.index("frame_ln_clipped")])
    return np.log(np.clip(2.0 * share ** -0.5, 1.0, 1e5))


def blob_table(y, preds, n, far):
    """Per blob: (sd, median |r|, mean r) of the ln residual, and the sd per pixel (weighted by
    the blob's pixels)."""
    rows = {}
    masks = {"all blobs": np.ones(len(y), bool), "blobs > 20 px": n > 20,
             "bright tail (> e^4)": far, "not the tail": ~far}
    for name, p in preds.items():
        r = p - y
        rows[name] = {m: (float(np.std(r[k])), float(np.median(np.abs(r[k]))), float(np.mean(r[k])),
                          float(np.sqrt(np.average((r[k] - np.average(r[k], weights=n[k])) ** 2, weights=n[k]))))
                      for m, k in masks.items() if k.any()}
    return rows


def frame_energy(groups, n, y, p):
    """Per view: predicted over true hidden energy (sum of area x luminance)."""
    key = groups[:, 0].astype(np.int64) * 100000 + groups[:, 1]
    order = np.argsort(key, kind="stable")
    key, n, y, p = key[order], n[order], y[order], p[order]
    starts = np.r_[0, np.flatnonzero(np.diff(key)) + 1]
    et = np.add.reduceat(n * np.exp(y), starts)
    ep = np.add.reduceat(n * np.exp(p), starts)
    tail = np.maximum.reduceat(y, starts) > FAR_LN
    return ep / et, tail, et


def summarise_energy(ratio, tail, et, name):
    out = {}
    for label, k in [("all frames", np.ones(len(ratio), bool)), ("frames with a tail blob", tail),
                     ("frames without", ~tail)]:
        q = np.percentile(ratio[k], [25, 50, 75])
        out[label] = {"median": float(q[1]), "iqr": [float(q[0]), float(q[2])],
                      "recovered": float(np.sum(ratio[k] * et[k]) / np.sum(et[k])), "frames": int(k.sum())}
    return out


def export(path: Path, names, models, checks_x):
    """Writes the library's tree format (src/probe/forest.rs module docs)."""
    def name(b, s):
        e = s.encode()
        b += struct.pack("<H", len(e)) + e

    b = bytearray(b"ENVLTREE" + struct.pack("<I", 1) + struct.pack("<I", len(names)))
    for n in names:
        name(b, n)
    b += struct.pack("<I", len(models))
    outputs = []
    for head, model in models.items():
        dump = model.dump_model()
        trees = dump["tree_info"]
        name(b, head)
        b += struct.pack("<f", 0.0)
        b += struct.pack("<I", len(trees))
        for t in trees:
            nodes = []

            def walk(node):
                i = len(nodes)
                nodes.append(None)
                if "leaf_value" in node:
                    nodes[i] = (0xFFFF, 0, 0, np.float32(node["leaf_value"]))
                    return i
                assert node["decision_type"] == "<=", node["decision_type"]
                thr = float(node["threshold"])
                t32 = np.float32(thr)
                if float(t32) > thr:  # round down: x (f32) <= thr  <=>  x <= t32
                    t32 = np.nextafter(t32, np.float32(-np.inf))
                left = walk(node["left_child"])
                right = walk(node["right_child"])
                nodes[i] = (node["split_feature"], left, right, t32)
                return i

            walk(t["tree_structure"])
            b += struct.pack("<I", len(nodes))
            for f, l, r, v in nodes:
                b += struct.pack("<HHHf", f, l, r, float(v))
        outputs.append(raw(model, checks_x))
    b += struct.pack("<I", len(checks_x))
    out = np.stack(outputs, 1).astype(np.float32)
    for x, y in zip(checks_x.astype(np.float32), out):
        b += struct.pack(f"<{len(x)}f", *x) + struct.pack(f"<{len(y)}f", *y)
    path.write_bytes(bytes(b))
    return out


def tree_predict(path: Path, x):
    """The exported file evaluated in numpy exactly as the Rust evaluator does (a check)."""
    b = path.read_bytes()
    at = 12
    nf, = struct.unpack_from("<I", b, at); at += 4
    for _ in range(nf):
        n, = struct.unpack_from("<H", b, at); at += 2 + n
    nh, = struct.unpack_from("<I", b, at); at += 4
    x = x.astype(np.float32)
    outs = []
    for _ in range(nh):
        n, = struct.unpack_from("<H", b, at); at += 2 + n
        base, nt = struct.unpack_from("<fI", b, at); at += 8
        s = np.full(len(x), base, np.float32)
        for _ in range(nt):
            nn, = struct.unpack_from("<I", b, at); at += 4
            nodes = [struct.unpack_from("<HHHf", b, at + 10 * i) for i in range(nn)]
            at += 10 * nn
            idx = np.zeros(len(x), np.int64)
            for _ in range(64):
                f = np.array([nodes[i][0] for i in idx])
                leaf = f == 0xFFFF
                if leaf.all():
                    break
                thr = np.array([nodes[i][3] for i in idx], np.float32)
                fx = x[np.arange(len(x)), np.where(leaf, 0, f)]
                go = np.where(fx <= thr, [nodes[i][1] for i in idx], [nodes[i][2] for i in idx])
                idx = np.where(leaf, idx, go)
            s += np.array([nodes[i][3] for i in idx], np.float32)
        outs.append(s)
    return np.stack(outs, 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", type=Path, required=True)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--export", type=Path)
    ap.add_argument("--no-cv", action="store_true", help="skip the grouped cross-validation")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    manifest = json.loads((a.data / "manifest.json").read_text())
    names = manifest["features"]
    start = time.time()
    ftr, ttr, gtr = load(a.data, "train")
    fva, tva, gva = load(a.data, "val")
    ytr, yva = targets(ttr), targets(tva)
    ntr, nva = ttr[:, 3], tva[:, 3]
    print(f"train {len(ftr)} blobs ({len(np.unique(gtr[:, 0]))} panoramas), val {len(fva)} blobs")

    report = {"features": names, "params": PARAMS, "train_blobs": len(ftr), "val_blobs": len(fva)}
    # Blobs of at most TINY pixels are 60% of the rows and 0.02% of the hidden energy: a
    # quarter of them (drawn with the seed) stand for all, at 4x the weight. Every row is
    # weighted by its pixels, so the fit is per pixel of clipped area, as the energy is.
    rng = np.random.default_rng(SEED)
    keep = (ntr > TINY) | (rng.random(len(ntr)) < 0.25)
    wtr = np.where(ntr > TINY, ntr, 4.0 * ntr)[keep]
    ftr, ttr, gtr, ntr = ftr[keep], ttr[keep], gtr[keep], ntr[keep]
    ytr = {k: v[keep] for k, v in ytr.items()}
    print(f"kept {len(ftr)} training rows")
    # Out-of-fold ln_lum on train (2 folds grouped by panorama): the residuals the sd head
    # learns from, and the cross-validated table.
    folds = grouped_folds(gtr, FOLDS)
    oof = np.zeros(len(ftr))
    for k in range(FOLDS):
        tr = folds != k
        oof[~tr] = fit("ln_lum", ftr[tr], ytr["ln_lum"][tr], wtr[tr]).predict(ftr[~tr])
        print(f"fold {k} done, {time.time() - start:.0f} s", flush=True)
    resid = np.abs(oof - ytr["ln_lum"])
    models = {}
    for h in ["ln_lum", "ln_rg", "ln_bg", "far"]:
        models[h] = fit(h, ftr, ytr[h], wtr)
        print(f"{h} done, {time.time() - start:.0f} s", flush=True)
    models["ln_sd"] = fit("ln_sd", ftr, np.log(np.maximum(resid, 1e-3)), wtr)
    report["train_seconds"] = time.time() - start

    const = np.full(len(fva), np.average(ytr["ln_lum"], weights=wtr))
    area = area_rule_fit(ftr, ytr["ln_lum"], names, wtr)
    p_val = models["ln_lum"].predict(fva)
    report["train_ln_lum_mean"] = float(ytr["ln_lum"].mean())
    report["train_ln_lum_mean_per_pixel"] = float(np.average(ytr["ln_lum"], weights=wtr))
    preds = {"constant": const, "area rule (fit)": area(fva), "probe's frame rule (2 f^-0.5)": frame_rule(fva, names),
             "trees": p_val}
    far_va = yva["far"] > 0.5
    report["val_blobs_table"] = blob_table(yva["ln_lum"], preds, nva, far_va)
    report["train_cv_blobs_table"] = blob_table(
        ytr["ln_lum"], {"constant": np.full(len(ftr), ytr["ln_lum"].mean()), f"trees ({FOLDS}-fold)": oof},
        ntr, ytr["far"] > 0.5)
    report["val_energy"] = {k: summarise_energy(*frame_energy(gva, nva, yva["ln_lum"], p), k)
                            for k, p in preds.items()}
    # Colour: angle between the predicted and true mean RGB, against assuming white and the rim.
    def angle(a_, b_):
        a_ = a_ / np.linalg.norm(a_, axis=1, keepdims=True)
        b_ = b_ / np.linalg.norm(b_, axis=1, keepdims=True)
        return np.degrees(np.arccos(np.clip((a_ * b_).sum(1), -1, 1)))
    true_rgb = np.maximum(tva[:, :3], FLOOR)
    rg, bg = models["ln_rg"].predict(fva), models["ln_bg"].predict(fva)
    pred_rgb = np.c_[np.exp(rg), np.ones(len(rg)), np.exp(bg)]
    rim = np.c_[np.exp(fva[:, names.index("rim_ln_rg")]), np.ones(len(fva)), np.exp(fva[:, names.index("rim_ln_bg")])]
    big = nva > 20
    report["val_colour_deg_median_blobs_gt20px"] = {
        "white": float(np.median(angle(np.ones_like(true_rgb[big]), true_rgb[big]))),
        "rim": float(np.median(angle(rim[big], true_rgb[big]))),
        "trees": float(np.median(angle(pred_rgb[big], true_rgb[big]))),
    }
    p_far = 1 / (1 + np.exp(-raw(models["far"], fva)))
    report["val_far"] = {"base_rate": float(far_va.mean()),
                         "mean_p_on_tail": float(p_far[far_va].mean()) if far_va.any() else None,
                         "mean_p_elsewhere": float(p_far[~far_va].mean())}
    sd = np.exp(models["ln_sd"].predict(fva))
    r_va = np.abs(p_val - yva["ln_lum"])
    q = np.quantile(sd, [0.25, 0.5, 0.75])
    report["val_sd_calibration"] = [
        {"sd_bin": f"{lo:.2f}-{hi:.2f}", "median_pred": float(np.median(sd[k])), "median_abs_resid": float(np.median(r_va[k]))}
        for lo, hi in zip([0, *q], [*q, np.inf]) for k in [(sd >= lo) & (sd < hi)] if k.any()]
    imp = models["ln_lum"].feature_importance("gain")
    report["ln_lum_gain_importance"] = sorted(zip(names, (imp / imp.sum()).round(4).tolist()), key=lambda t: -t[1])[:12]
    report["nodes"] = {h: int(sum(t["num_leaves"] * 2 - 1 for t in m.dump_model()["tree_info"]))
                       for h, m in models.items()}
    if a.export:
        rng = np.random.default_rng(SEED)
        checks = ftr[rng.choice(len(ftr), 64, replace=False)]
        want = export(a.export, names, models, checks)
        got = tree_predict(a.export, checks)
        report["export_max_abs_diff"] = float(np.abs(got - want).max())
        assert report["export_max_abs_diff"] < 1e-4, report["export_max_abs_diff"]
        report["export_bytes"] = a.export.stat().st_size
    (a.out / "report.json").write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: report[k] for k in ["val_blobs_table", "val_energy", "val_colour_deg_median_blobs_gt20px",
                                            "val_far", "val_sd_calibration", "nodes"]}, indent=1))
    print(f"{time.time() - start:.0f} s")


if __name__ == "__main__":
    main()
