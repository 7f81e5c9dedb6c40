//! Vertex colours (glTF 2.0 §3.7.2.1, §3.9.2): `COLOR_0` (VEC3 or VEC4; FLOAT, or normalized
//! UNSIGNED_BYTE / UNSIGNED_SHORT) is a linear RGB(A) multiplier of the base colour and its
//! alpha; morph targets may displace it and TEXCOORD_n (§3.7.2.2).
//!
//! The render cases are a Lambertian plane y = 0 (half-size 1) under a directional light of
//! illuminance E straight down, seen from above by an orthographic camera that frames it exactly:
//! a pixel reads L = ρ c E / π per channel (cos θ = 1), with c the vertex colour at that point.

mod common;

use common::*;
use serde_json::json;
use std::f64::consts::PI;
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

const E_LUX: f32 = 10.0;

/// The plane's corners (x, z): v0 (−1, −1), v1 (1, −1), v2 (1, 1), v3 (−1, 1), split along the
/// diagonal v0–v2 into {v0, v1, v2} (where x > z) and {v0, v2, v3}; wound counter-clockwise seen
/// from +Y.
const CORNERS: [[f32; 3]; 4] = [
    [-1.0, 0.0, -1.0],
    [1.0, 0.0, -1.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, 1.0],
];
const TRIANGLES: [[u32; 3]; 2] = [[0, 2, 1], [0, 3, 2]];

/// The plane with material `material` (with NORMAL when `normals`), the light and the camera.
/// The plane's mesh is the last one added, for `set_attribute` and `morph_target`.
fn plane(g: &mut GltfBuilder, material: usize, normals: bool, uvs: Option<&[[f32; 2]]>) {
    let up = [[0.0, 1.0, 0.0]; 4];
    g.mesh_with_attributes(
        &CORNERS,
        &TRIANGLES,
        material,
        normals.then_some(&up[..]),
        uvs,
        None,
    );
    // The camera and light nodes come after the mesh; the mesh stays the last one.
    g.camera_orthographic([0.0, 1.0, 0.0], LOOK_DOWN, 1.0, 1.0);
    g.light(
        json!({"type": "directional", "intensity": E_LUX}),
        [0.0, 3.0, 0.0],
        look_along([0.0, -1.0, 0.0]),
    );
}

/// A grey Lambertian (UNWEAVE_spectral model) of albedo `rho` and base alpha `alpha`.
fn lambertian(g: &mut GltfBuilder, rho: f32, alpha: f32) -> usize {
    let m = g.lambertian([rho; 3], None, None);
    g.materials[m]["pbrMetallicRoughness"]["baseColorFactor"] = json!([rho, rho, rho, alpha]);
    m
}

/// Little-endian bytes of f32 values.
fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// COLOR_0 of FLOAT components, VEC3 or VEC4 by the length of each colour.
fn float_colors<const N: usize>(g: &mut GltfBuilder, colors: &[[f32; N]]) -> usize {
    let kind = if N == 3 { "VEC3" } else { "VEC4" };
    let a = g.float_accessor(colors.as_flattened(), kind);
    g.set_attribute("COLOR_0", a);
    a
}

fn options(res: usize, spp: u64) -> Options {
    Options {
        res,
        spp,
        max_depth: 2,
        ..Options::default()
    }
}

/// Pixel (column `i`, row `j`) of an image `res` wide: its centre on the plane. The camera looks
/// down −Y with its up along −Z (`LOOK_DOWN`), so columns run along +X and rows along +Z.
fn pixel_centre(i: usize, j: usize, res: usize) -> (f64, f64) {
    let step = 2.0 / res as f64;
    (
        -1.0 + (i as f64 + 0.5) * step,
        -1.0 + (j as f64 + 0.5) * step,
    )
}

#[track_caller]
fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1e-3),
        "{what}: {got} vs {want} (relative tolerance {tol})"
    );
}

const COLOR: [f32; 3] = [0.5, 0.25, 1.0];
const RHO: f32 = 0.8;

fn constant_color_scene() -> unweave::scene::Scene {
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, RHO, 1.0);
    // No NORMAL: flat-shaded, each triangle with its own vertices.
    plane(&mut g, m, false, None);
    float_colors(&mut g, &[COLOR; 4]);
    g.scene()
}

#[test]
fn constant_color_multiplies_the_base_color_in_rgb() {
    let out = render_scene::<Rgb>(&constant_color_scene(), &options(4, 4));
    for (p, rgb) in out.rgb.iter().enumerate() {
        for k in 0..3 {
            let want = f64::from(RHO * COLOR[k] * E_LUX) / PI;
            close(
                f64::from(rgb[k]),
                want,
                1e-4,
                &format!("pixel {p} channel {k}"),
            );
        }
    }
}

#[test]
fn constant_color_in_spectral_mode_keeps_the_luminance() {
    // Y of the linear Rec.709 colour ρ·c (ITU-R BT.709 luminance weights) under a white light.
    let y = 0.2126 * COLOR[0] as f64 + 0.7152 * COLOR[1] as f64 + 0.0722 * COLOR[2] as f64;
    let want = f64::from(RHO * E_LUX) * y / PI;
    let out = render_scene::<Spectral>(&constant_color_scene(), &options(16, 64));
    close(mean_luminance(&out), want, 0.01, "spectral luminance");
    // And the colour is not ignored: without COLOR_0 the plane reads ρE/π.
    assert!(mean_luminance(&out) < 0.6 * f64::from(RHO * E_LUX) / PI);
}

/// The four corner colours of the gradient quad.
const CORNER_COLORS: [[f32; 3]; 4] = [
    [1.0, 0.0, 0.2],
    [0.0, 1.0, 0.4],
    [0.2, 0.6, 1.0],
    [0.8, 0.8, 0.0],
];

/// The colour at (x, z) by hand: in {v0, v1, v2} (x > z) the barycentrics of v0, v1, v2 are
/// ((1 − x)/2, (x − z)/2, (z + 1)/2); in {v0, v2, v3} those of v0, v2, v3 are
/// ((1 − z)/2, (x + 1)/2, (z − x)/2).
fn interpolated(x: f64, z: f64) -> [f64; 3] {
    let c = |v: usize, k: usize| f64::from(CORNER_COLORS[v][k]);
    std::array::from_fn(|k| {
        if x > z {
            (1.0 - x) / 2.0 * c(0, k) + (x - z) / 2.0 * c(1, k) + (z + 1.0) / 2.0 * c(2, k)
        } else {
            (1.0 - z) / 2.0 * c(0, k) + (x + 1.0) / 2.0 * c(2, k) + (z - x) / 2.0 * c(3, k)
        }
    })
}

#[test]
fn corner_colors_interpolate_barycentrically() {
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, None);
    float_colors(&mut g, &CORNER_COLORS);
    let res = 4;
    let out = render_scene::<Rgb>(&g.scene(), &options(res, 256));
    let mut checked = 0;
    for j in 0..res {
        for i in 0..res {
            // Pixels on the diagonal straddle both triangles; the others lie in one, where the
            // colour is linear, so its mean over the pixel is its value at the centre.
            if i == j {
                continue;
            }
            let (x, z) = pixel_centre(i, j, res);
            let want = interpolated(x, z);
            let got = out.rgb[j * res + i];
            for k in 0..3 {
                close(
                    f64::from(got[k]),
                    want[k] * f64::from(E_LUX) / PI,
                    3e-4,
                    &format!("pixel ({i}, {j}) at ({x}, {z}) channel {k}"),
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 12);
}

#[test]
fn normalized_integer_colors_decode_by_the_spec_table() {
    // glTF 2.0 §3.11: normalized UNSIGNED_BYTE c/255, UNSIGNED_SHORT c/65535.
    let bytes: [[u8; 4]; 4] = [
        [51, 128, 255, 0],
        [0, 1, 2, 3],
        [255, 255, 255, 255],
        [7, 8, 9, 200],
    ];
    let shorts: [[u16; 3]; 4] = [
        [13107, 1, 65535],
        [0, 32768, 40000],
        [65535, 65535, 65535],
        [3, 2, 1],
    ];
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, None);
    let a = g.typed_accessor(bytes.as_flattened(), None, 4, "VEC4", 5121, true);
    g.set_attribute("COLOR_0", a);
    let s = g.scene();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    for (v, b) in bytes.iter().enumerate() {
        let want = glam::Vec4::from_array(b.map(|c| f32::from(c) / 255.0));
        assert_eq!(s.colors[v], want, "UNSIGNED_BYTE vertex {v}");
    }

    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, None);
    // VEC3 of 16-bit components: 6 bytes, padded to an 8-byte stride (§3.6.2.4 alignment).
    let padded: Vec<u8> = shorts
        .iter()
        .flat_map(|c| c.iter().flat_map(|x| x.to_le_bytes()).chain([0, 0]))
        .collect();
    let a = g.typed_accessor(&padded, Some(8), 4, "VEC3", 5123, true);
    g.set_attribute("COLOR_0", a);
    let s = g.scene();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    for (v, c) in shorts.iter().enumerate() {
        let rgb = c.map(|x| f32::from(x) / 65535.0);
        // VEC3: alpha 1 (§3.7.2.1).
        let want = glam::Vec4::new(rgb[0], rgb[1], rgb[2], 1.0);
        assert_eq!(s.colors[v], want, "UNSIGNED_SHORT vertex {v}");
    }
}

#[test]
fn scenes_without_color_0_store_none_and_mixed_scenes_fill_with_one() {
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, None);
    assert!(g.scene().colors.is_empty());
    // A second, colourless primitive after a coloured one, and one before: both read 1.
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    g.square([0.0, -1.0, 0.0], 0.5, 1, false, m);
    plane(&mut g, m, true, None);
    float_colors(&mut g, &[COLOR; 4]);
    g.square([0.0, -2.0, 0.0], 0.5, 1, false, m);
    let s = g.scene();
    assert_eq!(s.colors.len(), s.positions.len());
    let c = glam::Vec4::new(COLOR[0], COLOR[1], COLOR[2], 1.0);
    let colored = s.colors.iter().filter(|&&v| v == c).count();
    let white = s.colors.iter().filter(|&&v| v == glam::Vec4::ONE).count();
    assert_eq!((colored, white), (4, s.positions.len() - 4));
}

/// Alpha 0 at x = −1 and 1 at x = 1 (v0, v3 and v1, v2), so (x + 1)/2 in both triangles.
fn alpha_ramp() -> [[f32; 4]; 4] {
    [
        [1.0, 1.0, 1.0, 0.0],
        [1.0, 1.0, 1.0, 1.0],
        [1.0, 1.0, 1.0, 1.0],
        [1.0, 1.0, 1.0, 0.0],
    ]
}

#[test]
fn vertex_alpha_cuts_out_under_alpha_mask() {
    // Base alpha 0.8, cutoff 0.5: 0.8 (x + 1)/2 < 0.5 where x < 0.25, a pixel boundary at 8 px.
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 0.8);
    g.materials[m]["alphaMode"] = json!("MASK");
    g.materials[m]["alphaCutoff"] = json!(0.5);
    plane(&mut g, m, true, None);
    float_colors(&mut g, &alpha_ramp());
    let res = 8;
    let out = render_scene::<Rgb>(&g.scene(), &options(res, 16));
    let lit = f64::from(E_LUX) / PI;
    for j in 0..res {
        for i in 0..res {
            let (x, _) = pixel_centre(i, j, res);
            let want = if 0.8 * (x + 1.0) / 2.0 < 0.5 {
                0.0
            } else {
                lit
            };
            let got = f64::from(out.rgb[j * res + i].y);
            assert!(
                (got - want).abs() <= 1e-4 * lit,
                "pixel ({i}, {j}) at x = {x}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn morph_target_displaces_color_0_and_clamps() {
    // §3.7.2.2: base + Σ wᵢ·targetᵢ, a VEC3 delta with alpha 0, then clamped to [0, 1].
    let base = [0.2f32, 0.4, 0.6, 0.5];
    let delta = [0.5f32, 0.5, 0.5];
    let load = |w: f32| {
        let mut g = GltfBuilder::default();
        let m = lambertian(&mut g, 1.0, 1.0);
        plane(&mut g, m, true, None);
        float_colors(&mut g, &[base; 4]);
        let d = g.float_accessor([delta; 4].as_flattened(), "VEC3");
        g.morph_target(json!({"COLOR_0": d}));
        g.mesh_weights(&[w]);
        g.scene()
    };
    let s = load(0.5);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert_eq!(s.colors[0], glam::Vec4::new(0.45, 0.65, 0.85, 0.5));
    // Weight 1: 1.1 clamps to 1.
    assert_eq!(load(1.0).colors[0], glam::Vec4::new(0.7, 0.9, 1.0, 0.5));
    // And it shows: the green channel of the half-weight render is 0.65 E/π.
    let out = render_scene::<Rgb>(&s, &options(2, 4));
    close(
        f64::from(out.rgb[0].y),
        0.65 * f64::from(E_LUX) / PI,
        1e-4,
        "morphed green",
    );
}

/// A 2 × 1 texture, red on the left (u < 0.5), blue on the right.
const TEXELS: [u8; 6] = [255, 0, 0, 0, 0, 255];

fn uv_morphed_plane(weight: f32) -> unweave::scene::Scene {
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    let t = g.png_texture(2, 1, &TEXELS);
    g.materials[m]["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": t});
    plane(&mut g, m, true, Some(&[[0.25, 0.5]; 4]));
    // Δu = 64/127 as normalized BYTE (max(c/127, −1), §3.11), Δv = 0; a 4-byte stride.
    let bytes: Vec<u8> = (0..4).flat_map(|_| [64u8, 0, 0, 0]).collect();
    let d = g.typed_accessor(&bytes, Some(4), 4, "VEC2", 5120, true);
    g.morph_target(json!({"TEXCOORD_0": d}));
    g.mesh_weights(&[weight]);
    g.scene()
}

#[test]
fn morph_target_displaces_texcoord_0_and_the_lookup_moves() {
    // u = 0.25 + 0.8 · 64/127 = 0.653: the blue texel; weight 0 keeps u = 0.25, the red one.
    let s = uv_morphed_plane(0.8);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let u = 0.25 + 0.8 * (64.0f32 / 127.0);
    assert!((s.uvs[0].x - u).abs() < 1e-6, "{} vs {u}", s.uvs[0].x);
    let lit = f64::from(E_LUX) / PI;
    for (w, want) in [(0.8, [0.0, 0.0, lit]), (0.0, [lit, 0.0, 0.0])] {
        let out = render_scene::<Rgb>(&uv_morphed_plane(w), &options(2, 4));
        for (k, want) in want.into_iter().enumerate() {
            let got = f64::from(out.rgb[0][k]);
            assert!(
                (got - want).abs() <= 1e-4 * lit,
                "weight {w} channel {k}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn unread_sets_stay_warned_and_read_ones_do_not() {
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, Some(&[[0.25, 0.5]; 4]));
    let c1 = g.float_accessor([[0.5f32; 3]; 4].as_flattened(), "VEC3");
    g.set_attribute("COLOR_1", c1);
    let d = g.float_accessor([[0.1f32; 3]; 4].as_flattened(), "VEC3");
    g.morph_target(json!({"COLOR_1": d}));
    g.mesh_weights(&[1.0]);
    let s = g.scene();
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(
        s.warnings[0]
            .contains("/meshes/0/primitives/0/targets/0/COLOR_1: morphed COLOR_1 not applied"),
        "{}",
        s.warnings[0]
    );
    // COLOR_1 is not a multiplier of anything.
    assert!(s.colors.is_empty());
}

#[test]
fn float_colors_outside_the_unit_interval_are_clamped_with_a_warning() {
    // §3.7.2.1: "All components of each COLOR_0 accessor element MUST be clamped to [0.0, 1.0]".
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, None);
    float_colors(&mut g, &[[1.5, 0.5, -0.25], [0.5; 3], [0.5; 3], [0.5; 3]]);
    let s = g.scene();
    assert_eq!(s.colors[0], glam::Vec4::new(1.0, 0.5, 0.0, 1.0));
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(
        s.warnings[0].contains("COLOR_0 0 is 1.5, outside [0, 1]; clamped")
            && s.warnings[0].contains("2 components clamped"),
        "{}",
        s.warnings[0]
    );
}

/// The document of the lit plane with COLOR_0 given by `color`, to be broken by a test.
fn doc_with(color: impl FnOnce(&mut GltfBuilder) -> usize) -> (String, usize) {
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, None);
    let a = color(&mut g);
    g.set_attribute("COLOR_0", a);
    (g.to_json(), a)
}

#[test]
fn malformed_color_0_is_refused_with_its_json_pointer() {
    let at = "/meshes/0/primitives/0/attributes/COLOR_0";
    // VEC2.
    let (doc, a) = doc_with(|g| g.float_accessor(&[0.5; 8], "VEC2"));
    let e = load_error(&doc, "vec2.gltf");
    assert!(
        e.contains(&format!("{at}: `/accessors/{a}` is VEC2 of FLOAT")),
        "{e}"
    );
    // Signed BYTE (normalized): not among FLOAT, normalized UNSIGNED_BYTE / UNSIGNED_SHORT.
    let (doc, a) = doc_with(|g| g.typed_accessor(&[100; 16], None, 4, "VEC4", 5120, true));
    let e = load_error(&doc, "byte.gltf");
    assert!(
        e.contains(&format!(
            "{at}: `/accessors/{a}` is VEC4 of normalized BYTE"
        )) && e.contains("VEC4 normalized UNSIGNED_SHORT"),
        "{e}"
    );
    // Not normalized UNSIGNED_BYTE is not allowed either.
    let (doc, _) = doc_with(|g| g.typed_accessor(&[100; 16], None, 4, "VEC4", 5121, false));
    let e = load_error(&doc, "unnormalized.gltf");
    assert!(e.contains(at), "{e}");
    // Three elements for four vertices.
    let (doc, _) = doc_with(|g| g.float_accessor(&[0.5; 9], "VEC3"));
    let e = load_error(&doc, "count.gltf");
    assert!(
        e.contains(&format!("{at}: has 3 elements but POSITION has 4")),
        "{e}"
    );
    // Non-finite.
    let (doc, a) = doc_with(|g| {
        let mut v = [0.5f32; 12];
        v[7] = f32::NAN;
        let bytes = f32_bytes(&v);
        g.typed_accessor(&bytes, None, 4, "VEC3", 5126, false)
    });
    let e = load_error(&doc, "nan.gltf");
    assert!(
        e.contains(&format!("/accessors/{a}: COLOR_0 2 is not finite")),
        "{e}"
    );
}

#[test]
fn malformed_morph_targets_of_colors_and_uvs_are_refused() {
    // A COLOR_0 delta of non-normalized BYTE is outside §3.7.2.2's table.
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, Some(&[[0.25, 0.5]; 4]));
    float_colors(&mut g, &[COLOR; 4]);
    let d = g.typed_accessor(&[1; 16], None, 4, "VEC4", 5120, false);
    g.morph_target(json!({"COLOR_0": d}));
    g.mesh_weights(&[1.0]);
    let e = load_error(&g.to_json(), "target.gltf");
    assert!(
        e.contains(&format!(
            "/meshes/0/primitives/0/targets/0/COLOR_0: `/accessors/{d}` is VEC4 BYTE"
        )),
        "{e}"
    );
    // A TEXCOORD_0 delta with 3 elements for 4 vertices.
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, Some(&[[0.25, 0.5]; 4]));
    let d = g.float_accessor(&[0.1; 6], "VEC2");
    g.morph_target(json!({"TEXCOORD_0": d}));
    let e = load_error(&g.to_json(), "uvcount.gltf");
    assert!(
        e.contains("/meshes/0/primitives/0/targets/0/TEXCOORD_0") && e.contains("has 3 elements"),
        "{e}"
    );
    // A COLOR_0 target on a primitive without COLOR_0.
    let mut g = GltfBuilder::default();
    let m = lambertian(&mut g, 1.0, 1.0);
    plane(&mut g, m, true, None);
    let d = g.float_accessor(&[0.1; 12], "VEC3");
    g.morph_target(json!({"COLOR_0": d}));
    let e = load_error(&g.to_json(), "nobase.gltf");
    assert!(e.contains("has no COLOR_0 attribute to displace"), "{e}");
}

/// Both carriers see the colour through the albedo AOV the same way: ρ·c.
fn albedo_aov<C: Carrier>() {
    let out = render_scene::<C>(&constant_color_scene(), &options(2, 4));
    for (k, c) in COLOR.into_iter().enumerate() {
        close(
            f64::from(out.albedo[0][k]),
            f64::from(RHO * c),
            1e-4,
            &format!("albedo channel {k}"),
        );
    }
}

#[test]
fn albedo_aov_includes_the_vertex_color() {
    albedo_aov::<Rgb>();
    albedo_aov::<Spectral>();
}

#[test]
fn mitsuba_export_marks_vertex_colored_materials_not_comparable() {
    use unweave::io::mitsuba::{build, ExportOptions, SpectraMode};
    let opts = ExportOptions {
        spp: 4,
        width: 8,
        height: 8,
        max_depth: 2,
        rr_depth: 2,
        spectra: SpectraMode::Explicit,
    };
    let export = |colors: Option<[f32; 3]>| {
        let mut g = GltfBuilder::default();
        let m = lambertian(&mut g, RHO, 1.0);
        plane(&mut g, m, true, None);
        if let Some(c) = colors {
            float_colors(&mut g, &[c; 4]);
        }
        let s = g.scene();
        build(&s, &s.cameras[0], &opts)
    };
    let tinted = export(Some(COLOR));
    assert!(!tinted.comparable);
    assert!(
        tinted
            .warnings
            .iter()
            .any(|w| w.contains("COLOR_0 vertex colours")),
        "{:?}",
        tinted.warnings
    );
    // All-white COLOR_0 changes nothing and stays comparable, as does a plane without it.
    for e in [export(Some([1.0; 3])), export(None)] {
        assert!(e.comparable, "{:?}", e.warnings);
    }
}

/// An all-white COLOR_0 (as Blender writes on the shared CornellBox.glb's light) shades bit for
/// bit like none, under either carrier, with a texture and alpha blending in play.
fn white_is_no_color<C: Carrier>() {
    let render = |white: bool| {
        let mut g = GltfBuilder::default();
        let m = lambertian(&mut g, 0.7, 0.6);
        g.materials[m]["alphaMode"] = json!("BLEND");
        let t = g.png_texture(2, 1, &[200, 100, 50, 20, 180, 90]);
        g.materials[m]["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": t});
        let uvs = [[0.1, 0.2], [0.9, 0.2], [0.9, 0.8], [0.1, 0.8]];
        plane(&mut g, m, true, Some(&uvs));
        if white {
            float_colors(&mut g, &[[1.0f32; 4]; 4]);
        }
        render_scene::<C>(&g.scene(), &options(8, 8))
    };
    let (with, without) = (render(true), render(false));
    let bits = |o: &unweave::integrator::RenderOutput| -> Vec<u32> {
        o.rgb
            .iter()
            .chain(&o.albedo)
            .flat_map(|v| v.to_array().map(f32::to_bits))
            .collect()
    };
    assert_eq!(bits(&with), bits(&without));
}

#[test]
fn all_white_color_0_renders_bit_identically_to_none() {
    white_is_no_color::<Rgb>();
    white_is_no_color::<Spectral>();
}
