//! Thin-film interference for `KHR_materials_iridescence` (Khronos, ratified;
//! `extensions/2.0/Khronos/KHR_materials_iridescence/README.md`).
//!
//! A dielectric film of IOR n₂ and thickness d between the outside (n₁ = 1) and the base (n₃)
//! reflects, for each polarisation, the Airy sum of its multiply reflected waves (Born & Wolf,
//! *Principles of Optics*, §7.6.1; Belcour & Barla 2017, "A Practical Extension to Microfacet
//! Theory for the Modeling of Varying Iridescence", eq. 2):
//!
//! ```text
//! R = (r₁₂² + r₂₃² + 2 r₁₂ r₂₃ cos δ) / (1 + r₁₂² r₂₃² + 2 r₁₂ r₂₃ cos δ),   δ = 4π n₂ d cos θ₂ / λ
//! ```
//!
//! with the real Fresnel amplitude coefficients r of both interfaces (their signs carry the
//! half-wave phase shifts), averaged over s and p for unpolarised light. A base the film cannot
//! refract into (total internal reflection at n₂ → n₃) reflects everything. As the extension
//! specifies, the base's IOR comes from its Schlick F0 (n₃ = (1 + √F0)/(1 − √F0), F0 < 1), so a
//! metal base is a real-IOR dielectric here, and the film's Fresnel replaces the Schlick term of
//! the layer it coats, mixed by `iridescence`: `F = mix(F_schlick, F_film, iridescence)`.
//!
//! This is exact per wavelength, which is where spectral rendering differs from RGB: in spectral
//! mode each of the four hero wavelengths gets its own interference; in RGB mode each channel is
//! evaluated at one representative wavelength (the dominant wavelength of the working space's
//! primary), as an RGB renderer without spectral integration does.

use super::fresnel;
use crate::spectrum::SampledSpectrum;
use glam::Vec4;
use std::f32::consts::PI;

/// A thin film over a specular layer, and the wavelength each lane of a [`SampledSpectrum`]
/// stands for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinFilm {
    /// `iridescenceFactor × iridescenceTexture.r`, in [0, 1].
    pub factor: f32,
    /// `iridescenceIor` of the film (default 1.3).
    pub ior: f32,
    /// Film thickness in nm (`iridescenceThicknessMinimum..Maximum` by the thickness texture).
    pub thickness_nm: f32,
    /// Wavelength of each lane, nm.
    pub lambda_nm: Vec4,
}

impl ThinFilm {
    /// `mix(F_schlick(f0), F_film, factor)` per lane at cos θ = |v·h|.
    #[inline]
    #[must_use]
    pub fn fresnel(&self, f0: SampledSpectrum, cos_theta: f32) -> SampledSpectrum {
        let schlick = fresnel::schlick(f0, cos_theta);
        let film = SampledSpectrum(Vec4::from_array(std::array::from_fn(|i| {
            airy_reflectance(
                cos_theta,
                self.ior,
                self.thickness_nm,
                base_ior_from_f0(f0[i]),
                self.lambda_nm[i],
            )
        })));
        schlick * (1.0 - self.factor) + film * self.factor
    }
}

/// IOR of a dielectric whose normal-incidence reflectance from air is `f0`:
/// (1 + √F0)/(1 − √F0), with F0 clamped to [0, 0.9999].
#[inline]
#[must_use]
pub fn base_ior_from_f0(f0: f32) -> f32 {
    let s = f0.clamp(0.0, 0.9999).sqrt();
    (1.0 + s) / (1.0 - s)
}

/// Unpolarised reflectance of a film (IOR `film_ior`, `thickness_nm`) on a base of IOR
/// `base_ior`, seen from air at incidence cosine `cos_theta_1`, at wavelength `lambda_nm`.
#[inline]
#[must_use]
pub fn airy_reflectance(
    cos_theta_1: f32,
    film_ior: f32,
    thickness_nm: f32,
    base_ior: f32,
    lambda_nm: f32,
) -> f32 {
    let (n1, n2, n3) = (1.0f32, film_ior.max(1e-3), base_ior.max(1e-3));
    let c1 = cos_theta_1.abs().min(1.0);
    let sin2_1 = (1.0 - c1 * c1).max(0.0);
    let sin2_2 = sin2_1 * (n1 / n2) * (n1 / n2);
    let sin2_3 = sin2_1 * (n1 / n3) * (n1 / n3);
    if sin2_2 >= 1.0 || sin2_3 >= 1.0 {
        return 1.0;
    }
    let c2 = (1.0 - sin2_2).sqrt();
    let c3 = (1.0 - sin2_3).sqrt();
    let cos_delta = (4.0 * PI * n2 * thickness_nm.max(0.0) * c2 / lambda_nm).cos();
    let airy = |r12: f32, r23: f32| {
        let cross = 2.0 * r12 * r23 * cos_delta;
        ((r12 * r12 + r23 * r23 + cross) / (1.0 + r12 * r12 * r23 * r23 + cross)).clamp(0.0, 1.0)
    };
    let s = airy(
        (n1 * c1 - n2 * c2) / (n1 * c1 + n2 * c2),
        (n2 * c2 - n3 * c3) / (n2 * c2 + n3 * c3),
    );
    let p = airy(
        (n2 * c1 - n1 * c2) / (n2 * c1 + n1 * c2),
        (n3 * c2 - n2 * c3) / (n3 * c2 + n2 * c3),
    );
    0.5 * (s + p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_wave_coating_gives_the_antireflection_minimum() {
        // A λ/4 layer of MgF₂ (n 1.38) on crown glass (n 1.5) at normal incidence:
        // R = ((n₁n₃ − n₂²)/(n₁n₃ + n₂²))² = 0.014110 (Hecht, *Optics*, §9.9.1).
        let lambda = 550.0;
        let d = lambda / (4.0 * 1.38);
        let r = airy_reflectance(1.0, 1.38, d, 1.5, lambda);
        let expected = ((1.5f32 - 1.38 * 1.38) / (1.5 + 1.38 * 1.38)).powi(2);
        assert!((r - expected).abs() < 1e-6, "{r} vs {expected}");
        // A half-wave layer is absent (the bare glass's 0.04).
        let r_half = airy_reflectance(1.0, 1.38, 2.0 * d, 1.5, lambda);
        assert!((r_half - 0.04).abs() < 1e-6, "{r_half}");
    }

    #[test]
    fn no_film_is_the_bare_interface_at_every_angle() {
        // d = 0: the Airy sum collapses to the bare n₁ → n₃ Fresnel reflectance (Stokes).
        for k in 0..=20 {
            let c = k as f32 / 20.0;
            let r = airy_reflectance(c, 1.8, 0.0, 1.5, 500.0);
            let bare = fresnel::dielectric(c, 1.5);
            assert!((r - bare).abs() < 2e-5, "cos {c}: {r} vs {bare}");
        }
    }

    #[test]
    fn reflectance_oscillates_with_thickness_between_the_airy_bounds() {
        // For a film denser than both media (n₂ 1.8 > n₃ 1.5), the extremes over thickness at
        // normal incidence are the bare interface and ((n₂² − n₃)/(n₂² + n₃))²; every value lies
        // between them and both are reached.
        let (lo, hi) = (0.04f32, ((1.8f32 * 1.8 - 1.5) / (1.8 * 1.8 + 1.5)).powi(2));
        let (mut min, mut max) = (1.0f32, 0.0f32);
        for k in 0..2000 {
            let r = airy_reflectance(1.0, 1.8, k as f32 * 0.25, 1.5, 600.0);
            min = min.min(r);
            max = max.max(r);
        }
        assert!(
            (min - lo).abs() < 1e-4 && (max - hi).abs() < 1e-4,
            "{min} {max}"
        );
    }

    #[test]
    fn grazing_incidence_reflects_everything_and_values_stay_in_range() {
        assert!((airy_reflectance(0.0, 1.3, 300.0, 1.5, 500.0) - 1.0).abs() < 1e-6);
        for i in 0..50 {
            for j in 0..50 {
                let r = airy_reflectance(i as f32 / 49.0, 1.3, j as f32 * 20.0, 2.5, 450.0);
                assert!((0.0..=1.0).contains(&r));
            }
        }
    }

    #[test]
    fn base_ior_inverts_f0() {
        for n in [1.2f32, 1.5, 2.0, 3.5] {
            let f0 = fresnel::f0_from_ior(n);
            assert!((base_ior_from_f0(f0) - n).abs() < 1e-4);
        }
    }

    #[test]
    fn factor_mixes_schlick_and_the_film() {
        let film = ThinFilm {
            factor: 0.0,
            ior: 1.3,
            thickness_nm: 400.0,
            lambda_nm: Vec4::splat(550.0),
        };
        let f0 = SampledSpectrum::splat(0.04);
        assert_eq!(film.fresnel(f0, 0.7), fresnel::schlick(f0, 0.7));
        let full = ThinFilm {
            factor: 1.0,
            ..film
        };
        let r = airy_reflectance(0.7, 1.3, 400.0, base_ior_from_f0(0.04), 550.0);
        assert!((full.fresnel(f0, 0.7)[0] - r).abs() < 1e-6);
    }
}
