//! `EXT_texture_webp`: a lossless WebP base-colour texture on a Lambertian plane under a
//! directional light renders each texel's sRGB-decoded reflectance ρ as ρ·E/π (the PNG fallback
//! in the texture's core `source` is not used), and malformed WebP textures are refused with
//! their JSON path.

mod common;

use common::*;
use serde_json::{json, Value};
use std::path::Path;
use unweave::scene::Scene;
use unweave::spectrum::carrier::{Rgb, Spectral};

/// Illuminance of the directional light, lux.
const E_LUX: f64 = 10.0;
/// The two texels (left, right) of the WebP image, 8-bit sRGB.
const TEXELS: [[u8; 3]; 2] = [[200, 40, 40], [30, 90, 220]];

/// IEC 61966-2-1 decoding of an 8-bit sRGB code.
fn srgb_decode(code: u8) -> f64 {
    let c = f64::from(code) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The plane y = 0 (half-size 1, u along +X, v along +Z) textured by a 2×1 WebP whose fallback
/// is a green PNG, lit straight down, seen by an orthographic camera covering exactly the plane
/// (image right = +X, so the left half of the image shows texel 0).
fn webp_plane() -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let green = g.png_texture(1, 1, &[0, 255, 0]);
    let fallback = g.texture_source(green);
    let t = g.webp_texture(2, 1, TEXELS.as_flattened(), Some(fallback));
    let m = g.lambertian([1.0; 3], None, None);
    g.materials[m]["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": t });
    let pts = [
        [-1.0, 0.0, -1.0],
        [1.0, 0.0, -1.0],
        [1.0, 0.0, 1.0],
        [-1.0, 0.0, 1.0],
    ];
    let uvs: Vec<[f32; 2]> = pts
        .iter()
        .map(|p| [(p[0] + 1.0) / 2.0, (p[2] + 1.0) / 2.0])
        .collect();
    g.mesh_with_attributes(
        &pts,
        &[[0, 3, 2], [0, 2, 1]],
        m,
        Some(&[[0.0, 1.0, 0.0]; 4]),
        Some(&uvs),
        None,
    );
    g.camera_orthographic([0.0, 1.0, 0.0], LOOK_DOWN, 1.0, 1.0);
    g.light(
        json!({"type": "directional", "intensity": E_LUX}),
        [0.0, 3.0, 0.0],
        LOOK_DOWN,
    );
    g
}

fn load(doc: &Value) -> Result<Scene, String> {
    Scene::load_from_slice(
        doc.to_string().as_bytes(),
        Path::new("webp.gltf"),
        Path::new("."),
    )
    .map_err(|e| e.to_string())
}

#[test]
fn webp_texels_render_as_their_srgb_decoded_reflectance() {
    let scene = webp_plane().scene();
    let o = Options {
        res: 8,
        spp: 64,
        ..Options::default()
    };
    let rgb = render_scene::<Rgb>(&scene, &o);
    let spectral = render_scene::<Spectral>(&scene, &o);
    let lum = |c: [f64; 3]| 0.212_639 * c[0] + 0.715_169 * c[1] + 0.072_192 * c[2];
    for (i, px) in rgb.rgb.iter().enumerate() {
        let column = i % 8;
        let texel = TEXELS[usize::from(column >= 4)];
        let expected = texel.map(|c| srgb_decode(c) * E_LUX / std::f64::consts::PI);
        for k in 0..3 {
            let got = f64::from(px[k]);
            assert!(
                (got / expected[k] - 1.0).abs() < 1e-4,
                "pixel {i} channel {k}: {got} vs {}",
                expected[k]
            );
        }
        // Spectral mode must show the WebP's colours, not the fallback's green.
        let c = spectral.rgb[i].as_dvec3().to_array();
        let dominant = if column >= 4 { 2 } else { 0 };
        assert!(c[dominant] > 2.0 * c[1], "spectral pixel {i}: {c:?}");
    }
    // Its mean luminance per half: the uplifted spectrum rendered under the light's spectrum is
    // not ρ_rgb·E/π exactly (hero-wavelength noise and the uplift's metamerism), but within 2 %.
    for (half, texel) in TEXELS.iter().enumerate() {
        let expected = lum(texel.map(|c| srgb_decode(c) * E_LUX / std::f64::consts::PI));
        let ys: Vec<f64> = (0..64)
            .filter(|i| usize::from(i % 8 >= 4) == half)
            .map(|i| lum(spectral.rgb[i].as_dvec3().to_array()))
            .collect();
        let mean = ys.iter().sum::<f64>() / ys.len() as f64;
        assert!(
            (mean / expected - 1.0).abs() < 0.02,
            "spectral half {half}: mean Y {mean} vs {expected}"
        );
    }
}

/// Each edit of the document must be refused with one line naming `pointer` and `what`.
#[track_caller]
fn assert_refused(edit: impl FnOnce(&mut Value), pointer: &str, what: &str) {
    let mut doc: Value = serde_json::from_str(&webp_plane().to_json()).unwrap();
    assert!(load(&doc).is_ok(), "the unedited document loads");
    edit(&mut doc);
    let e = load(&doc).expect_err("refused");
    assert!(e.starts_with("webp.gltf: "), "{e}");
    assert!(!e.contains('\n'), "one line: {e}");
    assert!(e.contains(pointer) && e.contains(what), "{e}");
}

#[test]
fn malformed_webp_textures_are_refused() {
    // The WebP texture is the second texture (index 1), its image the second image.
    assert_refused(
        |d| d["images"][1]["uri"] = json!("data:image/webp;base64,UklGRgAAAABXRUJQ"),
        "/images/1",
        "not a decodable WebP image",
    );
    assert_refused(
        |d| d["textures"][1]["extensions"]["EXT_texture_webp"]["source"] = json!(9),
        "/textures/1/extensions/EXT_texture_webp/source",
        "",
    );
    assert_refused(
        |d| d["textures"][1]["extensions"]["EXT_texture_webp"]["source"] = json!("zero"),
        "/textures/1/extensions/EXT_texture_webp/source",
        "",
    );
    assert_refused(
        |d| {
            let t = d["textures"][1].as_object_mut().unwrap();
            t.remove("source");
            t.remove("extensions");
        },
        "/textures/1",
        "has no image",
    );
}

/// Without a fallback (the extension required), the WebP image alone is used.
#[test]
fn webp_without_a_fallback_source_loads() {
    let mut doc: Value = serde_json::from_str(&webp_plane().to_json()).unwrap();
    doc["textures"][1].as_object_mut().unwrap().remove("source");
    doc["extensionsRequired"] = json!(["EXT_texture_webp"]);
    let scene = load(&doc).expect("loads");
    let t = &scene.textures[1];
    assert_eq!((t.width, t.height), (2, 1));
}
