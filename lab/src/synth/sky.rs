//! Daylight: the Preetham clear sky, the CIE overcast sky, a procedural cloud layer, and the
//! sun as a disc of physically derived illuminance.
//!
//! * **Clear sky**: A. J. Preetham, P. Shirley, B. Smits, "A Practical Analytic Model for
//!   Daylight" (SIGGRAPH 1999): the Perez distribution
//!   `F(θ, γ) = (1 + A e^{B/cos θ})(1 + C e^{Dγ} + E cos² γ)` for luminance Y and chromaticity x, y with turbidity-dependent coefficients
//!   (their appendix A.2), zenith luminance `Y_z = (4.0453 T − 4.9710) tan χ − 0.2155 T + 2.4192`
//!   kcd/m², `χ = (4/9 − T/120)(π − 2θ_s)`, and the zenith-chromaticity polynomials. Values are
//!   converted xyY → XYZ → linear sRGB and are in cd/m² (1.0 = 1 nit in the luminance channel).
//! * **Sun**: extraterrestrial luminous solar constant 128 klx, attenuated per channel by
//!   Rayleigh (`τ_R(λ) = 0.008569 λ⁻⁴ (1 + 0.0113 λ⁻² + 0.00013 λ⁻⁴)`, λ in µm) and Ångström
//!   aerosol (`τ_A = β λ^{−1.3}`, `β = 0.04608 T − 0.04586` as in Preetham) optical depths along
//!   the Kasten–Young air mass, evaluated at 650 / 550 / 450 nm for R / G / B. The colour above
//!   the atmosphere is a 5778 K black body. This is a three-wavelength simplification of
//!   Preetham's spectral sun; it gives 80–100 klx of direct normal illuminance for a clear high
//!   sun and the familiar reddening near the horizon.
//! * **Overcast**: the CIE standard overcast sky `L(θ) = L_z (1 + 2 cos θ)/3`; horizontal
//!   illuminance `E_h = 7π L_z / 9`. The sun is hidden.
//! * **Clouds** (partly cloudy weather): an fBm coverage mask on a cloud plane; cloud radiance is
//!   that of a diffuse layer of albedo ρ_c lit by the sun and the sky; the sun is dimmed by the
//!   mask at its own direction.
use glam::Vec3;
use serde::Serialize;

use super::colour::{blackbody_rgb, xyz_to_linear_srgb};
use super::noise::fbm2;

/// Angular radius of the sun (0.2666°, mean).
pub const SUN_ANGULAR_RADIUS: f32 = 0.004_653;
/// Illuminance of the sun outside the atmosphere, lux.
pub const SOLAR_ILLUMINANCE_LUX: f64 = 128_000.0;

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Weather {
    Clear,
    PartlyCloudy,
    Overcast,
    /// No sky at all (tests: a lone sun over a black ground).
    Black,
}

/// A sky dome with its sun. `sun_dir` points toward the sun (+y up).
#[derive(Clone, Debug, Serialize)]
pub struct Sky {
    pub weather: Weather,
    pub turbidity: f32,
    pub sun_dir: [f32; 3],
    /// Illuminance of the sun on a plane facing it, per channel (lux × colour), before clouds.
    pub sun_illuminance: [f32; 3],
    /// Overcast: zenith luminance (cd/m²) and colour.
    pub overcast_zenith: f32,
    pub overcast_colour: [f32; 3],
    /// Partly cloudy: coverage in [0, 1], cloud albedo, noise seed and scale.
    pub cloud_cover: f32,
    pub cloud_albedo: f32,
    pub cloud_seed: u32,
    pub cloud_scale: f32,
    /// Filled by [`Sky::finish`]: the cloud radiance (sun + sky on a diffuse layer).
    pub cloud_radiance: [f32; 3],
    #[serde(skip)]
    perez: Option<Perez>,
}

#[derive(Clone, Debug)]
struct Perez {
    coeffs: [[f64; 5]; 3], // Y, x, y
    zenith: [f64; 3],      // Y (cd/m²), x, y
    theta_s: f64,
}

fn perez_f(c: &[f64; 5], cos_theta: f64, gamma: f64) -> f64 {
    let [a, b, cc, d, e] = *c;
    (1.0 + a * (b / cos_theta.max(0.01)).exp()) * (1.0 + cc * (d * gamma).exp() + e * gamma.cos().powi(2))
}

impl Perez {
    fn new(turbidity: f64, sun_dir: Vec3) -> Perez {
        let t = turbidity;
        let theta_s = (sun_dir.y.clamp(-1.0, 1.0) as f64).acos();
        let coeffs = [
            [
                0.1787 * t - 1.4630,
                -0.3554 * t + 0.4275,
                -0.0227 * t + 5.3251,
                0.1206 * t - 2.5771,
                -0.0670 * t + 0.3703,
            ],
            [
                -0.0193 * t - 0.2592,
                -0.0665 * t + 0.0008,
                -0.0004 * t + 0.2125,
                -0.0641 * t - 0.8989,
                -0.0033 * t + 0.0452,
            ],
            [
                -0.0167 * t - 0.2608,
                -0.0950 * t + 0.0092,
                -0.0079 * t + 0.2102,
                -0.0441 * t - 1.6537,
                -0.0109 * t + 0.0529,
            ],
        ];
        let chi = (4.0 / 9.0 - t / 120.0) * (std::f64::consts::PI - 2.0 * theta_s);
        let yz = ((4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192).max(0.0) * 1000.0;
        let th = [theta_s.powi(3), theta_s.powi(2), theta_s, 1.0];
        let poly = |m: [[f64; 4]; 3]| {
            let tt = [t * t, t, 1.0];
            (0..3).map(|i| tt[i] * (0..4).map(|j| m[i][j] * th[j]).sum::<f64>()).sum::<f64>()
        };
        let xz = poly([
            [0.00166, -0.00375, 0.00209, 0.0],
            [-0.02903, 0.06377, -0.03202, 0.00394],
            [0.11693, -0.21196, 0.06052, 0.25886],
        ]);
        let yz_c = poly([
            [0.00275, -0.00610, 0.00317, 0.0],
            [-0.04214, 0.08970, -0.04153, 0.00516],
            [0.15346, -0.26756, 0.06670, 0.26688],
        ]);
        Perez { coeffs, zenith: [yz, xz, yz_c], theta_s }
    }

    fn radiance(&self, d: Vec3, sun: Vec3) -> [f32; 3] {
        let cos_theta = d.y.max(0.0) as f64;
        let gamma = (d.dot(sun).clamp(-1.0, 1.0) as f64).acos();
        let v = |k: usize| {
            self.zenith[k] * perez_f(&self.coeffs[k], cos_theta, gamma)
                / perez_f(&self.coeffs[k], 1.0, self.theta_s)
        };
        let (yl, x, y) = (v(0).max(0.0), v(1), v(2));
        if y <= 1e-6 {
            return [0.0; 3];
        }
        let xyz = [x * yl / y, yl, (1.0 - x - y) * yl / y];
        xyz_to_linear_srgb(xyz).map(|c| c.max(0.0) as f32)
    }
}

/// Kasten & Young (1989) relative optical air mass for a sun at `elevation` radians.
pub fn air_mass(elevation: f64) -> f64 {
    let z = std::f64::consts::FRAC_PI_2 - elevation.max(0.0);
    1.0 / (z.cos() + 0.50572 * (96.07995 - z.to_degrees()).powf(-1.6364))
}

/// Direct normal illuminance of the sun through an atmosphere of turbidity `t`, per channel.
pub fn sun_illuminance(elevation: f64, turbidity: f64) -> [f32; 3] {
    let m = air_mass(elevation);
    let beta = (0.04608 * turbidity - 0.04586).max(0.0);
    let colour = blackbody_rgb(5778.0);
    let mut out = [0.0f32; 3];
    for (k, lambda) in [0.65f64, 0.55, 0.45].into_iter().enumerate() {
        let l2 = lambda * lambda;
        let tau_r = 0.008569 / (l2 * l2) * (1.0 + 0.0113 / l2 + 0.00013 / (l2 * l2));
        let tau_a = beta * lambda.powf(-1.3);
        out[k] = (SOLAR_ILLUMINANCE_LUX * colour[k] as f64 * (-m * (tau_r + tau_a)).exp()) as f32;
    }
    out
}

impl Sky {
    /// A sky of `weather` with the sun at `sun_dir` (normalised here). Call [`Sky::finish`]
    /// after changing cloud parameters.
    pub fn new(weather: Weather, turbidity: f32, sun_dir: Vec3) -> Sky {
        let s = sun_dir.normalize();
        let elevation = (s.y as f64).asin();
        let sun = match weather {
            Weather::Overcast => [0.0; 3],
            _ if elevation <= 0.0 => [0.0; 3],
            _ => sun_illuminance(elevation, turbidity as f64),
        };
        let mut sky = Sky {
            weather,
            turbidity,
            sun_dir: s.to_array(),
            sun_illuminance: sun,
            overcast_zenith: 0.0,
            overcast_colour: blackbody_rgb(7000.0),
            cloud_cover: 0.0,
            cloud_albedo: 0.7,
            cloud_seed: 0,
            cloud_scale: 0.6,
            cloud_radiance: [0.0; 3],
            perez: matches!(weather, Weather::Clear | Weather::PartlyCloudy)
                .then(|| Perez::new(turbidity as f64, s)),
        };
        sky.finish();
        sky
    }

    /// An overcast sky with horizontal illuminance `e_h` lux.
    pub fn overcast(e_h: f32) -> Sky {
        let mut s = Sky::new(Weather::Overcast, 3.0, Vec3::Y);
        s.overcast_zenith = e_h * 9.0 / (7.0 * std::f32::consts::PI);
        s
    }

    /// Recomputes derived values (cloud radiance) after parameters changed.
    pub fn finish(&mut self) {
        if self.weather == Weather::PartlyCloudy {
            let s = Vec3::from_array(self.sun_dir);
            let clear = self.clear_horizontal_illuminance();
            let e = (0..3).map(|k| self.sun_illuminance[k] * s.y.max(0.0) + clear[k]);
            let e: Vec<f32> = e.collect();
            self.cloud_radiance = [0, 1, 2].map(|k| self.cloud_albedo * e[k] / std::f32::consts::PI);
        }
    }

    fn sun(&self) -> Vec3 {
        Vec3::from_array(self.sun_dir)
    }

    /// Cloud coverage in [0, 1] in direction `d` (0 without clouds or below the horizon).
    pub fn cloud_mask(&self, d: Vec3) -> f32 {
        if self.weather != Weather::PartlyCloudy || d.y <= 0.0 {
            return 0.0;
        }
        // Project onto a cloud plane one unit up; fade toward the horizon where it is far away.
        let y = d.y.max(0.02);
        let (px, pz) = (d.x / y * self.cloud_scale, d.z / y * self.cloud_scale);
        let n = fbm2(px, pz, self.cloud_seed, 5);
        let c = self.cloud_cover;
        let m = ((n - (1.0 - c)) / 0.15 + 0.5).clamp(0.0, 1.0);
        m * m * (3.0 - 2.0 * m)
    }

    /// Fraction of the sun's disc left after clouds.
    pub fn sun_transmittance(&self) -> f32 {
        1.0 - 0.97 * self.cloud_mask(self.sun())
    }

    /// Effective sun illuminance (after clouds), per channel.
    pub fn effective_sun(&self) -> [f32; 3] {
        let t = self.sun_transmittance();
        self.sun_illuminance.map(|v| v * t)
    }

    fn clear_radiance(&self, d: Vec3) -> [f32; 3] {
        match (&self.perez, self.weather) {
            (Some(p), _) => p.radiance(d, self.sun()),
            (None, Weather::Overcast) => {
                let l = self.overcast_zenith * (1.0 + 2.0 * d.y.max(0.0)) / 3.0;
                self.overcast_colour.map(|c| c * l)
            }
            _ => [0.0; 3],
        }
    }

    /// Sky radiance (cd/m²) in direction `d` of the upper hemisphere, sun disc excluded; 0 below
    /// the horizon (the ground is the scene's business).
    pub fn radiance(&self, d: Vec3) -> [f32; 3] {
        if d.y <= 0.0 {
            return [0.0; 3];
        }
        let c = self.clear_radiance(d);
        let m = self.cloud_mask(d);
        if m <= 0.0 {
            return c;
        }
        // Clouds: brighter toward the sun (forward scattering), shaded by a second noise octave.
        let fwd = 0.75 + 0.5 * d.dot(self.sun()).max(0.0).powi(8);
        [0, 1, 2].map(|k| c[k] * (1.0 - m) + m * self.cloud_radiance[k] * fwd)
    }

    fn clear_horizontal_illuminance(&self) -> [f32; 3] {
        hemisphere_integral(|d| self.clear_radiance(d), Vec3::Y, 48)
    }

    /// Sky irradiance on a plane with normal `n` from the sky's part of its hemisphere (sun
    /// excluded), by midpoint quadrature on a `res`×`4 res` grid of the upper hemisphere.
    pub fn irradiance(&self, n: Vec3, res: usize) -> [f32; 3] {
        hemisphere_integral(|d| self.radiance(d), n, res)
    }
}

/// `∫_{d.y > 0} f(d) max(0, n·d) dω` by midpoint quadrature in (elevation, azimuth).
fn hemisphere_integral(f: impl Fn(Vec3) -> [f32; 3], n: Vec3, res: usize) -> [f32; 3] {
    let (rows, cols) = (res, 4 * res);
    let mut acc = [0.0f64; 3];
    for i in 0..rows {
        let e0 = i as f64 / rows as f64 * std::f64::consts::FRAC_PI_2;
        let e1 = (i + 1) as f64 / rows as f64 * std::f64::consts::FRAC_PI_2;
        let dw = (e1.sin() - e0.sin()) * std::f64::consts::TAU / cols as f64;
        let e = 0.5 * (e0 + e1);
        for j in 0..cols {
            let a = (j as f64 + 0.5) / cols as f64 * std::f64::consts::TAU;
            let d = Vec3::new((e.cos() * a.sin()) as f32, e.sin() as f32, (e.cos() * a.cos()) as f32);
            let c = n.dot(d).max(0.0) as f64;
            if c > 0.0 {
                let l = f(d);
                for k in 0..3 {
                    acc[k] += l[k] as f64 * c * dw;
                }
            }
        }
    }
    acc.map(|v| v as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use envlight::colour::luminance;

    #[test]
    fn clear_sky_has_plausible_daylight_levels() {
        let s = Sky::new(Weather::Clear, 2.5, Vec3::new(0.3, 0.8, 0.2));
        let sun = luminance(s.sun_illuminance);
        assert!((70_000.0..110_000.0).contains(&sun), "direct normal {sun} lx");
        let sky = luminance(s.irradiance(Vec3::Y, 32));
        assert!((5_000.0..40_000.0).contains(&sky), "sky on horizontal {sky} lx");
        // Brighter near the sun than opposite it; the low sun is redder than the high sun.
        let toward = luminance(s.radiance(Vec3::new(0.35, 0.75, 0.25).normalize()));
        let away = luminance(s.radiance(Vec3::new(-0.3, 0.5, -0.2).normalize()));
        assert!(toward > away);
        let low = sun_illuminance(3f64.to_radians(), 3.0);
        let high = sun_illuminance(60f64.to_radians(), 3.0);
        assert!(low[0] / low[2] > high[0] / high[2]);
    }

    #[test]
    fn overcast_sky_integrates_to_its_horizontal_illuminance() {
        let s = Sky::overcast(10_000.0);
        let e = luminance(s.irradiance(Vec3::Y, 64));
        assert!((e - 10_000.0).abs() < 10.0, "{e}");
        assert_eq!(s.sun_illuminance, [0.0; 3]);
    }
}
