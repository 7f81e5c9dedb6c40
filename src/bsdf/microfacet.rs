//! The Trowbridge–Reitz (GGX) microfacet distribution with Smith masking–shadowing and
//! visible-normal sampling.
//!
//! - Distribution `D(m) = 1 / (π α_x α_y ((m_x/α_x)² + (m_y/α_y)² + m_z²)²)` for m_z > 0
//!   (Trowbridge & Reitz 1975; Walter, Marschner, Li & Torrance 2007, "Microfacet Models for
//!   Refraction through Rough Surfaces", EGSR, eq. 33; anisotropic form of Heitz 2014,
//!   "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2), eq. 85).
//!   Normalised so that ∫ D(m) cos θ_m dω_m = 1.
//! - Smith `Λ(ω) = (√(1 + α²(φ) tan²θ) − 1) / 2` (Heitz 2014 eq. 86), `G1 = 1/(1 + Λ)`, and the
//!   height-correlated `G2 = 1/(1 + Λ(ωo) + Λ(ωi))` (Heitz 2014 eq. 99), which is what the glTF 2.0
//!   specification's `V_GGX` (Appendix B.3.2) equals after division by 4|n·l||n·v|.
//! - Visible normals `D_ωo(m) = G1(ωo) max(0, ωo·m) D(m) / cos θo` (Heitz 2014 eq. 16), sampled
//!   exactly with the spherical-cap method of Dupuy & Benyoub 2023, "Sampling Visible GGX Normals
//!   with Spherical Caps", Computer Graphics Forum 42(8) (an equivalent, shorter form of Heitz 2018,
//!   "Sampling the GGX Distribution of Visible Normals", JCGT 7(4)).
//!
//! α is dimensionless; glTF's perceptual roughness r maps to α = r² (glTF 2.0 Appendix B.3.2).
//! All directions are in the local shading frame (normal +Z); D is per steradian of m.

use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// Below this α (both axes) a lobe is treated as perfectly smooth (a Dirac delta), as pbrt-v4
/// does (`EffectivelySmooth`).
pub const SMOOTH_ALPHA: f32 = 1e-3;

/// Anisotropic Trowbridge–Reitz (GGX) distribution; α_x is along the frame's `s` axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrowbridgeReitz {
    alpha_x: f32,
    alpha_y: f32,
}

impl TrowbridgeReitz {
    /// From the two α values (each clamped to ≥ 0).
    #[inline]
    #[must_use]
    pub fn new(alpha_x: f32, alpha_y: f32) -> Self {
        Self {
            alpha_x: alpha_x.max(0.0),
            alpha_y: alpha_y.max(0.0),
        }
    }

    /// Isotropic distribution with α on both axes.
    #[inline]
    #[must_use]
    pub fn isotropic(alpha: f32) -> Self {
        Self::new(alpha, alpha)
    }

    /// From glTF perceptual roughness `r ∈ [0, 1]`: α = r².
    #[inline]
    #[must_use]
    pub fn from_roughness(roughness: f32) -> Self {
        Self::isotropic(roughness * roughness)
    }

    /// α along `s` (local X).
    #[inline]
    #[must_use]
    pub fn alpha_x(&self) -> f32 {
        self.alpha_x
    }

    /// α along `t` (local Y).
    #[inline]
    #[must_use]
    pub fn alpha_y(&self) -> f32 {
        self.alpha_y
    }

    /// True when both α are below [`SMOOTH_ALPHA`]: the lobe is a delta.
    #[inline]
    #[must_use]
    pub fn effectively_smooth(&self) -> bool {
        self.alpha_x.max(self.alpha_y) < SMOOTH_ALPHA
    }

    /// Microfacet normal density D(m), per steradian; 0 for m in the lower hemisphere.
    #[inline]
    #[must_use]
    pub fn d(&self, wm: Vec3) -> f32 {
        if wm.z <= 0.0 {
            return 0.0;
        }
        let x = wm.x / self.alpha_x;
        let y = wm.y / self.alpha_y;
        let e = x * x + y * y + wm.z * wm.z;
        1.0 / (PI * self.alpha_x * self.alpha_y * e * e)
    }

    /// Smith Λ(ω); infinite at grazing ω (cos θ = 0).
    #[inline]
    #[must_use]
    pub fn lambda(&self, w: Vec3) -> f32 {
        let z2 = w.z * w.z;
        if z2 == 0.0 {
            return f32::INFINITY;
        }
        let ax = self.alpha_x * w.x;
        let ay = self.alpha_y * w.y;
        let a2t2 = (ax * ax + ay * ay) / z2;
        // (√(1+x) − 1)/2 written without cancellation for small x.
        a2t2 / (2.0 * ((1.0 + a2t2).sqrt() + 1.0))
    }

    /// Smith masking G1(ω) = 1 / (1 + Λ(ω)).
    #[inline]
    #[must_use]
    pub fn g1(&self, w: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// Height-correlated masking–shadowing G2(ωo, ωi) = 1 / (1 + Λ(ωo) + Λ(ωi)).
    #[inline]
    #[must_use]
    pub fn g(&self, wo: Vec3, wi: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// Density of visible normals D_ω(m) = G1(ω) |ω·m| D(m) / |cos θ_ω|, per steradian of m.
    /// For ω below the surface this is the distribution seen from −ω (what [`Self::sample_wm`]
    /// samples); callers reject back-facing microfacets themselves.
    #[inline]
    #[must_use]
    pub fn d_visible(&self, w: Vec3, wm: Vec3) -> f32 {
        let cos = w.z.abs();
        if cos == 0.0 {
            return 0.0;
        }
        self.g1(w) / cos * self.d(wm) * w.dot(wm).abs()
    }

    /// Samples a microfacet normal m (upper hemisphere) from the visible normals seen from `w`
    /// (from −w when w is below the surface), u ∈ [0, 1)².
    #[inline]
    #[must_use]
    pub fn sample_wm(&self, w: Vec3, u: Vec2) -> Vec3 {
        // Stretch to the α = 1 configuration.
        let mut wh = Vec3::new(self.alpha_x * w.x, self.alpha_y * w.y, w.z).normalize();
        if wh.z < 0.0 {
            wh = -wh;
        }
        // Spherical cap of directions whose half vector with wh is visible (Dupuy & Benyoub 2023, Listing 3).
        let phi = 2.0 * PI * u.x;
        let z = (1.0 - u.y) * (1.0 + wh.z) - wh.z;
        let sin_theta = (1.0 - z * z).clamp(0.0, 1.0).sqrt();
        let (sin_phi, cos_phi) = phi.sin_cos();
        let h = Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, z) + wh;
        // Unstretch.
        Vec3::new(self.alpha_x * h.x, self.alpha_y * h.y, h.z.max(1e-9)).normalize()
    }

    /// Solid-angle density of ωi = reflect(ωo, m) when m is sampled by [`Self::sample_wm`]:
    /// D_ωo(m) / (4 |ωo·m|) with m the half vector (Walter et al. 2007 eq. 14). 0 if ωi is not on
    /// the side of ωo.
    #[inline]
    #[must_use]
    pub fn pdf_reflection(&self, wo: Vec3, wi: Vec3) -> f32 {
        match half_vector_reflection(wo, wi) {
            Some(wm) => self.d_visible(wo, wm) / (4.0 * wo.dot(wm).abs()),
            None => 0.0,
        }
    }

    /// Solid-angle density of the refracted ωi when m is sampled by [`Self::sample_wm`] and ωo is
    /// refracted through it: D_ωo(m) |ωi·m| / (ωi·m + ωo·m/η′)² (Walter et al. 2007 eq. 17), with
    /// η′ the relative IOR of the crossing ([`half_vector_refraction`]). 0 when ωi is on ωo's side.
    #[inline]
    #[must_use]
    pub fn pdf_refraction(&self, wo: Vec3, wi: Vec3, eta: f32) -> f32 {
        match half_vector_refraction(wo, wi, eta) {
            Some((wm, etap)) => {
                let denom = wi.dot(wm) + wo.dot(wm) / etap;
                self.d_visible(wo, wm) * wi.dot(wm).abs() / (denom * denom)
            }
            None => 0.0,
        }
    }
}

/// The reflection half vector normalize(ωo + ωi), turned into the upper hemisphere; `None` when
/// ωo and ωi are not on the same side or the half vector is degenerate.
#[inline]
#[must_use]
pub fn half_vector_reflection(wo: Vec3, wi: Vec3) -> Option<Vec3> {
    if wo.z * wi.z <= 0.0 {
        return None;
    }
    let h = wo + wi;
    let l2 = h.length_squared();
    if l2 == 0.0 {
        return None;
    }
    let h = h / l2.sqrt();
    Some(if h.z < 0.0 { -h } else { h })
}

/// The generalised refraction half vector m ∝ η′ωi + ωo (Walter et al. 2007 eq. 16), turned into
/// the upper hemisphere, with η′ = η when ωo is outside (ωo.z > 0) and 1/η when inside.
/// `None` when ωi is on ωo's side, the vector is degenerate, or m is back-facing for either
/// direction (ωo·m and ωi·m must have the signs of their cos θ).
#[inline]
#[must_use]
pub fn half_vector_refraction(wo: Vec3, wi: Vec3, eta: f32) -> Option<(Vec3, f32)> {
    if wo.z * wi.z >= 0.0 {
        return None;
    }
    let etap = if wo.z > 0.0 { eta } else { 1.0 / eta };
    let m = wi * etap + wo;
    let l2 = m.length_squared();
    if l2 == 0.0 {
        return None;
    }
    let mut m = m / l2.sqrt();
    if m.z < 0.0 {
        m = -m;
    }
    if m.dot(wi) * wi.z < 0.0 || m.dot(wo) * wo.z < 0.0 {
        return None;
    }
    Some((m, etap))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ f over the upper hemisphere by the midpoint rule in (cos θ, φ), with cos θ = 1 − t² to
    /// resolve peaked lobes near the pole.
    fn integrate_hemisphere(f: impl Fn(Vec3) -> f32) -> f64 {
        let (nt, np) = (2000, 256);
        let mut sum = 0.0f64;
        for i in 0..nt {
            let t = (i as f64 + 0.5) / nt as f64;
            let z = 1.0 - t * t;
            let dz = 2.0 * t / nt as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            for j in 0..np {
                let phi = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / np as f64;
                let w = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
                sum += f(w) as f64 * dz * 2.0 * std::f64::consts::PI / np as f64;
            }
        }
        sum
    }

    #[test]
    fn d_is_normalised_projected_area() {
        // ∫ D(m) cos θm dωm = 1 (Heitz 2014 eq. 4).
        for (ax, ay) in [(0.05, 0.05), (0.2, 0.2), (0.5, 0.5), (1.0, 1.0), (0.1, 0.6)] {
            let d = TrowbridgeReitz::new(ax, ay);
            let i = integrate_hemisphere(|m| d.d(m) * m.z);
            assert!((i - 1.0).abs() < 2e-3, "α = ({ax}, {ay}): ∫D cos = {i}");
        }
    }

    #[test]
    fn visible_normals_are_normalised() {
        // ∫ D_ωo(m) dωm = 1, equivalently ∫ max(0, ωo·m) D(m) dωm = cos θo / G1(ωo)
        // (Heitz 2014 eq. 17): checks Λ against D.
        for alpha in [0.05, 0.3, 1.0] {
            let d = TrowbridgeReitz::new(alpha, alpha * 0.7);
            for theta in [0.0f32, 0.7, 1.3, 1.55] {
                let wo = Vec3::new(theta.sin() * 0.6, theta.sin() * 0.8, theta.cos());
                let i = integrate_hemisphere(|m| {
                    if wo.dot(m) > 0.0 {
                        d.d_visible(wo, m)
                    } else {
                        0.0
                    }
                });
                assert!((i - 1.0).abs() < 3e-3, "α {alpha}, θ {theta}: {i}");
            }
        }
    }

    #[test]
    fn lambda_matches_closed_form_for_isotropic() {
        // Isotropic GGX: Λ = (−1 + √(1 + α² tan²θ)) / 2 (Walter et al. 2007 eq. 34 via Heitz eq. 86).
        let d = TrowbridgeReitz::isotropic(0.4);
        let theta = 1.1f32;
        let w = Vec3::new(theta.sin(), 0.0, theta.cos());
        let expected = (-1.0 + (1.0 + 0.16 * theta.tan().powi(2)).sqrt()) / 2.0;
        assert!((d.lambda(w) - expected).abs() < 1e-6);
    }
}
