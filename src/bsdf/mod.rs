//! Scattering: BSDFs in the local shading frame.
//!
//! # Conventions (pbrt-v4 §9.1, Mitsuba 3 `BSDF`)
//!
//! - Directions are unit vectors in the local shading frame ([`Frame`]), normal = +Z, so
//!   `cos θ = w.z`. `wo` points toward the previous vertex (the camera side), `wi` toward the next
//!   vertex / the light. The side the normal points to is "outside".
//! - [`Bsdf::eval`]`(wo, wi)` returns `f(wo, wi) · |cos θi|` — **the cosine is included** — per
//!   lane of a [`SampledSpectrum`] (4 wavelengths in spectral mode; R, G, B, 0 in RGB mode). It is
//!   0 for delta lobes.
//! - [`Bsdf::sample`]`(wo, u_lobe, u)` returns a [`BsdfSample`] with `weight = eval / pdf`
//!   (the full throughput factor) and `pdf` in solid angle, or `None` when no direction could be
//!   produced (the sample's energy is absorbed). For delta lobes `pdf` is the discrete
//!   probability of the chosen lobe and `is_delta` is set; do not use it for MIS.
//! - [`Bsdf::pdf`]`(wo, wi)` is the solid-angle density with which `sample` produces `wi`
//!   (0 for delta lobes). For every non-delta lobe `sample`'s pdf equals `pdf()` and its weight
//!   equals `eval()/pdf()`, and the sampled directions are distributed as `pdf` — checked by
//!   chi-square goodness-of-fit tests in `tests/bsdf_chi2.rs`.
//! - Transmitted radiance is scaled by 1/η′² (η′ = [`BsdfSample::eta`], the relative IOR of the
//!   crossing, η_t/η_i): the integrator carries radiance. A Russian-roulette throughput estimate
//!   may multiply by η′² to undo it, as pbrt-v4 does with `etaScale`.
//! - Dispersion: a [`Dielectric`] built from a dispersive IOR curve holds η at the hero
//!   wavelength and sets `dispersive`; [`Bsdf::is_dispersive`] tells the integrator to terminate
//!   the secondary wavelengths after sampling it.
//!
//! # Public API for the integrator
//!
//! [`Bsdf::eval`], [`Bsdf::sample`], [`Bsdf::pdf`], [`Bsdf::is_delta`],
//! [`Bsdf::has_transmission`], [`Bsdf::is_dispersive`], [`Frame`], [`BsdfSample`]. Values are
//! small `Copy` structs; nothing allocates.
//!
//! # Lobes (one file each)
//!
//! [`Diffuse`] (Lambert), [`Conductor`] (smooth / rough, complex IOR), [`Dielectric`] (smooth /
//! rough, Walter et al. 2007), [`MetalRough`] (glTF 2.0 Appendix B with `KHR_materials_ior`,
//! `_specular`, `_transmission`, `_diffuse_transmission`, with a [`Clearcoat`] layer for `KHR_materials_clearcoat` and a [`ThinFilm`] for `KHR_materials_iridescence`, a [`Sheen`] for `KHR_materials_sheen`), on top of [`microfacet`] (Trowbridge–Reitz/GGX, height-correlated
//! Smith, visible-normal sampling after Heitz 2018 / Dupuy & Benyoub 2023) and [`fresnel`].

mod clearcoat;
mod conductor;
mod dielectric;
mod diffuse;
mod frame;
pub mod fresnel;
mod metal_rough;
pub mod microfacet;
pub mod sheen;
mod thin_film;

pub use clearcoat::{clearcoat_fresnel, Clearcoat, CLEARCOAT_F0};
pub use conductor::Conductor;
pub use dielectric::Dielectric;
pub use diffuse::Diffuse;
pub use frame::Frame;
pub use metal_rough::{MetalRough, MetalRoughParams, MIN_ALPHA};
pub use microfacet::TrowbridgeReitz;
pub use sheen::Sheen;
pub use thin_film::ThinFilm;

use crate::spectrum::SampledSpectrum;
use glam::{Vec2, Vec3};

/// A sampled scattering direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Sampled direction ωi in the local frame (toward the next vertex / the light).
    pub wi_local: Vec3,
    /// Throughput factor `f · |cos θi| / pdf`, per lane.
    pub weight: SampledSpectrum,
    /// Solid-angle density of ωi (for delta lobes: the discrete lobe probability).
    pub pdf: f32,
    /// True when ωi came from a Dirac delta lobe (mirror or smooth refraction).
    pub is_delta: bool,
    /// True when ωi is on the other side of the surface from ωo.
    pub is_transmission: bool,
    /// Relative IOR η_t/η_i of the crossing (1 for reflection).
    pub eta: f32,
}

/// The closed set of BSDFs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    /// Lambertian diffuse.
    Diffuse(Diffuse),
    /// Smooth or rough conductor.
    Conductor(Conductor),
    /// Smooth or rough dielectric interface.
    Dielectric(Dielectric),
    /// glTF 2.0 metallic-roughness (with transmission, ior, specular).
    MetalRough(MetalRough),
}

impl Bsdf {
    /// Lambertian diffuse of albedo ρ.
    #[must_use]
    pub fn diffuse(albedo: SampledSpectrum) -> Self {
        Self::Diffuse(Diffuse { albedo })
    }

    /// Conductor with complex IOR η + i k and GGX α (smooth below
    /// [`microfacet::SMOOTH_ALPHA`]).
    #[must_use]
    pub fn conductor(eta: SampledSpectrum, k: SampledSpectrum, alpha_x: f32, alpha_y: f32) -> Self {
        Self::Conductor(Conductor {
            eta,
            k,
            distribution: TrowbridgeReitz::new(alpha_x, alpha_y),
        })
    }

    /// Dielectric interface of relative IOR η with GGX α and a transmission tint.
    #[must_use]
    pub fn dielectric(
        eta: f32,
        alpha_x: f32,
        alpha_y: f32,
        tint: SampledSpectrum,
        dispersive: bool,
    ) -> Self {
        Self::Dielectric(Dielectric {
            eta,
            distribution: TrowbridgeReitz::new(alpha_x, alpha_y),
            tint,
            dispersive,
            thin: false,
        })
    }

    /// A thin dielectric wall (glTF transmission without a volume): see [`Dielectric::thin`].
    #[must_use]
    pub fn thin_dielectric(eta: f32, alpha_x: f32, alpha_y: f32, tint: SampledSpectrum) -> Self {
        Self::Dielectric(Dielectric {
            eta,
            distribution: TrowbridgeReitz::new(alpha_x, alpha_y),
            tint,
            dispersive: false,
            thin: true,
        })
    }

    /// glTF metallic-roughness material.
    #[must_use]
    pub fn metal_rough(params: &MetalRoughParams) -> Self {
        Self::MetalRough(MetalRough::new(params))
    }

    /// `f(wo, wi) · |cos θi|` per lane (0 for delta lobes).
    #[inline]
    #[must_use]
    pub fn eval(&self, wo_local: Vec3, wi_local: Vec3) -> SampledSpectrum {
        match self {
            Self::Diffuse(b) => b.eval(wo_local, wi_local),
            Self::Conductor(b) => b.eval(wo_local, wi_local),
            Self::Dielectric(b) => b.eval(wo_local, wi_local),
            Self::MetalRough(b) => b.eval(wo_local, wi_local),
        }
    }

    /// Samples ωi given ωo; `u_lobe` ∈ [0, 1) picks a lobe, `u` ∈ [0, 1)² the direction.
    #[inline]
    #[must_use]
    pub fn sample(&self, wo_local: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        match self {
            Self::Diffuse(b) => b.sample(wo_local, u),
            Self::Conductor(b) => b.sample(wo_local, u),
            Self::Dielectric(b) => b.sample(wo_local, u_lobe, u),
            Self::MetalRough(b) => b.sample(wo_local, u_lobe, u),
        }
    }

    /// Solid-angle density with which [`Self::sample`] produces ωi (0 for delta lobes).
    #[inline]
    #[must_use]
    pub fn pdf(&self, wo_local: Vec3, wi_local: Vec3) -> f32 {
        match self {
            Self::Diffuse(b) => b.pdf(wo_local, wi_local),
            Self::Conductor(b) => b.pdf(wo_local, wi_local),
            Self::Dielectric(b) => b.pdf(wo_local, wi_local),
            Self::MetalRough(b) => b.pdf(wo_local, wi_local),
        }
    }

    /// True when every lobe is a Dirac delta (smooth conductor or dielectric): light sampling
    /// is useless and MIS must be skipped.
    #[inline]
    #[must_use]
    pub fn is_delta(&self) -> bool {
        match self {
            Self::Diffuse(_) | Self::MetalRough(_) => false,
            Self::Conductor(b) => b.is_delta(),
            Self::Dielectric(b) => b.is_delta(),
        }
    }

    /// The share of light a smooth thin wall passes straight through (ωi = −ωo), per lane;
    /// `None` for every other BSDF ([`MetalRough::straight_transmittance`]).
    #[inline]
    #[must_use]
    pub fn straight_transmittance(&self, wo_local: Vec3) -> Option<SampledSpectrum> {
        match self {
            Self::MetalRough(b) => b.straight_transmittance(wo_local),
            _ => None,
        }
    }

    /// The BSDF without the straight transmission of [`Self::straight_transmittance`] (which the
    /// integrator then carries as a pass through the wall); other BSDFs unchanged.
    #[must_use]
    pub fn without_straight_transmission(self) -> Self {
        match self {
            Self::MetalRough(b) => Self::MetalRough(b.without_straight_transmission()),
            other => other,
        }
    }

    /// True when the BSDF can send light through the surface (by refraction, a thin wall or
    /// a lambertian transmission).
    #[inline]
    #[must_use]
    pub fn has_transmission(&self) -> bool {
        match self {
            Self::Diffuse(_) | Self::Conductor(_) => false,
            Self::Dielectric(_) => true,
            Self::MetalRough(b) => b.has_transmission() || b.has_diffuse_transmission(),
        }
    }

    /// True for a dielectric (or a transmissive metallic-roughness material) whose η is the hero
    /// wavelength's value of a dispersive curve: the integrator terminates the secondary
    /// wavelengths after refracting here.
    #[inline]
    #[must_use]
    pub fn is_dispersive(&self) -> bool {
        match self {
            Self::Dielectric(b) => b.dispersive,
            Self::MetalRough(b) => b.is_dispersive(),
            Self::Diffuse(_) | Self::Conductor(_) => false,
        }
    }
}

/// True when both directions are on the same side of the surface.
#[inline]
pub(crate) fn same_hemisphere(a: Vec3, b: Vec3) -> bool {
    a.z * b.z > 0.0
}

/// Mirror `wo` about the unit normal `n`: `−wo + 2 (wo·n) n`.
#[inline]
pub(crate) fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    -wo + n * (2.0 * wo.dot(n))
}

/// Snell refraction of `wo` through the interface with unit normal `n` (any side) and relative
/// IOR `eta` = η on the side `n` points away from / η on `n`'s side; returns the refracted
/// direction and the relative IOR η′ of the crossing, or `None` under total internal reflection
/// (pbrt-v4 §9.3 `Refract`).
#[inline]
pub(crate) fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<(Vec3, f32)> {
    let mut cos_i = n.dot(wo);
    let mut eta = eta;
    let mut n = n;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wo / eta + n * (cos_i / eta - cos_t), eta))
}

/// Cosine-weighted direction on the upper hemisphere (Malley's method over the concentric disk
/// mapping of Shirley & Chiu 1997); pdf = cos θ / π.
#[inline]
pub(crate) fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    let o = u * 2.0 - Vec2::ONE;
    let d = if o.x == 0.0 && o.y == 0.0 {
        Vec2::ZERO
    } else if o.x.abs() > o.y.abs() {
        // φ = π/4 · (y/x)
        let (sin, cos) = sin_cos_quarter_turn(std::f32::consts::FRAC_PI_4 * (o.y / o.x));
        Vec2::new(cos, sin) * o.x
    } else {
        // φ = π/2 − a with a = π/4 · (x/y): (cos φ, sin φ) = (sin a, cos a)
        let (sin, cos) = sin_cos_quarter_turn(std::f32::consts::FRAC_PI_4 * (o.x / o.y));
        Vec2::new(sin, cos) * o.y
    };
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// (sin a, cos a) for |a| ≤ π/4, from the Taylor polynomials to degree 9 and 8 (truncation
/// error below 3e-8 on that interval, under f32 rounding): the concentric mapping only needs
/// this range, where a polynomial is several times cheaper than the general `sin_cos`.
#[inline]
fn sin_cos_quarter_turn(a: f32) -> (f32, f32) {
    let a2 = a * a;
    let sin = a
        * (1.0
            + a2 * (-1.0 / 6.0
                + a2 * (1.0 / 120.0 + a2 * (-1.0 / 5040.0 + a2 * (1.0 / 362_880.0)))));
    let cos = 1.0 + a2 * (-0.5 + a2 * (1.0 / 24.0 + a2 * (-1.0 / 720.0 + a2 * (1.0 / 40_320.0))));
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turn_sin_cos_matches_libm() {
        let n = 100_000;
        let mut worst = 0.0f64;
        for i in 0..=n {
            let a = (i as f64 / n as f64 * 2.0 - 1.0) * std::f64::consts::FRAC_PI_4;
            let (s, c) = sin_cos_quarter_turn(a as f32);
            worst = worst.max((s as f64 - a.sin()).abs().max((c as f64 - a.cos()).abs()));
        }
        assert!(worst < 2e-7, "max error {worst}");
    }

    #[test]
    fn refract_obeys_snell_and_reflect_mirrors() {
        let theta = 0.6f32;
        let wo = Vec3::new(theta.sin(), 0.0, theta.cos());
        let (wt, etap) = refract(wo, Vec3::Z, 1.5).expect("no TIR from outside");
        assert_eq!(etap, 1.5);
        assert!(wt.z < 0.0);
        // sin θi = η sin θt (Snell), and the refracted ray is on the other side in the same plane.
        assert!((theta.sin() - 1.5 * (wt.x * wt.x + wt.y * wt.y).sqrt()).abs() < 1e-6);
        assert!(wt.x < 0.0 && wt.y.abs() < 1e-7);
        assert!((wt.length() - 1.0).abs() < 1e-6);
        // From inside beyond the critical angle asin(1/1.5) = 41.8°: TIR.
        let inside = Vec3::new(0.8f32.sin(), 0.0, -(0.8f32.cos()));
        assert!(refract(inside, Vec3::Z, 1.5).is_none());
        let r = reflect(wo, Vec3::Z);
        assert!((r - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-7);
    }
}
