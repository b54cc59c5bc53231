//! What a view is: the ranges its parameters are drawn from ([`ViewConfig`]), the parameters
//! themselves ([`ViewParams`], recorded in the manifest), the camera rotation they define, and
//! how they are drawn ([`sample_view`]).
use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

use super::emitters::MAX_EMITTERS;
use crate::random::{fnv1a64, splitmix64, Rng};
use envlight::colour::luminance;
use envlight::error::Error;

/// Ranges the view parameters are drawn from.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ViewConfig {
    /// Pitch ~ U[−r, r] degrees (30 by default; the paper uses 15).
    pub pitch_range_deg: f32,
    /// Roll ~ U[−r, r] degrees.
    pub roll_range_deg: f32,
    pub hfov_min_deg: f32,
    pub hfov_max_deg: f32,
    /// Largest camera translation inside the unit sphere (0 disables).
    pub translation_max: f32,
    /// Probability that a view is translated at all (the others use the exact rotation path).
    pub translation_prob: f32,
    /// Probability of the horizontal-mirror augmentation.
    pub mirror_prob: f32,
    /// Colour-cast strength c: gains ~ U[1−c, 1+c] per channel, normalised to unit luminance.
    pub color_cast: f32,
    pub target_min: f32,
    pub target_max: f32,
    /// Camera response / noise / blur / JPEG variation.
    pub robustness: bool,
    /// S×S supersampling per pixel.
    pub supersample: usize,
    /// Exposure error e in EV: after auto-exposure, k ← k·2^u with u ~ U[−e, e] (0 = off).
    #[serde(default)]
    pub exposure_ev: f32,
    /// Probability that each detected emitter of a view gets a light-edit gain (0 = off).
    #[serde(default)]
    pub light_edit_prob: f32,
    /// Light-edit strength s ≥ 1: an edited emitter's luminance gain is log-uniform in [1/s, s].
    #[serde(default = "default_light_edit_scale")]
    pub light_edit_scale: f32,
    /// Light-edit tint τ: per-channel factors U[1−τ, 1+τ], normalised to unit luminance.
    #[serde(default = "default_light_edit_tint")]
    pub light_edit_tint: f32,
}

fn default_light_edit_scale() -> f32 {
    2.0
}

fn default_light_edit_tint() -> f32 {
    0.15
}

impl Default for ViewConfig {
    fn default() -> Self {
        ViewConfig {
            pitch_range_deg: 30.0,
            roll_range_deg: 5.0,
            hfov_min_deg: 60.0,
            hfov_max_deg: 100.0,
            translation_max: 0.3,
            translation_prob: 0.5,
            mirror_prob: 0.5,
            color_cast: 0.2,
            target_min: 0.1,
            target_max: 0.3,
            robustness: false,
            supersample: 2,
            exposure_ev: 0.0,
            light_edit_prob: 0.0,
            light_edit_scale: default_light_edit_scale(),
            light_edit_tint: default_light_edit_tint(),
        }
    }
}

impl ViewConfig {
    /// Pure rotations, no augmentation: the setting for ground-truth checks.
    pub fn plain() -> Self {
        ViewConfig {
            translation_max: 0.0,
            translation_prob: 0.0,
            mirror_prob: 0.0,
            color_cast: 0.0,
            ..ViewConfig::default()
        }
    }

    pub fn validate(&self) -> Result<(), Error> {
        let finite = [
            self.pitch_range_deg,
            self.roll_range_deg,
            self.hfov_min_deg,
            self.hfov_max_deg,
            self.translation_max,
            self.translation_prob,
            self.mirror_prob,
            self.color_cast,
            self.target_min,
            self.target_max,
            self.exposure_ev,
            self.light_edit_prob,
            self.light_edit_scale,
            self.light_edit_tint,
        ];
        if finite.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid_argument("view configuration has a non-finite value"));
        }
        if !(0.0..=89.0).contains(&self.pitch_range_deg) || !(0.0..=90.0).contains(&self.roll_range_deg) {
            return Err(Error::invalid_argument(
                "pitch range must be in [0, 89] and roll range in [0, 90] degrees",
            ));
        }
        if !(self.hfov_min_deg > 1.0 && self.hfov_min_deg <= self.hfov_max_deg && self.hfov_max_deg < 170.0) {
            return Err(Error::invalid_argument("hfov range must satisfy 1 < min <= max < 170 degrees"));
        }
        if !(0.0..=0.9).contains(&self.translation_max) {
            return Err(Error::invalid_argument("translation must be in [0, 0.9] (inside the unit sphere)"));
        }
        for (p, name) in
            [(self.translation_prob, "translation probability"), (self.mirror_prob, "mirror probability")]
        {
            if !(0.0..=1.0).contains(&p) {
                return Err(Error::invalid_argument(format!("{name} must be in [0, 1]")));
            }
        }
        if !(0.0..=0.9).contains(&self.color_cast) {
            return Err(Error::invalid_argument("colour cast must be in [0, 0.9]"));
        }
        if !(self.target_min > 0.0 && self.target_min <= self.target_max && self.target_max <= 1.0) {
            return Err(Error::invalid_argument("exposure target range must satisfy 0 < min <= max <= 1"));
        }
        if !(1..=8).contains(&self.supersample) {
            return Err(Error::invalid_argument("supersample must be in 1..=8"));
        }
        if !(0.0..=8.0).contains(&self.exposure_ev) {
            return Err(Error::invalid_argument("exposure error must be in [0, 8] EV"));
        }
        if !(0.0..=1.0).contains(&self.light_edit_prob) {
            return Err(Error::invalid_argument("light-edit probability must be in [0, 1]"));
        }
        if !(1.0..=100.0).contains(&self.light_edit_scale) {
            return Err(Error::invalid_argument("light-edit scale must be in [1, 100] (gains in [1/s, s])"));
        }
        if !(0.0..=0.9).contains(&self.light_edit_tint) {
            return Err(Error::invalid_argument("light-edit tint must be in [0, 0.9]"));
        }
        Ok(())
    }
}

/// Everything that determines one view (recorded in the manifest).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ViewParams {
    /// Index of the view within its split's shard files.
    pub index: usize,
    pub split: String,
    pub panorama: String,
    /// Number of this view among its panorama's views (part of the RNG seed).
    pub view: usize,
    pub yaw_deg: f32,
    pub pitch_deg: f32,
    pub roll_deg: f32,
    pub hfov_deg: f32,
    /// Camera position inside the unit sphere, world (panorama) frame.
    pub translation: [f32; 3],
    /// Exposure k (set by auto-exposure when the view is rendered).
    pub exposure: f32,
    pub target_median: f32,
    /// Median luminance of the view before exposure (k = target / median).
    pub median_luminance: f32,
    pub mirror: bool,
    pub color_cast: [f32; 3],
    /// Pure-gamma response exponent; 0 means the sRGB curve.
    pub gamma: f32,
    /// Sensor noise: sigma² = a·x + b² in linear units (0, 0 = none).
    pub noise: [f32; 2],
    /// Gaussian blur sigma in pixels (0 = none).
    pub blur_sigma: f32,
    /// JPEG quality (0 = not compressed).
    pub jpeg_quality: u8,
    /// Exposure error in EV applied after auto-exposure: `exposure = 2^exposure_ev · target /
    /// median` (0 = none).
    #[serde(default)]
    pub exposure_ev: f32,
    /// RGB gain of each emitter of the panorama (in [`PreparedPanorama::emitters`] order;
    /// `[1, 1, 1]` = unedited). Empty when no emitter is edited.
    #[serde(default)]
    pub light_gains: Vec<[f32; 3]>,
}

impl ViewParams {
    pub fn meta_row(&self) -> [f32; 8] {
        [
            self.yaw_deg,
            self.pitch_deg,
            self.roll_deg,
            self.hfov_deg,
            self.exposure,
            self.target_median,
            if self.mirror { 1.0 } else { 0.0 },
            self.gamma,
        ]
    }

    /// A plain pose (no translation, no augmentation, sRGB, exposure given).
    pub fn pose(yaw_deg: f32, pitch_deg: f32, roll_deg: f32, hfov_deg: f32) -> Self {
        ViewParams {
            index: 0,
            split: String::new(),
            panorama: String::new(),
            view: 0,
            yaw_deg,
            pitch_deg,
            roll_deg,
            hfov_deg,
            translation: [0.0; 3],
            exposure: 1.0,
            target_median: 0.18,
            median_luminance: 0.0,
            mirror: false,
            color_cast: [1.0; 3],
            gamma: 0.0,
            noise: [0.0; 2],
            blur_sigma: 0.0,
            jpeg_quality: 0,
            exposure_ev: 0.0,
            light_gains: Vec::new(),
        }
    }

    pub fn translated(&self) -> bool {
        self.translation != [0.0; 3]
    }

    pub fn rotation(&self) -> Quat {
        camera_rotation(self.yaw_deg, self.pitch_deg, self.roll_deg)
    }
}

/// Camera-to-world rotation: yaw about +y, then pitch about the camera's +x (positive looks
/// up), then roll about the camera's +z. Intrinsic order, so `R = R_y(yaw) R_x(−pitch) R_z(roll)`.
pub fn camera_rotation(yaw_deg: f32, pitch_deg: f32, roll_deg: f32) -> Quat {
    Quat::from_rotation_y(yaw_deg.to_radians())
        * Quat::from_rotation_x(-pitch_deg.to_radians())
        * Quat::from_rotation_z(roll_deg.to_radians())
}

/// The seed of view number `view` of `panorama`: a hash of the run's seed, the file name and
/// the view number only, so a view's draws do not depend on the other panoramas or threads.
pub(super) fn view_seed(seed: u64, panorama: &str, view: usize) -> u64 {
    splitmix64(splitmix64(seed ^ fnv1a64(panorama)) ^ splitmix64(view as u64 ^ 0x5eed))
}

/// Draws the parameters of view number `view` of `panorama` (exposure is set at render time).
/// Geometry and augmentation draws use stream 0, robustness draws stream 1, so toggling
/// `robustness` does not change the poses. `light_gains` has [`MAX_EMITTERS`] slots when any is
/// edited (the panorama's emitters are not known here); [`super::render_view`] keeps those of the
/// panorama's emitters.
pub fn sample_view(cfg: &ViewConfig, seed: u64, panorama: &str, view: usize) -> ViewParams {
    let s = view_seed(seed, panorama, view);
    let mut r = Rng::new(s, 0);
    let mut p = ViewParams::pose(0.0, 0.0, 0.0, 0.0);
    p.panorama = panorama.to_string();
    p.view = view;
    p.yaw_deg = r.uniform(-180.0, 180.0);
    p.pitch_deg = r.uniform(-cfg.pitch_range_deg, cfg.pitch_range_deg);
    p.roll_deg = r.uniform(-cfg.roll_range_deg, cfg.roll_range_deg);
    p.hfov_deg = r.uniform(cfg.hfov_min_deg, cfg.hfov_max_deg);
    // Translation: horizontal-ish (vertical component at most 0.25 of the horizontal one).
    let translate = r.chance(cfg.translation_prob);
    let radius = r.uniform(0.0, cfg.translation_max);
    let azimuth = r.uniform(0.0, std::f32::consts::TAU);
    let vertical = r.uniform(-0.25, 0.25);
    if translate && radius > 0.0 {
        let dir = Vec3::new(azimuth.cos(), vertical, azimuth.sin()).normalize();
        p.translation = (dir * radius).to_array();
    }
    p.mirror = r.chance(cfg.mirror_prob);
    let mut g = [0.0f32; 3];
    for gc in g.iter_mut() {
        *gc = r.uniform(1.0 - cfg.color_cast, 1.0 + cfg.color_cast);
    }
    let lum = luminance(g);
    p.color_cast = g.map(|v| v / lum);
    p.target_median = r.uniform(cfg.target_min, cfg.target_max);
    // Draws added later come after all of the above (and are made whether or not their
    // feature is on), so the existing parameters keep their values for the same seed.
    let ev = r.uniform(-cfg.exposure_ev, cfg.exposure_ev);
    if cfg.exposure_ev > 0.0 {
        p.exposure_ev = ev;
    }
    // One slot per possible emitter; `render_view` trims them to the panorama's emitters.
    let ln_s = cfg.light_edit_scale.max(1.0).ln();
    let mut gains = [[1.0f32; 3]; MAX_EMITTERS];
    for g in gains.iter_mut() {
        let edit = r.chance(cfg.light_edit_prob);
        let a = r.uniform(-ln_s, ln_s).exp();
        let mut t = [0.0f32; 3];
        for tc in t.iter_mut() {
            *tc = r.uniform(1.0 - cfg.light_edit_tint, 1.0 + cfg.light_edit_tint);
        }
        let lum = luminance(t);
        if edit {
            *g = t.map(|v| a * v / lum);
        }
    }
    if gains.iter().any(|g| *g != [1.0; 3]) {
        p.light_gains = gains.to_vec();
    }

    let mut q = Rng::new(s, 1);
    let use_gamma = q.chance(0.5);
    let gamma = q.uniform(1.8, 2.6);
    let use_noise = q.chance(0.5);
    let noise = [q.uniform(0.0, 0.004), q.uniform(0.0, 0.004)];
    let use_blur = q.chance(0.3);
    let blur = q.uniform(0.3, 1.0);
    let use_jpeg = q.chance(0.3);
    let quality = 40 + (q.unit() * 56.0) as u8; // 40..=95
    if cfg.robustness {
        p.gamma = if use_gamma { gamma } else { 0.0 };
        p.noise = if use_noise { noise } else { [0.0; 2] };
        p.blur_sigma = if use_blur { blur } else { 0.0 };
        p.jpeg_quality = if use_jpeg { quality } else { 0 };
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_rotation_conventions() {
        let fwd = |q: Quat| q * Vec3::Z;
        assert!((fwd(camera_rotation(90.0, 0.0, 0.0)) - Vec3::X).length() < 1e-6);
        assert!(fwd(camera_rotation(0.0, 20.0, 0.0)).y > 0.3, "positive pitch looks up");
        let q = camera_rotation(0.0, 0.0, 10.0);
        assert!((fwd(q) - Vec3::Z).length() < 1e-6);
        // yaw is applied in the world: pitch then keeps the horizon level.
        let q = camera_rotation(90.0, 30.0, 0.0);
        assert!((q * Vec3::X).y.abs() < 1e-6);
        let f = fwd(q);
        assert!((f - Vec3::new(30f32.to_radians().cos(), 30f32.to_radians().sin(), 0.0)).length() < 1e-5);
    }

    #[test]
    fn sampled_views_are_in_range_and_deterministic() {
        let cfg = ViewConfig { robustness: true, ..ViewConfig::default() };
        for j in 0..200 {
            let p = sample_view(&cfg, 3, "x.hdr", j);
            assert_eq!(p, sample_view(&cfg, 3, "x.hdr", j));
            assert!((-180.0..=180.0).contains(&p.yaw_deg));
            assert!(p.pitch_deg.abs() <= 30.0 && p.roll_deg.abs() <= 5.0);
            assert!((60.0..=100.0).contains(&p.hfov_deg));
            assert!(Vec3::from_array(p.translation).length() <= 0.3 + 1e-6);
            assert!((0.1..=0.3).contains(&p.target_median));
            assert!((luminance(p.color_cast) - 1.0).abs() < 1e-5);
            assert!(p.gamma == 0.0 || (1.8..=2.6).contains(&p.gamma));
            assert!(p.jpeg_quality == 0 || (40..=95).contains(&p.jpeg_quality));
            let plain = sample_view(&ViewConfig::default(), 3, "x.hdr", j);
            assert_eq!(plain.yaw_deg, p.yaw_deg, "robustness does not move poses");
        }
        assert_ne!(sample_view(&cfg, 3, "x.hdr", 0).yaw_deg, sample_view(&cfg, 4, "x.hdr", 0).yaw_deg);
    }

    /// `sample_view(robustness on, seed 1, "aircraft_workshop_01.hdr", 0..3)` as written to a
    /// manifest by the generator before exposure error and light editing existed.
    #[allow(clippy::type_complexity)]
    const BEFORE: [(f32, f32, f32, f32, [f32; 3], bool, [f32; 3], f32, u8); 3] = [
        (
            -77.42974,
            -3.8489325,
            0.2519637,
            90.321594,
            [0.04509114, -0.008659367, -0.030809963],
            false,
            [1.0993575, 0.9914183, 0.7924419],
            0.23933212,
            72,
        ),
        (
            113.12265,
            8.590192,
            -0.08660082,
            88.280945,
            [-0.26865104, 0.039273378, -0.098144636],
            true,
            [0.9579937, 0.99768245, 1.1466485],
            0.1132465,
            0,
        ),
        (
            69.350204,
            8.580809,
            -1.1330703,
            61.232582,
            [0.13941295, -0.0115802875, -0.039141238],
            false,
            [1.0531396, 0.98368233, 1.0051662],
            0.15914533,
            0,
        ),
    ];

    #[test]
    fn new_draws_leave_existing_parameters_unchanged() {
        let off = ViewConfig { robustness: true, ..ViewConfig::default() };
        let on = ViewConfig { exposure_ev: 1.0, light_edit_prob: 0.7, light_edit_scale: 3.0, ..off.clone() };
        let name = "aircraft_workshop_01.hdr";
        for (j, b) in BEFORE.iter().enumerate() {
            let p = sample_view(&off, 1, name, j);
            let got = (
                p.yaw_deg,
                p.pitch_deg,
                p.roll_deg,
                p.hfov_deg,
                p.translation,
                p.mirror,
                p.color_cast,
                p.target_median,
                p.jpeg_quality,
            );
            assert_eq!(got, *b, "view {j} changed");
            assert_eq!(p.exposure_ev, 0.0);
            assert!(p.light_gains.is_empty());
        }
        for j in 0..300 {
            let (a, mut b) = (sample_view(&off, 5, name, j), sample_view(&on, 5, name, j));
            assert_eq!(b, sample_view(&on, 5, name, j), "same seed, same parameters");
            assert!(b.exposure_ev.abs() <= 1.0);
            assert!(b.light_gains.is_empty() || b.light_gains.len() == MAX_EMITTERS);
            for g in &b.light_gains {
                let lum = luminance(*g);
                assert!((1.0 / 3.0 - 1e-5..=3.0 + 1e-5).contains(&lum), "{g:?}");
                for c in g {
                    // t_c / lum(t) with t_c in [0.85, 1.15].
                    assert!(*c >= lum * 0.85 / 1.15 - 1e-5 && *c <= lum * 1.15 / 0.85 + 1e-5, "{g:?}");
                }
            }
            b.exposure_ev = 0.0;
            b.light_gains.clear();
            assert_eq!(a, b, "turning the features on changes only their own fields");
        }
        let edited = (0..300).filter(|j| !sample_view(&on, 5, name, *j).light_gains.is_empty()).count();
        assert!(edited > 250, "{edited}"); // 1 − 0.3⁸ of the views have an edited slot
    }

    #[test]
    fn old_manifests_parse() {
        let mut v = serde_json::to_value(ViewParams::pose(1.0, 2.0, 3.0, 70.0)).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("exposure_ev");
        o.remove("light_gains");
        let p: ViewParams = serde_json::from_value(v).unwrap();
        assert_eq!(p, ViewParams::pose(1.0, 2.0, 3.0, 70.0));
        let mut c = serde_json::to_value(ViewConfig::default()).unwrap();
        for k in ["exposure_ev", "light_edit_prob", "light_edit_scale", "light_edit_tint"] {
            c.as_object_mut().unwrap().remove(k);
        }
        assert_eq!(serde_json::from_value::<ViewConfig>(c).unwrap(), ViewConfig::default());
    }

    #[test]
    fn validate_rejects_bad_exposure_error_and_light_edits() {
        assert!(ViewConfig::default().validate().is_ok());
        assert!(ViewConfig::plain().validate().is_ok());
        let (d, p) = (ViewConfig::default(), ViewConfig::plain());
        assert_eq!((d.exposure_ev, d.light_edit_prob), (0.0, 0.0), "off by default");
        assert_eq!((p.exposure_ev, p.light_edit_prob), (0.0, 0.0), "off in plain()");
        let ok = ViewConfig {
            exposure_ev: 1.5,
            light_edit_prob: 1.0,
            light_edit_scale: 1.0,
            ..ViewConfig::default()
        };
        assert!(ok.validate().is_ok());
        let bad = [
            ViewConfig { exposure_ev: -0.1, ..ViewConfig::default() },
            ViewConfig { exposure_ev: f32::NAN, ..ViewConfig::default() },
            ViewConfig { exposure_ev: f32::INFINITY, ..ViewConfig::default() },
            ViewConfig { light_edit_prob: -0.01, ..ViewConfig::default() },
            ViewConfig { light_edit_prob: 1.01, ..ViewConfig::default() },
            ViewConfig { light_edit_prob: f32::NAN, ..ViewConfig::default() },
            ViewConfig { light_edit_scale: 0.99, ..ViewConfig::default() },
            ViewConfig { light_edit_scale: f32::INFINITY, ..ViewConfig::default() },
            ViewConfig { light_edit_tint: -0.1, ..ViewConfig::default() },
            ViewConfig { light_edit_tint: 0.91, ..ViewConfig::default() },
            ViewConfig { light_edit_tint: f32::NAN, ..ViewConfig::default() },
        ];
        for c in bad {
            assert!(c.validate().is_err(), "{c:?}");
        }
    }
}
