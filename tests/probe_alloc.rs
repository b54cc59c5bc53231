//! The world-space probe allocates nothing per frame once warmed up: a counting global
//! allocator watches `WorldProbe::update`, the saturation scan and the hidden-light model over
//! a head turn, and the reflection outputs read after each frame (the radiance field and the
//! engine cube map).
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use envlight::frame::{CellSaturation, Frame};
use envlight::probe::cubemap::{CubemapFormat, CubemapSpec, CubemapWriter};
use envlight::probe::radiance::Interpolation;
use envlight::probe::{Observation, ProbeConfig, WorkingImage, WorldProbe};
use envlight::sh::ShCoefficients;
use glam::Quat;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The tests count the same allocator: one at a time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A frame of the still camera at `q`, at a known exposure, with the CNN's `prior` or without.
fn still<'a>(
    input: &'a [f32],
    cells: &'a [CellSaturation],
    q: Quat,
    t: Option<f64>,
    prior: Option<ShCoefficients>,
) -> Observation<'a> {
    Observation {
        image: WorkingImage { width: 64, height: 48, srgb_planar: input },
        saturation: cells,
        orientation: q,
        timestamp_s: t,
        exposure: Some(1.0),
        prior,
        clip_radiance: None,
        hidden: None,
    }
}

#[test]
fn probe_updates_do_not_allocate_after_warm_up() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (w, h) = (256usize, 192usize);
    let frames: Vec<Vec<u8>> = (0..4).map(|k| common::lamp_frame(w, h, 17 + k, 40, 30)).collect();
    let mut probe = WorldProbe::new(ProbeConfig::default()).unwrap();
    let mut input = vec![0.0f32; 3 * 64 * 48];
    let mut cells = vec![CellSaturation::default(); 64 * 48];
    let mut prior = ShCoefficients::zero();
    prior.rgb[1][0] = 1.0;
    // The hidden-light model (blob scan, features, trees) runs on every frame too.
    let mut hidden = envlight::probe::hidden::HiddenLight::new().unwrap();
    let mut step = |i: usize, input: &mut Vec<f32>, cells: &mut Vec<CellSaturation>| {
        let frame = Frame::rgba_tight(&frames[i % frames.len()], w as u32, h as u32).unwrap();
        frame.write_model_input(64, 48, input);
        frame.scan_saturation(64, 48, cells);
        let hidden_cells = hidden.estimate(&frame, 75.0, 64, 48);
        let obs = Observation {
            image: WorkingImage { width: 64, height: 48, srgb_planar: input },
            saturation: cells,
            orientation: Quat::from_rotation_y(0.13 * i as f32)
                * Quat::from_rotation_x(0.05 * (i % 5) as f32),
            timestamp_s: Some(i as f64 / 30.0),
            exposure: None,
            prior: Some(prior),
            clip_radiance: None,
            hidden: Some(hidden_cells),
        };
        probe.update(&obs).unwrap()
    };
    // Warm up: tables, the resizer's scratch, the rays of this working size.
    for i in 0..3 {
        step(i, &mut input, &mut cells);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut fused = 0;
    for i in 3..60 {
        fused = step(i, &mut input, &mut cells).frames_fused;
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert!(fused > 10);
    // write_model_input allocates inside fast_image_resize (its resize target and the box
    // filter's coefficient tables, about 120 allocations at 256x192 -> 64x48): a frame-module
    // cost the estimator pays with or without the probe. The probe and the scan must add nothing
    // to it.
    let per_frame = (after - before) as f64 / 57.0;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let frame = Frame::rgba_tight(&frames[0], w as u32, h as u32).unwrap();
    frame.write_model_input(64, 48, &mut input);
    let resize_only = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert!(
        per_frame <= resize_only as f64 + 0.5,
        "{per_frame} allocations per frame, of which the resize alone makes {resize_only}"
    );
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for i in 60..100 {
        frame.scan_saturation(64, 48, &mut cells);
        let obs = Observation {
            image: WorkingImage { width: 64, height: 48, srgb_planar: &input },
            saturation: &cells,
            orientation: Quat::from_rotation_y(0.11 * i as f32),
            timestamp_s: Some(i as f64 / 30.0),
            exposure: Some(1.0),
            prior: Some(prior),
            clip_radiance: Some([4.0; 3]),
            hidden: None,
        };
        probe.update(&obs).unwrap();
    }
    assert_eq!(
        ALLOCATIONS.load(Ordering::Relaxed) - before,
        0,
        "probe + scan allocated (resize alone: {resize_only})"
    );
    // Tracked frames (`probe::track`: counts-only scan, no hidden light) allocate nothing either.
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut tracked = 0;
    for i in 100..130 {
        let (q, t) = (Quat::from_rotation_y(0.11 * 99.0), Some(i as f64 / 30.0));
        // The CNN as the schedule asks for it (the restart the new frame causes empties the prior).
        let cnn = probe.cnn_reason(q, t).map(|_| prior);
        let track = probe.tracks(q, t);
        if track {
            frame.scan_clipped(64, 48, &mut cells);
        } else {
            frame.scan_saturation(64, 48, &mut cells);
        }
        if track && probe.track(&still(&input, &cells, q, t, cnn)).unwrap().is_some() {
            tracked += 1;
        } else {
            frame.scan_saturation(64, 48, &mut cells);
            probe.update(&still(&input, &cells, q, t, cnn)).unwrap();
        }
    }
    assert!(tracked >= 10, "{tracked} of 30 still frames tracked");
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed) - before, 0, "tracking allocated");
}

#[test]
fn reflections_do_not_allocate_after_warm_up() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (w, h) = (256usize, 192usize);
    let frame_px = common::lamp_frame(w, h, 5, 120, 50);
    let frame = Frame::rgba_tight(&frame_px, w as u32, h as u32).unwrap();
    let mut probe = WorldProbe::new(ProbeConfig::default()).unwrap();
    let mut input = vec![0.0f32; 3 * 64 * 48];
    let mut cells = vec![CellSaturation::default(); 64 * 48];
    frame.write_model_input(64, 48, &mut input);
    frame.scan_saturation(64, 48, &mut cells);
    let mut prior = ShCoefficients::zero();
    prior.rgb[0][0] = 1.0;
    let spec = CubemapSpec::new(32, 0, CubemapFormat::Rgba16F).unwrap();
    let mut writer = CubemapWriter::default();
    let mut cube = vec![0u8; spec.byte_len()];
    let dirs: Vec<glam::Vec3> = envlight::sh::fibonacci_sphere(1000);
    let mut out = vec![[0.0f32; 3]; dirs.len()];
    let mut frame_step = |i: usize| {
        let obs = Observation {
            image: WorkingImage { width: 64, height: 48, srgb_planar: &input },
            saturation: &cells,
            orientation: Quat::from_rotation_y(0.2 * i as f32),
            timestamp_s: Some(i as f64 / 30.0),
            exposure: None,
            prior: Some(prior),
            clip_radiance: None,
            hidden: None,
        };
        probe.update(&obs).unwrap();
        let field = probe.radiance_field().unwrap();
        for (o, d) in out.iter_mut().zip(&dirs) {
            *o = field.sample(*d, Interpolation::Bilinear);
        }
        writer.write(field, spec, &mut cube);
    };
    for i in 0..3 {
        frame_step(i);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for i in 3..40 {
        frame_step(i);
    }
    assert_eq!(
        ALLOCATIONS.load(Ordering::Relaxed) - before,
        0,
        "the field, the query or the cube map allocated"
    );
    assert!(out.iter().flatten().all(|v| v.is_finite() && *v >= 0.0));
}
