//! Deterministic hashing and value noise for textures and clouds (no global state, so renders
//! are reproducible and independent of thread scheduling).

/// A 32-bit integer hash (lowbias32 by Chris Wellons) of `x`.
#[inline]
pub fn hash32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Hash of a lattice point and a seed, as a float in [0, 1).
#[inline]
pub fn hash_unit(i: i32, j: i32, seed: u32) -> f32 {
    let h = hash32((i as u32).wrapping_mul(0x9e37_79b1) ^ hash32((j as u32) ^ hash32(seed)));
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Value noise in [0, 1] with smoothstep interpolation.
pub fn value2(x: f32, y: f32, seed: u32) -> f32 {
    let (xf, yf) = (x.floor(), y.floor());
    let (i, j) = (xf as i32, yf as i32);
    let (tx, ty) = (x - xf, y - yf);
    let (sx, sy) = (tx * tx * (3.0 - 2.0 * tx), ty * ty * (3.0 - 2.0 * ty));
    let a = hash_unit(i, j, seed);
    let b = hash_unit(i + 1, j, seed);
    let c = hash_unit(i, j + 1, seed);
    let d = hash_unit(i + 1, j + 1, seed);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

/// Fractal sum of `octaves` value-noise octaves (gain ½, lacunarity 2), normalised to [0, 1].
pub fn fbm2(x: f32, y: f32, seed: u32, octaves: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut f) = (0.0, 1.0, 0.0, 1.0);
    for o in 0..octaves {
        sum += amp * value2(x * f, y * f, seed.wrapping_add(o * 7919));
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
    }
    sum / norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_bounded_and_deterministic() {
        let mut mean = 0.0;
        for k in 0..1000 {
            let (x, y) = (k as f32 * 0.37, k as f32 * 0.11);
            let v = fbm2(x, y, 42, 4);
            assert!((0.0..=1.0).contains(&v));
            assert_eq!(v, fbm2(x, y, 42, 4));
            mean += v / 1000.0;
        }
        assert!((mean - 0.5).abs() < 0.1, "mean {mean}");
        assert_ne!(fbm2(0.3, 0.7, 1, 4), fbm2(0.3, 0.7, 2, 4));
    }
}
