//! Mitsuba 3 scene export: a loaded [`Scene`] as Mitsuba 3 XML (scene format version 3.0.0)
//! with one binary little-endian PLY per material (positions, normals, UVs), for the
//! radiometric cross-check (`docs/crosscheck.md`, `tools/crosscheck.py`).
//!
//! # Units: one Mitsuba film Y unit is one cd/m²
//!
//! Mitsuba 3's spectral `hdrfilm` with `pixel_format="xyz"` reports
//! Y = ∫ ȳ(λ) L(λ) dλ · `MI_CIE_Y_NORMALIZATION`, with `MI_CIE_Y_NORMALIZATION` =
//! 1 / 106.750 259 4 (Mitsuba 3.9.1, `include/mitsuba/core/spectrum.h`) and ȳ its CIE 1931 2°
//! table (∫ ȳ dλ = 106.857 nm over 360–830 nm at 1 nm, the same table unweave uses). It knows
//! nothing of K_m = 683 lm/W. unweave's carriers are luminance-normalised (see
//! `spectrum::carrier`): a spectrum L_u with ∫ ȳ L_u dλ = Y cd/m². Hence
//!
//! * **explicit spectra** (every emission written as sampled values): Mitsuba radiance =
//!   L_u(λ) × [`MITSUBA_EMISSION_SCALE`] (= 1/`MI_CIE_Y_NORMALIZATION` = 106.750 26) gives film
//!   Y = ∫ ȳ L_u = Y cd/m². Measured: a constant radiance 1 in Mitsuba gives Y = 1.00100 =
//!   106.857/106.750, as this factor predicts. Reflectances, η and k are dimensionless and
//!   written unscaled.
//! * **RGB emitters** (`--spectra rgb`): Mitsuba turns an RGB radiance into its sRGB uplift times
//!   D65 normalised to unit luminance, so RGB (1, 1, 1) × L is film Y = L, the same number
//!   unweave reads as L cd/m² — the RGB value is written as is.
//!
//! The same factors apply to point-light intensity (cd) and directional irradiance (lux).
//!
//! # Mapping (see `docs/crosscheck.md`)
//!
//! A perspective camera → `perspective` (`fov_axis="y"`); an orthographic one → `orthographic`
//! with a uniform `scale` of ymag × film width/height before the look-at (Mitsuba's film spans
//! x ∈ [−1, 1] in camera space), which keeps `ymag` and widens with the film as unweave does
//! (`scene::camera`). Lambertian → `diffuse`; conductor → `conductor` / `roughconductor` (GGX, α = roughness², as
//! the renderer defines it; η, k as spectra); constant-IOR dielectric → `dielectric` /
//! `roughdielectric` with the base colour as `specular_transmittance` (unweave tints transmission
//! only); glTF metallic-roughness → `principled` (an approximation, noted in the XML and the
//! summary). A `baseColorTexture` → a `bitmap` of its texels in linear light times the factor
//! (`textures/*.exr`), with the sampler's filter and wrap mode and `KHR_texture_transform` as
//! `to_uv`; an `emissiveTexture` → Mitsuba's `d65` around such a bitmap. `KHR_materials_volume`
//! on a dielectric → an absorbing `homogeneous` interior medium, rendered by `volpath`. A spot light whose falloff ramp reaches the geometry → `spot` with the extension's
//! curve as a projected texture ([`spot_falloff_image`]). Opaque BSDFs are wrapped in `twosided`,
//! since unweave shades opaque surfaces on the viewer's side. Anything not expressible (other
//! textures, `COLOR_0` vertex colours, dispersion, other volumes, alpha, double-sided emitters) is a
//! warning naming the object and makes the export not comparable.

use super::atomic::FileSet;
use super::{ExrImage, IoError};
use crate::color::{Observer, RgbSpace};
use crate::scene::{
    Attenuation, Camera, ColorSpec, Environment, EnvironmentMap, Ior, Material, MaterialModel,
    Projection, PunctualKind, Scene, Texture, TextureRef, Wrap,
};
use crate::spectrum::carrier::{Carrier, ColorContext, Spectral, SpectralColor};
use crate::spectrum::{SampledWavelengths, Spectrum, LAMBDA_MAX_NM, LAMBDA_MIN_NM};
use glam::{Vec3, Vec4, Vec4Swizzles};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Mitsuba radiance per unit of unweave's luminance-normalised spectral radiance:
/// 1 / `MI_CIE_Y_NORMALIZATION` of Mitsuba 3.9.1 (see the module docs).
pub const MITSUBA_EMISSION_SCALE: f32 = 106.750_26;

/// How colours are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpectraMode {
    /// Every reflectance and emission as the exact sampled spectrum unweave uses in spectral
    /// mode (RGB ones uplifted with unweave's sRGB table): tests light transport alone.
    Explicit,
    /// RGB-only colours as Mitsuba `rgb` (Mitsuba's own uplifting runs); measured spectra
    /// stay explicit. Tests unweave's uplifting against Mitsuba's as well.
    Rgb,
}

impl SpectraMode {
    /// `"explicit"` or `"rgb"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Explicit => "explicit",
            Self::Rgb => "rgb",
        }
    }
}

/// Render settings written into the XML.
#[derive(Clone, Debug)]
pub struct ExportOptions {
    /// Samples per pixel (the XML default `$spp`).
    pub spp: u32,
    /// Film width, pixels.
    pub width: usize,
    /// Film height, pixels.
    pub height: usize,
    /// Longest path, counted as Mitsuba (and `unweave render --max-depth`) count it.
    pub max_depth: u32,
    /// Russian-roulette start depth (`rr_depth` of Mitsuba's `path`).
    pub rr_depth: u32,
    /// How colours are written.
    pub spectra: SpectraMode,
}

/// One PLY to write.
#[derive(Clone, Debug)]
pub struct PlyMesh {
    /// Path relative to the export directory (`meshes/…`).
    pub relative_path: String,
    /// File contents.
    pub bytes: Vec<u8>,
}

/// A texture image to write (linear Rec.709 RGB, OpenEXR), referenced by a `bitmap` texture.
#[derive(Clone, Debug)]
pub struct TextureImage {
    /// Path relative to the export directory (`textures/…`).
    pub relative_path: String,
    /// The texels: a base colour decoded to linear light and multiplied by the material's
    /// factor, or a spot light's falloff.
    pub image: ExrImage,
}

/// A complete export held in memory.
#[derive(Clone, Debug)]
pub struct MitsubaExport {
    /// `scene.xml`.
    pub xml: String,
    /// The meshes it references.
    pub meshes: Vec<PlyMesh>,
    /// The environment map it references (`ENVIRONMENT_MAP_FILE`), if any.
    pub environment_map: Option<ExrImage>,
    /// The textures it references: base colours and spot-light falloffs.
    pub textures: Vec<TextureImage>,
    /// Things that could not be expressed exactly, each naming the object.
    pub warnings: Vec<String>,
    /// Materials mapped to an approximate Mitsuba BSDF (also in `warnings`).
    pub approximations: Vec<String>,
    /// True when nothing was approximated or dropped: a statistical comparison is meaningful.
    pub comparable: bool,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn comment(s: &str) -> String {
    s.replace("--", "- -")
}

fn sanitise(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .take(40)
        .collect();
    if s.is_empty() {
        "mesh".into()
    } else {
        s
    }
}

/// Knots of every tabulated component of `s` inside 360–830 nm.
fn collect_knots(s: &Spectrum, out: &mut Vec<f32>) {
    match s {
        Spectrum::Tabulated(t) => out.extend(
            t.wavelengths_nm()
                .iter()
                .copied()
                .filter(|l| (LAMBDA_MIN_NM..=LAMBDA_MAX_NM).contains(l)),
        ),
        Spectrum::Product(a, b) => {
            collect_knots(a, out);
            collect_knots(b, out);
        }
        Spectrum::Scaled(_, a) => collect_knots(a, out),
        Spectrum::Constant(_) | Spectrum::Blackbody { .. } => {}
    }
}

/// The wavelengths (nm) at which a prepared colour is written: every nm over 360–830 nm
/// (unweave's uplift illuminant is itself linear between 1 nm samples) plus the knots of any
/// tabulated curve, so narrow lines (lasers) survive.
#[must_use]
pub fn sample_grid_nm(color: &SpectralColor) -> Vec<f32> {
    let mut grid: Vec<f32> = (0..=((LAMBDA_MAX_NM - LAMBDA_MIN_NM) as usize))
        .map(|i| LAMBDA_MIN_NM + i as f32)
        .collect();
    if let SpectralColor::Curve(s) = color {
        collect_knots(s, &mut grid);
    }
    grid.sort_by(f32::total_cmp);
    grid.dedup_by(|a, b| (*a - *b).abs() < 1e-4);
    grid
}

/// `(λ nm, value)` pairs of a prepared spectral colour times `scale`, as unweave's spectral
/// carrier evaluates it.
#[must_use]
pub fn sample_spectral_color(color: &SpectralColor, scale: f32) -> Vec<(f32, f32)> {
    sample_grid_nm(color)
        .into_iter()
        .map(|l| {
            let wl = SampledWavelengths {
                lambda_nm: Vec4::splat(l),
                pdf: Vec4::ONE,
            };
            (l, <Spectral as Carrier>::eval(color, &wl)[0] * scale)
        })
        .collect()
}

/// A Mitsuba `<spectrum>` element from sampled pairs (a single value when constant).
fn spectrum_element(name: &str, pairs: &[(f32, f32)]) -> String {
    let first = pairs.first().map_or(0.0, |p| p.1);
    if pairs.iter().all(|p| p.1 == first) {
        return format!(r#"<spectrum name="{name}" value="{first}"/>"#);
    }
    let mut v = String::new();
    for (i, (l, x)) in pairs.iter().enumerate() {
        if i > 0 {
            v.push_str(", ");
        }
        let _ = write!(v, "{l}:{x}");
    }
    format!(r#"<spectrum name="{name}" value="{v}"/>"#)
}

fn rgb_element(name: &str, rgb: Vec3) -> String {
    format!(
        r#"<rgb name="{name}" value="{}, {}, {}"/>"#,
        rgb.x, rgb.y, rgb.z
    )
}

struct Writer<'a> {
    ctx: ColorContext,
    opts: &'a ExportOptions,
    scene_textures: &'a [Texture],
    textures: Vec<TextureImage>,
    warnings: Vec<String>,
    approximations: Vec<String>,
    comparable: bool,
}

impl Writer<'_> {
    fn not_comparable(&mut self, message: String) {
        self.comparable = false;
        self.warnings.push(message);
    }

    fn reflectance(&self, name: &str, c: &ColorSpec) -> String {
        if self.opts.spectra == SpectraMode::Rgb && c.spectrum.is_none() {
            return rgb_element(name, c.rgb.clamp(Vec3::ZERO, Vec3::ONE));
        }
        let prepared = Spectral::reflectance(&self.ctx, c);
        spectrum_element(name, &sample_spectral_color(&prepared, 1.0))
    }

    fn unbounded(&self, name: &str, c: &ColorSpec) -> String {
        let prepared = Spectral::unbounded(&self.ctx, c);
        spectrum_element(name, &sample_spectral_color(&prepared, 1.0))
    }

    /// The base colour of `m` as the parameter `name`: its factor ([`Self::reflectance`]), or with
    /// a `baseColorTexture` a `bitmap` of the texels in linear light times the factor
    /// ([`Self::bitmap`]). Mitsuba uplifts the product of factor and texel, unweave multiplies the
    /// two uplifted spectra: the same where the factor is grey, otherwise not comparable; so is a
    /// factor with a spectrum.
    fn base_color(&mut self, name: &str, m: &Material) -> String {
        let Some(r) = &m.base_color_texture else {
            return self.reflectance(name, &m.base_color);
        };
        let factor = m.base_color.rgb.clamp(Vec3::ZERO, Vec3::ONE);
        if m.base_color.spectrum.is_some() {
            self.not_comparable(format!("material `{}`: baseColorTexture: its base colour is a spectrum, which Mitsuba cannot multiply into a texture (its RGB is used)", m.name));
        } else if factor.max_element() - factor.min_element() > 1e-6 {
            self.not_comparable(format!(
                "material `{}`: baseColorTexture: its coloured baseColorFactor ({}, {}, {}) is multiplied into the texels before Mitsuba's uplift, after unweave's",
                m.name, factor.x, factor.y, factor.z
            ));
        }
        // Texels and factor are within [0, 1]: no normalisation.
        self.bitmap(name, m, "baseColorTexture", "base-color", r, factor)
            .map(|(element, _)| element)
            .unwrap_or_else(|| self.reflectance(name, &m.base_color))
    }

    /// The emitted radiance of `m` as the area emitter's `radiance`: [`Self::emission`], or with
    /// an `emissiveTexture` the texels in linear light times emissiveFactor × strength in a
    /// [`Self::bitmap`] inside Mitsuba's `d65` texture, which gives RGB texels the meaning of its
    /// RGB emitters (sRGB uplift × D65; a bitmap radiance alone is uplifted without D65 and a white
    /// texel would emit the equal-energy white, measured). Mitsuba's bitmap clamps its spectral
    /// uplift at 1 (measured: texels (0.9, 1.8, 2.7) emit Y 0.98, not 1.67), so the texels are
    /// divided by their largest component and `d65`'s `scale` multiplies it back. unweave uplifts
    /// the same product per lookup (its emission spectrum, if any, does not apply to a textured
    /// emission).
    fn emitted_radiance(&mut self, m: &Material) -> String {
        let Some(r) = &m.emissive_texture else {
            return self.emission("radiance", &m.emission);
        };
        match self.bitmap(
            "value",
            m,
            "emissiveTexture",
            "emission",
            r,
            m.emission.rgb.max(Vec3::ZERO),
        ) {
            Some((bitmap, scale)) => format!(
                "<texture type=\"d65\" name=\"radiance\">\n        <float name=\"scale\" value=\"{scale}\"/>\n        {bitmap}\n      </texture>"
            ),
            None => self.emission("radiance", &m.emission),
        }
    }

    /// A `bitmap` texture element named `name` for `m`'s texture `r` (`what` names it in
    /// warnings): the texels sRGB-decoded to linear light and multiplied by `factor`, written to
    /// `textures/NNN-material-{suffix}.exr`, with the sampler's filter and wrap mode and
    /// `KHR_texture_transform` as `to_uv`, and divided by their largest component where that is
    /// above 1, which is returned as the scale to multiply back (1 otherwise). Not comparable: a
    /// texture of another UV set than TEXCOORD_0 (the PLY's) and different wrap modes along u and
    /// v (Mitsuba has one). `None` when `r` names no texture.
    fn bitmap(
        &mut self,
        name: &str,
        m: &Material,
        what: &str,
        suffix: &str,
        r: &TextureRef,
        factor: Vec3,
    ) -> Option<(String, f32)> {
        let texture = self.scene_textures.get(r.texture)?;
        if r.tex_coord != 0 {
            self.not_comparable(format!(
                "material `{}`: {what}: the texture reads TEXCOORD_{} but the PLY holds TEXCOORD_0",
                m.name, r.tex_coord
            ));
        }
        if texture.wrap_u != texture.wrap_v {
            self.not_comparable(format!(
                "material `{}`: {what}: wrap modes {:?} along u and {:?} along v (Mitsuba's bitmap has one, {:?} is used)",
                m.name, texture.wrap_u, texture.wrap_v, texture.wrap_u
            ));
        }
        let relative_path = format!(
            "textures/{:03}-{}-{suffix}.exr",
            self.textures.len(),
            sanitise(&m.name)
        );
        let width = texture.width;
        let texel = |i: usize| texture.texel(i % width, i / width, true).xyz() * factor;
        let scale = (0..width * texture.height)
            .map(|i| texel(i).max_element())
            .fold(1.0f32, f32::max);
        let image = ExrImage::rgb(width, texture.height, RgbSpace::srgb(), |i| {
            (texel(i) / scale).to_array()
        });
        self.textures.push(TextureImage {
            relative_path: relative_path.clone(),
            image,
        });
        let wrap = match texture.wrap_u {
            Wrap::Repeat => "repeat",
            Wrap::Clamp => "clamp",
            Wrap::Mirror => "mirror",
        };
        // `+ 0.0` turns the −0 of an unrotated transform's −sin into 0.
        let [[a, b, c], [d, e, f]] = r.transform.map(|row| row.map(|x| x + 0.0));
        let element = format!(
            "<texture type=\"bitmap\" name=\"{name}\">\n          <string name=\"filename\" value=\"{}\"/>\n          <string name=\"filter_type\" value=\"{}\"/>\n          <string name=\"wrap_mode\" value=\"{wrap}\"/>\n          <transform name=\"to_uv\"><matrix value=\"{a} {b} 0 {c}  {d} {e} 0 {f}  0 0 1 0  0 0 0 1\"/></transform>\n        </texture>",
            escape(&relative_path),
            if texture.nearest { "nearest" } else { "bilinear" },
        );
        Some((element, scale))
    }

    /// `KHR_materials_volume` as the shape's interior `homogeneous` medium: purely absorbing
    /// (albedo 0), σ_t(λ) = −ln c(λ) / d with c the attenuation colour uplifted as unweave uplifts
    /// it (a reflectance, floored at 10⁻⁶) and d the attenuation distance in scene units, written
    /// as an explicit spectrum in either `--spectra` mode (Mitsuba cannot take a logarithm of its
    /// own uplift). unweave applies the same absorption to every segment that leaves the volume
    /// through the material's back face; for a closed mesh seen from outside the two agree.
    fn interior_medium(&self, m: &Material) -> String {
        let Some(a) = &m.attenuation else {
            return String::new();
        };
        let c = Spectral::reflectance(&self.ctx, &a.floored_color());
        let sigma: Vec<(f32, f32)> = sample_spectral_color(&c, 1.0)
            .into_iter()
            .map(|(nm, v)| (nm, -v.max(Attenuation::MIN_TRANSMITTANCE).ln() / a.distance))
            .collect();
        format!(
            "<medium type=\"homogeneous\" name=\"interior\">\n      {}\n      <rgb name=\"albedo\" value=\"0\"/>\n    </medium>",
            spectrum_element("sigma_t", &sigma)
        )
    }

    /// Emitted radiance / intensity / irradiance, in units where film Y is unweave's number.
    fn emission(&self, name: &str, c: &ColorSpec) -> String {
        if self.opts.spectra == SpectraMode::Rgb && c.spectrum.is_none() {
            return rgb_element(name, c.rgb.max(Vec3::ZERO));
        }
        let prepared = Spectral::emission(&self.ctx, c);
        spectrum_element(
            name,
            &sample_spectral_color(&prepared, MITSUBA_EMISSION_SCALE),
        )
    }

    fn material_checks(&mut self, m: &Material) {
        // baseColorTexture and emissiveTexture are exported (`Self::bitmap`).
        let textures = [
            (
                "metallicRoughnessTexture",
                m.metallic_roughness_texture.is_some(),
            ),
            ("normalTexture", m.normal_texture.is_some()),
            ("transmissionTexture", m.transmission_texture.is_some()),
        ];
        for (what, present) in textures {
            if present {
                self.not_comparable(format!(
                    "material `{}`: {what} is not exported (constant factors only)",
                    m.name
                ));
            }
        }
        if m.attenuation.is_some() && !has_exported_volume(m) {
            self.not_comparable(format!(
                "material `{}`: KHR_materials_volume absorption is exported only for the dielectric model with a volume (not thin-walled)",
                m.name
            ));
        }
        if !matches!(m.alpha, crate::scene::AlphaMode::Opaque) {
            self.not_comparable(format!(
                "material `{}`: alpha mask/blend is not exported (treated as opaque)",
                m.name
            ));
        }
        if m.is_emissive() && m.double_sided {
            self.not_comparable(format!(
                "material `{}`: double-sided emission; Mitsuba's area emitter emits from the front face only",
                m.name
            ));
        }
        if m.ior.is_dispersive()
            && matches!(
                m.model,
                MaterialModel::Dielectric | MaterialModel::MetalRough
            )
            && (matches!(m.model, MaterialModel::Dielectric) || m.transmission > 0.0)
        {
            self.not_comparable(format!(
                "material `{}`: dispersive IOR written as its value at {} nm (Mitsuba's dielectric has a scalar IOR)",
                m.name,
                crate::scene::RGB_REFERENCE_NM
            ));
        }
    }

    fn ior(m: &Material) -> f32 {
        match m.ior {
            Ior::Constant(n) => n,
            _ => m.ior.at(crate::scene::RGB_REFERENCE_NM),
        }
    }

    /// The `<bsdf>` element of a material.
    fn bsdf(&mut self, m: &Material) -> String {
        let alpha = m.roughness * m.roughness;
        let rough = alpha > 0.0;
        let pinned_microfacet = matches!(
            m.model,
            MaterialModel::Conductor { .. } | MaterialModel::Dielectric
        );
        if pinned_microfacet && m.roughness > MAX_COMPARABLE_ROUGHNESS {
            self.not_comparable(format!(
                "material `{}`: roughness {} — Mitsuba's rough conductors and dielectrics shadow with the separable Smith G1·G1, unweave (as glTF's V_GGX) with the height-correlated G2; above roughness {MAX_COMPARABLE_ROUGHNESS} they differ by tens of per cent at grazing angles",
                m.name, m.roughness
            ));
        }
        let inner = match &m.model {
            MaterialModel::Lambertian => format!(
                "<bsdf type=\"diffuse\">\n        {}\n      </bsdf>",
                self.base_color("reflectance", m)
            ),
            MaterialModel::Conductor { eta, k } => {
                let head = if rough {
                    format!(
                        "<bsdf type=\"roughconductor\">\n        <string name=\"distribution\" value=\"ggx\"/>\n        <float name=\"alpha\" value=\"{alpha}\"/>\n        <boolean name=\"sample_visible\" value=\"true\"/>"
                    )
                } else {
                    "<bsdf type=\"conductor\">".to_owned()
                };
                format!(
                    "{head}\n        {}\n        {}\n      </bsdf>",
                    self.unbounded("eta", eta),
                    self.unbounded("k", k)
                )
            }
            MaterialModel::Dielectric => {
                let head = if rough {
                    format!(
                        "<bsdf type=\"roughdielectric\">\n        <string name=\"distribution\" value=\"ggx\"/>\n        <float name=\"alpha\" value=\"{alpha}\"/>\n        <boolean name=\"sample_visible\" value=\"true\"/>"
                    )
                } else {
                    "<bsdf type=\"dielectric\">".to_owned()
                };
                return format!(
                    "{head}\n        <float name=\"int_ior\" value=\"{}\"/>\n        <float name=\"ext_ior\" value=\"1\"/>\n        {}\n      </bsdf>",
                    Self::ior(m),
                    self.base_color("specular_transmittance", m)
                );
            }
            MaterialModel::MetalRough => {
                // KHR_materials_clearcoat → principled `clearcoat` / `clearcoat_gloss` (Disney's
                // GTR1 coat, α from mix(0.1, 0.001, gloss); gloss = 1 − clearcoatRoughness is a
                // rough correspondence, not the extension's GGX layer).
                let coat = m.clearcoat.as_ref().map_or_else(String::new, |c| {
                    format!(
                        "\n        <float name=\"clearcoat\" value=\"{}\"/>\n        <float name=\"clearcoat_gloss\" value=\"{}\"/>",
                        c.factor,
                        1.0 - c.roughness
                    )
                });
                // KHR_materials_sheen → principled `sheen` = max(sheenColorFactor), `sheen_tint` 0
                // (Disney's untinted grazing lobe on the diffuse, not the Charlie microfibre
                // layer; a rough correspondence in strength only).
                let sheen = m.sheen.as_ref().map_or_else(String::new, |s| {
                    format!(
                        "\n        <float name=\"sheen\" value=\"{}\"/>\n        <float name=\"sheen_tint\" value=\"0\"/>",
                        s.color.max_element()
                    )
                });
                let coat = coat + &sheen;
                let note = format!(
                    "material `{}`: glTF metallic-roughness (Appendix B) approximated by Mitsuba `principled` (Disney diffuse with retro-reflection instead of Lambertian, Disney specular instead of the glTF Fresnel mix; KHR_materials_specular ignored{})",
                    m.name,
                    if m.clearcoat.is_some() {
                        "; KHR_materials_clearcoat as principled's GTR1 clearcoat with clearcoat_gloss = 1 − clearcoatRoughness, its textures and normal map ignored"
                    } else {
                        ""
                    }
                ) + if m.iridescence.is_some() {
                    "; KHR_materials_iridescence left out (Mitsuba has no thin film)"
                } else {
                    ""
                } + if m.sheen.is_some() {
                    "; KHR_materials_sheen as principled's untinted Disney sheen of strength max(sheenColorFactor), its hue, roughness and textures ignored"
                } else {
                    ""
                } + if m.anisotropy.is_some() {
                    "; KHR_materials_anisotropy left out (isotropic roughness; principled's `anisotropic` follows the mesh's UV parametrisation, not the extension's direction and strength)"
                } else {
                    ""
                } + if m.diffuse_transmission.is_some() {
                    "; KHR_materials_diffuse_transmission left out (principled has no diffuse transmission; only principledthin, for thin-walled non-metals, does)"
                } else {
                    ""
                };
                self.approximations.push(m.name.clone());
                if (m.transmission > 0.0 || m.diffuse_transmission.is_some())
                    && m.thin_walled
                    && m.metallic == 0.0
                {
                    // A thin wall: Mitsuba's `principledthin` (two-sided by itself; no
                    // metallic or clear-coat parameters). KHR_materials_diffuse_transmission →
                    // its `diff_trans`, the share of the diffuse energy transmitted on a 0–2
                    // scale (2 = all): 2 × diffuseTransmissionFactor.
                    let diff_trans =
                        m.diffuse_transmission
                            .as_ref()
                            .map_or_else(String::new, |d| {
                                format!(
                                    "\n        <float name=\"diff_trans\" value=\"{}\"/>",
                                    2.0 * d.factor
                                )
                            });
                    let note = format!(
                        "material `{}`: thin-walled glTF {} (no KHR_materials_volume thickness) approximated by Mitsuba `principledthin`{}{}",
                        m.name,
                        if m.transmission > 0.0 {
                            "transmission"
                        } else {
                            "diffuse transmission"
                        },
                        if m.clearcoat.is_some() || m.iridescence.is_some() {
                            "; its clear coat / iridescence left out"
                        } else {
                            ""
                        },
                        if m.diffuse_transmission.is_some() {
                            "; KHR_materials_diffuse_transmission as principledthin's diff_trans = 2 × diffuseTransmissionFactor, transmitting Disney-diffuse light of base_color (diffuseTransmissionColor and the textures ignored)"
                        } else {
                            ""
                        }
                    );
                    self.not_comparable(note.clone());
                    return format!(
                        "<!-- approximation: {} -->\n      <bsdf type=\"principledthin\">\n        {}\n        <float name=\"roughness\" value=\"{}\"/>\n        <float name=\"eta\" value=\"{}\"/>\n        <float name=\"spec_trans\" value=\"{}\"/>{diff_trans}{sheen}\n      </bsdf>",
                        comment(&note),
                        self.base_color("base_color", m),
                        m.roughness.max(1e-3),
                        Self::ior(m),
                        m.transmission
                    );
                }
                self.not_comparable(note.clone());
                let body = format!(
                    "<!-- approximation: {} -->\n      <bsdf type=\"principled\">\n        {}\n        <float name=\"metallic\" value=\"{}\"/>\n        <float name=\"roughness\" value=\"{}\"/>\n        <float name=\"eta\" value=\"{}\"/>\n        <float name=\"spec_trans\" value=\"{}\"/>{coat}\n      </bsdf>",
                    comment(&note),
                    self.base_color("base_color", m),
                    m.metallic,
                    m.roughness.max(1e-3),
                    Self::ior(m),
                    m.transmission
                );
                if m.transmission > 0.0 {
                    // A transmissive interface keeps its outside: no two-sided wrapper.
                    return body;
                }
                body
            }
        };
        format!("<bsdf type=\"twosided\">\n      {inner}\n    </bsdf>")
    }
}

/// Binary little-endian PLY with `x y z nx ny nz u v` per vertex and `uchar`/`int` faces, as
/// Mitsuba 3's `ply` shape reads it. Normals are left out when any is zero or not finite
/// (the shape then says `face_normals`, or Mitsuba would compute smooth ones).
#[must_use]
pub fn ply_bytes(
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    uvs: &[glam::Vec2],
    triangles: &[[u32; 3]],
) -> Vec<u8> {
    let mut header = String::new();
    let _ = write!(
        header,
        "ply\nformat binary_little_endian 1.0\ncomment written by unweave export-mitsuba\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        positions.len()
    );
    if normals.is_some() {
        header.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    let _ = write!(
        header,
        "property float u\nproperty float v\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        triangles.len()
    );
    let stride = if normals.is_some() { 32 } else { 20 };
    let mut out =
        Vec::with_capacity(header.len() + positions.len() * stride + triangles.len() * 13);
    out.extend_from_slice(header.as_bytes());
    for (i, p) in positions.iter().enumerate() {
        for v in p.to_array() {
            out.extend_from_slice(&v.to_le_bytes());
        }
        if let Some(n) = normals {
            for v in n[i].to_array() {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        let uv = uvs.get(i).copied().unwrap_or_default();
        out.extend_from_slice(&uv.x.to_le_bytes());
        out.extend_from_slice(&uv.y.to_le_bytes());
    }
    for t in triangles {
        out.push(3);
        for v in t {
            out.extend_from_slice(&(*v as i32).to_le_bytes());
        }
    }
    out
}

fn vec3(v: Vec3) -> String {
    format!("{}, {}, {}", v.x, v.y, v.z)
}

/// Builds the Mitsuba scene for `scene` seen through `camera`.
#[must_use]
pub fn build(scene: &Scene, camera: &Camera, opts: &ExportOptions) -> MitsubaExport {
    let mut w = Writer {
        ctx: ColorContext::new(RgbSpace::srgb(), Observer::cie1931_2()),
        opts,
        scene_textures: &scene.textures,
        textures: Vec::new(),
        warnings: Vec::new(),
        approximations: Vec::new(),
        comparable: true,
    };
    let (lo, hi) = scene.bounds();
    let radius = if lo.x <= hi.x {
        (0.5 * (hi - lo).length()).max(1e-6)
    } else {
        1.0
    };
    let cam_dist = if lo.x <= hi.x {
        (camera.position() - 0.5 * (lo + hi)).length()
    } else {
        0.0
    };
    let near = (1e-5 * radius).max(1e-7);
    let far = 1e3 * (radius + cam_dist);

    let mut xml = String::new();
    let _ = writeln!(
        xml,
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!-- Written by unweave {} export-mitsuba from {} (spectra: {}).\n     Film Y is in cd/m2 (see docs/crosscheck.md): explicit emission spectra are unweave's\n     luminance-normalised radiance x {MITSUBA_EMISSION_SCALE} (= 1/MI_CIE_Y_NORMALIZATION). -->\n<scene version=\"3.0.0\">",
        env!("CARGO_PKG_VERSION"),
        comment(&scene.source.display().to_string()),
        opts.spectra.name()
    );
    let _ = writeln!(
        xml,
        "  <default name=\"spp\" value=\"{}\"/>\n  <default name=\"width\" value=\"{}\"/>\n  <default name=\"height\" value=\"{}\"/>\n  <default name=\"max_depth\" value=\"{}\"/>\n  <default name=\"rr_depth\" value=\"{}\"/>",
        opts.spp, opts.width, opts.height, opts.max_depth, opts.rr_depth
    );
    // Mitsuba's `path` ignores media; `volpath` follows them, and is `path` where there are none.
    let integrator = if scene.materials.iter().any(has_exported_volume) {
        "volpath"
    } else {
        "path"
    };
    let _ = writeln!(
        xml,
        "  <integrator type=\"{integrator}\">\n    <integer name=\"max_depth\" value=\"$max_depth\"/>\n    <integer name=\"rr_depth\" value=\"$rr_depth\"/>\n    <boolean name=\"hide_emitters\" value=\"false\"/>\n  </integrator>",
    );

    // -- camera: glTF looks down −Z with +Y up; Mitsuba's look-at takes the target point --
    let _ = writeln!(
        xml,
        "  <sensor type=\"{}\">\n    <!-- camera `{}` -->",
        match camera.projection {
            Projection::Perspective { .. } => "perspective",
            Projection::Orthographic { .. } => "orthographic",
        },
        comment(&camera.name)
    );
    let eye = camera.position();
    let lookat = format!(
        "<lookat origin=\"{}\" target=\"{}\" up=\"{}\"/>",
        vec3(eye),
        vec3(eye + camera.forward()),
        vec3(
            camera
                .camera_to_world
                .transform_vector3(Vec3::Y)
                .normalize()
        )
    );
    match camera.projection {
        Projection::Perspective { yfov_rad, .. } => {
            let _ = writeln!(
                xml,
                "    <string name=\"fov_axis\" value=\"y\"/>\n    <float name=\"fov\" value=\"{}\"/>\n    <float name=\"near_clip\" value=\"{near}\"/>\n    <float name=\"far_clip\" value=\"{far}\"/>\n    <transform name=\"to_world\">\n      {lookat}\n    </transform>",
                yfov_rad.to_degrees(),
            );
        }
        Projection::Orthographic { ymag, .. } => {
            // Mitsuba's film spans x ∈ [−1, 1], y ∈ [−1/a, 1/a] in camera space (a = film
            // width/height, `orthographic_projection` in `render/sensor.h`): a uniform scale
            // s = ymag·a gives unweave's half-height ymag and half-width ymag·a.
            let film_aspect = opts.width as f32 / opts.height.max(1) as f32;
            let s = ymag * film_aspect;
            let _ = writeln!(
                xml,
                "    <float name=\"near_clip\" value=\"{near}\"/>\n    <float name=\"far_clip\" value=\"{far}\"/>\n    <!-- half-height ymag = {ymag} at a {}x{} film: scale = ymag x width/height (re-export for another film shape) -->\n    <transform name=\"to_world\">\n      <scale x=\"{s}\" y=\"{s}\" z=\"1\"/>\n      {lookat}\n    </transform>",
                opts.width, opts.height,
            );
        }
    }
    xml.push_str(
        "    <sampler type=\"independent\">\n      <integer name=\"sample_count\" value=\"$spp\"/>\n    </sampler>\n    <film type=\"hdrfilm\">\n      <integer name=\"width\" value=\"$width\"/>\n      <integer name=\"height\" value=\"$height\"/>\n      <string name=\"pixel_format\" value=\"xyz\"/>\n      <string name=\"component_format\" value=\"float32\"/>\n      <rfilter type=\"box\"/>\n    </film>\n  </sensor>\n",
    );

    // -- shapes: one PLY per material --
    let mut meshes = Vec::new();
    let mut by_material: Vec<Vec<usize>> = vec![Vec::new(); scene.materials.len()];
    for (t, &m) in scene.triangle_materials.iter().enumerate() {
        if let Some(list) = by_material.get_mut(m as usize) {
            list.push(t);
        }
    }
    for (mi, tris) in by_material.iter().enumerate() {
        if tris.is_empty() {
            continue;
        }
        let m = &scene.materials[mi];
        w.material_checks(m);
        let mut remap = vec![u32::MAX; scene.positions.len()];
        let (mut pos, mut nrm, mut uv, mut faces) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for &t in tris {
            let mut face = [0u32; 3];
            for (k, &v) in scene.triangles[t].iter().enumerate() {
                let v = v as usize;
                if remap[v] == u32::MAX {
                    remap[v] = pos.len() as u32;
                    pos.push(scene.positions[v]);
                    nrm.push(scene.normals.get(v).copied().unwrap_or(Vec3::ZERO));
                    uv.push(scene.uvs.get(v).copied().unwrap_or_default());
                }
                face[k] = remap[v];
            }
            faces.push(face);
        }
        // glTF 2.0 §3.9.2: COLOR_0 multiplies the base colour. Mitsuba 3 could read it as a
        // `mesh_attribute` texture of the PLY's vertex colours, but only as the whole
        // reflectance, not as a multiplier of an explicit spectrum, so it is not exported.
        let tinted = !scene.colors.is_empty()
            && tris.iter().any(|&t| {
                scene.triangles[t]
                    .iter()
                    .any(|&v| scene.colors[v as usize] != Vec4::ONE)
            });
        if tinted {
            w.not_comparable(format!(
                "material `{}`: COLOR_0 vertex colours multiply its base colour in unweave but are not exported (constant base colour only)",
                m.name
            ));
        }
        let mut normals_ok = nrm
            .iter()
            .all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-2);
        let deviation_deg = if normals_ok {
            largest_normal_deviation_deg(&pos, &nrm, &faces)
        } else {
            0.0
        };
        if m.is_emissive() && deviation_deg > 1.0 {
            // Mitsuba's area emitter emits on its shading normal's side, glTF's on the side its
            // winding gives (the front face): without normals Mitsuba's follow the winding.
            normals_ok = false;
            if m.base_color.rgb.max_element() > 0.0 || m.base_color.spectrum.is_some() {
                w.not_comparable(format!(
                    "emissive material `{}`: exported with face normals so that Mitsuba emits on the side of the winding as glTF does (its vertex normals differ by up to {deviation_deg:.0}°); the light it reflects is shaded flat there, with its normals in unweave",
                    m.name
                ));
            }
        } else if deviation_deg > MAX_COMPARABLE_NORMAL_DEVIATION_DEG
            && m.model != MaterialModel::Lambertian
        {
            w.not_comparable(format!(
                "material `{}`: its vertex normals differ from its faces by up to {deviation_deg:.0}°, and on specular surfaces unweave and Mitsuba treat such shading normals differently (directions the faces put on the other side), so the renders differ near silhouettes; tessellate finer",
                m.name
            ));
        }
        let relative_path = format!("meshes/{mi:03}-{}.ply", sanitise(&m.name));
        meshes.push(PlyMesh {
            relative_path: relative_path.clone(),
            bytes: ply_bytes(&pos, normals_ok.then_some(&nrm[..]), &uv, &faces),
        });
        let bsdf = w.bsdf(m);
        let _ = writeln!(
            xml,
            "  <!-- material {mi}: `{}`, {} triangles -->\n  <shape type=\"ply\">\n    <string name=\"filename\" value=\"{}\"/>{}\n    {bsdf}",
            comment(&m.name),
            faces.len(),
            escape(&relative_path),
            // Without vertex normals Mitsuba would compute smooth ones over shared vertices.
            if normals_ok {
                ""
            } else {
                "\n    <boolean name=\"face_normals\" value=\"true\"/>"
            }
        );
        if m.is_emissive() {
            let _ = writeln!(
                xml,
                "    <emitter type=\"area\">\n      {}\n    </emitter>",
                w.emitted_radiance(m)
            );
        }
        if has_exported_volume(m) {
            let _ = writeln!(xml, "    {}", w.interior_medium(m));
        }
        xml.push_str("  </shape>\n");
    }

    // -- punctual lights (KHR_lights_punctual): cd and lux, same scale as emission --
    for l in &scene.lights {
        let mut color = l.color.clone();
        color.rgb *= l.intensity;
        if let Some(range) = l.range {
            if scene
                .positions
                .iter()
                .any(|p| p.distance(l.position) > range)
            {
                w.not_comparable(format!(
                    "light `{}`: its range ({range} m) cuts off geometry; Mitsuba's lights have none, so the renders differ beyond it",
                    l.name
                ));
            }
        }
        match l.kind {
            PunctualKind::Point => {
                let _ = writeln!(
                    xml,
                    "  <!-- point light `{}`: {} cd -->\n  <emitter type=\"point\">\n    <point name=\"position\" value=\"{}\"/>\n    {}\n  </emitter>",
                    comment(&l.name),
                    ColorContext::rec709_luminance(color.rgb),
                    vec3(l.position),
                    w.emission("intensity", &color)
                );
            }
            PunctualKind::Spot {
                inner_cone_rad,
                outer_cone_rad,
            } => {
                let axis = l.direction.normalize_or(Vec3::NEG_Z);
                let cos_inner = inner_cone_rad.cos();
                let all_inside = scene.positions.iter().all(|p| {
                    let d = (*p - l.position).normalize_or_zero();
                    d.dot(axis) >= cos_inner
                });
                // Mitsuba's spot falls off linearly in angle from beam_width to cutoff_angle,
                // KHR_lights_punctual's as t² in cos θ. Where geometry lies in the ramp, the
                // extension's curve is a projected texture (exact up to its bilinear filtering)
                // and Mitsuba's own ramp is switched off (beam_width = cutoff_angle).
                let ramp_seen = !all_inside && cos_inner > outer_cone_rad.cos();
                // The projection's tan(cutoff) grows without bound towards 90° (the extension's
                // largest outer cone): the texture's cone stops at SPOT_TEXTURE_MAX_CUTOFF_DEG,
                // where the falloff is ≈ 0 anyway.
                let cutoff_rad = if ramp_seen {
                    outer_cone_rad.min(SPOT_TEXTURE_MAX_CUTOFF_DEG.to_radians())
                } else {
                    outer_cone_rad
                };
                if ramp_seen && outer_cone_rad.to_degrees() > SPOT_TEXTURE_COARSE_DEG {
                    w.not_comparable(format!(
                        "spot light `{}`: an outer cone of {:.1}° spreads the projected falloff texture so wide that it is coarse near the axis (above {SPOT_TEXTURE_COARSE_DEG}°)",
                        l.name,
                        outer_cone_rad.to_degrees()
                    ));
                }
                let (beam_width_deg, falloff) = if ramp_seen {
                    let relative_path = format!(
                        "textures/{:03}-{}-spot-falloff.exr",
                        w.textures.len(),
                        sanitise(&l.name)
                    );
                    w.textures.push(TextureImage {
                        relative_path: relative_path.clone(),
                        image: spot_falloff_image(inner_cone_rad, outer_cone_rad, cutoff_rad),
                    });
                    (
                        cutoff_rad.to_degrees(),
                        format!(
                            "\n    <!-- KHR_lights_punctual falloff, projected over the cutoff cone -->\n    <texture type=\"bitmap\" name=\"texture\">\n      <string name=\"filename\" value=\"{}\"/>\n      <string name=\"wrap_mode\" value=\"clamp\"/>\n    </texture>",
                            escape(&relative_path)
                        ),
                    )
                } else {
                    (inner_cone_rad.to_degrees(), String::new())
                };
                let up = if axis.cross(Vec3::Y).length() > 1e-3 {
                    Vec3::Y
                } else {
                    Vec3::X
                };
                let _ = writeln!(
                    xml,
                    "  <!-- spot light `{}`: {} cd on axis -->\n  <emitter type=\"spot\">\n    <transform name=\"to_world\">\n      <lookat origin=\"{}\" target=\"{}\" up=\"{}\"/>\n    </transform>\n    <float name=\"cutoff_angle\" value=\"{}\"/>\n    <float name=\"beam_width\" value=\"{beam_width_deg}\"/>\n    {}{falloff}\n  </emitter>",
                    comment(&l.name),
                    ColorContext::rec709_luminance(color.rgb),
                    vec3(l.position),
                    vec3(l.position + axis),
                    vec3(up),
                    cutoff_rad.to_degrees(),
                    w.emission("intensity", &color)
                );
            }
            PunctualKind::Directional => {
                let _ = writeln!(
                    xml,
                    "  <!-- directional light `{}`: {} lux -->\n  <emitter type=\"directional\">\n    <vector name=\"direction\" value=\"{}\"/>\n    {}\n  </emitter>",
                    comment(&l.name),
                    ColorContext::rec709_luminance(color.rgb),
                    vec3(l.direction.normalize_or(Vec3::NEG_Z)),
                    w.emission("irradiance", &color)
                );
            }
        }
    }
    let mut environment_map = None;
    match &scene.environment {
        Some(Environment::Uniform(env)) => {
            let _ = writeln!(
                xml,
                "  <!-- uniform environment: {} cd/m² -->\n  <emitter type=\"constant\">\n    {}\n  </emitter>",
                ColorContext::rec709_luminance(env.rgb),
                w.emission("radiance", env)
            );
        }
        Some(Environment::Map(map)) => {
            // Texels in cd/m² as linear Rec.709 RGB: Mitsuba's RGB emitters give film Y = the
            // RGB's luminance (see the module docs), in spectral variants through its own sRGB
            // uplift × D65 also with `--spectra explicit`.
            let _ = writeln!(
                xml,
                "  <!-- environment map {} ({}×{} texels, linear Rec.709 in cd/m²); Mitsuba centres \
                 rows at θ = jπ/(H−1), unweave at (j + ½)π/H: half a texel apart -->\n  \
                 <emitter type=\"envmap\">\n    <string name=\"filename\" value=\"{ENVIRONMENT_MAP_FILE}\"/>\n    \
                 <transform name=\"to_world\"><rotate y=\"1\" angle=\"{}\"/></transform>\n  </emitter>",
                comment(&map.source.display().to_string()),
                map.width,
                map.height,
                map.rotation_y_deg
            );
            environment_map = Some(environment_map_image(map));
        }
        None => {}
    }
    xml.push_str("</scene>\n");
    MitsubaExport {
        xml,
        meshes,
        environment_map,
        textures: w.textures,
        warnings: w.warnings,
        approximations: w.approximations,
        comparable: w.comparable,
    }
}

/// Texels across a spot light's falloff texture.
const SPOT_FALLOFF_TEXELS: usize = 1024;

/// The widest cone a falloff texture is projected over, degrees.
const SPOT_TEXTURE_MAX_CUTOFF_DEG: f32 = 89.9;

/// Largest angle, degrees, between a vertex normal and its face's (winding) normal on a
/// specular material exported as comparable: a 48 × 24 sphere's are about 5°, and agree with
/// Mitsuba; a 10 × 6 sphere's (about 25°) differed by 3–6 % at the silhouettes of glass and 40 %
/// at those of a rough conductor.
const MAX_COMPARABLE_NORMAL_DEVIATION_DEG: f32 = 10.0;

/// The largest angle, degrees, between a vertex normal and the normal of a face it belongs to
/// (from the winding); degenerate faces are skipped.
fn largest_normal_deviation_deg(positions: &[Vec3], normals: &[Vec3], faces: &[[u32; 3]]) -> f32 {
    let mut smallest_cos = 1.0f32;
    for f in faces {
        let [a, b, c] = f.map(|v| positions[v as usize]);
        let n = (b - a).cross(c - a);
        if n.length_squared() <= 0.0 || !n.is_finite() {
            continue;
        }
        let n = n.normalize();
        for &v in f {
            smallest_cos = smallest_cos.min(n.dot(normals[v as usize].normalize()));
        }
    }
    smallest_cos.clamp(-1.0, 1.0).acos().to_degrees()
}

/// Largest roughness of a pinned conductor or dielectric exported as comparable: Mitsuba's
/// separable Smith shadowing G1(ωo)·G1(ωi) and the height-correlated G2 = 1/(1 + Λo + Λi) of
/// unweave and glTF differ by the factor 1 + ΛoΛi/(1 + Λo + Λi) — under 0.3 % up to 70° at
/// α = 0.16 (roughness 0.4), but +24 % at 80°/70° for α = 0.64 (roughness 0.8).
const MAX_COMPARABLE_ROUGHNESS: f32 = 0.5;

/// Above this outer cone, degrees, a falloff texture's texels near the axis span more than
/// about 2 tan(80°)/1024 ≈ 0.011 rad: the export is marked not comparable.
const SPOT_TEXTURE_COARSE_DEG: f32 = 80.0;

/// [`crate::light::spot_falloff`] as the texture Mitsuba's `spot` projects over its cutoff cone
/// (`cutoff_rad`, the outer cone or less):
/// texel (i, j) is the direction (x, y, 1) with x = (2u − 1) tan(cutoff), u = (i + ½)/N (and y
/// likewise from v; the curve is symmetric, so the texture's orientation does not matter),
/// measured: Mitsuba 3.9.1 looks a spot's texture up at uv = ½ + ½ (x/z) / tan(cutoff).
fn spot_falloff_image(inner_cone_rad: f32, outer_cone_rad: f32, cutoff_rad: f32) -> ExrImage {
    let n = SPOT_FALLOFF_TEXELS;
    let tan_cutoff = f64::from(cutoff_rad).tan();
    let coordinate = |i: usize| ((2 * i + 1) as f64 / n as f64 - 1.0) * tan_cutoff;
    ExrImage {
        half: true,
        ..ExrImage::rgb(n, n, RgbSpace::srgb(), |k| {
            let (x, y) = (coordinate(k % n), coordinate(k / n));
            let cos_theta = (1.0 / (1.0 + x * x + y * y).sqrt()) as f32;
            [crate::light::spot_falloff(cos_theta, inner_cone_rad, outer_cone_rad); 3]
        })
    }
}

/// True when `m`'s `KHR_materials_volume` absorption is exported (as [`Writer::interior_medium`]):
/// a dielectric (Mitsuba `dielectric` / `roughdielectric`) bounding a volume.
fn has_exported_volume(m: &Material) -> bool {
    m.attenuation.is_some() && matches!(m.model, MaterialModel::Dielectric) && !m.thin_walled
}

/// File name of the exported environment map, beside `scene.xml`.
pub const ENVIRONMENT_MAP_FILE: &str = "environment.exr";

/// The environment map as a float OpenEXR image for Mitsuba: linear Rec.709, cd/m².
fn environment_map_image(map: &EnvironmentMap) -> ExrImage {
    ExrImage::rgb(map.width, map.height, RgbSpace::srgb(), |i| {
        map.texels_rec709[i].to_array()
    })
}

/// Writes `dir/scene.xml`, `dir/meshes/*.ply`, the environment map if any and `dir/export.json`
/// (options, warnings and whether the export is comparable) atomically, creating the directories.
///
/// # Errors
/// [`IoError::Io`] naming the directory or file that could not be created or written.
pub fn write(export: &MitsubaExport, opts: &ExportOptions, dir: &Path) -> Result<PathBuf, IoError> {
    let meshes_dir = dir.join("meshes");
    std::fs::create_dir_all(&meshes_dir).map_err(|source| IoError::Io {
        path: meshes_dir.clone(),
        source,
    })?;
    // All files or none: a failure part way must not leave new meshes beside an old scene.xml.
    let mut files = FileSet::new();
    for m in &export.meshes {
        files.write(&dir.join(&m.relative_path), |f| {
            std::io::Write::write_all(f, &m.bytes)
        })?;
    }
    if let Some(image) = &export.environment_map {
        files.write_with(&dir.join(ENVIRONMENT_MAP_FILE), |f| {
            super::write_exr(f, image)
        })?;
    }
    if !export.textures.is_empty() {
        let textures_dir = dir.join("textures");
        std::fs::create_dir_all(&textures_dir).map_err(|source| IoError::Io {
            path: textures_dir.clone(),
            source,
        })?;
    }
    for t in &export.textures {
        files.write_with(&dir.join(&t.relative_path), |f| {
            super::write_exr(f, &t.image)
        })?;
    }
    let summary = serde_json::json!({
        "comparable": export.comparable,
        "warnings": export.warnings,
        "approximations": export.approximations,
        "spectra": opts.spectra.name(),
        "spp": opts.spp,
        "width": opts.width,
        "height": opts.height,
        "max_depth": opts.max_depth,
        "rr_depth": opts.rr_depth,
        "mitsuba_emission_scale": MITSUBA_EMISSION_SCALE,
        "meshes": export.meshes.iter().map(|m| m.relative_path.clone()).collect::<Vec<_>>(),
        "textures": export.textures.iter().map(|t| t.relative_path.clone()).collect::<Vec<_>>(),
    });
    files.write(&dir.join("export.json"), |f| {
        std::io::Write::write_all(
            f,
            serde_json::to_string_pretty(&summary)
                .expect("serialisable")
                .as_bytes(),
        )
    })?;
    let xml_path = dir.join("scene.xml");
    files.write(&xml_path, |f| {
        std::io::Write::write_all(f, export.xml.as_bytes())
    })?;
    files.commit()?;
    Ok(xml_path)
}
