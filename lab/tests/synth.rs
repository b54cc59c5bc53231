//! `envlight synth` end to end: determinism per seed, the on-disk layout, and that
//! `envlight dataset` takes the output unchanged. The physics checks (closed-room
//! interreflection series, lone sun vs the closed-form disc SH, daylight levels) are unit tests
//! in `src/synth/`.
use std::path::PathBuf;

use envlight_lab::dataset::{self, DatasetOptions, ViewConfig};
use envlight_lab::panorama::Panorama;
use envlight_lab::synth::{self, SynthOptions};

fn opts(out: PathBuf, seed: u64, count: usize) -> SynthOptions {
    SynthOptions {
        out,
        count,
        width: 128,
        seed,
        indoor_fraction: 0.6,
        pool_dir: None,
        pool_files: vec![],
        supersample: 1,
        bounces: 8,
        first_index: 0,
        progress: false,
        thumbnails: false,
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("envlight_synth_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn scenes_are_reproducible_per_seed_and_differ_across_seeds() {
    let o = opts(tmp("unused"), 7, 1);
    for i in 0..6 {
        let a = synth::render_scene(&o, i).unwrap();
        let b = synth::render_scene(&o, i).unwrap();
        assert_eq!(a.name, b.name);
        assert_eq!(a.indoor, b.indoor);
        assert!(a.panorama.data == b.panorama.data, "scene {i} is not deterministic");
        assert!(a.panorama.data.iter().all(|v| v.is_finite() && *v >= 0.0));
        assert!(a.panorama.mean_luminance() > 0.0, "scene {i} is black");
    }
    let other = opts(tmp("unused2"), 8, 1);
    let a = synth::render_scene(&o, 0).unwrap();
    let b = synth::render_scene(&other, 0).unwrap();
    assert!(a.panorama.data != b.panorama.data);
}

#[test]
fn output_is_byte_identical_across_runs_and_thread_counts() {
    let (d1, d2) = (tmp("run1"), tmp("run2"));
    synth::generate(&opts(d1.clone(), 11, 4)).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    pool.install(|| synth::generate(&opts(d2.clone(), 11, 4))).unwrap();
    for i in 0..4 {
        let name = format!("synth_11_{i:05}.hdr");
        let a = std::fs::read(d1.join(&name)).unwrap();
        let b = std::fs::read(d2.join(&name)).unwrap();
        assert!(a == b, "{name} differs between runs");
        // Sidecars differ only in the timing field.
        let ja: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d1.join(name.replace(".hdr", ".json"))).unwrap()).unwrap();
        let mut jb: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d2.join(name.replace(".hdr", ".json"))).unwrap()).unwrap();
        jb["seconds"] = ja["seconds"].clone();
        assert_eq!(ja, jb);
        let p = Panorama::load(&d1.join(&name)).unwrap();
        assert_eq!((p.width, p.height), (128, 64));
    }
    let _ = std::fs::remove_dir_all(&d2);
    let _ = std::fs::remove_dir_all(&d1);
}

#[test]
fn dataset_takes_synthetic_panoramas_unchanged() {
    let d = tmp("ds_src");
    synth::generate(&opts(d.clone(), 5, 4)).unwrap();
    let man: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("manifest.json")).unwrap()).unwrap();
    let files = man["files"].as_array().unwrap();
    assert_eq!(files.len(), 4);
    for f in files {
        assert!(f["indoor"].is_boolean());
        let side: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join(f["sidecar"].as_str().unwrap())).unwrap()).unwrap();
        let kind = side["scene"]["kind"].as_str().unwrap();
        assert_eq!(kind == "indoor", f["indoor"].as_bool().unwrap());
        if kind == "indoor" {
            for e in side["scene"]["emitters"].as_array().unwrap() {
                assert!(e["flux_lm"].as_f64().unwrap() > 0.0);
                assert!((2200.0..=7500.0).contains(&e["kelvin"].as_f64().unwrap()));
            }
        }
    }
    let out = tmp("ds_out");
    let summary = dataset::generate(&DatasetOptions {
        panoramas: d.clone(),
        out: out.clone(),
        views_per_panorama: 2,
        seed: 1,
        splits: vec!["train".into()],
        fractions: (1.0, 0.0),
        view: ViewConfig::default(),
        limit: 0,
        progress: false,
    })
    .unwrap();
    assert_eq!(summary.views, 8);
    let sh = std::fs::read(out.join("train_sh.npy")).unwrap();
    assert!(sh.len() > 8 * 27 * 4);
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&d);
}
