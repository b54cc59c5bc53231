//! Surface materials of the procedural scenes: textured Lambertian reflectance (plain, value
//! noise, planks, tiles), shared by rooms and outdoor scenes.
use serde::Serialize;

use super::noise::{fbm2, hash_unit};

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Texture {
    Plain,
    Noise,
    Planks,
    Tiles,
}

/// A textured Lambertian material; `albedo` is the mean reflectance (the texture has mean ≈ 1).
#[derive(Clone, Debug, Serialize)]
pub struct Material {
    pub albedo: [f32; 3],
    pub texture: Texture,
    /// Feature size in metres (plank width, tile size, noise scale).
    pub scale: f32,
    /// Texture contrast in [0, 1).
    pub strength: f32,
    pub seed: u32,
}

impl Material {
    pub fn plain(albedo: [f32; 3]) -> Self {
        Material { albedo, texture: Texture::Plain, scale: 1.0, strength: 0.0, seed: 0 }
    }

    /// Reflectance at face coordinates `(u, v)` metres.
    pub fn at(&self, u: f32, v: f32) -> [f32; 3] {
        let s = self.scale.max(1e-3);
        let f = match self.texture {
            Texture::Plain => 1.0,
            Texture::Noise => 1.0 + self.strength * 2.0 * (fbm2(u / s, v / s, self.seed, 4) - 0.5),
            Texture::Planks => {
                let row = (v / s).floor();
                let len = 4.0 * s;
                let off = hash_unit(row as i32, 0, self.seed) * len;
                let col = ((u + off) / len).floor();
                let plank = hash_unit(row as i32, col as i32, self.seed ^ 0x5a5a);
                let grain = fbm2(u / (2.0 * s), v / (0.08 * s), self.seed, 3);
                let seam = if frac(v / s) < 0.03 { 0.6 } else { 1.0 };
                seam * (1.0 + self.strength * (1.2 * (plank - 0.5) + 0.6 * (grain - 0.5)))
            }
            Texture::Tiles => {
                let (fu, fv) = (frac(u / s), frac(v / s));
                let grout = if fu < 0.04 || fv < 0.04 { 0.55 } else { 1.0 };
                let tile = hash_unit((u / s).floor() as i32, (v / s).floor() as i32, self.seed);
                grout * (1.0 + self.strength * (tile - 0.5))
            }
        };
        self.albedo.map(|a| (a * f).clamp(0.0, 0.97))
    }
}

/// Fractional part in [0, 1) also for negative values (`f32::fract` keeps the sign).
#[inline]
fn frac(x: f32) -> f32 {
    x - x.floor()
}
