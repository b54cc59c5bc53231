//! Shared helpers for the integration tests that need ONNX Runtime.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mean_color.onnx")
}

/// True when the ORT-dependent tests should run. When ONNX Runtime cannot be loaded this
/// panics with instructions, unless `ENVLIGHT_SKIP_ORT=1` (then the caller skips, saying so).
pub fn ort_available() -> bool {
    match envlight::runtime::runtime(None, false) {
        Ok(rt) => {
            eprintln!("using ONNX Runtime {} from {}", rt.version(), rt.path().display());
            true
        }
        Err(e) => {
            if std::env::var("ENVLIGHT_SKIP_ORT").as_deref() == Ok("1") {
                eprintln!("SKIPPED (ENVLIGHT_SKIP_ORT=1): ONNX Runtime unavailable: {e}");
                false
            } else {
                panic!(
                    "ONNX Runtime is required for this test but could not be loaded: {e}\n\
                     Run scripts/fetch_onnxruntime.sh (it puts libonnxruntime.so next to target/debug), \
                     or set ENVLIGHT_ORT_PATH, or set ENVLIGHT_SKIP_ORT=1 to skip."
                )
            }
        }
    }
}

/// A camera-like RGBA8 test frame: a horizontal gradient with noise and a saturated disc (a lamp,
/// radius √40 around (`lamp_x`, `lamp_y`)), so every path of the world probe runs (the probe's
/// allocation test and its criterion bench).
pub fn lamp_frame(w: usize, h: usize, seed: u32, lamp_x: i32, lamp_y: i32) -> Vec<u8> {
    let mut s = seed;
    (0..w * h * 4)
        .map(|i| {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let (x, y) = ((i / 4) % w, (i / 4) / w);
            if (x as i32 - lamp_x).pow(2) + (y as i32 - lamp_y).pow(2) < 40 {
                255
            } else {
                ((x * 160 / w) as u8).wrapping_add((s >> 28) as u8)
            }
        })
        .collect()
}

/// `lamp_frame`'s gradient with `n` saturated discs of radius 1–12 px at fixed pseudo-random
/// places (40 discs: 6,500 clipped pixels in 29 blobs — a busy frame for the hidden-light model's
/// cost).
pub fn busy_frame(w: usize, h: usize, n: u32) -> Vec<u8> {
    let mut buf = lamp_frame(w, h, 3, -100, -100);
    let mut s = 12345u32;
    let mut next = |m: u32| {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) % m
    };
    for _ in 0..n {
        let (cx, cy, r) = (next(w as u32) as i32, next(h as u32) as i32, 1 + next(12) as i32);
        for y in (cy - r).max(0)..(cy + r + 1).min(h as i32) {
            for x in (cx - r).max(0)..(cx + r + 1).min(w as i32) {
                if (x - cx).pow(2) + (y - cy).pow(2) <= r * r {
                    let o = (y as usize * w + x as usize) * 4;
                    buf[o..o + 3].copy_from_slice(&[255, 250, 240]);
                }
            }
        }
    }
    buf
}
