//! Real glTF files nobody on the project wrote load and render in both modes; malformed files
//! fail with one line naming the file and the JSON path, without a panic or an output file.

mod common;

use common::*;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;
use unweave::scene::Scene;
use unweave::spectrum::carrier::{Rgb, Spectral};

fn shared(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(p)
}

#[test]
fn every_shared_model_loads_and_renders_in_both_modes() {
    let models: Value =
        serde_json::from_str(&std::fs::read_to_string(shared("gltf/models.json")).unwrap())
            .unwrap();
    let models = models.as_array().unwrap();
    assert!(models.len() >= 16);
    for m in models {
        let path = shared(m["dir"].as_str().unwrap()).join(m["main"].as_str().unwrap());
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let expected = m["triangles_scene_instanced"].as_u64().unwrap() as usize;
        assert_eq!(
            scene.stats.triangles + scene.stats.degenerate_triangles,
            expected,
            "{}",
            path.display()
        );
        let o = Options {
            res: 12,
            spp: 2,
            max_depth: 4,
            ..Options::default()
        };
        for out in [
            render_scene::<Spectral>(&scene, &o),
            render_scene::<Rgb>(&scene, &o),
        ] {
            assert!(out.rgb.iter().all(|c| c.is_finite()), "{}", path.display());
        }
    }
}

#[test]
fn punctual_lights_and_cameras_are_read() {
    let lamp = Scene::load(&shared("gltf/LightsPunctualLamp/LightsPunctualLamp.gltf")).unwrap();
    assert_eq!(lamp.lights.len(), 5);
    let car = Scene::load(&shared("gltf/ToyCar/ToyCar.gltf")).unwrap();
    assert!(car.cameras.len() >= 2, "ToyCar has several cameras");
    assert!(car.camera(Some("1")).is_ok());
    assert!(car
        .camera(Some("no such camera"))
        .unwrap_err()
        .to_string()
        .contains("available"));
}

fn write_temp(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unweave-test-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A one-triangle document as JSON, for corrupting.
fn triangle_doc() -> Value {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    g.mesh(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0, 1, 2]],
        m,
    );
    serde_json::from_str(&g.to_json()).unwrap()
}

/// Runs `unweave render` on `scene`, expects failure, returns stderr; checks no output appeared.
fn render_fails(scene: &Path) -> String {
    let out_exr = scene.with_extension("exr");
    let out = Command::new(env!("CARGO_BIN_EXE_unweave"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            out_exr.to_str().unwrap(),
            "--spp",
            "1",
            "--res",
            "4x4",
            "-q",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(
        !out.status.success(),
        "expected failure for {}",
        scene.display()
    );
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert!(!out_exr.exists(), "an output file was left behind");
    let leftovers: Vec<_> = std::fs::read_dir(scene.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(errors.len(), 1, "one error line expected: {stderr}");
    errors[0].to_string()
}

#[test]
fn invalid_json_names_file_and_line() {
    let d = temp_dir("json");
    let p = write_temp(
        &d,
        "bad.gltf",
        "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [ oops ]\n}\n",
    );
    let e = render_fails(&p);
    assert!(e.contains("bad.gltf") && e.contains("line 3"), "{e}");
}

#[test]
fn missing_bin_names_the_buffer() {
    let d = temp_dir("bin");
    let mut doc = triangle_doc();
    doc["buffers"][0]["uri"] = json!("missing.bin");
    let p = write_temp(&d, "nobin.gltf", &doc.to_string());
    let e = render_fails(&p);
    assert!(
        e.contains("nobin.gltf") && e.contains("/buffers/0") && e.contains("missing.bin"),
        "{e}"
    );
}

#[test]
fn accessor_past_its_buffer_is_refused() {
    let d = temp_dir("acc");
    let mut doc = triangle_doc();
    doc["accessors"][0]["count"] = json!(1000);
    let p = write_temp(&d, "acc.gltf", &doc.to_string());
    let e = render_fails(&p);
    assert!(
        e.contains("acc.gltf") && e.contains("/accessors/0") && e.contains("past the end"),
        "{e}"
    );
}

#[test]
fn nan_positions_are_refused() {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    g.mesh(
        &[[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0, 1, 2]],
        m,
    );
    // serde_json writes the NaN of the min/max as null; the data itself keeps the NaN.
    let mut doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    // POSITION needs min/max to pass glTF validation; give finite ones so the NaN is in the data.
    doc["accessors"][0]["min"] = json!([0.0, 0.0, 0.0]);
    doc["accessors"][0]["max"] = json!([1.0, 1.0, 0.0]);
    let d = temp_dir("nan");
    let p = write_temp(&d, "nan.gltf", &doc.to_string());
    let e = render_fails(&p);
    assert!(
        e.contains("nan.gltf") && e.contains("/accessors/0") && e.contains("not finite"),
        "{e}"
    );
}

#[test]
fn degenerate_triangles_are_skipped_and_counted() {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    g.mesh(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
        ],
        &[[0, 1, 2], [0, 1, 3], [2, 2, 2]],
        m,
    );
    let s = g.scene();
    assert_eq!(s.stats.triangles, 1);
    assert_eq!(s.stats.degenerate_triangles, 2);
    assert!(s.warnings.iter().any(|w| w.contains("2 degenerate")));
}

#[test]
fn unknown_spectrum_name_lists_neighbours() {
    let mut doc = triangle_doc();
    doc["materials"][0]["extensions"]["UNWEAVE_spectral"]["reflectance"] =
        json!("colorchecker:dark_skn");
    let d = temp_dir("spec");
    let p = write_temp(&d, "spec.gltf", &doc.to_string());
    let e = render_fails(&p);
    assert!(
        e.contains("/materials/0/extensions/UNWEAVE_spectral/reflectance")
            && e.contains("colorchecker:dark_skin"),
        "{e}"
    );
}

#[test]
fn unsupported_required_extension_is_named() {
    let mut doc = triangle_doc();
    doc["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    doc["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let d = temp_dir("ext");
    let p = write_temp(&d, "ext.gltf", &doc.to_string());
    let e = render_fails(&p);
    assert!(
        e.contains("/extensionsRequired/0") && e.contains("KHR_draco_mesh_compression"),
        "{e}"
    );
}

#[test]
fn optional_unsupported_extension_is_a_warning() {
    let mut doc = triangle_doc();
    doc["extensionsUsed"] = json!([
        "KHR_materials_volume_scatter",
        "KHR_materials_diffuse_transmission",
        "KHR_materials_anisotropy",
        "KHR_materials_clearcoat",
        "KHR_materials_sheen"
    ]);
    doc["materials"][0]["extensions"] = json!({
        "KHR_materials_volume_scatter": { "multiscatterColor": [0.5, 0.5, 0.5] },
        "KHR_materials_diffuse_transmission": { "diffuseTransmissionFactor": 0.5 },
        "KHR_materials_anisotropy": { "anisotropyStrength": 0.5 }
    });
    let d = temp_dir("optional");
    let s = Scene::load(&write_temp(&d, "optional.gltf", &doc.to_string())).unwrap();
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("`KHR_materials_volume_scatter`") && w.contains("not supported")),
        "{:?}",
        s.warnings
    );
    assert!(
        !s.warnings.iter().any(|w| w.contains("not supported")
            && (w.contains("KHR_materials_clearcoat")
                || w.contains("KHR_materials_sheen")
                || w.contains("KHR_materials_anisotropy")
                || w.contains("KHR_materials_diffuse_transmission"))),
        "{:?}",
        s.warnings
    );
}

#[test]
fn toy_car_sheen_material_is_read() {
    // ToyCar.gltf (KhronosGroup glTF-Sample-Assets), material 1 "Fabric":
    // "KHR_materials_sheen": {"sheenRoughnessFactor": 0.5, "sheenColorFactor": [1, 0, 0]}.
    let s = Scene::load(&shared("gltf/ToyCar/ToyCar.gltf")).unwrap();
    assert!(
        !s.warnings.iter().any(|w| w.contains("sheen")),
        "{:?}",
        s.warnings
    );
    let fabric = s.materials.iter().find(|m| m.name == "Fabric").unwrap();
    let sheen = fabric.sheen.as_ref().unwrap();
    assert_eq!(sheen.color, glam::Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(sheen.roughness, 0.5);
    assert!(sheen.color_texture.is_none() && sheen.roughness_texture.is_none());
    // No other material of the file has the extension.
    let with_sheen = s.materials.iter().filter(|m| m.sheen.is_some()).count();
    assert_eq!(with_sheen, 1);
}

#[test]
fn bad_sheen_values_name_the_property() {
    let p = "/materials/0/extensions/KHR_materials_sheen";
    for (ext, want) in [
        (
            json!({"sheenColorFactor": [1, 2, 0]}),
            format!("{p}/sheenColorFactor/1: 2 is outside [0, 1]"),
        ),
        (
            json!({"sheenColorFactor": 0.5}),
            format!("{p}/sheenColorFactor: expected three numbers, found 0.5"),
        ),
        (
            json!({"sheenColorFactor": [1, 1, 1], "sheenRoughnessFactor": 1.25}),
            format!("{p}/sheenRoughnessFactor: 1.25 is outside [0, 1]"),
        ),
        (
            json!({"sheenColorFactor": [1, 1, 1], "sheenColorTexture": {"index": 3}}),
            format!(
                "{p}/sheenColorTexture/index: 3 is not a texture index (the file has 0 textures)"
            ),
        ),
    ] {
        let mut doc = triangle_doc();
        doc["extensionsUsed"] = json!(["KHR_materials_sheen"]);
        doc["materials"][0]["extensions"] = json!({ "KHR_materials_sheen": ext });
        let d = temp_dir("sheen");
        let path = write_temp(&d, "sheen.gltf", &doc.to_string());
        let e = render_fails(&path);
        assert!(e.contains("sheen.gltf: ") && e.contains(&want), "{e}");
    }
}

#[test]
fn clearcoat_test_model_materials_are_read() {
    // Values from the model's own JSON (KhronosGroup glTF-Sample-Assets ClearCoatTest).
    let s = Scene::load(&shared("gltf/ClearCoatTest/ClearCoatTest.glb")).unwrap();
    assert!(
        !s.warnings.iter().any(|w| w.contains("clearcoat")),
        "{:?}",
        s.warnings
    );
    let m = |name: &str| {
        s.materials
            .iter()
            .find(|m| m.name == name)
            .unwrap_or_else(|| panic!("no material {name}"))
    };
    let simple = m("Simple_Coated").clearcoat.as_ref().unwrap();
    assert_eq!((simple.factor, simple.roughness), (1.0, 0.03));
    assert!(simple.texture.is_none() && simple.normal_texture.is_none());
    assert_eq!(
        m("Partial_Coated")
            .clearcoat
            .as_ref()
            .unwrap()
            .texture
            .as_ref()
            .unwrap()
            .texture,
        0
    );
    let rough = m("RoughVariations_Coated").clearcoat.as_ref().unwrap();
    assert_eq!(
        (
            rough.roughness,
            rough.roughness_texture.as_ref().unwrap().texture
        ),
        (1.0, 2)
    );
    let (n, scale) = m("CoatNorm_Coated")
        .clearcoat
        .as_ref()
        .unwrap()
        .normal_texture
        .as_ref()
        .unwrap();
    assert_eq!((n.texture, *scale), (5, 1.0));
    assert!(m("Simple_Base").clearcoat.is_none());
}

#[test]
fn bad_clearcoat_values_name_the_property() {
    let p = "/materials/0/extensions/KHR_materials_clearcoat";
    for (ext, want) in [
        (
            json!({"clearcoatFactor": 1.5}),
            format!("{p}/clearcoatFactor: 1.5 is outside [0, 1]"),
        ),
        (
            json!({"clearcoatFactor": 1, "clearcoatRoughnessFactor": -1}),
            format!("{p}/clearcoatRoughnessFactor: -1 is outside [0, 1]"),
        ),
        (
            json!({"clearcoatFactor": 1, "clearcoatTexture": {"index": 3}}),
            format!(
                "{p}/clearcoatTexture/index: 3 is not a texture index (the file has 0 textures)"
            ),
        ),
    ] {
        let mut doc = triangle_doc();
        doc["extensionsUsed"] = json!(["KHR_materials_clearcoat"]);
        doc["materials"][0]["extensions"] = json!({ "KHR_materials_clearcoat": ext });
        let d = temp_dir("clearcoat");
        let path = write_temp(&d, "clearcoat.gltf", &doc.to_string());
        let e = render_fails(&path);
        assert!(e.contains("clearcoat.gltf: ") && e.contains(&want), "{e}");
    }
}

#[test]
fn out_of_range_factor_names_the_property() {
    let mut doc = triangle_doc();
    doc["materials"][0]["pbrMetallicRoughness"]["roughnessFactor"] = json!(1.7);
    let d = temp_dir("range");
    let p = write_temp(&d, "range.gltf", &doc.to_string());
    let e = render_fails(&p);
    assert!(
        e.contains("/materials/0/pbrMetallicRoughness/roughnessFactor: 1.7 is outside [0, 1]"),
        "{e}"
    );
}

#[test]
fn truncated_glb_fails_cleanly() {
    let bytes = std::fs::read(shared("gltf/Box/Box.glb")).unwrap();
    let d = temp_dir("glb");
    let p = d.join("cut.glb");
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    let e = render_fails(&p);
    assert!(e.contains("cut.glb"), "{e}");
}

/// TRIANGLE_STRIP and TRIANGLE_FAN primitives (glTF 2.0 §3.7.2.1) become the same front-facing
/// triangles as the equivalent TRIANGLES list: a single-sided emitter seen from its front reads
/// its luminance in all three forms (a wrong winding would show its black back).
#[test]
fn strips_and_fans_render_like_triangle_lists() {
    let le = 321.0f32;
    // Square corners a, b, c, d counter-clockwise seen from +Y.
    let quad = [
        [-5.0, 0.0, 5.0],
        [5.0, 0.0, 5.0],
        [5.0, 0.0, -5.0],
        [-5.0, 0.0, -5.0],
    ];
    for (mode, indices) in [
        (4u32, vec![0u32, 1, 2, 0, 2, 3]),
        (5, vec![0, 1, 3, 2]),
        (6, vec![0, 1, 2, 3]),
    ] {
        let mut g = GltfBuilder::default();
        let m = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], le)), None);
        g.materials[m]["doubleSided"] = json!(false);
        g.mesh_with_mode(&quad, &indices, mode, m);
        g.camera([0.0, 3.0, 0.0], LOOK_DOWN, 0.3);
        let scene = g.scene();
        assert_eq!(scene.triangles.len(), 2, "mode {mode}");
        let out = render_scene::<Rgb>(&scene, &Options::default());
        let y = mean_luminance(&out);
        assert!((y / le as f64 - 1.0).abs() < 1e-3, "mode {mode}: {y} cd/m²");
    }
}

#[test]
fn impossible_camera_angles_are_errors() {
    let d = temp_dir("camera");
    for (field, value, pointer) in [
        ("yfov", json!(0.0), "/cameras/0/perspective/yfov"),
        ("yfov", json!(3.5), "/cameras/0/perspective/yfov"),
        (
            "aspectRatio",
            json!(-1.0),
            "/cameras/0/perspective/aspectRatio",
        ),
    ] {
        let mut doc = triangle_doc();
        let mut perspective = json!({"yfov": 0.8, "znear": 0.01});
        perspective[field] = value;
        doc["cameras"] = json!([{"type": "perspective", "perspective": perspective}]);
        doc["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!({"camera": 0, "translation": [0.2, 0.2, 2.0]}));
        doc["scenes"][0]["nodes"] = json!([0, 1]);
        let p = write_temp(&d, &format!("{field}.gltf"), &doc.to_string());
        let e = render_fails(&p);
        assert!(e.contains(pointer), "{e}");
    }
}

#[test]
fn iridescence_lamp_materials_are_read() {
    // Values from the model's own JSON (KhronosGroup glTF-Sample-Assets IridescenceLamp).
    let s = Scene::load(&shared("gltf/IridescenceLamp/IridescenceLamp.gltf")).unwrap();
    assert!(
        !s.warnings.iter().any(|w| w.contains("iridescence")),
        "{:?}",
        s.warnings
    );
    let m = |name: &str| {
        s.materials
            .iter()
            .find(|m| m.name == name)
            .unwrap_or_else(|| panic!("no material {name}"))
            .iridescence
            .clone()
            .unwrap_or_else(|| panic!("{name} has no iridescence"))
    };
    let ir = m("IridescenceLampIridescence");
    assert_eq!(
        (ir.factor, ir.ior, ir.thickness_min_nm, ir.thickness_max_nm),
        (1.0, 1.8, 485.0, 515.0)
    );
    assert_eq!(ir.thickness_texture.map(|t| t.texture), Some(2));
    let glass = m("IridescenceLampTransmissionIridescence");
    assert_eq!((glass.ior, glass.thickness_min_nm), (1.67, 395.0));
}
