//! Hostile input that the fuzz tests (`fuzz_*.rs`), `limits.rs` and `scene_gltf.rs` do not
//! reach, found by attacking the release binary from the shell: a closed stdout/stderr pipe,
//! glTF values outside the ranges the glTF 2.0 and KHR extension schemas give, `UNWEAVE_spectral`
//! optical constants that are not physical, and numeric arguments that made the CLI hang, waste
//! a render or write a LUT from NaN.
//!
//! Every refused input is checked for a one-line message naming the file (or argument), the JSON
//! path and what was expected; the expectations come from the specifications cited at each test.

mod common;

use common::GltfBuilder;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use unweave::scene::{Projection, Scene};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_unweave"))
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unweave-robust-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

// -- closed pipes --

/// Runs `unweave ARGS` with stdout and/or stderr on a pipe whose read end this process closes
/// right after the spawn, before the child has started up: every write to it then fails with
/// EPIPE (Rust ignores SIGPIPE). Returns the exit status.
fn run_with_closed_pipes(
    args: &[&str],
    close_stdout: bool,
    close_stderr: bool,
) -> std::process::ExitStatus {
    let pipe_or_null = |closed: bool| {
        if closed {
            Stdio::piped()
        } else {
            Stdio::null()
        }
    };
    let mut child = bin()
        .args(args)
        .stdout(pipe_or_null(close_stdout))
        .stderr(pipe_or_null(close_stderr))
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    drop(child.stderr.take());
    child.wait().unwrap()
}

#[test]
fn closed_stdout_is_not_a_panic() {
    let d = scratch("pipe");
    let metamer_dir = d.join("metamer");
    let cases: Vec<Vec<&str>> = vec![
        vec!["color", "list"],
        vec!["color", "spectrum", "colorchecker:dark_skin", "--json"],
        vec![
            "color", "convert", "--from", "srgb", "--to", "lab", "1", "0", "0",
        ],
        vec!["color", "delta-e", "50", "0", "0", "60", "0", "0"],
        vec![
            "metamer",
            "--under",
            "D65",
            "-o",
            metamer_dir.to_str().unwrap(),
        ],
    ];
    for args in cases {
        // A panic exits with 101.
        let status = run_with_closed_pipes(&args, true, false);
        assert!(status.success(), "{args:?}: {status:?}");
    }
    // The metamer files are the product: they were written although nobody read the summary.
    assert!(metamer_dir.join("metamer.json").is_file());
}

#[test]
fn closed_stderr_does_not_stop_the_work() {
    let d = scratch("stderr");
    // `color spectrum D65` warns on stderr (a reflectance above 1).
    let status = run_with_closed_pipes(&["color", "spectrum", "D65"], true, true);
    assert!(status.success(), "{status:?}");
    // A render whose messages go nowhere still writes its image.
    let exr = d.join("r.exr");
    let status = run_with_closed_pipes(
        &[
            "render",
            "--res",
            "8x8",
            "--spp",
            "1",
            "-o",
            exr.to_str().unwrap(),
        ],
        true,
        true,
    );
    assert!(status.success(), "{status:?}");
    assert!(exr.is_file());
}

// -- glTF values outside their schema ranges --

fn triangle_doc() -> Value {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    g.mesh(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0, 1, 2]],
        m,
    );
    g.light(
        json!({"type": "point", "intensity": 10.0}),
        [0.0, 0.0, 1.0],
        common::IDENTITY,
    );
    serde_json::from_str(&g.to_json()).unwrap()
}

fn load(doc: &Value) -> Result<Scene, String> {
    let bytes = serde_json::to_vec(doc).unwrap();
    std::panic::catch_unwind(|| {
        Scene::load_from_slice(&bytes, Path::new("robust.gltf"), Path::new("."))
    })
    .map_err(|_| "PANIC".to_owned())?
    .map_err(|e| e.to_string())
}

/// `edit` must make the document fail with one line containing every fragment of `expected`.
#[track_caller]
fn assert_refused(edit: impl FnOnce(&mut Value), expected: &[&str]) {
    let mut doc = triangle_doc();
    assert!(load(&doc).is_ok(), "the unedited document loads");
    edit(&mut doc);
    match load(&doc) {
        Ok(_) => panic!("accepted; expected an error with {expected:?}"),
        Err(e) => {
            assert!(e.starts_with("robust.gltf: "), "{e}");
            assert!(!e.contains('\n'), "not one line: {e}");
            for x in expected {
                assert!(e.contains(x), "expected `{x}` in: {e}");
            }
        }
    }
}

fn material_ext(doc: &mut Value, name: &str, value: Value) {
    doc["materials"][0]["extensions"][name] = value;
    doc["extensionsUsed"]
        .as_array_mut()
        .unwrap()
        .push(json!(name));
}

fn spectral(doc: &mut Value, key: &str, value: Value) {
    doc["materials"][0]["extensions"]["UNWEAVE_spectral"][key] = value;
}

/// glTF 2.0 §3.2: `asset.version` and `asset.minVersion` must name glTF 2.x; a file for another
/// major version is refused rather than read as if it were 2.0.
#[test]
fn asset_version_must_be_two() {
    assert_refused(
        |d| d["asset"]["version"] = json!("3.0"),
        &["/asset/version", "glTF 3.x is not supported", "\"3.0\""],
    );
    assert_refused(
        |d| d["asset"]["minVersion"] = json!("3.1"),
        &["/asset/minVersion", "glTF 3.x"],
    );
    assert_refused(
        |d| d["asset"]["version"] = json!(2.0),
        &["/asset/version", "version string"],
    );
    assert_refused(
        |d| d["asset"]["version"] = json!("two"),
        &["/asset/version", "version string"],
    );
    let mut doc = triangle_doc();
    doc["asset"]["version"] = json!("2.1");
    doc["asset"]["minVersion"] = json!("2.0");
    assert!(load(&doc).is_ok(), "a later 2.x minor version loads");
}

/// glTF 2.0 §5.25: a node has either `matrix` or TRS, and its rotation is a unit quaternion (a
/// zero quaternion collapsed the mesh to a point; a length-2 one scaled it by 4).
#[test]
fn node_transforms_follow_the_schema() {
    let node_of_mesh = |d: &Value| {
        d["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .position(|n| n.get("mesh").is_some())
            .unwrap()
    };
    assert_refused(
        |d| {
            let i = node_of_mesh(d);
            d["nodes"][i]["matrix"] = json!([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
            d["nodes"][i]["translation"] = json!([1, 0, 0]);
        },
        &["/nodes/", "both `matrix` and"],
    );
    for q in [
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 2.0],
        [0.1, 0.0, 0.0, 0.99],
    ] {
        assert_refused(
            |d| {
                let i = node_of_mesh(d);
                d["nodes"][i]["rotation"] = json!(q);
            },
            &["/rotation", "unit quaternion"],
        );
    }
    // Rounding in exporters (length within 10⁻³ of 1) is accepted.
    let mut doc = triangle_doc();
    let i = node_of_mesh(&doc);
    doc["nodes"][i]["rotation"] = json!([0.0, 0.6, 0.0, 0.8004]);
    assert!(load(&doc).is_ok());
}

/// glTF 2.0 §3.6.2.4: a stride smaller than the element makes elements overlap; the gltf crate
/// asserted on it (a panic, in release builds too).
#[test]
fn byte_stride_smaller_than_the_element() {
    assert_refused(
        |d| d["bufferViews"][0]["byteStride"] = json!(4),
        &[
            "/bufferViews/0/byteStride",
            "4 is smaller than the 12-byte elements",
        ],
    );
}

/// Index data is tightly packed (glTF 2.0 §3.6.2.4; the Khronos validator's
/// `MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE`): a stride on its view is named as such,
/// not reported as data past the end of the view.
#[test]
fn byte_stride_on_an_index_view() {
    assert_refused(
        |d| {
            let a = d["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize;
            let v = d["accessors"][a]["bufferView"].as_u64().unwrap() as usize;
            d["bufferViews"][v]["byteStride"] = json!(4);
        },
        &[
            "/meshes/0/primitives/0/indices",
            "defines byteStride 4",
            "indices are tightly packed",
        ],
    );
}

/// KHR_lights_punctual schema: color in [0, 1] (the intensity is the scale), range > 0.
#[test]
fn light_color_and_range_follow_the_schema() {
    let light = "/extensions/KHR_lights_punctual/lights/0";
    assert_refused(
        |d| d["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = json!([-1.0, 0.0, 0.0]),
        &[&format!("{light}/color/0"), "-1 is outside [0, 1]"],
    );
    assert_refused(
        |d| d["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = json!([1.0, 5.0, 1.0]),
        &[&format!("{light}/color/1"), "5 is outside [0, 1]"],
    );
    assert_refused(
        |d| d["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = json!(0.0),
        &[&format!("{light}/range"), "not a positive distance"],
    );
}

/// Intensities and luminances so large that the render fills with infinities are refused at
/// load (they used to render for the whole time and then fail to write, or write a black image
/// with every sample dropped).
#[test]
fn photometric_values_beyond_the_f32_headroom() {
    assert_refused(
        |d| d["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = json!(3e38),
        &[
            "/extensions/KHR_lights_punctual/lights/0/intensity",
            "exceeds the limit of 1e20",
        ],
    );
    assert_refused(
        |d| {
            d["materials"][0]["emissiveFactor"] = json!([1.0, 1.0, 1.0]);
            material_ext(
                d,
                "KHR_materials_emissive_strength",
                json!({"emissiveStrength": 1e38}),
            );
        },
        &[
            "/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength",
            "beyond the limit of 1e20",
        ],
    );
    // A bright but physical value still loads: 1e9 cd/m², the Sun's disc.
    let mut doc = triangle_doc();
    doc["materials"][0]["emissiveFactor"] = json!([1.0, 1.0, 1.0]);
    material_ext(
        &mut doc,
        "KHR_materials_emissive_strength",
        json!({"emissiveStrength": 1.6e9}),
    );
    load(&doc).unwrap();
}

/// glTF 2.0 material schema and KHR_materials_specular / _volume: alphaCutoff ≥ 0,
/// specularFactor in [0, 1], specularColorFactor ≥ 0, thicknessFactor ≥ 0,
/// attenuationDistance > 0, attenuationColor in [0, 1]; normalTexture.scale a number.
#[test]
fn material_factors_outside_their_ranges() {
    assert_refused(
        |d| {
            d["materials"][0]["alphaMode"] = json!("MASK");
            d["materials"][0]["alphaCutoff"] = json!(-1.0);
        },
        &[
            "/materials/0/alphaCutoff",
            "-1 is not a non-negative number",
        ],
    );
    let spec = "/materials/0/extensions/KHR_materials_specular";
    assert_refused(
        |d| material_ext(d, "KHR_materials_specular", json!({"specularFactor": -1.0})),
        &[&format!("{spec}/specularFactor"), "-1 is outside [0, 1]"],
    );
    assert_refused(
        |d| {
            material_ext(
                d,
                "KHR_materials_specular",
                json!({"specularColorFactor": [1.0, -2.0, 1.0]}),
            )
        },
        &[
            &format!("{spec}/specularColorFactor/1"),
            "not a non-negative number",
        ],
    );
    let vol = "/materials/0/extensions/KHR_materials_volume";
    assert_refused(
        |d| material_ext(d, "KHR_materials_volume", json!({"thicknessFactor": -1.0})),
        &[
            &format!("{vol}/thicknessFactor"),
            "-1 is not a non-negative number",
        ],
    );
    assert_refused(
        |d| {
            material_ext(
                d,
                "KHR_materials_volume",
                json!({"attenuationDistance": 0.0}),
            )
        },
        &[
            &format!("{vol}/attenuationDistance"),
            "0 is not a positive distance",
        ],
    );
    assert_refused(
        |d| {
            material_ext(
                d,
                "KHR_materials_volume",
                json!({"attenuationDistance": 1.0, "attenuationColor": [2.0, 0.5, 0.5]}),
            )
        },
        &[&format!("{vol}/attenuationColor/0"), "2 is outside [0, 1]"],
    );
    assert_refused(
        |d| {
            // 1e39 overflows f32 to infinity when the gltf crate reads it.
            d["materials"][0]["normalTexture"] = json!({"index": 0, "scale": 1e39});
            d["textures"] = json!([{"source": 0}]);
            d["images"] = json!([{"uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVR4nGNgAAAAAgABSK+kcQAAAABJRU5ErkJggg=="}]);
        },
        &[
            "/materials/0/normalTexture/scale",
            "inf is not a finite number",
        ],
    );
}

/// A conductor's complex IOR η + ik has η > 0 and k ≥ 0; η = k = 0 made the Fresnel term 0/0
/// (69 of 128 samples dropped as NaN in an 8×8, 2 spp render).
#[test]
fn conductor_constants_must_be_physical() {
    let conductor = |eta: f32, k: f32| {
        json!({"eta": {"wavelengths": [360, 830], "values": [eta, eta]},
               "k": {"wavelengths": [360, 830], "values": [k, k]}})
    };
    let p = "/materials/0/extensions/UNWEAVE_spectral/conductor";
    assert_refused(
        |d| {
            spectral(d, "model", json!("conductor"));
            spectral(d, "conductor", conductor(0.0, 0.0));
        },
        &[&format!("{p}/eta"), "η must be positive", "min 0"],
    );
    assert_refused(
        |d| {
            spectral(d, "model", json!("conductor"));
            spectral(d, "conductor", conductor(0.2, -3.0));
        },
        &[&format!("{p}/k"), "k must be non-negative", "min -3"],
    );
}

/// Dispersion formulas are checked over the whole domain like a constant IOR ([1, 10]).
/// Expected values by hand: Cauchy A + B/λ² at 360 nm with A = 1.5, B = −10 µm² is
/// 1.5 − 10/0.1296 = −75.66; Sellmeier with B₁ = −5, C₁ = 0.01 µm² at 360 nm has
/// n² = 1 − 5·0.1296/0.1196 = −4.42 (no real n); C₁ = 0.25 µm² is a pole at 500 nm.
#[test]
fn dispersion_formulas_outside_one_to_ten() {
    let p = "/materials/0/extensions/UNWEAVE_spectral/ior";
    let dielectric = |d: &mut Value, ior: Value| {
        spectral(d, "model", json!("dielectric"));
        spectral(d, "ior", ior);
    };
    assert_refused(
        |d| dielectric(d, json!({"cauchy": {"A": 1.5, "B": -10.0}})),
        &[
            &format!("{p}/cauchy"),
            "gives IOR -75.66",
            "at 360 nm",
            "expected 1–10",
        ],
    );
    assert_refused(
        |d| dielectric(d, json!({"cauchy": {"A": 0.5, "B": 0.0}})),
        &[&format!("{p}/cauchy"), "gives IOR 0.5"],
    );
    assert_refused(
        |d| {
            dielectric(
                d,
                json!({"sellmeier": {"B": [-5.0, 0.0, 0.0], "C": [0.01, 0.0, 0.0]}}),
            )
        },
        &[&format!("{p}/sellmeier"), "gives IOR NaN at 360 nm"],
    );
    assert_refused(
        |d| {
            dielectric(
                d,
                json!({"sellmeier": {"B": [1.0, 0.0, 0.0], "C": [0.25, 0.0, 0.0]}}),
            )
        },
        &[&format!("{p}/sellmeier"), "expected 1–10 over 360–830 nm"],
    );
    assert_refused(
        |d| {
            dielectric(
                d,
                json!({"cauchy": {"A": 1.5, "B": 0.004},
                       "sellmeier": {"B": [1.0, 0.0, 0.0], "C": [0.01, 0.0, 0.0]}}),
            )
        },
        &[p, "give one of `sellmeier` and `cauchy`, not both"],
    );
    // Schott N-BK7 (B = 1.03961212, 0.231792344, 1.01046945; C = 0.00600069867, 0.0200179144,
    // 103.560653 µm²; n_d = 1.5168) stays accepted.
    let mut doc = triangle_doc();
    dielectric(
        &mut doc,
        json!({"sellmeier": {"B": [1.039_612_1, 0.231_792_34, 1.010_469_4],
                             "C": [0.006_000_699, 0.020_017_914, 103.560_65]}}),
    );
    load(&doc).unwrap();
}

/// Adds camera 0 of `kind` ("perspective" or "orthographic") with its projection object, on a
/// node 3 units up +z that the scene lists.
fn add_camera(d: &mut Value, kind: &str, projection: Value) {
    d["cameras"] = json!([{"type": kind, kind: projection}]);
    d["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"camera": 0, "translation": [0, 0, 3]}));
    let last = d["nodes"].as_array().unwrap().len() - 1;
    d["scenes"][0]["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!(last));
}

/// Perspective cameras follow the schema: 0 < yfov < π, aspectRatio > 0, znear > 0 and
/// zfar > znear (the last two are unused by a path tracer but make the file invalid glTF).
#[test]
fn perspective_camera_values_follow_the_schema() {
    let with_camera = |d: &mut Value, projection: Value| add_camera(d, "perspective", projection);
    let p = "/cameras/0/perspective";
    for (perspective, at, what) in [
        (
            json!({"yfov": 0.0, "znear": 0.1}),
            "yfov",
            "between 0 and π, found 0",
        ),
        (
            json!({"yfov": 3.5, "znear": 0.1}),
            "yfov",
            "between 0 and π, found 3.5",
        ),
        (
            json!({"yfov": 0.5, "znear": 0.1, "aspectRatio": 0.0}),
            "aspectRatio",
            "positive number, found 0",
        ),
        (
            json!({"yfov": 0.5, "znear": 0.0}),
            "znear",
            "positive distance, found 0",
        ),
        (
            json!({"yfov": 0.5, "znear": -1.0}),
            "znear",
            "positive distance, found -1",
        ),
        (
            json!({"yfov": 0.5, "znear": 1.0, "zfar": 0.5}),
            "zfar",
            "greater than znear (1), found 0.5",
        ),
    ] {
        assert_refused(
            |d| with_camera(d, perspective.clone()),
            &[&format!("{p}/{at}"), what],
        );
    }
    let mut doc = triangle_doc();
    with_camera(
        &mut doc,
        json!({"yfov": 0.5, "znear": 0.01, "zfar": 100.0, "aspectRatio": 1.5}),
    );
    load(&doc).unwrap();
}

/// Orthographic cameras follow the schema (glTF 2.0 §5.14): xmag and ymag non-zero (and finite:
/// 1e39 overflows f32 to infinity), znear ≥ 0, zfar > znear; a negative magnification ("SHOULD
/// NOT") loads as its absolute value with a warning naming the JSON path.
#[test]
fn orthographic_camera_values_follow_the_schema() {
    let with_camera = |d: &mut Value, projection: Value| add_camera(d, "orthographic", projection);
    let p = "/cameras/0/orthographic";
    let ortho = |xmag: f64, ymag: f64, znear: f64, zfar: f64| json!({"xmag": xmag, "ymag": ymag, "znear": znear, "zfar": zfar});
    for (orthographic, at, what) in [
        (
            ortho(0.0, 1.0, 0.0, 10.0),
            "xmag",
            "non-zero half-extent in scene units, found 0",
        ),
        (
            ortho(1.0, 0.0, 0.0, 10.0),
            "ymag",
            "non-zero half-extent in scene units, found 0",
        ),
        (
            ortho(1e39, 1.0, 0.0, 10.0),
            "xmag",
            "finite, non-zero half-extent in scene units, found inf",
        ),
        (ortho(1.0, -1e39, 0.0, 10.0), "ymag", "found -inf"),
        (
            ortho(1.0, 1.0, -0.5, 10.0),
            "znear",
            "non-negative distance, found -0.5",
        ),
        (
            ortho(1.0, 1.0, 1e39, 1e39),
            "znear",
            "non-negative distance, found inf",
        ),
        (
            ortho(1.0, 1.0, 2.0, 2.0),
            "zfar",
            "greater than znear (2), found 2",
        ),
        (
            ortho(1.0, 1.0, 0.0, -1.0),
            "zfar",
            "greater than znear (0), found -1",
        ),
    ] {
        assert_refused(
            |d| with_camera(d, orthographic.clone()),
            &[&format!("{p}/{at}"), what],
        );
    }
    // The smallest valid camera: znear = 0 is allowed for orthographic (not for perspective).
    let mut doc = triangle_doc();
    with_camera(&mut doc, ortho(0.5, 0.25, 0.0, 0.001));
    let scene = load(&doc).unwrap();
    assert_eq!(
        scene.cameras[0].projection,
        Projection::Orthographic {
            xmag: 0.5,
            ymag: 0.25
        }
    );
    let mut doc = triangle_doc();
    with_camera(&mut doc, ortho(-2.0, 1.0, 0.0, 10.0));
    let (scene, w) = warnings_with(&doc, "/cameras/0/orthographic/xmag");
    assert_eq!(w.len(), 1, "{:?}", scene.warnings);
    assert!(
        w[0].starts_with("robust.gltf: ") && w[0].contains("-2 is negative"),
        "{}",
        w[0]
    );
    assert_eq!(
        scene.cameras[0].projection,
        Projection::Orthographic {
            xmag: 2.0,
            ymag: 1.0
        }
    );
}

/// Emission spectra give the shape of a glTF luminance: negative ones would be scaled to a
/// positive luminance and zero ones (over 360–830 nm) cannot be scaled; both are refused, for
/// materials and for lights.
#[test]
fn emission_spectra_must_be_positive_somewhere_and_negative_nowhere() {
    let p = "/materials/0/extensions/UNWEAVE_spectral/emission";
    let tab = |w: [f64; 3], v: [f64; 3]| json!({"wavelengths": w, "values": v});
    assert_refused(
        |d| spectral(d, "emission", tab([400.0, 500.0, 600.0], [1.0, -0.5, 1.0])),
        &[p, "must be non-negative over 360–830 nm", "min -0.5"],
    );
    assert_refused(
        |d| spectral(d, "emission", tab([400.0, 500.0, 600.0], [0.0, 0.0, 0.0])),
        &[p, "is zero over 360–830 nm"],
    );
    // Ultraviolet only: zero over the visible domain.
    assert_refused(
        |d| spectral(d, "emission", tab([300.0, 340.0, 350.0], [1.0, 1.0, 0.0])),
        &[p, "is zero over 360–830 nm"],
    );
    assert_refused(
        |d| {
            d["extensions"]["KHR_lights_punctual"]["lights"][0]["extensions"] = json!({
                "UNWEAVE_spectral": {"spd": tab([400.0, 500.0, 600.0], [-1.0, -1.0, -1.0])}
            });
        },
        &[
            "/extensions/KHR_lights_punctual/lights/0/extensions/UNWEAVE_spectral/spd",
            "must be non-negative",
        ],
    );
    // A narrow line inside the domain stays accepted.
    let mut doc = triangle_doc();
    spectral(
        &mut doc,
        "emission",
        tab([531.0, 532.0, 533.0], [0.0, 1.0, 0.0]),
    );
    load(&doc).unwrap();
}

/// `KHR_materials_dispersion`: `dispersion` ≥ 0 (its schema), read as 20/V_d around the
/// material's `KHR_materials_ior`. By hand: dispersion 1000 is V_d = 0.02, so at 360 nm
/// n = 1.5 + 0.5/0.02 · (523655/360² − 1.5168) = 64.59, refused above 10.
#[test]
fn khr_materials_dispersion_values() {
    let p = "/materials/0/extensions/KHR_materials_dispersion";
    assert_refused(
        |d| material_ext(d, "KHR_materials_dispersion", json!({"dispersion": -0.1})),
        &[&format!("{p}/dispersion"), "-0.1 is outside [0, ∞)"],
    );
    assert_refused(
        |d| material_ext(d, "KHR_materials_dispersion", json!({"dispersion": "high"})),
        &[&format!("{p}/dispersion"), "expected a number"],
    );
    assert_refused(
        |d| material_ext(d, "KHR_materials_dispersion", json!([0.5])),
        &[p, "expected an object"],
    );
    assert_refused(
        |d| material_ext(d, "KHR_materials_dispersion", json!({"dispersion": 1000.0})),
        &[
            &format!("{p}/dispersion"),
            "makes the IOR 64.59",
            "above 10",
        ],
    );
    let ior_of = |exts: &[(&str, Value)]| {
        let mut doc = triangle_doc();
        for (name, v) in exts {
            material_ext(&mut doc, name, v.clone());
        }
        load(&doc).unwrap().materials[0].ior.clone()
    };
    use unweave::scene::Ior;
    assert_eq!(
        ior_of(&[("KHR_materials_dispersion", json!({"dispersion": 0.5}))]),
        Ior::Abbe {
            n_d: 1.5,
            abbe: 40.0
        }
    );
    assert_eq!(
        ior_of(&[
            ("KHR_materials_ior", json!({"ior": 1.7})),
            ("KHR_materials_dispersion", json!({"dispersion": 2.0}))
        ]),
        Ior::Abbe {
            n_d: 1.7,
            abbe: 10.0
        }
    );
    // 0 (the default) is no dispersion.
    assert_eq!(
        ior_of(&[("KHR_materials_dispersion", json!({}))]),
        Ior::Constant(1.5)
    );
}

/// Non-finite texture coordinates are refused like non-finite positions (they used to render,
/// sampling the texture at an arbitrary texel).
#[test]
fn non_finite_texture_coordinates() {
    assert_refused(
        |d| {
            let mut uv = Vec::new();
            for c in [f32::NAN, 0.0, 1.0, 0.0, 0.0, 1.0] {
                uv.extend_from_slice(&c.to_le_bytes());
            }
            let uri = format!(
                "data:application/octet-stream;base64,{}",
                unweave::io::base64::encode(&uv)
            );
            d["buffers"]
                .as_array_mut()
                .unwrap()
                .push(json!({"byteLength": 24, "uri": uri}));
            let views = d["bufferViews"].as_array_mut().unwrap();
            views.push(json!({"buffer": 1, "byteLength": 24}));
            let view = views.len() - 1;
            let accessors = d["accessors"].as_array_mut().unwrap();
            accessors.push(
                json!({"bufferView": view, "componentType": 5126, "count": 3, "type": "VEC2"}),
            );
            let acc = accessors.len() - 1;
            d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(acc);
        },
        &["/accessors/2", "TEXCOORD_0 0 is not finite"],
    );
}

/// glTF 2.0 §4.4.3: a GLB starts with the magic `glTF`; a `.glb` that does not is reported as
/// such, not as "invalid JSON at line 1".
#[test]
fn glb_with_the_wrong_magic() {
    let d = scratch("magic");
    let mut bytes = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/gltf/Box/Box.glb"
    ))
    .unwrap();
    bytes[0..4].copy_from_slice(b"gltf");
    let path = d.join("box.glb");
    std::fs::write(&path, &bytes).unwrap();
    let e = Scene::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("box.glb: not a valid GLB file: starts with `gltf`, expected the magic `glTF`"),
        "{e}"
    );
    std::fs::write(&path, b"").unwrap();
    let e = Scene::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("box.glb: not a valid GLB file: the file is empty"),
        "{e}"
    );
}

// -- numeric arguments --

/// Runs `unweave ARGS`, expects failure with one `error:` line containing `expected`, and no
/// file left in `dir`.
#[track_caller]
fn assert_cli_refused(dir: &Path, args: &[&str], expected: &str) {
    let out = bin().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted {args:?}: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(
        errors[0].contains(expected),
        "expected `{expected}` in: {stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(Result::ok)
        .map(|e| e.file_name())
        .collect();
    assert!(left.is_empty(), "{args:?} left {left:?}");
}

#[test]
fn numeric_arguments_that_hung_or_wasted_a_render() {
    let d = scratch("args");
    let exr = d.join("out.exr");
    let exr = exr.to_str().unwrap();
    // 100 000 worker threads: the render never started (killed after 60 s).
    assert_cli_refused(
        &d,
        &[
            "render",
            "--threads",
            "100000",
            "--res",
            "8x8",
            "--spp",
            "1",
            "-q",
            "-o",
            exr,
        ],
        "--threads 100000: expected 0 (all cores) to 1024",
    );
    // --stats into a missing directory: the render ran, wrote its EXR, then failed.
    assert_cli_refused(
        &d,
        &[
            "render",
            "--stats",
            "/nonexistent-unweave/s.json",
            "--res",
            "8x8",
            "--spp",
            "1",
            "-q",
            "-o",
            exr,
        ],
        "/nonexistent-unweave/s.json: the output directory /nonexistent-unweave does not exist",
    );
    // --environment 1e38: the render ran, then refused to write NaN pixels.
    assert_cli_refused(
        &d,
        &["render", "--environment", "1e38", "--res", "8x8", "--spp", "1", "-q", "-o", exr],
        "--environment: expected a luminance in cd/m² (0–1e20), found 100000000000000000000000000000000000000",
    );
    // lut bake --scene-max NaN wrote a LUT.
    let cube = d.join("b.cube");
    for bad in ["nan", "0", "-1"] {
        assert_cli_refused(
            &d,
            &[
                "lut",
                "bake",
                "--size",
                "3",
                &format!("--scene-max={bad}"),
                "-o",
                cube.to_str().unwrap(),
            ],
            "--scene-max",
        );
    }
}

/// The options of converting an image (exposure, PNG bits and dither, the EXR layer) are not part
/// of the display transform that `lut bake` bakes (the bake accepted them and ignored them,
/// until it refused them by hand): clap itself refuses them on `lut bake`, while `display` and
/// `render --png` take them — each with its effect on the PNG.
#[test]
fn image_options_are_refused_by_lut_bake_and_taken_by_display_and_render() {
    let d = scratch("bake-options");
    let cube = d.join("b.cube");
    let image_options: [&[&str]; 4] = [
        &["--exposure", "ev:1"],
        &["--bits", "16"],
        &["--no-dither"],
        &["--layer", "x"],
    ];
    for option in image_options {
        let mut args = vec!["lut", "bake", "--size", "3", "-o", cube.to_str().unwrap()];
        args.extend_from_slice(option);
        assert_cli_refused(
            &d,
            &args,
            &format!("unexpected argument '{}' found", option[0]),
        );
    }
    let inputs = scratch("bake-options-in");
    let f = |name: &str| inputs.join(name).to_str().unwrap().to_owned();
    let exr = inputs.join("r.exr");
    let exr = exr.to_str().unwrap();
    let png = inputs.join("r.png");
    let png_s = png.to_str().unwrap();
    let render = ["render", "--res", "8x8", "--spp", "1", "-q", "-o", exr];
    run_ok(&render);
    // A second beauty layer for --layer: the same render's main layer copied under `beauty`.
    let mut image = unweave::io::exr::read_exr(Path::new(exr)).unwrap();
    let main = image.layer("").unwrap().clone();
    image.layers.push(unweave::io::exr::ExrLayer {
        name: "beauty".into(),
        ..main
    });
    let layered = inputs.join("layered.exr");
    unweave::io::exr::write_exr(&layered, &image).unwrap();
    let layered = layered.to_str().unwrap();

    let bits = |path: &Path| unweave::io::read_png(path).unwrap().bits;
    let codes = |path: &Path| unweave::io::read_png(path).unwrap().rgb;
    // The transform options are still the bake's: the baked LUT, applied with the image options
    // where it is used, gives the direct conversion's PNG within 1 % of full scale (the bound of
    // tests/display_pipeline.rs for a 65³ tetrahedral LUT); baked with the default tone curve
    // instead, it does not.
    let transform = [
        "--tonemap",
        "agx",
        "--gamut-map",
        "clip",
        "--display",
        "hdr10:peak=1000",
    ];
    let image_side = ["--exposure", "nits:1", "--no-dither"];
    let cube = cube.to_str().unwrap();
    let worst = |bake: &[&str]| {
        run_ok(&[&["lut", "bake", "--size", "65", "-o", cube][..], bake].concat());
        let direct = f("direct.png");
        run_ok(
            &[
                &["display", exr, "-o", &direct][..],
                &transform,
                &image_side,
            ]
            .concat(),
        );
        let baked = f("baked.png");
        let apply = [
            "display",
            exr,
            "-o",
            &baked,
            "--lut",
            cube,
            "--baked",
            "--display",
        ];
        run_ok(&[&apply[..], &["hdr10:peak=1000"], &image_side].concat());
        let (a, b) = (codes(Path::new(&direct)), codes(Path::new(&baked)));
        assert_eq!(bits(Path::new(&baked)), 16);
        a.iter()
            .zip(&b)
            .map(|(x, y)| f64::from(x.abs_diff(*y)) / 65535.0)
            .fold(0.0, f64::max)
    };
    let same = worst(&transform);
    assert!(
        same < 0.01,
        "baked differs from direct by {same} of full scale"
    );
    let other = worst(&transform[2..]);
    assert!(
        other > 0.05,
        "a bake without --tonemap agx is off by only {other}"
    );
    let display = |extra: &[&str], input: &str| {
        let mut args = vec!["display", input, "-o", png_s];
        args.extend_from_slice(extra);
        run_ok(&args)
    };
    let nits = ["--exposure", "nits:1"];
    // --bits 16: a 16-bit PNG instead of the SDR default of 8.
    display(&nits, exr);
    assert_eq!(bits(&png), 8);
    let dithered = codes(&png);
    display(&[&nits[..], &["--bits", "16"]].concat(), exr);
    assert_eq!(bits(&png), 16);
    // --no-dither: plain rounding of the signal. The undithered 16-bit codes / 257, rounded, are
    // that rounding (up to double rounding within 0.002 of a half step, which a few values may
    // hit); the TPDF dither moves a large share of the 8-bit codes one step off it.
    display(&[&nits[..], &["--bits", "16", "--no-dither"]].concat(), exr);
    let rounded: Vec<u16> = codes(&png)
        .iter()
        .map(|&c| (f64::from(c) / 257.0).round() as u16)
        .collect();
    display(&[&nits[..], &["--no-dither"]].concat(), exr);
    let plain = codes(&png);
    let off = |c: &[u16]| {
        assert!(c.iter().zip(&rounded).all(|(a, b)| a.abs_diff(*b) <= 1));
        c.iter().zip(&rounded).filter(|(a, b)| a != b).count()
    };
    let n = plain.len();
    assert!(
        off(&plain) * 50 <= n,
        "undithered: {} of {n} codes off",
        off(&plain)
    );
    assert!(
        off(&dithered) * 10 >= n,
        "dithered: only {} of {n} codes off",
        off(&dithered)
    );
    // --exposure: 1 cd/m² → 1.0, then twice that: no code value goes down and some go up.
    display(&["--exposure", "nits:0.5", "--no-dither"], exr);
    let brighter = codes(&png);
    assert!(brighter.iter().zip(&plain).all(|(b, p)| b >= p));
    assert!(brighter.iter().zip(&plain).any(|(b, p)| b > p));
    // --layer: the named layer is read; a missing one is refused, naming it.
    display(
        &[&nits[..], &["--no-dither", "--layer", "beauty"]].concat(),
        layered,
    );
    assert_eq!(codes(&png), plain);
    let out = bin()
        .args(["display", exr, "-o", png_s, "--layer", "nolayer"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("nolayer"), "{stderr}");
    // render --png takes all four.
    let mut args = render.to_vec();
    args.extend_from_slice(&[
        "--png",
        png_s,
        "--exposure",
        "ev:1",
        "--bits",
        "16",
        "--no-dither",
    ]);
    run_ok(&args);
    assert_eq!(bits(&png), 16);
    let mut args = render.to_vec();
    args.extend_from_slice(&["--png", png_s, "--layer", "nolayer"]);
    let out = bin().args(&args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("nolayer"),
        "{stderr}"
    );
}

/// The default image is 512 wide at the camera's aspect ratio; a camera so narrow that the
/// height would pass `--res`'s 16384-pixel limit (xmag/ymag = 0.01: 512 × 51200) is refused
/// before rendering, naming the camera, instead of allocating a 26-megapixel film.
#[test]
fn default_resolution_of_a_very_narrow_camera_is_refused() {
    let scenes = scratch("narrow-scene");
    let d = scratch("narrow");
    let mut doc = triangle_doc();
    doc["cameras"] = json!([{"name": "thin", "type": "orthographic",
        "orthographic": {"xmag": 0.01, "ymag": 1.0, "znear": 0.0, "zfar": 10.0}}]);
    doc["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"camera": 0, "translation": [0, 0, 3]}));
    let last = doc["nodes"].as_array().unwrap().len() - 1;
    doc["scenes"][0]["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!(last));
    let scene = scenes.join("thin.gltf");
    std::fs::write(&scene, doc.to_string()).unwrap();
    let exr = d.join("out.exr");
    assert_cli_refused(
        &d,
        &[
            "render",
            scene.to_str().unwrap(),
            "--spp",
            "1",
            "-q",
            "-o",
            exr.to_str().unwrap(),
        ],
        "camera `thin`: its aspect ratio 0.01 makes the default image 512x51200 pixels; give --res WxH",
    );
}

// -- output locations --

/// Runs `unweave ARGS` and expects success; returns standard error.
#[track_caller]
fn run_ok(args: &[&str]) -> String {
    let out = bin().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{args:?}: {stderr}");
    stderr
}

/// An output in a directory that does not exist is refused before any work, with the path and
/// the missing directory named (the commands used to do the work and then fail with only
/// "No such file or directory (os error 2)").
#[test]
fn outputs_in_a_missing_directory_are_refused_up_front() {
    let inputs = scratch("outdir-in");
    let d = scratch("outdir");
    let exr = inputs.join("r.exr");
    let exr = exr.to_str().unwrap();
    run_ok(&["render", "--res", "8x8", "--spp", "1", "-q", "-o", exr]);
    let (strip, cube) = identity_strip_and_cube(&inputs);
    let (strip, cube) = (strip.as_str(), cube.as_str());

    let missing = d.join("missing");
    let out = |name: &str| missing.join(name).to_str().unwrap().to_owned();
    let expected = |name: &str| {
        format!(
            "{}: the output directory {} does not exist",
            out(name),
            missing.display()
        )
    };
    let (png, merged, lut) = (out("a.png"), out("m.exr"), out("a.cube"));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["display", exr, "-o", &png], "a.png"),
        (vec!["merge", exr, "-o", &merged], "m.exr"),
        (vec!["lut", "identity", "-o", &png], "a.png"),
        (vec!["lut", "from-image", strip, "-o", &lut], "a.cube"),
        (vec!["lut", "bake", "--size", "3", "-o", &lut], "a.cube"),
        (
            vec!["lut", "apply", strip, "--lut", cube, "-o", &png],
            "a.png",
        ),
        (
            vec!["lut", "apply", exr, "--lut", cube, "--baked", "-o", &png],
            "a.png",
        ),
    ];
    for (args, name) in cases {
        assert_cli_refused(&d, &args, &expected(name));
    }
}

/// `merge` counts its parts in English: "1 part", "2 parts".
#[test]
fn merge_says_part_or_parts() {
    let d = scratch("plural");
    let part = |range: &str| {
        let p = d.join(format!("p{}.exr", range.replace("..", "-")));
        run_ok(&[
            "render",
            "--res",
            "4x4",
            "--seed",
            "1",
            "--sample-range",
            range,
            "-q",
            "-o",
            p.to_str().unwrap(),
        ]);
        p
    };
    let (a, b) = (part("0..1"), part("1..2"));
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let m = d.join("m.exr");
    let m = m.to_str().unwrap();
    let one = run_ok(&["merge", a, "-o", m]);
    assert!(one.contains(", 1 part (samples 0..1), 1 spp"), "{one}");
    let two = run_ok(&["merge", a, b, "-o", m]);
    assert!(
        two.contains(", 2 parts (samples 0..1, 1..2), 2 spp"),
        "{two}"
    );
}

/// An exposure whose scale is unusable (2^1e30 overflows) is refused before any work, in the
/// option syntax with its unit and the expected range — not as `Ev { stops: 1e30 }`.
#[test]
fn unusable_exposures_are_refused_in_words() {
    let inputs = scratch("exposure-in");
    let d = scratch("exposure");
    let exr = inputs.join("r.exr");
    let exr = exr.to_str().unwrap();
    run_ok(&["render", "--res", "8x8", "--spp", "1", "-q", "-o", exr]);
    let png = d.join("a.png");
    let png = png.to_str().unwrap();
    for (exposure, expected) in [
        ("ev:1e30", "gives a scale of inf per cd/m²"),
        ("ev100:-1e30", "EV100 -200.26 to 199.74"),
        (
            "camera:iso=1e300,shutter=1,aperture=1",
            "expected a scale of 2^-200 to 2^200 per cd/m²",
        ),
    ] {
        let option = format!("--exposure={exposure}");
        assert_cli_refused(&d, &["display", exr, "-o", png, &option], expected);
        let out = bin()
            .args(["display", exr, "-o", png, &option])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !stderr.contains("Ev {") && !stderr.contains("Ev100("),
            "{stderr}"
        );
    }
}

/// A failed `compare` leaves no directory behind: an unknown --camera or a bad --res is refused
/// before the output directory is created, and a failure after it (an exposure that the
/// rendered image makes unusable) removes the directory the run made.
#[test]
fn failed_compare_leaves_no_empty_directory() {
    let d = scratch("compare");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/punctual.gltf");
    // Two levels that do not exist: both are created, and both removed on failure.
    let out = d.join("new").join("cmp");
    let out_s = out.to_str().unwrap();
    let base = ["compare", scene, "-o", out_s, "--spp", "1", "-q"];
    let with = |extra: &[&'static str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        a
    };
    assert_cli_refused(
        &d,
        &with(&["--res", "8x8", "--camera", "nope"]),
        "/cameras: no camera `nope`",
    );
    assert_cli_refused(&d, &with(&["--res", "8x"]), "--res 8x: height");
    // Key 1e300 over the render's log-average luminance is a scale beyond 2^200 per cd/m²,
    // found only after the spectral render.
    assert_cli_refused(
        &d,
        &with(&["--res", "8x8", "--exposure", "auto:log-average,key=1e300"]),
        "expected a scale of 2^-200 to 2^200 per cd/m²",
    );
    // A directory that existed before the run is the user's: it stays.
    std::fs::create_dir_all(&out).unwrap();
    let e = bin()
        .args(with(&["--res", "8x8", "--camera", "nope"]))
        .output()
        .unwrap();
    assert!(!e.status.success());
    assert!(out.is_dir());
}

// -- texture coordinate sets --

const PNG_1X1: &str = "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVR4nGNgAAAAAgABSK+kcQAAAABJRU5ErkJggg==";

/// The triangle with a base colour texture whose info is `info`, optionally a TEXCOORD_0, and
/// its mesh instanced by two nodes (so a once-per-texture warning is seen to be once).
fn textured_doc(info: Value, with_texcoord_0: bool) -> Value {
    let mut d = triangle_doc();
    d["textures"] = json!([{"source": 0}]);
    d["images"] = json!([{ "uri": PNG_1X1 }]);
    d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = info;
    d["nodes"].as_array_mut().unwrap().push(json!({"mesh": 0}));
    if with_texcoord_0 {
        let uv: Vec<u8> = [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            unweave::io::base64::encode(&uv)
        );
        d["buffers"]
            .as_array_mut()
            .unwrap()
            .push(json!({"byteLength": 24, "uri": uri}));
        let views = d["bufferViews"].as_array_mut().unwrap();
        views.push(json!({"buffer": 1, "byteLength": 24}));
        let view = views.len() - 1;
        let accessors = d["accessors"].as_array_mut().unwrap();
        accessors
            .push(json!({"bufferView": view, "componentType": 5126, "count": 3, "type": "VEC2"}));
        let acc = accessors.len() - 1;
        d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(acc);
    }
    d
}

/// Loads `doc` and returns the warnings that contain `needle` (each must be one line).
fn warnings_with(doc: &Value, needle: &str) -> (Scene, Vec<String>) {
    let bytes = serde_json::to_vec(doc).unwrap();
    let scene = Scene::load_from_slice(&bytes, Path::new("robust.gltf"), Path::new(".")).unwrap();
    let found: Vec<String> = scene
        .warnings
        .iter()
        .filter(|w| w.contains(needle))
        .cloned()
        .collect();
    for w in &found {
        assert!(!w.contains('\n'), "{w}");
    }
    (scene, found)
}

/// glTF 2.0 §3.9.2 (textureInfo.texCoord, "the set index of the TEXCOORD_<n> attribute") and
/// KHR_texture_transform (its texCoord overrides): unweave reads sets 0 and 1; a higher set, or
/// a set the primitive lacks, is read from another set with a warning naming the JSON path,
/// once per texture however many primitives use it.
#[test]
fn texture_coordinate_sets_beyond_one_or_missing_are_reported() {
    let bc = "/materials/0/pbrMetallicRoughness/baseColorTexture";
    let (scene, w) = warnings_with(
        &textured_doc(json!({"index": 0, "texCoord": 3}), true),
        "is not supported",
    );
    assert_eq!(
        w,
        vec![format!(
            "robust.gltf: {bc}/texCoord: set 3 is not supported (unweave reads TEXCOORD_0 and TEXCOORD_1); using TEXCOORD_1"
        )]
    );
    assert_eq!(
        scene.materials[0]
            .base_color_texture
            .as_ref()
            .unwrap()
            .tex_coord,
        1
    );
    // ... and this primitive has no TEXCOORD_1 either.
    let (_, w) = warnings_with(
        &textured_doc(json!({"index": 0, "texCoord": 3}), true),
        "does not have",
    );
    assert_eq!(
        w,
        vec![format!(
            "robust.gltf: /meshes/0/primitives/0: {bc} reads TEXCOORD_1, which the primitive does not have; using TEXCOORD_0 (reported for the first such primitive only)"
        )]
    );
    // The KHR_texture_transform override is the path named.
    let (_, w) = warnings_with(
        &textured_doc(
            json!({"index": 0, "extensions": {"KHR_texture_transform": {"texCoord": 2}}}),
            true,
        ),
        "is not supported",
    );
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains(&format!(
            "{bc}/extensions/KHR_texture_transform/texCoord: set 2 is not supported"
        )),
        "{w:?}"
    );
    // No TEXCOORD_0 at all: the texture is read at one point.
    let (_, w) = warnings_with(&textured_doc(json!({"index": 0}), false), "does not have");
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("reads TEXCOORD_0, which the primitive does not have; the texture is sampled at UV (0, 0) everywhere"),
        "{w:?}"
    );
    // A texture on set 0 of a primitive that has it: no warning.
    let (_, w) = warnings_with(&textured_doc(json!({"index": 0}), true), "TEXCOORD");
    assert!(w.is_empty(), "{w:?}");
}

// -- GLB chunks --

/// A GLB header for `body` (glTF 2.0 §4.4.2: magic, version 2, total length).
fn glb(chunks: &[(&[u8; 4], &[u8])]) -> Vec<u8> {
    let mut body = Vec::new();
    for (ty, data) in chunks {
        let mut data = data.to_vec();
        // §4.4.3.1: chunks are 4-byte aligned; JSON is padded with spaces, others with zeros.
        let pad = if **ty == *b"JSON" { b' ' } else { 0 };
        while data.len() % 4 != 0 {
            data.push(pad);
        }
        body.extend_from_slice(&(data.len() as u32).to_le_bytes());
        body.extend_from_slice(*ty);
        body.extend_from_slice(&data);
    }
    let mut out = b"glTF".to_vec();
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(12 + body.len() as u32).to_le_bytes());
    out.extend_from_slice(&body);
    out
}

/// The (type, data) chunks of a GLB.
fn glb_chunks(bytes: &[u8]) -> Vec<([u8; 4], Vec<u8>)> {
    let mut out = Vec::new();
    let mut o = 12;
    while o + 8 <= bytes.len() {
        let n = u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as usize;
        out.push((
            bytes[o + 4..o + 8].try_into().unwrap(),
            bytes[o + 8..o + 8 + n].to_vec(),
        ));
        o += 8 + n.div_ceil(4) * 4;
    }
    out
}

/// glTF 2.0 §4.4.3.1: "Client implementations MUST ignore chunks with unknown types to enable
/// glTF extensions to reference additional chunks with new types following the first two
/// chunks." The gltf crate ignored them after a BIN chunk but failed with "unknown chunk type"
/// on one right after JSON (a GLB without BIN, or one that puts its extension chunk first).
#[test]
fn glb_chunks_of_unknown_type_are_ignored() {
    let d = scratch("chunks");
    let load_glb = |name: &str, bytes: &[u8]| {
        let path = d.join(name);
        std::fs::write(&path, bytes).unwrap();
        Scene::load(&path).map_err(|e| e.to_string())
    };
    let extra: (&[u8; 4], &[u8]) = (b"XTRA", b"twelve bytes");
    // The triangle document (buffers as data: URIs) with no BIN chunk.
    let json = serde_json::to_vec(&triangle_doc()).unwrap();
    let plain = load_glb("plain.glb", &glb(&[(b"JSON", &json)])).unwrap();
    let with_extra = load_glb("extra.glb", &glb(&[(b"JSON", &json), extra])).unwrap();
    assert_eq!(with_extra.triangles.len(), plain.triangles.len());
    assert_eq!(with_extra.triangles.len(), 1);
    // Box.glb (12 triangles, its buffer in the BIN chunk) with the unknown chunk before BIN,
    // after BIN, and both.
    let boxed = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/gltf/Box/Box.glb"
    ))
    .unwrap();
    let c = glb_chunks(&boxed);
    assert_eq!((&c[0].0, &c[1].0), (b"JSON", b"BIN\0"));
    let (j, b) = ((b"JSON", &c[0].1[..]), (b"BIN\0", &c[1].1[..]));
    for (name, chunks) in [
        ("before.glb", vec![j, extra, b]),
        ("after.glb", vec![j, b, extra]),
        ("both.glb", vec![j, extra, b, extra]),
    ] {
        let s = load_glb(name, &glb(&chunks)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.triangles.len(), 12, "{name}");
        assert_eq!(
            s.positions,
            load_glb("box.glb", &boxed).unwrap().positions,
            "{name}"
        );
    }
}

/// glTF 2.0 §4.4.3: "The start and the end of each chunk MUST be aligned to a 4-byte
/// boundary." A JSON chunk whose length is not a multiple of 4 hides the BIN chunk after it
/// (read at the padded offset, its header is garbage): said so, not "a chunk declares 1313423872
/// bytes past the end of the file". Alone in the file, it does no harm and is read.
#[test]
fn glb_json_chunk_without_padding() {
    let d = scratch("unpadded");
    let boxed = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/gltf/Box/Box.glb"
    ))
    .unwrap();
    let c = glb_chunks(&boxed);
    let mut json = String::from_utf8(c[0].1.clone())
        .unwrap()
        .trim_end()
        .to_owned();
    while json.len() % 4 != 3 {
        json.push(' ');
    }
    let raw_chunk = |ty: &[u8; 4], data: &[u8]| {
        let mut v = (data.len() as u32).to_le_bytes().to_vec();
        v.extend_from_slice(ty);
        v.extend_from_slice(data);
        v
    };
    let mut body = raw_chunk(b"JSON", json.as_bytes());
    body.extend(raw_chunk(b"BIN\0", &c[1].1));
    let mut bytes = b"glTF".to_vec();
    bytes.extend_from_slice(&2u32.to_le_bytes());
    bytes.extend_from_slice(&(12 + body.len() as u32).to_le_bytes());
    bytes.extend(body);
    let path = d.join("unpadded.glb");
    std::fs::write(&path, &bytes).unwrap();
    let e = Scene::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("unpadded.glb: not a valid GLB file: the JSON chunk is ")
            && e.contains("not a multiple of 4"),
        "{e}"
    );
    // Alone, unpadded JSON is read (the triangle document, its buffer a data: URI).
    let json = serde_json::to_string(&triangle_doc()).unwrap();
    let json = if json.len() % 4 == 0 {
        json + " "
    } else {
        json
    };
    let body = raw_chunk(b"JSON", json.as_bytes());
    let mut bytes = b"glTF".to_vec();
    bytes.extend_from_slice(&2u32.to_le_bytes());
    bytes.extend_from_slice(&(12 + body.len() as u32).to_le_bytes());
    bytes.extend(body);
    std::fs::write(&path, &bytes).unwrap();
    assert_eq!(Scene::load(&path).unwrap().triangles.len(), 1);
}

// -- values of the wrong JSON type --

/// JSON that parses but does not fit the glTF 2.0 schema (glTF 2.0 §5: `accessor.count` is an
/// integer, `node.matrix` 16 numbers, `baseColorFactor` 4 numbers) is located by its JSON
/// pointer; serde's line and column alone named a character of a one-line file
/// (`invalid type: string "three", expected u64 at line 1 column 5103`).
#[test]
fn values_of_the_wrong_type_are_located_by_json_pointer() {
    assert_refused(
        |d| d["accessors"][0]["count"] = json!("three"),
        &["robust.gltf: /accessors/0/count: ", "expected u64"],
    );
    assert_refused(
        |d| d["nodes"][0]["matrix"] = json!([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0]),
        &["robust.gltf: /nodes/0/matrix: ", "invalid length 15"],
    );
    assert_refused(
        |d| d["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = json!("red"),
        &[
            "robust.gltf: /materials/0/pbrMetallicRoughness/baseColorFactor: ",
            "invalid type: string \"red\"",
        ],
    );
    // In a pretty-printed file the line is the one holding the value, found here in the text.
    let mut doc = triangle_doc();
    doc["nodes"][0]["name"] = json!(5);
    let text = serde_json::to_string_pretty(&doc).unwrap();
    let line = 1 + text
        .lines()
        .position(|l| l.trim_start().starts_with("\"name\": 5"))
        .expect("the edited member");
    let e = Scene::load_from_slice(text.as_bytes(), Path::new("pretty.gltf"), Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("pretty.gltf: /nodes/0/name: invalid type: integer `5`, expected a string")
            && e.contains(&format!("(line {line}, column ")),
        "{e}"
    );
    // A top-level array is not a glTF document at all.
    let e = Scene::load_from_slice(b"[1, 2]", Path::new("array.gltf"), Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(e.contains("the top level must be a JSON object"), "{e}");
}

// -- outputs of the wrong kind --

/// An output whose name says another format, or that names a directory where a file belongs
/// (or a file where a directory belongs), is refused before any work: `render -o x.png` wrote
/// OpenEXR bytes into `x.png`, `lut bake -o b.png` a text .cube, and a directory gave only
/// "Is a directory (os error 21)" after the render.
#[test]
fn outputs_of_the_wrong_kind_are_refused_up_front() {
    let inputs = scratch("kind-in");
    let d = scratch("kind");
    let exr = inputs.join("r.exr");
    let exr = exr.to_str().unwrap();
    run_ok(&["render", "--res", "8x8", "--spp", "1", "-q", "-o", exr]);
    let strip = inputs.join("strip.png");
    let strip = strip.to_str().unwrap();
    run_ok(&["lut", "identity", "--size", "2", "-o", strip]);
    let out = |name: &str| d.join(name).to_str().unwrap().to_owned();
    let (png, txt, cube_png, merged_png) = (out("r.png"), out("l.txt"), out("b.png"), out("m.png"));
    let strip_exr = out("s.exr");
    let render = ["render", "--res", "8x8", "--spp", "1", "-q", "-o"];
    let with = |head: &[&'static str], tail: &str| {
        let mut a: Vec<String> = head.iter().map(|s| (*s).to_owned()).collect();
        a.push(tail.to_owned());
        a
    };
    let cases: Vec<(Vec<String>, String)> = vec![
        (
            with(&render, &png),
            format!("{png}: render writes an OpenEXR image; name the output *.exr"),
        ),
        (
            vec!["merge".into(), exr.into(), "-o".into(), merged_png.clone()],
            format!("{merged_png}: merge writes an OpenEXR image; name the output *.exr"),
        ),
        (
            with(&["lut", "identity", "--size", "2", "-o"], &strip_exr),
            format!("{strip_exr}: lut identity writes a PNG image; name the output *.png"),
        ),
        (
            with(&["lut", "bake", "--size", "3", "-o"], &cube_png),
            format!("{cube_png}: lut bake writes an Adobe .cube LUT; name the output *.cube"),
        ),
        (
            vec![
                "lut".into(),
                "from-image".into(),
                strip.into(),
                "-o".into(),
                txt.clone(),
            ],
            format!("{txt}: lut from-image writes an Adobe .cube LUT; name the output *.cube"),
        ),
        (
            with(&["figure", "photometric", "-o"], &out("no/f.svg")),
            format!(
                "{}: the output directory {} does not exist",
                out("no/f.svg"),
                out("no")
            ),
        ),
    ];
    for (args, expected) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_cli_refused(&d, &args, expected);
    }
    // A directory where the file belongs: refused before rendering, the directory untouched.
    let dir = inputs.join("a-dir.exr");
    std::fs::create_dir(&dir).unwrap();
    let dir_s = dir.to_str().unwrap();
    assert_cli_refused(
        &d,
        &with(&render, dir_s)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
        &format!("{dir_s}: is a directory; expected the name of the file to write"),
    );
    assert!(dir.is_dir() && std::fs::read_dir(&dir).unwrap().next().is_none());
    // A file where the directory belongs: named as such, and left as it was.
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/punctual.gltf");
    for (args, what) in [
        (
            vec![
                "compare", scene, "--res", "4x4", "--spp", "1", "-q", "-o", exr,
            ],
            "the renders and the report",
        ),
        (
            vec!["metamer", "--under", "D65", "--against", "A", "-o", exr],
            "the spectra and the report",
        ),
        (
            vec!["export-mitsuba", scene, "-o", exr],
            "scene.xml and meshes/",
        ),
    ] {
        let before = std::fs::read(exr).unwrap();
        assert_cli_refused(
            &d,
            &args,
            &format!("{exr}: is a file; -o names the directory to write {what} into"),
        );
        assert_eq!(
            std::fs::read(exr).unwrap(),
            before,
            "{args:?} changed the file"
        );
    }
}

// -- illuminants --

/// A spectrum that gives the shape of a light (`--environment-spectrum`, `compare --lights`,
/// `metamer --under`/`--against`, `color spectrum --illuminant`) is scaled to carry a
/// luminance, so it must be non-negative and not zero over 360–830 nm, as the glTF loader
/// requires of `UNWEAVE_spectral` emission (`emission_spectra_must_be_positive_somewhere_and_negative_nowhere`).
/// A negative one used to be rendered (15 of 64 samples dropped as invalid), and a zero one gave
/// `--environment 10` no light at all, or a failed exposure after the whole `compare` render.
#[test]
fn illuminant_spectra_that_are_negative_or_zero_are_refused() {
    let inputs = scratch("illum-in");
    let d = scratch("illum");
    let neg = inputs.join("neg.csv");
    std::fs::write(&neg, "wavelength_nm,value\n400,-0.5\n500,1\n").unwrap();
    let zero = inputs.join("zero.csv");
    std::fs::write(&zero, "wavelength_nm,value\n400,0\n500,0\n").unwrap();
    let (neg, zero) = (neg.to_str().unwrap(), zero.to_str().unwrap());
    let negative = "an emission spectrum must be non-negative over 360–830 nm (min -0.5)";
    let dark = "the emission spectrum is zero over 360–830 nm";
    let exr = d.join("e.exr");
    let exr = exr.to_str().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/punctual.gltf");
    let cmp = d.join("cmp");
    let met = d.join("met");
    let (cmp, met) = (cmp.to_str().unwrap(), met.to_str().unwrap());
    for (csv, expected) in [(neg, negative), (zero, dark)] {
        let env = [
            "render",
            "--res",
            "4x4",
            "--spp",
            "1",
            "-q",
            "--environment",
            "10",
        ];
        let mut args = env.to_vec();
        args.extend(["--environment-spectrum", csv, "-o", exr]);
        assert_cli_refused(
            &d,
            &args,
            &format!("--environment-spectrum {csv}: {expected}"),
        );
        assert_cli_refused(
            &d,
            &[
                "compare", scene, "--res", "4x4", "--spp", "1", "-q", "--lights", csv, "-o", cmp,
            ],
            &format!("--lights {csv}: `{csv}` cannot be an illuminant: {expected}"),
        );
        assert_cli_refused(
            &d,
            &["metamer", "--under", csv, "-o", met],
            &format!("--under {csv}: `{csv}` cannot be an illuminant: {expected}"),
        );
        assert_cli_refused(
            &d,
            &["metamer", "--under", "D65", "--against", csv, "-o", met],
            &format!("--against {csv}: `{csv}` cannot be an illuminant: {expected}"),
        );
    }
    assert_cli_refused(
        &d,
        &[
            "color",
            "spectrum",
            "colorchecker:dark_skin",
            "--illuminant",
            neg,
        ],
        &format!("--illuminant `{neg}`: {negative}"),
    );
}

// -- negative numbers --

/// A negative number given to an option that takes a number reaches the option's own range
/// check; clap used to read it as an unknown flag (`unexpected argument '-1' found`).
#[test]
fn negative_numbers_reach_the_range_checks() {
    let d = scratch("negative");
    let exr = d.join("n.exr");
    let exr = exr.to_str().unwrap();
    let base = ["render", "-q", "-o", exr];
    for (extra, expected) in [
        (
            ["--environment", "-1"],
            "--environment: expected a luminance in cd/m² (0–1e20), found -1",
        ),
        (
            ["--checkpoint", "-1"],
            "--checkpoint -1: expected a positive number of seconds",
        ),
        (
            ["--res", "-5x5"],
            "--res -5x5: width `-5` is not a whole number",
        ),
        (["--spp", "-1"], "invalid value '-1' for '--spp <SPP>'"),
    ] {
        let mut args = base.to_vec();
        args.extend(extra);
        // A small frame for the options that do not set it (the checks come before rendering).
        for (flag, value) in [("--res", "4x4"), ("--spp", "1")] {
            if extra[0] != flag {
                args.extend([flag, value]);
            }
        }
        assert_cli_refused(&d, &args, expected);
    }
}

/// `color convert` refuses a result that is not finite (CIELAB L* = 1e300 overflows XYZ)
/// instead of printing `NaN NaN NaN` with exit status 0.
#[test]
fn colour_conversion_without_a_finite_result_is_refused() {
    let d = scratch("convert");
    assert_cli_refused(
        &d,
        &[
            "color", "convert", "--from", "lab", "--to", "srgb", "1e300", "1", "1",
        ],
        "1e300 1.0 1.0 in lab has no finite value in srgb",
    );
}

/// A run that fails leaves the files it would have replaced as they were (outputs are written to
/// a temporary name and renamed); a `--png` preview that fails after the render says that the
/// EXR is written, and names the preview, not the EXR, as what failed.
#[test]
fn existing_outputs_survive_a_failed_run() {
    let d = scratch("keep");
    let exr = d.join("keep.exr");
    let png = d.join("keep.png");
    let (exr_s, png_s) = (exr.to_str().unwrap(), png.to_str().unwrap());
    run_ok(&["render", "--res", "8x8", "--spp", "1", "-q", "-o", exr_s]);
    std::fs::write(&png, b"the user's picture").unwrap();
    let before = std::fs::read(&exr).unwrap();
    let scene = d.join("broken.gltf");
    std::fs::write(
        &scene,
        br#"{"asset": {"version": "2.0"}, "nodes": [{"mesh": 7}]}"#,
    )
    .unwrap();
    let out = bin()
        .args(["render", scene.to_str().unwrap(), "-q", "-o", exr_s])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert_eq!(
        std::fs::read(&exr).unwrap(),
        before,
        "the failed render replaced the EXR"
    );
    let out = bin()
        .args([
            "render", "--res", "8x8", "--spp", "2", "-q", "-o", exr_s, "--png", png_s,
        ])
        .arg("--exposure=auto:log-average,key=1e300")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains(&format!(
            "error: {png_s}: no preview written ({exr_s} is written and complete): "
        )),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&png).unwrap(), b"the user's picture");
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// An index past the end names the array's length in English: "(1 entry)", "(2 entries)".
#[test]
fn index_errors_count_entries_in_english() {
    assert_refused(
        |d| d["meshes"][0]["primitives"][0]["material"] = json!(5),
        &["/meshes/0/primitives/0/material: 5 is not an index into `materials` (1 entry)"],
    );
    assert_refused(
        |d| {
            let m = d["materials"][0].clone();
            d["materials"].as_array_mut().unwrap().push(m);
            d["meshes"][0]["primitives"][0]["material"] = json!(5);
        },
        &["5 is not an index into `materials` (2 entries)"],
    );
}

// -- flags that mean the same on every subcommand --

/// `-q/--quiet` prints nothing but errors and warnings on every subcommand that reports what it
/// wrote on standard error (it was on render, compare and merge only); without it the report
/// names the file written.
#[test]
fn quiet_silences_the_status_lines_of_every_command_that_prints_them() {
    let d = scratch("quiet");
    let f = |name: &str| d.join(name).to_str().unwrap().to_owned();
    let exr = f("r.exr");
    run_ok(&["render", "--res", "8x8", "--spp", "1", "-q", "-o", &exr]);
    let cornell = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cornell-box.gltf");
    let (png, strip, from, cube, applied, svg, mitsuba) = (
        f("d.png"),
        f("strip.png"),
        f("from.cube"),
        f("b.cube"),
        f("applied.png"),
        f("cmfs.svg"),
        f("mitsuba"),
    );
    let commands: Vec<(Vec<&str>, &str)> = vec![
        (vec!["display", &exr, "-o", &png], &png),
        (vec!["lut", "identity", "--size", "2", "-o", &strip], &strip),
        (vec!["lut", "from-image", &strip, "-o", &from], &from),
        (vec!["lut", "bake", "--size", "3", "-o", &cube], &cube),
        (
            vec!["lut", "apply", &exr, "--lut", &cube, "-o", &applied],
            &applied,
        ),
        (vec!["figure", "xyz-cmfs", "-o", &svg], &svg),
        (
            vec![
                "export-mitsuba",
                cornell,
                "--res",
                "8x8",
                "--spp",
                "1",
                "-o",
                &mitsuba,
            ],
            &mitsuba,
        ),
    ];
    for (args, written) in &commands {
        let stderr = run_ok(args);
        assert!(stderr.contains(written), "{args:?}: {stderr}");
        for quiet in ["-q", "--quiet"] {
            // Removed first, so that the file being there again proves the quiet run wrote it.
            let path = Path::new(written);
            if path.is_dir() {
                std::fs::remove_dir_all(path).unwrap();
            } else {
                std::fs::remove_file(path).unwrap();
            }
            let mut quiet_args = args.clone();
            quiet_args.push(quiet);
            let stderr = run_ok(&quiet_args);
            assert_eq!(stderr, "", "{quiet_args:?}");
            assert!(path.exists(), "{quiet_args:?} wrote nothing");
        }
    }
    // `lut -q bake` as well as `lut bake -q`; errors still print.
    run_ok(&["lut", "-q", "bake", "--size", "3", "-o", &cube]);
    assert_cli_refused(
        &scratch("quiet-error"),
        &["lut", "bake", "-q", "--size", "1", "-o", &f("never.cube")],
        "--size 1: expected 2..=256",
    );
}

/// `metamer --seed` and `render --seed` are both the seed of a deterministic pseudo-random
/// process, and both default to 0 (metamer's was 1). The documented command
/// (`unweave metamer --under D65 --against A,F11`, docs/metamerism.md and scenes/README.md)
/// reproduces the committed scenes/metamers.gltf and scenes/spectra/metamer-*.csv byte for byte
/// with the default seed, and another seed gives another metamer.
#[test]
fn metamer_seed_defaults_to_zero_like_render_and_reproduces_the_committed_scene() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let d = scratch("metamer-seed");
    let run = |tag: &str, extra: &[&str]| {
        let out = d.join(tag);
        let mut args = vec!["metamer", "--under", "D65", "--against", "A,F11", "-o"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        let status = bin().args(&args).stdout(Stdio::null()).status().unwrap();
        assert!(status.success(), "{args:?}");
        out
    };
    let read = |p: PathBuf| std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
    let default = run("default", &[]);
    let zero = run("zero", &["--seed", "0"]);
    let one = run("one", &["--seed", "1"]);
    for file in [
        "spectra/metamer-1.csv",
        "spectra/metamer-2.csv",
        "metamers.gltf",
    ] {
        let committed = read(repo.join("scenes").join(file));
        assert_eq!(read(default.join(file)), committed, "{file}");
        assert_eq!(read(zero.join(file)), committed, "{file}");
    }
    assert!(read(default.join("spectra/metamer-2.csv")).contains("--seed 0`"));
    // The seed matters: seed 1 finds another black (the curve's data lines differ).
    let data = |p: PathBuf| -> Vec<String> {
        read(p)
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(str::to_owned)
            .collect()
    };
    assert_ne!(
        data(one.join("spectra/metamer-2.csv")),
        data(default.join("spectra/metamer-2.csv"))
    );
    // render's default seed is 0 as well (the EXR header records it).
    let exr = d.join("r.exr");
    run_ok(&[
        "render",
        "--res",
        "8x8",
        "--spp",
        "1",
        "-q",
        "-o",
        exr.to_str().unwrap(),
    ]);
    let image = unweave::io::read_exr(&exr).unwrap();
    match image.attributes.iter().find(|(k, _)| k == "unweave:seed") {
        Some((_, unweave::io::AttributeValue::Text(s))) => assert_eq!(s, "0"),
        other => panic!("unweave:seed: {other:?}"),
    }
}

/// `lut apply` to a PNG maps code values through the LUT and nothing else: display options that
/// only an EXR conversion uses are refused by name, not silently ignored, and the plain
/// application still works.
#[test]
fn lut_apply_to_a_png_refuses_the_options_it_would_ignore() {
    let (strip, cube) = identity_strip_and_cube(&scratch("png-apply-in"));
    let (strip, cube) = (strip.as_str(), cube.as_str());
    let d = scratch("png-apply");
    let png = d.join("a.png");
    let png = png.to_str().unwrap();
    for (option, value) in [
        ("--exposure", Some("ev:1")),
        ("--bits", Some("16")),
        ("--no-dither", None),
        ("--layer", Some("albedo")),
        ("--tonemap", Some("agx")),
        ("--gamut-map", Some("clip")),
        ("--display", Some("hdr10")),
    ] {
        let mut args = vec!["lut", "apply", strip, "--lut", cube, "-o", png, option];
        args.extend(value);
        assert_cli_refused(&d, &args, &format!("{option} apply to an EXR input"));
    }
    run_ok(&["lut", "apply", strip, "--lut", cube, "-o", png]);
    assert!(std::path::Path::new(png).exists());
}

/// A 2³ identity strip PNG and a default 3³ baked `.cube` in `dir`, made by the CLI.
fn identity_strip_and_cube(dir: &Path) -> (String, String) {
    let strip = dir.join("strip.png").to_str().unwrap().to_owned();
    run_ok(&["lut", "identity", "--size", "2", "-o", &strip]);
    let cube = dir.join("b.cube").to_str().unwrap().to_owned();
    run_ok(&["lut", "bake", "--size", "3", "-o", &cube]);
    (strip, cube)
}

/// The structure rules of glTF 2.0 that the `gltf` crate does not check (or panics on), each
/// refused with its JSON path: §5.12 a camera has exactly the projection its `type` names;
/// §5.24 a mesh has at least one primitive of topology 0–6; §5.1 an accessor has count ≥ 1 and
/// is aligned to its component size in its view and its buffer; §5.11 a view lies inside its
/// buffer's byteLength with a byteStride of 4–252 in steps of 4; §3.5.2 a scene lists distinct
/// root nodes; §5.2 minVersion is not above what the reader supports; KHR_lights_punctual
/// outerConeAngle > 0.
#[test]
fn document_structure_follows_the_specification() {
    let set_camera = |d: &mut Value, cam: Value| {
        add_camera(d, "perspective", json!({"yfov": 0.5, "znear": 0.1}));
        d["cameras"][0] = cam;
    };
    let persp = json!({"yfov": 0.5, "znear": 0.1});
    let ortho = json!({"xmag": 1.0, "ymag": 1.0, "znear": 0.1, "zfar": 10.0});
    assert_refused(
        |d| set_camera(d, json!({"type": "orthographic", "perspective": persp})),
        &[
            "/cameras/0",
            "type \"orthographic\" needs a `orthographic` object",
        ],
    );
    assert_refused(
        |d| set_camera(d, json!({"type": "perspective", "orthographic": ortho})),
        &["/cameras/0", "needs a `perspective` object"],
    );
    assert_refused(
        |d| {
            set_camera(
                d,
                json!({"type": "perspective", "perspective": persp, "orthographic": ortho}),
            )
        },
        &["/cameras/0/orthographic", "must not also have"],
    );
    assert_refused(
        |d| set_camera(d, json!({"type": "fisheye", "perspective": persp})),
        &[
            "/cameras/0/type",
            "\"perspective\" or \"orthographic\"",
            "\"fisheye\"",
        ],
    );
    assert_refused(
        |d| d["meshes"][0]["primitives"] = json!([]),
        &["/meshes/0/primitives", "at least one primitive"],
    );
    assert_refused(
        |d| d["meshes"][0]["primitives"][0]["mode"] = json!(7),
        &["/meshes/0/primitives/0/mode", "0–6", "found 7"],
    );
    let position = |d: &Value| {
        d["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
            .as_u64()
            .unwrap() as usize
    };
    assert_refused(
        |d| {
            let a = position(d);
            d["accessors"][a]["byteOffset"] = json!(2);
        },
        &["/byteOffset", "multiples of its 4-byte component"],
    );
    assert_refused(
        |d| {
            let a = position(d);
            d["accessors"][a]["count"] = json!(0);
        },
        &["/count", "at least 1, found 0"],
    );
    assert_refused(
        |d| d["buffers"][0]["byteLength"] = json!(4),
        &[
            "/bufferViews/",
            "past the end of its buffer (buffer 0, byteLength 4)",
        ],
    );
    for stride in [2, 6, 256] {
        assert_refused(
            |d| d["bufferViews"][0]["byteStride"] = json!(stride),
            &[
                "/bufferViews/0/byteStride",
                "multiple of 4 from 4 to 252",
                &format!("found {stride}"),
            ],
        );
    }
    assert_refused(
        |d| {
            let first = d["scenes"][0]["nodes"][0].clone();
            d["scenes"][0]["nodes"].as_array_mut().unwrap().push(first);
        },
        &["/scenes/0/nodes/", "listed twice"],
    );
    assert_refused(
        |d| {
            let n = d["nodes"].as_array().unwrap().len();
            d["nodes"]
                .as_array_mut()
                .unwrap()
                .push(json!({"children": [0]}));
            d["scenes"][0]["nodes"]
                .as_array_mut()
                .unwrap()
                .push(json!(n));
        },
        &[
            "/scenes/0/nodes/0",
            "child of another node",
            "root nodes only",
        ],
    );
    assert_refused(
        |d| d["asset"]["minVersion"] = json!("2.1"),
        &["/asset/minVersion", "needs glTF 2.1"],
    );
    assert_refused(
        |d| {
            let lights = &mut d["extensions"]["KHR_lights_punctual"]["lights"];
            lights[0] = json!({"type": "spot", "intensity": 10.0, "spot": {"innerConeAngle": 0.0, "outerConeAngle": 0.0}});
        },
        &["/extensions/KHR_lights_punctual/lights/0/spot", "outer > 0"],
    );
    // Paths name extensions as files spell them, not as the `gltf` crate's fields.
    assert_refused(
        |d| {
            d["extensions"]["KHR_lights_punctual"]["lights"][0] =
                json!({"type": "spot", "intensity": 1.0})
        },
        &[
            "/extensions/KHR_lights_punctual/lights/0/spot",
            "needs a `spot` object",
        ],
    );
    assert_refused(
        |d| {
            d["buffers"][0].as_object_mut().unwrap().remove("uri");
        },
        &["/buffers/0/uri", "a .gltf buffer needs a `uri`"],
    );
    // A hard-edged spot (inner = outer, as Blender writes a spot with blend 0) loads.
    let mut doc = triangle_doc();
    doc["extensions"]["KHR_lights_punctual"]["lights"][0] = json!({"type": "spot", "intensity": 10.0, "spot": {"innerConeAngle": 0.5, "outerConeAngle": 0.5}});
    assert!(load(&doc).is_ok());
}

/// glTF 2.0 §3.2: JSON without a byte-order mark; §4.4.3: one JSON chunk, at most one BIN chunk.
#[test]
fn byte_order_mark_and_duplicate_glb_chunks() {
    let json = serde_json::to_vec(&triangle_doc()).unwrap();
    let load_bytes = |bytes: &[u8], name: &str| {
        Scene::load_from_slice(bytes, Path::new(name), Path::new("."))
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(&json);
    let e = load_bytes(&bom, "bom.gltf").unwrap_err();
    assert!(
        e.contains("bom.gltf") && e.contains("byte-order mark"),
        "{e}"
    );
    assert!(load_bytes(&glb(&[(b"JSON", &json)]), "one.glb").is_ok());
    let e = load_bytes(&glb(&[(b"JSON", &json), (b"JSON", &json)]), "two.glb").unwrap_err();
    assert!(
        e.contains("two.glb") && e.contains("a second JSON chunk"),
        "{e}"
    );
    let e = load_bytes(
        &glb(&[(b"JSON", &json), (b"BIN\0", &[0; 8]), (b"BIN\0", &[0; 8])]),
        "bins.glb",
    )
    .unwrap_err();
    assert!(e.contains("a second BIN chunk"), "{e}");
}

/// An output never replaces an input or another output (the scene, the EXR, the --png preview
/// and the --stats JSON of one render; the input, output and LUT of `display` and `lut apply`),
/// whatever spelling of the path names it; and inputs that never end (/dev/zero) are refused
/// instead of read until memory runs out.
#[test]
fn outputs_never_overwrite_inputs_and_reads_are_bounded() {
    let d = scratch("same-file");
    let scene = d.join("s.gltf");
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/punctual.gltf"),
        &scene,
    )
    .unwrap();
    let original = std::fs::read(&scene).unwrap();
    let s = scene.to_str().unwrap();
    let exr = d.join("r.exr");
    let exr = exr.to_str().unwrap();
    let dotted = format!("{}/./s.gltf", d.display());
    let base = ["render", s, "--res", "4x4", "--spp", "1", "-q"];
    let run = |extra: &[&str]| {
        let out = bin().args(base).args(extra).output().unwrap();
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    for (extra, says) in [
        (
            vec!["-o", exr, "--stats", &dotted],
            "the scene and --stats are the same file",
        ),
        (
            vec!["-o", exr, "--stats", exr],
            "-o and --stats are the same file",
        ),
        (
            vec!["-o", exr, "--png", "x.png", "--stats", "./x.png"],
            "--png and --stats are the same file",
        ),
    ] {
        let (ok, stderr) = run(&extra);
        assert!(
            !ok && stderr.lines().count() == 1 && stderr.contains(says),
            "{extra:?}: {stderr}"
        );
    }
    assert_eq!(
        std::fs::read(&scene).unwrap(),
        original,
        "the scene is intact"
    );
    assert!(!Path::new(exr).exists());
    if Path::new("/dev/zero").exists() {
        let out = bin()
            .args(["render", "/dev/zero", "-o", exr])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success()
                && stderr.contains("/dev/zero: cannot read the scene: not a regular file"),
            "{stderr}"
        );
        let mut doc = triangle_doc();
        doc["buffers"][0]["uri"] = json!("/dev/zero");
        let e = load(&doc).unwrap_err();
        assert!(
            e.contains("/buffers/0/uri: cannot read `/dev/zero`: not a regular file"),
            "{e}"
        );
    }
}

/// Usage errors are one line naming the argument, with clap's possible values or tip folded in
/// and the --help that explains it; a --sample-range beyond the largest --spp and a --png the
/// preview cannot write are refused before the render.
#[test]
fn usage_errors_are_one_line_and_checked_before_the_render() {
    let d = scratch("usage");
    let exr = d.join("r.exr");
    let exr = exr.to_str().unwrap();
    for (args, says) in [
        (vec!["render", "--mode", "foo"], "invalid value 'foo' for '--mode <MODE>'; [possible values: spectral, rgb] (see `unweave render --help`)"),
        (vec!["rendr"], "unrecognized subcommand 'rendr'; tip: a similar subcommand exists: 'render' (see `unweave --help`)"),
        (vec!["color", "convert", "--from", "srgb", "--to", "lab", "1", "2"], "(see `unweave color convert --help`)"),
        (vec!["lut", "apply"], "the following required arguments were not provided: --output"),
    ] {
        let out = bin().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains(says), "{args:?}: {stderr}");
    }
    let render = ["render", "--res", "4x4", "-q", "-o", exr];
    for (extra, says) in [
        (
            vec!["--sample-range", "4294967296..4294967297"],
            "END must be at most 16777216",
        ),
        (
            vec!["--spp", "1", "--png", "x.exr2"],
            "name the output *.png",
        ),
        (
            vec!["--spp", "1", "--png", "x.png", "--bits", "3"],
            "--bits 3: expected 8 or 16",
        ),
    ] {
        assert_cli_refused(&d, &[&render[..], &extra[..]].concat(), says);
    }
}

/// Inputs that rendered black without a word: a camera or an aimed light on a node whose world
/// transform collapses (scale 0; a camera has no orientation, a spot or directional light no
/// direction), and EXR headers whose `whiteLuminance` or `chromaticities` are no calibration.
#[test]
fn degenerate_transforms_and_exr_calibration_are_refused() {
    let light_node = |d: &Value| {
        d["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .position(|n| n.pointer("/extensions/KHR_lights_punctual").is_some())
            .unwrap()
    };
    for light in [
        json!({"type": "directional", "intensity": 2.0}),
        json!({"type": "spot", "intensity": 2.0, "spot": {"outerConeAngle": 0.5}}),
    ] {
        assert_refused(
            |d| {
                d["extensions"]["KHR_lights_punctual"]["lights"][0] = light;
                let n = light_node(d);
                d["nodes"][n]["scale"] = json!([0.0, 0.0, 0.0]);
            },
            &["/nodes/", "collapses its −Z axis", "no direction"],
        );
    }
    // A point light has no direction to lose; a tiny scale keeps a direction (found in f64).
    let mut doc = triangle_doc();
    let n = light_node(&doc);
    doc["nodes"][n]["scale"] = json!([0.0, 0.0, 0.0]);
    assert!(load(&doc).is_ok());
    doc["extensions"]["KHR_lights_punctual"]["lights"][0] =
        json!({"type": "directional", "intensity": 2.0});
    doc["nodes"][n]["scale"] = json!([1e-30, 1e-30, 1e-30]);
    assert!(load(&doc).is_ok());
    for scale in [[0.0, 0.0, 0.0], [0.0, 1.0, 1.0]] {
        assert_refused(
            |d| {
                add_camera(d, "perspective", json!({"yfov": 0.5, "znear": 0.1}));
                let last = d["nodes"].as_array().unwrap().len() - 1;
                d["nodes"][last]["scale"] = json!(scale);
            },
            &["/nodes/", "camera's world transform is singular"],
        );
    }
    // A valid EXR whose header values are then overwritten in place (the writer refuses to
    // write them): `name\0type\0`, a 4-byte size, then the value.
    let dir = scratch("calibration");
    let good = dir.join("good.exr");
    let srgb = unweave::color::RgbSpace::srgb();
    unweave::io::write_exr(
        &good,
        &unweave::io::ExrImage::rgb(2, 2, srgb, |_| [0.5, 0.2, 0.1]),
    )
    .unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let patched = |attribute: &[u8], value: &[f32]| {
        let at = bytes
            .windows(attribute.len())
            .position(|w| w == attribute)
            .unwrap()
            + attribute.len()
            + 4;
        let mut b = bytes.clone();
        for (k, v) in value.iter().enumerate() {
            b[at + 4 * k..at + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
        b
    };
    let white: &[u8] = b"whiteLuminance\0float\0";
    let chroma: &[u8] = b"chromaticities\0chromaticities\0";
    for (name, file, says) in [
        (
            "w0.exr",
            patched(white, &[0.0]),
            "attribute whiteLuminance is 0; expected a positive number",
        ),
        (
            "wnan.exr",
            patched(white, &[f32::NAN]),
            "attribute whiteLuminance is NaN",
        ),
        (
            "flat.exr",
            patched(chroma, &[0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3127, 0.329]),
            "is not an RGB space",
        ),
        (
            "nan.exr",
            patched(chroma, &[f32::NAN; 8]),
            "is not an RGB space",
        ),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, file).unwrap();
        let out_dir = scratch(&format!("calibration-out-{name}"));
        let png = out_dir.join("o.png");
        assert_cli_refused(
            &out_dir,
            &[
                "display",
                path.to_str().unwrap(),
                "-o",
                png.to_str().unwrap(),
            ],
            says,
        );
    }
    // The unpatched file displays.
    let out_dir = scratch("calibration-out-good");
    run_ok(&[
        "display",
        good.to_str().unwrap(),
        "-o",
        out_dir.join("o.png").to_str().unwrap(),
    ]);
}

/// `color`: an xyY with y = 0 but Y ≠ 0 has no XYZ, and a ΔE that overflows f64 is no answer;
/// both are refused instead of printed as black or NaN.
#[test]
fn colour_values_without_an_answer_are_refused() {
    let d = scratch("no-answer");
    assert_cli_refused(
        &d,
        &[
            "color", "convert", "--from", "xyy", "--to", "srgb", "0.2", "0", "0.5",
        ],
        "y = 0 with Y ≠ 0 is no colour",
    );
    assert_cli_refused(
        &d,
        &["color", "delta-e", "1e200", "0", "0", "50", "0", "0"],
        "is not a finite number",
    );
    // Black (Y = 0) at y = 0 is still black.
    let out = bin()
        .args([
            "color", "convert", "--from", "xyy", "--to", "srgb", "--json", "0.2", "0", "0",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
}

/// A NaN or infinite normal or tangent is refused with its accessor, as positions and texture
/// coordinates are (it made every path meeting the surface a NaN sample, silently dropped).
#[test]
fn non_finite_normals_and_tangents() {
    for (semantic, ty, values) in [
        (
            "NORMAL",
            "VEC3",
            vec![0.0, 0.0, 1.0, f32::INFINITY, 0.0, 1.0, 0.0, 0.0, 1.0],
        ),
        (
            "TANGENT",
            "VEC4",
            vec![
                1.0,
                0.0,
                0.0,
                1.0,
                1.0,
                0.0,
                0.0,
                1.0,
                f32::NAN,
                0.0,
                0.0,
                1.0,
            ],
        ),
    ] {
        assert_refused(
            |d| {
                let bytes: Vec<u8> = values.iter().flat_map(|c| c.to_le_bytes()).collect();
                let uri = format!(
                    "data:application/octet-stream;base64,{}",
                    unweave::io::base64::encode(&bytes)
                );
                let n = bytes.len();
                d["buffers"]
                    .as_array_mut()
                    .unwrap()
                    .push(json!({"byteLength": n, "uri": uri}));
                let views = d["bufferViews"].as_array_mut().unwrap();
                views.push(json!({"buffer": 1, "byteLength": n}));
                let view = views.len() - 1;
                let accessors = d["accessors"].as_array_mut().unwrap();
                accessors.push(
                    json!({"bufferView": view, "componentType": 5126, "count": 3, "type": ty}),
                );
                let acc = accessors.len() - 1;
                d["meshes"][0]["primitives"][0]["attributes"][semantic] = json!(acc);
            },
            &[
                "/accessors/2",
                &format!(
                    "{semantic} {} is not finite",
                    if semantic == "NORMAL" { 1 } else { 2 }
                ),
            ],
        );
    }
}

/// What the README and `--help` promise of `compare` and `render --png`:
/// - `compare --environment` lights a scene that has no light of its own (most glTF samples);
/// - `compare --exposure auto:lighting` meters on the first-hit albedo, which compare keeps;
/// - `render --png --exposure auto:lighting` needs `--aov albedo`, and says so before rendering;
/// - `render -q` keeps the one-line summary and the preview's exposure line.
#[test]
fn compare_environment_and_lighting_exposure_and_quiet_render_previews() {
    let d = scratch("compare-env");
    let unlit = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/gltf/Box/Box.glb"
    );
    let cmp = d.join("cmp");
    let cmp_s = cmp.to_str().unwrap();
    let small = ["--res", "8x8", "--spp", "2", "-q"];
    let mut a = vec!["compare", unlit, "-o", cmp_s, "--environment", "1000"];
    a.extend(small);
    run_ok(&a);
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(cmp.join("report.json")).unwrap()).unwrap();
    assert!(report.is_object(), "{report}");
    assert!(cmp.join("spectral.exr").is_file());
    std::fs::remove_dir_all(&cmp).unwrap();
    // Without the environment it is refused, and the message names the way out.
    let mut a = vec!["compare", unlit, "-o", cmp_s];
    a.extend(small);
    assert_cli_refused(&d, &a, "--environment CD_M2");

    let lit = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/punctual.gltf");
    let mut a = vec!["compare", lit, "-o", cmp_s, "--exposure", "auto:lighting"];
    a.extend(small);
    run_ok(&a);
    std::fs::remove_dir_all(&cmp).unwrap();

    let exr = d.join("r.exr");
    let png = d.join("r.png");
    let (exr_s, png_s) = (exr.to_str().unwrap(), png.to_str().unwrap());
    let mut a = vec!["render", lit, "-o", exr_s, "--png", png_s];
    a.extend(small);
    let mut lighting = a.clone();
    lighting.extend(["--exposure", "auto:lighting"]);
    assert_cli_refused(&d, &lighting, "add --aov albedo");
    lighting.extend(["--aov", "albedo"]);
    run_ok(&lighting);
    let stderr = run_ok(&a);
    assert!(
        stderr.contains("exposure: EV100") && stderr.contains("spp, spectral mode"),
        "{stderr}"
    );
}

/// A pinned dielectric or conductor without `roughnessFactor` takes glTF's default roughness 1,
/// which few mean for glass: the load says so, and is silent once a roughness is given.
#[test]
fn pinned_glass_and_metal_at_the_default_roughness_are_pointed_out() {
    let flat = |v: f64| json!({"wavelengths": [360, 830], "values": [v, v]});
    for (model, ext) in [
        ("dielectric", json!({"model": "dielectric", "ior": 1.5})),
        (
            "conductor",
            json!({"model": "conductor", "conductor": {"eta": flat(1.5), "k": flat(3.0)}}),
        ),
    ] {
        let mut doc = triangle_doc();
        doc["materials"][0] = json!({"extensions": {"UNWEAVE_spectral": ext}});
        doc["extensionsUsed"] = json!(["UNWEAVE_spectral"]);
        let (_, found) = warnings_with(&doc, "roughness 1");
        assert_eq!(found.len(), 1, "{model}: {found:?}");
        assert!(
            found[0].contains("/materials/0") && found[0].contains("roughnessFactor 0"),
            "{}",
            found[0]
        );
        doc["materials"][0]["pbrMetallicRoughness"] = json!({"roughnessFactor": 0.0});
        let (_, found) = warnings_with(&doc, "roughness 1");
        assert!(found.is_empty(), "{model}: {found:?}");
    }
}

/// CRC-32 of PNG chunks (ISO 3309 / ITU-T V.42, as PNG §5.5 specifies it).
fn png_crc(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A PNG whose header declares 30000 × 30000 pixels (a decompression bomb's size) is refused by
/// its header, with its size, before anything is allocated (`lut from-image` aborted on it).
#[test]
fn images_declaring_gigapixels_are_refused_by_their_header() {
    let d = scratch("bomb");
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(30000u32.to_be_bytes());
    ihdr.extend(30000u32.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]); // 8-bit RGB
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(13u32.to_be_bytes());
    png.extend(&ihdr);
    png.extend(png_crc(&ihdr).to_be_bytes());
    // One IDAT holding an empty zlib stream: the header is read, the pixels never would be.
    let idat = b"IDAT\x78\x9c\x03\x00\x00\x00\x00\x01";
    png.extend(8u32.to_be_bytes());
    png.extend(idat);
    png.extend(png_crc(idat).to_be_bytes());
    let iend = b"IEND";
    png.extend(0u32.to_be_bytes());
    png.extend(iend);
    png.extend(png_crc(iend).to_be_bytes());
    let file = d.join("bomb.png");
    std::fs::write(&file, &png).unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    assert_cli_refused(
        &out,
        &[
            "lut",
            "from-image",
            file.to_str().unwrap(),
            "-o",
            out.join("x.cube").to_str().unwrap(),
        ],
        "the PNG image is 30000×30000 pixels; unweave reads at most",
    );
}

/// A scene whose file name is not Latin-1 renders (its name is escaped in the EXR header, which
/// the `exr` crate holds in Latin-1; it used to be refused after the render), and a repeated AOV
/// is one layer (it used to fail after the render with a duplicated channel).
#[test]
fn unicode_scene_names_and_repeated_aovs_do_not_waste_the_render() {
    let d = scratch("unicode");
    let scene = d.join("日本.gltf");
    std::fs::write(&scene, serde_json::to_vec(&triangle_doc()).unwrap()).unwrap();
    let exr = d.join("out.exr");
    run_ok(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        exr.to_str().unwrap(),
        "--res",
        "4x4",
        "--spp",
        "1",
        "-q",
        "--aov",
        "albedo,albedo",
    ]);
    let image = unweave::io::read_exr(&exr).unwrap();
    assert!(image.layer("albedo").is_some());
    let scene_attr = image
        .attributes
        .iter()
        .find_map(|(k, v)| match v {
            unweave::io::AttributeValue::Text(t) if k == "unweave:scene" => Some(t.clone()),
            _ => None,
        })
        .expect("the scene is named in the header");
    assert!(
        scene_attr.contains("\\u{65e5}\\u{672c}.gltf"),
        "{scene_attr}"
    );
}

/// Outputs never overwrite the other inputs either: the environment map, an environment
/// spectrum CSV, the checkpoint the render writes, and `lut bake`'s grade.
#[test]
fn outputs_never_overwrite_the_environment_the_checkpoint_or_the_grade() {
    let d = scratch("overwrite-inputs");
    let s = |p: &Path| p.to_str().unwrap().to_owned();
    let env = d.join("env.exr");
    let small = ["--res", "4x4", "--spp", "1", "-q"];
    let mut a = vec!["render".to_owned(), "-o".into(), s(&env)];
    a.extend(small.iter().map(|x| x.to_string()));
    let args: Vec<&str> = a.iter().map(String::as_str).collect();
    run_ok(&args);
    let before = std::fs::read(&env).unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let exr = s(&out.join("r.exr"));
    let csv = d.join("env.csv");
    std::fs::write(&csv, "wavelength_nm,value\n360,1\n830,1\n").unwrap();
    let ckpt = s(&out.join("r.ckpt"));
    for (extra, expected) in [
        (
            vec!["--environment-map", env.to_str().unwrap(), "--png"],
            "--png and --environment-map are the same file",
        ),
        (
            vec![
                "--environment",
                "10",
                "--environment-spectrum",
                csv.to_str().unwrap(),
                "--stats",
            ],
            "--stats and --environment-spectrum are the same file",
        ),
        (
            vec!["--checkpoint", "100", "--stats"],
            "--stats and the checkpoint are the same file",
        ),
    ] {
        let target = match expected {
            e if e.contains("--environment-map") => s(&env),
            e if e.contains("--environment-spectrum") => s(&csv),
            _ => ckpt.clone(),
        };
        let mut args = vec!["render", "-o", &exr];
        args.extend(small);
        args.extend(extra);
        args.push(&target);
        assert_cli_refused(&out, &args, expected);
    }
    assert_eq!(std::fs::read(&env).unwrap(), before);
    let grade = d.join("grade.cube");
    let g = s(&grade);
    run_ok(&["lut", "bake", "-o", &g, "--size", "2", "-q"]);
    let grade_before = std::fs::read(&grade).unwrap();
    assert_cli_refused(
        &out,
        &["lut", "bake", "-o", &g, "--lut", &g, "-q"],
        "--lut and -o are the same file",
    );
    assert_eq!(std::fs::read(&grade).unwrap(), grade_before);
}

/// A finite triangle whose area overflows f32 (node scale 1e20) is skipped with a warning that
/// says so; it used to be counted among the "degenerate (zero-area)" ones.
#[test]
fn triangles_whose_area_overflows_are_named_as_such() {
    let mut doc = triangle_doc();
    let mesh_node = doc["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .position(|n| n.get("mesh").is_some())
        .unwrap();
    doc["nodes"][mesh_node]["scale"] = json!([1e20, 1e20, 1e20]);
    let (scene, found) = warnings_with(&doc, "area overflows 32-bit floats");
    assert_eq!(found.len(), 1, "{:?}", scene.warnings);
    assert!(scene.warnings.iter().all(|w| !w.contains("degenerate")));
}

/// Messages that used to leave the user guessing: bad base64 in an image's data: URI ("Invalid
/// byte 33, offset 0."), and a spectrum reference naming a directory ("unknown spectrum").
#[test]
fn bad_base64_and_directory_spectra_say_what_they_are() {
    assert_refused(
        |d| d["images"] = json!([{"uri": "data:image/png;base64,!!!!"}]),
        &["/images/0", "data: URI is not valid base64"],
    );
    // `tests` is a directory of the crate, the working directory of the tests.
    assert_refused(
        |d| spectral(d, "reflectance", json!("tests")),
        &["tests", "a directory, not a file"],
    );
}

/// An unlit scene renders black; its preview with the default automatic exposure is black too,
/// written with a warning instead of failing after the EXR (there is nothing to meter).
#[test]
fn black_render_gets_a_black_preview() {
    let d = scratch("black-preview");
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.5; 3], None, None);
    g.mesh(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0, 1, 2]],
        m,
    );
    let doc: Value = serde_json::from_str(&g.to_json()).unwrap();
    let scene = d.join("unlit.gltf");
    std::fs::write(&scene, serde_json::to_vec(&doc).unwrap()).unwrap();
    let (exr, png) = (d.join("unlit.exr"), d.join("unlit.png"));
    let out = bin()
        .args([
            "render",
            scene.to_str().unwrap(),
            "--res",
            "8x8",
            "--spp",
            "1",
        ])
        .args(["-o", exr.to_str().unwrap(), "--png", png.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("nothing to meter"), "{stderr}");
    let image = unweave::io::png::read_png(&png).unwrap();
    assert!(
        image.rgb.iter().all(|&v| v == 0),
        "the preview of a black render is black"
    );
    // A fixed exposure has always worked, and stays quiet.
    let out = bin()
        .args([
            "display",
            exr.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
        ])
        .args(["--exposure", "ev100:5"])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("nothing to meter"));
    std::fs::remove_dir_all(d).unwrap();
}

/// Values a spectrum cannot hold: wavelengths outside 1–100000 nm in an inline table (as a CSV
/// already refused), values whose interpolation would overflow f32, and reflectances far above
/// 1 (per cent data: 50 for 0.5), which made paths' throughput overflow to NaN.
#[test]
fn spectra_out_of_range_are_refused() {
    assert_refused(
        |d| {
            spectral(
                d,
                "reflectance",
                json!({"wavelengths": [-100.0, 830.0], "values": [0.5, 0.5]}),
            )
        },
        &[
            "/materials/0/extensions/UNWEAVE_spectral/reflectance",
            "wavelength -100 nm is outside 1–100000 nm",
        ],
    );
    assert_refused(
        |d| {
            spectral(
                d,
                "reflectance",
                json!({"wavelengths": [400.0, 700.0], "values": [1e37, 1e37]}),
            )
        },
        &["/reflectance", "beyond ±1e30"],
    );
    assert_refused(
        |d| {
            spectral(
                d,
                "reflectance",
                json!({"wavelengths": [400.0, 700.0], "values": [40.0, 60.0]}),
            )
        },
        &["/reflectance", "reflectance reaches 60", "per cent"],
    );
    // Slightly above 1 (fluorescent whiteners) is still read, with a warning.
    let mut doc = triangle_doc();
    spectral(
        &mut doc,
        "reflectance",
        json!({"wavelengths": [400.0, 700.0], "values": [1.05, 1.05]}),
    );
    assert!(load(&doc).is_ok());
    // `constant:` is range-checked like a table.
    let out = bin()
        .args(["color", "spectrum", "constant:1e300", "--emissive"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("within ±1e30"),
        "{stderr}"
    );
}

/// URIs that name no file beside the glTF: another scheme (glTF 2.0 §2.8 allows data: URIs and
/// relative paths) is said to be one, not reported as the missing file `dir/http://…`.
#[test]
fn uri_schemes_other_than_data_are_named() {
    for uri in ["http://example.com/b.bin", "file:///tmp/b.bin"] {
        let scheme = uri.split(':').next().unwrap();
        assert_refused(
            |d| d["buffers"][0]["uri"] = json!(uri),
            &[
                "/buffers/0/uri",
                &format!("the URI scheme `{scheme}:` is not read"),
            ],
        );
    }
}

/// Images whose data is not what they declare: both `uri` and `bufferView` (§5.18), PNG data
/// labelled `image/jpeg`, and a JPEG cut short (the decoder fills a truncated JPEG in silently).
#[test]
fn image_data_that_contradicts_its_declaration() {
    let load_textured = |edit: &dyn Fn(&mut Value)| {
        let mut d = textured_doc(json!({"index": 0}), true);
        edit(&mut d);
        load(&d)
    };
    let e = load_textured(&|d| {
        d["images"][0]["bufferView"] = json!(0);
        d["images"][0]["mimeType"] = json!("image/png");
    })
    .unwrap_err();
    assert!(
        e.contains("/images/0: has both a `uri` and a `bufferView`"),
        "{e}"
    );
    let e = load_textured(&|d| {
        d["images"][0]["mimeType"] = json!("image/jpeg");
    })
    .unwrap_err();
    assert!(
        e.contains("/images/0: cannot load the image: its mimeType is image/jpeg but its data is image/png"),
        "{e}"
    );
    // The start of a JPEG (SOI, a JFIF APP0 segment) and nothing after it.
    let jpeg_start: &[u8] = &[
        0xff, 0xd8, 0xff, 0xe0, 0x00, 0x10, b'J', b'F', b'I', b'F', 0, 1, 1, 0, 0, 1, 0, 1, 0, 0,
    ];
    let uri = format!(
        "data:image/jpeg;base64,{}",
        unweave::io::base64::encode(jpeg_start)
    );
    let e = load_textured(&|d| d["images"][0]["uri"] = json!(uri)).unwrap_err();
    assert!(e.contains("/images/0: cannot load the image: the JPEG data (20 bytes) ends without its end-of-image marker"), "{e}");
}

/// glTF 2.0 §4.4.3.2: the BIN chunk holds the buffer, padded to 4 bytes; a chunk 1–3 bytes
/// shorter than `byteLength` was padded with zeros by the reader and the geometry changed.
#[test]
fn glb_bin_chunk_shorter_than_its_buffer() {
    let d = scratch("bin-short");
    let boxed = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/gltf/Box/Box.glb"
    ))
    .unwrap();
    let c = glb_chunks(&boxed);
    let json: Value = serde_json::from_slice(&c[0].1).unwrap();
    let length = json["buffers"][0]["byteLength"].as_u64().unwrap() as usize;
    for short in 1..=4 {
        // The BIN chunk as such a file has it: its length unpadded, nothing after it.
        let bin = &c[1].1[..length - short];
        let mut bytes = glb(&[(b"JSON", &c[0].1)]);
        bytes.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        bytes.extend_from_slice(b"BIN\0");
        bytes.extend_from_slice(bin);
        let total = bytes.len() as u32;
        bytes[8..12].copy_from_slice(&total.to_le_bytes());
        let path = d.join(format!("short{short}.glb"));
        std::fs::write(&path, &bytes).unwrap();
        let e = Scene::load(&path).unwrap_err().to_string();
        assert!(
            e.contains(&format!(
                "/buffers/0/byteLength: declares {length} bytes but the data has {}",
                length - short
            )),
            "{short}: {e}"
        );
    }
}

/// An OpenEXR header can declare more samples than memory holds in a few kilobytes: the size is
/// checked on pixels × channels before the decoder allocates (16384 × 16384 × 10 half channels
/// made it abort for lack of memory).
#[test]
fn exr_declaring_too_many_samples() {
    let d = scratch("exr-samples");
    let path = d.join("many.exr");
    let channels: Vec<(String, Vec<f32>)> =
        (0..10).map(|k| (format!("C{k}"), vec![0.5; 64])).collect();
    let image = unweave::io::ExrImage {
        width: 8,
        height: 8,
        layers: vec![unweave::io::ExrLayer::new(String::new(), channels)],
        chromaticities: None,
        white_luminance: None,
        attributes: Vec::new(),
        half: true,
    };
    unweave::io::write_exr(&path, &image).unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    let key = b"dataWindow\0box2i\0";
    let at = bytes.windows(key.len()).position(|w| w == key).unwrap() + key.len() + 4;
    for (k, v) in [0i32, 0, 16383, 16383].iter().enumerate() {
        bytes[at + 4 * k..at + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
    }
    std::fs::write(&path, &bytes).unwrap();
    let e = unweave::io::read_exr(&path).unwrap_err().to_string();
    assert!(
        e.contains("many.exr: ") && e.contains("samples (pixels × channels)"),
        "{e}"
    );
}

/// `compare --lights` writes each light's comparison into a directory named after it: two
/// spectra of one file name in different folders are refused up front, not compared into one
/// directory, the second overwriting the first.
#[test]
fn compare_lights_whose_directories_would_clash() {
    let d = scratch("lights-clash");
    for sub in ["a", "b"] {
        std::fs::create_dir_all(d.join(sub)).unwrap();
        std::fs::write(
            d.join(sub).join("lamp.csv"),
            "wavelength_nm,v\n380,1\n780,0.5\n",
        )
        .unwrap();
    }
    let lights = format!(
        "{},{}",
        d.join("a/lamp.csv").display(),
        d.join("b/lamp.csv").display()
    );
    let out_dir = d.join("out");
    let out = bin()
        .args([
            "compare",
            concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cornell-box.gltf"),
        ])
        .args([
            "-o",
            out_dir.to_str().unwrap(),
            "--res",
            "8x8",
            "--spp",
            "1",
            "-q",
        ])
        .args(["--lights", &lights])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(stderr.contains("would both be compared into"), "{stderr}");
    assert!(!out_dir.exists(), "nothing is written");
}
