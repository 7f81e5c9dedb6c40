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
//! Scrambling", JCGT 9(4)), an improved Laine–Karras permutation applied to bit-reversed values,
//! and the shuffle is the same scramble applied to the sample index (Burley's
//! `shuffled_scrambled_sobol2d`).
//!
//! The computation stays in the bit-reversed domain, where the Laine–Karras permutation works:
//! the Sampler keeps the reversed sample index, the shuffled index is kept reversed (which is
//! Sobol dimension 0 itself), and one table lookup per index byte gives both dimensions
//! reversed, ready to be scrambled. A 1D value costs two 32-bit reversals, a 2D value one 64-bit
//! reversal of both coordinates at once; the three keys of a dimension (shuffle, x, y) come from
//! one 64-bit hash.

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
    /// `index` with its bits reversed, where the scramble of the index starts.
    index_reversed: u32,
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

/// Scramble keys of dimension `dimension` of a pixel: (index shuffle, x, y). The first two are
/// the halves of one SplitMix64 hash; the third is the high half of one more xor-shift-multiply
/// round of it (the first round of `mix64`), so it depends non-linearly on all 64 bits.
#[inline]
fn dimension_keys(pixel_key: u64, dimension: u32) -> (u32, u32, u32) {
    let h = mix64(pixel_key ^ (u64::from(dimension) << 32 | 0x5851_f42d));
    let ky = ((h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9) >> 32) as u32;
    (h as u32, (h >> 32) as u32, ky)
}

/// Burley's improved Laine–Karras permutation of a bit-reversed 32-bit value: output bit k
/// depends only on input bits 0..=k, so on reversed values it is a nested uniform scramble.
#[inline]
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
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

/// The first two Sobol dimensions, bit-reversed, folded per byte of the *reversed* index: for
/// `r = index.reverse_bits()`, the XOR over the bytes `b` of `r` of `SOBOL_REVERSED_BYTES[b][rb]`
/// is `(index << 32) | y.reverse_bits()`, where `index` is dimension 0 (x = `r`) reversed and `y`
/// is dimension 1. Bit j of `r` is bit 31 − j of `index`, whose direction vector is
/// `SOBOL_DIM1[31 − j]`.
const SOBOL_REVERSED_BYTES: [[u64; 256]; 4] = {
    let mut t = [[0u64; 256]; 4];
    let mut b = 0;
    while b < 4 {
        let mut v = 0;
        while v < 256 {
            let mut e = 0u64;
            let mut k = 0;
            while k < 8 {
                if v & (1 << k) != 0 {
                    let bit = 31 - (8 * b + k);
                    e ^= 1 << (32 + bit) | SOBOL_DIM1[bit].reverse_bits() as u64;
                }
                k += 1;
            }
            t[b][v] = e;
            v += 1;
        }
        b += 1;
    }
    t
};

/// The first two Sobol dimensions at the index whose reversal is `index_reversed`, both
/// bit-reversed (so the first is the index itself): four lookups.
#[inline]
fn sobol_2d_reversed(index_reversed: u32) -> (u32, u32) {
    let [b0, b1, b2, b3] = index_reversed.to_le_bytes();
    let v = SOBOL_REVERSED_BYTES[0][b0 as usize]
        ^ SOBOL_REVERSED_BYTES[1][b1 as usize]
        ^ SOBOL_REVERSED_BYTES[2][b2 as usize]
        ^ SOBOL_REVERSED_BYTES[3][b3 as usize];
    ((v >> 32) as u32, v as u32)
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
        let index = sample_index as u32;
        Self {
            pixel_key: mix64(seed ^ mix64(pixel_index.wrapping_add(0x9e37_79b9_7f4a_7c15))),
            index,
            index_reversed: index.reverse_bits(),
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

    /// Scramble keys of the current dimension, which is then consumed.
    #[inline]
    fn keys(&mut self) -> (u32, u32, u32) {
        let keys = dimension_keys(self.pixel_key, self.dimension);
        self.dimension += 1;
        keys
    }

    /// Next dimension, in [0, 1).
    #[inline(always)]
    pub fn next_1d(&mut self) -> f32 {
        if self.kind == SamplerKind::Independent {
            return to_unit(self.independent());
        }
        let (shuffle, kx, _) = self.keys();
        // Shuffled index i = nested_uniform_scramble(index); x = reverse(i) is Sobol dimension 0,
        // and its scramble reverse(LK(reverse(x))) = reverse(LK(i)).
        let i = laine_karras(self.index_reversed, shuffle).reverse_bits();
        to_unit(laine_karras(i, kx).reverse_bits())
    }

    /// Next two dimensions, stratified together.
    #[inline(always)]
    pub fn next_2d(&mut self) -> glam::Vec2 {
        if self.kind == SamplerKind::Independent {
            let x = to_unit(self.independent());
            return glam::Vec2::new(x, to_unit(self.independent()));
        }
        let (shuffle, kx, ky) = self.keys();
        // The shuffled index, reversed, is Sobol dimension 0; the table gives both reversed.
        let (x_reversed, y_reversed) =
            sobol_2d_reversed(laine_karras(self.index_reversed, shuffle));
        let x = laine_karras(x_reversed, kx);
        let y = laine_karras(y_reversed, ky);
        // One 64-bit reversal un-reverses both: the high half is x's, the low half y's.
        let xy = (u64::from(y) << 32 | u64::from(x)).reverse_bits();
        glam::Vec2::new(to_unit((xy >> 32) as u32), to_unit(xy as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Burley 2020's `nested_uniform_scramble`, written out plainly as the test oracle.
    fn reference_owen(x: u32, seed: u32) -> u32 {
        let mut v = x.reverse_bits();
        v = v.wrapping_add(seed);
        v ^= v.wrapping_mul(0x6c50_b47c);
        v ^= v.wrapping_mul(0xb82f_1e52);
        v ^= v.wrapping_mul(0xc7af_e638);
        v ^= v.wrapping_mul(0x8d22_f6e6);
        v.reverse_bits()
    }

    /// Sobol dimension `dim` (0 or 1) at `index`, bit by bit from the direction vectors.
    fn reference_sobol(index: u32, dim: usize) -> u32 {
        let mut direction = 1u32 << 31;
        let mut y = 0;
        for k in 0..32 {
            if index & (1 << k) != 0 {
                y ^= if dim == 0 { 1 << (31 - k) } else { direction };
            }
            direction ^= direction >> 1;
        }
        y
    }

    /// Burley 2020's `shuffled_scrambled_sobol2d` with our keys, in natural bit order.
    fn reference_2d(pixel_key: u64, index: u32, dimension: u32) -> (u32, u32) {
        let (shuffle, kx, ky) = dimension_keys(pixel_key, dimension);
        let i = reference_owen(index, shuffle);
        (
            reference_owen(reference_sobol(i, 0), kx),
            reference_owen(reference_sobol(i, 1), ky),
        )
    }

    #[test]
    fn sobol_dimension_one_matches_the_published_sequence() {
        // Sobol dimension 2 (Joe & Kuo: s = 1, a = 0, m₁ = 1) in natural index order; the usual
        // tables list the Gray-code order 0, .5, .75, .25, .375, .875, .625, .125 of the same set.
        let expected = [0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875];
        for (i, e) in expected.iter().enumerate() {
            let (x_reversed, y_reversed) = sobol_2d_reversed((i as u32).reverse_bits());
            assert_eq!(
                f64::from(y_reversed.reverse_bits()) / 4_294_967_296.0,
                *e,
                "index {i}"
            );
            assert_eq!(x_reversed, i as u32);
        }
    }

    #[test]
    fn reversed_domain_matches_the_plain_computation() {
        // The table, the reversed-domain scrambles and the packed 64-bit reversal against
        // Sobol from direction vectors and Burley's scramble in natural order, on random inputs.
        let mut state = 0x1234_5678_9abc_def0u64;
        for n in 0..200_000u32 {
            state = mix64(state.wrapping_add(0x9e37_79b9_7f4a_7c15));
            let index = if n % 2 == 0 {
                state as u32
            } else {
                (state as u32) & 0xff
            };
            assert_eq!(
                sobol_2d_reversed(index.reverse_bits()),
                (index, reference_sobol(index, 1).reverse_bits())
            );
            let (seed, pixel, dimension) = (state >> 40, state >> 20 & 0xfffff, n % 13);
            let mut sampler = Sampler::new(seed, pixel, u64::from(index));
            for _ in 0..dimension {
                sampler.next_1d();
            }
            let pixel_key = sampler.pixel_key;
            let (x, y) = reference_2d(pixel_key, index, dimension);
            let mut one = sampler.clone();
            assert_eq!(
                one.next_1d(),
                to_unit(x),
                "1D {seed} {pixel} {index} {dimension}"
            );
            let xy = sampler.next_2d();
            assert_eq!(
                (xy.x, xy.y),
                (to_unit(x), to_unit(y)),
                "2D {seed} {pixel} {index} {dimension}"
            );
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
            assert_eq!(a.next_2d(), b.next_2d());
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

    #[test]
    fn components_dimensions_and_neighbouring_pixels_are_decorrelated() {
        // At one sample index across many pixels: the two components of a 2D value, consecutive
        // 2D dimensions, and the same dimension of neighbouring pixels. Each covariance of
        // independent U(0,1) pairs has standard deviation (1/12)/√n ≈ 2.6e-4 here.
        let n = 100_000u64;
        let value = |pixel: u64, dim: usize| {
            let mut s = Sampler::new(3, pixel, 5);
            for _ in 0..dim {
                s.next_2d();
            }
            s.next_2d() - glam::Vec2::splat(0.5)
        };
        let (mut xy, mut dims, mut pixels, mut m, mut m2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in 0..n {
            let (a, b, c) = (value(p, 1), value(p, 2), value(p + 1, 1));
            xy += f64::from(a.x * a.y);
            dims += f64::from(a.x * b.x + a.y * b.y) / 2.0;
            pixels += f64::from(a.x * c.x + a.y * c.y) / 2.0;
            m += f64::from(a.x + a.y) / 2.0;
            m2 += f64::from(a.x * a.x + a.y * a.y) / 2.0;
        }
        let nf = n as f64;
        for (name, cov) in [("x–y", xy), ("dimensions", dims), ("pixels", pixels)] {
            assert!((cov / nf).abs() < 2e-3, "{name} correlate: {}", cov / nf);
        }
        assert!((m / nf).abs() < 3e-3, "mean {}", m / nf + 0.5);
        assert!(
            (m2 / nf - 1.0 / 12.0).abs() < 2e-3,
            "second moment {}",
            m2 / nf
        );
    }
}
