//! What lights a room: emitters (lamps, panels, screens), the openings in its walls, and the
//! daylight they let in ([`Daylight`]: an outdoor panorama with its sun split out).
use glam::Vec3;
use serde::Serialize;

use super::Rect;
use crate::panorama::Panorama;
use envlight::error::Error;
use envlight::sh;

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum EmitterKind {
    CeilingPanel,
    Downlight,
    Pendant,
    FloorLamp,
    TableLamp,
    Screen,
    /// Tests: an isotropic point-like sphere.
    Bulb,
}

#[derive(Clone, Debug, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// A Lambertian rectangle flush with face `face`, emitting along the face normal.
    Rect { face: usize, rect: Rect },
    /// An isotropic sphere (lampshade, bulb).
    Sphere { centre: [f32; 3], radius: f32 },
}

#[derive(Clone, Debug, Serialize)]
pub struct Emitter {
    pub kind: EmitterKind,
    pub shape: Shape,
    /// Unit-luminance linear-sRGB colour.
    pub colour: [f32; 3],
    pub kelvin: f32,
    /// Luminous flux (lm).
    pub flux_lm: f32,
}

impl Emitter {
    /// Radiance of the emitting surface (cd/m² × colour).
    pub fn radiance(&self) -> [f32; 3] {
        let l = match &self.shape {
            Shape::Rect { rect, .. } => self.flux_lm / (std::f32::consts::PI * rect.area()),
            Shape::Sphere { radius, .. } => {
                self.flux_lm / (4.0 * std::f32::consts::PI * std::f32::consts::PI * radius * radius)
            }
        };
        self.colour.map(|c| c * l)
    }
}

/// An opening in a wall of the room (window or open door) that shows the outdoors.
#[derive(Clone, Debug, Serialize)]
pub struct Window {
    pub face: usize,
    pub rect: Rect,
    pub door: bool,
}

/// The outdoors seen through the windows: a panorama at infinity, its sun split out.
#[derive(Clone, Debug)]
pub struct Daylight {
    /// Full resolution, scaled, sun included: what the camera sees through an opening.
    pub view: Panorama,
    /// 128×64, scaled, sun clamped: what the radiosity samples (the sun is `sun_*`).
    pub sky: Panorama,
    /// Rotation of the outdoor panorama about +y (radians).
    pub yaw: f32,
    pub sun_dir: Vec3,
    /// Illuminance from the sun on a plane facing it, per channel.
    pub sun_illuminance: [f32; 3],
    pub horizontal_lux: f32,
    pub source: String,
}

impl Daylight {
    /// Splits the sun out of `pano` (pixels brighter than 30× the upper hemisphere's mean
    /// luminance within 5° of the brightest pixel; their excess over that level becomes a
    /// directional light along its energy-weighted mean direction) and scales everything so the
    /// horizontal illuminance of the upper hemisphere is `horizontal_lux` (None: keep the
    /// panorama's own scale, for synthetic skies that are already in lux).
    pub fn new(
        pano: &Panorama,
        yaw: f32,
        horizontal_lux: Option<f32>,
        source: &str,
    ) -> Result<Daylight, Error> {
        let (w, h) = (pano.width, pano.height);
        let mut e_h = 0.0f64;
        let mut upper = (0.0f64, 0.0f64);
        let (mut best, mut best_i) = (0.0f32, 0usize);
        for y in 0..h {
            let dw = sh::equirect_pixel_solid_angle(y, w, h);
            let v = (y as f64 + 0.5) / h as f64;
            for x in 0..w {
                let d = sh::equirect_direction((x as f64 + 0.5) / w as f64, v);
                let l = envlight::colour::luminance(pano.pixel(x, y));
                if d.y > 0.0 {
                    e_h += l as f64 * d.y * dw;
                    upper.0 += l as f64 * dw;
                    upper.1 += dw;
                }
                if l > best {
                    best = l;
                    best_i = y * w + x;
                }
            }
        }
        if e_h.is_nan() || e_h <= 0.0 {
            return Err(envlight::error::Error::new(
                envlight::error::Status::InvalidArgument,
                format!("outdoor panorama {source} has no light in its upper hemisphere"),
            ));
        }
        let level = (30.0 * upper.0 / upper.1.max(1e-12)) as f32;
        let centre = sh::equirect_direction(
            ((best_i % w) as f64 + 0.5) / w as f64,
            ((best_i / w) as f64 + 0.5) / h as f64,
        );
        let cos5 = 5f64.to_radians().cos();
        let mut clamped = pano.data.clone();
        let mut sun = [0.0f64; 3];
        let mut dir = glam::DVec3::ZERO;
        if best > level {
            for y in 0..h {
                let dw = sh::equirect_pixel_solid_angle(y, w, h);
                let v = (y as f64 + 0.5) / h as f64;
                for x in 0..w {
                    let c = pano.pixel(x, y);
                    let l = envlight::colour::luminance(c);
                    if l <= level {
                        continue;
                    }
                    let d = sh::equirect_direction((x as f64 + 0.5) / w as f64, v);
                    if d.dot(centre) < cos5 {
                        continue;
                    }
                    let keep = level / l;
                    let i = (y * w + x) * 3;
                    for k in 0..3 {
                        let excess = c[k] * (1.0 - keep);
                        sun[k] += excess as f64 * dw;
                        clamped[i + k] = c[k] * keep;
                    }
                    dir += d * ((l - level) as f64 * dw);
                }
            }
        }
        let s = horizontal_lux.map(|t| (t as f64 / e_h) as f32).unwrap_or(1.0);
        let horizontal_lux = horizontal_lux.unwrap_or(e_h as f32);
        let sky_full = Panorama::new(w, h, clamped.iter().map(|v| v * s).collect())?;
        let factor = (w / 128).max(1);
        let sky = if w.is_multiple_of(factor) && h.is_multiple_of(factor) {
            sky_full.downsample(factor)?
        } else {
            sky_full
        };
        let view = Panorama::new(w, h, pano.data.iter().map(|v| v * s).collect())?;
        let sun_dir = if dir.length() > 0.0 { dir.normalize().as_vec3() } else { Vec3::Y };
        let rot = |v: Vec3| glam::Quat::from_rotation_y(yaw) * v;
        Ok(Daylight {
            view,
            sky,
            yaw,
            sun_dir: rot(sun_dir),
            sun_illuminance: sun.map(|v| v as f32 * s),
            horizontal_lux,
            source: source.to_string(),
        })
    }

    /// World direction → the panorama's own frame (undo the yaw).
    #[inline]
    fn local(&self, d: Vec3) -> Vec3 {
        let (s, c) = (-self.yaw).sin_cos();
        Vec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z)
    }

    pub fn sky_radiance(&self, d: Vec3) -> [f32; 3] {
        self.sky.sample_dir(self.local(d))
    }

    pub fn view_radiance(&self, d: Vec3) -> [f32; 3] {
        self.view.sample_dir(self.local(d))
    }
}
