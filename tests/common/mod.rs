//! Shared helpers for render tests: build small glTF scenes in memory and render them.
#![allow(dead_code)]

use serde_json::{json, Value};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use unweave::accel::Accel;
use unweave::color::{Observer, RgbSpace};
use unweave::film::PixelFilter;
use unweave::integrator::{render, RenderOutput, RenderSettings};
use unweave::scene::Scene;
use unweave::spectrum::carrier::{Carrier, ColorContext};

/// A glTF document under construction: quads and boxes with materials, lights, a camera.
#[derive(Default)]
pub struct GltfBuilder {
    blob: Vec<u8>,
    accessors: Vec<Value>,
    views: Vec<Value>,
    meshes: Vec<Value>,
    nodes: Vec<Value>,
    pub materials: Vec<Value>,
    lights: Vec<Value>,
    cameras: Vec<Value>,
    images: Vec<Value>,
    textures: Vec<Value>,
    pub extensions_used: Vec<&'static str>,
    pub extensions_required: Vec<&'static str>,
    /// glTF `skins` and `animations`, as JSON (written when non-empty).
    pub skins: Vec<Value>,
    pub animations: Vec<Value>,
}

impl GltfBuilder {
    fn push_accessor(
        &mut self,
        bytes: &[u8],
        count: usize,
        kind: &str,
        component: u32,
        target: u32,
        minmax: Option<([f32; 3], [f32; 3])>,
    ) -> usize {
        while self.blob.len() % 4 != 0 {
            self.blob.push(0);
        }
        let offset = self.blob.len();
        self.blob.extend_from_slice(bytes);
        self.views.push(
            json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target}),
        );
        let mut a = json!({"bufferView": self.views.len() - 1, "componentType": component, "count": count, "type": kind});
        if let Some((lo, hi)) = minmax {
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// Appends `bytes` (4-byte aligned) as a new buffer view with an optional `byteStride`;
    /// returns the view's index.
    pub fn raw_view(&mut self, bytes: &[u8], stride: Option<usize>) -> usize {
        while self.blob.len() % 4 != 0 {
            self.blob.push(0);
        }
        let offset = self.blob.len();
        self.blob.extend_from_slice(bytes);
        let mut v = json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()});
        if let Some(s) = stride {
            v["byteStride"] = json!(s);
        }
        self.views.push(v);
        self.views.len() - 1
    }

    /// Appends an accessor given as its glTF JSON; returns its index.
    pub fn raw_accessor(&mut self, accessor: Value) -> usize {
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// A mesh of the one `primitive` (glTF JSON) and a node instancing it, with the node's other
    /// properties (`translation`, `scale`, …) from `node`. Returns the node's index.
    pub fn raw_mesh(&mut self, primitive: Value, mut node: Value) -> usize {
        self.meshes.push(json!({"primitives": [primitive]}));
        node["mesh"] = json!(self.meshes.len() - 1);
        self.raw_node(node)
    }

    /// A node given as its glTF JSON; returns its index. Nodes that no other node lists in its
    /// `children` are the scene's roots.
    pub fn raw_node(&mut self, node: Value) -> usize {
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    /// The JSON of node `i`, to edit.
    pub fn node_mut(&mut self, i: usize) -> &mut Value {
        &mut self.nodes[i]
    }

    /// The index of the node added last (by `mesh`, `square`, `light`, …).
    pub fn last_node(&self) -> usize {
        self.nodes.len() - 1
    }

    /// Gives node `node` the `EXT_mesh_gpu_instancing` extension with FLOAT accessors for the
    /// instance TRANSLATION (VEC3), ROTATION (VEC4, quaternion x, y, z, w) and SCALE (VEC3) that
    /// are given, and lists the extension as used and required (the extension has no fallback).
    /// Returns the accessors' indices, None for an absent attribute.
    pub fn gpu_instancing(
        &mut self,
        node: usize,
        translations: Option<&[[f32; 3]]>,
        rotations: Option<&[[f32; 4]]>,
        scales: Option<&[[f32; 3]]>,
    ) -> [Option<usize>; 3] {
        const NAME: &str = "EXT_mesh_gpu_instancing";
        let t = translations.map(|v| self.float_accessor(v.as_flattened(), "VEC3"));
        let r = rotations.map(|v| self.float_accessor(v.as_flattened(), "VEC4"));
        let s = scales.map(|v| self.float_accessor(v.as_flattened(), "VEC3"));
        let mut attributes = serde_json::Map::new();
        for (name, a) in [("TRANSLATION", t), ("ROTATION", r), ("SCALE", s)] {
            if let Some(a) = a {
                attributes.insert(name.into(), json!(a));
            }
        }
        self.nodes[node]["extensions"][NAME] = json!({ "attributes": attributes });
        self.use_ext(NAME);
        if !self.extensions_required.contains(&NAME) {
            self.extensions_required.push(NAME);
        }
        [t, r, s]
    }

    /// The little-endian `values` as a new buffer view (no `target`) and an accessor of glTF
    /// `kind` (`"VEC3"`, `"MAT4"`, …) and FLOAT components over it; returns the accessor.
    pub fn float_accessor(&mut self, values: &[f32], kind: &str) -> usize {
        let components = match kind {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" | "MAT2" => 4,
            "MAT3" => 9,
            "MAT4" => 16,
            other => panic!("unknown accessor type {other}"),
        };
        assert_eq!(
            values.len() % components,
            0,
            "{kind}: {} values",
            values.len()
        );
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.raw_view(&bytes, None);
        self.raw_accessor(json!({"bufferView": view, "componentType": 5126, "count": values.len() / components, "type": kind}))
    }

    /// A triangle mesh (world-space positions, counter-clockwise front faces) with a material.
    pub fn mesh(&mut self, positions: &[[f32; 3]], triangles: &[[u32; 3]], material: usize) {
        let flat: Vec<u32> = triangles.iter().flatten().copied().collect();
        self.mesh_with_mode(positions, &flat, 4, material);
    }

    /// A mesh primitive of glTF `mode` (4 TRIANGLES, 5 TRIANGLE_STRIP, 6 TRIANGLE_FAN) over
    /// `indices`.
    pub fn mesh_with_mode(
        &mut self,
        positions: &[[f32; 3]],
        indices: &[u32],
        mode: u32,
        material: usize,
    ) {
        let mut pb = Vec::new();
        let mut lo = [f32::MAX; 3];
        let mut hi = [f32::MIN; 3];
        for p in positions {
            for k in 0..3 {
                pb.extend_from_slice(&p[k].to_le_bytes());
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let pa = self.push_accessor(&pb, positions.len(), "VEC3", 5126, 34962, Some((lo, hi)));
        let mut ib = Vec::new();
        for i in indices {
            ib.extend_from_slice(&i.to_le_bytes());
        }
        let ia = self.push_accessor(&ib, indices.len(), "SCALAR", 5125, 34963, None);
        self.meshes.push(json!({"primitives": [{"attributes": {"POSITION": pa}, "indices": ia, "material": material, "mode": mode}]}));
        self.nodes.push(json!({"mesh": self.meshes.len() - 1}));
    }

    /// A triangle mesh with optional per-vertex NORMAL, TEXCOORD_0 and TANGENT (xyz, w the
    /// bitangent sign) attributes.
    pub fn mesh_with_attributes(
        &mut self,
        positions: &[[f32; 3]],
        triangles: &[[u32; 3]],
        material: usize,
        normals: Option<&[[f32; 3]]>,
        uvs: Option<&[[f32; 2]]>,
        tangents: Option<&[[f32; 4]]>,
    ) {
        let flat: Vec<u32> = triangles.iter().flatten().copied().collect();
        self.mesh_with_mode(positions, &flat, 4, material);
        let le = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let n = positions.len();
        let mut extra = Vec::new();
        if let Some(v) = normals {
            let a = self.push_accessor(&le(v.as_flattened()), n, "VEC3", 5126, 34962, None);
            extra.push(("NORMAL", a));
        }
        if let Some(v) = uvs {
            let a = self.push_accessor(&le(v.as_flattened()), n, "VEC2", 5126, 34962, None);
            extra.push(("TEXCOORD_0", a));
        }
        if let Some(v) = tangents {
            let a = self.push_accessor(&le(v.as_flattened()), n, "VEC4", 5126, 34962, None);
            extra.push(("TANGENT", a));
        }
        let prim = &mut self.meshes.last_mut().expect("just pushed")["primitives"][0];
        for (name, a) in extra {
            prim["attributes"][name] = json!(a);
        }
    }

    /// An accessor of `count` elements of glTF `kind` (`"VEC2"`, …) with `componentType`
    /// `component` (5120 BYTE … 5126 FLOAT) and `normalized`, over `bytes` as a new buffer view
    /// with an optional `byteStride`; returns the accessor.
    pub fn typed_accessor(
        &mut self,
        bytes: &[u8],
        stride: Option<usize>,
        count: usize,
        kind: &str,
        component: u32,
        normalized: bool,
    ) -> usize {
        let view = self.raw_view(bytes, stride);
        let mut a =
            json!({"bufferView": view, "componentType": component, "count": count, "type": kind});
        if normalized {
            a["normalized"] = json!(true);
        }
        self.raw_accessor(a)
    }

    /// The first primitive of the mesh added last, to edit.
    pub fn last_primitive_mut(&mut self) -> &mut Value {
        &mut self.meshes.last_mut().expect("a mesh")["primitives"][0]
    }

    /// Sets attribute `name` of the last mesh's first primitive to accessor `accessor`.
    pub fn set_attribute(&mut self, name: &str, accessor: usize) {
        self.last_primitive_mut()["attributes"][name] = json!(accessor);
    }

    /// Appends a morph target (attribute name → accessor, as glTF JSON) to the last mesh's first
    /// primitive; returns the target's index.
    pub fn morph_target(&mut self, target: Value) -> usize {
        let prim = self.last_primitive_mut();
        if prim.get("targets").is_none() {
            prim["targets"] = json!([]);
        }
        let targets = prim["targets"].as_array_mut().expect("an array");
        targets.push(target);
        targets.len() - 1
    }

    /// Sets the last mesh's default morph `weights`.
    pub fn mesh_weights(&mut self, weights: &[f32]) {
        self.meshes.last_mut().expect("a mesh")["weights"] = json!(weights);
    }

    /// An 8-bit RGB PNG of `width` × `height` texels (row-major, top row first) embedded as a
    /// data URI, and a texture using it with nearest-neighbour filtering. Returns the texture
    /// index.
    pub fn png_texture(&mut self, width: usize, height: usize, rgb: &[u8]) -> usize {
        // Unique per call: tests of one binary run in parallel threads of one process.
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "unweave-test-texture-{}-{call}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.png");
        let codes: Vec<u16> = rgb.iter().map(|&v| u16::from(v)).collect();
        unweave::io::png::write_png(
            &path,
            width,
            height,
            &codes,
            8,
            unweave::io::png::PngColour::Srgb,
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        use unweave::io::base64::encode as b64;
        self.images
            .push(json!({"uri": format!("data:image/png;base64,{}", b64(&bytes))}));
        // Nearest filtering (9728), so a texel's value is read unblended.
        self.textures
            .push(json!({"source": self.images.len() - 1, "sampler": 0}));
        self.textures.len() - 1
    }

    /// A lossless 8-bit RGB WebP image of `width` × `height` texels (row-major, top row first)
    /// embedded as a data URI, and an `EXT_texture_webp` texture using it with nearest-neighbour
    /// filtering, whose core `source` is `fallback` when given. Returns the texture index.
    pub fn webp_texture(
        &mut self,
        width: usize,
        height: usize,
        rgb: &[u8],
        fallback: Option<usize>,
    ) -> usize {
        let mut bytes = Vec::new();
        image::codecs::webp::WebPEncoder::new_lossless(&mut bytes)
            .encode(
                rgb,
                width as u32,
                height as u32,
                image::ExtendedColorType::Rgb8,
            )
            .unwrap();
        use unweave::io::base64::encode as b64;
        self.images
            .push(json!({"uri": format!("data:image/webp;base64,{}", b64(&bytes))}));
        let mut t = json!({"sampler": 0, "extensions": {"EXT_texture_webp": {"source": self.images.len() - 1}}});
        if let Some(source) = fallback {
            t["source"] = json!(source);
        }
        self.textures.push(t);
        self.use_ext("EXT_texture_webp");
        self.textures.len() - 1
    }

    /// The image index of texture `texture`'s core `source`.
    pub fn texture_source(&self, texture: usize) -> usize {
        self.textures[texture]["source"].as_u64().unwrap() as usize
    }

    /// An axis-aligned square of half-size `h` centred at `c`, facing +`normal_axis` (0, 1, 2) or
    /// its negative when `negative`.
    pub fn square(
        &mut self,
        c: [f32; 3],
        h: f32,
        normal_axis: usize,
        negative: bool,
        material: usize,
    ) {
        let (u, v) = ((normal_axis + 1) % 3, (normal_axis + 2) % 3);
        let mut pts = Vec::new();
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let mut p = c;
            p[u] += a * h;
            p[v] += b * h;
            pts.push(p);
        }
        let tris: &[[u32; 3]] = if negative {
            &[[0, 2, 1], [0, 3, 2]]
        } else {
            &[[0, 1, 2], [0, 2, 3]]
        };
        self.mesh(&pts, tris, material);
    }

    /// A square of half-size `h` centred at `c` whose front face (counter-clockwise winding)
    /// points along the unit vector `normal`, at any orientation.
    pub fn quad(&mut self, c: [f32; 3], normal: [f32; 3], h: f32, material: usize) {
        let n = glam::Vec3::from(normal).normalize();
        let u = n.any_orthonormal_vector();
        let v = n.cross(u);
        let c = glam::Vec3::from(c);
        let pts: Vec<[f32; 3]> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(a, b)| (c + (u * a + v * b) * h).to_array())
            .collect();
        // u × v = u × (n × u) = n, so (−u−v) → (u−v) → (u+v) is counter-clockwise seen from +n.
        self.mesh(&pts, &[[0, 1, 2], [0, 2, 3]], material);
    }

    /// A UV sphere (flat-shaded: no NORMAL attribute) of `n_lat` rings and `n_lon` segments,
    /// front faces outward (or inward when `inward`). Returns its triangles' world-space vertex
    /// triples so a test can compute references over the exact facets.
    pub fn sphere(
        &mut self,
        c: [f32; 3],
        radius: f32,
        n_lon: u32,
        n_lat: u32,
        inward: bool,
        material: usize,
    ) -> Vec<[glam::Vec3; 3]> {
        let mut pts = Vec::new();
        for i in 0..=n_lat {
            let theta = std::f32::consts::PI * i as f32 / n_lat as f32;
            for j in 0..n_lon {
                let phi = 2.0 * std::f32::consts::PI * j as f32 / n_lon as f32;
                pts.push([
                    c[0] + radius * theta.sin() * phi.cos(),
                    c[1] + radius * theta.cos(),
                    c[2] + radius * theta.sin() * phi.sin(),
                ]);
            }
        }
        let idx = |i: u32, j: u32| i * n_lon + j % n_lon;
        let mut tris = Vec::new();
        for i in 0..n_lat {
            for j in 0..n_lon {
                // Outward winding: (i, j) → (i, j+1) → (i+1, j) runs counter-clockwise seen from
                // outside (θ grows downward from +Y, φ from +X toward +Z).
                let (a, b, c2, d) = (idx(i, j), idx(i, j + 1), idx(i + 1, j), idx(i + 1, j + 1));
                if i != 0 {
                    tris.push([a, b, c2]);
                }
                if i + 1 != n_lat {
                    tris.push([b, d, c2]);
                }
            }
        }
        if inward {
            for t in &mut tris {
                t.swap(1, 2);
            }
        }
        self.mesh(&pts, &tris, material);
        tris.iter()
            .map(|t| t.map(|k| glam::Vec3::from(pts[k as usize])))
            .collect()
    }

    /// A Lambertian material (UNWEAVE_spectral model) with grey albedo and optional emission.
    pub fn lambertian(
        &mut self,
        albedo: [f32; 3],
        emission_cd_m2: Option<([f32; 3], f32)>,
        spectral: Option<Value>,
    ) -> usize {
        self.use_ext("UNWEAVE_spectral");
        let mut ext = json!({"model": "lambertian"});
        if let Some(Value::Object(extra)) = spectral {
            for (k, v) in extra {
                ext[k] = v;
            }
        }
        let mut m = json!({
            "pbrMetallicRoughness": {"baseColorFactor": [albedo[0], albedo[1], albedo[2], 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extensions": {"UNWEAVE_spectral": ext}
        });
        if let Some((rgb, strength)) = emission_cd_m2 {
            m["emissiveFactor"] = json!(rgb);
            m["extensions"]["KHR_materials_emissive_strength"] =
                json!({"emissiveStrength": strength});
            self.use_ext("KHR_materials_emissive_strength");
        }
        self.materials.push(m);
        self.materials.len() - 1
    }

    pub fn use_ext(&mut self, e: &'static str) {
        if !self.extensions_used.contains(&e) {
            self.extensions_used.push(e);
        }
    }

    /// A punctual light node at `position` with a rotation quaternion (x, y, z, w).
    pub fn light(&mut self, light: Value, position: [f32; 3], rotation: [f32; 4]) {
        self.use_ext("KHR_lights_punctual");
        self.lights.push(light);
        self.nodes.push(json!({"translation": position, "rotation": rotation, "extensions": {"KHR_lights_punctual": {"light": self.lights.len() - 1}}}));
    }

    /// A perspective camera at `position` with rotation (x, y, z, w) and vertical fov.
    pub fn camera(&mut self, position: [f32; 3], rotation: [f32; 4], yfov_rad: f32) {
        self.camera_with_aspect(position, rotation, yfov_rad, Some(1.0));
    }

    /// A perspective camera with the glTF `aspectRatio` given (or absent when `None`).
    pub fn camera_with_aspect(
        &mut self,
        position: [f32; 3],
        rotation: [f32; 4],
        yfov_rad: f32,
        aspect_ratio: Option<f32>,
    ) {
        let mut p = json!({"yfov": yfov_rad, "znear": 0.001});
        if let Some(a) = aspect_ratio {
            p["aspectRatio"] = json!(a);
        }
        self.cameras
            .push(json!({"type": "perspective", "perspective": p}));
        self.nodes.push(json!({"translation": position, "rotation": rotation, "camera": self.cameras.len() - 1}));
    }

    /// An orthographic camera (glTF 2.0 §3.10.3; half-extents `xmag`, `ymag` in scene units) at
    /// `position` with rotation (x, y, z, w); znear 0, zfar 1000.
    pub fn camera_orthographic(
        &mut self,
        position: [f32; 3],
        rotation: [f32; 4],
        xmag: f32,
        ymag: f32,
    ) {
        self.raw_camera(
            json!({"type": "orthographic", "orthographic": {"xmag": xmag, "ymag": ymag, "znear": 0.0, "zfar": 1000.0}}),
            position,
            rotation,
        );
    }

    /// A camera given as its glTF JSON, instanced by a node at `position` with `rotation`.
    pub fn raw_camera(&mut self, camera: Value, position: [f32; 3], rotation: [f32; 4]) {
        self.cameras.push(camera);
        self.nodes.push(json!({"translation": position, "rotation": rotation, "camera": self.cameras.len() - 1}));
    }

    pub fn to_json(&self) -> String {
        use unweave::io::base64::encode as b64;
        let mut is_child = vec![false; self.nodes.len()];
        for n in &self.nodes {
            for c in n["children"].as_array().into_iter().flatten() {
                if let Some(slot) = c.as_u64().and_then(|c| is_child.get_mut(c as usize)) {
                    *slot = true;
                }
            }
        }
        let roots: Vec<usize> = (0..self.nodes.len()).filter(|&i| !is_child[i]).collect();
        let mut doc = json!({
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": roots}],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "materials": self.materials,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [{"byteLength": self.blob.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&self.blob))}],
            "extensionsUsed": self.extensions_used,
        });
        if !self.extensions_required.is_empty() {
            doc["extensionsRequired"] = json!(self.extensions_required);
        }
        if !self.cameras.is_empty() {
            doc["cameras"] = json!(self.cameras);
        }
        if !self.skins.is_empty() {
            doc["skins"] = json!(self.skins);
        }
        if !self.animations.is_empty() {
            doc["animations"] = json!(self.animations);
        }
        if !self.textures.is_empty() {
            doc["images"] = json!(self.images);
            doc["textures"] = json!(self.textures);
            doc["samplers"] = json!([{"magFilter": 9728, "minFilter": 9728}]);
        }
        if !self.lights.is_empty() {
            doc["extensions"] = json!({"KHR_lights_punctual": {"lights": self.lights}});
        }
        doc.to_string()
    }

    pub fn scene(&self) -> Scene {
        Scene::load_from_slice(
            self.to_json().as_bytes(),
            Path::new("test.gltf"),
            Path::new("."),
        )
        .expect("test scene loads")
    }
}

/// Quaternion (x, y, z, w) rotating the camera's −Z onto world −Y (looking straight down).
pub const LOOK_DOWN: [f32; 4] = [
    -std::f32::consts::FRAC_1_SQRT_2,
    0.0,
    0.0,
    std::f32::consts::FRAC_1_SQRT_2,
];
/// Identity rotation.
pub const IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// Quaternion (x, y, z, w) rotating a node's −Z (where cameras and lights point) onto `dir`.
pub fn look_along(dir: [f32; 3]) -> [f32; 4] {
    glam::Quat::from_rotation_arc(glam::Vec3::NEG_Z, glam::Vec3::from(dir).normalize()).to_array()
}

pub struct Options {
    pub res: usize,
    pub spp: u64,
    pub max_depth: u32,
    pub rr_depth: u32,
    pub seed: u64,
    pub light_sampling: unweave::light::TriangleSampling,
    pub light_selection: unweave::light::LightSelection,
    pub ray_batches: unweave::integrator::RayBatches,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            res: 8,
            spp: 64,
            max_depth: 8,
            rr_depth: 5,
            seed: 1,
            light_sampling: unweave::light::TriangleSampling::Area,
            light_selection: unweave::light::LightSelection::default(),
            ray_batches: unweave::integrator::RayBatches::Auto,
        }
    }
}

/// Renders `scene` with carrier `C` in linear sRGB, CIE 1931 2°.
pub fn render_scene<C: Carrier>(scene: &Scene, o: &Options) -> RenderOutput {
    render_scene_sized::<C>(scene, o, o.res, o.res)
}

/// [`render_scene`] at `width` × `height` pixels (`o.res` is ignored).
pub fn render_scene_sized<C: Carrier>(
    scene: &Scene,
    o: &Options,
    width: usize,
    height: usize,
) -> RenderOutput {
    let accel = Accel::build(&scene.positions, &scene.triangles);
    let ctx = ColorContext::new(RgbSpace::srgb(), Observer::cie1931_2());
    let settings = RenderSettings {
        width,
        height,
        sample_start: 0,
        sample_end: o.spp,
        seed: o.seed,
        max_depth: o.max_depth,
        rr_depth: o.rr_depth,
        filter: PixelFilter::Box,
        sampler: unweave::integrator::SamplerKind::default(),
        light_sampling: o.light_sampling,
        light_selection: o.light_selection,
        ray_batches: o.ray_batches,
    };
    let camera = scene.camera(None).unwrap().clone();
    render::<C>(
        scene,
        &accel,
        &ctx,
        &camera,
        &settings,
        &|_| {},
        &AtomicBool::new(false),
    )
}

/// Luminance (cd/m²) of every pixel, row-major (sRGB working space).
pub fn luminances(out: &RenderOutput) -> Vec<f64> {
    let k = glam::Vec3::new(0.212_639, 0.715_169, 0.072_192);
    out.rgb.iter().map(|c| c.dot(k) as f64).collect()
}

/// Mean luminance (cd/m²) over the whole image (sRGB working space).
pub fn mean_luminance(out: &RenderOutput) -> f64 {
    let k = glam::Vec3::new(0.212_639, 0.715_169, 0.072_192);
    out.rgb.iter().map(|c| c.dot(k) as f64).sum::<f64>() / out.rgb.len() as f64
}

/// `doc` loads as `name`; edited by `edit` it must be refused in one line containing every
/// fragment of `expected` (e.g. the JSON pointer and what was expected there).
#[track_caller]
pub fn assert_edit_refused(
    doc: &Value,
    name: &str,
    edit: impl FnOnce(&mut Value),
    expected: &[&str],
) {
    if let Err(e) =
        Scene::load_from_slice(doc.to_string().as_bytes(), Path::new(name), Path::new("."))
    {
        panic!("the unedited document must load: {e}");
    }
    let mut doc = doc.clone();
    edit(&mut doc);
    let e = load_error(&doc.to_string(), name);
    for x in expected {
        assert!(e.contains(x), "expected `{x}` in: {e}");
    }
    println!("{e}");
}

/// The error of loading glTF text `doc` as file `name`, which must be refused (not accepted, not
/// a panic) with one line starting with the file name.
#[track_caller]
pub fn load_error(doc: &str, name: &str) -> String {
    let r = std::panic::catch_unwind(|| {
        Scene::load_from_slice(doc.as_bytes(), Path::new(name), Path::new("."))
    });
    let e = match r {
        Err(_) => panic!("the loader panicked"),
        Ok(Ok(_)) => panic!("accepted"),
        Ok(Err(e)) => e.to_string(),
    };
    assert!(e.starts_with(&format!("{name}: ")), "{e}");
    assert!(!e.contains('\n'), "not one line: {e}");
    e
}

/// Configuration factor from a differential area to the parallel rectangle [x₀, x₁] × [z₀, z₁]
/// (relative to the point) at height `h` above it, facing it: Howell's catalogue of
/// configuration factors, case B-3 (one corner right above the point), superposed with signs
/// over the four corner rectangles. E = π L F for a Lambertian emitter of luminance L.
pub fn parallel_rectangle_factor(x: [f64; 2], z: [f64; 2], h: f64) -> f64 {
    // Odd in a and in b, so the superposition holds wherever the point is.
    let corner = |a: f64, b: f64| {
        let (a, b) = (a / h, b / h);
        let (ra, rb) = ((1.0 + a * a).sqrt(), (1.0 + b * b).sqrt());
        (a / ra * (b / ra).atan() + b / rb * (a / rb).atan()) / (2.0 * std::f64::consts::PI)
    };
    corner(x[1], z[1]) - corner(x[0], z[1]) - corner(x[1], z[0]) + corner(x[0], z[0])
}

/// A square render of the floor y = 0 seen straight down by an orthographic camera of
/// half-extent `view` (image right = +X, image down = +Z) against its expected luminance
/// `expected(x, z)` in cd/m², each pixel's footprint averaged over `n` × `n` points as the box
/// filter averages it.
pub struct FloorComparison {
    /// Rendered luminance summed over blocks of 4 × 4 pixels (row-major).
    pub got_blocks: Vec<f64>,
    /// Expected luminance summed over the same blocks.
    pub want_blocks: Vec<f64>,
    /// RMS over the pixels of their relative errors.
    pub rms_relative_error: f64,
}

impl FloorComparison {
    pub fn new(
        y: &[f64],
        res: usize,
        view: f64,
        n: usize,
        expected: impl Fn(f64, f64) -> f64,
    ) -> Self {
        let blocks = res / 4;
        let mut got_blocks = vec![0.0f64; blocks * blocks];
        let mut want_blocks = vec![0.0f64; blocks * blocks];
        let mut squared = 0.0;
        let at = |pixel: usize, k: usize| {
            ((pixel as f64 + (k as f64 + 0.5) / n as f64) / res as f64 * 2.0 - 1.0) * view
        };
        for row in 0..res {
            for col in 0..res {
                let mut want = 0.0;
                for i in 0..n {
                    for j in 0..n {
                        want += expected(at(col, i), at(row, j)) / (n * n) as f64;
                    }
                }
                let b = (row / 4) * blocks + col / 4;
                squared += (y[row * res + col] / want - 1.0).powi(2);
                got_blocks[b] += y[row * res + col];
                want_blocks[b] += want;
            }
        }
        Self {
            got_blocks,
            want_blocks,
            rms_relative_error: (squared / (res * res) as f64).sqrt(),
        }
    }

    /// Asserts every block within `block_tolerance` and the whole image within `tolerance`
    /// (relative), naming `what` on failure.
    pub fn assert_within(&self, block_tolerance: f64, tolerance: f64, what: &str) {
        for (b, (g, w)) in self.got_blocks.iter().zip(&self.want_blocks).enumerate() {
            assert!(
                (g / w - 1.0).abs() < block_tolerance,
                "{what}, block {b}: {g} vs {w}"
            );
        }
        let got: f64 = self.got_blocks.iter().sum();
        let want: f64 = self.want_blocks.iter().sum();
        assert!(
            (got / want - 1.0).abs() < tolerance,
            "{what}: image sum {got} vs {want}"
        );
    }
}

/// Checks that the committed scene file `path` is `doc` as the test `generator` writes it (with
/// `UNWEAVE_WRITE_SEEDS=1` it is rewritten first) and returns it loaded.
pub fn assert_scene_file_current(mut doc: Value, path: &str, generator: &str) -> Scene {
    doc["asset"]["generator"] = json!(format!("{generator} (UNWEAVE_WRITE_SEEDS=1); do not edit"));
    let text = serde_json::to_string_pretty(&doc).unwrap() + "\n";
    if std::env::var_os("UNWEAVE_WRITE_SEEDS").is_some() {
        std::fs::write(path, &text).unwrap();
    }
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == text,
        "{path} is stale: rerun with UNWEAVE_WRITE_SEEDS=1"
    );
    Scene::load(std::path::Path::new(path)).unwrap()
}
