//! The shipped model scores what `model/MODEL_CARD.md` says it scores: the card's command
//! (`envlight eval --split val --split-fractions 0.85,0.15 --seed 1 --views 16`, the embedded
//! model through the library, deringing on) on the 18 validation panoramas of `../shared/hdri`,
//! against the card's **SHIPPED** row. A rewrite of the graph (issue #27: outputs within 1e-6)
//! or of the preprocessing must leave these four numbers where they are. Skips, saying so, when
//! the shared panoramas are absent.
use std::path::{Path, PathBuf};

use envlight_lab::dataset::ViewConfig;
use envlight_lab::eval::{self, EvalOptions, Subject};

mod common;

/// nrmse median, nrmse mean, si_nrmse median and chroma° median of the card's SHIPPED row.
fn card_row() -> [f64; 4] {
    let card = Path::new(env!("CARGO_MANIFEST_DIR")).join("../model/MODEL_CARD.md");
    let text = std::fs::read_to_string(&card).expect("model/MODEL_CARD.md");
    let row = text.lines().find(|l| l.starts_with("| **SHIPPED**")).expect("the card's SHIPPED row");
    let cells: Vec<f64> =
        row.split('|').skip(2).take(4).map(|c| c.trim().parse().expect("a number")).collect();
    [cells[0], cells[1], cells[2], cells[3]]
}

/// A one-row `[1, 27]` float32 `.npy`: the mean-prior baseline is not what this test checks, and
/// rendering it from the 100 training panoramas would triple the test's time.
fn tiny_prior(dir: &Path) -> PathBuf {
    let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 27), }";
    let pad = 64 - (10 + header.len() + 1) % 64;
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&((header.len() + pad + 1) as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    bytes.extend(std::iter::repeat_n(b' ', pad));
    bytes.push(b'\n');
    bytes.extend((0..27).flat_map(|i| if i == 0 { 1.0f32 } else { 0.0 }.to_le_bytes()));
    let path = dir.join("prior.npy");
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn the_shipped_model_scores_what_the_model_card_says() {
    let Some(hdri) = common::shared_hdri("model_card::the_shipped_model_scores_what_the_model_card_says")
    else {
        return;
    };
    let tmp = std::env::temp_dir().join(format!("envlight_model_card_{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let opts = EvalOptions {
        panoramas: hdri,
        subject: Subject::Cnn { model: None, runtime: None, dering: true },
        views: 16,
        seed: 1,
        split: "val".into(),
        fractions: (0.85, 0.15),
        view: ViewConfig::default(),
        prior_sh: Some(tiny_prior(&tmp)),
        prior_panoramas: None,
        progress: false,
    };
    let report = eval::evaluate(&opts).expect("the evaluation (is ONNX Runtime fetched?)");
    std::fs::remove_dir_all(&tmp).ok();
    let cnn = report.methods.iter().find(|m| m.method == "cnn").unwrap();
    assert_eq!(report.views.len(), 288, "the card's 288 views");
    let got = [cnn.nrmse.median, cnn.nrmse.mean, cnn.si_nrmse.median, cnn.chroma_deg.median];
    let want = card_row();
    println!("REPORT model_card nrmse_median={:.4} nrmse_mean={:.4} si_median={:.4} chroma_median={:.2} (card {want:?})", got[0], got[1], got[2], got[3]);
    // The card rounds to 4 decimals (2 for degrees): its half step, plus as much again for a
    // value that sat on a rounding edge. The single-frame CNN moves nrmse by 0.01 for one level
    // of pixel noise at most (lab/tests/stability_model.rs), so this is a tight bound.
    for ((name, g), (w, tol)) in ["nrmse median", "nrmse mean", "si_nrmse median", "chroma° median"]
        .iter()
        .zip(got)
        .zip(want.iter().zip([1e-4, 1e-4, 1e-4, 1e-2]))
    {
        assert!((g - w).abs() <= tol, "{name}: {g:.5} against the card's {w}");
    }
}
