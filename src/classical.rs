//! The classical (model-free) estimator: the evaluation baseline and the fallback when ONNX
//! Runtime or the model is unavailable.
//!
//! The frame is treated as what it is: a window onto the environment. Through a pinhole camera
//! (looking along +z, +x right, +y up, image row 0 = top; horizontal field of view `hfov`,
//! vertical field of view from the frame's aspect ratio, square pixels) every pixel sees a small
//! patch of the sphere. The visible part is projected onto SH with each pixel's exact solid
//! angle; the rest of the sphere — everything the camera cannot see — is filled with the
//! frame's mean linear colour:
//!
//! `c_i = Σ_p L_p Y_i(d_p) Ω_p + m · (∫_{S²} Y_i dω − Σ_p Y_i(d_p) Ω_p)`,
//!
//! with `∫_{S²} Y_0 dω = 0.282095 · 4π = 2√π` and 0 for the other basis functions.
//!
//! The solid angle of a pixel spanning `[x0, x1] × [y0, y1]` on the image plane `z = 1` is the
//! closed form `Ω = F(x1, y1) − F(x0, y1) − F(x1, y0) + F(x0, y0)`, `F(x, y) = atan(x·y / √(1 + x² + y²))`,
//! so the visible solid angle sums to the exact solid angle of the view frustum's rectangle.
//! `m` is the plain (unweighted) mean of the frame's linear RGB pixels.
//!
//! It works on a downscaled linear image (at most 64 pixels on the long side, the frame's aspect
//! kept); the per-pixel basis weights `Y_i(d_p) Ω_p` are tabulated once per geometry and cached.

use std::sync::{Arc, Mutex};

use glam::DVec3;

use crate::error::Error;
use crate::frame::Frame;
use crate::probe::geometry::pinhole_pixels;
use crate::sh::{eval_basis_f64, ShCoefficients, DC_SPHERE_INTEGRAL};

/// Default horizontal field of view, degrees.
pub const DEFAULT_HFOV_DEG: f32 = 75.0;
/// Long side of the working image, pixels.
pub const WORK_SIZE: u32 = 64;

/// Checks a horizontal field of view in degrees: finite and in (1, 179).
pub fn validate_hfov(hfov_deg: f32) -> Result<(), Error> {
    if !hfov_deg.is_finite() || hfov_deg <= 1.0 || hfov_deg >= 179.0 {
        return Err(Error::invalid_argument(format!(
            "hfov_deg is {hfov_deg}; must be a finite angle between 1 and 179 degrees"
        )));
    }
    Ok(())
}

/// The working-image size for a frame of this aspect (width / height).
pub fn work_size(width: u32, height: u32) -> (u32, u32) {
    let (w, h) = (width.max(1) as f64, height.max(1) as f64);
    let long = WORK_SIZE as f64;
    if w >= h {
        (WORK_SIZE, ((long * h / w).round() as u32).clamp(4, WORK_SIZE))
    } else {
        (((long * w / h).round() as u32).clamp(4, WORK_SIZE), WORK_SIZE)
    }
}

/// Per-pixel basis weights `Y_i(d_p) Ω_p` of one camera geometry.
#[derive(Debug)]
pub struct ProjectionTable {
    pub width: u32,
    pub height: u32,
    pub hfov_deg: f32,
    /// `width × height` rows of 9 weights, row-major from the top row.
    weights: Vec<[f64; 9]>,
    /// `∫_{S²} Y_i − Σ_p Y_i(d_p) Ω_p`: the basis integrals over the unseen part of the sphere.
    unseen: [f64; 9],
}

impl ProjectionTable {
    /// Tabulates the geometry (`hfov_deg` must satisfy [`validate_hfov`]).
    pub fn new(width: u32, height: u32, hfov_deg: f32) -> Self {
        let (w, h) = (width.max(1) as usize, height.max(1) as usize);
        let mut weights = Vec::with_capacity(w * h);
        let mut visible = [0.0f64; 9];
        for (d, omega) in pinhole_pixels(width, height, hfov_deg) {
            let y = eval_basis_f64(d);
            let wts: [f64; 9] = std::array::from_fn(|i| y[i] * omega);
            for i in 0..9 {
                visible[i] += wts[i];
            }
            weights.push(wts);
        }
        let mut unseen = visible.map(|v| -v);
        unseen[0] += DC_SPHERE_INTEGRAL;
        ProjectionTable { width: w as u32, height: h as u32, hfov_deg, weights, unseen }
    }

    /// Total solid angle the camera sees (steradians).
    pub fn visible_solid_angle(&self) -> f64 {
        (DC_SPHERE_INTEGRAL - self.unseen[0]) / eval_basis_f64(DVec3::Z)[0]
    }

    /// Projects a linear RGB image (HWC, `width × height`, row 0 = top) of this geometry.
    ///
    /// # Panics
    /// If `rgb.len() != 3 × width × height` (a programming error).
    pub fn project(&self, rgb: &[f32]) -> ShCoefficients {
        assert_eq!(rgb.len(), 3 * self.weights.len(), "image size does not match the projection table");
        let mut acc = [[0.0f64; 9]; 3];
        let mut mean = [0.0f64; 3];
        for (p, w) in rgb.chunks_exact(3).zip(&self.weights) {
            for c in 0..3 {
                // Non-finite pixels cannot come from 8-bit frames; guard anyway for float callers.
                let v = if p[c].is_finite() { p[c] as f64 } else { 0.0 };
                mean[c] += v;
                for i in 0..9 {
                    acc[c][i] += v * w[i];
                }
            }
        }
        let n = self.weights.len() as f64;
        let mut out = ShCoefficients::zero();
        for ((o, a), m) in out.rgb.iter_mut().zip(&acc).zip(mean) {
            let m = m / n;
            for ((o, a), u) in o.iter_mut().zip(a).zip(&self.unseen) {
                *o = (a + m * u) as f32;
            }
        }
        out
    }
}

/// The classical estimator for one field of view; caches the projection table.
#[derive(Debug)]
pub struct ClassicalEstimator {
    hfov_deg: f32,
    table: Mutex<Option<Arc<ProjectionTable>>>,
}

impl ClassicalEstimator {
    pub fn new(hfov_deg: f32) -> Result<Self, Error> {
        validate_hfov(hfov_deg)?;
        Ok(ClassicalEstimator { hfov_deg, table: Mutex::new(None) })
    }

    pub fn hfov_deg(&self) -> f32 {
        self.hfov_deg
    }

    /// The (cached) table for a working image of `width × height`.
    pub fn table(&self, width: u32, height: u32) -> Arc<ProjectionTable> {
        let mut slot = self.table.lock().unwrap_or_else(|e| e.into_inner());
        match slot.as_ref() {
            Some(t) if t.width == width && t.height == height => t.clone(),
            _ => {
                let t = Arc::new(ProjectionTable::new(width, height, self.hfov_deg));
                *slot = Some(t.clone());
                t
            }
        }
    }

    /// Camera-space radiance SH27 of a frame.
    pub fn estimate(&self, frame: &Frame<'_>) -> ShCoefficients {
        let (w, h) = work_size(frame.width(), frame.height());
        let rgb = frame.to_linear_rgb(w, h);
        self.table(w, h).project(&rgb)
    }

    /// Camera-space radiance SH27 of a linear RGB image (HWC, row 0 = top) of any size; the
    /// image is used as given (no resize), its aspect fixes the vertical field of view.
    pub fn estimate_linear(&self, rgb: &[f32], width: u32, height: u32) -> Result<ShCoefficients, Error> {
        if width == 0 || height == 0 || rgb.len() != 3 * width as usize * height as usize {
            return Err(Error::invalid_size(format!(
                "linear image of {} floats does not match {width}x{height}x3",
                rgb.len()
            )));
        }
        Ok(self.table(width, height).project(rgb))
    }
}

/// One-shot convenience: the classical estimate of `frame` with field of view `hfov_deg`.
pub fn estimate(frame: &Frame<'_>, hfov_deg: f32) -> Result<ShCoefficients, Error> {
    Ok(ClassicalEstimator::new(hfov_deg)?.estimate(frame))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Status;
    use crate::sh;

    fn frustum_solid_angle(hfov_deg: f64, aspect: f64) -> f64 {
        // Solid angle of a rectangle [-a, a] x [-b, b] at distance 1: 4 atan(ab / sqrt(1+a²+b²)).
        let a = (hfov_deg.to_radians() / 2.0).tan();
        let b = a / aspect;
        4.0 * (a * b / (1.0 + a * a + b * b).sqrt()).atan()
    }

    #[test]
    fn visible_solid_angle_is_the_frustum() {
        for (w, h, hfov) in [(64, 48, 75.0), (64, 36, 90.0), (30, 64, 40.0)] {
            let t = ProjectionTable::new(w, h, hfov);
            let want = frustum_solid_angle(hfov as f64, w as f64 / h as f64);
            assert!(
                (t.visible_solid_angle() - want).abs() < 1e-12,
                "{w}x{h}: {} vs {want}",
                t.visible_solid_angle()
            );
        }
    }

    #[test]
    fn uniform_frame_gives_uniform_environment() {
        // A uniform frame of linear value v: the whole sphere is v, so c_0 = v·2√π, rest 0.
        let t = ProjectionTable::new(64, 48, 75.0);
        let v = [0.25f32, 0.5, 1.0];
        let rgb: Vec<f32> = (0..64 * 48).flat_map(|_| v).collect();
        let sh = t.project(&rgb);
        for (ch, v) in sh.rgb.iter().zip(v) {
            assert!((ch[0] as f64 - v as f64 * DC_SPHERE_INTEGRAL).abs() < 1e-5);
            for (i, x) in ch.iter().enumerate().skip(1) {
                assert!(x.abs() < 1e-6, "i{i} {x}");
            }
        }
    }

    #[test]
    fn bright_top_half_points_up_and_forward() {
        // Top half of the frame bright, bottom black: the light is above and in front, so the
        // y and z band-1 coefficients are positive and x is zero by symmetry.
        let (w, h) = (64u32, 48u32);
        let mut rgb = vec![0.0f32; (w * h * 3) as usize];
        for r in 0..h / 2 {
            for c in 0..w {
                rgb[((r * w + c) * 3) as usize..][..3].fill(1.0);
            }
        }
        let sh = ProjectionTable::new(w, h, 75.0).project(&rgb);
        assert!(sh.rgb[0][1] > 0.05, "y {}", sh.rgb[0][1]);
        assert!(sh.rgb[0][2] > 0.0, "z {}", sh.rgb[0][2]);
        assert!(sh.rgb[0][3].abs() < 1e-6, "x {}", sh.rgb[0][3]);
        let (light, _) = sh::dominant_light(&sh);
        assert!(light.direction.y > 0.5, "{:?}", light.direction);
    }

    #[test]
    fn visible_projection_matches_a_brute_force_integral() {
        // One bright pixel at (col, row): its coefficients minus the mean fill equal
        // (L - m) * Y_i(d) * Ω for that pixel; check Ω against a fine Riemann sum.
        let t = ProjectionTable::new(8, 6, 60.0);
        let half_w = (30f64).to_radians().tan();
        let px = 2.0 * half_w / 8.0;
        let (c, r) = (6usize, 1usize);
        let (x0, y1) = (-half_w + c as f64 * px, 3.0 * px - r as f64 * px);
        let n = 400;
        let mut omega = 0.0;
        for j in 0..n {
            for i in 0..n {
                let x = x0 + (i as f64 + 0.5) * px / n as f64;
                let y = y1 - (j as f64 + 0.5) * px / n as f64;
                omega += (px / n as f64).powi(2) / (1.0 + x * x + y * y).powf(1.5);
            }
        }
        let w0 = t.weights[r * 8 + c][0] / eval_basis_f64(DVec3::Z)[0];
        assert!((w0 - omega).abs() < 1e-7 * omega.max(1.0), "{w0} vs {omega}");
    }

    #[test]
    fn rejects_bad_fov_and_sizes() {
        for bad in [f32::NAN, f32::INFINITY, 0.0, 1.0, 179.0, 200.0, -75.0] {
            assert_eq!(ClassicalEstimator::new(bad).unwrap_err().status, Status::InvalidArgument);
        }
        let e = ClassicalEstimator::new(75.0).unwrap();
        assert_eq!(e.estimate_linear(&[0.0; 5], 2, 1).unwrap_err().status, Status::InvalidSize);
        assert_eq!(work_size(1920, 1080), (64, 36));
        assert_eq!(work_size(256, 192), (64, 48));
        assert_eq!(work_size(16, 8192), (4, 64));
    }

    #[test]
    fn frame_path_is_consistent() {
        let buf = vec![255u8; 256 * 192 * 4];
        let fr = Frame::rgba_tight(&buf, 256, 192).unwrap();
        let sh = estimate(&fr, 75.0).unwrap();
        assert!((sh.rgb[1][0] as f64 - DC_SPHERE_INTEGRAL).abs() < 1e-5);
    }
}
