//! `io::mitsuba` export tests that need no Python: units of the written spectra against an
//! independent integration with the CIE 1931 2° table from `../shared/data` and Mitsuba 3.9.1's
//! `MI_CIE_Y_NORMALIZATION` (1/106.7502594, `include/mitsuba/core/spectrum.h`), the binary PLY
//! layout parsed back, camera (perspective and orthographic) and BSDF mapping, warnings, and export of every third-party scene.

mod common;

use glam::Vec3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use unweave::io::mitsuba::{build, write, ExportOptions, MitsubaExport, SpectraMode};
use unweave::scene::Scene;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");
/// Mitsuba 3.9.1 `MI_CIE_Y_NORMALIZATION` (printed by `mitsuba.MI_CIE_Y_NORMALIZATION`).
const MI_CIE_Y_NORMALIZATION: f64 = 0.009_367_658_735_689_113;

fn opts(spectra: SpectraMode) -> ExportOptions {
    ExportOptions {
        spp: 16,
        width: 64,
        height: 48,
        max_depth: 6,
        rr_depth: 4,
        spectra,
    }
}

fn export(path: &str, spectra: SpectraMode) -> (Scene, MitsubaExport) {
    let scene = Scene::load(&Path::new(ROOT).join(path)).unwrap();
    let cam = scene.cameras[0].clone();
    let e = build(&scene, &cam, &opts(spectra));
    (scene, e)
}

/// The glTF JSON of the repository file `path`.
fn gltf_json(path: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(Path::new(ROOT).join(path)).unwrap()).unwrap()
}

/// Index of the material called `name` in the glTF JSON `doc`.
fn material_index(doc: &serde_json::Value, name: &str) -> usize {
    doc["materials"]
        .as_array()
        .unwrap()
        .iter()
        .position(|m| m["name"] == name)
        .unwrap_or_else(|| panic!("no material `{name}`"))
}

/// The scene of the glTF JSON `doc` (resources relative to the repository), named `name`.
fn load_json(doc: &serde_json::Value, name: &str) -> Scene {
    let bytes = serde_json::to_vec(doc).unwrap();
    Scene::load_from_slice(&bytes, Path::new(name), Path::new(ROOT)).unwrap()
}

/// CIE 1931 2° ȳ at 1 nm, 360–830 nm, from the CIE CSV.
fn ybar() -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(format!("{DATA}cmfs/cie1931_2deg_xyz.csv")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("wavelength"))
        .filter_map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            (v.len() >= 3).then(|| (v[0], v[2]))
        })
        .collect()
}

/// The `(λ, value)` pairs of the `<spectrum name="{name}" value="...">` after `anchor` in `xml`.
fn spectrum_after(xml: &str, anchor: &str, name: &str) -> Vec<(f64, f64)> {
    let start = xml
        .find(anchor)
        .unwrap_or_else(|| panic!("no `{anchor}` in the XML"));
    let tag = format!("<spectrum name=\"{name}\" value=\"");
    let s = start + xml[start..].find(&tag).expect("spectrum element") + tag.len();
    let body = &xml[s..s + xml[s..].find('"').unwrap()];
    if !body.contains(':') {
        let v: f64 = body.parse().unwrap();
        return vec![(360.0, v), (830.0, v)];
    }
    body.split(", ")
        .map(|p| {
            let (l, v) = p.split_once(':').unwrap();
            (l.parse().unwrap(), v.parse().unwrap())
        })
        .collect()
}

/// Linear interpolation of pairs at λ (zero outside, as Mitsuba's `irregular` spectrum).
fn interp(pairs: &[(f64, f64)], l: f64) -> f64 {
    if l < pairs[0].0 || l > pairs[pairs.len() - 1].0 {
        return 0.0;
    }
    let i = pairs
        .partition_point(|p| p.0 <= l)
        .clamp(1, pairs.len() - 1);
    let (a, b) = (pairs[i - 1], pairs[i]);
    if b.0 == a.0 {
        return a.1;
    }
    a.1 + (b.1 - a.1) * (l - a.0) / (b.0 - a.0)
}

/// Mitsuba's film Y of a spectral radiance written in the XML: ∫ ȳ L dλ × MI_CIE_Y_NORMALIZATION.
fn mitsuba_film_y(pairs: &[(f64, f64)]) -> f64 {
    ybar()
        .iter()
        .map(|&(l, y)| y * interp(pairs, l))
        .sum::<f64>()
        * MI_CIE_Y_NORMALIZATION
}

#[test]
fn explicit_rgb_emission_has_mitsuba_film_y_equal_to_cd_per_m2() {
    // Cornell box light: emissiveFactor × strength = (18.387, 13.9873, 6.75357); Rec.709 Y =
    // 0.2126729 R + 0.7151522 G + 0.0721750 B (IEC 61966-2-1) = 14.4001 cd/m².
    let (_, e) = export("scenes/cornell-box.gltf", SpectraMode::Explicit);
    let pairs = spectrum_after(&e.xml, "<emitter type=\"area\">", "radiance");
    let y_cd_m2 = 0.212_672_9 * 18.387 + 0.715_152_2 * 13.9873 + 0.072_175 * 6.75357;
    let y = mitsuba_film_y(&pairs);
    assert!(
        (y / y_cd_m2 - 1.0).abs() < 2e-3,
        "film Y {y} vs {y_cd_m2} cd/m²"
    );
    assert!(e.comparable, "{:?}", e.warnings);
}

#[test]
fn explicit_measured_emission_has_mitsuba_film_y_equal_to_cd_per_m2() {
    // conductor.gltf: emissiveFactor (1, 1, 1) × 20 with the D65 SPD: 20 cd/m².
    let (_, e) = export("tests/scenes/conductor.gltf", SpectraMode::Explicit);
    let pairs = spectrum_after(&e.xml, "<emitter type=\"area\">", "radiance");
    let y = mitsuba_film_y(&pairs);
    assert!((y / 20.0 - 1.0).abs() < 2e-3, "film Y {y} vs 20 cd/m²");
    // D65 shape: the CIE table (relative, 5 nm) has S(560) = 100 and S(460) = 117.812.
    let ratio = interp(&pairs, 460.0) / interp(&pairs, 560.0);
    assert!((ratio - 1.178_12).abs() < 1e-3, "{ratio}");
}

#[test]
fn point_light_intensity_is_scaled_like_emission() {
    // punctual.gltf: point light, intensity 2 cd, colour white, SPD = illuminant A.
    let (_, e) = export("tests/scenes/punctual.gltf", SpectraMode::Explicit);
    let pairs = spectrum_after(&e.xml, "<emitter type=\"point\">", "intensity");
    let y = mitsuba_film_y(&pairs);
    assert!((y / 2.0 - 1.0).abs() < 2e-3, "{y}");
    // Illuminant A rises monotonically toward the red.
    assert!(interp(&pairs, 700.0) > 2.0 * interp(&pairs, 450.0));
    assert!(e.xml.contains("<emitter type=\"directional\">"));
    assert!(e.comparable, "{:?}", e.warnings);
}

#[test]
fn rgb_mode_writes_rgb_values_and_keeps_measured_spectra() {
    let (_, e) = export("scenes/cornell-box.gltf", SpectraMode::Rgb);
    // Mitsuba's cornell_box() light: RGB radiance (18.387, 13.9873, 6.75357), written as is.
    let tag = "<rgb name=\"radiance\" value=\"";
    let s = e.xml.find(tag).expect("rgb radiance") + tag.len();
    let rgb: Vec<f64> = e.xml[s..s + e.xml[s..].find('"').unwrap()]
        .split(", ")
        .map(|v| v.parse().unwrap())
        .collect();
    for (a, b) in rgb.iter().zip([18.387, 13.9873, 6.75357]) {
        assert!((a / b - 1.0).abs() < 1e-6, "{rgb:?}");
    }
    assert!(e
        .xml
        .contains("<rgb name=\"reflectance\" value=\"0.570068, 0.0430135, 0.0443706\"/>"));
    let (_, p) = export("tests/scenes/punctual.gltf", SpectraMode::Rgb);
    // ColorChecker patches have measured reflectances: still explicit spectra.
    let dark_skin = spectrum_after(&p.xml, "`dark_skin`", "reflectance");
    // ColorChecker N Ohta dark skin at 600 nm: 0.138 (../shared/data/reflectances/
    // colorchecker_n_ohta.csv, row 600; ISO 17321-1), written at its own knot.
    let r600 = interp(&dark_skin, 600.0);
    assert!((r600 - 0.138).abs() < 1e-6, "{r600}");
}

#[test]
fn explicit_reflectance_is_the_uplifted_curve_and_bounded() {
    let (_, e) = export("scenes/cornell-box.gltf", SpectraMode::Explicit);
    let red = spectrum_after(&e.xml, "`red`", "reflectance");
    assert_eq!(red.len(), 471, "1 nm over 360–830 nm");
    assert!(red.iter().all(|p| (0.0..=1.0).contains(&p.1)));
    // The uplifted red wall (sRGB 0.570, 0.043, 0.044) is dark below 550 nm and bright above 620.
    assert!(interp(&red, 650.0) > 0.5 && interp(&red, 480.0) < 0.1);
}

#[test]
fn tabulated_knots_survive_and_ends_are_held() {
    // An inline emission with a 0.2 nm wide line at 532.1 nm and a range 400–700 nm: the knots
    // must be written exactly and the end values held to 360 and 830 nm (unweave's convention).
    let gltf = std::fs::read_to_string(Path::new(ROOT).join("tests/scenes/punctual.gltf")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&gltf).unwrap();
    doc["extensions"]["KHR_lights_punctual"]["lights"][0]["extensions"]["UNWEAVE_spectral"]
        ["spd"] = serde_json::json!({
        "wavelengths": [400.0, 532.0, 532.1, 532.2, 700.0],
        "values": [0.1, 0.1, 5.0, 0.1, 0.3]
    });
    let bytes = serde_json::to_vec(&doc).unwrap();
    let scene = Scene::load_from_slice(&bytes, Path::new("laser.gltf"), Path::new(ROOT)).unwrap();
    let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Explicit));
    let pairs = spectrum_after(&e.xml, "<emitter type=\"point\">", "intensity");
    let at = |l: f64| pairs.iter().find(|p| (p.0 - l).abs() < 1e-4).map(|p| p.1);
    let peak = at(532.1).expect("knot 532.1 written");
    let base = at(532.0).expect("knot 532.0 written");
    assert!((peak / base - 50.0).abs() < 1e-3, "{peak} / {base}");
    assert!(
        (at(360.0).unwrap() / base - 1.0).abs() < 1e-5,
        "held at 360 nm"
    );
    assert!(
        (at(830.0).unwrap() / base - 3.0).abs() < 1e-5,
        "held at 830 nm"
    );
}

/// Parses a binary little-endian PLY as written: (positions, normals?, faces).
fn parse_ply(bytes: &[u8]) -> (Vec<Vec3>, bool, Vec<[u32; 3]>) {
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    assert!(header.starts_with("ply\nformat binary_little_endian 1.0\n"));
    let count = |what: &str| -> usize {
        header
            .lines()
            .find_map(|l| l.strip_prefix(what))
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    let (nv, nf) = (count("element vertex "), count("element face "));
    let normals = header.contains("property float nx");
    let floats = if normals { 8 } else { 5 };
    let f = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let mut pos = Vec::new();
    for i in 0..nv {
        let o = end + i * floats * 4;
        pos.push(Vec3::new(f(o), f(o + 4), f(o + 8)));
    }
    let mut faces = Vec::new();
    let mut o = end + nv * floats * 4;
    for _ in 0..nf {
        assert_eq!(bytes[o], 3);
        let i =
            |k: usize| i32::from_le_bytes(bytes[o + 1 + 4 * k..o + 5 + 4 * k].try_into().unwrap());
        faces.push([i(0) as u32, i(1) as u32, i(2) as u32]);
        o += 13;
    }
    assert_eq!(o, bytes.len(), "no trailing bytes");
    (pos, normals, faces)
}

#[test]
fn ply_meshes_hold_every_triangle_in_world_space() {
    let (scene, e) = export("tests/scenes/dielectric.gltf", SpectraMode::Explicit);
    let mut exported = Vec::new();
    for m in &e.meshes {
        let (pos, normals, faces) = parse_ply(&m.bytes);
        assert!(normals);
        assert!(e.xml.contains(&m.relative_path));
        exported.extend(faces.iter().map(|f| f.map(|v| pos[v as usize])));
    }
    assert_eq!(exported.len(), scene.triangles.len());
    let mut original: Vec<[Vec3; 3]> = scene
        .triangles
        .iter()
        .map(|t| t.map(|v| scene.positions[v as usize]))
        .collect();
    let key = |t: &[Vec3; 3]| {
        let c = (t[0] + t[1] + t[2]) / 3.0;
        (c.x, c.y, c.z)
    };
    original.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    exported.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    for (a, b) in original.iter().zip(&exported) {
        assert_eq!(a, b, "same vertices in the same (winding) order");
    }
}

#[test]
fn camera_film_and_integrator_match_the_options() {
    let (scene, e) = export("scenes/cornell-box.gltf", SpectraMode::Explicit);
    let x = &e.xml;
    // Mitsuba's cornell_box(): camera at (0, 0, 3.9) looking toward −z, fov 39.3077° vertical.
    assert!(x.contains("<lookat origin=\"0, 0, 3.9\" target=\"0, 0, 2.9\" up=\"0, 1, 0\"/>"));
    let unweave::scene::Projection::Perspective { yfov_rad, .. } = scene.cameras[0].projection
    else {
        panic!("the Cornell box has a perspective camera");
    };
    let fov = yfov_rad.to_degrees();
    assert!((fov - 39.3077).abs() < 1e-3);
    assert!(x.contains(&format!("<float name=\"fov\" value=\"{fov}\"/>")));
    assert!(x.contains("<string name=\"fov_axis\" value=\"y\"/>"));
    for (name, v) in [
        ("spp", "16"),
        ("width", "64"),
        ("height", "48"),
        ("max_depth", "6"),
        ("rr_depth", "4"),
    ] {
        assert!(
            x.contains(&format!("<default name=\"{name}\" value=\"{v}\"/>")),
            "{name}"
        );
    }
    assert!(x.contains("<string name=\"pixel_format\" value=\"xyz\"/>"));
    assert!(x.contains("<rfilter type=\"box\"/>"));
}

/// The numbers of attribute `attr` of the first `<tag ...>` element after `anchor`.
fn attr_numbers(xml: &str, anchor: &str, tag: &str, attr: &str) -> Vec<f64> {
    let start = xml.find(anchor).expect("anchor");
    let el = start + xml[start..].find(&format!("<{tag} ")).expect("element");
    let end = el + xml[el..].find('>').unwrap();
    let key = format!("{attr}=\"");
    let a = el + xml[el..end].find(&key).expect("attribute") + key.len();
    xml[a..a + xml[a..].find('"').unwrap()]
        .split(',')
        .map(|v| v.trim().parse().unwrap())
        .collect()
}

/// tests/scenes/orthographic.gltf (tools/make_crosscheck_scenes.py): an orthographic camera
/// with xmag 1.8, ymag 1.2, tilted 30° down, 3.4 units back along the view from
/// (0.1, −0.35, 0). Mitsuba's `orthographic` film spans x ∈ [−1, 1], y ∈ [−1/a, 1/a] in camera
/// space (a = width/height; `orthographic_projection`, include/mitsuba/render/sensor.h), so the
/// to_world scale that keeps unweave's half-height ymag is ymag·a: 1.6 at 64×48, 1.2 at 48×48.
#[test]
fn orthographic_camera_exports_as_a_scaled_orthographic_sensor() {
    let (t, d) = (30f64.to_radians(), 3.4f64);
    let eye = [0.1, -0.35 + d * t.sin(), d * t.cos()];
    for (w, h, scale) in [(64usize, 48usize, 1.6f64), (48, 48, 1.2)] {
        let scene = Scene::load(&Path::new(ROOT).join("tests/scenes/orthographic.gltf")).unwrap();
        let e = build(
            &scene,
            &scene.cameras[0],
            &ExportOptions {
                width: w,
                height: h,
                ..opts(SpectraMode::Explicit)
            },
        );
        let x = &e.xml;
        assert!(x.contains("<sensor type=\"orthographic\">"), "{w}×{h}");
        assert!(
            !x.contains("name=\"fov\""),
            "{w}×{h}: an orthographic sensor has no fov"
        );
        let sc = attr_numbers(x, "<sensor", "scale", "x");
        let sy = attr_numbers(x, "<sensor", "scale", "y");
        let sz = attr_numbers(x, "<sensor", "scale", "z");
        assert!(
            (sc[0] - scale).abs() < 1e-6 && (sy[0] - scale).abs() < 1e-6 && sz[0] == 1.0,
            "{w}×{h}: scale ({}, {}, {}), want ({scale}, {scale}, 1)",
            sc[0],
            sy[0],
            sz[0]
        );
        // The scale precedes the look-at (to_world = lookat · scale).
        assert!(x.find("<scale ").unwrap() < x.find("<lookat ").unwrap());
        let origin = attr_numbers(x, "<sensor", "lookat", "origin");
        let target = attr_numbers(x, "<sensor", "lookat", "target");
        let up = attr_numbers(x, "<sensor", "lookat", "up");
        let forward = [0.0, -t.sin(), -t.cos()];
        let want_up = [0.0, t.cos(), -t.sin()];
        for k in 0..3 {
            assert!(
                (origin[k] - eye[k]).abs() < 1e-5,
                "origin {origin:?}, want {eye:?}"
            );
            assert!(
                (target[k] - origin[k] - forward[k]).abs() < 1e-5,
                "target {target:?} − origin, want {forward:?}"
            );
            assert!(
                (up[k] - want_up[k]).abs() < 1e-5,
                "up {up:?}, want {want_up:?}"
            );
        }
        assert!(e.comparable, "{:?}", e.warnings);
    }
    // A perspective camera keeps its unscaled look-at.
    let (_, c) = export("scenes/cornell-box.gltf", SpectraMode::Explicit);
    assert!(c.xml.contains("<sensor type=\"perspective\">") && !c.xml.contains("<scale "));
}

#[test]
fn bsdf_mapping_uses_ggx_alpha_as_roughness_squared() {
    let (_, c) = export("tests/scenes/conductor.gltf", SpectraMode::Explicit);
    assert!(c.xml.contains("<bsdf type=\"roughconductor\">"));
    assert!(
        c.xml
            .contains("<float name=\"alpha\" value=\"0.16000001\"/>")
            || c.xml.contains("<float name=\"alpha\" value=\"0.16\"/>")
    );
    let eta = spectrum_after(&c.xml, "roughconductor", "eta");
    // Inline gold η at 500 nm is 0.97 (tests/scenes/conductor.gltf).
    assert!((interp(&eta, 500.0) - 0.97).abs() < 1e-6);
    let (_, d) = export("tests/scenes/dielectric.gltf", SpectraMode::Explicit);
    assert!(d.xml.contains("<bsdf type=\"roughdielectric\">"));
    assert!(d.xml.contains("<bsdf type=\"dielectric\">"));
    assert!(d.xml.contains("<float name=\"int_ior\" value=\"1.5\"/>"));
    assert!(d.comparable, "{:?}", d.warnings);
}

/// Mitsuba's rough conductors and dielectrics shadow with the separable Smith G1·G1, unweave's
/// with the height-correlated G2 (glTF's V_GGX): comparable up to roughness 0.5, reported beyond.
#[test]
fn very_rough_pinned_microfacets_are_not_comparable() {
    let mut doc = gltf_json("tests/scenes/dielectric.gltf");
    let glass = material_index(&doc, "rough-glass");
    for (roughness, comparable) in [(0.5, true), (0.55, false), (0.8, false)] {
        doc["materials"][glass]["pbrMetallicRoughness"]["roughnessFactor"] =
            serde_json::json!(roughness);
        let scene = load_json(&doc, "dielectric.gltf");
        let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Explicit));
        assert_eq!(
            e.comparable, comparable,
            "roughness {roughness}: {:?}",
            e.warnings
        );
        assert_eq!(
            e.warnings
                .iter()
                .any(|w| w.contains("rough-glass") && w.contains("G1·G1")),
            !comparable,
            "{:?}",
            e.warnings
        );
    }
}

#[test]
fn approximations_and_unsupported_features_are_reported() {
    // MetalRoughSpheresNoTextures: glTF metallic-roughness materials → principled, not comparable.
    let path = PathBuf::from(DATA).join("gltf/MetalRoughSpheresNoTextures");
    let file = std::fs::read_dir(&path)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "gltf" || x == "glb"))
        .unwrap();
    let scene = Scene::load(&file).unwrap();
    let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Explicit));
    assert!(!e.comparable);
    assert!(!e.approximations.is_empty());
    assert!(e.xml.contains("<!-- approximation: material `"));
    assert!(e.xml.contains("<bsdf type=\"principled\">"));
    // KHR_materials_clearcoat (ClearCoatTest: Simple_Coated has clearcoatFactor 1, roughness
    // 0.03) → principled clearcoat 1, clearcoat_gloss 0.97, still an approximation.
    let cc =
        Scene::load(&PathBuf::from(DATA).join("gltf/ClearCoatTest/ClearCoatTest.glb")).unwrap();
    let e = build(&cc, &cc.cameras[0], &opts(SpectraMode::Explicit));
    assert!(!e.comparable);
    assert!(e.xml.contains("<float name=\"clearcoat\" value=\"1\"/>"));
    assert!(e
        .xml
        .contains("<float name=\"clearcoat_gloss\" value=\"0.97\"/>"));
    assert!(e
        .warnings
        .iter()
        .any(|w| w.contains("Simple_Coated") && w.contains("clearcoat_gloss")));
    // KHR_materials_sheen (ToyCar: Fabric has sheenColorFactor [1, 0, 0], roughness 0.5) →
    // principled sheen = max(sheenColorFactor) = 1, untinted, noted as an approximation.
    let car = Scene::load(&PathBuf::from(DATA).join("gltf/ToyCar/ToyCar.gltf")).unwrap();
    let e = build(&car, &car.cameras[0], &opts(SpectraMode::Explicit));
    assert!(!e.comparable);
    assert!(e.xml.contains("<float name=\"sheen\" value=\"1\"/>"));
    assert!(e.xml.contains("<float name=\"sheen_tint\" value=\"0\"/>"));
    assert!(e
        .warnings
        .iter()
        .any(|w| w.contains("Fabric") && w.contains("KHR_materials_sheen as principled")));
}

#[test]
fn spot_light_falloff_exports_as_a_projected_texture_where_the_ramp_is_seen() {
    // A spot whose cone does not cover the scene: KHR_lights_punctual's t² ramp in cos θ (Mitsuba's
    // own falloff is linear in angle) as a texture over the cutoff cone, Mitsuba's ramp off.
    let mut doc = gltf_json("tests/scenes/punctual.gltf");
    let (inner, outer) = (0.2f64, 0.4f64);
    doc["extensions"]["KHR_lights_punctual"]["lights"][0] = serde_json::json!({
        "name": "narrow-spot", "type": "spot", "intensity": 5.0,
        "spot": { "innerConeAngle": inner, "outerConeAngle": outer }
    });
    let scene = load_json(&doc, "spot.gltf");
    let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Explicit));
    assert!(e.comparable, "{:?}", e.warnings);
    // 0.4 rad = 22.918312°, as cutoff and as beam width.
    assert!(e
        .xml
        .contains("<float name=\"cutoff_angle\" value=\"22.918312\"/>"));
    assert!(e
        .xml
        .contains("<float name=\"beam_width\" value=\"22.918312\"/>"));
    let texture = e
        .textures
        .iter()
        .find(|t| t.relative_path.contains("narrow_spot-spot-falloff"))
        .expect("a falloff texture");
    assert!(e.xml.contains(&texture.relative_path));
    // Texel (i, j) is the direction (x, y, 1), x = ((2i + 1)/N − 1) tan(cutoff) (Mitsuba 3.9.1's
    // projection, measured); its value the extension's curve, written out here.
    let image = &texture.image;
    let n = image.width;
    assert_eq!(image.height, n);
    let red = image.layers[0].channel("R").unwrap();
    let coordinate = |i: usize| ((2 * i + 1) as f64 / n as f64 - 1.0) * outer.tan();
    let mut ramp = 0;
    for (i, j) in [(n / 2, n / 2), (0, 0), (n - 1, n / 2)]
        .into_iter()
        .chain((0..n / 2).step_by(7).map(|i| (i, n / 2 + 3)))
    {
        let (x, y) = (coordinate(i), coordinate(j));
        let cos_theta = 1.0 / (1.0 + x * x + y * y).sqrt();
        let t = ((cos_theta - outer.cos()) / (inner.cos() - outer.cos())).clamp(0.0, 1.0);
        let got = f64::from(red[j * n + i]);
        // Half floats: 2⁻¹¹ relative.
        assert!(
            (got - t * t).abs() <= 1e-3 * t * t + 1e-6,
            "texel ({i}, {j}): {got} vs {}",
            t * t
        );
        ramp += usize::from(t > 0.0 && t < 1.0);
    }
    assert!(ramp > 5, "only {ramp} texels on the ramp");
    // The widest cone the extension allows (outer π/2): the texture's cone stops at 89.9° (tan 90°
    // is unbounded) and is coarse near the axis, which the export says.
    doc["extensions"]["KHR_lights_punctual"]["lights"][0]["spot"] =
        serde_json::json!({ "innerConeAngle": 0.3, "outerConeAngle": std::f64::consts::FRAC_PI_2 });
    let scene = load_json(&doc, "spot.gltf");
    let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Explicit));
    assert!(
        e.xml.contains("<float name=\"cutoff_angle\" value=\"89.9"),
        "{}",
        e.xml
    );
    assert!(
        e.warnings
            .iter()
            .any(|w| w.contains("`narrow-spot`") && w.contains("coarse near the axis")),
        "{:?}",
        e.warnings
    );
    // Finite: the texels nearest the axis already look 38° off it (tan 89.9° · √2 / 1024 = 0.79),
    // past the 17° inner cone, hence the warning.
    let red = e.textures[0].image.layers[0].channel("R").unwrap();
    assert!(red.iter().all(|v| (0.0..=1.0).contains(v)));
    // A spot whose inner cone holds every vertex (the ColorChecker scene's 3°/4° D65 spot) keeps
    // Mitsuba's own spot with beam_width = the inner cone, and no texture.
    let (_, e) = export("scenes/colorchecker.gltf", SpectraMode::Explicit);
    assert!(e.comparable, "{:?}", e.warnings);
    assert!(e.textures.is_empty());
    assert!(
        e.xml.contains("<float name=\"beam_width\" value=\"3\"/>"),
        "{}",
        e.xml
    );
}

#[test]
fn diffuse_transmission_exports_as_principledthin_diff_trans_or_is_reported_left_out() {
    // KHR_materials_diffuse_transmission: a thin-walled non-metal → principledthin with
    // diff_trans = 2 × diffuseTransmissionFactor (Mitsuba's 0–2 scale); a partly metallic one →
    // principled, which has no diffuse transmission: reported as left out. Both approximations.
    let mut g = common::GltfBuilder::default();
    g.use_ext("KHR_materials_diffuse_transmission");
    for (name, metallic) in [("leaf", 0.0), ("brushed", 0.5)] {
        g.materials.push(serde_json::json!({
            "name": name,
            "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.6, 0.1, 1.0], "metallicFactor": metallic, "roughnessFactor": 0.5},
            "extensions": {"KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 0.25, "diffuseTransmissionColorFactor": [1.0, 0.9, 0.2]}}
        }));
        let m = g.materials.len() - 1;
        g.square([metallic * 4.0, 0.0, 0.0], 1.0, 1, false, m);
    }
    g.camera([0.0, 5.0, 0.0], common::LOOK_DOWN, 0.8);
    let scene = g.scene();
    let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Explicit));
    assert!(!e.comparable);
    assert!(
        e.xml.contains("<bsdf type=\"principledthin\">"),
        "{}",
        e.xml
    );
    assert_eq!(
        e.xml
            .matches("<float name=\"diff_trans\" value=\"0.5\"/>")
            .count(),
        1
    );
    assert!(e.xml.contains("<bsdf type=\"principled\">"));
    let warned = |who: &str, what: &str| {
        e.warnings
            .iter()
            .any(|w| w.contains(who) && w.contains(what))
    };
    assert!(
        warned("`leaf`", "diff_trans = 2 × diffuseTransmissionFactor"),
        "{:?}",
        e.warnings
    );
    assert!(
        warned("`brushed`", "KHR_materials_diffuse_transmission left out"),
        "{:?}",
        e.warnings
    );
}

#[test]
fn every_shared_gltf_scene_exports() {
    let models: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{DATA}gltf/models.json")).unwrap())
            .unwrap();
    let dir = std::env::temp_dir().join(format!("unweave-mitsuba-test-{}", std::process::id()));
    let mut counts = HashMap::new();
    for m in models.as_array().unwrap() {
        let file = Path::new(DATA)
            .join(m["dir"].as_str().unwrap())
            .join(m["main"].as_str().unwrap());
        let scene = Scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
        let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Explicit));
        let triangles: usize = e.meshes.iter().map(|p| parse_ply(&p.bytes).2.len()).sum();
        assert_eq!(triangles, scene.triangles.len(), "{}", file.display());
        assert!(e.xml.trim_end().ends_with("</scene>"));
        assert!(
            !e.xml.contains("NaN") && !e.xml.contains(":inf") && !e.xml.contains("=\"inf"),
            "{}",
            file.display()
        );
        let out = dir.join(m["name"].as_str().unwrap());
        let xml = write(&e, &opts(SpectraMode::Explicit), &out).unwrap();
        assert!(xml.is_file() && out.join("export.json").is_file());
        counts.insert(m["name"].as_str().unwrap().to_owned(), e.warnings.len());
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(counts.len(), 16);
}

/// sRGB decode, IEC 61966-2-1 §5.2 (written out here, independently of `scene::texture`).
fn srgb_code_to_linear(code: u8) -> f32 {
    let v = f64::from(code) / 255.0;
    (if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }) as f32
}

/// The `<texture type="bitmap" name="{name}">` element that follows `anchor` in `xml`.
fn bitmap_after<'a>(xml: &'a str, anchor: &str, name: &str) -> &'a str {
    let from = xml.find(anchor).unwrap_or_else(|| panic!("no {anchor}"));
    let head = format!("<texture type=\"bitmap\" name=\"{name}\">");
    let start = from + xml[from..].find(&head).expect("a bitmap texture");
    let end = start + xml[start..].find("</texture>").unwrap();
    &xml[start..end]
}

#[test]
fn base_color_textures_export_as_bitmaps_of_linear_texels_times_the_factor() {
    // tests/scenes/textured.gltf (tools/make_crosscheck_scenes.py): an 8×8 checker of sRGB codes
    // (200, 150, 100) / (90, 130, 170), factor 0.9, bilinear REPEAT, KHR_texture_transform scale 2;
    // a 4×4 NEAREST CLAMP_TO_EDGE texture with offset −0.25 and scale 1.5; a MIRRORED_REPEAT one.
    let (_, e) = export("tests/scenes/textured.gltf", SpectraMode::Rgb);
    assert!(e.comparable, "{:?}", e.warnings);
    // Three base colours and the glow panel's emission.
    assert_eq!(e.textures.len(), 4);
    let floor = bitmap_after(&e.xml, "`floor-checker`", "reflectance");
    assert!(floor.contains("<string name=\"filter_type\" value=\"bilinear\"/>"));
    assert!(floor.contains("<string name=\"wrap_mode\" value=\"repeat\"/>"));
    assert!(floor.contains("<matrix value=\"2 0 0 0  0 2 0 0  0 0 1 0  0 0 0 1\"/>"));
    let wall = bitmap_after(&e.xml, "`wall-tiles`", "reflectance");
    assert!(wall.contains("<string name=\"filter_type\" value=\"nearest\"/>"));
    assert!(wall.contains("<string name=\"wrap_mode\" value=\"clamp\"/>"));
    // KHR_texture_transform: u′ = 1.5 u − 0.25 (rotation 0).
    assert!(wall.contains("<matrix value=\"1.5 0 0 -0.25  0 1.5 0 -0.25  0 0 1 0  0 0 0 1\"/>"));
    let stripes = bitmap_after(&e.xml, "`box-stripes`", "reflectance");
    assert!(stripes.contains("<string name=\"wrap_mode\" value=\"mirror\"/>"));

    // The floor's image: every texel decoded to linear light and multiplied by the factor 0.9,
    // top row first as in the PNG; read back from the written file.
    let dir = std::env::temp_dir().join(format!("unweave-mitsuba-tex-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    write(&e, &opts(SpectraMode::Rgb), &dir).unwrap();
    let path = floor
        .split("name=\"filename\" value=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap();
    let image = unweave::io::read_exr(&dir.join(path)).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!((image.width, image.height), (8, 8));
    let layer = &image.layers[0];
    let channel = |c: &str| &layer.channels.iter().find(|(n, _)| n == c).unwrap().1;
    for y in 0..8 {
        for x in 0..8 {
            let code: [u8; 3] = if (x + y) % 2 == 0 {
                [200, 150, 100]
            } else {
                [90, 130, 170]
            };
            for (c, name) in ["R", "G", "B"].iter().enumerate() {
                let want = 0.9 * srgb_code_to_linear(code[c]);
                let got = channel(name)[y * 8 + x];
                assert!(
                    (got - want).abs() < 1e-6,
                    "texel ({x}, {y}) {name}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn base_color_textures_mitsuba_cannot_match_are_reported() {
    let base = gltf_json("tests/scenes/textured.gltf");
    let floor = material_index(&base, "floor-checker");
    let warnings = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut doc = base.clone();
        edit(&mut doc);
        let scene = load_json(&doc, "textured.gltf");
        let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Rgb));
        assert!(!e.comparable);
        assert!(e.xml.contains("<texture type=\"bitmap\""), "still exported");
        e.warnings.join("\n")
    };
    let w = warnings(&|d| {
        d["materials"][floor]["pbrMetallicRoughness"]["baseColorFactor"] =
            serde_json::json!([0.9, 0.5, 0.4, 1.0]);
    });
    assert!(
        w.contains("`floor-checker`: baseColorTexture: its coloured baseColorFactor"),
        "{w}"
    );
    let w = warnings(&|d| d["samplers"][0]["wrapT"] = serde_json::json!(33071));
    assert!(
        w.contains("wrap modes Repeat along u and Clamp along v"),
        "{w}"
    );
    let w = warnings(&|d| {
        d["materials"][floor]["extensions"]["UNWEAVE_spectral"]["reflectance"] =
            serde_json::json!("colorchecker:orange");
    });
    assert!(w.contains("its base colour is a spectrum"), "{w}");
    let w = warnings(&|d| {
        // TEXCOORD_1 = the same UVs; the floor's texture reads it.
        let mesh = d["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|n| n["name"] == "floor")
            .unwrap()["mesh"]
            .as_u64()
            .unwrap() as usize;
        let attrs = &mut d["meshes"][mesh]["primitives"][0]["attributes"];
        attrs["TEXCOORD_1"] = attrs["TEXCOORD_0"].clone();
        d["materials"][floor]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] =
            serde_json::json!(1);
    });
    assert!(
        w.contains("reads TEXCOORD_1 but the PLY holds TEXCOORD_0"),
        "{w}"
    );
}

#[test]
fn emissive_textures_export_inside_d65_with_their_scale() {
    // textured.gltf's glow panel: a 2×2 NEAREST texture of sRGB codes (255, 200, 120),
    // (60, 160, 255) / (120, 255, 90), (255, 90, 160) times emissiveFactor (1, 0.8, 0.6) ×
    // strength 3 cd/m². Its largest product is 3 (the first texel's red), so the image holds the
    // products / 3 and `d65`'s scale is 3.
    let (_, e) = export("tests/scenes/textured.gltf", SpectraMode::Rgb);
    assert!(e.comparable, "{:?}", e.warnings);
    let from = e.xml.find("`glow-panel`").unwrap();
    let emitter = &e.xml[from..from + e.xml[from..].find("</emitter>").unwrap()];
    assert!(
        emitter.contains("<texture type=\"d65\" name=\"radiance\">"),
        "{emitter}"
    );
    assert!(
        emitter.contains("<float name=\"scale\" value=\"3\"/>"),
        "{emitter}"
    );
    assert!(emitter.contains("<texture type=\"bitmap\" name=\"value\">"));
    assert!(emitter.contains("<string name=\"filter_type\" value=\"nearest\"/>"));
    let texture = e
        .textures
        .iter()
        .find(|t| t.relative_path.contains("glow_panel-emission"))
        .unwrap();
    let layer = &texture.image.layers[0];
    let codes: [[u8; 3]; 4] = [
        [255, 200, 120],
        [60, 160, 255],
        [120, 255, 90],
        [255, 90, 160],
    ];
    let factor = [1.0f32, 0.8, 0.6];
    for (i, code) in codes.iter().enumerate() {
        for (c, name) in ["R", "G", "B"].iter().enumerate() {
            // × strength 3, ÷ the scale 3.
            let want = factor[c] * srgb_code_to_linear(code[c]);
            let got = layer.channel(name).unwrap()[i];
            assert!(
                (got - want).abs() < 1e-6,
                "texel {i} {name}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn volume_absorption_exports_as_an_absorbing_interior_medium() {
    // tests/scenes/volume.gltf with the smooth sphere's attenuationColor made grey (0.5): its
    // uplift is flat, so σ_t = −ln 0.5 / 0.4 m = 1.733 m⁻¹ at every wavelength, albedo 0; the scene
    // then needs Mitsuba's volpath.
    let mut doc = gltf_json("tests/scenes/volume.gltf");
    let smooth = material_index(&doc, "smooth-glass");
    doc["materials"][smooth]["extensions"]["KHR_materials_volume"]["attenuationColor"] =
        serde_json::json!([0.5, 0.5, 0.5]);
    let scene = load_json(&doc, "volume.gltf");
    let e = build(&scene, &scene.cameras[0], &opts(SpectraMode::Rgb));
    assert!(e.comparable, "{:?}", e.warnings);
    assert!(e.xml.contains("<integrator type=\"volpath\">"));
    let sigma = spectrum_after(&e.xml, "`smooth-glass`", "sigma_t");
    assert!(sigma.len() > 400, "{} samples", sigma.len());
    let want = -(0.5f64.ln()) / 0.4;
    for (nm, s) in &sigma {
        assert!(
            (s / want - 1.0).abs() < 2e-3,
            "σ_t({nm} nm) = {s}, want {want}"
        );
    }
    let from = e.xml.find("`smooth-glass`").unwrap();
    let shape = &e.xml[from..from + e.xml[from..].find("</shape>").unwrap()];
    assert!(shape.contains("<medium type=\"homogeneous\" name=\"interior\">"));
    assert!(shape.contains("<rgb name=\"albedo\" value=\"0\"/>"));
    // Without volumes the integrator stays `path`.
    let (_, plain) = export("tests/scenes/dielectric.gltf", SpectraMode::Rgb);
    assert!(plain.xml.contains("<integrator type=\"path\">"));
    assert!(!plain.xml.contains("<medium"));
}

/// XML 1.0 §2.5: "--" must not occur within a comment. Mitsuba's parser tolerates it, standard
/// ones (expat, libxml2) refuse the file; the header comment had `(--spectra explicit)`.
#[test]
fn comments_are_well_formed_xml() {
    for path in [
        "scenes/cornell-box.gltf",
        "tests/scenes/many-lights.gltf",
        "scenes/laser-screen.gltf",
    ] {
        for spectra in [SpectraMode::Explicit, SpectraMode::Rgb] {
            let (_, e) = export(path, spectra);
            let mut rest = e.xml.as_str();
            while let Some(start) = rest.find("<!--") {
                let body = &rest[start + 4..];
                let end = body.find("-->").expect("every comment is closed");
                let text = &body[..end];
                assert!(
                    !text.contains("--") && !text.ends_with('-'),
                    "{path}: comment `{text}`"
                );
                rest = &body[end + 3..];
            }
        }
    }
}

/// A coarse sphere (10 × 6) with smooth vertex normals, which differ from its faces' by about
/// 25°. Emissive, it is exported with face normals (Mitsuba's area emitter emits on the side of
/// its shading normal, glTF on the side of the winding: a low-poly emitter was 3.5 % brighter in
/// unweave); a specular material with such normals is not comparable (its silhouettes differed by
/// 3–40 %), a Lambertian one is.
#[test]
fn coarse_smooth_normals_on_emitters_and_specular_surfaces() {
    let export_sphere = |material: serde_json::Value| {
        let mut g = common::GltfBuilder::default();
        g.use_ext("UNWEAVE_spectral");
        g.use_ext("KHR_materials_emissive_strength");
        g.materials.push(material);
        let m = g.materials.len() - 1;
        g.sphere([0.0, 0.0, 0.0], 1.0, 10, 6, false, m);
        g.camera([0.0, 0.0, 5.0], common::IDENTITY, 0.8);
        let mut scene = g.scene();
        // Smooth normals: the sphere's own, at every vertex.
        scene.normals = scene.positions.iter().map(|p| p.normalize()).collect();
        build(&scene, &scene.cameras[0], &opts(SpectraMode::Explicit))
    };
    let has_normals = |e: &MitsubaExport| {
        let header = String::from_utf8_lossy(&e.meshes[0].bytes[..400]).to_string();
        header.contains("property float nx")
    };
    let lamp = |albedo: f32| {
        serde_json::json!({
            "name": "lamp",
            "emissiveFactor": [1.0, 1.0, 1.0],
            "pbrMetallicRoughness": {"baseColorFactor": [albedo, albedo, albedo, 1.0]},
            "extensions": {
                "KHR_materials_emissive_strength": {"emissiveStrength": 10.0},
                "UNWEAVE_spectral": {"model": "lambertian"}
            }
        })
    };
    let black = export_sphere(lamp(0.0));
    // Without normals in the PLY, Mitsuba would compute smooth ones over the shared vertices.
    assert!(
        black
            .xml
            .contains("<boolean name=\"face_normals\" value=\"true\"/>"),
        "{}",
        black.xml
    );
    assert!(
        !has_normals(&black),
        "an emitter is exported with face normals"
    );
    assert!(black.comparable, "{:?}", black.warnings);
    let grey = export_sphere(lamp(0.5));
    assert!(!has_normals(&grey));
    assert!(!grey.comparable);
    assert!(
        grey.warnings
            .iter()
            .any(|w| w.contains("exported with face normals")),
        "{:?}",
        grey.warnings
    );
    let copper = export_sphere(serde_json::json!({
        "name": "copper",
        "pbrMetallicRoughness": {"baseColorFactor": [0.95, 0.64, 0.54, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.3}
    }));
    assert!(has_normals(&copper));
    assert!(!copper.xml.contains("face_normals"));
    assert!(!copper.comparable);
    assert!(
        copper.warnings.iter().any(|w| w.contains("`copper`")
            && w.contains("vertex normals differ from its faces by up to")),
        "{:?}",
        copper.warnings
    );
    let matte = export_sphere(serde_json::json!({
        "name": "matte",
        "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0]},
        "extensions": {"UNWEAVE_spectral": {"model": "lambertian"}}
    }));
    assert!(has_normals(&matte));
    assert!(matte.comparable, "{:?}", matte.warnings);
}
