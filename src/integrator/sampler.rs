//! Deterministic sample values: every value is a function of (seed, pixel, sample index,
//! dimension), so an image does not depend on thread count or scheduling, and sample ranges
//! rendered on different machines merge exactly.
//!
//! The sampler is a *padded Owen-scrambled Sobol* sampler (pbrt-v4's `PaddedSobolSampler`,
//! Pharr, Jakob & Humphreys 2023 §8.7): every 2D request takes the first two Sobol dimensions —
//! a (0, 2)-sequence, so the samples of a pixel are stratified over the unit square at every
//! power-of-two count — with a fresh nested uniform (Owen) scramble per pixel and dimension, and
//! the sample index shuffled per dimension so that dimensions are decorrelated ("padding").
//! The scramble is Burley's hash-based Owen scrambling (Burley 2020, "Practical Hash-based Owen
//! Scrambling", JCGT 9(4)), an improved Laine–Karras permutation applied to bit-reversed values.

/// Which sequence a [`Sampler`] draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SamplerKind {
    /// Padded Owen-scrambled Sobol (stratified; the default).
    #[default]
    Sobol,
    /// Independent uniform random numbers (Mitsuba's `independent`), hashed from the same
    /// (seed, pixel, sample, dimension).
    Independent,
}

/// Per-sample source of values in [0, 1).
#[derive(Clone, Debug)]
pub struct Sampler {
    /// Hash of (seed, pixel): the per-pixel scramble key.
    pixel_key: u64,
    /// Sample index within the pixel.
    index: u32,
    /// Next dimension.
    dimension: u32,
    kind: SamplerKind,
}

/// SplitMix64 finaliser (Steele, Lea & Flood 2014), a strong 64-bit mixer.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Burley's improved Laine–Karras permutation of a bit-reversed 32-bit value.
#[inline]
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Nested uniform (Owen) scramble of a 32-bit fixed-point value in [0, 1).
#[inline]
fn owen_scramble(v: u32, seed: u32) -> u32 {
    laine_karras(v.reverse_bits(), seed).reverse_bits()
}

/// Direction vectors of Sobol dimension 1 (primitive polynomial x + 1): vᵢ = vᵢ₋₁ ⊕ (vᵢ₋₁ ≫ 1).
const SOBOL_DIM1: [u32; 32] = {
    let mut v = [0u32; 32];
    v[0] = 1 << 31;
    let mut i = 1;
    while i < 32 {
        v[i] = v[i - 1] ^ (v[i - 1] >> 1);
        i += 1;
    }
    v
};

/// `SOBOL_DIM1` folded per index byte: `SOBOL_DIM1_BYTES[b][v]` is the XOR of the direction
/// vectors of the set bits of byte value `v` at byte `b`, so a point costs four lookups.
const SOBOL_DIM1_BYTES: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut b = 0;
    while b < 4 {
        let mut v = 0;
        while v < 256 {
            let mut y = 0u32;
            let mut k = 0;
            while k < 8 {
                if v & (1 << k) != 0 {
                    y ^= SOBOL_DIM1[8 * b + k];
                }
                k += 1;
            }
            t[b][v] = y;
            v += 1;
        }
        b += 1;
    }
    t
};

/// The first two Sobol dimensions at `index`, as 32-bit fixed point.
#[inline]
fn sobol_2d(index: u32) -> (u32, u32) {
    let [b0, b1, b2, b3] = index.to_le_bytes();
    let y = SOBOL_DIM1_BYTES[0][b0 as usize]
        ^ SOBOL_DIM1_BYTES[1][b1 as usize]
        ^ SOBOL_DIM1_BYTES[2][b2 as usize]
        ^ SOBOL_DIM1_BYTES[3][b3 as usize];
    (index.reverse_bits(), y)
}

#[inline]
fn to_unit(v: u32) -> f32 {
    // 24 bits → exactly representable, strictly below 1.
    (v >> 8) as f32 * (1.0 / 16_777_216.0)
}

impl Sampler {
    /// The (Sobol) sampler of sample `sample_index` of pixel `pixel_index` under `seed`.
    #[inline]
    #[must_use]
    pub fn new(seed: u64, pixel_index: u64, sample_index: u64) -> Self {
        Self::with_kind(SamplerKind::Sobol, seed, pixel_index, sample_index)
    }

    /// A sampler of the given kind.
    #[inline]
    #[must_use]
    pub fn with_kind(kind: SamplerKind, seed: u64, pixel_index: u64, sample_index: u64) -> Self {
        Self {
            pixel_key: mix64(seed ^ mix64(pixel_index.wrapping_add(0x9e37_79b9_7f4a_7c15))),
            index: sample_index as u32,
            dimension: 0,
            kind,
        }
    }

    /// Independent: a hash of (pixel, sample, dimension).
    #[inline]
    fn independent(&mut self) -> u32 {
        let h =
            mix64(self.pixel_key ^ mix64(u64::from(self.index) << 32 | u64::from(self.dimension)));
        self.dimension += 1;
        h as u32
    }

    /// Scramble keys of the current dimension: (index shuffle, x, y).
    #[inline]
    fn keys(&mut self) -> (u32, u32, u32) {
        let h = mix64(self.pixel_key ^ (u64::from(self.dimension) << 32 | 0x5851_f42d));
        self.dimension += 1;
        let h2 = mix64(h);
        (h as u32, (h >> 32) as u32, h2 as u32)
    }

    /// Next dimension, in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        if self.kind == SamplerKind::Independent {
            return to_unit(self.independent());
        }
        let (shuffle, kx, _) = self.keys();
        let i = owen_scramble(self.index, shuffle);
        to_unit(owen_scramble(i.reverse_bits(), kx))
    }

    /// Next two dimensions, stratified together.
    #[inline]
    pub fn next_2d(&mut self) -> glam::Vec2 {
        if self.kind == SamplerKind::Independent {
            let x = to_unit(self.independent());
            return glam::Vec2::new(x, to_unit(self.independent()));
        }
        let (shuffle, kx, ky) = self.keys();
        let (x, y) = sobol_2d(owen_scramble(self.index, shuffle));
        glam::Vec2::new(to_unit(owen_scramble(x, kx)), to_unit(owen_scramble(y, ky)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sobol_dimension_one_matches_the_published_sequence() {
        // Sobol dimension 2 (Joe & Kuo: s = 1, a = 0, m₁ = 1) in natural index order; the usual
        // tables list the Gray-code order 0, .5, .75, .25, .375, .875, .625, .125 of the same set.
        let expected = [0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875];
        for (i, e) in expected.iter().enumerate() {
            let (x, y) = sobol_2d(i as u32);
            assert_eq!(y as f64 / 4_294_967_296.0, *e, "index {i}");
            assert_eq!(x, (i as u32).reverse_bits());
        }
    }

    #[test]
    fn each_pixel_is_a_02_net_at_power_of_two_counts() {
        // 256 samples of one 2D dimension: one point in every cell of the 16×16, 256×1, 1×256,
        // 32×8 and 8×32 elementary grids.
        for pixel in [0u64, 7, 12345] {
            for dim in 0..3 {
                let pts: Vec<glam::Vec2> = (0..256)
                    .map(|s| {
                        let mut sm = Sampler::new(9, pixel, s);
                        for _ in 0..dim {
                            sm.next_2d();
                        }
                        sm.next_2d()
                    })
                    .collect();
                for (nx, ny) in [(16, 16), (256, 1), (1, 256), (32, 8), (8, 32)] {
                    let mut cells = vec![0; nx * ny];
                    for p in &pts {
                        cells[(p.y * ny as f32) as usize * nx + (p.x * nx as f32) as usize] += 1;
                    }
                    assert!(
                        cells.iter().all(|&c| c == 1),
                        "pixel {pixel} dim {dim} grid {nx}×{ny}"
                    );
                }
            }
        }
    }

    #[test]
    fn deterministic_uniform_and_decorrelated() {
        let mut a = Sampler::new(7, 100, 3);
        let mut b = Sampler::new(7, 100, 3);
        for _ in 0..10 {
            assert_eq!(a.next_1d(), b.next_1d());
        }
        // Mean and variance of U(0,1) over many pixels and dimensions.
        let n = 100_000u64;
        let (mut m, mut m2, mut c) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..n {
            let mut s = Sampler::new(1, i, i % 64);
            let u = s.next_1d() as f64;
            let v = s.next_1d() as f64;
            assert!((0.0..1.0).contains(&u));
            m += u;
            m2 += u * u;
            c += (u - 0.5) * (v - 0.5);
        }
        let nf = n as f64;
        let (m, m2, c) = (m / nf, m2 / nf, c / nf);
        assert!(
            (m - 0.5).abs() < 5e-3 && (m2 - m * m - 1.0 / 12.0).abs() < 3e-3,
            "{m} {m2}"
        );
        assert!(c.abs() < 3e-3, "consecutive dimensions correlate: {c}");
        // The 1D dimension of one pixel is stratified: 64 samples, one per 1/64 interval.
        let mut cells = [0; 64];
        for s in 0..64 {
            let u = Sampler::new(1, 5, s).next_1d();
            cells[(u * 64.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1));
    }
}
