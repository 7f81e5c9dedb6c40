//! `unweave compare` end to end on the chapter's laser-screen scene (issue 6, done-when 1) and
//! its bad-input errors.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn unweave() -> Command {
    Command::new(env!("CARGO_BIN_EXE_unweave"))
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unweave-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn material<'a>(report: &'a Value, space: usize, name: &str) -> &'a Value {
    report["rgb"][space]["materials"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == name)
        .unwrap_or_else(|| panic!("no material {name} in the report"))
}

#[test]
fn laser_screen_reflects_laser_light_spectrally_but_not_in_rgb() {
    let out = temp_dir("laser");
    let status = unweave()
        .args([
            "compare",
            "-q",
            "--spp",
            "256",
            "--res",
            "128x64",
            "--max-depth",
            "2",
            "-o",
        ])
        .arg(&out)
        .arg(repo("scenes/laser-screen.gltf"))
        .status()
        .unwrap();
    assert!(status.success());
    for f in ["spectral.exr", "rgb-srgb.exr", "compare.png", "report.md"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let laser = material(&report, 0, "screen under laser");
    let d65 = material(&report, 0, "screen under D65");
    let f = |m: &Value, k: &str| m[k].as_f64().unwrap();
    let spectral_ratio = f(laser, "luminance_spectral_cd_m2") / f(d65, "luminance_spectral_cd_m2");
    let rgb_ratio = f(laser, "luminance_rgb_cd_m2") / f(d65, "luminance_rgb_cd_m2");
    eprintln!("spectral laser/D65 = {spectral_ratio:.4}, rgb laser/D65 = {rgb_ratio:.4}");
    assert!(spectral_ratio >= 3.0, "spectral ratio {spectral_ratio}");
    assert!((rgb_ratio - 1.0).abs() < 0.01, "rgb ratio {rgb_ratio}");
    // Reflected fractions against the white reference strips beside each screen: the designed
    // curve reflects 82.6 % of the laser's luminance and 14.7 % of D65's (1 nm sums in
    // scenes/generate.py); the render must agree within Monte Carlo noise.
    let white_laser = material(&report, 0, "white reference under laser");
    let white_d65 = material(&report, 0, "white reference under D65");
    let frac_laser =
        f(laser, "luminance_spectral_cd_m2") / f(white_laser, "luminance_spectral_cd_m2");
    let frac_d65 = f(d65, "luminance_spectral_cd_m2") / f(white_d65, "luminance_spectral_cd_m2");
    eprintln!("reflected: laser {frac_laser:.4}, D65 {frac_d65:.4}");
    assert!((0.75..0.90).contains(&frac_laser), "{frac_laser}");
    assert!(frac_d65 < 0.20 && frac_d65 > 0.10, "{frac_d65}");
    // The reference white is stated.
    assert!(
        report["reference_white"]["luminance_cd_m2"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert!(report["reference_white_note"]
        .as_str()
        .unwrap()
        .contains("D65"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_scene_without_lights_is_a_clear_error() {
    let dir = temp_dir("nolights");
    // One quad, no lights, no emission (valid glTF 2.0).
    let mut blob = Vec::new();
    for p in [[0f32, 0., 0.], [1., 0., 0.], [1., 1., 0.]] {
        for v in p {
            blob.extend_from_slice(&v.to_le_bytes());
        }
    }
    for i in [0u32, 1, 2] {
        blob.extend_from_slice(&i.to_le_bytes());
    }
    std::fs::write(dir.join("dark.bin"), &blob).unwrap();
    let gltf = serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
        "buffers": [{"byteLength": 48, "uri": "dark.bin"}]
    });
    std::fs::write(dir.join("dark.gltf"), gltf.to_string()).unwrap();
    let out = unweave()
        .args(["compare", "-q", "--spp", "1", "--res", "4x4", "-o"])
        .arg(dir.join("out"))
        .arg(dir.join("dark.gltf"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("dark.gltf") && err.contains("no lights"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!dir.join("out").join("report.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unknown_light_override_is_a_clear_error() {
    let out = unweave()
        .args([
            "compare",
            "-q",
            "--lights",
            "D56",
            "-o",
            "/tmp/unweave-never",
        ])
        .arg(repo("scenes/colorchecker.gltf"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--lights D56") && err.contains("not a spectrum"),
        "{err}"
    );
}

/// `compare` takes the path-tracing options of `render`; the report records them, and the two
/// light-sampling strategies estimate the same material luminances (different noise only).
#[test]
fn compare_takes_the_sampling_options_of_render() {
    let run = |light_sampling: &str| -> Value {
        let out = temp_dir(&format!("compare-{light_sampling}"));
        let status = unweave()
            .args([
                "compare",
                "-q",
                "--spp",
                "64",
                "--res",
                "64x64",
                "--rr-depth",
                "3",
                "--sampler",
                "independent",
                "--threads",
                "1",
                "--light-sampling",
                light_sampling,
                "-o",
            ])
            .arg(&out)
            .arg(repo("scenes/cornell-box.gltf"))
            .status()
            .unwrap();
        assert!(status.success());
        let report =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                .unwrap();
        let _ = std::fs::remove_dir_all(&out);
        report
    };
    let area = run("area");
    let solid = run("solid-angle");
    for (report, name) in [(&area, "area"), (&solid, "solid-angle")] {
        assert_eq!(report["rr_depth"], 3);
        assert_eq!(report["sampler"], "independent");
        assert_eq!(report["light_sampling"], name);
        // The Cornell box's only light is its emissive rectangle, 14.40 cd/m² (scenes/README.md).
        assert_eq!(
            report["lights"],
            serde_json::json!(["light (emissive surface, 14.4 cd/m², RGB colour)"]),
            "{}",
            report["lights"]
        );
    }
    for wall in ["white", "green", "red"] {
        let y = |r: &Value| {
            material(r, 0, wall)["luminance_spectral_cd_m2"]
                .as_f64()
                .unwrap()
        };
        let (a, s) = (y(&area), y(&solid));
        assert!(
            (s / a - 1.0).abs() < 0.03,
            "{wall}: area {a}, solid angle {s}"
        );
    }
}
