//! The C ABI as a C host calls it: raw `envlight_config` and `envlight_frame` fields (every integer
//! and float bit pattern, enums out of range, lengths up to `u64::MAX`), orientations and
//! timestamps as raw bits, several handles, through `envlight_estimator_new`, `envlight_estimate`,
//! `envlight_estimate_sh`, `_reset`, `_uses_fallback` and `_free`.
//!
//! Pointers are the target's own: the frame's `data` is a buffer of exactly `data_len` bytes
//! (at a fuzzed misalignment), so any read past `data_len` is a heap overflow under ASan; a
//! `data_len` beyond `PTRDIFF_MAX` is passed with a small buffer, since the library must reject it
//! before forming a slice. Checked after every call: the status is a documented one, the last
//! error is set exactly on error, on error the output is byte-for-byte untouched, on success every
//! float is finite and `used_fallback` agrees with the status.
//!
//! Every struct's `struct_size` is fuzzed too (`SizeChoice`): below the minimum must be an error,
//! and only the fields within it may be written.
//!
//! Speed: estimators made per input never load a model (a CNN configuration names a missing model
//! file, so it fails or falls back at once; model loading is `model_loader`'s job). CNN inference
//! runs on handles made once per process — the analytic fixture and the shipped model — and is
//! reset before every input, so each input is a deterministic test.
use std::ffi::{c_char, CStr, CString};
use std::sync::OnceLock;

use arbitrary::{Arbitrary, Unstructured};
use envlight::ffi::*;
use envlight::Status;

const MAX_BUFFER: u64 = 192 << 10;

#[derive(Arbitrary, Debug, Clone, Copy)]
enum PathChoice {
    Null,
    Empty,
    Missing,
    Relative,
    /// The runtime that is loaded, by its absolute path (accepted) — for `runtime_path` only.
    LoadedRuntime,
    /// A directory: not a regular file.
    Directory,
}

#[derive(Arbitrary, Debug)]
struct RawConfig {
    method: u32,
    model: PathChoice,
    runtime: PathChoice,
    intra_op_threads: u32,
    hfov_bits: u32,
    smoothing_bits: u32,
    dering: u32,
    fallback: u32,
    hysteresis_enter_bits: u32,
    hysteresis_exit_bits: u32,
    runtime_search_system: u32,
    world_probe: u32,
    cnn_every_frame: u32,
}

#[derive(Arbitrary, Debug, Clone, Copy)]
enum HandleChoice {
    Created,
    Classical,
    ClassicalSmoothed,
    CnnFixture,
    CnnShipped,
    Null,
    Foreign([u64; 4]),
    EstimateSh,
}

#[derive(Arbitrary, Debug)]
struct RawFrame {
    data_null: bool,
    data_len: u64,
    misalign: u8,
    small: bool,
    width: u32,
    height: u32,
    stride: u64,
    format: u32,
    origin: u32,
    encoding: u32,
    exposure_bits: u32,
}

#[derive(Arbitrary, Debug)]
struct Call {
    orientation: Option<[u32; 4]>,
    orientation_misalign: u8,
    timestamp_bits: u64,
}

/// A caller-allocated struct's `struct_size`: the header's (what an up-to-date caller passes and
/// what inputs without these bytes get), an older caller's (the end of one of its fields), or any
/// value up to twice the size (0, below the minimum, past the end: a newer caller).
#[derive(Arbitrary, Debug, Clone, Copy)]
enum SizeChoice {
    Full,
    FieldEnd(u8),
    Raw(u16),
}

impl SizeChoice {
    fn of<T: envlight::ffi::sized::CallerSized>(self) -> u32 {
        let fields = T::LAYOUT.fields;
        match self {
            SizeChoice::Full => std::mem::size_of::<T>() as u32,
            SizeChoice::FieldEnd(i) => {
                let f = &fields[i as usize % fields.len()];
                (f.offset + f.size) as u32
            }
            SizeChoice::Raw(v) => u32::from(v) % (2 * std::mem::size_of::<T>() as u32 + 1),
        }
    }
}

#[derive(Arbitrary, Debug)]
struct Input {
    config: RawConfig,
    handle: HandleChoice,
    frame: RawFrame,
    calls: [Call; 3],
    ncalls: u8,
    /// `struct_size` of the config, the frame and the results.
    sizes: [SizeChoice; 3],
}

fn below_minimum<T: envlight::ffi::sized::CallerSized>(struct_size: u32) -> bool {
    (struct_size as usize) < T::LAYOUT.min_size
}

struct Shared {
    classical: usize,
    smoothed: usize,
    cnn_fixture: usize,
    cnn_shipped: usize,
    runtime_path: CString,
    scratch_dir: CString,
}

/// Handles made once: creating a CNN estimator loads a model (milliseconds to a third of a second).
fn shared() -> &'static Shared {
    static SHARED: OnceLock<Shared> = OnceLock::new();
    SHARED.get_or_init(|| {
        crate::use_repo_runtime();
        let root = crate::repo_root();
        let make = |method: u32, model: Option<&CStr>, smoothing: f32| -> usize {
            let mut c = envlight_config::sized();
            // SAFETY: envlight_config_default writes a whole envlight_config; the strings outlive the call.
            unsafe {
                assert_eq!(envlight_config_default(&mut c), 0);
                c.method = method;
                c.model_path = model.map_or(std::ptr::null(), CStr::as_ptr);
                c.fallback_to_classical = 0;
                c.smoothing_half_life_s = smoothing;
                c.hysteresis_enter = if smoothing > 0.0 { 0.04 } else { 0.0 };
                c.hysteresis_exit = if smoothing > 0.0 { 0.01 } else { 0.0 };
                let mut h = std::ptr::null_mut();
                let st = envlight_estimator_new(&c, &mut h);
                if st != 0 {
                    let msg = CStr::from_ptr(envlight_last_error_message()).to_string_lossy();
                    eprintln!("c_boundary: cannot create a shared estimator (method {method}): {st} {msg}");
                    std::process::abort();
                }
                h as usize
            }
        };
        let fixture = CString::new(root.join("tests/fixtures/mean_color.onnx").to_str().unwrap()).unwrap();
        let cnn_fixture = make(0, Some(&fixture), 0.0);
        let cnn_shipped = make(0, None, 0.0);
        let rt = envlight::runtime::loaded().expect("the CNN handles loaded ONNX Runtime");
        Shared {
            classical: make(1, None, 0.0),
            smoothed: make(1, None, 0.5),
            cnn_fixture,
            cnn_shipped,
            runtime_path: CString::new(rt.path().to_str().unwrap()).unwrap(),
            scratch_dir: CString::new(root.join("tests").to_str().unwrap()).unwrap(),
        }
    })
}

fn path_ptr(choice: PathChoice, is_model: bool, s: &Shared) -> *const c_char {
    match choice {
        PathChoice::Null if is_model => c"/nonexistent/envlight-fuzz/model.onnx".as_ptr(),
        PathChoice::Null => std::ptr::null(),
        PathChoice::Empty => c"".as_ptr(),
        PathChoice::Missing => c"/nonexistent/envlight-fuzz/file".as_ptr(),
        PathChoice::Relative => c"libonnxruntime.so".as_ptr(),
        PathChoice::LoadedRuntime if is_model => c"/nonexistent/envlight-fuzz/model.onnx".as_ptr(),
        PathChoice::LoadedRuntime => s.runtime_path.as_ptr(),
        PathChoice::Directory => s.scratch_dir.as_ptr(),
    }
}

fn documented(st: i32) -> bool {
    Status::ALL.iter().any(|s| *s as i32 == st) && st != Status::Panic as i32
}

/// Safety: called right after an envlight call on this thread.
unsafe fn check_last_error(st: i32) {
    let msg = CStr::from_ptr(envlight_last_error_message()).to_bytes();
    assert!(documented(st), "undocumented status {st} ({})", String::from_utf8_lossy(msg));
    assert_eq!(st < 0, !msg.is_empty(), "status {st}, last error {:?}", String::from_utf8_lossy(msg));
}

fn finite(v: &[f32]) -> bool {
    v.iter().all(|x| x.is_finite())
}

pub fn run(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(inp) = Input::arbitrary(&mut u) else { return };
    let pixels = u.take_rest();
    let s = shared();

    // The frame buffer: exactly `data_len` bytes behind the pointer (plus the misalignment before it).
    let f = &inp.frame;
    let huge = f.data_len > isize::MAX as u64;
    let len = if huge { 64 } else { f.data_len % (MAX_BUFFER + 1) } as usize;
    let off = (f.misalign % 16) as usize;
    let mut buf = vec![0u8; off + len];
    if !pixels.is_empty() {
        for (d, p) in buf[off..].iter_mut().zip(pixels.iter().cycle()) {
            *d = *p;
        }
    }
    let (width, height) =
        if f.small { (16 + f.width % 113, 16 + f.height % 113) } else { (f.width, f.height) };
    let frame = envlight_frame {
        struct_size: inp.sizes[1].of::<envlight_frame>(),
        data: if f.data_null { std::ptr::null() } else { buf[off..].as_ptr() },
        data_len: if huge { f.data_len as usize } else { len },
        width,
        height,
        stride_bytes: f.stride as usize,
        format: f.format,
        origin: f.origin,
        encoding: f.encoding,
        exposure: f32::from_bits(f.exposure_bits),
    };

    // SAFETY: every pointer passed below is null or points to memory this function owns for the
    // duration of the call, of the size the C API documents (the frame as described above).
    unsafe {
        let mut created: *mut envlight_estimator = std::ptr::null_mut();
        let foreign;
        let handle: *const envlight_estimator = match inp.handle {
            HandleChoice::Created => {
                let c = &inp.config;
                let cfg = envlight_config {
                    struct_size: inp.sizes[0].of::<envlight_config>(),
                    method: c.method,
                    model_path: path_ptr(c.model, true, s),
                    runtime_path: path_ptr(c.runtime, false, s),
                    intra_op_threads: c.intra_op_threads,
                    hfov_deg: f32::from_bits(c.hfov_bits),
                    smoothing_half_life_s: f32::from_bits(c.smoothing_bits),
                    dering: c.dering,
                    fallback_to_classical: c.fallback,
                    hysteresis_enter: f32::from_bits(c.hysteresis_enter_bits),
                    hysteresis_exit: f32::from_bits(c.hysteresis_exit_bits),
                    runtime_search_system: c.runtime_search_system,
                    world_probe: c.world_probe,
                    reserved0: 0,
                    cnn_every_frame: c.cnn_every_frame,
                };
                let sentinel = 0x5EA1usize as *mut envlight_estimator;
                created = sentinel;
                let st = envlight_estimator_new(&cfg, &mut created);
                check_last_error(st);
                assert!(st < 0 || !below_minimum::<envlight_config>(cfg.struct_size), "config size accepted");
                if st < 0 {
                    assert_eq!(created, sentinel, "handle written on error {st}");
                    return;
                }
                assert!(!created.is_null() && created != sentinel);
                let mut fb = 7u32;
                assert_eq!(envlight_estimator_uses_fallback(created, &mut fb), 0);
                assert_eq!(fb, u32::from(st == Status::OkFallback as i32), "status {st}");
                created
            }
            HandleChoice::Classical => s.classical as *const _,
            HandleChoice::ClassicalSmoothed => s.smoothed as *const _,
            HandleChoice::CnnFixture => s.cnn_fixture as *const _,
            HandleChoice::CnnShipped => s.cnn_shipped as *const _,
            HandleChoice::Null => std::ptr::null(),
            HandleChoice::Foreign(mut bytes) => {
                // A forged live magic is a caller lying about a handle (undefined by contract).
                if bytes[0] == u64::from_le_bytes(*b"envlEst1") {
                    bytes[0] ^= 1;
                }
                foreign = bytes;
                foreign.as_ptr() as *const envlight_estimator
            }
            HandleChoice::EstimateSh => {
                estimate_sh(&frame, len);
                return;
            }
        };
        if !handle.is_null() {
            let st = envlight_estimator_reset(handle);
            check_last_error(st);
        }
        for call in inp.calls.iter().take(1 + inp.ncalls as usize % 3) {
            let mut qbuf = [0u8; 16 + 16];
            let q = call.orientation.map(|q| {
                let at = (call.orientation_misalign % 16) as usize;
                for (i, v) in q.iter().enumerate() {
                    qbuf[at + 4 * i..at + 4 * i + 4].copy_from_slice(&v.to_ne_bytes());
                }
                qbuf[at..].as_ptr() as *const f32
            });
            let mut out = std::mem::MaybeUninit::<envlight_result>::uninit();
            std::ptr::write_bytes(out.as_mut_ptr() as *mut u8, 0xA5, std::mem::size_of::<envlight_result>());
            let out_size = inp.sizes[2].of::<envlight_result>();
            std::ptr::write(out.as_mut_ptr() as *mut u32, out_size);
            let st = envlight_estimate(
                handle,
                &frame,
                q.unwrap_or(std::ptr::null()),
                f64::from_bits(call.timestamp_bits),
                out.as_mut_ptr(),
            );
            check_last_error(st);
            let bytes =
                std::slice::from_raw_parts(out.as_ptr() as *const u8, std::mem::size_of::<envlight_result>());
            if st < 0 {
                assert!(bytes[4..].iter().all(|b| *b == 0xA5), "result written on error {st}");
                continue;
            }
            assert!(
                !below_minimum::<envlight_result>(out_size)
                    && !below_minimum::<envlight_frame>(frame.struct_size),
                "a struct below its minimum size was accepted ({st})"
            );
            // Only the fields within struct_size are written (struct_size itself never).
            let used =
                <envlight_result as envlight::ffi::sized::CallerSized>::LAYOUT.used_bytes(out_size as usize);
            assert_eq!(&bytes[..4], &out_size.to_ne_bytes(), "struct_size rewritten");
            assert!(bytes[used..].iter().all(|b| *b == 0xA5), "result written past struct_size {out_size}");
            if used < std::mem::size_of::<envlight_result>() {
                continue; // the later fields are the caller's bytes
            }
            let r = out.assume_init();
            assert!(finite(&r.sh_camera) && finite(&r.sh_world) && finite(&r.ambient_world));
            assert!(finite(&r.light_direction) && finite(&r.light_color));
            assert_eq!(r.used_fallback, u32::from(st == Status::OkFallback as i32), "status {st}");
        }
        if !created.is_null() {
            assert_eq!(envlight_estimator_free(created), 0);
        }
    }
}

/// `envlight_estimate_sh` reads `width × height × 4` bytes when the size is valid: only call it
/// when the buffer holds them, or when the size is one the library rejects before reading.
///
/// Safety: `frame.data` is null or points to `len` readable bytes.
unsafe fn estimate_sh(frame: &envlight_frame, len: usize) {
    let (w, h) = (frame.width, frame.height);
    let valid = |v: u32| (16..=8192).contains(&v);
    if valid(w) && valid(h) && (w as u64 * h as u64 * 4) > len as u64 {
        return;
    }
    let mut out = [1234.5f32; 27];
    let st = envlight_estimate_sh(frame.data, w, h, out.as_mut_ptr());
    check_last_error(st);
    if st < 0 {
        assert!(out.iter().all(|v| *v == 1234.5), "out27 written on error {st}");
    } else {
        assert!(finite(&out));
    }
}
