//! `KHR_materials_variants`: a plane whose primitive maps two variants to other materials,
//! lit head-on by a directional light, so each pixel reads L = ρ E / π per channel (RGB mode) for
//! the albedo of the material the selected variant names; selection by name and by index, the
//! default without a variant, unmapped primitives untouched, and errors that name the JSON path.

mod common;

use common::*;
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::path::Path;
use unweave::scene::Scene;
use unweave::spectrum::carrier::Rgb;

const E_LUX: f64 = 1000.0;

/// Materials: 0 grey (the primitive's own), 1 red, 2 blue, 3 green (a second, unmapped quad).
/// Variants: 0 "crimson" → 1, 1 "navy" → 2.
fn doc() -> Value {
    let mut g = GltfBuilder::default();
    let grey = g.lambertian([0.5; 3], None, None);
    let red = g.lambertian([0.8, 0.1, 0.1], None, None);
    let blue = g.lambertian([0.1, 0.2, 0.7], None, None);
    let green = g.lambertian([0.1, 0.6, 0.1], None, None);
    assert_eq!((grey, red, blue, green), (0, 1, 2, 3));
    g.quad([0.0; 3], [0.0, 1.0, 0.0], 50.0, grey);
    g.quad([0.0, -5.0, 0.0], [0.0, 1.0, 0.0], 1.0, green);
    g.light(
        json!({"type": "directional", "intensity": E_LUX}),
        [0.0, 10.0, 0.0],
        LOOK_DOWN,
    );
    g.camera([0.0, 4.0, 0.0], LOOK_DOWN, 0.01);
    g.use_ext("KHR_materials_variants");
    let mut d: Value = serde_json::from_str(&g.to_json()).unwrap();
    d["extensions"]["KHR_materials_variants"] =
        json!({"variants": [{"name": "crimson"}, {"name": "navy"}]});
    d["meshes"][0]["primitives"][0]["extensions"] = json!({"KHR_materials_variants": {"mappings": [
        {"material": 1, "variants": [0]},
        {"material": 2, "variants": [1]}
    ]}});
    d
}

fn load(d: &Value) -> Result<Scene, String> {
    Scene::load_from_slice(
        d.to_string().as_bytes(),
        Path::new("variants.gltf"),
        Path::new("."),
    )
    .map_err(|e| e.to_string())
}

/// Mean linear RGB of the render, divided by E/π: the albedo the camera sees.
fn seen_albedo(scene: &Scene) -> [f64; 3] {
    let out = render_scene::<Rgb>(
        scene,
        &Options {
            max_depth: 2,
            spp: 4,
            ..Options::default()
        },
    );
    let n = out.rgb.len() as f64;
    let sum = out.rgb.iter().fold([0.0f64; 3], |a, c| {
        [a[0] + c.x as f64, a[1] + c.y as f64, a[2] + c.z as f64]
    });
    sum.map(|s| s / n / (E_LUX / PI))
}

fn assert_albedo(got: [f64; 3], want: [f64; 3], what: &str) {
    for k in 0..3 {
        assert!(
            (got[k] - want[k]).abs() < 1e-4 * want[k].max(0.01),
            "{what}: seen albedo {got:?}, expected {want:?}"
        );
    }
}

#[test]
fn a_variant_replaces_the_mapped_materials_only() {
    let d = doc();
    let scene = load(&d).unwrap();
    assert_eq!(scene.variants, ["crimson", "navy"]);
    assert_albedo(seen_albedo(&scene), [0.5; 3], "no variant");
    for (variant, albedo) in [
        ("crimson", [0.8, 0.1, 0.1]),
        ("navy", [0.1, 0.2, 0.7]),
        ("0", [0.8, 0.1, 0.1]),
    ] {
        let mut s = load(&d).unwrap();
        s.select_variant(variant).unwrap();
        assert_albedo(seen_albedo(&s), albedo, &format!("variant {variant}"));
        // The second quad has no mapping: it keeps its green material.
        let green_tris: Vec<u32> = s
            .triangle_materials
            .iter()
            .copied()
            .filter(|&m| m == 3)
            .collect();
        assert_eq!(green_tris.len(), 2, "variant {variant}");
    }
}

/// An edit of the document.
type Edit = dyn Fn(&mut Value);

#[test]
fn unknown_variants_and_malformed_mappings_are_refused() {
    let mut s = load(&doc()).unwrap();
    let e = s.select_variant("teal").unwrap_err().to_string();
    assert!(
        e.contains("no variant `teal`") && e.contains("available: 0: crimson, 1: navy"),
        "{e}"
    );
    let e = s.select_variant("2").unwrap_err().to_string();
    assert!(e.contains("no variant `2`"), "{e}");
    let mut plain = GltfBuilder::default();
    let m = plain.lambertian([0.5; 3], None, None);
    plain.quad([0.0; 3], [0.0, 1.0, 0.0], 1.0, m);
    let e = plain
        .scene()
        .select_variant("crimson")
        .unwrap_err()
        .to_string();
    assert!(e.contains("the file has no KHR_materials_variants"), "{e}");

    let p = "/meshes/0/primitives/0/extensions/KHR_materials_variants/mappings";
    let cases: [(&Edit, &str, &str); 5] = [
        (
            &|d| {
                d["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"]
                    ["mappings"][0]["material"] = json!(9)
            },
            "/0/material",
            "expected a material index below 4, found 9",
        ),
        (
            &|d| {
                d["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"]
                    ["mappings"][1]["variants"] = json!([0, 5])
            },
            "/1/variants/1",
            "expected a variant index below 2, found 5",
        ),
        (
            &|d| {
                d["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"]
                    ["mappings"][0]["variants"] = json!([])
            },
            "/0/variants",
            "non-empty array",
        ),
        (
            &|d| {
                d["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"] = json!({})
            },
            "",
            "expected an array of mappings",
        ),
        (
            &|d| {
                d["extensions"]["KHR_materials_variants"]["variants"][1] = json!({"label": "navy"})
            },
            "",
            "expected a variant name",
        ),
    ];
    for (edit, at, what) in cases {
        let mut d = doc();
        edit(&mut d);
        let e = load(&d).unwrap_err();
        assert!(!e.contains('\n'), "one line: {e}");
        assert!(e.contains(what), "{e}");
        if at.is_empty() {
            assert!(e.contains("KHR_materials_variants"), "{e}");
        } else {
            assert!(e.contains(&format!("{p}{at}")), "{e}");
        }
    }
}
