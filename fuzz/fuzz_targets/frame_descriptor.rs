//! Random frame descriptors (width, height, stride, format, origin, encoding, buffer length)
//! through validation, conversion, resize and the classical estimator: nothing may panic, and
//! whatever comes out must be finite.
#![no_main]
use arbitrary::Arbitrary;
use envlight::frame::{Encoding, Frame, Origin, PixelFormat};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    width: u16,
    height: u16,
    stride_pad: u8,
    stride_raw: Option<u32>,
    format: u8,
    origin: bool,
    linear: bool,
    len_cut: u16,
    fill: u8,
    seed: u32,
}

fuzz_target!(|inp: Input| {
    // Keep buffers small enough to fuzz quickly; the size checks themselves see the full range.
    let (w, h) = (inp.width as u32 % 300, inp.height as u32 % 300);
    let format = match inp.format % 3 {
        0 => PixelFormat::Rgba8,
        1 => PixelFormat::Bgra8,
        _ => PixelFormat::Rgb8,
    };
    let bpp = format.bytes_per_pixel();
    let stride = match inp.stride_raw {
        Some(s) => s as usize,
        None => w as usize * bpp + inp.stride_pad as usize,
    };
    let need = stride.saturating_mul(h.saturating_sub(1) as usize).saturating_add(w as usize * bpp);
    if need > 4 << 20 {
        // Still exercise validation on huge descriptors with a tiny buffer.
        let tiny = [inp.fill; 64];
        assert!(Frame::new(&tiny, w, h, stride, format, Origin::TopLeft, Encoding::Srgb).is_err());
        return;
    }
    let len = need.saturating_sub(inp.len_cut as usize % 8);
    let mut data = vec![inp.fill; len];
    let mut s = inp.seed | 1;
    for b in data.iter_mut() {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        *b = (s >> 24) as u8;
    }
    let origin = if inp.origin { Origin::BottomLeft } else { Origin::TopLeft };
    let encoding = if inp.linear { Encoding::Linear } else { Encoding::Srgb };
    let Ok(frame) = Frame::new(&data, w, h, stride, format, origin, encoding) else { return };
    let input = frame.to_model_input(64, 48);
    assert!(input.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
    let sh = envlight::classical::estimate(&frame, 75.0).expect("valid frame");
    assert!(sh.is_finite());
});
