//! `EXT_mesh_gpu_instancing`: a node draws its mesh once per instance, instance i placed at
//! `NodeWorldXform · Tᵢ · Rᵢ · Sᵢ` (the extension's "Transformation Order", column vectors), and
//! not once more by itself; malformed instancing is refused with one line naming the JSON path.
//!
//! References, worked by hand in each test (never by calling the loader's maths):
//! - Positions: the unit quad's corners through S, then R (Rz(90°): (x, y, z) → (−y, x, z);
//!   Rx(90°): (x, y, z) → (x, −z, y)), then T, then the node's scale and translation.
//! - Normals transform by the inverse transpose: for M = R·S with R a rotation and S diagonal,
//!   M⁻ᵀ = R·S⁻¹; tangents by M itself; a mirroring instance (det < 0) keeps the front face on
//!   the side the inverse-transposed normal points to and flips the tangent's handedness (so that
//!   w·(n × t) is still the transformed bitangent).
//! - Normalized SHORT components decode as max(c/32767, −1) (glTF 2.0 §3.11).
//! - An emissive surface of luminance L seen head-on by an orthographic camera reads L in every
//!   pixel it covers entirely, and a black background 0 (tests/render_analytic.rs).

mod common;
mod fuzz_common;

use common::*;
use glam::{Vec3, Vec4};
use serde_json::{json, Value};
use std::f32::consts::FRAC_1_SQRT_2;
use std::path::Path;
use unweave::scene::Scene;
use unweave::spectrum::carrier::Rgb;

const NAME: &str = "inst.gltf";
const EXT: &str = "EXT_mesh_gpu_instancing";

fn load(doc: &str) -> Scene {
    Scene::load_from_slice(doc.as_bytes(), Path::new(NAME), Path::new("."))
        .unwrap_or_else(|e| panic!("does not load: {e}"))
}

/// The world-space corners of every loaded triangle, in order.
fn triangles(s: &Scene) -> Vec<[Vec3; 3]> {
    s.triangles
        .iter()
        .map(|t| t.map(|v| s.positions[v as usize]))
        .collect()
}

#[track_caller]
fn close(got: Vec3, want: Vec3, tol: f32, what: &str) {
    assert!(
        (got - want).abs().max_element() <= tol,
        "{what}: got {got}, expected {want}"
    );
}

/// The unit quad's corners (z = 0, front face +Z) and its two triangles.
const QUAD: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
];
const QUAD_TRIS: [[u32; 3]; 2] = [[0, 1, 2], [0, 2, 3]];

/// The unit quad with NORMAL `normal` and TANGENT `tangent` at every corner, as the last node.
fn quad(g: &mut GltfBuilder, normal: [f32; 3], tangent: [f32; 4]) -> usize {
    let m = g.lambertian([0.5; 3], None, None);
    g.mesh_with_attributes(
        &QUAD,
        &QUAD_TRIS,
        m,
        Some(&[normal; 4]),
        None,
        Some(&[tangent; 4]),
    );
    g.last_node()
}

/// The quad's two triangles once per instance, from the instance's corner positions.
fn quad_triangles(corners: &[[Vec3; 4]]) -> Vec<[Vec3; 3]> {
    corners
        .iter()
        .flat_map(|c| QUAD_TRIS.map(|t| t.map(|v| c[v as usize])))
        .collect()
}

const S45: f32 = FRAC_1_SQRT_2;
/// Rz(90°) and Rx(90°) as quaternions (x, y, z, w).
const RZ90: [f32; 4] = [0.0, 0.0, S45, S45];
const RX90: [f32; 4] = [S45, 0.0, 0.0, S45];

/// The quad under a node with translation (10, 20, 30) and scale (2, 3, 4), instanced three
/// times: (0) T = (1, 0, 0); (1) R = Rz(90°); (2) T = (0, 0, 1), R = Rx(90°), S = (3, ½, 1).
fn three_instances() -> (GltfBuilder, usize) {
    let mut g = GltfBuilder::default();
    let node = quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    let n = g.node_mut(node);
    n["translation"] = json!([10.0, 20.0, 30.0]);
    n["scale"] = json!([2.0, 3.0, 4.0]);
    g.gpu_instancing(
        node,
        Some(&[[1.0, 0.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0]]),
        Some(&[IDENTITY, RZ90, RX90]),
        Some(&[[1.0; 3], [1.0; 3], [3.0, 0.5, 1.0]]),
    );
    (g, node)
}

#[test]
fn three_instances_land_where_their_transforms_put_them() {
    let (mut g, node) = three_instances();
    // A light on the instanced node: the extension instances the mesh only.
    g.light(
        json!({"type": "point", "intensity": 1.0}),
        [0.0; 3],
        IDENTITY,
    );
    let light_node = g.last_node();
    let light = g.node_mut(light_node)["extensions"]["KHR_lights_punctual"].take();
    *g.node_mut(light_node) = json!({});
    g.node_mut(node)["extensions"]["KHR_lights_punctual"] = light;
    let s = load(&g.to_json());
    let v = |x, y, z| Vec3::new(x, y, z);
    // Node: p ↦ (2x + 10, 3y + 20, 4z + 30), applied to each instance's corners:
    // (0) corner + (1, 0, 0): (1,0,0) (2,0,0) (2,1,0) (1,1,0);
    // (1) Rz(90°) corner: (0,0,0) (0,1,0) (−1,1,0) (−1,0,0);
    // (2) S: (0,0,0) (3,0,0) (3,½,0) (0,½,0); Rx(90°): (0,0,0) (3,0,0) (3,0,½) (0,0,½);
    //     + (0,0,1): (0,0,1) (3,0,1) (3,0,1.5) (0,0,1.5).
    let want = quad_triangles(&[
        [
            v(12., 20., 30.),
            v(14., 20., 30.),
            v(14., 23., 30.),
            v(12., 23., 30.),
        ],
        [
            v(10., 20., 30.),
            v(10., 23., 30.),
            v(8., 23., 30.),
            v(8., 20., 30.),
        ],
        [
            v(10., 20., 34.),
            v(16., 20., 34.),
            v(16., 20., 36.),
            v(10., 20., 36.),
        ],
    ]);
    let got = triangles(&s);
    assert_eq!(
        got.len(),
        6,
        "3 instances × 2 triangles, no uninstanced copy"
    );
    for (t, (g, w)) in got.iter().zip(&want).enumerate() {
        for k in 0..3 {
            close(g[k], w[k], 1e-5, &format!("triangle {t} corner {k}"));
        }
    }
    assert_eq!(s.stats.triangles, 6);
    assert_eq!(s.lights.len(), 1, "the node's light is placed once");
    close(s.lights[0].position, v(10., 20., 30.), 0.0, "light");
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn normals_follow_the_inverse_transpose_and_mirrors_keep_the_front_face() {
    let mut g = GltfBuilder::default();
    let n0 = [FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2];
    let node = quad(&mut g, n0, [1.0, 0.0, 0.0, 1.0]);
    // (0) R = Rz(90°), S = (2, 1, 1); (1) S = (−1, 1, 1), a mirror.
    g.gpu_instancing(
        node,
        None,
        Some(&[RZ90, IDENTITY]),
        Some(&[[2.0, 1.0, 1.0], [-1.0, 1.0, 1.0]]),
    );
    let s = load(&g.to_json());
    assert_eq!(s.triangles.len(), 4);
    // (0) M⁻ᵀ n = Rz(90°) · S⁻¹ · (1, 0, 1)/√2 ∝ Rz(90°) · (½, 0, 1) = (0, ½, 1) ∝ (0, 1, 2)/√5;
    // the tangent M · (1, 0, 0) = Rz(90°) · (2, 0, 0) ∝ (0, 1, 0), handedness kept.
    let r5 = 5f32.sqrt();
    for v in &s.triangles[0] {
        let i = *v as usize;
        close(
            s.normals[i],
            Vec3::new(0.0, 1.0 / r5, 2.0 / r5),
            1e-6,
            "normal 0",
        );
        let t = s.tangents[i];
        close(t.truncate(), Vec3::Y, 1e-6, "tangent 0");
        assert_eq!(t.w, 1.0);
    }
    // (1) M⁻ᵀ n = S⁻¹ n = (−1, 0, 1)/√2; the tangent (−1, 0, 0) with w = −1, since the
    // transformed bitangent M · (n₀ × t₀) = M · (0, 1, 0)/… stays +Y while n × t turns to −Y.
    for v in &s.triangles[2] {
        let i = *v as usize;
        close(
            s.normals[i],
            Vec3::new(-FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2),
            1e-6,
            "normal 1",
        );
        assert_eq!(s.tangents[i], Vec4::new(-1.0, 0.0, 0.0, -1.0));
    }
    // The mirror turns the quad's (0,0,0) → (1,0,0) → (1,1,0) into a clockwise triangle seen
    // from +Z; the loader swaps it back so that its geometric normal is +Z, the side its
    // (inverse-transposed) normal points to, as for any mirrored node.
    for t in &triangles(&s)[2..] {
        let ng = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        close(ng, Vec3::Z, 1e-6, "mirrored face normal");
    }
    for t in &triangles(&s)[..2] {
        let ng = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        close(ng, Vec3::Z, 1e-6, "face normal");
    }
}

/// A VEC4 normalized SHORT accessor over `codes`.
fn short_quaternions(g: &mut GltfBuilder, codes: &[[i16; 4]]) -> usize {
    let bytes: Vec<u8> = codes
        .as_flattened()
        .iter()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let view = g.raw_view(&bytes, None);
    g.raw_accessor(json!({"bufferView": view, "componentType": 5122, "normalized": true, "count": codes.len(), "type": "VEC4"}))
}

#[test]
fn normalized_short_rotations_decode_to_their_quaternions() {
    let mut g = GltfBuilder::default();
    let node = quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    g.gpu_instancing(node, Some(&[[0.0; 3], [0.0; 3]]), None, None);
    // (0) 60° about Z, (0, 0, ½, √3/2): codes round(0.5 · 32767) = 16384 and
    // round(0.866025 · 32767) = 28377. (1) −90° about X, (−√½, 0, 0, √½): ∓23170.
    let a = short_quaternions(&mut g, &[[0, 0, 16384, 28377], [-23170, 0, 0, 23170]]);
    g.node_mut(node)["extensions"][EXT]["attributes"]["ROTATION"] = json!(a);
    let s = load(&g.to_json());
    let got = triangles(&s);
    assert_eq!(got.len(), 4);
    // Corner (1, 0, 0) is corner 1 of triangle 0; (0, 1, 0) corner 2 of triangle 1.
    // (0) The decoded (0, 0, 16384/32767, 28377/32767), made unit: (0, 0, s, c); a rotation
    // about z by the unit quaternion (0, 0, s, c) takes (1, 0, 0) to (c² − s², 2sc, 0) and
    // (0, 1, 0) to (−2sc, c² − s², 0) — within 4e-5 of Rz(60°), the rounding of the codes.
    let (s0, c0) = (16384.0 / 32767.0f64, 28377.0 / 32767.0f64);
    let len = (s0 * s0 + c0 * c0).sqrt();
    let (s0, c0) = (s0 / len, c0 / len);
    let (cos, sin) = ((c0 * c0 - s0 * s0) as f32, (2.0 * s0 * c0) as f32);
    close(got[0][1], Vec3::new(cos, sin, 0.0), 1e-6, "R·x");
    close(got[1][2], Vec3::new(-sin, cos, 0.0), 1e-6, "R·y");
    let (s60, c60) = (60f32.to_radians().sin(), 60f32.to_radians().cos());
    close(got[0][1], Vec3::new(c60, s60, 0.0), 4e-5, "Rz(60°)·x");
    // (1) Equal magnitudes ∓23170 make exactly (−√½, 0, 0, √½), Rx(−90°):
    // (x, y, z) → (x, z, −y), so (0, 1, 0) → (0, 0, −1).
    close(got[3][2], Vec3::new(0.0, 0.0, -1.0), 1e-6, "Rx(−90°)·y");
    close(got[2][1], Vec3::X, 1e-6, "Rx(−90°)·x");
}

#[test]
fn a_correctly_rounded_byte_quaternion_is_accepted_and_renormalised() {
    // Rz(90°) in normalized BYTE: round(0.7071 · 127) = 90, decoded 90/127 = 0.70866 per
    // component, length 1.0022 (beyond the 1e-3 a FLOAT quaternion is allowed; within the
    // 1/127 its rounding can cost). Renormalised, it is Rz(90°) to float precision.
    let mut g = GltfBuilder::default();
    let node = quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    let view = g.raw_view(&[0, 0, 90, 90], None);
    let a = g.raw_accessor(json!({"bufferView": view, "componentType": 5120, "normalized": true, "count": 1, "type": "VEC4"}));
    g.gpu_instancing(node, Some(&[[0.0; 3]]), None, None);
    g.node_mut(node)["extensions"][EXT]["attributes"]["ROTATION"] = json!(a);
    let got = triangles(&load(&g.to_json()));
    // Rz(90°)·(1, 0, 0) = (0, 1, 0); Rz(90°)·(1, 1, 0) = (−1, 1, 0).
    close(got[0][1], Vec3::Y, 1e-6, "Rz(90°)·x");
    close(got[0][2], Vec3::new(-1.0, 1.0, 0.0), 1e-6, "Rz(90°)·(x+y)");
}

#[test]
fn a_sparse_translation_accessor_moves_only_its_instances() {
    // No bufferView (zeros) and one substitution: instance 1 moves by (0, 0, 5).
    let mut g = GltfBuilder::default();
    let node = quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    let iv = g.raw_view(&[1u8], None);
    let vv = g.raw_view(
        &[0.0f32, 0.0, 5.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<u8>>(),
        None,
    );
    let a = g.raw_accessor(json!({"componentType": 5126, "count": 3, "type": "VEC3",
        "sparse": {"count": 1, "indices": {"bufferView": iv, "componentType": 5121}, "values": {"bufferView": vv}}}));
    g.gpu_instancing(node, Some(&[[0.0; 3]; 3]), None, None);
    g.node_mut(node)["extensions"][EXT]["attributes"]["TRANSLATION"] = json!(a);
    let got = triangles(&load(&g.to_json()));
    assert_eq!(got.len(), 6);
    let z: Vec<f32> = got.iter().map(|t| t[0].z).collect();
    assert_eq!(z, [0.0, 0.0, 5.0, 5.0, 0.0, 0.0]);
}

#[test]
fn morph_targets_apply_before_the_instance_transform() {
    // Corner 2 displaced by (0, 0, 1) at weight ½, then instance T = (5, 0, 0), S = (1, 1, 2):
    // (1, 1, ½) → (1, 1, 1) → (6, 1, 1). (Displacing after the instance would give (6, 1, ½).)
    let mut g = GltfBuilder::default();
    let node = quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    let d = g.float_accessor(&[0., 0., 0., 0., 0., 0., 0., 0., 1., 0., 0., 0.], "VEC3");
    g.gpu_instancing(
        node,
        Some(&[[5.0, 0.0, 0.0]]),
        None,
        Some(&[[1.0, 1.0, 2.0]]),
    );
    let mut doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    doc["meshes"][0]["primitives"][0]["targets"] = json!([{ "POSITION": d }]);
    doc["meshes"][0]["weights"] = json!([0.5]);
    let got = triangles(&load(&doc.to_string()));
    close(got[0][2], Vec3::new(6.0, 1.0, 1.0), 1e-6, "morphed corner");
    close(
        got[0][1],
        Vec3::new(6.0, 0.0, 0.0),
        1e-6,
        "unmorphed corner",
    );
}

#[test]
fn a_variant_applies_to_every_instance() {
    let (g, _) = three_instances();
    let mut doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    doc["materials"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "red"}));
    doc["extensionsUsed"]
        .as_array_mut()
        .unwrap()
        .push(json!("KHR_materials_variants"));
    doc["extensions"] = json!({"KHR_materials_variants": {"variants": [{"name": "red"}]}});
    doc["meshes"][0]["primitives"][0]["extensions"] =
        json!({"KHR_materials_variants": {"mappings": [{"material": 1, "variants": [0]}]}});
    let mut s = load(&doc.to_string());
    assert_eq!(s.triangle_materials, [0; 6]);
    s.select_variant("red").unwrap();
    assert_eq!(s.triangle_materials, [1; 6]);
}

// -- rendering --

/// Luminance of the emissive quads, cd/m².
const L_CD_M2: f32 = 10.0;

/// A unit quad in the y = 0 plane facing +Y, emissive (L_CD_M2), under a node scaled by ½ in x
/// and z (so each instance is ½ × ½), instanced at x, z = (−1.5, −1.5) and (1, −1) (node
/// space; world (−0.75, −0.75) and (0.5, −0.5) for the quads' corners), seen from above by an
/// orthographic camera over [−1, 1]² at 8 × 8 pixels of ¼.
fn two_emissive_instances() -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.0; 3], Some(([1.0; 3], L_CD_M2)), None);
    // Counter-clockwise seen from +Y: (0,0,0) → (0,0,1) → (1,0,1) → (1,0,0).
    g.mesh(
        &[
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
        ],
        &[[0, 1, 2], [0, 2, 3]],
        m,
    );
    let node = g.last_node();
    g.node_mut(node)["scale"] = json!([0.5, 1.0, 0.5]);
    g.gpu_instancing(
        node,
        Some(&[[-1.5, 0.0, -1.5], [1.0, 0.0, -1.0]]),
        Some(&[IDENTITY; 2]),
        Some(&[[1.0; 3]; 2]),
    );
    g.camera_orthographic([0.0, 1.0, 0.0], LOOK_DOWN, 1.0, 1.0);
    g
}

#[test]
fn two_instances_render_at_their_pixels_and_nowhere_else() {
    let s = two_emissive_instances().scene();
    let out = render_scene::<Rgb>(
        &s,
        &Options {
            res: 8,
            spp: 4,
            max_depth: 1,
            ..Options::default()
        },
    );
    let l = luminances(&out);
    // Pixel column i covers x ∈ [−1 + i/4, −¾ + i/4]; LOOK_DOWN turns the camera's up to −Z,
    // so row j covers z ∈ [−1 + j/4, −¾ + j/4]. Quad 0: x, z ∈ [−¾, −¼] → columns and rows
    // 1–2; quad 1: x ∈ [½, 1], z ∈ [−½, 0] → columns 6–7, rows 2–3.
    let lit = |i: usize, j: usize| {
        ((1..=2).contains(&i) && (1..=2).contains(&j))
            || ((6..=7).contains(&i) && (2..=3).contains(&j))
    };
    for j in 0..8 {
        for i in 0..8 {
            let got = l[j * 8 + i];
            if lit(i, j) {
                assert!(
                    (got / f64::from(L_CD_M2) - 1.0).abs() < 1e-4,
                    "pixel ({i}, {j}): {got}, expected {L_CD_M2} (image {l:?})"
                );
            } else {
                assert!(
                    got == 0.0,
                    "pixel ({i}, {j}): {got}, expected 0 (image {l:?})"
                );
            }
        }
    }
}

// -- malformed input: one line naming the JSON path, never a panic --

/// `doc` loads; edited by `edit` it must be refused with every fragment of `expected`.
#[track_caller]
fn refused(doc: &Value, edit: impl FnOnce(&mut Value), expected: &[&str]) {
    assert_edit_refused(doc, NAME, edit, expected);
}

/// Node 0's extension object in `d`.
fn ext(d: &mut Value) -> &mut Value {
    &mut d["nodes"][0]["extensions"][EXT]
}

#[test]
fn malformed_instancing_is_refused_with_its_location() {
    // Accessors: 0 POSITION, 1 indices, 2 NORMAL, 3 TANGENT, 4 TRANSLATION, 5 ROTATION, 6 SCALE.
    let (g, node) = three_instances();
    assert_eq!(node, 0);
    let doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    assert_eq!(
        doc["nodes"][0]["extensions"][EXT]["attributes"],
        json!({"TRANSLATION": 4, "ROTATION": 5, "SCALE": 6})
    );
    let at = format!("inst.gltf: /nodes/0/extensions/{EXT}");
    refused(
        &doc,
        |d| *ext(d) = json!(3),
        &[&format!("{at}: expected an object, found 3")],
    );
    refused(
        &doc,
        |d| *ext(d) = json!({}),
        &[&format!("{at}/attributes: is required")],
    );
    refused(
        &doc,
        |d| ext(d)["attributes"] = json!([4]),
        &[&format!("{at}/attributes: expected an object mapping at least one of TRANSLATION, ROTATION and SCALE to an accessor, found [4]")],
    );
    refused(
        &doc,
        |d| ext(d)["attributes"] = json!({}),
        &[&format!("{at}/attributes: expected an object")],
    );
    refused(
        &doc,
        |d| ext(d)["attributes"]["TRANSLATION"] = json!(99),
        &[&format!(
            "{at}/attributes/TRANSLATION: 99 is not an index into `accessors` (7 entries)"
        )],
    );
    refused(
        &doc,
        |d| ext(d)["attributes"]["_ID"] = json!(-1),
        &[&format!(
            "{at}/attributes/_ID: -1 is not an index into `accessors`"
        )],
    );
    // The extension's table: TRANSLATION and SCALE VEC3 FLOAT; ROTATION VEC4 FLOAT or
    // normalized BYTE or SHORT.
    refused(
        &doc,
        |d| d["accessors"][4]["type"] = json!("VEC4"),
        &[&format!("{at}/attributes/TRANSLATION: `/accessors/4` is VEC4 FLOAT; TRANSLATION must be VEC3 FLOAT")],
    );
    refused(
        &doc,
        |d| d["accessors"][6]["componentType"] = json!(5122),
        &[&format!(
            "{at}/attributes/SCALE: `/accessors/6` is VEC3 SHORT; SCALE must be VEC3 FLOAT"
        )],
    );
    refused(
        &doc,
        |d| ext(d)["attributes"]["ROTATION"] = json!(4),
        &[&format!("{at}/attributes/ROTATION: `/accessors/4` is VEC3 FLOAT; ROTATION must be VEC4 FLOAT or VEC4 normalized BYTE or VEC4 normalized SHORT")],
    );
    refused(
        &doc,
        |d| {
            d["accessors"][5]["componentType"] = json!(5123);
            d["accessors"][5]["normalized"] = json!(true);
        },
        &[&format!(
            "{at}/attributes/ROTATION: `/accessors/5` is VEC4 normalized UNSIGNED_SHORT"
        )],
    );
    refused(
        &doc,
        |d| d["accessors"][5]["componentType"] = json!(5122),
        &[&format!(
            "{at}/attributes/ROTATION: `/accessors/5` is VEC4 SHORT;"
        )],
    );
    // "All attribute accessors in a given node must have the same count."
    refused(
        &doc,
        |d| d["accessors"][6]["count"] = json!(2),
        &[
            &format!("{at}/attributes/SCALE: `/accessors/6` has 2 elements but"),
            "has 3; all instance attributes of a node must have the same count",
        ],
    );
    refused(
        &doc,
        |d| ext(d)["attributes"]["_ID"] = json!(0),
        &[&format!(
            "{at}/attributes/_ID: `/accessors/0` has 4 elements but"
        )],
    );
    // Undefined by the extension, refused rather than guessed.
    refused(
        &doc,
        |d| {
            d["skins"] = json!([{"joints": [0]}]);
            d["nodes"][0]["skin"] = json!(0);
        },
        &[&format!(
            "{at}: the node is skinned (/nodes/0/skin); {EXT} does not define"
        )],
    );
}

#[test]
fn non_finite_values_and_non_unit_quaternions_are_refused() {
    let at = format!("inst.gltf: /nodes/0/extensions/{EXT}/attributes");
    let doc = |t: [f32; 3], q: [f32; 4], s: [f32; 3]| {
        let mut g = GltfBuilder::default();
        let node = quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
        g.gpu_instancing(
            node,
            Some(&[[0.0; 3], t]),
            Some(&[IDENTITY, q]),
            Some(&[[1.0; 3], s]),
        );
        g.to_json()
    };
    let e = load_error(&doc([0.0, f32::INFINITY, 0.0], IDENTITY, [1.0; 3]), NAME);
    assert!(
        e.contains(&format!(
            "{at}/TRANSLATION: instance 1 of `/accessors/4` is not finite ([0.0, inf, 0.0])"
        )),
        "{e}"
    );
    let e = load_error(&doc([0.0; 3], IDENTITY, [1.0, f32::NAN, 1.0]), NAME);
    assert!(
        e.contains(&format!(
            "{at}/SCALE: instance 1 of `/accessors/6` is not finite"
        )),
        "{e}"
    );
    let e = load_error(
        &doc([0.0; 3], [0.0, 0.0, f32::NEG_INFINITY, 1.0], [1.0; 3]),
        NAME,
    );
    assert!(
        e.contains(&format!(
            "{at}/ROTATION: instance 1 of `/accessors/5` is not finite"
        )),
        "{e}"
    );
    // |‖q‖ − 1| ≤ 1e-3, as for a node's rotation: 1.0005 loads, 1.002 does not.
    load(&doc([0.0; 3], [0.0, 0.0, 0.0, 1.0005], [1.0; 3]));
    let e = load_error(&doc([0.0; 3], [0.0, 0.0, 0.0, 1.002], [1.0; 3]), NAME);
    assert!(
        e.contains(&format!("{at}/ROTATION: instance 1 of `/accessors/5` is [0.0, 0.0, 0.0, 1.002], of length 1.002000; a unit quaternion (x, y, z, w) is expected (|length − 1| ≤ 0.001000)")),
        "{e}"
    );
    let e = load_error(&doc([0.0; 3], [0.0; 4], [1.0; 3]), NAME);
    assert!(e.contains("of length 0.000000; a unit quaternion"), "{e}");
    // A short quaternion of length 0.9: more than its 16-bit rounding can explain.
    let mut g = GltfBuilder::default();
    let node = quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    let a = short_quaternions(&mut g, &[[0, 0, 0, 29490]]);
    g.gpu_instancing(node, Some(&[[0.0; 3]]), None, None);
    g.node_mut(node)["extensions"][EXT]["attributes"]["ROTATION"] = json!(a);
    let e = load_error(&g.to_json(), NAME);
    assert!(
        e.contains(&format!(
            "{at}/ROTATION: instance 0 of `/accessors/4` is [0.0, 0.0, 0.0, 0.8999"
        )),
        "{e}"
    );
}

#[test]
fn the_extension_on_a_node_without_a_mesh_is_ignored_with_a_warning() {
    let mut g = GltfBuilder::default();
    quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    let empty = g.raw_node(json!({"translation": [1.0, 0.0, 0.0]}));
    g.gpu_instancing(empty, Some(&[[0.0; 3], [1.0; 3]]), None, None);
    let s = load(&g.to_json());
    assert_eq!(s.triangles.len(), 2, "the quad, once");
    assert!(
        s.warnings.iter().any(|w| w.contains(&format!(
            "inst.gltf: /nodes/1/extensions/{EXT}: the node has no mesh; the extension defines no behaviour without one, so it is ignored"
        ))),
        "{:?}",
        s.warnings
    );
}

#[test]
fn a_billion_instances_hit_the_memory_check_before_anything_is_read() {
    // TRANSLATION without a bufferView (zeros, one sparse substitution) of 10⁹ elements: 2·10⁹ triangles at the loader's
    // 256 B each, ≈ 477 GiB. Were the instances read before the check, the accessor reader would
    // refuse the zero-filled count (2²⁴ at most) with a different message instead.
    let mut g = GltfBuilder::default();
    let node = quad(&mut g, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    let iv = g.raw_view(&[0u8], None);
    let vv = g.raw_view(&[0u8; 12], None);
    let a = g.raw_accessor(json!({"componentType": 5126, "count": 1_000_000_000u64, "type": "VEC3",
        "sparse": {"count": 1, "indices": {"bufferView": iv, "componentType": 5121}, "values": {"bufferView": vv}}}));
    g.gpu_instancing(node, Some(&[[0.0; 3]]), None, None);
    g.node_mut(node)["extensions"][EXT]["attributes"]["TRANSLATION"] = json!(a);
    let e = load_error(&g.to_json(), NAME);
    assert!(
        e.contains("inst.gltf: /nodes: the scene instances 2000000000 triangles, about 476.8 GiB to render; only"),
        "{e}"
    );
}

#[test]
fn files_requiring_the_extension_load() {
    assert!(unweave::scene::SUPPORTED_EXTENSIONS.contains(&EXT));
    let (g, _) = three_instances();
    let doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    assert_eq!(doc["extensionsRequired"], json!([EXT]));
    let s = load(&doc.to_string());
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

// -- the committed scene and fuzz seed --

const SEED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/scenes/gpu-instancing.gltf"
);

/// `tests/scenes/gpu-instancing.gltf` is what [`two_emissive_instances`] writes
/// (`UNWEAVE_WRITE_SEEDS=1` rewrites it); it passes the Khronos glTF-Validator
/// (`node tools/gltf-validate/validate.js tests/scenes/gpu-instancing.gltf`) and seeds
/// `tests/fuzz_gltf.rs`.
#[test]
fn scene_file_is_current() {
    let doc: Value = serde_json::from_str(&two_emissive_instances().to_json()).unwrap();
    let s = assert_scene_file_current(
        doc,
        SEED,
        "tests/scene_gpu_instancing.rs scene_file_is_current",
    );
    assert_eq!(s.triangles.len(), 4);
}

/// The seed's JSON mutated 1–3 times per case always loads or fails with one line naming the
/// file, never panics (the harness of `tests/fuzz_gltf.rs`, all cases spent on instancing).
#[test]
fn mutated_instancing_seed_never_panics() {
    let (accepted, refused) =
        fuzz_common::mutated_gltf_seed("gpu-instancing", SEED, NAME, fuzz_common::case_count(2000));
    assert!(
        accepted > 100 && refused > 100,
        "{accepted} accepted, {refused} refused"
    );
}
