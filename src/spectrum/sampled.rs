//! Per-path spectral values: the four hero wavelengths and 4-wide values at them.
//!
//! Hero-wavelength spectral sampling (Wilkie, Nawaz, Droske, Weidlich & Hanika 2014, "Hero
//! Wavelength Spectral Sampling", EGSR): one wavelength λ₀ is importance-sampled over the visible
//! range and three more are placed by rotating its sample in the primary-sample domain by 1/4,
//! 2/4 and 3/4, so each of the four is marginally distributed with the same pdf and the four
//! together stratify the range. A path carries radiance at all four; a wavelength-dependent
//! event that cannot be shared (dispersion) *terminates* the secondaries and the hero carries
//! on alone with its pdf divided by 4.
//!
//! The sampling density is pbrt-v4's visible-wavelength pdf (Pharr, Jakob & Humphreys 2023,
//! §4.6.5), `p(λ) = A / cosh²(B (λ − 538 nm))` with B = 0.0072 nm⁻¹, normalised over
//! [`LAMBDA_MIN_NM`, `LAMBDA_MAX_NM`] = 360–830 nm. It follows the shape of ȳ + x̄ + z̄ closely
//! enough that the film estimator's variance is low, and it is positive over the whole domain.
//!
//! In RGB mode the same 4-wide type carries working-space R, G, B in lanes 0–2 (lane 3 is 0),
//! so BSDFs and the integrator share one arithmetic type.

use glam::Vec4;
use std::ops::{Add, AddAssign, Div, Index, Mul, MulAssign, Sub};

/// Shortest wavelength of the spectral domain, in nm.
pub const LAMBDA_MIN_NM: f32 = 360.0;
/// Longest wavelength of the spectral domain, in nm.
pub const LAMBDA_MAX_NM: f32 = 830.0;
/// Number of wavelengths (or channels) a path carries.
pub const N_SAMPLES: usize = 4;

/// Values at the four sampled wavelengths (or R, G, B, 0 in RGB mode).
///
/// A plain `Copy` value over a SIMD `Vec4`: every operation is one vector instruction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(transparent)]
pub struct SampledSpectrum(pub Vec4);

impl SampledSpectrum {
    /// All zeros.
    pub const ZERO: Self = Self(Vec4::ZERO);
    /// All ones.
    pub const ONE: Self = Self(Vec4::ONE);

    /// The same value in every lane.
    #[inline]
    #[must_use]
    pub fn splat(v: f32) -> Self {
        Self(Vec4::splat(v))
    }

    /// From four lane values.
    #[inline]
    #[must_use]
    pub fn new(v0: f32, v1: f32, v2: f32, v3: f32) -> Self {
        Self(Vec4::new(v0, v1, v2, v3))
    }

    /// True when every lane is exactly zero.
    #[inline]
    #[must_use]
    pub fn is_black(self) -> bool {
        self.0 == Vec4::ZERO
    }

    /// Largest lane.
    #[inline]
    #[must_use]
    pub fn max_element(self) -> f32 {
        self.0.max_element()
    }

    /// Mean of the four lanes.
    #[inline]
    #[must_use]
    pub fn average(self) -> f32 {
        self.0.element_sum() * 0.25
    }

    /// True when no lane is NaN or infinite.
    #[inline]
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.0.is_finite()
    }

    /// True when some lane is negative.
    #[inline]
    #[must_use]
    pub fn has_negative(self) -> bool {
        self.0.cmplt(Vec4::ZERO).any()
    }

    /// Lane-wise exponential (Beer–Lambert attenuation).
    #[inline]
    #[must_use]
    pub fn exp(self) -> Self {
        Self(Vec4::new(
            self.0.x.exp(),
            self.0.y.exp(),
            self.0.z.exp(),
            self.0.w.exp(),
        ))
    }

    /// Lane-wise square root.
    #[inline]
    #[must_use]
    pub fn sqrt(self) -> Self {
        Self(Vec4::new(
            self.0.x.sqrt(),
            self.0.y.sqrt(),
            self.0.z.sqrt(),
            self.0.w.sqrt(),
        ))
    }

    /// Lane-wise division that yields 0 where the divisor is 0 (pbrt's `SafeDiv`).
    #[inline]
    #[must_use]
    pub fn safe_div(self, d: Self) -> Self {
        let q = self.0 / d.0;
        Self(Vec4::select(d.0.cmpeq(Vec4::ZERO), Vec4::ZERO, q))
    }

    /// Lane-wise clamp.
    #[inline]
    #[must_use]
    pub fn clamp(self, lo: f32, hi: f32) -> Self {
        Self(self.0.clamp(Vec4::splat(lo), Vec4::splat(hi)))
    }

    /// Lanes as an array.
    #[inline]
    #[must_use]
    pub fn to_array(self) -> [f32; 4] {
        self.0.to_array()
    }
}

impl Index<usize> for SampledSpectrum {
    type Output = f32;
    #[inline]
    fn index(&self, i: usize) -> &f32 {
        &self.0[i]
    }
}

impl Add for SampledSpectrum {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self(self.0 + rhs.0)
    }
}
impl AddAssign for SampledSpectrum {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        self.0 += rhs.0;
    }
}
impl Sub for SampledSpectrum {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self(self.0 - rhs.0)
    }
}
impl Mul for SampledSpectrum {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        Self(self.0 * rhs.0)
    }
}
impl MulAssign for SampledSpectrum {
    #[inline]
    fn mul_assign(&mut self, rhs: Self) {
        self.0 *= rhs.0;
    }
}
impl Mul<f32> for SampledSpectrum {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: f32) -> Self {
        Self(self.0 * rhs)
    }
}
impl Mul<SampledSpectrum> for f32 {
    type Output = SampledSpectrum;
    #[inline]
    fn mul(self, rhs: SampledSpectrum) -> SampledSpectrum {
        SampledSpectrum(rhs.0 * self)
    }
}
impl MulAssign<f32> for SampledSpectrum {
    #[inline]
    fn mul_assign(&mut self, rhs: f32) {
        self.0 *= rhs;
    }
}
impl Div<f32> for SampledSpectrum {
    type Output = Self;
    #[inline]
    fn div(self, rhs: f32) -> Self {
        Self(self.0 / rhs)
    }
}
impl Div for SampledSpectrum {
    type Output = Self;
    #[inline]
    fn div(self, rhs: Self) -> Self {
        Self(self.0 / rhs.0)
    }
}

/// The four wavelengths a path carries, in nm, with the pdf (per nm) of each.
///
/// After [`terminate_secondary`](Self::terminate_secondary) the secondaries have pdf 0 and the
/// hero's pdf is divided by 4, so the film estimator `Σ f(λᵢ)/pdfᵢ / 4` stays unbiased.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledWavelengths {
    /// Wavelengths in nm; lane 0 is the hero.
    pub lambda_nm: Vec4,
    /// Probability density of each wavelength, per nm (0 for a terminated secondary).
    pub pdf: Vec4,
}

/// B of the visible-wavelength pdf, in nm⁻¹.
const VISIBLE_B: f32 = 0.0072;
/// Centre of the visible-wavelength pdf, in nm.
const VISIBLE_CENTER_NM: f32 = 538.0;

/// tanh(B (λmin − c)) and tanh(B (λmax − c)): the CDF's range in the tanh domain.
const VISIBLE_T0: f32 = -0.856_910_6; // tanh(0.0072 · (360 − 538))
const VISIBLE_T1: f32 = 0.970_591_35; // tanh(0.0072 · (830 − 538))
/// Normalisation A = B / (T1 − T0) of the visible pdf, per nm.
const VISIBLE_NORM: f32 = VISIBLE_B / (VISIBLE_T1 - VISIBLE_T0);

/// The visible-wavelength pdf, per nm: `A / cosh²(B(λ − 538))` on 360–830 nm, 0 outside.
#[must_use]
pub fn visible_wavelength_pdf(lambda_nm: f32) -> f32 {
    if !(LAMBDA_MIN_NM..=LAMBDA_MAX_NM).contains(&lambda_nm) {
        return 0.0;
    }
    let t = (VISIBLE_B * (lambda_nm - VISIBLE_CENTER_NM)).tanh();
    // 1 / cosh² = 1 − tanh².
    VISIBLE_NORM * (1.0 - t * t)
}

/// Inverse CDF of [`visible_wavelength_pdf`]: u ∈ [0, 1) → (λ in nm, pdf per nm).
///
/// The CDF is (tanh(B(λ − c)) − T0) / (T1 − T0), so λ = c + atanh(t)/B with t = T0 + u (T1 − T0),
/// and the pdf at that λ is A (1 − t²): one logarithm per wavelength, no hyperbolic functions.
#[inline]
#[must_use]
pub fn sample_visible_wavelength_with_pdf(u: f32) -> (f32, f32) {
    let t = VISIBLE_T0 + u * (VISIBLE_T1 - VISIBLE_T0);
    let atanh = 0.5 * ((1.0 + t) / (1.0 - t)).ln();
    let lambda = (VISIBLE_CENTER_NM + atanh / VISIBLE_B).clamp(LAMBDA_MIN_NM, LAMBDA_MAX_NM);
    (lambda, VISIBLE_NORM * (1.0 - t * t))
}

/// Inverse CDF of [`visible_wavelength_pdf`]: maps u ∈ [0, 1) to a wavelength in nm.
#[must_use]
pub fn sample_visible_wavelength(u: f32) -> f32 {
    sample_visible_wavelength_with_pdf(u).0
}

/// The uniform samples of the four wavelengths: the hero's u and u + i/4 (mod 1).
#[inline]
#[must_use]
pub fn rotated_u(u: f32) -> [f32; N_SAMPLES] {
    std::array::from_fn(|i| {
        let ui = u + i as f32 / N_SAMPLES as f32;
        if ui >= 1.0 {
            ui - 1.0
        } else {
            ui
        }
    })
}

impl SampledWavelengths {
    /// The hero wavelength and its pdf from `inverse_cdf(u)`, the secondaries from
    /// `inverse_cdf(u + i/4 mod 1)`, i = 1, 2, 3 (hero-wavelength sampling, Wilkie et al. 2014):
    /// each wavelength is marginally distributed by the same pdf.
    #[inline]
    #[must_use]
    pub fn sample_rotated(u: f32, inverse_cdf: impl Fn(f32) -> (f32, f32)) -> Self {
        let mut lambda = [0.0; N_SAMPLES];
        let mut pdf = [0.0; N_SAMPLES];
        for (i, ui) in rotated_u(u).into_iter().enumerate() {
            (lambda[i], pdf[i]) = inverse_cdf(ui);
        }
        Self {
            lambda_nm: Vec4::from_array(lambda),
            pdf: Vec4::from_array(pdf),
        }
    }

    /// Samples the hero wavelength from u ∈ [0, 1) with the visible pdf and rotates u by
    /// 1/4, 2/4, 3/4 for the secondaries.
    #[must_use]
    pub fn sample_visible(u: f32) -> Self {
        Self::sample_rotated(u, sample_visible_wavelength_with_pdf)
    }

    /// Samples the hero uniformly over 360–830 nm and rotates the others by a quarter of the
    /// range (pdf 1/470 per nm each). Used by tests and as a simple reference.
    #[must_use]
    pub fn sample_uniform(u: f32) -> Self {
        let range = LAMBDA_MAX_NM - LAMBDA_MIN_NM;
        Self::sample_rotated(u, |ui| (LAMBDA_MIN_NM + ui * range, 1.0 / range))
    }

    /// The hero wavelength, in nm.
    #[inline]
    #[must_use]
    pub fn hero_nm(&self) -> f32 {
        self.lambda_nm.x
    }

    /// True once the secondaries have been terminated.
    #[inline]
    #[must_use]
    pub fn secondary_terminated(&self) -> bool {
        self.pdf.y == 0.0
    }

    /// Drops the three secondary wavelengths (pbrt-v4's `TerminateSecondary`): their pdfs
    /// become 0 and the hero's is divided by 4, so a later `Σ f/pdf / 4` counts the hero alone.
    pub fn terminate_secondary(&mut self) {
        if self.secondary_terminated() {
            return;
        }
        self.pdf = Vec4::new(self.pdf.x / N_SAMPLES as f32, 0.0, 0.0, 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visible_pdf_integrates_to_one() {
        // Trapezoid rule over 360–830 nm at 0.01 nm.
        let n = 47_000;
        let h = (LAMBDA_MAX_NM - LAMBDA_MIN_NM) as f64 / n as f64;
        let mut sum = 0.0f64;
        for i in 0..=n {
            let l = LAMBDA_MIN_NM as f64 + i as f64 * h;
            let w = if i == 0 || i == n { 0.5 } else { 1.0 };
            sum += w * visible_wavelength_pdf(l as f32) as f64;
        }
        assert!((sum * h - 1.0).abs() < 1e-4, "∫p = {}", sum * h);
    }

    #[test]
    fn sampling_inverts_the_cdf() {
        // The fraction of samples below λ must equal the integrated pdf up to λ.
        let cut = 500.0f32;
        let n = 200_000;
        let below = (0..n)
            .filter(|&i| sample_visible_wavelength((i as f32 + 0.5) / n as f32) < cut)
            .count() as f64
            / n as f64;
        let mut cdf = 0.0f64;
        let steps = 14_000;
        let h = (cut - LAMBDA_MIN_NM) as f64 / steps as f64;
        for i in 0..steps {
            cdf += visible_wavelength_pdf(LAMBDA_MIN_NM + ((i as f64 + 0.5) * h) as f32) as f64 * h;
        }
        assert!((below - cdf).abs() < 1e-3, "{below} vs {cdf}");
    }

    #[test]
    fn constants_match_their_definitions() {
        let t0 = (VISIBLE_B * (LAMBDA_MIN_NM - VISIBLE_CENTER_NM)).tanh();
        let t1 = (VISIBLE_B * (LAMBDA_MAX_NM - VISIBLE_CENTER_NM)).tanh();
        assert!(
            (t0 - VISIBLE_T0).abs() < 1e-6 && (t1 - VISIBLE_T1).abs() < 1e-6,
            "{t0} {t1}"
        );
        // The pdf returned with a sample equals the pdf evaluated at that wavelength.
        for k in 0..1000 {
            let (l, p) = sample_visible_wavelength_with_pdf((k as f32 + 0.5) / 1000.0);
            assert!(
                (p / visible_wavelength_pdf(l) - 1.0).abs() < 1e-3,
                "{l}: {p}"
            );
        }
    }

    #[test]
    fn rotation_keeps_all_four_in_range_and_terminate_divides_hero_pdf() {
        for k in 0..100 {
            let wl = SampledWavelengths::sample_visible(k as f32 / 100.0);
            for i in 0..4 {
                assert!((LAMBDA_MIN_NM..=LAMBDA_MAX_NM).contains(&wl.lambda_nm[i]));
                assert!(wl.pdf[i] > 0.0);
            }
            let mut t = wl;
            t.terminate_secondary();
            assert_eq!(t.pdf.x, wl.pdf.x / 4.0);
            assert_eq!(t.pdf.y + t.pdf.z + t.pdf.w, 0.0);
        }
    }

    #[test]
    fn safe_div_zero_divisor_gives_zero() {
        let a = SampledSpectrum::new(1.0, 2.0, 3.0, 4.0);
        let b = SampledSpectrum::new(2.0, 0.0, 1.0, 0.0);
        assert_eq!(a.safe_div(b).to_array(), [0.5, 0.0, 3.0, 0.0]);
    }
}
