//! Lambertian diffuse reflection, `f = ρ/π`, with cosine-weighted sampling
//! (pbrt-v4 §9.2 `DiffuseBxDF`; Mitsuba 3 `diffuse`). Two-sided: it reflects on whichever side
//! ωo lies. ρ (albedo) is dimensionless in [0, 1] per lane.

use super::{same_hemisphere, sample_cosine_hemisphere, BsdfSample};
use crate::spectrum::SampledSpectrum;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Lambertian reflector of albedo ρ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diffuse {
    /// Albedo ρ per lane (hemispherical reflectance), dimensionless in [0, 1].
    pub albedo: SampledSpectrum,
}

impl Diffuse {
    /// `ρ/π · |cos θi|` when ωo and ωi are on the same side, else 0.
    #[inline]
    #[must_use]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if !same_hemisphere(wo, wi) {
            return SampledSpectrum::ZERO;
        }
        self.albedo * (FRAC_1_PI * wi.z.abs())
    }

    /// `|cos θi| / π` on ωo's side.
    #[inline]
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if !same_hemisphere(wo, wi) {
            return 0.0;
        }
        wi.z.abs() * FRAC_1_PI
    }

    /// Cosine-weighted direction on ωo's side; weight = ρ.
    #[inline]
    #[must_use]
    pub fn sample(&self, wo: Vec3, u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let mut wi = sample_cosine_hemisphere(u);
        if wo.z < 0.0 {
            wi.z = -wi.z;
        }
        let pdf = wi.z.abs() * FRAC_1_PI;
        if pdf == 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi_local: wi,
            weight: self.albedo,
            pdf,
            is_delta: false,
            is_transmission: false,
            eta: 1.0,
        })
    }
}
