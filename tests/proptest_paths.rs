//! Short property-based runs of the paths the fuzzers cover (issue 6), so ordinary CI sees them:
//! random frame descriptors through the C ABI (exact status for each kind of bad geometry,
//! outputs untouched on error, finite output on success), mutated ONNX bytes through the model
//! loader. The panorama decoder's
//! property test lives with the decoder, in `lab/tests/panorama_decoder.rs`.
use envlight::ffi::*;
use envlight::frame::{Frame, PixelFormat};
use envlight::model::{Model, ModelOptions};
use proptest::prelude::*;
use std::ptr;
use std::sync::OnceLock;

struct Handle(*mut envlight_estimator);
unsafe impl Send for Handle {}
unsafe impl Sync for Handle {}

fn classical_handle() -> *mut envlight_estimator {
    static H: OnceLock<Handle> = OnceLock::new();
    H.get_or_init(|| unsafe {
        let mut cfg = envlight_config::sized();
        assert_eq!(envlight_config_default(&mut cfg), 0);
        cfg.method = 1; // classical: this test is about frame geometry, not the model
        let mut h = ptr::null_mut();
        assert!(envlight_estimator_new(&cfg, &mut h) >= 0);
        Handle(h)
    })
    .0
}

fn format_of(f: u32) -> Option<PixelFormat> {
    match f {
        0 => Some(PixelFormat::Rgba8),
        1 => Some(PixelFormat::Bgra8),
        2 => Some(PixelFormat::Rgb8),
        _ => None,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn frame_descriptors_through_the_c_abi(
        width in prop_oneof![0u32..40, 8180u32..8200, Just(u32::MAX)],
        height in prop_oneof![0u32..40, 8180u32..8200],
        pad in 0usize..70,
        stride_mode in 0u8..4,
        format in 0u32..4,
        origin in 0u32..3,
        encoding in 0u32..3,
        len_delta in -8i64..8,
    ) {
        let bpp = format_of(format).map(|f| f.bytes_per_pixel()).unwrap_or(4);
        let stride = match stride_mode {
            0 => 0usize,                                        // tight
            1 => width as usize * bpp + pad,                    // padded
            2 => (width as usize * bpp).saturating_sub(1 + pad), // too small
            _ => usize::MAX / 2 + pad,                          // overflowing
        };
        let eff_stride = if stride == 0 { width as usize * bpp } else { stride };
        let need = eff_stride.checked_mul(height.saturating_sub(1) as usize)
            .and_then(|v| v.checked_add(width as usize * bpp));
        // Only allocate for plausible sizes; otherwise pass a small buffer and a claimed length.
        let alloc = need.filter(|n| *n <= 1 << 22).map(|n| (n as i64 + len_delta).max(0) as usize).unwrap_or(64);
        let buf = vec![77u8; alloc.max(1)];
        let frame = envlight_frame {
            data: buf.as_ptr(), data_len: alloc, width, height, stride_bytes: stride, format, origin, encoding,
            ..envlight_frame::sized()
        };
        let sentinel = envlight_result::sized();
        let mut out = sentinel;
        out.used_fallback = 0xDEAD;
        let st = unsafe { envlight_estimate(classical_handle(), &frame, ptr::null(), f64::NAN, &mut out) };
        // The expected status, from the documented rules, in the documented order.
        let expect = if format > 2 || origin > 1 || encoding > 1 {
            -2
        } else {
            match Frame::required_len(width, height, eff_stride, format_of(format).unwrap()) {
                Err(e) => e.code(),
                Ok(n) if n > alloc => -6,
                Ok(_) => 0,
            }
        };
        prop_assert_eq!(st, expect, "w {} h {} stride {} fmt {} len {}", width, height, stride, format, alloc);
        if st < 0 {
            prop_assert_eq!(out.used_fallback, 0xDEAD, "output touched on error");
        } else {
            prop_assert!(out.sh_camera.iter().chain(&out.sh_world).all(|v| v.is_finite()));
        }
    }

    #[test]
    fn mutated_models_never_panic(flips in prop::collection::vec((0usize..4096, any::<u8>()), 1..8), cut in 0usize..4096) {
        let mut bytes = include_bytes!("fixtures/mean_color.onnx").to_vec();
        for (pos, v) in flips {
            let n = bytes.len();
            bytes[pos % n] ^= v;
        }
        bytes.truncate(bytes.len().saturating_sub(cut % 64));
        match Model::from_bytes(&bytes, &ModelOptions::default()) {
            Ok(m) => {
                let (w, h) = m.input_size();
                if let Ok(sh) = m.run(&vec![0.5; (w * h * 3) as usize]) {
                    prop_assert!(sh.is_finite());
                }
            }
            Err(e) => prop_assert!(e.code() < 0 && !e.message.is_empty()),
        }
    }
}
