//! The glTF 2.0 metallic-roughness BRDF (glTF 2.0 specification, Appendix B "BRDF
//! Implementation", B.2–B.3), with `KHR_materials_ior`, `KHR_materials_specular`,
//! `KHR_materials_transmission` and `KHR_materials_diffuse_transmission`.
//!
//! With α = roughness², `V = G2 / (4 |n·l| |n·v|)` (height-correlated Smith, B.3.2),
//! `specular_brdf = V · D` (GGX, B.3.2), `diffuse_brdf = baseColor / π` (B.3.3) and the Schlick
//! Fresnel terms of B.3.4 evaluated at |v·h|:
//!
//! ```text
//! metal_brdf      = specular_brdf · (baseColor + (1 − baseColor)(1 − |v·h|)⁵)       (conductor_fresnel)
//! f0              = min(((ior − 1)/(ior + 1))² · specularColor, 1)                    (KHR_materials_ior, _specular)
//! Fr              = f0 + (1 − f0)(1 − |v·h|)⁵
//! dielectric_brdf = (1 − specular · Fr) · diffuse_brdf + specular · Fr · specular_brdf  (fresnel_mix)
//! f               = (1 − metallic) · [(1 − transmission) · dielectric_brdf + transmission · btdf]
//!                   + metallic · metal_brdf
//! ```
//!
//! Deviations, each deliberate:
//! - `KHR_materials_specular` weights the diffuse by `1 − specular · max_value(Fr)` (max over
//!   R, G, B). Here the four lanes are wavelengths, so the max is taken lane-wise; both agree
//!   whenever specularColor is grey (in particular without the extension).
//! - The transmission part (`KHR_materials_transmission`, which mixes a microfacet BTDF with the
//!   specular reflection layer) is a full rough dielectric interface ([`Dielectric`], Walter et al.
//!   2007) with the exact Fresnel reflectance instead of Schlick, tinted by baseColor on
//!   transmission. Rays refract into volumes (`KHR_materials_volume`) and must see total internal
//!   reflection on the way out, which Schlick cannot give. `specular`/`specularColor` do not
//!   affect it.
//! - α is clamped to ≥ [`MIN_ALPHA`] so the whole material stays non-delta (an explicit
//!   roughness 0 renders as a very sharp, not perfect, mirror).
//! - Sides: with transmission into a volume (`KHR_materials_volume` thickness > 0) the material
//!   is an interface — from inside (ωo.z < 0) only the dielectric part acts, scaled by
//!   (1 − metallic)·transmission. Without transmission, or with a thin-walled transmission (glTF's
//!   default: no volume), it is two-sided (mirrored to ωo's side), as most glTF viewers render
//!   back faces; a thin wall transmits along the mirror image of the specular reflection
//!   ([`Dielectric::thin`]), unrefracted, so its transmission strategy samples the specular
//!   lobe's visible normals and mirrors the result.
//!
//! `KHR_materials_clearcoat` ([`Clearcoat`], `clearcoat.rs`) layers a GGX coat over all of this:
//! `f_coated = (1 − w) f + w · clearcoat_brdf` with `w = clearcoat · clearcoat_fresnel(ωo)`.
//! Here the coat lobe counts only where ωi is above both the coat normal and the shading normal
//! (a tilted coat normal cannot reflect below the surface). Light leaving a coated transmissive
//! material from inside is scaled by `1 − w` evaluated at ωi, the same layer crossed the other
//! way. Without a coat (`clearcoat` = 0) nothing of this is evaluated.
//!
//! `KHR_materials_iridescence` ([`ThinFilm`], `thin_film.rs`) replaces both Schlick terms above
//! (the metal's and the dielectric's `Fr`) by `mix(Schlick, thin-film Airy reflectance,
//! iridescence)`, the film's base IOR taken from the respective F0; the sampling estimates keep
//! Schlick, and the transmission interface keeps its exact Fresnel without the film.
//!
//! `KHR_materials_sheen` ([`Sheen`], `sheen.rs`) sits between the two: `f_sheened = sheen_brdf +
//! f · (1 − max(sheenColor) E(ωo))`, and the coat goes over that (the extension's order). Light
//! leaving a transmissive material from inside is scaled by the albedo scaling at ωi. Without a
//! sheen nothing of it is evaluated.
//!
//! `KHR_materials_anisotropy` makes the GGX distribution of all specular lobes (the metal's, the
//! dielectric's and the transmission interface's) anisotropic: `α_x = mix(α, 1, strength²)` along
//! the local `s` axis, which the caller aligns with the anisotropy direction, and `α_y = α`
//! (the extension's `BRDF_specularAnisotropicGGX`, whose `D_GGX_anisotropic` and
//! `V_GGX_anisotropic` are Heitz 2014 eqs. 85–86 with the height-correlated G2). The lobe
//! selection estimates do not depend on α and stay as they are.
//!
//! `KHR_materials_diffuse_transmission` (Khronos, `extensions/2.0/Khronos/
//! KHR_materials_diffuse_transmission/README.md`, "Material Structure Updates") splits the
//! dielectric base's diffuse lobe: `fresnel_mix(base = mix(diffuse_brdf(baseColor),
//! diffuse_btdf(diffuseTransmissionColor), dt), layer = specular_brdf)`, with `diffuse_btdf =
//! color/π` on the side opposite ωo. The specular layer's `1 − specular · Fr` weights the
//! transmitted lobe too, Fr taken at the half vector of ωo and ωi mirrored into ωo's
//! hemisphere (the thin-wall convention of [`Dielectric::thin`]; the pair is reciprocal).
//! `KHR_materials_transmission` takes precedence, as the extension's "Combining" section
//! states: `f = (1 − metallic) · [(1 − transmission) · dielectric_with_dt + transmission ·
//! btdf] + metallic · metal_brdf`. The lambertian transmission does not refract (η′ = 1) and
//! the material stays two-sided: light arriving from behind a sheet is transmitted to the
//! viewer. With a `KHR_materials_volume` the transmitted ray is the same lambertian direction
//! and simply enters the closed mesh: the integrator applies the volume's attenuation on the
//! way to the next (back-face) hit, and inside, the two-sided surface transmits light back out
//! by the same lobe. Where `KHR_materials_transmission` makes the surface an interface (ωo
//! inside is not mirrored), the lambertian lobe from inside leads out through it, weighted as
//! from outside.
//!
//! Sampling (from outside): one of three strategies is picked with probabilities proportional
//! to estimated albedos at cos θo — diffuse (cosine-weighted), specular reflection (GGX
//! visible normals, shared by the metal, dielectric and transmission-interface reflections), and
//! refraction (visible normal + Snell); with a coat, a fourth strategy samples the coat's
//! visible normals with probability `w / (w + (1 − w) · base estimate)`, and with a sheen a fifth
//! samples the hemisphere uniformly, with the sheen's share `max(sheenColor) E(ωo)` of what the
//! coat leaves. A diffuse transmission adds a cosine-weighted strategy on the far side, in
//! proportion to its estimated albedo; from inside an interface it is mixed with the interface's
//! sampling in proportion to `(1 − m)(1 − transmission) · dt · average(color)` against
//! `(1 − m) · transmission`. `pdf` is the full mixture density (one-sample MIS),
//! and the sample weight is `eval / pdf`, so it is exactly what the integrator's MIS needs.

use super::clearcoat::Clearcoat;
use super::dielectric::Dielectric;
use super::microfacet::{half_vector_reflection, TrowbridgeReitz};
use super::sheen::{Sheen, UNIFORM_HEMISPHERE_PDF};
use super::thin_film::ThinFilm;
use super::{fresnel, reflect, refract, sample_cosine_hemisphere, BsdfSample};
use crate::spectrum::SampledSpectrum;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Smallest α used by the glTF material (perceptual roughness ≈ 0.032).
pub const MIN_ALPHA: f32 = 1e-3;

/// Inputs of the glTF metallic-roughness material (after texture lookup).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetalRoughParams {
    /// `baseColorFactor × baseColorTexture` (linear), per lane.
    pub base_color: SampledSpectrum,
    /// `metallicFactor × B channel`, in [0, 1].
    pub metallic: f32,
    /// Perceptual roughness (`roughnessFactor × G channel`), in [0, 1]; α = roughness².
    pub roughness: f32,
    /// `KHR_materials_ior` (default 1.5).
    pub ior: f32,
    /// `KHR_materials_transmission` factor, in [0, 1] (default 0).
    pub transmission: f32,
    /// True when `ior` is the hero wavelength's value of a dispersive IOR curve
    /// (`KHR_materials_dispersion`): refraction then terminates the secondary wavelengths.
    pub dispersive: bool,
    /// True when the transmission is a thin wall (no `KHR_materials_volume` thickness): light
    /// crosses unrefracted and the material is two-sided ([`Dielectric::thin`]).
    pub thin_walled: bool,
    /// `KHR_materials_specular` specularFactor, in [0, 1] (default 1).
    pub specular_factor: f32,
    /// `KHR_materials_specular` specularColorFactor (linear), per lane (default 1).
    pub specular_color: SampledSpectrum,
    /// `KHR_materials_clearcoat` layer (default none; a weight of 0 is the same as none).
    pub clearcoat: Option<Clearcoat>,
    /// `KHR_materials_iridescence` film (default none; a factor of 0 is the same as none).
    pub thin_film: Option<ThinFilm>,
    /// `KHR_materials_sheen` layer (default none; a colour of 0 is the same as none).
    pub sheen: Option<Sheen>,
    /// `KHR_materials_anisotropy` strength at the point, in [0, 1] (default 0): α along the
    /// frame's `s` axis (the anisotropy direction) is `mix(α, 1, strength²)`, along `t` it is α.
    pub anisotropy: f32,
    /// `KHR_materials_diffuse_transmission` `diffuseTransmissionFactor × texture A`, in [0, 1]
    /// (default 0): the share of the diffuse lobe transmitted to the other side.
    pub diffuse_transmission: f32,
    /// `diffuseTransmissionColorFactor × diffuseTransmissionColorTexture` (linear), per lane
    /// (default 1).
    pub diffuse_transmission_color: SampledSpectrum,
}

impl Default for MetalRoughParams {
    fn default() -> Self {
        Self {
            base_color: SampledSpectrum::ONE,
            metallic: 1.0,
            roughness: 1.0,
            ior: 1.5,
            transmission: 0.0,
            dispersive: false,
            thin_walled: false,
            specular_factor: 1.0,
            specular_color: SampledSpectrum::ONE,
            clearcoat: None,
            thin_film: None,
            sheen: None,
            anisotropy: 0.0,
            diffuse_transmission: 0.0,
            diffuse_transmission_color: SampledSpectrum::ONE,
        }
    }
}

/// The glTF metallic-roughness BSDF, with its per-material constants resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetalRough {
    base_color: SampledSpectrum,
    metallic: f32,
    transmission: f32,
    specular_factor: f32,
    /// True when a smooth thin wall's straight transmission is left to the integrator, which
    /// passes rays through the wall with [`Self::straight_transmittance`]: the BSDF is then the
    /// rest of the material (`without_straight_transmission`).
    straight_pass: bool,
    /// Dielectric f0 = min(f0(ior) · specularColor, 1), per lane.
    f0_dielectric: SampledSpectrum,
    distribution: TrowbridgeReitz,
    /// The transmission interface (tint = baseColor).
    interface: Dielectric,
    /// The clear coat, `None` when absent or of weight 0.
    coat: Option<Clearcoat>,
    /// The iridescent film, `None` when absent or of factor 0.
    thin_film: Option<ThinFilm>,
    /// The sheen, `None` when absent or black.
    sheen: Option<Sheen>,
    /// `KHR_materials_diffuse_transmission` factor dt, in [0, 1]: the diffuse reflection is
    /// weighted by 1 − dt.
    diffuse_transmission: f32,
    /// dt · diffuseTransmissionColor, per lane: the lambertian transmission's albedo (one
    /// spectrum for weight and colour keeps the BSDF small).
    dt_albedo: SampledSpectrum,
}

/// Selection probabilities of the three sampling strategies (sum 1).
#[derive(Clone, Copy)]
struct LobeProbabilities {
    coat: f32,
    sheen: f32,
    diffuse: f32,
    /// The lambertian transmission (`KHR_materials_diffuse_transmission`); sampled after the
    /// diffuse reflection, so at 0 the thresholds are bit for bit those without it.
    diffuse_transmission: f32,
    specular: f32,
    transmission: f32,
}

impl MetalRough {
    /// Resolves the parameters (clamping them to their valid ranges).
    #[must_use]
    pub fn new(p: &MetalRoughParams) -> Self {
        let roughness = p.roughness.clamp(0.0, 1.0);
        let alpha = (roughness * roughness).max(MIN_ALPHA);
        // KHR_materials_anisotropy: α_t = mix(α, 1, s²) = α (1 − s²) + s², exactly α at s = 0.
        let s2 = p.anisotropy.clamp(0.0, 1.0).powi(2);
        let distribution = TrowbridgeReitz::new(alpha * (1.0 - s2) + s2, alpha);
        let ior = if p.ior > 0.0 { p.ior } else { 1.5 };
        let f0 = fresnel::f0_from_ior(ior);
        let f0_dielectric = (p.specular_color * f0).clamp(0.0, 1.0);
        let dt = if p.diffuse_transmission > 0.0 {
            p.diffuse_transmission.min(1.0)
        } else {
            0.0
        };
        Self {
            base_color: p.base_color.clamp(0.0, 1.0),
            metallic: p.metallic.clamp(0.0, 1.0),
            transmission: p.transmission.clamp(0.0, 1.0),
            specular_factor: p.specular_factor.clamp(0.0, 1.0),
            straight_pass: false,
            f0_dielectric,
            distribution,
            interface: Dielectric {
                eta: ior,
                distribution,
                tint: p.base_color.clamp(0.0, 1.0),
                dispersive: p.dispersive && !p.thin_walled,
                thin: p.thin_walled,
            },
            coat: p.clearcoat.filter(|c| c.layer_weight(Vec3::Z) > 0.0),
            thin_film: p.thin_film.filter(|t| t.factor > 0.0),
            sheen: p.sheen.filter(Sheen::is_active),
            diffuse_transmission: dt,
            dt_albedo: if dt > 0.0 {
                p.diffuse_transmission_color.clamp(0.0, 1.0) * dt
            } else {
                SampledSpectrum::ZERO
            },
        }
    }

    /// True when some light can pass through (transmission > 0 on a non-metal).
    #[inline]
    #[must_use]
    pub fn has_transmission(&self) -> bool {
        self.transmission > 0.0 && self.metallic < 1.0
    }

    /// True when refraction here depends on the wavelength (see [`MetalRoughParams::dispersive`]).
    #[inline]
    #[must_use]
    pub fn is_dispersive(&self) -> bool {
        self.interface.dispersive && self.has_transmission()
    }

    /// True when the dielectric base transmits diffusely (`KHR_materials_diffuse_transmission`
    /// with a factor above 0 on a material that is not all metal or all transmission).
    #[inline]
    #[must_use]
    pub fn has_diffuse_transmission(&self) -> bool {
        self.diffuse_transmission > 0.0 && self.metallic < 1.0 && self.transmission < 1.0
    }

    /// For a smooth thin wall (glTF transmission without a volume, at the smallest roughness,
    /// without diffuse transmission): the share of light from ωo that crosses it unrefracted to
    /// ωi = −ωo, per lane — the transmission lobe's directional albedo,
    /// (1 − metallic) · transmission · baseColor · (1 − F(θo)) under the coat and sheen.
    /// `None` for any other material, whose transmission is no straight line.
    ///
    /// The lobe is a GGX one of α = [`MIN_ALPHA`]: its albedo is `f · |cos θi| / pdf` at its
    /// peak, where the microfacet normal is the surface's and D cancels (G2/G1 = 1 − O(α²)).
    #[must_use]
    pub fn straight_transmittance(&self, wo: Vec3) -> Option<SampledSpectrum> {
        let smooth =
            self.distribution.alpha_x() <= MIN_ALPHA && self.distribution.alpha_y() <= MIN_ALPHA;
        if !(self.interface.thin && self.has_transmission() && smooth)
            || self.diffuse_transmission > 0.0
            || wo.z == 0.0
        {
            return None;
        }
        let s = self.flip(wo);
        let wo_f = Vec3::new(wo.x, wo.y, wo.z * s);
        let full = Self {
            straight_pass: false,
            ..*self
        };
        let f = full.eval(wo, -wo);
        // The thin strategy's density at −ωo: the reflection's, mirrored through the wall.
        let pdf = self
            .distribution
            .pdf_reflection(wo_f, Vec3::new(-wo_f.x, -wo_f.y, wo_f.z));
        let t = f / pdf;
        (pdf > 0.0 && t.0.is_finite()).then_some(t)
    }

    /// This material without its straight transmission ([`Self::straight_transmittance`]),
    /// which the integrator then carries as a pass through the wall.
    #[must_use]
    pub fn without_straight_transmission(self) -> Self {
        Self {
            straight_pass: true,
            ..self
        }
    }

    /// Weight of the transmission interface, (1 − metallic) · transmission.
    #[inline]
    fn interface_weight(&self) -> f32 {
        (1.0 - self.metallic) * self.transmission
    }

    /// Maps ωo below the surface to the upper side for the two-sided opaque case.
    #[inline]
    fn flip(&self, wo: Vec3) -> f32 {
        if wo.z < 0.0 && (!self.has_transmission() || self.interface.thin) {
            -1.0
        } else {
            1.0
        }
    }

    /// `f · |cos θi|`.
    #[inline]
    #[must_use]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        let base = self.eval_base(wo, wi);
        if self.coat.is_none() && self.sheen.is_none() {
            return base;
        }
        self.eval_layers(base, wo, wi)
    }

    /// The sheen and the coat over the base's `f · |cos θi|`, `base`. Out of line: inlined
    /// into [`Self::eval`], the layers' code made the material without them 5 % slower.
    #[inline(never)]
    fn eval_layers(&self, mut base: SampledSpectrum, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        // In ωo's (flipped) orientation the layers see (s ωo, s ωi): their lobes are isotropic
        // about their normals, and negating both directions is the same as negating the normal.
        let s = self.flip(wo);
        let (wo_s, wi_s) = (wo * s, wi * s);
        if let Some(sheen) = &self.sheen {
            base = sheen.layer(base, wo_s, wi_s);
        }
        let Some(coat) = &self.coat else {
            return base;
        };
        if wo_s.z <= 0.0 {
            // Inside a transmissive material: light leaving crosses the coat.
            return if wi_s.z > 0.0 {
                base * (1.0 - coat.layer_weight(wi_s))
            } else {
                base
            };
        }
        let w = coat.layer_weight(wo_s);
        let mut f = base * (1.0 - w);
        if wi_s.z > 0.0 {
            f += SampledSpectrum::splat(w * coat.eval(wo_s, wi_s));
        }
        f
    }

    /// The uncoated material's `f · |cos θi|`.
    #[inline(always)]
    fn eval_base(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        let s = self.flip(wo);
        let (wo, wi) = (
            Vec3::new(wo.x, wo.y, wo.z * s),
            Vec3::new(wi.x, wi.y, wi.z * s),
        );
        if wo.z == 0.0 || wi.z == 0.0 {
            return SampledSpectrum::ZERO;
        }
        let w_t = self.interface_weight();
        // Without its straight transmission, the wall still reflects at the interface.
        let mut f = if w_t > 0.0 && !(self.straight_pass && wi.z < 0.0) {
            self.interface.eval(wo, wi) * w_t
        } else {
            SampledSpectrum::ZERO
        };
        if wo.z < 0.0 || wi.z < 0.0 {
            if self.diffuse_transmission > 0.0 && wo.z * wi.z < 0.0 {
                f += self.eval_diffuse_transmission(wo, wi);
            }
            return f;
        }
        let Some(h) = half_vector_reflection(wo, wi) else {
            return f;
        };
        let v_dot_h = wo.dot(h).abs();
        let d = &self.distribution;
        // specular_brdf · cos θi = D G / (4 cos θo)
        let spec = d.d(h) * d.g(wo, wi) / (4.0 * wo.z);
        let m = self.metallic;
        if m > 0.0 {
            f += self.fresnel(self.base_color, v_dot_h) * (m * spec);
        }
        let w_opaque = (1.0 - m) * (1.0 - self.transmission);
        if w_opaque > 0.0 {
            let fr = self.fresnel(self.f0_dielectric, v_dot_h) * self.specular_factor;
            // mix(diffuse_brdf, diffuse_btdf, dt): the reflected share is 1 − dt.
            let diffuse = (SampledSpectrum::ONE - fr)
                * self.base_color
                * ((1.0 - self.diffuse_transmission) * FRAC_1_PI * wi.z);
            f += (diffuse + fr * spec) * w_opaque;
        }
        f
    }

    /// The lambertian transmission's `f · |cos θi|` for ωo and ωi on opposite sides (in the
    /// flipped frame: ωo above, or below only for an interface seen from inside):
    /// `(1 − m)(1 − transmission) · (1 − specular · Fr) · dt · color/π · |cos θi|`, with Fr at
    /// the half vector of the direction above and the mirror image of the one below (the
    /// specular layer sits on the outside; the pair is reciprocal).
    #[inline(never)]
    fn eval_diffuse_transmission(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        let w_opaque = (1.0 - self.metallic) * (1.0 - self.transmission);
        if w_opaque <= 0.0 {
            return SampledSpectrum::ZERO;
        }
        let (up, down) = if wo.z > 0.0 { (wo, wi) } else { (wi, wo) };
        let h = half_vector_reflection(up, Vec3::new(down.x, down.y, -down.z)).unwrap_or(Vec3::Z);
        let fr = self.fresnel(self.f0_dielectric, up.dot(h).abs()) * self.specular_factor;
        (SampledSpectrum::ONE - fr) * self.dt_albedo * (w_opaque * FRAC_1_PI * wi.z.abs())
    }

    /// The specular layers' Fresnel term: Schlick, or under an iridescent film its mix with the
    /// film's reflectance.
    #[inline]
    fn fresnel(&self, f0: SampledSpectrum, v_dot_h: f32) -> SampledSpectrum {
        match &self.thin_film {
            None => fresnel::schlick(f0, v_dot_h),
            Some(film) => film.fresnel(f0, v_dot_h),
        }
    }

    /// Strategy probabilities for ωo above the surface (estimated albedos at cos θo); `coat` is
    /// the coat's layer weight at ωo (0 without a coat).
    #[inline]
    fn lobe_probabilities(&self, wo: Vec3, coat: f32) -> LobeProbabilities {
        let c = wo.z.abs();
        let m = self.metallic;
        let w_opaque = (1.0 - m) * (1.0 - self.transmission);
        let w_t = self.interface_weight();
        let fr = fresnel::schlick(self.f0_dielectric, c) * self.specular_factor;
        let (diffuse, diffuse_transmission) = if self.diffuse_transmission > 0.0 {
            let dt = self.diffuse_transmission;
            let t = w_opaque * (SampledSpectrum::ONE - fr);
            (
                (t * self.base_color).average() * (1.0 - dt),
                (t * self.dt_albedo).average(),
            )
        } else {
            (
                w_opaque * ((SampledSpectrum::ONE - fr) * self.base_color).average(),
                0.0,
            )
        };
        let r_interface = fresnel::dielectric(c, self.interface.eta);
        let mut specular = w_opaque * fr.average() + w_t * r_interface;
        if m > 0.0 {
            specular += m * fresnel::schlick(self.base_color, c).average();
        }
        // The interface can transmit at microfacets other than the estimate's: keep a floor.
        let transmission = if w_t > 0.0 && !self.straight_pass {
            w_t * (1.0 - r_interface).max(0.25) * self.base_color.average()
        } else {
            0.0
        };
        let base_sum = diffuse + specular + transmission + diffuse_transmission;
        if let Some(sh) = &self.sheen {
            let base = [
                diffuse,
                specular,
                transmission,
                diffuse_transmission,
                base_sum,
            ];
            return sheened_probabilities(sh.weight(c), coat, base);
        }
        if base_sum.is_nan() || base_sum <= 0.0 {
            return LobeProbabilities {
                coat: if coat > 0.0 { 1.0 } else { 0.0 },
                sheen: 0.0,
                diffuse: 0.0,
                diffuse_transmission: 0.0,
                specular: if coat > 0.0 { 0.0 } else { 1.0 },
                transmission: 0.0,
            };
        }
        // Without a coat: scale 1 and coat 0, so the quotients are bit for bit the uncoated ones.
        let scale = 1.0 - coat;
        let sum = base_sum * scale + coat;
        LobeProbabilities {
            coat: coat / sum,
            sheen: 0.0,
            diffuse: diffuse * scale / sum,
            diffuse_transmission: diffuse_transmission * scale / sum,
            specular: specular * scale / sum,
            transmission: transmission * scale / sum,
        }
    }

    /// The coat's layer weight at ωo in ωo's orientation `s` (0 without a coat).
    #[inline]
    fn coat_weight(&self, wo_s: Vec3) -> f32 {
        match &self.coat {
            None => 0.0,
            Some(c) => c.layer_weight(wo_s),
        }
    }

    /// Solid-angle pdf of [`Self::sample`] (the mixture density).
    #[inline]
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let s = self.flip(wo);
        let (wo_s, wi_s) = (wo * s, wi * s);
        let (wo, wi) = (
            Vec3::new(wo.x, wo.y, wo.z * s),
            Vec3::new(wi.x, wi.y, wi.z * s),
        );
        if wo.z == 0.0 || wi.z == 0.0 {
            return 0.0;
        }
        if wo.z < 0.0 {
            // Inside a transmissive material: the interface, and with a diffuse transmission
            // the lambertian lobe out through the wall.
            let p_dt = self.inside_dt_probability();
            if p_dt > 0.0 {
                let lambert = if wi.z > 0.0 { wi.z * FRAC_1_PI } else { 0.0 };
                return (1.0 - p_dt) * self.interface.pdf(wo, wi) + p_dt * lambert;
            }
            return self.interface.pdf(wo, wi);
        }
        let p = self.lobe_probabilities(wo, self.coat_weight(wo_s));
        if wi.z > 0.0 {
            // p.sheen is 0 without a sheen: the sum is then exactly the unsheened one.
            let base = p.diffuse * wi.z * FRAC_1_PI
                + p.specular * self.distribution.pdf_reflection(wo, wi)
                + p.sheen * UNIFORM_HEMISPHERE_PDF;
            match &self.coat {
                None => base,
                Some(c) => base + p.coat * c.pdf(wo_s, wi_s),
            }
        } else {
            // p.diffuse_transmission is 0 without the extension: the sum is then exactly the
            // transmission's.
            let lambert = p.diffuse_transmission * (-wi.z) * FRAC_1_PI;
            if p.transmission > 0.0 {
                lambert
                    + p.transmission
                        * if self.interface.thin {
                            // The reflection's microfacet sample, mirrored through the wall.
                            self.distribution
                                .pdf_reflection(wo, Vec3::new(wi.x, wi.y, -wi.z))
                        } else {
                            self.distribution.pdf_refraction(wo, wi, self.interface.eta)
                        }
            } else {
                lambert
            }
        }
    }

    /// Probability of sampling the lambertian transmission from inside a transmissive
    /// interface (its estimated albedo against the interface's weight); 0 without it.
    #[inline]
    fn inside_dt_probability(&self) -> f32 {
        if !self.has_diffuse_transmission() {
            return 0.0;
        }
        let dt = (1.0 - self.metallic) * (1.0 - self.transmission) * self.dt_albedo.average();
        let sum = dt + self.interface_weight();
        if sum > 0.0 {
            dt / sum
        } else {
            0.0
        }
    }

    /// Sampling from inside a transmissive interface with a diffuse transmission: the
    /// lambertian lobe out with probability `p_dt`, else the interface; weight = eval/pdf of
    /// the mixture.
    #[inline(never)]
    fn sample_inside_dt(&self, wo: Vec3, u_lobe: f32, u: Vec2, p_dt: f32) -> Option<BsdfSample> {
        let (wi, eta) = if u_lobe < p_dt {
            (sample_cosine_hemisphere(u), 1.0)
        } else {
            let bs = self
                .interface
                .sample(wo, (u_lobe - p_dt) / (1.0 - p_dt), u)?;
            (bs.wi_local, bs.eta)
        };
        let pdf = self.pdf(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let is_transmission = wi.z > 0.0;
        Some(BsdfSample {
            wi_local: wi,
            weight: self.eval(wo, wi) / pdf,
            pdf,
            is_delta: false,
            is_transmission,
            eta: if is_transmission { eta } else { 1.0 },
        })
    }

    /// Picks a strategy with `u_lobe`, samples ωi with `u`; weight = eval/pdf of the mixture.
    #[inline]
    #[must_use]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        let s = self.flip(wo);
        let wo_f = Vec3::new(wo.x, wo.y, wo.z * s);
        if wo_f.z == 0.0 {
            return None;
        }
        if wo_f.z < 0.0 {
            let p_dt = self.inside_dt_probability();
            if p_dt > 0.0 {
                return self.sample_inside_dt(wo_f, u_lobe, u, p_dt);
            }
            let mut bs = self.interface.sample(wo_f, u_lobe, u)?;
            bs.weight *= self.interface_weight();
            if let (Some(c), true) = (&self.coat, bs.wi_local.z > 0.0) {
                bs.weight *= 1.0 - c.layer_weight(bs.wi_local);
            }
            if let (Some(sh), true) = (&self.sheen, bs.wi_local.z > 0.0) {
                bs.weight *= sh.albedo_scaling(bs.wi_local.z);
            }
            return Some(bs);
        }
        let wo_s = wo * s;
        let p = self.lobe_probabilities(wo_f, self.coat_weight(wo_s));
        // Only the refraction strategy crosses into the volume (η′ ≠ 1).
        let mut refracted = false;
        let wi_f = if u_lobe < p.coat {
            // The coat samples in ωo's orientation (s ωo); back to the flipped frame, where
            // z keeps its sign (z_f = s · (s z_s)).
            let wi_s = self.coat.as_ref()?.sample(wo_s, u)?;
            if wi_s.z <= 0.0 {
                return None;
            }
            let wi = wi_s * s;
            Vec3::new(wi.x, wi.y, wi.z * s)
        } else if u_lobe < p.coat + p.sheen {
            Sheen::sample(u)
        } else if u_lobe < p.coat + p.sheen + p.diffuse {
            sample_cosine_hemisphere(u)
        } else if u_lobe < p.coat + p.sheen + p.diffuse + p.diffuse_transmission {
            let w = sample_cosine_hemisphere(u);
            Vec3::new(w.x, w.y, -w.z)
        } else if u_lobe < p.coat + p.sheen + p.diffuse + p.diffuse_transmission + p.specular {
            let wm = self.distribution.sample_wm(wo_f, u);
            let wi = reflect(wo_f, wm);
            if wi.z <= 0.0 {
                return None;
            }
            wi
        } else if self.interface.thin {
            let wm = self.distribution.sample_wm(wo_f, u);
            let wr = reflect(wo_f, wm);
            if wr.z <= 0.0 {
                return None;
            }
            Vec3::new(wr.x, wr.y, -wr.z)
        } else {
            let wm = self.distribution.sample_wm(wo_f, u);
            refracted = true;
            refract(wo_f, wm, self.interface.eta)?.0
        };
        let wi = Vec3::new(wi_f.x, wi_f.y, wi_f.z * s);
        let pdf = self.pdf(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let f = self.eval(wo, wi);
        let is_transmission = wi_f.z < 0.0;
        Some(BsdfSample {
            wi_local: wi,
            weight: f / pdf,
            pdf,
            is_delta: false,
            is_transmission,
            eta: if is_transmission && refracted && !self.interface.thin {
                self.interface.eta
            } else {
                1.0
            },
        })
    }
}

/// Strategy probabilities under a sheen (kept out of [`MetalRough::lobe_probabilities`], whose
/// size decides its inlining): the coat takes `coat`, the sheen its share `sheen` (max(sheenColor)
/// E(ωo)) of the rest, the base estimates `[diffuse, specular, transmission,
/// diffuse transmission, sum]` what is left.
#[inline(never)]
fn sheened_probabilities(sheen: f32, coat: f32, base: [f32; 5]) -> LobeProbabilities {
    let [diffuse, specular, transmission, diffuse_transmission, base_sum] = base;
    let sheen = sheen.min(1.0) * (1.0 - coat);
    if base_sum.is_nan() || base_sum <= 0.0 {
        let layers = coat + sheen;
        return LobeProbabilities {
            coat: if layers > 0.0 { coat / layers } else { 0.0 },
            sheen: if layers > 0.0 { sheen / layers } else { 0.0 },
            diffuse: 0.0,
            diffuse_transmission: 0.0,
            specular: if layers > 0.0 { 0.0 } else { 1.0 },
            transmission: 0.0,
        };
    }
    let scale = 1.0 - coat - sheen;
    let sum = base_sum * scale + coat + sheen;
    LobeProbabilities {
        coat: coat / sum,
        sheen: sheen / sum,
        diffuse: diffuse * scale / sum,
        diffuse_transmission: diffuse_transmission * scale / sum,
        specular: specular * scale / sum,
        transmission: transmission * scale / sum,
    }
}
