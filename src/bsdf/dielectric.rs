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
//! - **Thin walls** ([`Dielectric::thin`]; glTF `KHR_materials_transmission` without a
//!   `KHR_materials_volume` thickness): a sheet with air on both sides. The specification models
//!   it as one microfacet event whose transmitted direction is the *mirror image of the reflected
//!   one through the surface plane* (`specular_btdf` with `l` mirrored: "the direction of the
//!   refracted ray is unchanged"), split by the same Fresnel R : 1 − R at the microfacet, so
//!   a smooth sheet passes light straight through. Both sides act alike, transmitted radiance is
//!   not scaled (no change of medium), and there is no total internal reflection.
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
    /// True for a thin wall (see the module doc): transmission does not refract.
    pub thin: bool,
}

/// `v` mirrored through the surface plane (z → −z).
#[inline]
fn mirror(v: Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, -v.z)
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
        if self.thin {
            return self.thin_eval(wo, wi);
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
        if self.thin {
            return self.thin_pdf(wo, wi);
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
        if self.thin {
            return self.thin_sample(wo, u_lobe, u);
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

/// The thin wall, evaluated with ωo turned to the upper side (both sides act alike).
impl Dielectric {
    /// `(ωi mirrored into ωo's hemisphere, true if that was a transmission)`, both with ωo
    /// turned to +z.
    #[inline]
    fn thin_frame(wo: Vec3, wi: Vec3) -> (Vec3, Vec3, bool) {
        let s = wo.z.signum();
        let (wo, wi) = (
            Vec3::new(wo.x, wo.y, wo.z * s),
            Vec3::new(wi.x, wi.y, wi.z * s),
        );
        let transmitted = wi.z < 0.0;
        (wo, if transmitted { mirror(wi) } else { wi }, transmitted)
    }

    /// The microfacet normal of the reflection ωo → ωr (ωo, ωr above), valid on both sides.
    #[inline]
    fn thin_normal(wo: Vec3, wr: Vec3) -> Option<Vec3> {
        half_vector_reflection(wo, wr).filter(|wm| wm.dot(wo) > 0.0 && wm.dot(wr) > 0.0)
    }

    /// Fresnel reflectance of the sheet's microfacet at `cos_o` = ωo·m (from outside).
    #[inline]
    fn thin_fresnel(&self, cos_o: f32) -> f32 {
        fresnel::dielectric(cos_o.abs(), self.eta)
    }

    #[inline(never)]
    fn thin_eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        let (wo, wr, transmitted) = Self::thin_frame(wo, wi);
        let Some(wm) = Self::thin_normal(wo, wr) else {
            return SampledSpectrum::ZERO;
        };
        let d = &self.distribution;
        let r = self.thin_fresnel(wo.dot(wm));
        // D G / (4 cos_o cos_r) · cos_r, with cos_r = |cos_i| (ωr mirrors ωi).
        let f = d.d(wm) * d.g(wo, wr) / (4.0 * wo.z);
        if transmitted {
            self.tint * (f * (1.0 - r))
        } else {
            SampledSpectrum::splat(f * r)
        }
    }

    #[inline(never)]
    fn thin_pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let (wo, wr, transmitted) = Self::thin_frame(wo, wi);
        let Some(wm) = Self::thin_normal(wo, wr) else {
            return 0.0;
        };
        let r = self.thin_fresnel(wo.dot(wm));
        let lobe = if transmitted { 1.0 - r } else { r };
        self.distribution.d_visible(wo, wm) / (4.0 * wo.dot(wm)) * lobe
    }

    #[inline(never)]
    fn thin_sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        let s = wo.z.signum();
        let wo_up = Vec3::new(wo.x, wo.y, wo.z * s);
        let back = |v: Vec3| Vec3::new(v.x, v.y, v.z * s);
        if self.is_delta() {
            let r = self.thin_fresnel(wo_up.z);
            let reflected = u_lobe < r;
            let wr = Vec3::new(-wo_up.x, -wo_up.y, wo_up.z);
            return Some(BsdfSample {
                wi_local: back(if reflected { wr } else { mirror(wr) }),
                weight: if reflected {
                    SampledSpectrum::ONE
                } else {
                    self.tint
                },
                pdf: if reflected { r } else { 1.0 - r },
                is_delta: true,
                is_transmission: !reflected,
                eta: 1.0,
            })
            .filter(|bs| bs.pdf > 0.0);
        }
        let d = &self.distribution;
        let wm = d.sample_wm(wo_up, u);
        let wr = reflect(wo_up, wm);
        if wr.z <= 0.0 {
            return None;
        }
        let r = self.thin_fresnel(wo_up.dot(wm));
        let reflected = u_lobe < r;
        let lobe = if reflected { r } else { 1.0 - r };
        // As `thin_pdf` and `thin_eval`, at the sampled microfacet.
        let pdf = d.d_visible(wo_up, wm) / (4.0 * wo_up.dot(wm)) * lobe;
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let f = d.d(wm) * d.g(wo_up, wr) / (4.0 * wo_up.z) * lobe;
        Some(BsdfSample {
            wi_local: back(if reflected { wr } else { mirror(wr) }),
            weight: if reflected {
                SampledSpectrum::splat(f / pdf)
            } else {
                self.tint * (f / pdf)
            },
            pdf,
            is_delta: false,
            is_transmission: !reflected,
            eta: 1.0,
        })
    }
}
