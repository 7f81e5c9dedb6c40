//! Normal maps (glTF 2.0 §3.9.3): a flat Lambertian plane whose one-texel normal map tilts the
//! shading normal by α toward the tangent, lit by a directional light of illuminance E from
//! the side the tangent points to, reads L = ρ E (n_s · l) / π with n_s the decoded texel
//! in the tangent frame — for a TANGENT attribute, and for the tangent derived from the UVs, in
//! the UV set the normal texture names (the spec derives tangents from "the texture coordinates
//! associated with the normal texture"); a clear-coat normal map alone derives it from its own
//! UV set.

mod common;

use common::*;
use serde_json::json;
use unweave::spectrum::carrier::Rgb;

const RHO: f64 = 0.8;
const E_LUX: f64 = 10.0;
/// The light's angle from the normal, toward +Z.
const BETA_DEG: f64 = 45.0;
/// The texel: the tangent-space normal (sin 30°, 0, cos 30°), 8-bit encoded.
const TEXEL: [u8; 3] = [191, 128, 238];

/// The shading normal's z (along +Z, the tangent) and y (along the plane's normal) components.
fn decoded_texel() -> (f64, f64) {
    let c = TEXEL.map(|v| f64::from(v) / 255.0 * 2.0 - 1.0);
    let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    (c[0] / len, c[2] / len)
}

/// How the plane gets its tangent.
enum Tangent {
    /// A TANGENT attribute along +Z; the normal texture reads TEXCOORD_0, whose u runs along +X.
    Attribute,
    /// None; the normal texture reads TEXCOORD_`set`, whose u runs along +Z (the other set's u
    /// runs along +X); `FromUvSet(2)` reads TEXCOORD_1 with its u along +X instead.
    FromUvSet(u32),
}

/// Where the plane's normal map is.
#[derive(Clone, Copy)]
enum Map {
    /// The base `normalTexture` of a Lambertian.
    Base,
    /// Only `KHR_materials_clearcoat`'s `clearcoatNormalTexture`, over a grey dielectric base.
    ClearCoat,
}

/// The plane y = 0 (half-size 1) with the normal map, seen from above by an orthographic camera,
/// lit from +Z at `BETA_DEG` from the normal.
fn plane(tangent: Tangent) -> GltfBuilder {
    plane_with(tangent, Map::Base)
}

fn plane_with(tangent: Tangent, map: Map) -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let t = g.png_texture(1, 1, &TEXEL);
    let tex_coord = match tangent {
        Tangent::Attribute => 0,
        Tangent::FromUvSet(set) => set.min(1),
    };
    let m = match map {
        Map::Base => {
            let m = g.lambertian([RHO as f32; 3], None, None);
            g.materials[m]["normalTexture"] = json!({"index": t, "texCoord": tex_coord});
            m
        }
        Map::ClearCoat => {
            g.use_ext("KHR_materials_clearcoat");
            g.materials.push(json!({
                "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0],
                    "metallicFactor": 0.0, "roughnessFactor": 1.0},
                "extensions": {"KHR_materials_clearcoat": {
                    "clearcoatFactor": 1.0, "clearcoatRoughnessFactor": 0.5,
                    "clearcoatNormalTexture": {"index": t, "texCoord": tex_coord}}}
            }));
            g.materials.len() - 1
        }
    };
    let corners = [
        [-1.0f32, -1.0],
        [1.0, -1.0],
        [1.0, 1.0],
        [-1.0, -1.0],
        [1.0, 1.0],
        [-1.0, 1.0],
    ];
    // Counter-clockwise seen from +Y: (x, z) = (−1, −1) → (−1, 1) → (1, 1) …
    let order = [0usize, 5, 4, 3, 2, 1];
    let pts: Vec<[f32; 2]> = order.iter().map(|&i| corners[i]).collect();
    let positions: Vec<f32> = pts.iter().flat_map(|p| [p[0], 0.0, p[1]]).collect();
    let normals: Vec<f32> = pts.iter().flat_map(|_| [0.0, 1.0, 0.0]).collect();
    let u_along = |axis: usize| -> Vec<f32> {
        pts.iter()
            .flat_map(|p| [(p[axis] + 1.0) / 2.0, (p[1 - axis] + 1.0) / 2.0])
            .collect()
    };
    let (uv0, uv1) = match tangent {
        Tangent::Attribute | Tangent::FromUvSet(1) => (u_along(0), u_along(1)),
        Tangent::FromUvSet(2) => (u_along(1), u_along(0)),
        Tangent::FromUvSet(_) => (u_along(1), u_along(0)),
    };
    let bytes: Vec<u8> = positions.iter().flat_map(|v| v.to_le_bytes()).collect();
    let view = g.raw_view(&bytes, None);
    let position = g.raw_accessor(
        json!({"bufferView": view, "componentType": 5126, "count": 6,
        "type": "VEC3", "min": [-1.0, 0.0, -1.0], "max": [1.0, 0.0, 1.0]}),
    );
    let mut attributes = json!({
        "POSITION": position,
        "NORMAL": g.float_accessor(&normals, "VEC3"),
        "TEXCOORD_0": g.float_accessor(&uv0, "VEC2"),
        "TEXCOORD_1": g.float_accessor(&uv1, "VEC2"),
    });
    if let Tangent::Attribute = tangent {
        let tangents: Vec<f32> = pts.iter().flat_map(|_| [0.0, 0.0, 1.0, 1.0]).collect();
        attributes["TANGENT"] = json!(g.float_accessor(&tangents, "VEC4"));
    }
    g.raw_mesh(json!({"attributes": attributes, "material": m}), json!({}));
    g.camera_orthographic([0.0, 1.0, 0.0], LOOK_DOWN, 0.5, 0.5);
    // Light travelling toward −Y and −Z: it comes from +Z.
    let b = BETA_DEG.to_radians();
    g.light(
        json!({"type": "directional", "intensity": E_LUX}),
        [0.0, 3.0, 0.0],
        look_along([0.0, -(b.cos() as f32), -(b.sin() as f32)]),
    );
    g
}

fn rendered(tangent: Tangent) -> f64 {
    let out = render_scene::<Rgb>(
        &plane(tangent).scene(),
        &Options {
            res: 8,
            spp: 16,
            max_depth: 2,
            ..Options::default()
        },
    );
    mean_luminance(&out)
}

fn expected() -> f64 {
    let (along_tangent, along_normal) = decoded_texel();
    let b = BETA_DEG.to_radians();
    let cos = along_tangent * b.sin() + along_normal * b.cos();
    RHO * E_LUX * cos / std::f64::consts::PI
}

#[test]
fn normal_map_with_a_tangent_attribute() {
    let (got, want) = (rendered(Tangent::Attribute), expected());
    assert!((got / want - 1.0).abs() < 1e-3, "{got} vs {want}");
}

#[test]
fn normal_map_tangent_from_the_normal_textures_uv_set() {
    for set in [0, 1] {
        let (got, want) = (rendered(Tangent::FromUvSet(set)), expected());
        assert!(
            (got / want - 1.0).abs() < 1e-3,
            "TEXCOORD_{set}: {got} vs {want}"
        );
    }
}

/// A clear-coat normal map with no base normal map derives its tangent from the clear coat's own
/// UV set: with `clearcoatNormalTexture` on TEXCOORD_1 (u along +Z) and no TANGENT the plane
/// reads as with a TANGENT attribute along +Z, and not as with TEXCOORD_1's u along +X (the
/// tangent TEXCOORD_0 gives), which tilts the coat normal sideways, away from the light.
#[test]
fn clear_coat_normal_map_tangent_from_its_own_uv_set() {
    let coat = |tangent: Tangent| {
        let out = render_scene::<Rgb>(
            &plane_with(tangent, Map::ClearCoat).scene(),
            &Options {
                res: 8,
                spp: 64,
                max_depth: 2,
                ..Options::default()
            },
        );
        mean_luminance(&out)
    };
    let reference = coat(Tangent::Attribute);
    let derived = coat(Tangent::FromUvSet(1));
    let sideways = coat(Tangent::FromUvSet(2));
    assert!(
        (derived / reference - 1.0).abs() < 1e-3,
        "derived {derived} vs TANGENT attribute {reference}"
    );
    assert!(
        (sideways / reference - 1.0).abs() > 0.05,
        "the coat normal's direction must matter: sideways {sideways} vs {reference}"
    );
}
