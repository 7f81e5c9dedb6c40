//! Deterministic random numbers: every value is a function of (seed, pixel, sample index,
//! dimension), so an image does not depend on thread count or scheduling, and sample ranges
//! rendered on different machines merge exactly.
//!
//! Each (seed, pixel, sample) selects a PCG32 stream (O'Neill 2014, "PCG: A Family of Simple
//! Fast Space-Efficient Statistically Good Algorithms for Random Number Generation") by hashing
//! the triple; dimensions are consecutive outputs of that stream.

/// Per-sample random number source.
#[derive(Clone, Debug)]
pub struct Sampler {
    state: u64,
    inc: u64,
}

const PCG_MULT: u64 = 6_364_136_223_846_793_005;

/// SplitMix64 finaliser (Steele, Lea & Flood 2014), a strong 64-bit mixer.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Sampler {
    /// The stream of sample `sample_index` of pixel `pixel_index` under `seed`.
    #[inline]
    #[must_use]
    pub fn new(seed: u64, pixel_index: u64, sample_index: u64) -> Self {
        let a = mix64(seed ^ mix64(pixel_index.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        let b = mix64(a ^ sample_index.wrapping_mul(0xd1b5_4a32_d192_ed03));
        let mut s = Self {
            state: 0,
            inc: (mix64(b ^ 0x5851_f42d_4c95_7f2d) << 1) | 1,
        };
        s.next_u32();
        s.state = s.state.wrapping_add(b);
        s.next_u32();
        s
    }

    #[inline]
    fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(PCG_MULT).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Next dimension, uniform in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        // 24 random bits → exactly representable, strictly below 1.
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Next two dimensions.
    #[inline]
    pub fn next_2d(&mut self) -> glam::Vec2 {
        glam::Vec2::new(self.next_1d(), self.next_1d())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_uniform() {
        let mut a = Sampler::new(7, 100, 3);
        let mut b = Sampler::new(7, 100, 3);
        for _ in 0..10 {
            assert_eq!(a.next_1d(), b.next_1d());
        }
        // Mean and variance of U(0,1) over many streams.
        let n = 100_000;
        let (mut m, mut m2) = (0.0f64, 0.0f64);
        for i in 0..n {
            let u = Sampler::new(1, i, 0).next_1d() as f64;
            assert!((0.0..1.0).contains(&u));
            m += u;
            m2 += u * u;
        }
        m /= n as f64;
        m2 /= n as f64;
        assert!((m - 0.5).abs() < 5e-3 && (m2 - m * m - 1.0 / 12.0).abs() < 3e-3);
        // Neighbouring pixels are uncorrelated.
        let c: f64 = (0..n)
            .map(|i| {
                let x = Sampler::new(1, i, 0).next_1d() as f64 - 0.5;
                let y = Sampler::new(1, i + 1, 0).next_1d() as f64 - 0.5;
                x * y
            })
            .sum::<f64>()
            / n as f64;
        assert!(c.abs() < 3e-3, "{c}");
    }
}
