//! Equirectangular HDR panoramas: loading, sanitising, sampling, resampling.
//!
//! A [`Panorama`] holds linear RGB radiance as `f32`, row-major, row 0 = the top (+y), in the
//! equirectangular layout of the SH contract (see [`envlight::sh`]): the centre column faces +z
//! and longitude grows toward +x. Pixel `(x, y)` has its centre at
//! `u = (x + 0.5) / width`, `v = (y + 0.5) / height`, and [`sh::equirect_direction`] maps
//! `(u, v)` to a direction.
//!
//! # Sanitising rule
//! Real files contain junk. [`Panorama::new`] (and so [`Panorama::load`]) applies, per value:
//! * NaN, −∞ and negative values become 0 (radiance cannot be negative; a NaN carries nothing);
//! * +∞ becomes the largest finite value of the image (a saturated pixel is as bright as the
//!   brightest real one, not infinitely bright); if the image has no finite positive value, +∞
//!   becomes 0;
//! * values above [`MAX_RADIANCE`] (1e18) are clamped to it, so that nothing downstream can
//!   overflow f32.
//!
//! The number of replaced values is kept in [`Panorama::sanitised`] so callers can report it.
//! Sizes must be 2:1 and at least 8×4; anything else is an [`Error`] with
//! [`Status::InvalidSize`], never a panic.
use std::path::Path;

use glam::{DVec3, Vec3};

use envlight::colour::luminance;
use envlight::error::{Error, Status};
use envlight::sh;

/// Smallest accepted panorama: 8×4 (anything smaller has no meaningful band-2 content).
pub const MIN_WIDTH: usize = 8;
/// Largest accepted panorama width (guards allocations on absurd headers).
pub const MAX_WIDTH: usize = 65536;

/// A linear-RGB equirectangular panorama.
#[derive(Clone, Debug, PartialEq)]
pub struct Panorama {
    pub width: usize,
    pub height: usize,
    /// `width * height * 3` linear RGB values, row 0 = top.
    pub data: Vec<f32>,
    /// How many values the sanitising rule replaced (0 for clean input).
    pub sanitised: usize,
}

impl Panorama {
    /// Validates the size and sanitises `data` (see the module docs).
    pub fn new(width: usize, height: usize, mut data: Vec<f32>) -> Result<Self, Error> {
        check_size(width, height)?;
        if data.len() != width * height * 3 {
            return Err(Error::invalid_size(format!(
                "panorama data has {} values, expected {}x{}x3 = {}",
                data.len(),
                width,
                height,
                width * height * 3
            )));
        }
        let sanitised = sanitise(&mut data);
        Ok(Panorama { width, height, data, sanitised })
    }

    /// Decodes `.hdr` (Radiance RGBE) or `.exr` bytes (format from the magic number) into a
    /// validated, sanitised panorama. Undecodable bytes are `InvalidArgument`.
    pub fn decode(bytes: &[u8]) -> Result<Self, Error> {
        let img = image::load_from_memory(bytes)
            .map_err(|e| Error::new(Status::InvalidArgument, format!("cannot decode panorama: {e}")))?;
        let rgb = img.into_rgb32f();
        let (w, h) = (rgb.width() as usize, rgb.height() as usize);
        check_size(w, h)?;
        Panorama::new(w, h, rgb.into_raw())
    }

    /// Loads a `.hdr` (Radiance RGBE) or `.exr` file into linear RGB (alpha dropped).
    pub fn load(path: &Path) -> Result<Self, Error> {
        let img = image::open(path).map_err(|e| {
            let status = match &e {
                image::ImageError::IoError(_) => Status::Io,
                _ => Status::InvalidArgument,
            };
            Error::new(status, format!("cannot read panorama {}: {e}", path.display()))
        })?;
        let rgb = img.into_rgb32f();
        let (w, h) = (rgb.width() as usize, rgb.height() as usize);
        Panorama::new(w, h, rgb.into_raw())
            .map_err(|e| Error::new(e.status, format!("{}: {}", path.display(), e.message)))
    }

    /// A constant panorama (handy for tests and closed forms).
    pub fn constant(width: usize, height: usize, rgb: [f32; 3]) -> Result<Self, Error> {
        check_size(width, height)?;
        let mut data = Vec::with_capacity(width * height * 3);
        for _ in 0..width * height {
            data.extend_from_slice(&rgb);
        }
        Panorama::new(width, height, data)
    }

    /// Builds a panorama by evaluating `f` at every pixel centre's direction.
    pub fn from_fn(width: usize, height: usize, f: impl Fn(DVec3) -> [f32; 3]) -> Result<Self, Error> {
        check_size(width, height)?;
        let mut data = Vec::with_capacity(width * height * 3);
        for y in 0..height {
            let v = (y as f64 + 0.5) / height as f64;
            for x in 0..width {
                let u = (x as f64 + 0.5) / width as f64;
                data.extend_from_slice(&f(sh::equirect_direction(u, v)));
            }
        }
        Panorama::new(width, height, data)
    }

    #[inline]
    pub fn pixel(&self, x: usize, y: usize) -> [f32; 3] {
        let i = (y * self.width + x) * 3;
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Bilinear sample at texture coordinates `(u, v)`, `u` wrapping horizontally (longitude),
    /// `v` clamped at the poles. Pixel centres sit at `(x + 0.5) / width`.
    #[inline]
    pub fn sample_uv(&self, u: f32, v: f32) -> [f32; 3] {
        let w = self.width;
        let h = self.height;
        let u = if u.is_finite() { u - u.floor() } else { 0.0 }; // [0, 1]
        let fx = u * w as f32 - 0.5; // [-0.5, w - 0.5]
        let fy = (v * h as f32 - 0.5).clamp(0.0, (h - 1) as f32); // NaN -> 0 via `as`
        let x0f = fx.floor();
        let tx = fx - x0f;
        let mut x0 = x0f as isize;
        if x0 < 0 {
            x0 += w as isize;
        }
        let x0 = (x0 as usize).min(w - 1);
        let x1 = if x0 + 1 >= w { 0 } else { x0 + 1 };
        let y0 = (fy as usize).min(h - 1);
        let ty = fy - y0 as f32;
        let y1 = (y0 + 1).min(h - 1);
        let d = &self.data;
        let r0 = y0 * w;
        let r1 = y1 * w;
        let (i00, i01, i10, i11) = ((r0 + x0) * 3, (r0 + x1) * 3, (r1 + x0) * 3, (r1 + x1) * 3);
        let w00 = (1.0 - tx) * (1.0 - ty);
        let w01 = tx * (1.0 - ty);
        let w10 = (1.0 - tx) * ty;
        let w11 = tx * ty;
        let mut out = [0.0f32; 3];
        for (c, o) in out.iter_mut().enumerate() {
            *o = w00 * d[i00 + c] + w01 * d[i01 + c] + w10 * d[i10 + c] + w11 * d[i11 + c];
        }
        out
    }

    /// [`Panorama::sample_dir`] with a polynomial atan2 (|error| < 2e-5 rad, under 0.004 pixel
    /// at 1024×512) for the renderer's hot loop.
    #[inline]
    pub fn sample_dir_fast(&self, d: Vec3) -> [f32; 3] {
        use std::f32::consts::PI;
        let u = 0.5 + fast_atan2(d.x, d.z) * (0.5 / PI);
        let v = fast_atan2((d.x * d.x + d.z * d.z).sqrt(), d.y) * (1.0 / PI);
        self.sample_uv(u, v)
    }

    /// Bilinear sample in direction `d` (need not be normalised, must be non-zero).
    #[inline]
    pub fn sample_dir(&self, d: Vec3) -> [f32; 3] {
        let (u, v) = dir_to_uv_f32(d);
        self.sample_uv(u, v)
    }

    /// Box-downsamples by an integer factor (both axes). The result keeps the 2:1 ratio, so it
    /// must stay at least 8×4.
    pub fn downsample(&self, factor: usize) -> Result<Panorama, Error> {
        if factor == 0 || !self.width.is_multiple_of(factor) || !self.height.is_multiple_of(factor) {
            return Err(Error::invalid_size(format!(
                "cannot box-downsample {}x{} by {factor}",
                self.width, self.height
            )));
        }
        if factor == 1 {
            return Ok(self.clone());
        }
        let (w, h) = (self.width / factor, self.height / factor);
        check_size(w, h)?;
        let mut data = vec![0.0f32; w * h * 3];
        for y in 0..h {
            for x in 0..w {
                let o = (y * w + x) * 3;
                data[o..o + 3].copy_from_slice(&self.box_average(factor, x, y));
            }
        }
        Panorama::new(w, h, data)
    }

    /// Pixel `(x, y)` of [`Panorama::downsample`]`(factor)`, bit for bit: the f64 mean of the
    /// `factor`×`factor` block whose top-left pixel is `(x·factor, y·factor)`. Lets a caller
    /// refresh a few pixels of a downsampled copy after editing the full-resolution image.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn box_average(&self, factor: usize, x: usize, y: usize) -> [f32; 3] {
        let norm = 1.0 / (factor * factor) as f64;
        let mut acc = [0.0f64; 3];
        for sy in 0..factor {
            let row = (y * factor + sy) * self.width;
            for sx in 0..factor {
                let i = (row + x * factor + sx) * 3;
                for c in 0..3 {
                    acc[c] += self.data[i + c] as f64;
                }
            }
        }
        acc.map(|v| (v * norm) as f32)
    }

    /// Downsamples by the largest power-of-two-free integer factor giving `width <= target_w`
    /// (exact box average); returns a clone when already small enough.
    pub fn downsample_to(&self, target_w: usize) -> Result<Panorama, Error> {
        if self.width <= target_w {
            return Ok(self.clone());
        }
        if self.width.is_multiple_of(target_w) && self.height.is_multiple_of(self.width / target_w) {
            return self.downsample(self.width / target_w);
        }
        Err(Error::invalid_size(format!(
            "cannot box-downsample {}x{} to width {target_w} by an integer factor",
            self.width, self.height
        )))
    }

    /// Horizontal mirror: column `x` becomes `width − 1 − x`, i.e. the world's x → −x.
    pub fn mirror_x(&self) -> Panorama {
        let mut data = vec![0.0f32; self.data.len()];
        let w = self.width;
        for y in 0..self.height {
            for x in 0..w {
                let s = (y * w + x) * 3;
                let d = (y * w + (w - 1 - x)) * 3;
                data[d..d + 3].copy_from_slice(&self.data[s..s + 3]);
            }
        }
        Panorama { width: w, height: self.height, data, sanitised: self.sanitised }
    }

    /// Multiplies each channel by a gain (colour cast / white balance, exposure).
    pub fn scale_rgb(&self, gains: [f32; 3]) -> Panorama {
        let mut p = self.clone();
        for px in p.data.chunks_exact_mut(3) {
            for c in 0..3 {
                px[c] *= gains[c];
            }
        }
        p
    }

    /// Solid angle of one pixel in row `y` (exact for the latitude band of the row).
    pub fn row_solid_angle(&self, y: usize) -> f64 {
        row_solid_angle(self.width, self.height, y)
    }

    /// Mean luminance weighted by solid angle (the average radiance over the sphere).
    pub fn mean_luminance(&self) -> f64 {
        let mut acc = 0.0f64;
        for y in 0..self.height {
            let dw = self.row_solid_angle(y);
            let mut row = 0.0f64;
            for x in 0..self.width {
                row += luminance(self.pixel(x, y)) as f64;
            }
            acc += row * dw;
        }
        acc / (4.0 * std::f64::consts::PI)
    }
}

/// Exact solid angle of one pixel in row `y` of a `width`×`height` equirect image:
/// (2π / width) · (cos θ₀ − cos θ₁) with θ the polar angle of the row's edges.
pub fn row_solid_angle(width: usize, height: usize, y: usize) -> f64 {
    sh::equirect_pixel_solid_angle(y, width, height)
}

/// atan2 by a degree-11 odd minimax polynomial on [0, 1] plus octant folding; max error
/// about 1e-5 rad. `fast_atan2(0, 0) = 0`.
#[inline]
#[allow(clippy::excessive_precision)]
pub fn fast_atan2(y: f32, x: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, PI};
    // Branch-free (selects only) so that loops over it vectorise.
    let (ax, ay) = (x.abs(), y.abs());
    let mn = ax.min(ay);
    let mx = ax.max(ay);
    let a = mn / mx.max(f32::MIN_POSITIVE);
    let s = a * a;
    let mut r = a
        * (0.999_977_26
            + s * (-0.332_623_47
                + s * (0.193_543_46 + s * (-0.116_432_87 + s * (0.052_653_32 + s * -0.011_721_20)))));
    r = if ay > ax { FRAC_PI_2 - r } else { r };
    r = if x < 0.0 { PI - r } else { r };
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// Direction → equirect `(u, v)` in f32, matching [`sh::direction_to_equirect`]
/// (u = 0.5 + atan2(x, z) / 2π, v = acos(y / |d|) / π).
#[inline]
pub fn dir_to_uv_f32(d: Vec3) -> (f32, f32) {
    use std::f32::consts::PI;
    let len = d.length();
    let u = 0.5 + d.x.atan2(d.z) * (0.5 / PI);
    let v = (d.y / len).clamp(-1.0, 1.0).acos() * (1.0 / PI);
    (u, v)
}

fn check_size(width: usize, height: usize) -> Result<(), Error> {
    if width != 2 * height {
        return Err(Error::invalid_size(format!(
            "panorama is {width}x{height}; an equirectangular panorama must be 2:1"
        )));
    }
    if width < MIN_WIDTH {
        return Err(Error::invalid_size(format!(
            "panorama is {width}x{height}; the minimum is {MIN_WIDTH}x{}",
            MIN_WIDTH / 2
        )));
    }
    if width > MAX_WIDTH {
        return Err(Error::invalid_size(format!(
            "panorama is {width}x{height}; the maximum width is {MAX_WIDTH}"
        )));
    }
    Ok(())
}

/// The largest radiance a panorama may hold after sanitising. Real HDR captures stay below
/// ~1e10 (a sun disc at full exposure); anything above is clamped so that projections, squared
/// errors and irradiance sums stay finite in f32 (1e18² = 1e36 < f32::MAX ≈ 3.4e38).
pub const MAX_RADIANCE: f32 = 1e18;

/// Applies the sanitising rule of the module docs in place; returns how many values changed.
/// NaN and negative values (incl. −inf) become 0; +inf becomes the largest finite value; then
/// everything is clamped to [`MAX_RADIANCE`].
pub fn sanitise(data: &mut [f32]) -> usize {
    let max_finite = data.iter().copied().filter(|v| v.is_finite()).fold(0.0f32, f32::max).min(MAX_RADIANCE);
    let mut changed = 0;
    for v in data.iter_mut() {
        if v.is_nan() || *v < 0.0 {
            *v = 0.0;
            changed += 1;
        } else if *v == f32::INFINITY {
            *v = max_finite;
            changed += 1;
        } else if *v > MAX_RADIANCE {
            *v = MAX_RADIANCE;
            changed += 1;
        }
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sanitise_rule() {
        let mut d = vec![1.0, f32::NAN, -2.0, f32::NEG_INFINITY, f32::INFINITY, 3.0];
        assert_eq!(sanitise(&mut d), 4);
        assert_eq!(d, vec![1.0, 0.0, 0.0, 0.0, 3.0, 3.0]);
        let mut d = vec![f32::INFINITY, f32::NAN, -0.0];
        sanitise(&mut d);
        assert!(d.iter().all(|v| *v == 0.0));
    }

    #[test]
    fn huge_values_are_clamped_so_projection_stays_finite() {
        let mut data = vec![1.0f32; 8 * 4 * 3];
        data[0] = f32::MAX;
        data[5] = f32::INFINITY;
        let p = Panorama::new(8, 4, data).unwrap();
        assert_eq!(p.sanitised, 2);
        assert!(p.data.iter().all(|v| *v <= MAX_RADIANCE));
        assert!(envlight::sh::project_equirect(&p.data, 8, 4).is_finite());
    }

    #[test]
    fn decode_rejects_garbage_and_reads_rgbe() {
        assert_eq!(Panorama::decode(b"not an image").unwrap_err().status, Status::InvalidArgument);
        assert!(Panorama::decode(&[]).is_err());
        // A tiny valid Radiance file: 8x4, flat (uncompressed) RGBE pixels of value 1.0.
        let mut bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 8\n".to_vec();
        for _ in 0..32 {
            bytes.extend_from_slice(&[128, 128, 128, 129]);
        }
        let p = Panorama::decode(&bytes).unwrap();
        assert_eq!((p.width, p.height), (8, 4));
        assert!(p.data.iter().all(|v| (*v - 1.0).abs() < 1e-6), "{:?}", &p.data[..3]);
        // Right format, wrong shape: a clear size error.
        let mut bad = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 3 +X 8\n".to_vec();
        bad.extend(std::iter::repeat_n([128u8, 128, 128, 129], 24).flatten());
        assert_eq!(Panorama::decode(&bad).unwrap_err().status, Status::InvalidSize);
    }

    #[test]
    fn rejects_bad_sizes() {
        assert!(Panorama::new(10, 4, vec![0.0; 120]).is_err());
        assert!(Panorama::new(6, 3, vec![0.0; 54]).is_err());
        assert!(Panorama::new(8, 4, vec![0.0; 95]).is_err());
        let e = Panorama::new(12, 4, vec![0.0; 144]).unwrap_err();
        assert_eq!(e.status, Status::InvalidSize);
        assert!(Panorama::new(8, 4, vec![0.0; 96]).is_ok());
    }

    #[test]
    fn bilinear_hits_pixel_centres_and_wraps() {
        let p = Panorama::from_fn(16, 8, |d| [d.x as f32, d.y as f32, d.z as f32]).unwrap();
        for y in 0..8 {
            for x in 0..16 {
                let u = (x as f32 + 0.5) / 16.0;
                let v = (y as f32 + 0.5) / 8.0;
                let s = p.sample_uv(u, v);
                let e = p.pixel(x, y);
                for c in 0..3 {
                    assert!((s[c] - e[c]).abs() < 1e-5);
                }
            }
        }
        // u = 0 lies halfway between the last and the first column.
        let s = p.sample_uv(0.0, 0.5 + 0.5 / 8.0);
        let a = p.pixel(15, 4);
        let b = p.pixel(0, 4);
        for c in 0..3 {
            assert!((s[c] - 0.5 * (a[c] + b[c])).abs() < 1e-5);
        }
    }

    #[test]
    fn fast_atan2_is_accurate() {
        let mut worst = 0.0f32;
        for i in 0..2000 {
            for j in 0..50 {
                let a = i as f32 * 0.00314 - std::f32::consts::PI;
                let r = 0.01 + j as f32 * 0.3;
                let (y, x) = (r * a.sin(), r * a.cos());
                worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 2e-5, "{worst}");
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
        let p =
            Panorama::from_fn(64, 32, |d| [d.x as f32 + 2.0, d.y as f32 + 2.0, d.z as f32 + 2.0]).unwrap();
        for d in sh::fibonacci_sphere(100) {
            let (a, b) = (p.sample_dir(d), p.sample_dir_fast(d * 3.0));
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() < 1e-3, "{d:?}");
            }
        }
    }

    #[test]
    fn direction_sampling_matches_contract() {
        // Centre column is +z, u grows toward +x, top row +y.
        // Values d + 2 (the sanitising rule would zero negative values).
        let p =
            Panorama::from_fn(64, 32, |d| [d.x as f32 + 2.0, d.y as f32 + 2.0, d.z as f32 + 2.0]).unwrap();
        for d in [Vec3::Z, Vec3::X, -Vec3::X, Vec3::new(0.3, 0.5, -0.8).normalize()] {
            let s = Vec3::from(p.sample_dir(d)) - Vec3::splat(2.0);
            assert!((s - d).length() < 0.03, "{d:?} -> {s:?}");
        }
        let (u, v) = dir_to_uv_f32(Vec3::new(0.2, -0.4, 0.7));
        let (u2, v2) = sh::direction_to_equirect(DVec3::new(0.2, -0.4, 0.7));
        assert!((u as f64 - u2).abs() < 1e-6 && (v as f64 - v2).abs() < 1e-6);
    }

    #[test]
    fn downsample_preserves_mean_and_mirror_is_involution() {
        let p = Panorama::from_fn(32, 16, |d| [(d.x + 1.0) as f32, d.y.abs() as f32, 1.0]).unwrap();
        let q = p.downsample(4).unwrap();
        assert_eq!((q.width, q.height), (8, 4));
        let m1: f64 = p.data.iter().map(|v| *v as f64).sum::<f64>() / p.data.len() as f64;
        let m2: f64 = q.data.iter().map(|v| *v as f64).sum::<f64>() / q.data.len() as f64;
        assert!((m1 - m2).abs() < 1e-6);
        assert!(p.downsample(3).is_err());
        assert!(p.downsample(8).is_err()); // 4x2 is too small
        assert_eq!(p.mirror_x().mirror_x(), p);
        let m = p.mirror_x();
        let s = m.sample_dir(Vec3::new(0.6, 0.1, 0.3));
        let t = p.sample_dir(Vec3::new(-0.6, 0.1, 0.3));
        for c in 0..3 {
            assert!((s[c] - t[c]).abs() < 1e-5);
        }
    }

    #[test]
    fn solid_angles_sum_to_4pi() {
        let total: f64 = (0..16).map(|y| row_solid_angle(32, 16, y) * 32.0).sum();
        assert!((total - 4.0 * std::f64::consts::PI).abs() < 1e-12);
    }
}
