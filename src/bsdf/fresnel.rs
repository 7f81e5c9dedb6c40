//! Fresnel reflectance: exact unpolarised dielectric, exact conductor (complex IOR), Schlick.
//!
//! - [`dielectric`]: the Fresnel equations for unpolarised light at a smooth interface between two
//!   dielectrics (Born & Wolf, *Principles of Optics*, §1.5.2; pbrt-v4 §9.5.1 `FrDielectric`),
//!   with total internal reflection.
//! - [`conductor`]: the same equations with a complex relative IOR η + i k (pbrt-v4 §9.5.2
//!   `FrComplex`), evaluated lane by lane, so each of the four wavelengths (or R, G, B) has its own
//!   η and k.
//! - [`schlick`]: Schlick 1994, "An Inexpensive BRDF Model for Physically-based Rendering",
//!   CGF 13(3), eq. 15, as the glTF 2.0 specification (Appendix B.3.4) uses it.
//!
//! All reflectances are dimensionless in [0, 1]. `cos_theta_i` is the cosine between the incident
//! direction and the (micro)surface normal; for [`dielectric`] a negative cosine means the light
//! arrives from inside (the side the normal does not point to) and η is inverted.
//! `eta` is always the relative IOR η_inside / η_outside.

use crate::spectrum::SampledSpectrum;

/// Unpolarised Fresnel reflectance of a smooth dielectric interface with relative IOR
/// `eta` = η_inside / η_outside; returns 1 under total internal reflection.
#[inline]
#[must_use]
pub fn dielectric(cos_theta_i: f32, eta: f32) -> f32 {
    let mut cos_i = cos_theta_i.clamp(-1.0, 1.0);
    let mut eta = eta;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (r_parl * r_parl + r_perp * r_perp)
}

/// Minimal complex number for [`conductor`] (kept private: the only complex maths in the crate).
#[derive(Clone, Copy)]
struct Complex {
    re: f32,
    im: f32,
}

impl Complex {
    #[inline]
    fn new(re: f32, im: f32) -> Self {
        Self { re, im }
    }
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    #[inline]
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    #[inline]
    fn scale(self, s: f32) -> Self {
        Self::new(self.re * s, self.im * s)
    }
    #[inline]
    fn norm(self) -> f32 {
        self.re * self.re + self.im * self.im
    }
    #[inline]
    fn div(self, o: Self) -> Self {
        let d = o.norm();
        Self::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    /// Principal square root, computed without cancellation.
    #[inline]
    fn sqrt(self) -> Self {
        let r = self.norm().sqrt();
        if r == 0.0 {
            return Self::new(0.0, 0.0);
        }
        if self.re >= 0.0 {
            let t = (0.5 * (r + self.re)).sqrt();
            Self::new(t, self.im / (2.0 * t))
        } else {
            let t = (0.5 * (r - self.re)).sqrt();
            Self::new(self.im.abs() / (2.0 * t), t.copysign(self.im))
        }
    }
}

#[inline]
fn conductor_lane(cos_i: f32, eta: f32, k: f32) -> f32 {
    let eta = Complex::new(eta, k);
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = Complex::new(sin2_i, 0.0).div(eta.mul(eta));
    let cos_t = Complex::new(1.0, 0.0).sub(sin2_t).sqrt();
    let eci = eta.scale(cos_i);
    let ci = Complex::new(cos_i, 0.0);
    let ect = eta.mul(cos_t);
    let r_parl = eci.sub(cos_t).div(eci.add(cos_t));
    let r_perp = ci.sub(ect).div(ci.add(ect));
    0.5 * (r_parl.norm() + r_perp.norm())
}

/// Unpolarised Fresnel reflectance of a conductor with complex relative IOR `eta + i k`, per lane.
/// `cos_theta_i` is clamped to [0, 1] (conductors are opaque: light only arrives from outside).
#[inline]
#[must_use]
pub fn conductor(cos_theta_i: f32, eta: SampledSpectrum, k: SampledSpectrum) -> SampledSpectrum {
    let c = cos_theta_i.clamp(0.0, 1.0);
    SampledSpectrum::new(
        conductor_lane(c, eta[0], k[0]),
        conductor_lane(c, eta[1], k[1]),
        conductor_lane(c, eta[2], k[2]),
        conductor_lane(c, eta[3], k[3]),
    )
}

/// Schlick's approximation `F = f0 + (1 − f0)(1 − |cos θ|)⁵` (f90 = 1), per lane.
#[inline]
#[must_use]
pub fn schlick(f0: SampledSpectrum, cos_theta: f32) -> SampledSpectrum {
    let m = (1.0 - cos_theta.abs()).clamp(0.0, 1.0);
    let m2 = m * m;
    let w = m2 * m2 * m;
    f0 + (SampledSpectrum::ONE - f0) * w
}

/// Normal-incidence reflectance `((η − 1)/(η + 1))²` of a dielectric with relative IOR `eta`
/// (glTF 2.0 / KHR_materials_ior: 0.04 at η = 1.5).
#[inline]
#[must_use]
pub fn f0_from_ior(eta: f32) -> f32 {
    let r = (eta - 1.0) / (eta + 1.0);
    r * r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectric_normal_incidence_is_the_textbook_value() {
        // ((n − 1)/(n + 1))², Born & Wolf eq. 1.5.(23) at θ = 0.
        for n in [1.33f32, 1.5, 2.4] {
            let expected = ((n - 1.0) / (n + 1.0)).powi(2);
            assert!((dielectric(1.0, n) - expected).abs() < 1e-6);
            // Same from inside (reciprocal at normal incidence).
            assert!((dielectric(-1.0, n) - expected).abs() < 1e-6);
        }
    }

    #[test]
    fn conductor_with_zero_k_is_the_dielectric() {
        for i in 0..=20 {
            let c = i as f32 / 20.0;
            let fc = conductor(c, SampledSpectrum::splat(1.5), SampledSpectrum::ZERO);
            assert!((fc[0] - dielectric(c, 1.5)).abs() < 2e-6, "cos {c}");
        }
    }

    #[test]
    fn schlick_endpoints() {
        let f0 = SampledSpectrum::new(0.04, 0.5, 1.0, 0.0);
        assert_eq!(schlick(f0, 1.0), f0);
        assert!(
            (schlick(f0, 0.0) - SampledSpectrum::ONE)
                .max_element()
                .abs()
                < 1e-7
        );
        assert!((f0_from_ior(1.5) - 0.04).abs() < 1e-7);
    }
}
