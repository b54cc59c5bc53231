"""The experiments' shared reporting helper on a hand-made `envlight eval --json` report."""
import math

import numpy as np
import pytest

from training.experiments import reporting as R


def _stats(median, mean, si, chroma):
    return {"nrmse": {"median": median, "mean": mean}, "si_nrmse": {"median": si}, "chroma_deg": {"median": chroma}, "neg": 0.0}


def _report(cnn_offsets):
    views = []
    for i, off in enumerate(cnn_offsets):
        views.append({"params": {"panorama": f"p{i // 2}"},
                      "metrics": {"cnn": {"nrmse": 0.5 + off}, "gray_world": {"nrmse": 0.7}}})
    return {"methods": [{"method": "cnn", **_stats(0.5, 0.6, 0.35, 4.0)},
                        {"method": "gray_world", **_stats(0.8, 0.75, 0.5, 5.0)},
                        {"method": "classical", **_stats(0.75, 0.8, 0.45, 5.5)}],
            "views": views}


def test_judged_ratios_use_the_better_baseline_per_metric():
    r = _report([0.0] * 4)
    med, mean, si = R.judged_ratios(r)
    assert med == pytest.approx(0.5 / 0.75) and mean == pytest.approx(0.6 / 0.75) and si == pytest.approx(0.35 / 0.45)
    assert R.summary(r)["chroma_deg_median"] == 4.0


def test_paired_per_panorama_and_seed_statistics():
    ref, cand = _report([0.0, 0.0, 0.0, 0.0, 0.0, 0.0]), _report([-0.1, -0.1, -0.2, 0.0, 0.1, 0.1])
    d, t, better, n = R.paired(ref, cand)
    # per panorama: -0.1, -0.1, +0.1
    assert n == 3 and better == 2 and d == pytest.approx(-0.1 / 3)
    assert t == pytest.approx(d / (np.std([-0.1, -0.1, 0.1], ddof=1) / math.sqrt(3)))
    mu, sd, rng = R.mean_std_range([1.0, 2.0, 3.0])
    assert (mu, sd, rng) == (2.0, 1.0, 2.0)
    assert R.mean_sd_cell([1.0, 2.0, 3.0], "{:.1f}") == "2.0 ± 1.0" and R.mean_sd_cell([0.5]) == "0.500"
    assert R.markdown_table(["a", "b"], [[1, 2]]).splitlines() == ["| a | b |", "|---|---|", "| 1 | 2 |"]
