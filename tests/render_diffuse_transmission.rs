//! `KHR_materials_diffuse_transmission` rendered, with both carriers, against closed forms.
//!
//! With `KHR_materials_specular` specularFactor 0 the Fresnel mix leaves the base alone:
//! `f = (1 − dt) baseColor/π` on ωo's side and `dt · color/π` on the other (the extension's
//! "Material Structure Updates" with its Lambert `diffuse_brdf` / `diffuse_btdf`). A sheet under
//! a directional light of illuminance E (lux) at normal incidence is therefore seen with
//! luminance `L = dt · c · E/π` (cd/m²) from the unlit side and `(1 − dt) · b · E/π` from the lit
//! side (one bounce, next-event estimation only). A white sheet of any dt conserves energy: a
//! sphere of it in a uniform environment vanishes (the white furnace).

mod common;

use common::*;
use glam::Vec3;
use serde_json::{json, Value};
use std::f32::consts::PI;
use std::path::Path;
use unweave::scene::{ColorSpec, Environment, Scene};
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

const E_LUX: f32 = 1000.0;

fn within(measured: f64, expected: f64, rel: f64, what: &str) {
    let e = (measured - expected) / expected;
    println!("{what}: measured {measured:.5}, expected {expected:.5}, rel. error {e:+.5}");
    assert!(
        e.abs() <= rel,
        "{what}: measured {measured}, expected {expected} (rel. error {e:+.5} > {rel})"
    );
}

/// A metallic-roughness material of base colour `b`, no specular layer, with the extension's
/// factor `dt` and colour `c`.
fn translucent(b: [f32; 3], dt: f32, c: [f32; 3]) -> Value {
    json!({
        "pbrMetallicRoughness": {"baseColorFactor": [b[0], b[1], b[2], 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
        "extensions": {
            "KHR_materials_specular": {"specularFactor": 0.0},
            "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": dt, "diffuseTransmissionColorFactor": c}
        }
    })
}

fn with_material(g: &mut GltfBuilder, m: Value) -> usize {
    g.use_ext("KHR_materials_specular");
    g.use_ext("KHR_materials_diffuse_transmission");
    g.materials.push(m);
    g.materials.len() - 1
}

/// A large sheet y = 0 (front face +Y) seen straight on by a narrow camera on the `viewer_side`
/// (+1 above, −1 below), under a directional light shining from the `light_side` toward the
/// sheet at normal incidence.
fn sheet(m: Value, viewer_side: f32, light_side: f32) -> Scene {
    let mut g = GltfBuilder::default();
    let mat = with_material(&mut g, m);
    g.square([0.0; 3], 50.0, 1, false, mat);
    g.camera(
        [0.0, 5.0 * viewer_side, 0.0],
        look_along([0.0, -viewer_side, 0.0]),
        0.002,
    );
    g.light(
        json!({"type": "directional", "intensity": E_LUX}),
        [0.0, 2.0 * light_side, 0.0],
        look_along([0.0, -light_side, 0.0]),
    );
    g.scene()
}

fn one_bounce() -> Options {
    Options {
        max_depth: 2,
        spp: 16,
        ..Options::default()
    }
}

fn backlit_and_frontlit<C: Carrier>(mode: &str) {
    let (b, c) = (0.4f32, 0.6f32);
    // dt = 1, lit from behind, seen from the front: L = c E/π; and the same sheet seen from
    // behind, lit from the front (the material is two-sided).
    for (viewer, light, what) in [(1.0, -1.0, "front view"), (-1.0, 1.0, "back view")] {
        let out = render_scene::<C>(
            &sheet(translucent([b; 3], 1.0, [c; 3]), viewer, light),
            &one_bounce(),
        );
        within(
            mean_luminance(&out),
            f64::from(c * E_LUX / PI),
            0.01,
            &format!("{mode}: dt 1, backlit, {what}"),
        );
    }
    // dt = 0.5: lit from the front, (1 − 0.5) b E/π; lit from behind, 0.5 c E/π.
    for (light, expected, what) in [
        (1.0, 0.5 * b * E_LUX / PI, "lit from the front"),
        (-1.0, 0.5 * c * E_LUX / PI, "lit from behind"),
    ] {
        let out = render_scene::<C>(
            &sheet(translucent([b; 3], 0.5, [c; 3]), 1.0, light),
            &one_bounce(),
        );
        within(
            mean_luminance(&out),
            f64::from(expected),
            0.01,
            &format!("{mode}: dt 0.5, {what}"),
        );
    }
    // Without the extension the backlit sheet is black.
    let opaque = json!({
        "pbrMetallicRoughness": {"baseColorFactor": [b, b, b, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
        "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}
    });
    let out = render_scene::<C>(&sheet(opaque, 1.0, -1.0), &one_bounce());
    assert_eq!(mean_luminance(&out), 0.0, "{mode}: opaque backlit sheet");
}

#[test]
fn sheet_transmits_dt_c_e_over_pi_rgb() {
    backlit_and_frontlit::<Rgb>("rgb");
}

#[test]
fn sheet_transmits_dt_c_e_over_pi_spectral() {
    backlit_and_frontlit::<Spectral>("spectral");
}

#[test]
fn transmitted_colour_is_the_diffuse_transmission_colour_rgb() {
    // Per channel in the working space (linear sRGB = glTF's Rec.709): a green base, an orange
    // transmission colour; backlit, the sheet shows c E/π channel by channel.
    let c = [0.8f32, 0.3, 0.1];
    let out = render_scene::<Rgb>(
        &sheet(translucent([0.1, 0.7, 0.2], 1.0, c), 1.0, -1.0),
        &one_bounce(),
    );
    let mean = out.rgb.iter().copied().sum::<Vec3>() / out.rgb.len() as f32;
    for (k, ck) in c.iter().enumerate() {
        within(
            f64::from(mean[k]),
            f64::from(ck * E_LUX / PI),
            0.01,
            &format!("rgb channel {k}"),
        );
    }
}

/// A unit sphere of `m` filling most of a 16 × 16 view, in a uniform environment of 100 cd/m².
fn furnace(m: Value) -> Scene {
    let mut g = GltfBuilder::default();
    let mat = with_material(&mut g, m);
    g.sphere([0.0; 3], 1.0, 48, 24, false, mat);
    g.camera([0.0, 0.0, 4.0], IDENTITY, 0.6);
    let mut s = g.scene();
    s.environment = Some(Environment::Uniform(ColorSpec::rgb(Vec3::splat(100.0))));
    s
}

fn white_furnace<C: Carrier>(mode: &str, tol: f64) {
    // baseColor = color = 1, roughness 1, specular 0, dt 0.5: reflected + transmitted = 1, so
    // every path ends in the environment with its full radiance (paths inside the sphere leave
    // with probability ≈ 1/2 per bounce).
    let o = Options {
        res: 16,
        spp: 64,
        max_depth: 200,
        rr_depth: 200,
        seed: 3,
        ..Options::default()
    };
    let out = render_scene::<C>(&furnace(translucent([1.0; 3], 0.5, [1.0; 3])), &o);
    within(
        mean_luminance(&out),
        100.0,
        tol,
        &format!("{mode}: white dt 0.5 sphere"),
    );
    // The comparison can tell: a grey transmission colour darkens the sphere.
    let grey = render_scene::<C>(&furnace(translucent([1.0; 3], 0.5, [0.5; 3])), &o);
    assert!(
        mean_luminance(&grey) < 0.95 * 100.0,
        "{mode}: grey transmission {}",
        mean_luminance(&grey)
    );
}

#[test]
fn white_translucent_sphere_vanishes_rgb() {
    white_furnace::<Rgb>("rgb", 0.003);
}

#[test]
fn white_translucent_sphere_vanishes_spectral() {
    white_furnace::<Spectral>("spectral", 0.005);
}

#[test]
fn malformed_extension_fails_the_load_with_its_json_path() {
    let load = |ext: Value| {
        let mut g = GltfBuilder::default();
        let m = with_material(
            &mut g,
            json!({"extensions": {"KHR_materials_diffuse_transmission": ext}}),
        );
        g.square([0.0; 3], 1.0, 1, false, m);
        Scene::load_from_slice(g.to_json().as_bytes(), Path::new("t.gltf"), Path::new("."))
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let p = "t.gltf: /materials/0/extensions/KHR_materials_diffuse_transmission";
    assert_eq!(
        load(json!({"diffuseTransmissionFactor": 2})),
        format!("{p}/diffuseTransmissionFactor: 2 is outside [0, 1]")
    );
    assert_eq!(
        load(json!({"diffuseTransmissionFactor": 1, "diffuseTransmissionTexture": {"index": 0}})),
        format!("{p}/diffuseTransmissionTexture/index: 0 is not a texture index (the file has 0 textures)")
    );
    assert_eq!(
        load(json!({"diffuseTransmissionColorFactor": "red"})),
        format!("{p}/diffuseTransmissionColorFactor: expected three numbers, found \"red\"")
    );
    // And in extensionsRequired it is supported.
    assert!(unweave::scene::SUPPORTED_EXTENSIONS.contains(&"KHR_materials_diffuse_transmission"));
}
