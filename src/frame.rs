//! Camera frames: validation of a caller's pixel buffer and its conversion to what the
//! estimators consume.
//!
//! A [`Frame`] borrows 8-bit pixels in one of three layouts ([`PixelFormat`]), with any row
//! stride, top-left or bottom-left origin ([`Origin`]; Unity textures are bottom-up) and sRGB or
//! linear encoding ([`Encoding`]). It is validated on construction, so every later conversion is
//! infallible and never reads outside the buffer.
//!
//! Conversions resize the **whole** frame (no crop: a 16:9 frame is squeezed into a 4:3 model
//! input, which is what the camera's field of view means to the estimators) with
//! `fast_image_resize`'s box convolution, i.e. an area average, so that large downscales
//! (1920×1080 → 128×96) do not alias. Resizing happens on the 8-bit values in the frame's own
//! encoding (fast: one SIMD pass over the source), then a 256-entry lookup table converts to
//! floats. Averaging sRGB-encoded values is what the model's training pipeline does too; for the
//! linear output it slightly under-weights small bright details (Jensen's inequality), which is
//! accepted in exchange for speed.
//!
//! Stride and origin are handled without copying: a strided, optionally row-reversed
//! [`fast_image_resize::ImageView`] over the caller's buffer feeds the resizer directly. BGRA is
//! resized as-is and the channels swapped in the lookup pass. The same image in any layout
//! therefore gives bit-identical output.

use std::cell::RefCell;

use fast_image_resize::images::TypedImage;
use fast_image_resize::pixels::{InnerPixel, U8x3, U8x4};
use fast_image_resize::{FilterType, ImageView, ImageViewMut, PixelTrait, ResizeAlg, ResizeOptions, Resizer};

use crate::c_enum::c_enum;
use crate::colour;
use crate::error::Error;

mod downscale;
mod saturation;

pub(crate) use saturation::is_white;

/// Smallest accepted frame width/height in pixels.
pub const MIN_FRAME_SIZE: u32 = 16;
/// Largest accepted frame width/height in pixels.
pub const MAX_FRAME_SIZE: u32 = 8192;

c_enum! {
    /// `envlight_frame.format`: the memory layout of one pixel.
    pub enum PixelFormat: u32, c_field "envlight_frame.format", prefix "ENVLIGHT_FORMAT_" {
        /// 4 bytes per pixel: R, G, B, A (alpha ignored).
        Rgba8 = 0, "RGBA8";
        /// 4 bytes per pixel: B, G, R, A (alpha ignored).
        Bgra8 = 1, "BGRA8";
        /// 3 bytes per pixel: R, G, B.
        Rgb8 = 2, "RGB8";
    }
}

impl PixelFormat {
    pub fn bytes_per_pixel(self) -> usize {
        match self {
            PixelFormat::Rgba8 | PixelFormat::Bgra8 => 4,
            PixelFormat::Rgb8 => 3,
        }
    }
    /// Byte offsets of R, G, B inside one pixel.
    fn rgb_offsets(self) -> [usize; 3] {
        match self {
            PixelFormat::Rgba8 | PixelFormat::Rgb8 => [0, 1, 2],
            PixelFormat::Bgra8 => [2, 1, 0],
        }
    }
}

c_enum! {
    /// `envlight_frame.origin`: where row 0 of the buffer is on screen.
    pub enum Origin: u32, c_field "envlight_frame.origin", prefix "ENVLIGHT_ORIGIN_" {
        /// The first row in memory is the top of the image (most image files, most cameras).
        TopLeft = 0, "TOP_LEFT";
        /// The first row in memory is the bottom of the image (OpenGL and Unity textures).
        BottomLeft = 1, "BOTTOM_LEFT";
    }
}

c_enum! {
    /// `envlight_frame.encoding`: the transfer function of the 8-bit values.
    pub enum Encoding: u32, c_field "envlight_frame.encoding", prefix "ENVLIGHT_ENCODING_" {
        /// sRGB-encoded values, as cameras produce and image files store them.
        Srgb = 0, "SRGB";
        /// Values proportional to linear radiance (e.g. a linear-colour-space render target).
        Linear = 1, "LINEAR";
    }
}

/// The 8-bit value at which a channel counts as clipped (the sensor or the encoder saturated).
pub const CLIPPED_CODE: u8 = 255;

/// THE clipping rule, shared by the dataset's `S_clip.npy` targets and by consumers of a
/// model's `clip` output (docs/DESIGN.md): a pixel is clipped when any of its R, G, B 8-bit
/// values is [`CLIPPED_CODE`], in the frame's own encoding and resolution (before any resize).
/// One saturated channel is enough because it already hides that channel's radiance.
#[inline]
pub fn is_clipped(rgb: [u8; 3]) -> bool {
    // Not `contains`: that is a `memchr` call, ten times the cost of three comparisons.
    (rgb[0] == CLIPPED_CODE) | (rgb[1] == CLIPPED_CODE) | (rgb[2] == CLIPPED_CODE)
}

/// Clipping statistics of one cell of a grid over a frame ([`Frame::scan_saturation`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellSaturation {
    /// Source pixels sampled in the cell.
    pub samples: u32,
    /// Of those, the pixels with a channel at [`CLIPPED_CODE`].
    pub clipped: u32,
    /// Linear RGB sum of the unclipped samples (only filled when `clipped > 0`): the exact sum,
    /// rounded to `f32` once (since 1.2.4; before, after every addition).
    pub unclipped_linear: [f32; 3],
    /// Linear RGB sum of the clipped samples as they read (only filled when `clipped > 0`),
    /// rounded likewise.
    pub clipped_linear: [f32; 3],
}

/// A validated, borrowed camera frame.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    data: &'a [u8],
    width: u32,
    height: u32,
    stride: usize,
    format: PixelFormat,
    origin: Origin,
    encoding: Encoding,
    exposure: Option<f32>,
}

impl<'a> Frame<'a> {
    /// The number of bytes a frame of this geometry occupies:
    /// `stride × (height − 1) + width × bytes_per_pixel`.
    ///
    /// Checks, in this order: each dimension in `16..=8192` (`InvalidSize`), `stride ≥ width × bpp`
    /// (`InvalidStride`), the length computation without overflow (`SizeOverflow`).
    /// The FFI layer uses it to know how many bytes it may read behind a pointer.
    pub fn required_len(width: u32, height: u32, stride: usize, format: PixelFormat) -> Result<usize, Error> {
        for (what, v) in [("width", width), ("height", height)] {
            if !(MIN_FRAME_SIZE..=MAX_FRAME_SIZE).contains(&v) {
                return Err(Error::invalid_size(format!(
                    "frame {what} {v} is outside {MIN_FRAME_SIZE}..={MAX_FRAME_SIZE}"
                )));
            }
        }
        let bpp = format.bytes_per_pixel();
        let row = (width as usize)
            .checked_mul(bpp)
            .ok_or_else(|| Error::size_overflow("width x bytes per pixel overflows"))?;
        if stride < row {
            return Err(Error::invalid_stride(format!(
                "stride {stride} is smaller than width {width} x {bpp} bytes per pixel = {row}"
            )));
        }
        stride
            .checked_mul(height as usize - 1)
            .and_then(|v| v.checked_add(row))
            .ok_or_else(|| Error::size_overflow(format!("stride {stride} x height {height} overflows")))
    }

    /// Validates a frame descriptor. See [`Frame::required_len`] for the checks; additionally
    /// `data.len()` must be at least the required length (`BufferTooSmall`).
    pub fn new(
        data: &'a [u8],
        width: u32,
        height: u32,
        stride: usize,
        format: PixelFormat,
        origin: Origin,
        encoding: Encoding,
    ) -> Result<Self, Error> {
        let need = Self::required_len(width, height, stride, format)?;
        if data.len() < need {
            return Err(Error::buffer_too_small(format!(
                "frame buffer has {} bytes, {width}x{height} with stride {stride} needs {need}",
                data.len()
            )));
        }
        Ok(Frame { data, width, height, stride, format, origin, encoding, exposure: None })
    }

    /// A tightly packed RGBA8, sRGB, top-left frame (the layout of `envlight_estimate_sh`).
    pub fn rgba_tight(data: &'a [u8], width: u32, height: u32) -> Result<Self, Error> {
        let stride = (width as usize).saturating_mul(4);
        Self::new(data, width, height, stride, PixelFormat::Rgba8, Origin::TopLeft, Encoding::Srgb)
    }

    /// A tightly packed RGB8, sRGB, top-left frame (what the `image` crate decodes to).
    pub fn rgb_tight(data: &'a [u8], width: u32, height: u32) -> Result<Self, Error> {
        let stride = (width as usize).saturating_mul(3);
        Self::new(data, width, height, stride, PixelFormat::Rgb8, Origin::TopLeft, Encoding::Srgb)
    }

    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }
    pub fn stride(&self) -> usize {
        self.stride
    }
    pub fn format(&self) -> PixelFormat {
        self.format
    }
    pub fn origin(&self) -> Origin {
        self.origin
    }
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// The frame with the host's relative exposure: linear pixel value = scene radiance ×
    /// exposure, in any unit that stays the same across frames (only ratios matter; the world
    /// probe uses it instead of estimating the ratio). `None` = unknown. A given value must be
    /// finite (`NonFinite`) and > 0 (`InvalidArgument`).
    pub fn with_exposure(mut self, exposure: Option<f32>) -> Result<Self, Error> {
        if let Some(x) = exposure {
            if !x.is_finite() {
                return Err(Error::non_finite("frame exposure"));
            }
            if x <= 0.0 {
                return Err(Error::invalid_argument(format!("frame exposure is {x}; must be > 0")));
            }
        }
        self.exposure = exposure;
        Ok(self)
    }

    /// The host's relative exposure, if given ([`Frame::with_exposure`]).
    pub fn exposure(&self) -> Option<f32> {
        self.exposure
    }
    /// Width / height.
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }

    /// The model's input: NCHW (N = 1) float32, channels R, G, B, row 0 = top of the image,
    /// values = **sRGB-encoded** 8-bit value / 255 (linear frames are sRGB-encoded on the way).
    /// `width`/`height` are the model's input size (each ≥ 1).
    pub fn to_model_input(&self, width: u32, height: u32) -> Vec<f32> {
        let mut out = vec![0.0; 3 * width.max(1) as usize * height.max(1) as usize];
        self.write_model_input(width, height, &mut out);
        out
    }

    /// [`Frame::to_model_input`] into a caller-provided buffer of `3 × width × height` floats.
    ///
    /// # Panics
    /// If `out.len() != 3 × width × height` (a programming error, not bad input).
    pub fn write_model_input(&self, width: u32, height: u32, out: &mut [f32]) {
        self.write_model_inputs(width, height, out, None);
    }

    /// [`Frame::write_model_input`], and into `linear` (when given, of the same length) the same
    /// values sRGB-decoded: a model's optional `linear` input ([`crate::model`]), from the one
    /// resize, by table.
    ///
    /// # Panics
    /// If a buffer's length is not `3 × width × height` (a programming error, not bad input).
    pub fn write_model_inputs(&self, width: u32, height: u32, out: &mut [f32], linear: Option<&mut [f32]>) {
        let (width, height) = (width.max(1), height.max(1));
        let plane = width as usize * height as usize;
        assert_eq!(out.len(), 3 * plane, "model input buffer has the wrong length");
        assert!(
            linear.as_ref().is_none_or(|l| l.len() == 3 * plane),
            "linear input buffer has the wrong length"
        );
        let (lut, decoded) = match self.encoding {
            Encoding::Srgb => (colour::unit8_table(), colour::srgb8_to_linear_table()),
            Encoding::Linear => (colour::linear8_to_srgb_table(), linear8_decoded_table()),
        };
        let offs = self.format.rgb_offsets();
        self.with_resized(width, height, |px, bpp| {
            let split = |out: &mut [f32], lut, px| {
                let (r, rest) = out.split_at_mut(plane);
                let (g, b) = rest.split_at_mut(plane);
                match bpp {
                    4 => planes::<4>(px, offs, lut, [r, g, b]),
                    _ => planes::<3>(px, offs, lut, [r, g, b]),
                }
            };
            split(out, lut, px);
            if let Some(l) = linear {
                split(l, decoded, px);
            }
        });
    }

    /// Fraction of the frame's pixels that are clipped under [`is_clipped`] (full resolution,
    /// alpha ignored). A model's `clip` output means nothing for a frame where this is 0.
    pub fn clipped_fraction(&self) -> f32 {
        let (bpp, o) = (self.format.bytes_per_pixel(), self.format.rgb_offsets());
        let row_len = self.width as usize * bpp;
        let clipped: usize = (0..self.height as usize)
            .map(|y| {
                let row = &self.data[y * self.stride..][..row_len];
                row.chunks_exact(bpp).filter(|p| is_clipped([p[o[0]], p[o[1]], p[o[2]]])).count()
            })
            .sum();
        clipped as f32 / (self.width as f32 * self.height as f32)
    }

    /// Linear RGB, HWC float32, row 0 = top: sRGB frames are decoded, linear frames are value/255.
    pub fn to_linear_rgb(&self, width: u32, height: u32) -> Vec<f32> {
        let (width, height) = (width.max(1), height.max(1));
        let lut = match self.encoding {
            Encoding::Srgb => colour::srgb8_to_linear_table(),
            Encoding::Linear => colour::unit8_table(),
        };
        self.map_resized(width, height, |v| lut[v as usize])
    }

    /// 8-bit RGB, HWC, row 0 = top, in the frame's own encoding (for previews and tools).
    pub fn to_rgb8(&self, width: u32, height: u32) -> Vec<u8> {
        self.map_resized(width.max(1), height.max(1), |v| v)
    }

    /// The 8-bit → linear table of the frame's encoding and the byte offsets of R, G, B in one
    /// pixel, for scans that read pixels in place ([`crate::probe::blobs`]).
    pub(crate) fn linear_table_and_offsets(&self) -> (&'static [f32; 256], [usize; 3]) {
        let lut = match self.encoding {
            Encoding::Srgb => colour::srgb8_to_linear_table(),
            Encoding::Linear => colour::unit8_table(),
        };
        (lut, self.format.rgb_offsets())
    }

    /// Image row `y` (0 = top) of the caller's buffer: `width × bpp` bytes.
    pub(crate) fn row_bytes(&self, y: usize) -> &[u8] {
        let buf_row = if self.origin == Origin::BottomLeft { self.height as usize - 1 - y } else { y };
        let start = buf_row * self.stride;
        &self.data[start..start + self.width as usize * self.format.bytes_per_pixel()]
    }

    /// Resizes and maps every R, G, B byte (in that order) through `f`, HWC.
    fn map_resized<T: Copy + Default>(&self, width: u32, height: u32, f: impl Fn(u8) -> T) -> Vec<T> {
        let mut out = vec![T::default(); 3 * width as usize * height as usize];
        let offs = self.format.rgb_offsets();
        self.with_resized(width, height, |px, bpp| {
            for (o, p) in out.chunks_exact_mut(3).zip(px.chunks_exact(bpp)) {
                o[0] = f(p[offs[0]]);
                o[1] = f(p[offs[1]]);
                o[2] = f(p[offs[2]]);
            }
        });
        out
    }

    /// Resizes the frame (top row first, source channel order) to `width × height` and hands the
    /// tightly packed 8-bit pixels and their bytes per pixel to `f`.
    fn with_resized(&self, width: u32, height: u32, f: impl FnOnce(&[u8], usize)) {
        let bpp = self.format.bytes_per_pixel();
        let (src, dst) = ((self.width as usize, self.height as usize), (width as usize, height as usize));
        // Whole factors (the common 256×192 → 64×48): the same bytes, without the general resizer.
        if downscale::whole_factors(src, dst) {
            return downscale::downscale(|y| self.row_bytes(y), src, dst, bpp, |px| f(px, bpp));
        }
        match self.format {
            PixelFormat::Rgba8 | PixelFormat::Bgra8 => {
                let buf = self.resize_typed::<U8x4>(width, height);
                f(as_bytes(buf.pixels()), 4)
            }
            PixelFormat::Rgb8 => {
                let buf = self.resize_typed::<U8x3>(width, height);
                f(as_bytes(buf.pixels()), 3)
            }
        }
    }

    fn resize_typed<P: PixelTrait>(&self, width: u32, height: u32) -> TypedImage<'static, P> {
        let src = StridedView::<P> {
            data: self.data,
            width: self.width,
            height: self.height,
            stride: self.stride,
            flip: self.origin == Origin::BottomLeft,
            _p: std::marker::PhantomData,
        };
        let mut dst = TypedImage::<P>::new(width, height);
        // Box convolution = area average: alias-free for any downscale factor. Alpha (when
        // present) is just another channel here; premultiplication would change RGB.
        let options =
            ResizeOptions::new().resize_alg(ResizeAlg::Convolution(FilterType::Box)).use_alpha(false);
        thread_local! {
            static RESIZER: RefCell<Resizer> = RefCell::new(Resizer::new());
        }
        let ok = RESIZER.with(|r| r.borrow_mut().resize_typed(&src, &mut dst, &options));
        // Cannot fail: pixel types match and both images are non-empty (validated sizes).
        debug_assert!(ok.is_ok(), "{ok:?}");
        if ok.is_err() {
            // Defensive: fall back to nearest sampling rather than returning garbage.
            nearest(&src, &mut dst);
        }
        dst
    }
}

/// `lut` of the R, G and B bytes (at `offs`) of `N`-byte pixels, into three planes: one loop of
/// fixed-size pixels and iterators, so it has no bounds checks.
/// `srgb_to_linear(linear_to_srgb(v / 255))` for every 8-bit value: the `linear` model input of
/// a linear-encoded frame, the decode of what its `frame` input holds (not `v / 255`, which
/// differs from it by rounding).
fn linear8_decoded_table() -> &'static [f32; 256] {
    static T: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    T.get_or_init(|| colour::linear8_to_srgb_table().map(colour::srgb_to_linear))
}

fn planes<const N: usize>(px: &[u8], offs: [usize; 3], lut: &[f32; 256], [r, g, b]: [&mut [f32]; 3]) {
    for (((p, r), g), b) in px.as_chunks::<N>().0.iter().zip(r).zip(g).zip(b) {
        *r = lut[p[offs[0]] as usize];
        *g = lut[p[offs[1]] as usize];
        *b = lut[p[offs[2]] as usize];
    }
}

/// `out[x]` = 1 where grid pixel `x` of `row` (pixels `stride` bytes apart) has a channel at
/// [`CLIPPED_CODE`], else 0. Every format keeps R, G and B in its first three bytes (in some
/// order), so the test is their maximum; written per pixel size so that it vectorises.
pub(crate) fn clipped_flags(row: &[u8], stride: usize, out: &mut [u8]) {
    #[inline(always)]
    fn flags<const S: usize>(row: &[u8], out: &mut [u8]) {
        for (o, p) in out.iter_mut().zip(row.chunks_exact(S)) {
            *o = u8::from(p[0].max(p[1]).max(p[2]) == CLIPPED_CODE);
        }
    }
    match stride {
        3 => flags::<3>(row, out),
        4 => {
            // As little-endian words: a channel byte at 0xFF is a zero byte of the complement
            // (the fourth byte, alpha or padding, is masked off). Word-wise, so it vectorises.
            debug_assert_eq!(CLIPPED_CODE, u8::MAX);
            for (o, p) in out.iter_mut().zip(row.as_chunks::<4>().0) {
                let x = !u32::from_le_bytes(*p);
                *o = u8::from((x & 0xFF == 0) | (x & 0xFF00 == 0) | (x & 0xFF_0000 == 0));
            }
        }
        _ => {
            for (o, p) in out.iter_mut().zip(row.chunks(stride)) {
                *o = u8::from(p[0].max(p[1]).max(p[2]) == CLIPPED_CODE);
            }
        }
    }
}

/// The bytes of a 64-byte block of pixels that hold an R, G or B channel (0xFF) and those that
/// do not (0: alpha). A block holds whole 4-byte pixels; with 3 bytes per pixel every byte is a
/// channel.
pub(crate) fn channel_mask(bpp: usize, offs: [usize; 3]) -> [u8; 64] {
    std::array::from_fn(|i| if bpp != 4 || offs.contains(&(i % 4)) { 0xFF } else { 0 })
}

/// True when any pixel of `row` has a channel at [`CLIPPED_CODE`] (`mask` from
/// [`channel_mask`]). Branch-free over 64-byte blocks, so it vectorises: the bytewise maximum of
/// the channel bytes reaches 0xFF exactly when a channel is clipped.
pub(crate) fn row_has_clipped(row: &[u8], mask: &[u8; 64]) -> bool {
    debug_assert_eq!(CLIPPED_CODE, u8::MAX, "the maximum test below assumes a clipped code of 0xFF");
    let (blocks, rest) = row.as_chunks::<64>();
    let mut acc = [0u8; 64];
    for b in blocks {
        for i in 0..64 {
            acc[i] = acc[i].max(b[i] & mask[i]);
        }
    }
    // `rest` starts at a multiple of 64 bytes, i.e. at a pixel boundary for 4-byte pixels.
    let rest_hit = rest.iter().zip(mask).any(|(&v, &m)| v & m == CLIPPED_CODE);
    rest_hit || acc.into_iter().fold(0, u8::max) == CLIPPED_CODE
}

fn as_bytes<P: InnerPixel>(px: &[P]) -> &[u8] {
    // SAFETY: fast_image_resize's pixels are `#[repr(C)]` wrappers around `[u8; N]`
    // (alignment 1, no padding), so a slice of them is a valid byte slice of size_of_val bytes.
    unsafe { std::slice::from_raw_parts(px.as_ptr().cast::<u8>(), std::mem::size_of_val(px)) }
}

fn nearest<P: InnerPixel>(src: &StridedView<'_, P>, dst: &mut TypedImage<'_, P>) {
    let (sw, sh, dw, dh) =
        (src.width as usize, src.height as usize, dst.width() as usize, dst.height() as usize);
    let rows: Vec<&[P]> = src.iter_rows(0).collect();
    for (y, row) in dst.iter_rows_mut(0).enumerate() {
        let s = rows[(y * sh / dh).min(sh - 1)];
        for (x, p) in row.iter_mut().enumerate() {
            *p = s[(x * sw / dw).min(sw - 1)];
        }
    }
}

/// A zero-copy view of the caller's buffer with an arbitrary row stride, optionally bottom-up.
struct StridedView<'a, P> {
    data: &'a [u8],
    width: u32,
    height: u32,
    stride: usize,
    /// Row 0 of the buffer is the bottom of the image.
    flip: bool,
    _p: std::marker::PhantomData<P>,
}

impl<P: InnerPixel> StridedView<'_, P> {
    /// Image row `y` (0 = top) as pixels.
    fn row(&self, y: u32) -> &[P] {
        let buf_row = if self.flip { self.height - 1 - y } else { y } as usize;
        let start = buf_row * self.stride;
        let len = self.width as usize * P::size();
        let bytes = &self.data[start..start + len];
        // SAFETY: P is a `#[repr(C)]` wrapper of `[u8; P::size()]` with alignment 1, and `bytes`
        // holds exactly `width` pixels (bounds checked by the slice index above; `Frame::new`
        // guarantees that every row is inside the buffer).
        unsafe { std::slice::from_raw_parts(bytes.as_ptr().cast::<P>(), self.width as usize) }
    }
}

// SAFETY: every row returned has exactly `width` pixels; the view is immutable.
unsafe impl<P: InnerPixel> ImageView for StridedView<'_, P> {
    type Pixel = P;

    fn width(&self) -> u32 {
        self.width
    }

    fn height(&self) -> u32 {
        self.height
    }

    fn iter_rows(&self, start_row: u32) -> impl Iterator<Item = &[P]> {
        (start_row.min(self.height)..self.height).map(move |y| self.row(y))
    }
}

// `ImageView` needs Send + Sync; the view only holds a shared byte slice.
const _: fn() = || {
    fn assert<T: Send + Sync>() {}
    assert::<StridedView<'static, U8x4>>();
};

#[cfg(test)]
mod tests;
