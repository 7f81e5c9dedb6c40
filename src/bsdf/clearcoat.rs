//! The clear-coat layer of `KHR_materials_clearcoat` (Khronos glTF extension, ratified;
//! `extensions/2.0/Khronos/KHR_materials_clearcoat/README.md`, "Clearcoat" and "Implementation").
//!
//! The coat is the glTF 2.0 specular BRDF (Appendix B.3.2: GGX D, height-correlated Smith G) with
//! its own roughness (α = clearcoatRoughness²) and its own normal `Nc`, layered over the whole
//! metallic-roughness material with `fresnel_coat`, whose Schlick term uses IOR 1.5 (f0 = 0.04)
//! evaluated at `|V·Nc|` — not at the microfacet normal:
//!
//! ```text
//! clearcoat_fresnel = 0.04 + (1 − 0.04) (1 − |V·Nc|)⁵
//! clearcoat_brdf    = D(α) G(α) / (4 |V·Nc| |L·Nc|)
//! coated_material   = mix(material, clearcoat_brdf, clearcoat · clearcoat_fresnel)
//! coated_emission   = emission · (1 − clearcoat · clearcoat_fresnel)
//! ```
//!
//! (the emission part is applied where emission is evaluated, `integrator::surface::emitted`).
//!
//! V is ωo (toward the viewer) and L is ωi, so the layering is, as the extension defines it,
//! not reciprocal. With the cosine included (the `bsdf` convention), the coat's
//! `clearcoat_brdf · |L·Nc|` is D G / (4 |V·Nc|) in the coat's frame; it is 0 when ωo or ωi is
//! below the coat's normal.
//!
//! `Nc` is given in the base material's local shading frame, so a coat normal map (or a base
//! normal map the coat does not share) is a rotation of the lobe, not of the base. α is clamped
//! to ≥ [`MIN_ALPHA`](super::MIN_ALPHA) like the base, so a roughness-0 coat is a very sharp,
//! not a perfect, mirror and the material stays non-delta.

use super::frame::Frame;
use super::microfacet::{half_vector_reflection, TrowbridgeReitz};
use super::{reflect, MIN_ALPHA};
use glam::{Vec2, Vec3};

/// Normal-incidence reflectance of the coat, ((1.5 − 1)/(1.5 + 1))² (the extension's IOR 1.5).
pub const CLEARCOAT_F0: f32 = 0.04;

/// `clearcoat_fresnel` = 0.04 + 0.96 (1 − |V·Nc|)⁵ for `cos_v_nc` = V·Nc. Emission under the coat
/// is darkened by it: `coated_emission = emission · (1 − clearcoat · clearcoat_fresnel)`.
#[inline]
#[must_use]
pub fn clearcoat_fresnel(cos_v_nc: f32) -> f32 {
    let m = 1.0 - cos_v_nc.abs().min(1.0);
    let m2 = m * m;
    CLEARCOAT_F0 + (1.0 - CLEARCOAT_F0) * (m2 * m2 * m)
}

/// A clear-coat layer: weight, GGX distribution and normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearcoat {
    /// `clearcoat` = clearcoatFactor × clearcoatTexture.r, in (0, 1].
    weight: f32,
    /// GGX α of the coat.
    alpha: f32,
    /// The coat normal `Nc` in the base's local frame (+Z when untilted). Kept as a vector, its
    /// frame built when needed: the coat is part of every `Bsdf` value, whose size the path loop
    /// copies (a stored frame made uncoated metallic-roughness shading 4 % slower).
    normal: Vec3,
}

impl Clearcoat {
    /// A coat of weight `clearcoat` (clamped to [0, 1]), perceptual roughness `roughness`
    /// (α = roughness², ≥ `MIN_ALPHA`) and unit normal `normal_local` in the base's local
    /// shading frame (must have z > 0).
    #[must_use]
    pub fn new(clearcoat: f32, roughness: f32, normal_local: Vec3) -> Self {
        let r = roughness.clamp(0.0, 1.0);
        let n = normal_local.normalize_or(Vec3::Z);
        Self {
            weight: clearcoat.clamp(0.0, 1.0),
            alpha: (r * r).max(MIN_ALPHA),
            normal: n,
        }
    }

    /// The layer weight `clearcoat · clearcoat_fresnel(|ωo·Nc|)`; the base is scaled by one minus it.
    #[inline]
    #[must_use]
    pub fn layer_weight(&self, wo: Vec3) -> f32 {
        self.weight * clearcoat_fresnel(self.in_coat_frame(wo).z)
    }

    #[inline]
    fn frame(&self) -> Option<Frame> {
        (self.normal != Vec3::Z).then(|| Frame::from_normal(self.normal))
    }

    #[inline]
    fn distribution(&self) -> TrowbridgeReitz {
        TrowbridgeReitz::isotropic(self.alpha)
    }

    #[inline]
    fn in_coat_frame(&self, w: Vec3) -> Vec3 {
        match self.frame() {
            None => w,
            Some(f) => f.to_local(w),
        }
    }

    /// `clearcoat_brdf · |ωi·Nc|` (without the layer weight).
    #[inline]
    #[must_use]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> f32 {
        let (wo, wi) = (self.in_coat_frame(wo), self.in_coat_frame(wi));
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let Some(h) = half_vector_reflection(wo, wi) else {
            return 0.0;
        };
        let d = self.distribution();
        d.d(h) * d.g(wo, wi) / (4.0 * wo.z)
    }

    /// Solid-angle density of [`Self::sample`] (GGX visible normals in the coat's frame).
    #[inline]
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let (wo, wi) = (self.in_coat_frame(wo), self.in_coat_frame(wi));
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        self.distribution().pdf_reflection(wo, wi)
    }

    /// A reflected direction (in the base's local frame) from a visible normal; `None` when ωo
    /// is below the coat or the reflection goes below it.
    #[inline]
    #[must_use]
    pub fn sample(&self, wo: Vec3, u: Vec2) -> Option<Vec3> {
        let wo_c = self.in_coat_frame(wo);
        if wo_c.z <= 0.0 {
            return None;
        }
        let wm = self.distribution().sample_wm(wo_c, u);
        let wi_c = reflect(wo_c, wm);
        if wi_c.z <= 0.0 {
            return None;
        }
        Some(match self.frame() {
            None => wi_c,
            Some(f) => f.to_world(wi_c),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_weight_is_schlick_at_ior_1_5() {
        let cc = Clearcoat::new(0.5, 0.1, Vec3::Z);
        // Normal incidence: 0.5 × ((1.5 − 1)/(1.5 + 1))² = 0.5 × 0.04.
        assert!((cc.layer_weight(Vec3::Z) - 0.02).abs() < 1e-7);
        // 60°: 0.5 × (0.04 + 0.96 × 0.5⁵) = 0.035.
        let wo = Vec3::new(0.75f32.sqrt(), 0.0, 0.5);
        assert!((cc.layer_weight(wo) - 0.035).abs() < 1e-6);
    }

    #[test]
    fn a_tilted_coat_is_the_same_lobe_rotated() {
        let n = Vec3::new(0.3, -0.2, 1.0).normalize();
        let tilted = Clearcoat::new(1.0, 0.4, n);
        let flat = Clearcoat::new(1.0, 0.4, Vec3::Z);
        let f = Frame::from_normal(n);
        let (wo, wi) = (
            Vec3::new(0.2, 0.1, 0.9).normalize(),
            Vec3::new(-0.4, 0.3, 0.8).normalize(),
        );
        let (a, b) = (
            tilted.eval(f.to_world(wo), f.to_world(wi)),
            flat.eval(wo, wi),
        );
        assert!(b > 0.0 && (a - b).abs() < 1e-5 * b, "{a} vs {b}");
        assert!((tilted.layer_weight(f.to_world(wo)) - flat.layer_weight(wo)).abs() < 1e-6);
    }
}
