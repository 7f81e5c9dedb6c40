//! Morph targets and skins: the loader renders the pose a file defines (glTF 2.0 §3.7.2.2 "Morph
//! Targets", §3.7.3 "Skins", §3.7.4 "Instantiation"), and refuses malformed ones with one line
//! naming the JSON path.
//!
//! References, worked by hand in each test (never by calling the loader's own maths):
//! - Morphed attribute = base + Σᵢ wᵢ·targetᵢ with w from `node.weights`, else `mesh.weights`,
//!   else 0; normals and tangent directions renormalised afterwards; a primitive without NORMAL
//!   gets the flat normal of its morphed triangle (glTF 2.0 §3.7.2.2).
//! - Skinned vertex = (Σₖ wₖ·Jⱼₖ)·p with Jⱼ = G(joint j)·IBMⱼ; the skinned mesh node's own
//!   transform is ignored (§3.7.3.2); normals through the inverse transpose of the blended 3×3,
//!   which for the blend a·I + b·R_z(90°) is the rotation by atan2(b, a) about z (a scaled
//!   rotation's inverse transpose is the rotation over the scale); tangents through the 3×3.
//! - A Lambertian plane of albedo ρ facing a directional light of E⊥ lux has luminance ρE⊥/π
//!   (tests/render_lights.rs measures it to 0.0001 %); an orthographic camera's depth AOV is the
//!   distance from its film plane.

mod common;
mod fuzz_common;

use common::*;
use glam::{Vec3, Vec4};
use serde_json::{json, Value};
use std::f32::consts::FRAC_1_SQRT_2;
use std::path::Path;
use unweave::scene::Scene;
use unweave::spectrum::carrier::Rgb;

const NAME: &str = "sm.gltf";

fn load(doc: &str) -> Scene {
    Scene::load_from_slice(doc.as_bytes(), Path::new(NAME), Path::new("."))
        .unwrap_or_else(|e| panic!("does not load: {e}"))
}

#[track_caller]
fn close3(got: &[Vec3], want: &[Vec3], tol: f32, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (*g - *w).abs().max_element() <= tol,
            "{what} {i}: got {g}, expected {w} (all: {got:?})"
        );
    }
}

/// A VEC3 FLOAT accessor with `min`/`max` (which POSITION accessors must have).
fn positions_accessor(g: &mut GltfBuilder, p: &[[f32; 3]]) -> usize {
    let bytes: Vec<u8> = p
        .as_flattened()
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let view = g.raw_view(&bytes, None);
    let lo: Vec<f32> = (0..3)
        .map(|k| p.iter().map(|v| v[k]).fold(f32::MAX, f32::min))
        .collect();
    let hi: Vec<f32> = (0..3)
        .map(|k| p.iter().map(|v| v[k]).fold(f32::MIN, f32::max))
        .collect();
    g.raw_accessor(json!({"bufferView": view, "componentType": 5126, "count": p.len(), "type": "VEC3", "min": lo, "max": hi}))
}

/// An accessor of `kind` over tightly packed bytes (4-byte elements: VEC4 of UNSIGNED_BYTE …).
fn byte_accessor(g: &mut GltfBuilder, bytes: &[u8], count: usize, kind: &str, ct: u32) -> usize {
    let view = g.raw_view(bytes, None);
    g.raw_accessor(json!({"bufferView": view, "componentType": ct, "count": count, "type": kind}))
}

// -- morph targets --

/// The base triangle: in the z = 0 plane, normals +Z, tangents +X (handedness −1).
const P: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// Position displacements of target 0 and target 1.
const D0: [[f32; 3]; 3] = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -0.5, 2.0]];
const D1: [[f32; 3]; 3] = [[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];

/// A triangle mesh (with NORMAL and TANGENT unless `flat`) whose one primitive has `targets`
/// (attribute → accessor, built by `targets`), the mesh's `weights`, and a node with `node`'s
/// properties. Returns the document.
fn morph_doc(
    flat: bool,
    mesh_weights: Option<&[f32]>,
    node: Value,
    targets: impl FnOnce(&mut GltfBuilder) -> Vec<Value>,
) -> Value {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    let pa = positions_accessor(&mut g, &P);
    let mut attributes = json!({"POSITION": pa});
    if !flat {
        attributes["NORMAL"] = json!(g.float_accessor(&[0.0, 0.0, 1.0].repeat(3), "VEC3"));
        attributes["TANGENT"] = json!(g.float_accessor(&[1.0, 0.0, 0.0, -1.0].repeat(3), "VEC4"));
    }
    let targets = targets(&mut g);
    g.raw_mesh(
        json!({"attributes": attributes, "material": m, "targets": targets}),
        node,
    );
    let mut doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    if let Some(w) = mesh_weights {
        doc["meshes"][0]["weights"] = json!(w);
    }
    doc
}

fn position_targets(g: &mut GltfBuilder, deltas: &[[[f32; 3]; 3]]) -> Vec<Value> {
    deltas
        .iter()
        .map(|d| json!({"POSITION": positions_accessor(g, d)}))
        .collect()
}

fn v3(a: [[f32; 3]; 3]) -> Vec<Vec3> {
    a.iter().map(|&p| Vec3::from(p)).collect()
}

#[test]
fn one_target_at_the_mesh_weight() {
    let doc = morph_doc(false, Some(&[0.5]), json!({}), |g| {
        position_targets(g, &[D0])
    });
    let s = load(&doc.to_string());
    // P + 0.5·D0.
    let want = v3([[0.0, 0.0, 0.5], [1.5, 0.0, 0.0], [0.0, 0.75, 1.0]]);
    close3(&s.positions, &want, 1e-6, "position");
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn node_weights_override_mesh_weights_and_absent_weights_are_zero() {
    let doc = morph_doc(false, Some(&[0.5]), json!({"weights": [0.25]}), |g| {
        position_targets(g, &[D0])
    });
    // P + 0.25·D0.
    let want = v3([[0.0, 0.0, 0.25], [1.25, 0.0, 0.0], [0.0, 0.875, 0.5]]);
    close3(&load(&doc.to_string()).positions, &want, 1e-6, "position");
    // Neither node nor mesh weights: the base mesh (§3.7.4 "non-morphed state").
    let doc = morph_doc(false, None, json!({}), |g| position_targets(g, &[D0]));
    close3(&load(&doc.to_string()).positions, &v3(P), 0.0, "position");
}

#[test]
fn displacements_apply_before_the_node_transform() {
    // §3.7.2.2: displacements go "before any transformation matrices". Node: scale (2, 1, 1),
    // then translation (0, 0, 5): P + D0 = (0,0,1), (2,0,0), (0,½,2) → (0,0,6), (4,0,5),
    // (0,½,7). (Deltas added after the transform would put v1 at (3, 0, 5).)
    let node = json!({"weights": [1.0], "scale": [2.0, 1.0, 1.0], "translation": [0.0, 0.0, 5.0]});
    let doc = morph_doc(false, None, node, |g| position_targets(g, &[D0]));
    let want = v3([[0.0, 0.0, 6.0], [4.0, 0.0, 5.0], [0.0, 0.5, 7.0]]);
    close3(&load(&doc.to_string()).positions, &want, 1e-6, "position");
}

#[test]
fn two_targets_add_their_weighted_displacements() {
    let doc = morph_doc(false, Some(&[0.5, 2.0]), json!({}), |g| {
        position_targets(g, &[D0, D1])
    });
    // P + 0.5·D0 + 2·D1.
    let want = v3([[0.0, 2.0, 0.5], [1.5, 0.0, 0.0], [2.0, 0.75, 1.0]]);
    close3(&load(&doc.to_string()).positions, &want, 1e-6, "position");
}

#[test]
fn sparse_target_displaces_only_its_indices() {
    // No bufferView (zeros) and one sparse substitution: vertex 2 moves by (0, 0, 3).
    let doc = morph_doc(false, Some(&[1.0]), json!({}), |g| {
        let iv = g.raw_view(&[2u8], None);
        let vv = g.raw_view(
            &[0.0f32, 0.0, 3.0]
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect::<Vec<u8>>(),
            None,
        );
        let a = g.raw_accessor(json!({"componentType": 5126, "count": 3, "type": "VEC3",
            "min": [0, 0, 0], "max": [0, 0, 3],
            "sparse": {"count": 1, "indices": {"bufferView": iv, "componentType": 5121}, "values": {"bufferView": vv}}}));
        vec![json!({"POSITION": a})]
    });
    let want = v3([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 3.0]]);
    close3(&load(&doc.to_string()).positions, &want, 0.0, "position");
}

#[test]
fn target_without_buffer_view_or_sparse_is_zeros() {
    // §3.6.2: an accessor with neither bufferView nor sparse is initialised with zeros; a target
    // of zero displacements leaves the base mesh, at any weight.
    let doc = morph_doc(false, Some(&[3.0]), json!({}), |g| {
        let a = g.raw_accessor(json!({"componentType": 5126, "count": 3, "type": "VEC3",
            "min": [0, 0, 0], "max": [0, 0, 0]}));
        vec![json!({"POSITION": a})]
    });
    close3(&load(&doc.to_string()).positions, &v3(P), 0.0, "position");
}

#[test]
fn morphed_normals_and_tangents_are_renormalised() {
    let doc = morph_doc(false, Some(&[1.0]), json!({}), |g| {
        let n = g.float_accessor(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0], "VEC3");
        let t = g.float_accessor(&[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0], "VEC3");
        vec![json!({"NORMAL": n, "TANGENT": t})]
    });
    let s = load(&doc.to_string());
    close3(&s.positions, &v3(P), 0.0, "position");
    // (0,0,1) + (1,0,0), + 0, + (0,3,0), each made unit.
    let r10 = 10f32.sqrt();
    let n = [
        Vec3::new(FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2),
        Vec3::Z,
        Vec3::new(0.0, 3.0 / r10, 1.0 / r10),
    ];
    close3(&s.normals, &n, 1e-6, "normal");
    // (1,0,0) + (0,1,0), + 0, + (0,0,2); the handedness −1 is kept.
    let r5 = 5f32.sqrt();
    let t = [
        Vec4::new(FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0, -1.0),
        Vec4::new(1.0, 0.0, 0.0, -1.0),
        Vec4::new(1.0 / r5, 0.0, 2.0 / r5, -1.0),
    ];
    for (i, (got, want)) in s.tangents.iter().zip(t).enumerate() {
        assert!(
            (*got - want).abs().max_element() < 1e-6,
            "tangent {i}: {got} vs {want}"
        );
    }
}

#[test]
fn flat_normals_follow_the_morphed_triangle() {
    // No NORMAL: v2 moves to (0, 1, −1); the face normal (P1−P0)×(P2−P0) = (1,0,0)×(0,1,−1)
    // = (0, 1, 1), made unit.
    let doc = morph_doc(true, Some(&[1.0]), json!({}), |g| {
        position_targets(g, &[[[0.0; 3], [0.0; 3], [0.0, 0.0, -1.0]]])
    });
    let s = load(&doc.to_string());
    let want = v3([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, -1.0]]);
    close3(&s.positions, &want, 0.0, "position");
    close3(
        &s.normals,
        &[Vec3::new(0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2); 3],
        1e-6,
        "flat normal",
    );
}

#[test]
fn degeneracy_is_judged_on_the_morphed_triangle() {
    // Weight 1 moves v2 onto v0: the posed triangle has zero area and is skipped and counted;
    // weight 0 leaves the base triangle, which renders.
    let collapse = [[0.0; 3], [0.0; 3], [0.0, -1.0, 0.0]];
    for (w, triangles) in [(1.0, 0), (0.0, 1)] {
        let doc = morph_doc(true, Some(&[w]), json!({}), |g| {
            position_targets(g, &[collapse])
        });
        let s = load(&doc.to_string());
        assert_eq!(s.triangles.len(), triangles, "weight {w}");
        assert_eq!(s.stats.degenerate_triangles, 1 - triangles, "weight {w}");
        assert_eq!(
            s.warnings
                .iter()
                .any(|m| m.contains("skipped 1 degenerate")),
            triangles == 0,
            "{:?}",
            s.warnings
        );
    }
}

#[test]
fn quantized_target_displacements_decode_like_attributes() {
    // KHR_mesh_quantization "Extending Morph Target Attributes": POSITION deltas may be
    // normalized BYTE, decoded max(c/127, −1); elements padded to 4 bytes.
    let mut doc = morph_doc(false, Some(&[1.0]), json!({}), |g| {
        let bytes: Vec<u8> = [[127i8, 0, 0, 0], [0, -64, 0, 0], [0, 0, -128, 0]]
            .iter()
            .flatten()
            .map(|&c| c as u8)
            .collect();
        let view = g.raw_view(&bytes, Some(4));
        let a = g.raw_accessor(json!({"bufferView": view, "componentType": 5120, "normalized": true, "count": 3, "type": "VEC3",
            "min": [0, -64, -128], "max": [127, 0, 0]}));
        vec![json!({"POSITION": a})]
    });
    let without = load_error(&doc.to_string(), NAME);
    assert!(
        without.contains("/meshes/0/primitives/0/targets/0/POSITION")
            && without.contains("VEC3 normalized BYTE")
            && without.contains("§3.7.2.2"),
        "{without}"
    );
    doc["extensionsUsed"] = json!(["UNWEAVE_spectral", "KHR_mesh_quantization"]);
    doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    let s = load(&doc.to_string());
    let want = v3([[1.0, 0.0, 0.0], [1.0, -64.0 / 127.0, 0.0], [0.0, 1.0, -1.0]]);
    close3(&s.positions, &want, 1e-7, "position");
}

/// A translation animation of node `node` from (0, 0, 0) at 0 s to (5, 0, 0) at 1 s.
fn add_animation(g: &mut GltfBuilder, node: usize) {
    let times: Vec<u8> = [0.0f32, 1.0].iter().flat_map(|v| v.to_le_bytes()).collect();
    let view = g.raw_view(&times, None);
    let input = g.raw_accessor(json!({"bufferView": view, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [1.0]}));
    let output = g.float_accessor(&[0.0, 0.0, 0.0, 5.0, 0.0, 0.0], "VEC3");
    g.animations.push(json!({
        "channels": [{"sampler": 0, "target": {"node": node, "path": "translation"}}],
        "samplers": [{"input": input, "output": output}]
    }));
}

#[test]
fn unapplied_target_attributes_and_animations_are_warned_about() {
    let doc = morph_doc(false, Some(&[1.0]), json!({}), |g| {
        // The mesh node is node 0 (the first node of the builder).
        add_animation(g, 0);
        let uv = g.float_accessor(&[0.5; 6], "VEC2");
        let p = positions_accessor(g, &D1);
        // TEXCOORD_0, TEXCOORD_1 and COLOR_0 targets are applied (`scene_vertex_colors`); a set
        // unweave does not read is not.
        vec![json!({"POSITION": p, "TEXCOORD_2": uv})]
    });
    let s = load(&doc.to_string());
    // P + D1, where the node's static transform (identity) puts it; the animation is not played.
    close3(
        &s.positions,
        &v3([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]),
        0.0,
        "position",
    );
    assert_eq!(s.warnings.len(), 2, "{:?}", s.warnings);
    assert!(
        s.warnings
            .iter()
            .any(|w| w
                .starts_with("sm.gltf: /animations: 1 animation is not played; the static pose")),
        "{:?}",
        s.warnings
    );
    assert!(
        s.warnings.iter().any(|w| w.starts_with(
            "sm.gltf: /meshes/0/primitives/0/targets/0/TEXCOORD_2: morphed TEXCOORD_2 not applied"
        )),
        "{:?}",
        s.warnings
    );
}

// -- skins --

/// Skinned triangle vertices (mesh space).
const SP: [[f32; 3]; 3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 1.0]];

/// JOINTS_n of the three vertices.
type Joints = [[u8; 4]; 3];

/// Joint weights: floats, or normalized UNSIGNED_BYTE (c/255).
enum Weights {
    Float([[f32; 4]; 3]),
    U8([[u8; 4]; 3]),
}

struct Skinned {
    /// JOINTS_0 of each vertex.
    joints: Joints,
    weights: Weights,
    /// A second JOINTS_1/WEIGHTS_1 set.
    second: Option<(Joints, [[f32; 4]; 3])>,
    /// Write `inverseBindMatrices` (else they are identities).
    ibm: bool,
    /// Extra properties of the mesh node (its transform, which must be ignored).
    mesh_node: Value,
    /// A parent of the mesh node with this transform.
    mesh_parent: Option<Value>,
    /// Morph targets (position deltas) and mesh weights.
    morph: Option<([[f32; 3]; 3], f32)>,
    /// One of the 32 inverse bind matrix floats replaced: (index, value).
    ibm_patch: Option<(usize, f32)>,
    /// Every vertex's NORMAL and TANGENT xyz (handedness +1).
    normal: [f32; 3],
    tangent: [f32; 3],
    /// Animate joint A (see [`add_animation`]).
    animate: bool,
}

impl Default for Skinned {
    fn default() -> Self {
        Self {
            // v0 follows joint A, v1 joint B, v2 both halves.
            joints: [[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0]],
            weights: Weights::Float([
                [1.0, 0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0, 0.0],
                [0.5, 0.5, 0.0, 0.0],
            ]),
            second: None,
            ibm: true,
            mesh_node: json!({}),
            mesh_parent: None,
            morph: None,
            ibm_patch: None,
            normal: [1.0, 0.0, 0.0],
            tangent: [0.0, 1.0, 0.0],
            animate: false,
        }
    }
}

/// The triangle `SP` (NORMAL +X, TANGENT +Y) skinned to joint A — node translated (0, 0, 2),
/// IBM T(0, −1, 0) — and its child joint B — translated (1, 0, 0) and turned 90° about +Z,
/// IBM T(−1, 0, 0). Returns the document and the mesh node's index.
fn skin_doc(o: &Skinned) -> (Value, usize) {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    let pa = positions_accessor(&mut g, &SP);
    let na = g.float_accessor(&o.normal.repeat(3), "VEC3");
    let [tx, ty, tz] = o.tangent;
    let ta = g.float_accessor(&[tx, ty, tz, 1.0].repeat(3), "VEC4");
    let ja = byte_accessor(&mut g, o.joints.as_flattened(), 3, "VEC4", 5121);
    let wa = match &o.weights {
        Weights::Float(w) => g.float_accessor(w.as_flattened(), "VEC4"),
        Weights::U8(w) => {
            let view = g.raw_view(w.as_flattened(), None);
            g.raw_accessor(json!({"bufferView": view, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC4"}))
        }
    };
    let mut attributes =
        json!({"POSITION": pa, "NORMAL": na, "TANGENT": ta, "JOINTS_0": ja, "WEIGHTS_0": wa});
    if let Some((j, w)) = &o.second {
        attributes["JOINTS_1"] = json!(byte_accessor(&mut g, j.as_flattened(), 3, "VEC4", 5121));
        attributes["WEIGHTS_1"] = json!(g.float_accessor(w.as_flattened(), "VEC4"));
    }
    let mut prim = json!({"attributes": attributes, "material": m});
    if let Some((d, _)) = &o.morph {
        prim["targets"] = json!([{"POSITION": positions_accessor(&mut g, d)}]);
    }
    let b = g.raw_node(json!({"name": "B", "translation": [1.0, 0.0, 0.0], "rotation": [0.0, 0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2]}));
    let a = g.raw_node(json!({"name": "A", "translation": [0.0, 0.0, 2.0], "children": [b]}));
    let mut skin = json!({"joints": [a, b]});
    if o.ibm {
        // Column-major: T(0, −1, 0) and T(−1, 0, 0).
        let mut cols = Vec::new();
        for t in [[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]] {
            cols.extend([1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
            cols.extend([t[0], t[1], t[2], 1.0]);
        }
        if let Some((i, v)) = o.ibm_patch {
            cols[i] = v;
        }
        skin["inverseBindMatrices"] = json!(g.float_accessor(&cols, "MAT4"));
    }
    g.skins.push(skin);
    if o.animate {
        add_animation(&mut g, a);
    }
    let mut node = o.mesh_node.clone();
    node["skin"] = json!(0);
    let mesh_node = g.raw_mesh(prim, node);
    if let Some(parent) = &o.mesh_parent {
        let mut parent = parent.clone();
        parent["children"] = json!([mesh_node]);
        g.raw_node(parent);
    }
    let mut doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    if let Some((_, w)) = &o.morph {
        doc["meshes"][0]["weights"] = json!([w]);
    }
    (doc, mesh_node)
}

/// The pose of [`skin_doc`] with inverse bind matrices, worked by hand:
/// J_A·p = p + (0, −1, 2); J_B·p = R_z(90°)(p − (1, 0, 0)) + (1, 0, 2), R_z(x, y, z) = (−y, x, z).
/// v0 = J_A(0,1,0) = (0,0,2); v1 = J_B(1,0,0) = (1,0,2); v2 = ½J_A(1,1,1) + ½J_B(1,1,1)
/// = ½(1,0,3) + ½(0,0,3) = (½,0,3).
fn skinned_positions(b_share_of_v2: f32) -> Vec<Vec3> {
    vec![
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(1.0, 0.0, 2.0),
        Vec3::new(1.0 - b_share_of_v2, 0.0, 3.0),
    ]
}

/// Normals and tangent directions of that pose: v0 keeps +X / +Y (J_A has no rotation), v1 is
/// turned 90° (+Y / −X); v2's blend a·I + b·R_z(90°) turns both by atan2(b, a).
fn skinned_frames(b_share_of_v2: f32) -> (Vec<Vec3>, Vec<Vec3>) {
    let phi = b_share_of_v2.atan2(1.0 - b_share_of_v2);
    let n = vec![Vec3::X, Vec3::Y, Vec3::new(phi.cos(), phi.sin(), 0.0)];
    let t = vec![Vec3::Y, Vec3::NEG_X, Vec3::new(-phi.sin(), phi.cos(), 0.0)];
    (n, t)
}

#[track_caller]
fn check_pose(s: &Scene, b_share_of_v2: f32) {
    close3(
        &s.positions,
        &skinned_positions(b_share_of_v2),
        1e-6,
        "position",
    );
    let (n, t) = skinned_frames(b_share_of_v2);
    close3(&s.normals, &n, 1e-6, "normal");
    let tangents: Vec<Vec3> = s.tangents.iter().map(|t| t.truncate()).collect();
    close3(&tangents, &t, 1e-6, "tangent");
    assert!(s.tangents.iter().all(|t| t.w == 1.0), "{:?}", s.tangents);
}

#[test]
fn two_joint_skin_blends_the_joint_matrices() {
    let (doc, _) = skin_doc(&Skinned::default());
    let s = load(&doc.to_string());
    check_pose(&s, 0.5);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn normals_follow_the_inverse_transpose_of_the_blend_and_tangents_the_blend() {
    // v2's blend ½I + ½R_z(90°) = [[½,−½,0],[½,½,0],[0,0,1]]: its xy block is s·R_z(45°) with
    // s² = ½, so the inverse transpose is R_z(45°)/s in xy and 1 in z. Normal (1,0,1)/√2 →
    // (½/s², ½/s², 1) ∝ (1, 1, 1); tangent (0,1,1)/√2 → M·t ∝ (−½, ½, 1). (The blend itself
    // would turn the normal to (½, ½, 1), its inverse transpose the tangent to (−1, 1, 1).)
    let (doc, _) = skin_doc(&Skinned {
        normal: [FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2],
        tangent: [0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2],
        ..Skinned::default()
    });
    let s = load(&doc.to_string());
    let r3 = 1.0 / 3f32.sqrt();
    let r6 = 1.0 / 6f32.sqrt();
    // v0: J_A has no rotation; v1: R_z(90°) maps (x, y, z) to (−y, x, z).
    let n = [
        Vec3::new(FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2),
        Vec3::new(0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2),
        Vec3::new(r3, r3, r3),
    ];
    close3(&s.normals, &n, 1e-6, "normal");
    let t = [
        Vec3::new(0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2),
        Vec3::new(-FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2),
        Vec3::new(-r6, r6, 2.0 * r6),
    ];
    let tangents: Vec<Vec3> = s.tangents.iter().map(|t| t.truncate()).collect();
    close3(&tangents, &t, 1e-6, "tangent");
}

#[test]
fn a_mirroring_joint_keeps_flat_faces_outward() {
    // glTF 2.0 §3.7.4: a transform of negative determinant makes the winding clockwise. The
    // triangle P (no NORMAL, counter-clockwise about +Z) bound to a joint scaled (−1, 1, 1)
    // becomes (0,0,0), (−1,0,0), (0,1,0); its front face still points along +Z, the mirror
    // image of +Z in x.
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    let pa = positions_accessor(&mut g, &P);
    let ja = byte_accessor(&mut g, &[0u8; 12], 3, "VEC4", 5121);
    let wa = g.float_accessor(&[1.0, 0.0, 0.0, 0.0].repeat(3), "VEC4");
    let joint = g.raw_node(json!({"scale": [-1.0, 1.0, 1.0]}));
    g.skins.push(json!({"joints": [joint]}));
    g.raw_mesh(
        json!({"attributes": {"POSITION": pa, "JOINTS_0": ja, "WEIGHTS_0": wa}, "material": m}),
        json!({"skin": 0}),
    );
    let s = g.scene();
    close3(&s.normals, &[Vec3::Z; 3], 1e-6, "flat normal");
    let [a, b, c] = s.triangles[0].map(|i| s.positions[i as usize]);
    let face = (b - a).cross(c - a).normalize();
    assert!((face - Vec3::Z).length() < 1e-6, "winding gives {face}");
    let mut corners: Vec<[i32; 3]> = s
        .positions
        .iter()
        .map(|p| p.to_array().map(|x| x as i32))
        .collect();
    corners.sort_unstable();
    assert_eq!(corners, [[-1, 0, 0], [0, 0, 0], [0, 1, 0]]);
}

#[test]
fn the_skinned_mesh_nodes_own_transform_is_ignored() {
    // §3.7.3.2: "the transform of the skinned mesh node MUST be ignored" — its own TRS and its
    // parent's.
    let (doc, _) = skin_doc(&Skinned {
        mesh_node: json!({"translation": [10.0, 0.0, 0.0], "scale": [3.0, 3.0, 3.0]}),
        mesh_parent: Some(
            json!({"translation": [0.0, -7.0, 0.0], "rotation": [0.0, 1.0, 0.0, 0.0]}),
        ),
        ..Skinned::default()
    });
    check_pose(&load(&doc.to_string()), 0.5);
}

#[test]
fn without_inverse_bind_matrices_the_joints_global_transforms_apply() {
    // J_A = T(0,0,2), J_B = T(0,0,2)·T(1,0,0)·R_z(90°): v0 = (0,1,2); v1 = (0,1,0) + (1,0,2)
    // = (1,1,2); v2 = ½(1,1,3) + ½((−1,1,1) + (1,0,2)) = (½, 1, 3).
    let (doc, _) = skin_doc(&Skinned {
        ibm: false,
        ..Skinned::default()
    });
    let want = [
        Vec3::new(0.0, 1.0, 2.0),
        Vec3::new(1.0, 1.0, 2.0),
        Vec3::new(0.5, 1.0, 3.0),
    ];
    close3(&load(&doc.to_string()).positions, &want, 1e-6, "position");
}

#[test]
fn normalized_byte_weights_and_a_second_joint_set() {
    // v2 weighs 51/255 = 0.2 on A and 204/255 = 0.8 on B.
    let (doc, _) = skin_doc(&Skinned {
        weights: Weights::U8([[255, 0, 0, 0], [255, 0, 0, 0], [51, 204, 0, 0]]),
        ..Skinned::default()
    });
    check_pose(&load(&doc.to_string()), 0.8);
    // The same split over JOINTS_0/WEIGHTS_0 (A: 0.2) and JOINTS_1/WEIGHTS_1 (B: 0.8).
    let (doc, _) = skin_doc(&Skinned {
        weights: Weights::Float([
            [1.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.2, 0.0, 0.0, 0.0],
        ]),
        second: Some((
            [[0, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0]],
            [[0.0; 4], [0.0; 4], [0.8, 0.0, 0.0, 0.0]],
        )),
        ..Skinned::default()
    });
    check_pose(&load(&doc.to_string()), 0.8);
}

#[test]
fn weights_that_do_not_sum_to_one_are_renormalised_with_a_warning() {
    // v2: 1 + 1 = 2 → ½ each; v1: 0.9 → 1.
    let (doc, _) = skin_doc(&Skinned {
        weights: Weights::Float([
            [1.0, 0.0, 0.0, 0.0],
            [0.9, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0],
        ]),
        ..Skinned::default()
    });
    let s = load(&doc.to_string());
    check_pose(&s, 0.5);
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    let w = &s.warnings[0];
    // WEIGHTS_0 is accessor 4 (POSITION, NORMAL, TANGENT, JOINTS_0, WEIGHTS_0).
    assert!(
        w.starts_with("sm.gltf: /accessors/4: the joint weights of vertex 1 sum to 0.9")
            && w.contains("the 2 vertices"),
        "{w}"
    );
}

#[test]
fn morph_targets_apply_before_skinning() {
    // Every vertex follows joint B only; target 0 moves v1 by (0, 1, 0) in mesh space, then
    // J_B turns it: J_B(1,1,0) = R_z(0,1,0) + (1,0,2) = (−1,0,0) + (1,0,2) = (0,0,2). (Skinning
    // first and adding the delta after would give (1,1,2).) v0: J_B(0,1,0) = (−1,−1,0) + (1,0,2)
    // = (0,−1,2); v2: J_B(1,1,1) = (0,0,3).
    let (doc, _) = skin_doc(&Skinned {
        joints: [[1, 0, 0, 0]; 3],
        weights: Weights::Float([[1.0, 0.0, 0.0, 0.0]; 3]),
        morph: Some(([[0.0; 3], [0.0, 1.0, 0.0], [0.0; 3]], 1.0)),
        ..Skinned::default()
    });
    let want = [
        Vec3::new(0.0, -1.0, 2.0),
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(0.0, 0.0, 3.0),
    ];
    close3(&load(&doc.to_string()).positions, &want, 1e-6, "position");
}

// -- render --

/// A unit quad at the origin facing +Y, skinned (weight 1, identity IBM) to a joint translated
/// (1, 2, 0.5), its mesh node translated (−5, 0, 0) (ignored); a directional light of 1000 lux
/// along −Y; an orthographic camera at (0, 10, 0) looking down with ymag = 2 at 16 × 16 px, so
/// a pixel is 0.25 units, the image top is −Z, and the posed quad x ∈ [0.5, 1.5], z ∈ [0, 1]
/// covers columns 10–13 and rows 8–11 exactly.
#[test]
fn a_quad_moved_by_its_joint_renders_where_the_joint_put_it() {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    let corners = [
        [-0.5, 0.0, -0.5],
        [0.5, 0.0, -0.5],
        [0.5, 0.0, 0.5],
        [-0.5, 0.0, 0.5],
    ];
    let pa = positions_accessor(&mut g, &corners);
    let na = g.float_accessor(&[0.0, 1.0, 0.0].repeat(4), "VEC3");
    let ja = byte_accessor(&mut g, &[0u8; 16], 4, "VEC4", 5121);
    let wa = g.float_accessor(&[1.0, 0.0, 0.0, 0.0].repeat(4), "VEC4");
    // (v2 − v0) × (v1 − v0) = (1,0,1) × (1,0,0) = (0, 1, 0): counter-clockwise seen from +Y.
    let ib: Vec<u8> = [0u32, 2, 1, 0, 3, 2]
        .iter()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let ia = byte_accessor(&mut g, &ib, 6, "SCALAR", 5125);
    let joint = g.raw_node(json!({"translation": [1.0, 2.0, 0.5]}));
    g.skins.push(json!({"joints": [joint]}));
    g.raw_mesh(
        json!({"attributes": {"POSITION": pa, "NORMAL": na, "JOINTS_0": ja, "WEIGHTS_0": wa}, "indices": ia, "material": m}),
        json!({"skin": 0, "translation": [-5.0, 0.0, 0.0]}),
    );
    let e_lux = 1000.0;
    g.light(
        json!({"type": "directional", "intensity": e_lux}),
        [0.0, 5.0, 0.0],
        look_along([0.0, -1.0, 0.0]),
    );
    g.camera_orthographic([0.0, 10.0, 0.0], LOOK_DOWN, 2.0, 2.0);
    let scene = g.scene();
    let o = Options {
        res: 16,
        spp: 4,
        ..Options::default()
    };
    let out = render_scene::<Rgb>(&scene, &o);
    let lum = luminances(&out);
    let want_cd_m2 = 0.5 * e_lux / std::f64::consts::PI;
    let mut hits = 0;
    for row in 0..16 {
        for col in 0..16 {
            let i = row * 16 + col;
            let inside = (10..14).contains(&col) && (8..12).contains(&row);
            if inside {
                hits += 1;
                assert!(
                    (out.depth[i] - 8.0).abs() < 1e-4,
                    "pixel ({col}, {row}): depth {} (expected 10 − 2 = 8)",
                    out.depth[i]
                );
                assert!(
                    (lum[i] / want_cd_m2 - 1.0).abs() < 1e-3,
                    "pixel ({col}, {row}): {} cd/m², expected ρE/π = {want_cd_m2}",
                    lum[i]
                );
            } else {
                assert!(
                    out.depth[i].is_infinite() && lum[i] == 0.0,
                    "pixel ({col}, {row}) should see nothing: depth {}, {} cd/m²",
                    out.depth[i],
                    lum[i]
                );
            }
        }
    }
    assert_eq!(hits, 16);
}

// -- malformed input: one line naming the JSON path, never a panic --

/// `doc` loads; edited by `edit` it must be refused with every fragment of `expected`.
#[track_caller]
fn refused(doc: &Value, edit: impl FnOnce(&mut Value), expected: &[&str]) {
    assert_edit_refused(doc, NAME, edit, expected);
}

#[test]
fn malformed_morph_targets_are_refused_with_their_location() {
    // Accessors: 0 POSITION, 1 NORMAL, 2 TANGENT, 3 the target's POSITION displacements.
    let doc = morph_doc(false, Some(&[0.5]), json!({}), |g| {
        position_targets(g, &[D0])
    });
    // glTF 2.0 §3.7.2.2: one weight per target, on the mesh and on the node.
    refused(
        &doc,
        |d| d["meshes"][0]["weights"] = json!([0.5, 0.5]),
        &["sm.gltf: /meshes/0/weights: has 2 weights but the mesh has 1 morph target;"],
    );
    refused(
        &doc,
        |d| d["nodes"][0]["weights"] = json!([]),
        &["/nodes/0/weights: has 0 weights but the mesh has 1 morph target (those of /meshes/0)"],
    );
    refused(
        &doc,
        |d| d["nodes"][0]["weights"] = json!(["half"]),
        &["/nodes/0/weights: is [\"half\"], not an array of numbers"],
    );
    // "All primitives MUST have the same number of morph targets."
    refused(
        &doc,
        |d| {
            let mut second = d["meshes"][0]["primitives"][0].clone();
            second.as_object_mut().unwrap().remove("targets");
            d["meshes"][0]["primitives"]
                .as_array_mut()
                .unwrap()
                .push(second);
        },
        &["/meshes/0/primitives/1/targets: 0 morph targets, but primitive 0 of the mesh has 1;"],
    );
    // The accessor types of the §3.7.2.2 table, its count, its attribute.
    refused(
        &doc,
        |d| d["accessors"][3]["type"] = json!("VEC2"),
        &[
            "/meshes/0/primitives/0/targets/0/POSITION: `/accessors/3` is VEC2 FLOAT",
            "must be one of VEC3 FLOAT",
        ],
    );
    refused(
        &doc,
        |d| d["accessors"][3]["count"] = json!(2),
        &["/meshes/0/primitives/0/targets/0/POSITION: `/accessors/3` has 2 elements but the primitive's POSITION has 3"],
    );
    refused(
        &doc,
        |d| {
            let a = d["meshes"][0]["primitives"][0]["attributes"]
                .as_object_mut()
                .unwrap();
            a.remove("NORMAL");
            a.remove("TANGENT");
            d["meshes"][0]["primitives"][0]["targets"][0]["NORMAL"] = json!(1);
        },
        &["/meshes/0/primitives/0/targets/0/NORMAL: the primitive has no NORMAL attribute to displace"],
    );
    refused(
        &doc,
        |d| d["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = json!(99),
        &["/meshes/0/primitives/0/targets/0/POSITION: 99 is not an index into `accessors`"],
    );
    refused(
        &doc,
        |d| d["meshes"][0]["primitives"][0]["targets"] = json!({"POSITION": 3}),
        &["/meshes/0/primitives/0/targets: must be an array"],
    );
    // A weight that carries the vertices past the f32 range: refused, not rendered as inf/NaN.
    refused(
        &doc,
        |d| d["meshes"][0]["weights"] = json!([3e38]),
        &["/meshes/0/primitives/0: vertex 2 is not finite once posed"],
    );
}

#[test]
fn malformed_skins_are_refused_with_their_location() {
    // Accessors: 0 POSITION, 1 NORMAL, 2 TANGENT, 3 JOINTS_0, 4 WEIGHTS_0, 5 inverse bind
    // matrices; nodes: 0 joint B, 1 joint A, 2 the mesh node.
    let (doc, mesh_node) = skin_doc(&Skinned::default());
    assert_eq!(mesh_node, 2);
    // §3.7.3.3: "All joint values MUST be within the range of joints in the skin."
    refused(
        &doc,
        |d| d["skins"][0]["joints"] = json!([1]),
        &["/meshes/0/primitives/0/attributes/JOINTS_0: vertex 1 names joint 1, but /skins/0 has 1 joint"],
    );
    // §3.7.3.1: MAT4 FLOAT inverse bind matrices, at least one per joint, fourth row (0,0,0,1).
    refused(
        &doc,
        |d| d["accessors"][5]["count"] = json!(1),
        &["/skins/0/inverseBindMatrices: `/accessors/5` has 1 matrix for 2 joints"],
    );
    refused(
        &doc,
        |d| d["accessors"][5]["type"] = json!("MAT3"),
        &["/skins/0/inverseBindMatrices: `/accessors/5` is MAT3 FLOAT; inverse bind matrices must be MAT4 FLOAT"],
    );
    refused(
        &doc,
        |d| d["accessors"][5]["componentType"] = json!(5122),
        &["/skins/0/inverseBindMatrices: `/accessors/5` is MAT4 SHORT"],
    );
    refused(
        &doc,
        |d| d["skins"][0]["inverseBindMatrices"] = json!(3),
        &["/skins/0/inverseBindMatrices: `/accessors/3` is VEC4 UNSIGNED_BYTE"],
    );
    // Element 3 of matrix 1 (column 0, row 3) set to 1: its fourth row reads (1, 0, 0, 1).
    let (bad_row, _) = skin_doc(&Skinned {
        ibm_patch: Some((16 + 3, 1.0)),
        ..Skinned::default()
    });
    let e = load_error(&bad_row.to_string(), NAME);
    assert!(
        e.contains(
            "/accessors/5: inverse bind matrix 1 has the fourth row [1, 0, 0, 1], not (0, 0, 0, 1)"
        ),
        "{e}"
    );
    // §3.7.3.3 attribute types: JOINTS_n VEC4 UNSIGNED_BYTE/SHORT, WEIGHTS_n VEC4 FLOAT or
    // normalized UNSIGNED_BYTE/SHORT.
    refused(
        &doc,
        |d| d["accessors"][3]["componentType"] = json!(5126),
        &[
            "/meshes/0/primitives/0/attributes/JOINTS_0: `/accessors/3` is VEC4 of FLOAT",
            "(glTF 2.0 §3.7.3.3)",
        ],
    );
    refused(
        &doc,
        |d| d["accessors"][4]["type"] = json!("VEC3"),
        &["/meshes/0/primitives/0/attributes/WEIGHTS_0: `/accessors/4` is VEC3 of FLOAT"],
    );
    // The skin's references.
    refused(
        &doc,
        |d| d["skins"][0]["joints"] = json!([]),
        &["/skins/0/joints: must list at least one joint node"],
    );
    refused(
        &doc,
        |d| d["skins"][0]["joints"][1] = json!(9),
        &["/skins/0/joints/1: 9 is not an index into `nodes`"],
    );
    refused(
        &doc,
        |d| d["nodes"][2]["skin"] = json!(1),
        &["/nodes/2/skin: 1 is not an index into `skins`"],
    );
    // A skinned primitive needs its joints and weights, in pairs.
    refused(
        &doc,
        |d| {
            let a = d["meshes"][0]["primitives"][0]["attributes"]
                .as_object_mut()
                .unwrap();
            a.remove("JOINTS_0");
            a.remove("WEIGHTS_0");
        },
        &["/meshes/0/primitives/0/attributes: has no JOINTS_0 and WEIGHTS_0, but its node is skinned by /skins/0"],
    );
    refused(
        &doc,
        |d| {
            d["meshes"][0]["primitives"][0]["attributes"]
                .as_object_mut()
                .unwrap()
                .remove("WEIGHTS_0");
        },
        &["/meshes/0/primitives/0/attributes: has JOINTS_0 but no WEIGHTS_0"],
    );
    // Weights: not negative, not all zero.
    let (negative, _) = skin_doc(&Skinned {
        weights: Weights::Float([
            [1.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [1.5, -0.5, 0.0, 0.0],
        ]),
        ..Skinned::default()
    });
    let e = load_error(&negative.to_string(), NAME);
    assert!(
        e.contains("/accessors/4: WEIGHTS_0 of vertex 2 has the weight -0.5; joint weights must not be negative"),
        "{e}"
    );
    let (zero, _) = skin_doc(&Skinned {
        weights: Weights::Float([[1.0, 0.0, 0.0, 0.0], [0.0; 4], [0.5, 0.5, 0.0, 0.0]]),
        ..Skinned::default()
    });
    let e = load_error(&zero.to_string(), NAME);
    assert!(
        e.contains("/accessors/4: the joint weights of vertex 1 sum to 0"),
        "{e}"
    );
    // Joint transforms past the f32 range: a joint's global transform, and a joint matrix.
    refused(
        &doc,
        |d| {
            d["nodes"][0]["translation"] = json!([3e38, 0.0, 0.0]);
            d["nodes"][1]["translation"] = json!([3e38, 0.0, 0.0]);
        },
        &["/skins/0/joints/1: node 0 has no finite global transform"],
    );
    let (huge, _) = skin_doc(&Skinned {
        ibm_patch: Some((0, 3e38)),
        ..Skinned::default()
    });
    refused(
        &huge,
        |d| d["nodes"][1]["scale"] = json!([10.0, 1.0, 1.0]),
        &["/meshes/0/primitives/0: vertex 0 is not finite once posed"],
    );
}

// -- fuzz seed --

const SEED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/skin-morph.gltf");

/// The skinned, morphed and animated triangle that `tests/fuzz_gltf.rs` mutates: the committed
/// file is what this builder writes (`UNWEAVE_WRITE_SEEDS=1` rewrites it), and it loads to the
/// pose worked out by hand in [`morph_targets_apply_before_skinning`].
#[test]
fn fuzz_seed_is_current() {
    let (doc, _) = skin_doc(&Skinned {
        joints: [[1, 0, 0, 0]; 3],
        weights: Weights::Float([[1.0, 0.0, 0.0, 0.0]; 3]),
        morph: Some(([[0.0; 3], [0.0, 1.0, 0.0], [0.0; 3]], 1.0)),
        animate: true,
        ..Skinned::default()
    });
    let s = assert_scene_file_current(doc, SEED, "tests/scene_skin_morph.rs fuzz_seed_is_current");
    let want = [
        Vec3::new(0.0, -1.0, 2.0),
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(0.0, 0.0, 3.0),
    ];
    close3(&s.positions, &want, 1e-6, "position");
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("/animations: 1 animation is not played")),
        "{:?}",
        s.warnings
    );
}

/// The seed's JSON mutated 1–3 times per case (hostile values, deleted members, copied subtrees:
/// joints, weights, targets and matrices included) always loads or fails with one line naming
/// the file, never panics (the harness of `tests/fuzz_gltf.rs`, which spreads its cases over
/// every seed; this one spends them all on skins and morph targets).
#[test]
fn mutated_skin_and_morph_seed_never_panics() {
    let (accepted, refused) =
        fuzz_common::mutated_gltf_seed("skin-morph", SEED, NAME, fuzz_common::case_count(3000));
    assert!(
        accepted > 100 && refused > 300,
        "{accepted} accepted, {refused} refused"
    );
}
