//! The documented minimum thread stack (`ENVLIGHT_MIN_THREAD_STACK_BYTES` in include/envlight.h)
//! is enough for the whole CNN path through the C ABI: the process's first use of ONNX Runtime
//! (loading it, creating its environment), creating an estimator with the embedded model, an
//! estimate, `envlight_estimate_sh` and freeing, all on one thread created with exactly that
//! stack. Its own test binary, so that nothing initialises ONNX Runtime on another thread first.
//! (The C harness repeats the estimate on a pthread of that size; tests/c/stack_probe.c measures
//! the real minimum.)
mod common;

use envlight::ffi::*;

#[test]
fn a_cnn_estimate_runs_on_a_thread_with_exactly_the_documented_minimum_stack() {
    let worker = std::thread::Builder::new()
        .stack_size(ENVLIGHT_MIN_THREAD_STACK_BYTES as usize)
        .spawn(|| {
            if !common::ort_available() {
                return;
            }
            let mut cfg = envlight_config::sized();
            // SAFETY: every pointer is to a live local of the type the C API documents; the frame
            // describes exactly `px`.
            unsafe {
                assert_eq!(envlight_config_default(&mut cfg), 0);
                cfg.method = 0; // CNN, embedded model
                cfg.fallback_to_classical = 0;
                let mut h = std::ptr::null_mut();
                assert_eq!(envlight_estimator_new(&cfg, &mut h), 0, "CNN estimator on the small stack");
                let px: Vec<u8> = (0..320 * 240 * 4).map(|i| (i * 7 % 251) as u8).collect();
                let frame = envlight_frame {
                    data: px.as_ptr(),
                    data_len: px.len(),
                    width: 320,
                    height: 240,
                    ..envlight_frame::sized()
                };
                let mut r = envlight_result::sized();
                assert_eq!(envlight_estimate(h, &frame, std::ptr::null(), 0.0, &mut r), 0);
                assert_eq!(r.used_fallback, 0);
                assert!(r.sh_camera.iter().all(|v| v.is_finite()));
                // With an orientation the frame also goes through the world probe.
                let q = [0.0f32, 0.0, 0.0, 1.0];
                assert_eq!(envlight_estimate(h, &frame, q.as_ptr(), 0.0, &mut r), 0);
                assert_eq!(r.frames_fused, 1);
                let mut sh = [0f32; 27];
                assert_eq!(envlight_estimate_sh(px.as_ptr(), 320, 240, sh.as_mut_ptr()), 0);
                assert_eq!(envlight_estimator_free(h), 0);
            }
        })
        .unwrap();
    worker.join().expect("the CNN path on a thread with ENVLIGHT_MIN_THREAD_STACK_BYTES of stack");
}
