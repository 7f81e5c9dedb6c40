//! Scenes: glTF 2.0 loading and validation, the `UNWEAVE_spectral` extension, materials,
//! textures, punctual lights and cameras. A [`Scene`] is immutable once built.
//!
//! Units (glTF 2.0 and `DESIGN.md`): lengths in scene units (glTF metres); `KHR_lights_punctual`
//! point and spot intensity in candela, directional in lux; emission = emissiveFactor ×
//! emissiveTexture × `KHR_materials_emissive_strength`, in cd/m². Every error names the file and
//! the JSON path of the offending object (`scene.gltf: /materials/3/...: ...`).

mod accessor;
mod anisotropy_ext;
mod camera;
mod clearcoat_ext;
mod deform;
mod diffuse_transmission_ext;
mod environment;
mod ext_json;
mod gltf_loader;
mod images;
mod instancing_ext;
mod iridescence_ext;
mod material;
mod precheck;
mod sheen_ext;
mod spectral_ext;
mod texture;
mod variants_ext;

pub use camera::{Camera, FilmRays, Projection};
pub use environment::{Environment, EnvironmentMap};
pub use gltf_loader::{available_memory_bytes, read_scene_bytes, SUPPORTED_EXTENSIONS};
pub use material::{
    AlphaMode, Anisotropy, Attenuation, Clearcoat, ColorSpec, DiffuseTransmission, Ior,
    Iridescence, Material, MaterialModel, Sheen,
};
pub use texture::{srgb_decode, Texels, Texture, TextureRef, Wrap};
pub use variants_ext::VariantMapping;

use glam::{Vec2, Vec3, Vec4};
use std::path::{Path, PathBuf};

/// A scene loading error, displayed as `file: /json/path: what was expected`.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {location}{message}")]
pub struct SceneError {
    /// The scene file.
    pub file: PathBuf,
    /// JSON pointer of the offending object followed by ": ", or empty.
    pub location: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl SceneError {
    pub(crate) fn new(file: &Path, pointer: &str, message: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            location: if pointer.is_empty() {
                String::new()
            } else {
                format!("{pointer}: ")
            },
            message: message.into(),
        }
    }
}

/// Kind of a punctual light (`KHR_lights_punctual`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PunctualKind {
    /// Point light; intensity in cd.
    Point,
    /// Spot light with inner and outer cone half-angles (radians); intensity in cd on axis.
    Spot {
        /// Inner cone angle, radians.
        inner_cone_rad: f32,
        /// Outer cone angle, radians.
        outer_cone_rad: f32,
    },
    /// Directional light; illuminance in lux on a surface facing it.
    Directional,
}

/// A punctual light in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct PunctualLight {
    /// glTF name (or `light <index>`).
    pub name: String,
    /// Kind and cone.
    pub kind: PunctualKind,
    /// World-space position (unused for directional).
    pub position: Vec3,
    /// World-space direction the light points to (spot axis, directional travel direction).
    pub direction: Vec3,
    /// Photometric scale: intensity in cd (point/spot) or illuminance in lux (directional)
    /// multiplied into `color`; the light's luminous intensity is `intensity × Y(color)`.
    pub intensity: f32,
    /// Colour (linear Rec.709) and optional SPD replacing its chromaticity.
    pub color: ColorSpec,
    /// `KHR_lights_punctual` `range` of a point or spot light, in world units (the node's scale
    /// does not change it): beyond it the light is zero, within it the inverse square holds.
    pub range: Option<f32>,
}

/// Counters and facts gathered while loading.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadStats {
    /// Triangles kept.
    pub triangles: usize,
    /// Degenerate (zero-area) triangles skipped.
    pub degenerate_triangles: usize,
    /// Triangles skipped because their area overflows f32 (world coordinates beyond ≈ 10¹⁹).
    pub overflowing_triangles: usize,
}

/// A loaded scene, triangles flattened to world space.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file it came from.
    pub source: PathBuf,
    /// World-space vertex positions.
    pub positions: Vec<Vec3>,
    /// World-space unit shading normals per vertex.
    pub normals: Vec<Vec3>,
    /// UV set 0 per vertex (zero when absent).
    pub uvs: Vec<Vec2>,
    /// UV set 1 per vertex (copy of set 0 when absent).
    pub uvs1: Vec<Vec2>,
    /// World-space tangents with handedness in w (zero when absent).
    pub tangents: Vec<Vec4>,
    /// `COLOR_0` per vertex, linear Rec.709 RGBA in [0, 1] (glTF 2.0 §3.7.2.1; VEC3 has alpha 1),
    /// a multiplier of the base colour and its alpha (§3.9.2). Empty when no primitive has
    /// COLOR_0; otherwise one per vertex, (1, 1, 1, 1) for primitives without it.
    pub colors: Vec<Vec4>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
    /// Material index of each triangle.
    pub triangle_materials: Vec<u32>,
    /// Materials (the last one is the glTF default material when any primitive lacks one).
    pub materials: Vec<Material>,
    /// Textures.
    pub textures: Vec<Texture>,
    /// Punctual lights.
    pub lights: Vec<PunctualLight>,
    /// Radiance arriving from every direction that escapes the scene, luminance in cd/m²: uniform
    /// or a latitude-longitude map (glTF has no environment; `unweave render --environment` or
    /// `--environment-map` sets it). `None`: black.
    pub environment: Option<Environment>,
    /// Cameras in the scene (at least one: a framing camera is added when the file has none).
    pub cameras: Vec<Camera>,
    /// Warnings (unsupported optional extensions, clamped values, …).
    pub warnings: Vec<String>,
    /// Load counters.
    pub stats: LoadStats,
    /// `KHR_materials_variants`: the file's variant names, in order (empty without).
    pub variants: Vec<String>,
    /// The primitive instances with variant mappings (see [`Scene::select_variant`]).
    pub variant_mappings: Vec<VariantMapping>,
}

impl Scene {
    /// Starts loading what shading a hit on triangle `t` reads first, its vertex indices and its
    /// material index, for a loop over many hits to call a few hits ahead of
    /// [`Self::prefetch_vertices`].
    #[inline(always)]
    pub(crate) fn prefetch_triangle(&self, t: u32) {
        crate::prefetch::prefetch(&self.triangles, t as usize, 0);
        crate::prefetch::prefetch(&self.triangle_materials, t as usize, 0);
    }

    /// Starts loading the vertex attributes a hit on triangle `t` interpolates (positions,
    /// normals, both UV sets). Reads the vertex indices, so it waits for them unless
    /// [`Self::prefetch_triangle`] was called for `t` some time before.
    #[inline(always)]
    pub(crate) fn prefetch_vertices(&self, t: u32) {
        let Some(vertices) = self.triangles.get(t as usize) else {
            return;
        };
        for &v in vertices {
            let v = v as usize;
            crate::prefetch::prefetch(&self.positions, v, 0);
            crate::prefetch::prefetch(&self.normals, v, 0);
            crate::prefetch::prefetch(&self.uvs, v, 0);
            crate::prefetch::prefetch(&self.uvs1, v, 0);
        }
    }

    /// Gives every primitive instance the material its `KHR_materials_variants` mapping names for
    /// `variant` (a name, or an index into [`Scene::variants`]); primitives without a mapping for
    /// it keep their own material.
    ///
    /// # Errors
    /// A [`SceneError`] listing the variants when the file has none of that name.
    pub fn select_variant(&mut self, variant: &str) -> Result<(), SceneError> {
        let at = "/extensions/KHR_materials_variants/variants";
        let index = self
            .variants
            .iter()
            .position(|v| v == variant)
            .or_else(|| {
                variant
                    .parse::<usize>()
                    .ok()
                    .filter(|&i| i < self.variants.len())
            })
            .ok_or_else(|| {
                let available = if self.variants.is_empty() {
                    "the file has no KHR_materials_variants".to_owned()
                } else {
                    let names: Vec<String> = self
                        .variants
                        .iter()
                        .enumerate()
                        .map(|(i, n)| format!("{i}: {n}"))
                        .collect();
                    format!("available: {}", names.join(", "))
                };
                SceneError::new(
                    &self.source,
                    at,
                    format!("no variant `{variant}`; {available}"),
                )
            })? as u32;
        for mapping in &self.variant_mappings {
            if let Some((material, _)) = mapping.choices.iter().find(|(_, v)| v.contains(&index)) {
                for t in mapping.triangles.clone() {
                    self.triangle_materials[t as usize] = *material;
                }
            }
        }
        Ok(())
    }

    /// Loads a `.gltf` (external or embedded buffers) or `.glb` file.
    ///
    /// # Errors
    /// [`SceneError`] naming the file and the JSON path for invalid JSON, missing or short
    /// buffers, accessors past their buffer, non-finite positions, unknown spectrum names,
    /// unsupported required extensions and out-of-range values.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        gltf_loader::load(path)
    }

    /// Loads a glTF document from memory; `name` stands for the file in errors and relative
    /// paths (external buffers, spectrum CSVs) resolve against `base_dir`.
    ///
    /// # Errors
    /// As [`Scene::load`].
    pub fn load_from_slice(bytes: &[u8], name: &Path, base_dir: &Path) -> Result<Self, SceneError> {
        gltf_loader::load_slice(bytes, name, base_dir)
    }

    /// Mean emitted colour of material `m` (linear Rec.709, luminance in cd/m²): its emission
    /// times its emissive texture's mean, for light power and wavelength guiding.
    #[must_use]
    pub fn mean_emission_rgb(&self, m: &Material) -> Vec3 {
        let texture = m
            .emissive_texture
            .as_ref()
            .map_or(Vec3::ONE, |t| self.textures[t.texture].mean_rgb(true));
        m.emission.rgb * texture
    }

    /// Mean emitted colour over triangle `tri` (linear Rec.709, luminance in cd/m²): its
    /// material's emission times the emissive texture averaged over the triangle's footprint in
    /// the texture, at the centroids of an n × n subdivision of the triangle (n² points, about
    /// one per texel covered, n from 1 to 8), for light selection. Without an emissive texture,
    /// the material's emission.
    #[must_use]
    pub fn triangle_emission_rgb(&self, tri: usize) -> Vec3 {
        let m = &self.materials[self.triangle_materials[tri] as usize];
        let Some(r) = &m.emissive_texture else {
            return m.emission.rgb;
        };
        let texture = &self.textures[r.texture];
        let uvs = if r.tex_coord >= 1 {
            &self.uvs1
        } else {
            &self.uvs
        };
        let [a, b, c] = self.triangles[tri].map(|v| uvs[v as usize]);
        // The footprint in texels, after the texture transform.
        let [ta, tb, tc] = [a, b, c].map(|uv| r.apply(uv));
        let texels =
            0.5 * (tb - ta).perp_dot(tc - ta).abs() * (texture.width * texture.height) as f32;
        let n = if texels.is_finite() {
            (texels.sqrt().ceil() as usize).clamp(1, 8)
        } else {
            8
        };
        let at = |u: f32, v: f32| {
            let uv = a + (b - a) * (u / n as f32) + (c - a) * (v / n as f32);
            texture.lookup(r, uv, true).truncate()
        };
        let mut sum = Vec3::ZERO;
        for i in 0..n {
            for j in 0..n - i {
                // The upward sub-triangle's centroid, and the downward one's beside it.
                sum += at(i as f32 + 1.0 / 3.0, j as f32 + 1.0 / 3.0);
                if i + j + 1 < n {
                    sum += at(i as f32 + 2.0 / 3.0, j as f32 + 2.0 / 3.0);
                }
            }
        }
        m.emission.rgb * sum / (n * n) as f32
    }

    /// Axis-aligned bounds of all vertices.
    #[must_use]
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        )
    }

    /// Selects a camera by name or index.
    ///
    /// # Errors
    /// A message listing the available cameras when `selector` matches none.
    pub fn camera(&self, selector: Option<&str>) -> Result<&Camera, SceneError> {
        let Some(sel) = selector else {
            return Ok(&self.cameras[0]);
        };
        if let Ok(i) = sel.parse::<usize>() {
            if let Some(c) = self.cameras.get(i) {
                return Ok(c);
            }
        }
        if let Some(c) = self.cameras.iter().find(|c| c.name == sel) {
            return Ok(c);
        }
        let names: Vec<String> = self
            .cameras
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let kind = match c.projection {
                    Projection::Perspective { .. } => "perspective",
                    Projection::Orthographic { .. } => "orthographic",
                };
                format!("{i}: {} ({kind})", c.name)
            })
            .collect();
        Err(SceneError::new(
            &self.source,
            "/cameras",
            format!("no camera `{sel}`; available: {}", names.join(", ")),
        ))
    }
}

/// Wavelength at which a dispersive IOR is evaluated in RGB mode: the sodium D line, 589.3 nm,
/// where glass catalogues quote n_d.
pub const RGB_REFERENCE_NM: f32 = 589.3;

/// Largest photometric quantity a scene may give: luminance in cd/m², point and spot intensity
/// in cd, directional illuminance in lux. The Sun's disc is about 1.6e9 cd/m²; beyond 1e20 the
/// path weights (value × 1/pdf × samples) approach the f32 range and the image fills with
/// infinities, which is refused at load instead of after the render.
pub const MAX_PHOTOMETRIC: f32 = 1e20;
