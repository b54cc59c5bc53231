//! Deterministic randomness: the lab's one random-number generator and the hashes that seed it.
//!
//! Every random draw of the lab (view parameters, sensor noise, procedural scenes) comes from an
//! [`Rng`] seeded by a hash of what the draw is for (`seed`, panorama name, view or scene
//! number), never by the clock or by the thread that runs it, so `envlight dataset` and
//! `envlight synth` write the same bytes for the same seed on any number of threads. The
//! generator is ChaCha8 (its output for a seed and stream is fixed by the algorithm), and the
//! distributions are those of `rand` and `rand_distr` at the versions pinned in Cargo.toml:
//! updating either crate may change the draws, which is a generator-version bump.
use std::ops::RangeInclusive;

use rand::seq::IndexedRandom;
use rand::{Rng as _, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// 64-bit FNV-1a of a string (stable across platforms and Rust versions).
pub fn fnv1a64(s: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.as_bytes() {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// SplitMix64 finaliser: a bijective 64-bit mix.
pub fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The lab's random-number generator: a ChaCha8 stream with the draws the generators need.
pub struct Rng(ChaCha8Rng);

impl Rng {
    /// Stream `stream` of the generator seeded by `seed` (independent streams of one seed let a
    /// feature draw without moving the draws of the others).
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        r.set_stream(stream);
        Rng(r)
    }

    /// U[0, 1) with 53 random bits (`rand`'s standard `f64`: the top 53 bits of one `u64`).
    pub fn unit(&mut self) -> f64 {
        self.0.random()
    }

    /// U[lo, hi), computed in f64 from [`Rng::unit`]. Unlike `rand`'s float ranges this accepts
    /// `lo ≥ hi` (then it returns values between them), which the scene randomiser relies on
    /// where a range shrinks to nothing.
    pub fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        (lo as f64 + (hi as f64 - lo as f64) * self.unit()) as f32
    }

    /// Log-uniform in [lo, hi) (both positive): `exp(U[ln lo, ln hi))`.
    pub fn log_uniform(&mut self, lo: f32, hi: f32) -> f32 {
        self.uniform(lo.ln(), hi.ln()).exp()
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f32) -> bool {
        self.unit() < p as f64
    }

    /// A standard normal deviate (`rand_distr`'s ziggurat sampler).
    pub fn normal(&mut self) -> f32 {
        self.0.sample::<f64, _>(StandardNormal) as f32
    }

    /// A uniform integer in `range` (unbiased: `rand`'s integer ranges).
    pub fn int(&mut self, range: RangeInclusive<usize>) -> usize {
        self.0.random_range(range)
    }

    /// One of `weighted`'s items, with probability proportional to its weight. The weights are
    /// the constant tables of the scene randomiser; should they all be zero the last item is
    /// returned.
    pub fn pick<'a, T>(&mut self, weighted: &'a [(T, f32)]) -> &'a T {
        match weighted.choose_weighted(&mut self.0, |item| item.1) {
            Ok(item) => &item.0,
            Err(_) => &weighted[weighted.len() - 1].0,
        }
    }

    /// 32 random bits (seeds of textures and cloud noise).
    pub fn seed32(&mut self) -> u32 {
        self.0.random()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_in_range_and_reproducible() {
        let (mut a, mut b) = (Rng::new(7, 1), Rng::new(7, 1));
        for _ in 0..1000 {
            let u = a.uniform(-2.0, 3.0);
            assert_eq!(u, b.uniform(-2.0, 3.0));
            assert!((-2.0..3.0).contains(&u));
            let l = a.log_uniform(0.25, 4.0);
            assert_eq!(l, b.log_uniform(0.25, 4.0));
            assert!((0.25..=4.0).contains(&l));
            let i = a.int(3..=5);
            assert_eq!(i, b.int(3..=5));
            assert!((3..=5).contains(&i));
            assert_eq!(a.normal(), b.normal());
        }
        assert_ne!(Rng::new(7, 1).unit(), Rng::new(7, 2).unit(), "streams are independent");
        assert_eq!(Rng::new(1, 0).uniform(2.0, 2.0), 2.0);
    }

    #[test]
    fn integer_and_weighted_draws_have_the_right_frequencies() {
        let mut r = Rng::new(3, 0);
        let n = 60_000;
        let mut ints = [0usize; 3];
        let mut picks = [0usize; 3];
        let table = [(0usize, 0.5f32), (1, 0.3), (2, 0.2)];
        for _ in 0..n {
            ints[r.int(0..=2)] += 1;
            picks[*r.pick(&table)] += 1;
        }
        for (k, c) in ints.iter().enumerate() {
            assert!((*c as f64 / n as f64 - 1.0 / 3.0).abs() < 0.01, "int {k}: {c}");
        }
        for ((_, w), c) in table.iter().zip(picks) {
            assert!((c as f64 / n as f64 - *w as f64).abs() < 0.01, "pick {w}: {c}");
        }
        let (mut m1, mut m2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let x = r.normal() as f64;
            m1 += x / n as f64;
            m2 += x * x / n as f64;
        }
        assert!(m1.abs() < 0.02 && (m2 - 1.0).abs() < 0.03, "mean {m1}, second moment {m2}");
    }
}
