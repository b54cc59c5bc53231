//! Frame descriptors through validation, conversion, resize and the classical estimator (the
//! Rust API; `c_boundary` goes through the C ABI). Sizes span the whole `u32` range (a `small`
//! flag keeps most of them near the valid range), strides are tight, padded or arbitrary, and the
//! enum values are raw integers, so out-of-range values are covered. Nothing may panic; a frame
//! that validates is fully readable and its outputs are finite and in range.
use arbitrary::{Arbitrary, Unstructured};
use envlight::c_enum::CEnum;
use envlight::frame::{Encoding, Frame, Origin, PixelFormat};

/// Buffers larger than this are not allocated: a descriptor needing more is validated against a
/// 64-byte buffer instead, which must fail (`BufferTooSmall` or an earlier check).
const MAX_BUFFER: usize = 256 << 10;

#[derive(Arbitrary, Debug)]
enum Stride {
    Tight,
    Padded(u8),
    Raw(u64),
}

#[derive(Arbitrary, Debug)]
struct Input {
    width: u32,
    height: u32,
    small: bool,
    stride: Stride,
    format: u32,
    origin: u32,
    encoding: u32,
    len_cut: u8,
}

pub fn run(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(inp) = Input::arbitrary(&mut u) else { return };
    let pixels = u.take_rest();
    let (w, h) = if inp.small { (inp.width % 300, inp.height % 300) } else { (inp.width, inp.height) };
    let (format, origin, encoding) = match (
        PixelFormat::from_c(inp.format.into()),
        Origin::from_c(inp.origin.into()),
        Encoding::from_c(inp.encoding.into()),
    ) {
        (Ok(f), Ok(o), Ok(e)) => (f, o, e),
        (f, o, e) => {
            // Out of range: the error names the field.
            for err in [f.err(), o.err(), e.err()].into_iter().flatten() {
                assert_eq!(envlight::Error::from(err).status, envlight::Status::InvalidArgument);
            }
            return;
        }
    };
    let bpp = format.bytes_per_pixel();
    let stride = match inp.stride {
        Stride::Tight => (w as usize).saturating_mul(bpp),
        Stride::Padded(p) => (w as usize).saturating_mul(bpp).saturating_add(p as usize),
        Stride::Raw(s) => s as usize,
    };
    let need = Frame::required_len(w, h, stride, format);
    let len = match need {
        Ok(n) if n <= MAX_BUFFER => n.saturating_sub(inp.len_cut as usize % 8),
        _ => {
            let tiny = [0u8; 64];
            let r = Frame::new(&tiny, w, h, stride, format, origin, encoding);
            assert!(r.is_err() || need.is_ok_and(|n| n <= tiny.len()), "{w}x{h} stride {stride}: {r:?}");
            return;
        }
    };
    let mut data = vec![0u8; len];
    if !pixels.is_empty() {
        for (d, s) in data.iter_mut().zip(pixels.iter().cycle()) {
            *d = *s;
        }
    }
    let frame = match Frame::new(&data, w, h, stride, format, origin, encoding) {
        Ok(f) => f,
        Err(e) => {
            // Only a cut buffer may fail here: the sizes passed `required_len`.
            assert_eq!(e.status, envlight::Status::BufferTooSmall, "{e}");
            assert!(len < need.unwrap());
            return;
        }
    };
    let input = frame.to_model_input(64, 48);
    assert!(input.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
    let sh = envlight::classical::estimate(&frame, 75.0).expect("valid frame");
    assert!(sh.is_finite());
}
