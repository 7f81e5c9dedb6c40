//! Conductors: smooth (a delta mirror) and rough (Torrance–Sparrow with Trowbridge–Reitz/GGX),
//! with the exact Fresnel reflectance of a complex IOR η + i k per lane.
//!
//! Rough: `f = D(m) G2(ωo, ωi) F(ωo·m) / (4 |cos θo| |cos θi|)` with m the half vector
//! (Walter et al. 2007 eq. 20; pbrt-v4 §9.6 `ConductorBxDF`), sampled from the visible normals.
//! Smooth (α < [`SMOOTH_ALPHA`](super::microfacet::SMOOTH_ALPHA)): mirror reflection with weight F(cos θo).
//! η and k are relative to the outside medium, dimensionless, per lane (wavelength or channel).
//! Two-sided: it reflects on whichever side ωo lies.

use super::microfacet::{half_vector_reflection, TrowbridgeReitz};
use super::{fresnel, reflect, same_hemisphere, BsdfSample};
use crate::spectrum::SampledSpectrum;
use glam::{Vec2, Vec3};

/// A smooth or rough conductor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    /// Real part of the relative IOR, per lane.
    pub eta: SampledSpectrum,
    /// Extinction coefficient (imaginary part of the IOR), per lane.
    pub k: SampledSpectrum,
    /// Microfacet distribution; smooth when [`TrowbridgeReitz::effectively_smooth`].
    pub distribution: TrowbridgeReitz,
}

impl Conductor {
    /// True for the delta (mirror) case.
    #[inline]
    #[must_use]
    pub fn is_delta(&self) -> bool {
        self.distribution.effectively_smooth()
    }

    /// `f · |cos θi|`; 0 for the delta case and across the surface.
    #[inline]
    #[must_use]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if self.is_delta() {
            return SampledSpectrum::ZERO;
        }
        let Some(wm) = half_vector_reflection(wo, wi) else {
            return SampledSpectrum::ZERO;
        };
        let cos_o = wo.z.abs();
        if cos_o == 0.0 || wi.z == 0.0 {
            return SampledSpectrum::ZERO;
        }
        let f = fresnel::conductor(wo.dot(wm).abs(), self.eta, self.k);
        let d = &self.distribution;
        // D G F / (4 cos_o cos_i) · cos_i
        f * (d.d(wm) * d.g(wo, wi) / (4.0 * cos_o))
    }

    /// Solid-angle pdf of [`Self::sample`]; 0 for the delta case.
    #[inline]
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_delta() || !same_hemisphere(wo, wi) {
            return 0.0;
        }
        self.distribution.pdf_reflection(wo, wi)
    }

    /// Mirror direction (delta) or visible-normal sample (rough).
    #[inline]
    #[must_use]
    pub fn sample(&self, wo: Vec3, u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        if self.is_delta() {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            return Some(BsdfSample {
                wi_local: wi,
                weight: fresnel::conductor(wo.z.abs(), self.eta, self.k),
                pdf: 1.0,
                is_delta: true,
                is_transmission: false,
                eta: 1.0,
            });
        }
        let wm = self.distribution.sample_wm(wo, u);
        let wi = reflect(wo, wm);
        if !same_hemisphere(wo, wi) || wi.z == 0.0 {
            return None;
        }
        let pdf = self.distribution.pdf_reflection(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi_local: wi,
            weight: self.eval(wo, wi) / pdf,
            pdf,
            is_delta: false,
            is_transmission: false,
            eta: 1.0,
        })
    }
}
