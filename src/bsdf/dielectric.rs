//! Dielectric interfaces: smooth (delta reflection + delta refraction) and rough (Walter,
//! Marschner, Li & Torrance 2007, "Microfacet Models for Refraction through Rough Surfaces",
//! EGSR, eqs. 20–21, with Trowbridge–Reitz/GGX and height-correlated Smith G2), as pbrt-v4 §9.5 and
//! §9.7 (`DielectricBxDF`) formulate them.
//!
//! - `eta` is the scalar relative IOR η_inside / η_outside (the side the normal points to is
//!   outside). For dispersive glass the integrator passes η at the hero wavelength, sets
//!   [`Dielectric::dispersive`], and terminates the secondary wavelengths itself after any event
//!   at this interface (pbrt-v4 does the same: the Fresnel weight is also computed with the
//!   hero's η only).
//! - **Radiance scaling**: the integrator carries radiance, so transmitted values are divided by
//!   η′² where η′ = η_t/η_i is the relative IOR of the crossing (Veach 1997, §5.2; pbrt-v4
//!   `TransportMode::Radiance`). The result obeys the generalised reciprocity
//!   `f(ωo, ωi) η_i² = f(ωi, ωo) η_o²`, with η_i, η_o the indices on ωi's and ωo's sides.
//! - `tint` multiplies transmission only (glTF `KHR_materials_transmission` colour = baseColor);
//!   reflection is untinted, as in the glTF specification.
//! - The discrete choice between reflection and refraction has probability R/(R + T) with R the
//!   exact Fresnel reflectance at the sampled microfacet, so a clear smooth dielectric has weight
//!   1 on reflection and `tint/η′²` on refraction.
//!
//! Energy: for a smooth interface R + T = 1 (checked against the Fresnel transmission
//! coefficients in the tests); rough interfaces lose the multiple-scattering energy of the
//! single-scattering microfacet model.

use super::microfacet::{half_vector_reflection, half_vector_refraction, TrowbridgeReitz};
use super::{fresnel, reflect, refract, BsdfSample};
use crate::spectrum::SampledSpectrum;
use glam::{Vec2, Vec3};

/// A smooth or rough dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric {
    /// Relative IOR η_inside / η_outside (> 0).
    pub eta: f32,
    /// Microfacet distribution; smooth when [`TrowbridgeReitz::effectively_smooth`].
    pub distribution: TrowbridgeReitz,
    /// Multiplier of transmitted light per lane (1 for clear glass).
    pub tint: SampledSpectrum,
    /// True when `eta` was taken at the hero wavelength of a dispersive IOR curve: the
    /// integrator must terminate the secondary wavelengths after scattering here.
    pub dispersive: bool,
}

impl Dielectric {
    /// True for the delta (smooth) case.
    #[inline]
    #[must_use]
    pub fn is_delta(&self) -> bool {
        self.distribution.effectively_smooth()
    }

    /// `f · |cos θi|` (reflection and refraction); 0 for the delta case.
    #[inline]
    #[must_use]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if self.is_delta() || wo.z == 0.0 || wi.z == 0.0 {
            return SampledSpectrum::ZERO;
        }
        let d = &self.distribution;
        if wo.z * wi.z > 0.0 {
            let Some(wm) = half_vector_reflection(wo, wi) else {
                return SampledSpectrum::ZERO;
            };
            if wm.dot(wi) * wi.z < 0.0 || wm.dot(wo) * wo.z < 0.0 {
                return SampledSpectrum::ZERO;
            }
            let f = fresnel::dielectric(wo.dot(wm), self.eta);
            // D G F / (4 |cos_o cos_i|) · |cos_i|
            SampledSpectrum::splat(d.d(wm) * d.g(wo, wi) * f / (4.0 * wo.z.abs()))
        } else {
            let Some((wm, etap)) = half_vector_refraction(wo, wi, self.eta) else {
                return SampledSpectrum::ZERO;
            };
            let t = 1.0 - fresnel::dielectric(wo.dot(wm), self.eta);
            let denom = wi.dot(wm) + wo.dot(wm) / etap;
            // T D G |ωi·m||ωo·m| / (|cos_i cos_o| denom²) / η′² · |cos_i|
            let ft = t * d.d(wm) * d.g(wo, wi) * (wi.dot(wm) * wo.dot(wm)).abs()
                / (wo.z.abs() * denom * denom)
                / (etap * etap);
            self.tint * ft
        }
    }

    /// Solid-angle pdf of [`Self::sample`]; 0 for the delta case.
    #[inline]
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_delta() || wo.z == 0.0 || wi.z == 0.0 {
            return 0.0;
        }
        let d = &self.distribution;
        if wo.z * wi.z > 0.0 {
            let Some(wm) = half_vector_reflection(wo, wi) else {
                return 0.0;
            };
            if wm.dot(wi) * wi.z < 0.0 || wm.dot(wo) * wo.z < 0.0 {
                return 0.0;
            }
            let r = fresnel::dielectric(wo.dot(wm), self.eta);
            d.d_visible(wo, wm) / (4.0 * wo.dot(wm).abs()) * r
        } else {
            let Some((wm, etap)) = half_vector_refraction(wo, wi, self.eta) else {
                return 0.0;
            };
            let t = 1.0 - fresnel::dielectric(wo.dot(wm), self.eta);
            let denom = wi.dot(wm) + wo.dot(wm) / etap;
            d.d_visible(wo, wm) * wi.dot(wm).abs() / (denom * denom) * t
        }
    }

    /// Samples reflection with probability R/(R + T) at the sampled microfacet (`u_lobe`), else
    /// refraction. Delta for the smooth case (pdf = the discrete probability).
    #[inline]
    #[must_use]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        if self.is_delta() {
            let r = fresnel::dielectric(wo.z, self.eta);
            let t = 1.0 - r;
            if u_lobe < r {
                return Some(BsdfSample {
                    wi_local: Vec3::new(-wo.x, -wo.y, wo.z),
                    weight: SampledSpectrum::ONE,
                    pdf: r,
                    is_delta: true,
                    is_transmission: false,
                    eta: 1.0,
                });
            }
            let (wi, etap) = refract(wo, Vec3::Z, self.eta)?;
            if wi.z == 0.0 || t <= 0.0 {
                return None;
            }
            return Some(BsdfSample {
                wi_local: wi,
                weight: self.tint / (etap * etap),
                pdf: t,
                is_delta: true,
                is_transmission: true,
                eta: etap,
            });
        }
        let d = &self.distribution;
        let wm = d.sample_wm(wo, u);
        let r = fresnel::dielectric(wo.dot(wm), self.eta);
        let t = 1.0 - r;
        if u_lobe < r {
            let wi = reflect(wo, wm);
            if wo.z * wi.z <= 0.0 {
                return None;
            }
            let pdf = d.d_visible(wo, wm) / (4.0 * wo.dot(wm).abs()) * r;
            let f = d.d(wm) * d.g(wo, wi) * r / (4.0 * wo.z.abs());
            if pdf.is_nan() || pdf <= 0.0 {
                return None;
            }
            Some(BsdfSample {
                wi_local: wi,
                weight: SampledSpectrum::splat(f / pdf),
                pdf,
                is_delta: false,
                is_transmission: false,
                eta: 1.0,
            })
        } else {
            let (wi, etap) = refract(wo, wm, self.eta)?;
            if wo.z * wi.z >= 0.0 || wi.z == 0.0 {
                return None;
            }
            let denom = wi.dot(wm) + wo.dot(wm) / etap;
            let pdf = d.d_visible(wo, wm) * wi.dot(wm).abs() / (denom * denom) * t;
            let ft = t * d.d(wm) * d.g(wo, wi) * (wi.dot(wm) * wo.dot(wm)).abs()
                / (wo.z.abs() * denom * denom)
                / (etap * etap);
            if pdf.is_nan() || pdf <= 0.0 {
                return None;
            }
            Some(BsdfSample {
                wi_local: wi,
                weight: self.tint * (ft / pdf),
                pdf,
                is_delta: false,
                is_transmission: true,
                eta: etap,
            })
        }
    }
}
