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
    if eta == 0.0 && k == 0.0 {
        // Not a material: the RGB carrier's unused fourth lane (R, G, B, 0), which must stay a
        // finite 0 — the equations divide by η + i k, and one NaN lane made the integrator
        // reject every sample that met a conductor in RGB mode.
        return 0.0;
    }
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

    #[test]
    fn brewster_angle_kills_p_polarisation() {
        // At θB = atan(n), r_p = 0 and R = R_s / 2 with R_s = sin²(θi − θt)/sin²(θi + θt)
        // (Fresnel's sine law, Born & Wolf eq. 1.5.(21a)). n = 1.5: R = 0.0739645.
        let n = 1.5f64;
        let tb = n.atan();
        let tt = (tb.sin() / n).asin();
        let expected = ((tb - tt).sin() / (tb + tt).sin()).powi(2) / 2.0;
        assert!((expected - 0.073_964_5).abs() < 1e-6);
        let r = dielectric(tb.cos() as f32, n as f32) as f64;
        assert!((r - expected).abs() < 2e-6, "{r} vs {expected}");
    }

    #[test]
    fn total_internal_reflection_beyond_the_critical_angle() {
        // From inside glass (cos θ < 0), θc = asin(1/1.5) = 41.81°.
        let tc = (1.0f32 / 1.5).asin();
        assert_eq!(dielectric(-(tc + 0.01).cos(), 1.5), 1.0);
        assert_eq!(dielectric(-(45f32.to_radians()).cos(), 1.5), 1.0);
        let below = dielectric(-(tc - 0.01).cos(), 1.5);
        assert!(below < 1.0 && below > 0.3, "{below}");
        // Inside at normal incidence: the same 0.04 as outside.
        assert!((dielectric(-1.0, 1.5) - 0.04).abs() < 1e-6);
    }

    #[test]
    fn reflectance_plus_transmittance_is_one() {
        // T from the Fresnel amplitude transmission coefficients (Born & Wolf eq. 1.5.(20)):
        // t_s = 2 cos i / (cos i + n cos t), t_p = 2 cos i / (n cos i + cos t),
        // T = n cos t / cos i · (t_s² + t_p²)/2. R + T must be 1.
        let n = 1.5f64;
        for k in 0..=18 {
            let ti = (k as f64 * 5.0).min(89.9).to_radians();
            let (ci, tt) = (ti.cos(), (ti.sin() / n).asin());
            let ct = tt.cos();
            let ts = 2.0 * ci / (ci + n * ct);
            let tp = 2.0 * ci / (n * ci + ct);
            let t = n * ct / ci * (ts * ts + tp * tp) / 2.0;
            let r = dielectric(ci as f32, n as f32) as f64;
            assert!((r + t - 1.0).abs() < 2e-6, "θ {ti}: R {r} T {t}");
        }
    }

    /// pbrt-v3's real-arithmetic conductor Fresnel (`FrConductor`, after Born & Wolf §14.2), in f64:
    /// an independent formulation of the complex equations.
    fn conductor_reference(cos_i: f64, eta: f64, k: f64) -> f64 {
        let c2 = cos_i * cos_i;
        let s2 = 1.0 - c2;
        let (eta2, k2) = (eta * eta, k * k);
        let t0 = eta2 - k2 - s2;
        let a2b2 = (t0 * t0 + 4.0 * eta2 * k2).sqrt();
        let t1 = a2b2 + c2;
        let a = (0.5 * (a2b2 + t0)).sqrt();
        let t2 = 2.0 * cos_i * a;
        let rs = (t1 - t2) / (t1 + t2);
        let t3 = c2 * a2b2 + s2 * s2;
        let t4 = t2 * s2;
        let rp = rs * (t3 - t4) / (t3 + t4);
        0.5 * (rp + rs)
    }

    #[test]
    fn gold_at_550_nm() {
        // Johnson & Christy 1972 (Phys. Rev. B 6, 4370), Au at 2.26 eV (548.6 nm):
        // n = 0.43, k = 2.455. Normal-incidence reflectance ((n−1)² + k²)/((n+1)² + k²) = 0.7869.
        let (n, k) = (0.43f32, 2.455f32);
        let r0 = fresnel_gold(1.0, n, k);
        assert!((r0 - 0.786_92).abs() < 1e-4, "{r0}");
        for deg in [0.0f64, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0] {
            let c = deg.to_radians().cos();
            let expected = conductor_reference(c, n as f64, k as f64);
            let got = fresnel_gold(c as f32, n, k) as f64;
            assert!((got - expected).abs() < 1e-5, "{deg}°: {got} vs {expected}");
        }
        // Spectral lanes are independent: a different (η, k) per lane.
        let f = conductor(
            0.5,
            SampledSpectrum::new(0.43, 1.5, 0.2, 1.0),
            SampledSpectrum::new(2.455, 0.0, 3.0, 0.0),
        );
        assert!((f[0] as f64 - conductor_reference(0.5, 0.43, 2.455)).abs() < 1e-5);
        assert!((f[1] - dielectric(0.5, 1.5)).abs() < 1e-5);
        assert!((f[2] as f64 - conductor_reference(0.5, 0.2, 3.0)).abs() < 1e-5);
        assert!(f[3].abs() < 1e-7, "η = 1, k = 0 reflects nothing: {}", f[3]);
        // The RGB carrier's padding lane (η = k = 0) stays finite and 0.
        let rgb = conductor(
            0.7,
            SampledSpectrum::new(0.43, 0.5, 1.2, 0.0),
            SampledSpectrum::new(2.455, 2.0, 1.8, 0.0),
        );
        assert!(rgb.is_finite() && rgb[3] == 0.0, "{rgb:?}");
    }

    fn fresnel_gold(c: f32, n: f32, k: f32) -> f32 {
        conductor(c, SampledSpectrum::splat(n), SampledSpectrum::splat(k))[0]
    }
}
