//! Materials as the scene describes them, before a render mode turns their colours into
//! carrier values: glTF 2.0 metallic-roughness with its KHR extensions, and the
//! `UNWEAVE_spectral` models (Lambertian, conductor, dielectric).
//!
//! Colours are kept twice where the file gives both: the glTF RGB (linear Rec.709, as glTF
//! 2.0 §3.9.2 defines) and, optionally, a measured spectrum that replaces it in spectral mode and
//! is projected to the working space in RGB mode.

use super::texture::TextureRef;
use crate::spectrum::Spectrum;
use glam::Vec3;

/// A colour given as linear Rec.709 RGB, optionally with a spectrum that supersedes it.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorSpec {
    /// Linear Rec.709 RGB (the glTF value).
    pub rgb: Vec3,
    /// A measured or designed spectrum from `UNWEAVE_spectral`, if any.
    pub spectrum: Option<Spectrum>,
}

impl ColorSpec {
    /// An RGB-only colour.
    #[must_use]
    pub fn rgb(rgb: Vec3) -> Self {
        Self {
            rgb,
            spectrum: None,
        }
    }
}

/// 1/(λ_F⁻² − λ_C⁻²) with λ_F = 486.13 nm and λ_C = 656.27 nm, in nm², rounded as
/// `KHR_materials_dispersion` states it (523 655 nm²; λ_d² / this = 1.5168 at λ_d = 587.56 nm).
pub const ABBE_CAUCHY_NM2: f32 = 523_655.0;

/// Index of refraction, constant or as a function of wavelength.
#[derive(Clone, Debug, PartialEq)]
pub enum Ior {
    /// Wavelength-independent IOR (glTF `KHR_materials_ior`; default 1.5).
    Constant(f32),
    /// Sellmeier: n² = 1 + Σ Bᵢ λ² / (λ² − Cᵢ), λ in µm, Cᵢ in µm².
    Sellmeier {
        /// B₁…B₃ (dimensionless).
        b: [f32; 3],
        /// C₁…C₃ in µm².
        c_um2: [f32; 3],
    },
    /// Cauchy: n = A + B / λ², λ in µm, B in µm².
    Cauchy {
        /// A (dimensionless).
        a: f32,
        /// B in µm².
        b_um2: f32,
    },
    /// Tabulated n(λ), λ in nm.
    Tabulated(Spectrum),
    /// `KHR_materials_dispersion`: the extension's two-term Cauchy law through the IOR `n_d` at
    /// the helium d line (587.56 nm) with Abbe number V_d,
    /// n(λ) = max(n_d + (n_d − 1)/V_d · (523 655 nm²/λ² − 1.5168), 1), λ in nm — i.e.
    /// B = (n_d − 1)/(V_d (λ_F⁻² − λ_C⁻²)), A = n_d − B/λ_d² with the F (486.13 nm) and
    /// C (656.27 nm) lines.
    Abbe {
        /// n_d, the IOR at 587.56 nm (`KHR_materials_ior`, default 1.5).
        n_d: f32,
        /// V_d = (n_d − 1)/(n_F − n_C) (the glTF file stores `dispersion` = 20/V_d).
        abbe: f32,
    },
}

impl Ior {
    /// The IOR at `lambda_nm`.
    #[inline]
    #[must_use]
    pub fn at(&self, lambda_nm: f32) -> f32 {
        match self {
            Self::Constant(n) => *n,
            Self::Sellmeier { .. } | Self::Abbe { .. } => self.unclamped_at(lambda_nm).max(1.0),
            Self::Cauchy { .. } | Self::Tabulated(_) => self.unclamped_at(lambda_nm),
        }
    }

    /// The formula's value at `lambda_nm` without the clamp `at` applies to a Sellmeier n² < 1
    /// or an Abbe law below 1 (NaN where n² < 0 or at a pole).
    #[must_use]
    fn unclamped_at(&self, lambda_nm: f32) -> f32 {
        match self {
            Self::Constant(n) => *n,
            Self::Sellmeier { b, c_um2 } => {
                let l2 = (lambda_nm * 1e-3).powi(2);
                let n2 = 1.0 + (0..3).map(|i| b[i] * l2 / (l2 - c_um2[i])).sum::<f32>();
                n2.sqrt()
            }
            Self::Cauchy { a, b_um2 } => a + b_um2 / (lambda_nm * 1e-3).powi(2),
            Self::Tabulated(s) => s.eval(lambda_nm),
            Self::Abbe { n_d, abbe } => {
                n_d + (n_d - 1.0) / abbe * (ABBE_CAUCHY_NM2 / (lambda_nm * lambda_nm) - 1.5168)
            }
        }
    }

    /// The first wavelength (1 nm steps over 360–830 nm) where the IOR is not a finite number
    /// in `[min, max]`, with the value found there; `None` when it is valid everywhere.
    #[must_use]
    pub fn first_outside(&self, min: f32, max: f32) -> Option<(f32, f32)> {
        use crate::spectrum::{LAMBDA_MAX_NM, LAMBDA_MIN_NM};
        (0..=(LAMBDA_MAX_NM - LAMBDA_MIN_NM) as u32)
            .map(|i| LAMBDA_MIN_NM + i as f32)
            .map(|l| (l, self.unclamped_at(l)))
            .find(|&(_, n)| !(n.is_finite() && (min..=max).contains(&n)))
    }

    /// True when the IOR depends on wavelength (dispersion).
    #[must_use]
    pub fn is_dispersive(&self) -> bool {
        !matches!(self, Self::Constant(_))
    }
}

/// The scattering model of a material.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialModel {
    /// The glTF 2.0 metallic-roughness BRDF (Appendix B) with transmission/ior/specular.
    MetalRough,
    /// Pure Lambertian diffuse with the base colour as albedo.
    Lambertian,
    /// A conductor with complex IOR η + i k and the glTF roughness.
    Conductor {
        /// Real part η of the IOR.
        eta: ColorSpec,
        /// Extinction coefficient k.
        k: ColorSpec,
    },
    /// A dielectric interface (smooth or rough by the glTF roughness) with the material's IOR.
    Dielectric,
}

/// Homogeneous absorption inside a closed mesh (`KHR_materials_volume`, Beer–Lambert).
#[derive(Clone, Debug, PartialEq)]
pub struct Attenuation {
    /// Colour that white light has after travelling `distance_m` (scene units) inside.
    pub color: ColorSpec,
    /// Attenuation distance, in scene units.
    pub distance: f32,
}

impl Attenuation {
    /// The smallest transmittance over `distance` used in σ_a = −ln c / d: a black
    /// attenuation colour absorbs strongly but finitely.
    pub const MIN_TRANSMITTANCE: f32 = 1e-6;

    /// The attenuation colour with its RGB floored at [`Self::MIN_TRANSMITTANCE`], as the
    /// renderer and the Mitsuba export uplift it.
    #[must_use]
    pub fn floored_color(&self) -> ColorSpec {
        let mut color = self.color.clone();
        color.rgb = color.rgb.max(glam::Vec3::splat(Self::MIN_TRANSMITTANCE));
        color
    }
}

/// The clear-coat layer of `KHR_materials_clearcoat`: a GGX specular layer of IOR 1.5 over the
/// whole metallic-roughness material. Present only when `clearcoatFactor` > 0 (the extension
/// disables the layer at 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Clearcoat {
    /// `clearcoatFactor`, in (0, 1]; multiplied by the R channel of `texture`.
    pub factor: f32,
    /// `clearcoatTexture` (linear, R channel).
    pub texture: Option<TextureRef>,
    /// `clearcoatRoughnessFactor` (perceptual, α = roughness²), in [0, 1]; multiplied by the G
    /// channel of `roughness_texture`.
    pub roughness: f32,
    /// `clearcoatRoughnessTexture` (linear, G channel).
    pub roughness_texture: Option<TextureRef>,
    /// `clearcoatNormalTexture` and its scale: the coat's own tangent-space normal map (the base
    /// material's normal map does not apply to the coat).
    pub normal_texture: Option<(TextureRef, f32)>,
}

/// `KHR_materials_iridescence`: a thin dielectric film over the specular layers.
#[derive(Clone, Debug, PartialEq)]
pub struct Iridescence {
    /// `iridescenceFactor`, in (0, 1]; multiplied by the R channel of `texture`.
    pub factor: f32,
    /// `iridescenceTexture` (linear, R channel).
    pub texture: Option<TextureRef>,
    /// `iridescenceIor` of the film (default 1.3, ≥ 1).
    pub ior: f32,
    /// `iridescenceThicknessMinimum`, nm (default 100).
    pub thickness_min_nm: f32,
    /// `iridescenceThicknessMaximum`, nm (default 400): the thickness without a texture.
    pub thickness_max_nm: f32,
    /// `iridescenceThicknessTexture` (linear, G channel: 0 → minimum, 1 → maximum).
    pub thickness_texture: Option<TextureRef>,
}

/// `KHR_materials_sheen`: a Charlie-distribution sheen layered over the metallic-roughness
/// material. Present only when some component of `sheenColorFactor` is above 0 (the extension
/// disables the layer at 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Sheen {
    /// `sheenColorFactor` (linear Rec.709), components in [0, 1]; multiplied by `color_texture`.
    pub color: Vec3,
    /// `sheenColorTexture` (sRGB-encoded, RGB channels).
    pub color_texture: Option<TextureRef>,
    /// `sheenRoughnessFactor` (perceptual, α = roughness²), in [0, 1]; multiplied by the A
    /// channel of `roughness_texture`.
    pub roughness: f32,
    /// `sheenRoughnessTexture` (linear, A channel).
    pub roughness_texture: Option<TextureRef>,
}

/// `KHR_materials_anisotropy`: the specular lobes' α is raised along a direction in the tangent
/// plane, `α_t = mix(α, 1, strength²)`, and kept at `α_b = α` across it. Present only when
/// `anisotropyStrength` > 0 (at 0 the lobes are isotropic).
#[derive(Clone, Debug, PartialEq)]
pub struct Anisotropy {
    /// `anisotropyStrength`, in (0, 1]; multiplied by the B channel of `texture`.
    pub strength: f32,
    /// `anisotropyRotation`, radians counter-clockwise from the tangent toward the bitangent
    /// (applied to the texture's direction too).
    pub rotation_rad: f32,
    /// `anisotropyTexture` (linear): RG the direction in tangent–bitangent space, encoded
    /// [0, 1] → [−1, 1]; B the strength multiplier.
    pub texture: Option<TextureRef>,
}

/// `KHR_materials_diffuse_transmission`: the dielectric base's diffuse lobe becomes
/// `mix(diffuse_brdf(baseColor), diffuse_btdf(color), factor)`, a lambertian transmission to the
/// other side. Present only when `diffuseTransmissionFactor` > 0 (at 0 nothing is transmitted).
#[derive(Clone, Debug, PartialEq)]
pub struct DiffuseTransmission {
    /// `diffuseTransmissionFactor`, in (0, 1]; multiplied by the A channel of `texture`.
    pub factor: f32,
    /// `diffuseTransmissionTexture` (linear, A channel).
    pub texture: Option<TextureRef>,
    /// `diffuseTransmissionColorFactor` (linear Rec.709), components in [0, 1]; multiplied by
    /// `color_texture`.
    pub color: Vec3,
    /// `diffuseTransmissionColorTexture` (sRGB-encoded, RGB channels).
    pub color_texture: Option<TextureRef>,
}

/// Alpha handling (glTF 2.0 §3.9.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    /// Alpha ignored.
    Opaque,
    /// Transparent where alpha < cutoff.
    Mask(f32),
    /// Stochastic opacity = alpha.
    Blend,
}

/// A material, as loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// glTF name (or `material <index>`).
    pub name: String,
    /// Scattering model.
    pub model: MaterialModel,
    /// Base colour factor (RGB) and optional measured reflectance.
    pub base_color: ColorSpec,
    /// Alpha of the base colour factor.
    pub base_alpha: f32,
    /// Base colour texture (sRGB-encoded, multiplied by the factor).
    pub base_color_texture: Option<TextureRef>,
    /// Metallic factor, 0–1.
    pub metallic: f32,
    /// Perceptual roughness, 0–1 (α = roughness²).
    pub roughness: f32,
    /// Metallic (B) / roughness (G) texture, linear.
    pub metallic_roughness_texture: Option<TextureRef>,
    /// Tangent-space normal map and its scale.
    pub normal_texture: Option<(TextureRef, f32)>,
    /// Emitted luminance-normalised radiance: RGB × strength in cd/m² (see `DESIGN.md`).
    pub emission: ColorSpec,
    /// Emissive texture (sRGB-encoded).
    pub emissive_texture: Option<TextureRef>,
    /// `KHR_materials_transmission` factor, 0–1.
    pub transmission: f32,
    /// Transmission texture (R channel).
    pub transmission_texture: Option<TextureRef>,
    /// True unless `KHR_materials_volume` gives a `thicknessFactor` > 0: the transmitting
    /// surface is then a thin wall (glTF's default for `KHR_materials_transmission`), which light
    /// crosses without refraction or absorption; with a thickness it bounds a refracting volume.
    pub thin_walled: bool,
    /// Index of refraction (`KHR_materials_ior` or `UNWEAVE_spectral`).
    pub ior: Ior,
    /// `KHR_materials_volume` absorption.
    pub attenuation: Option<Attenuation>,
    /// `KHR_materials_specular` factor.
    pub specular_factor: f32,
    /// `KHR_materials_specular` colour (linear).
    pub specular_color: Vec3,
    /// `KHR_materials_clearcoat` layer (metallic-roughness model only), if enabled.
    pub clearcoat: Option<Clearcoat>,
    /// `KHR_materials_iridescence` thin film (metallic-roughness model only), if enabled.
    pub iridescence: Option<Iridescence>,
    /// `KHR_materials_sheen` layer (metallic-roughness model only), if enabled.
    pub sheen: Option<Sheen>,
    /// `KHR_materials_anisotropy` (metallic-roughness model only), if enabled.
    pub anisotropy: Option<Anisotropy>,
    /// `KHR_materials_diffuse_transmission` (metallic-roughness model only), if enabled.
    pub diffuse_transmission: Option<DiffuseTransmission>,
    /// glTF `doubleSided`.
    pub double_sided: bool,
    /// Alpha mode.
    pub alpha: AlphaMode,
}

impl Material {
    /// The glTF 2.0 default material (§3.9.6): white, metallic 1, roughness 1.
    #[must_use]
    pub fn gltf_default() -> Self {
        Self {
            name: "default".into(),
            model: MaterialModel::MetalRough,
            base_color: ColorSpec::rgb(Vec3::ONE),
            base_alpha: 1.0,
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            emission: ColorSpec::rgb(Vec3::ZERO),
            emissive_texture: None,
            transmission: 0.0,
            thin_walled: true,
            transmission_texture: None,
            ior: Ior::Constant(1.5),
            attenuation: None,
            specular_factor: 1.0,
            specular_color: Vec3::ONE,
            clearcoat: None,
            iridescence: None,
            sheen: None,
            anisotropy: None,
            diffuse_transmission: None,
            double_sided: false,
            alpha: AlphaMode::Opaque,
        }
    }

    /// True when the material emits light.
    #[must_use]
    pub fn is_emissive(&self) -> bool {
        self.emission.rgb.max_element() > 0.0 || self.emission.spectrum.is_some()
    }

    /// True when the material may be a smooth thin wall somewhere: a glTF metallic-roughness
    /// transmission without a volume (whether it is smooth at a point is the BSDF's to say,
    /// `Bsdf::straight_transmittance`).
    #[must_use]
    pub fn is_thin_wall(&self) -> bool {
        self.model == MaterialModel::MetalRough
            && self.thin_walled
            && (self.transmission > 0.0 || self.transmission_texture.is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sellmeier_bk7_matches_catalogue() {
        // Schott N-BK7: n_d (587.56 nm) = 1.51680, n_F (486.13) = 1.52238, n_C (656.27) = 1.51432.
        let bk7 = Ior::Sellmeier {
            b: [1.039_612, 0.231_792_3, 1.010_469],
            c_um2: [0.006_000_699, 0.020_017_91, 103.560_6],
        };
        assert!((bk7.at(587.56) - 1.51680).abs() < 2e-5);
        assert!((bk7.at(486.13) - 1.52238).abs() < 2e-5);
        assert!((bk7.at(656.27) - 1.51432).abs() < 2e-5);
        assert!(bk7.is_dispersive());
    }

    #[test]
    fn cauchy_is_a_plus_b_over_lambda_squared() {
        let c = Ior::Cauchy {
            a: 1.5,
            b_um2: 0.004,
        };
        assert!((c.at(500.0) - (1.5 + 0.004 / 0.25)).abs() < 1e-6);
    }

    #[test]
    fn abbe_law_has_its_abbe_number_and_meets_a_glass_catalogue() {
        // Schott N-BK7: n_d = 1.51680, V_d = 64.17, n_F (486.13 nm) = 1.52238, n_C (656.27 nm)
        // = 1.51432 — the two-term law through (n_d, V_d) must land within 1e-4 of both.
        let bk7 = Ior::Abbe {
            n_d: 1.5168,
            abbe: 64.17,
        };
        let (n_f, n_d, n_c) = (bk7.at(486.13), bk7.at(587.56), bk7.at(656.27));
        assert!((n_d - 1.5168).abs() < 2e-5, "n_d {n_d}");
        assert!((n_f - 1.52238).abs() < 1e-4, "n_F {n_f}");
        assert!((n_c - 1.51432).abs() < 1e-4, "n_C {n_c}");
        // By definition V_d = (n_d − 1)/(n_F − n_C) (the constants are rounded to 6 digits).
        let v_d = (n_d - 1.0) / (n_f - n_c);
        assert!((v_d / 64.17 - 1.0).abs() < 2e-3, "V_d {v_d}");
        assert!(bk7.is_dispersive());
        // Strong dispersion of a low IOR falls below 1 in the red: clamped there.
        let extreme = Ior::Abbe {
            n_d: 1.1,
            abbe: 0.5,
        };
        assert_eq!(extreme.at(830.0), 1.0);
        assert!(extreme.at(400.0) > 1.1);
    }
}
