//! `KHR_materials_anisotropy` end to end: the highlight of a point light on an anisotropic metal
//! plane, its orientation measured from image moments; strength 0 rendering bit for bit as no
//! extension; the loader's warning for an anisotropic mesh without any tangent; the Mitsuba
//! export's note. (The white furnace of the anisotropic metal is in `render_furnace.rs`, the χ²
//! tests of its lobes in `bsdf_chi2.rs`.)
//!
//! Orientation. The extension raises α along its direction (by default the tangent T, rotated
//! counter-clockwise toward the bitangent B = (N × T) · w by `anisotropyRotation`), and its
//! README says the specular reflection "elongates" in that direction. With the camera and the
//! light together at height H above the plane, the half vector at plane offset p is the unit
//! vector toward the eye, of slopes −p/H: the highlight is D over slope space, scaled by H — an
//! ellipse whose long axis is the direction of larger α, i.e. the (rotated) tangent, across the
//! "brushing grooves" that such roughness stands for. Radial factors (1/r², cos θ, G) round it
//! somewhat, so only the axis angle and a clear elongation are asserted.

mod common;

use common::*;
use serde_json::{json, Value};
use unweave::scene::{ColorSpec, Environment, Scene};
use unweave::spectrum::carrier::{Rgb, Spectral};

const H: f32 = 3.0;
const EXT: &str = "KHR_materials_anisotropy";

/// How the plane gets its tangent frame.
#[derive(Clone, Copy)]
enum Tangents {
    /// TANGENT +X with bitangent sign w.
    Attribute(f32),
    /// This TANGENT (xyz, w).
    Tangent([f32; 4]),
    /// TEXCOORD_0 only, u along +X and v along +Z (derived tangent +X, bitangent +Z).
    FromUv,
    /// Neither.
    None,
}

/// The plane y = 0 (half-size `H`, NORMAL +Y) with metallic-roughness `material`, a camera and
/// a point light together at height 2 looking straight down (image right = +X, image down =
/// +Z), and `texture` (one RGB texel) when given.
fn plane_scene(material: Value, tangents: Tangents, texture: Option<[u8; 3]>) -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let mut m = material;
    if let Some(rgb) = texture {
        let t = g.png_texture(1, 1, &rgb);
        m["extensions"][EXT]["anisotropyTexture"] = json!({ "index": t });
    }
    if m.get("extensions").is_some() {
        g.use_ext(EXT);
    }
    g.materials.push(m);
    let pts = [[-H, 0.0, -H], [H, 0.0, -H], [H, 0.0, H], [-H, 0.0, H]];
    let uvs: Vec<[f32; 2]> = pts
        .iter()
        .map(|p| [(p[0] + H) / (2.0 * H), (p[2] + H) / (2.0 * H)])
        .collect();
    let (uv, tangent) = match tangents {
        Tangents::Attribute(w) => (Some(&uvs[..]), Some([[1.0, 0.0, 0.0, w]; 4])),
        Tangents::Tangent(t) => (Some(&uvs[..]), Some([t; 4])),
        Tangents::FromUv => (Some(&uvs[..]), None),
        Tangents::None => (None, None),
    };
    g.mesh_with_attributes(
        &pts,
        &[[0, 3, 2], [0, 2, 1]],
        0,
        Some(&[[0.0, 1.0, 0.0]; 4]),
        uv,
        tangent.as_ref().map(|t| &t[..]),
    );
    g.camera([0.0, 2.0, 0.0], LOOK_DOWN, 1.2);
    g.light(
        json!({"type": "point", "intensity": 10.0}),
        [0.0, 2.0, 0.0],
        IDENTITY,
    );
    g
}

/// White metal of roughness 0.4 with the extension object `ext` (none when `Null`).
fn metal(ext: Value) -> Value {
    let mut m = json!({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.4}});
    if !ext.is_null() {
        m["extensions"] = json!({ EXT: ext });
    }
    m
}

/// The highlight's principal axis (degrees in [0, 180), image x right, y down) and the axis
/// ratio √(λ_max/λ_min), from the luminance-weighted second moments of the pixels above a
/// quarter of the peak.
fn highlight_axis(scene: &Scene) -> (f64, f64) {
    let res = 96;
    let out = render_scene::<Rgb>(
        scene,
        &Options {
            res,
            spp: 4,
            max_depth: 2,
            ..Options::default()
        },
    );
    let y = luminances(&out);
    let peak = y.iter().copied().fold(0.0, f64::max);
    assert!(peak > 0.0, "no highlight");
    let (mut w, mut mx, mut my) = (0.0, 0.0, 0.0);
    let pixels = || {
        y.iter().enumerate().filter_map(|(i, &v)| {
            (v >= 0.25 * peak).then_some(((i % res) as f64 + 0.5, (i / res) as f64 + 0.5, v))
        })
    };
    for (x, yy, v) in pixels() {
        w += v;
        mx += v * x;
        my += v * yy;
    }
    let (mx, my) = (mx / w, my / w);
    let (mut cxx, mut cyy, mut cxy) = (0.0, 0.0, 0.0);
    for (x, yy, v) in pixels() {
        cxx += v * (x - mx).powi(2);
        cyy += v * (yy - my).powi(2);
        cxy += v * (x - mx) * (yy - my);
    }
    let angle = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
    let (tr, det) = (cxx + cyy, cxx * cyy - cxy * cxy);
    let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
    let ratio = ((tr / 2.0 + disc) / (tr / 2.0 - disc)).sqrt();
    (angle.to_degrees().rem_euclid(180.0), ratio)
}

/// (what, extension object, tangents, anisotropy texel, expected image axis in degrees).
type HighlightCase = (&'static str, Value, Tangents, Option<[u8; 3]>, f64);

/// Signed difference of two axis angles, modulo 180°.
fn axis_difference(a: f64, b: f64) -> f64 {
    (a - b + 90.0).rem_euclid(180.0) - 90.0
}

#[test]
fn highlight_is_elongated_along_the_rotated_tangent() {
    // Strength 0.7 at roughness 0.4: α_t = 0.16 · 0.51 + 0.49 = 0.572, α_b = 0.16 (ratio 3.6).
    // Expected image angle of the rotated direction cos r · T + sin r · B (T = +X → image 0°;
    // B = (N × T) w = −Z w → image −90° · w): with w = 1, r = 45° points to image −45° = 135°.
    let aniso =
        |r_deg: f32| json!({"anisotropyStrength": 0.7, "anisotropyRotation": r_deg.to_radians()});
    let cases: [HighlightCase; 9] = [
        (
            "rotation 0",
            aniso(0.0),
            Tangents::Attribute(1.0),
            None,
            0.0,
        ),
        (
            "rotation 45°",
            aniso(45.0),
            Tangents::Attribute(1.0),
            None,
            135.0,
        ),
        (
            "rotation 90°",
            aniso(90.0),
            Tangents::Attribute(1.0),
            None,
            90.0,
        ),
        (
            "rotation −30°",
            aniso(-30.0),
            Tangents::Attribute(1.0),
            None,
            30.0,
        ),
        // A left-handed tangent frame turns the other way: B = +Z.
        (
            "rotation 45°, w = −1",
            aniso(45.0),
            Tangents::Attribute(-1.0),
            None,
            45.0,
        ),
        // Tangent from the UVs (u along +X, v along +Z: T = +X, B = +Z).
        (
            "rotation 45°, tangent from UVs",
            aniso(45.0),
            Tangents::FromUv,
            None,
            45.0,
        ),
        // AnisotropyBarnLamp-style texture: RG (0.5, 1) is the direction 90° (B), then rotated.
        (
            "texture 90°",
            aniso(0.0),
            Tangents::Attribute(1.0),
            Some([128, 255, 255]),
            90.0,
        ),
        // RG (0.855, 0.855) is 45°; anisotropyRotation adds 45°: 90°.
        (
            "texture 45° + rotation 45°",
            aniso(45.0),
            Tangents::Attribute(1.0),
            Some([218, 218, 255]),
            90.0,
        ),
        // No tangent and no UVs: the normal's arbitrary frame (s = +X, t = −Z for N = +Y).
        (
            "rotation 90°, no tangent",
            aniso(90.0),
            Tangents::None,
            None,
            90.0,
        ),
    ];
    let mut report = Vec::new();
    for (what, ext, tangents, texture, expected) in cases {
        let (angle, ratio) = highlight_axis(&plane_scene(metal(ext), tangents, texture).scene());
        let d = axis_difference(angle, expected);
        println!("{what}: axis {angle:.2}° (expected {expected}°, off by {d:+.2}°), axis ratio {ratio:.3}");
        if d.abs() > 2.0 || ratio < 2.0 {
            report.push(format!(
                "{what}: axis {angle:.2}° (expected {expected}°), ratio {ratio:.3}"
            ));
        }
    }
    assert!(report.is_empty(), "{}", report.join("\n"));
    // Controls: isotropic without the extension, and with a texture whose B channel (strength
    // multiplier) is 0; half the strength through B = 0.5 elongates less than B = 1.
    for (what, ext, texture) in [
        ("no extension", Value::Null, None),
        ("texture B = 0", aniso(0.0), Some([255, 128, 0])),
    ] {
        let (_, ratio) =
            highlight_axis(&plane_scene(metal(ext), Tangents::Attribute(1.0), texture).scene());
        println!("{what}: axis ratio {ratio:.4}");
        assert!(
            ratio < 1.05,
            "{what}: isotropic highlight has axis ratio {ratio}"
        );
    }
    let ratio_of = |b: u8| {
        highlight_axis(
            &plane_scene(
                metal(aniso(0.0)),
                Tangents::Attribute(1.0),
                Some([255, 128, b]),
            )
            .scene(),
        )
        .1
    };
    let (half, full) = (ratio_of(128), ratio_of(255));
    println!("texture B = 0.5: axis ratio {half:.3}; B = 1: {full:.3}");
    assert!(
        half > 1.2 && half < full - 0.3,
        "B = 0.5: {half}, B = 1: {full}"
    );
}

/// The point-light plane scene under a uniform environment too, so that BSDF sampling (and
/// hence the shading frame's orientation) shows in the image.
/// Its TANGENT, at 30° from +X, is not the `s` axis of the normal's own frame (+X), which
/// shading uses without anisotropy.
fn lit_plane(material: Value, texture: Option<[u8; 3]>) -> Scene {
    let t = [0.866_025_4, 0.0, 0.5, 1.0];
    let mut s = plane_scene(material, Tangents::Tangent(t), texture).scene();
    s.environment = Some(Environment::Uniform(ColorSpec::rgb(glam::Vec3::splat(
        10.0,
    ))));
    s
}

#[test]
fn strength_zero_renders_bit_identically_to_no_extension() {
    let o = Options {
        res: 16,
        spp: 8,
        ..Options::default()
    };
    let plain = metal(Value::Null);
    let zero = metal(json!({"anisotropyStrength": 0.0, "anisotropyRotation": 1.0}));
    let one = metal(json!({"anisotropyStrength": 1.0}));
    let spectral =
        |m: &Value, t: Option<[u8; 3]>| render_scene::<Spectral>(&lit_plane(m.clone(), t), &o).rgb;
    let rgb = |m: &Value, t: Option<[u8; 3]>| render_scene::<Rgb>(&lit_plane(m.clone(), t), &o).rgb;
    for render in [
        &spectral as &dyn Fn(&Value, Option<[u8; 3]>) -> Vec<glam::Vec3>,
        &rgb,
    ] {
        let reference = render(&plain, None);
        assert_eq!(render(&zero, None), reference, "anisotropyStrength 0");
        assert_eq!(
            render(&zero, Some([200, 30, 255])),
            reference,
            "strength 0 with a texture"
        );
        // Strength 1 × texture B 0: strength 0 at every point, though the material has one.
        assert_eq!(render(&one, Some([200, 30, 0])), reference, "texture B = 0");
        // The comparison can tell: strength 1 changes the image.
        assert_ne!(render(&one, None), reference);
    }
}

#[test]
fn anisotropy_without_any_tangent_is_warned_once() {
    let warned = |s: &Scene| s.warnings.iter().filter(|w| w.contains(EXT)).count();
    let aniso = metal(json!({"anisotropyStrength": 0.5}));
    // Two primitives without TANGENT and TEXCOORD_0: one warning, naming the first.
    let mut g = plane_scene(aniso.clone(), Tangents::None, None);
    g.square([0.0, -1.0, 0.0], 1.0, 1, false, 0);
    let s = g.scene();
    assert_eq!(warned(&s), 1, "{:?}", s.warnings);
    let w = s.warnings.iter().find(|w| w.contains(EXT)).unwrap();
    assert!(
        w.contains("/meshes/0/primitives/0") && w.contains("neither TANGENT nor TEXCOORD_0"),
        "{w}"
    );
    // With a tangent, from TANGENT or from UVs, or isotropic: no warning.
    for (m, t) in [
        (aniso.clone(), Tangents::Attribute(1.0)),
        (aniso, Tangents::FromUv),
        (metal(json!({"anisotropyStrength": 0.0})), Tangents::None),
    ] {
        let s = plane_scene(m, t, None).scene();
        assert_eq!(warned(&s), 0, "{:?}", s.warnings);
    }
}

#[test]
fn loader_reads_the_extension_and_reports_bad_values_with_their_path() {
    let s = plane_scene(
        metal(json!({"anisotropyStrength": 0.6, "anisotropyRotation": 1.57})),
        Tangents::FromUv,
        Some([128, 255, 255]),
    )
    .scene();
    let a = s.materials[0].anisotropy.as_ref().expect("anisotropic");
    assert_eq!((a.strength, a.rotation_rad), (0.6, 1.57));
    assert_eq!(a.texture.as_ref().map(|t| t.texture), Some(0));
    // The extension is supported: no "not supported" warning, and it may be required.
    assert!(
        !s.warnings.iter().any(|w| w.contains("not supported")),
        "{:?}",
        s.warnings
    );
    assert!(unweave::scene::SUPPORTED_EXTENSIONS.contains(&EXT));
    let load = |ext: Value| {
        let g = plane_scene(metal(ext), Tangents::FromUv, None);
        Scene::load_from_slice(
            g.to_json().as_bytes(),
            std::path::Path::new("a.gltf"),
            std::path::Path::new("."),
        )
        .map(|_| ())
        .map_err(|e| e.to_string())
    };
    let p = "a.gltf: /materials/0/extensions/KHR_materials_anisotropy";
    assert_eq!(
        load(json!({"anisotropyStrength": 2})).unwrap_err(),
        format!("{p}/anisotropyStrength: 2 is outside [0, 1]")
    );
    assert_eq!(
        load(json!({"anisotropyStrength": 1, "anisotropyTexture": {"index": 3}})).unwrap_err(),
        format!("{p}/anisotropyTexture/index: 3 is not a texture index (the file has 0 textures)")
    );
    assert_eq!(
        load(json!({"anisotropyStrength": 1, "anisotropyRotation": null})).unwrap_err(),
        format!("{p}/anisotropyRotation: expected a number, found null")
    );
}

#[test]
fn mitsuba_export_notes_the_anisotropy_it_leaves_out() {
    use unweave::io::mitsuba::{build, ExportOptions, SpectraMode};
    let s = plane_scene(
        metal(json!({"anisotropyStrength": 0.6})),
        Tangents::FromUv,
        None,
    )
    .scene();
    let opts = ExportOptions {
        spp: 4,
        width: 8,
        height: 8,
        max_depth: 4,
        rr_depth: 3,
        spectra: SpectraMode::Explicit,
    };
    let e = build(&s, &s.cameras[0], &opts);
    assert!(!e.comparable);
    assert!(
        e.warnings
            .iter()
            .any(|w| w.contains("KHR_materials_anisotropy left out")),
        "{:?}",
        e.warnings
    );
    let plain = plane_scene(metal(Value::Null), Tangents::FromUv, None).scene();
    let e = build(&plain, &plain.cameras[0], &opts);
    assert!(!e.warnings.iter().any(|w| w.contains("anisotropy")));
}
