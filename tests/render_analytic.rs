//! Analytic radiometry and photometry, rendered with both carriers (issue 3, "Done when").
//!
//! Each scene has a closed-form answer: Lambertian radiance L = ρ E / π with E the illuminance in
//! lux (E = I cos θ / d² for a point light of I cd), directly seen emitters read their
//! luminance, and a closed Lambertian enclosure with uniform emission Le converges to
//! Le / (1 − ρ) (the white furnace).

mod common;

use common::*;
use serde_json::json;
use std::f32::consts::PI;
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

fn within(measured: f64, expected: f64, rel: f64, what: &str) {
    let e = (measured - expected).abs() / expected.abs().max(1e-12);
    assert!(
        e <= rel,
        "{what}: measured {measured}, expected {expected} (rel. error {e:.4} > {rel})"
    );
}

/// A large grey plane at y = 0 seen from above by a narrow camera.
fn plane_scene(rho: f32, camera_height: f32) -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([rho; 3], None, None);
    g.square([0.0, 0.0, 0.0], 50.0, 1, false, m);
    g.camera([0.0, camera_height, 0.0], LOOK_DOWN, 0.002);
    g
}

fn point_light<C: Carrier>() {
    let (i_cd, d, rho) = (250.0f32, 2.0f32, 0.5f32);
    let mut g = plane_scene(rho, 5.0);
    g.light(
        json!({"type": "point", "intensity": i_cd}),
        [0.0, d, 0.0],
        IDENTITY,
    );
    let out = render_scene::<C>(
        &g.scene(),
        &Options {
            max_depth: 2,
            spp: 16,
            ..Options::default()
        },
    );
    within(
        mean_luminance(&out),
        (rho * i_cd / (PI * d * d)) as f64,
        0.01,
        "point light",
    );
}

#[test]
fn point_light_on_lambertian_plane_spectral() {
    point_light::<Spectral>();
}

#[test]
fn point_light_on_lambertian_plane_rgb() {
    point_light::<Rgb>();
}

/// `KHR_lights_punctual` `range`: the light is zero beyond it ("MUST be considered zero") and
/// the inverse square holds up to it, for both carriers.
#[test]
fn point_light_range_is_a_cutoff() {
    let (i_cd, d, rho) = (250.0f32, 2.0f32, 0.5f32);
    let seen = |range: f32| {
        let mut g = plane_scene(rho, 5.0);
        g.light(
            json!({"type": "point", "intensity": i_cd, "range": range}),
            [0.0, d, 0.0],
            IDENTITY,
        );
        let o = Options {
            max_depth: 2,
            spp: 4,
            ..Options::default()
        };
        (
            mean_luminance(&render_scene::<Spectral>(&g.scene(), &o)),
            mean_luminance(&render_scene::<Rgb>(&g.scene(), &o)),
        )
    };
    let expected = f64::from(rho * i_cd / (PI * d * d));
    let (spectral, rgb) = seen(d * 1.01);
    within(spectral, expected, 0.01, "inside the range, spectral");
    within(rgb, expected, 0.01, "inside the range, rgb");
    assert_eq!(seen(d * 0.99), (0.0, 0.0), "beyond the range");
}

fn directional<C: Carrier>() {
    let (e_lux, rho) = (1000.0f32, 0.3f32);
    let mut g = plane_scene(rho, 5.0);
    g.light(
        json!({"type": "directional", "intensity": e_lux}),
        [0.0, 1.0, 0.0],
        LOOK_DOWN,
    );
    let out = render_scene::<C>(
        &g.scene(),
        &Options {
            max_depth: 2,
            spp: 16,
            ..Options::default()
        },
    );
    within(
        mean_luminance(&out),
        (rho * e_lux / PI) as f64,
        0.01,
        "directional head-on",
    );
    // 60° from the normal: rotate the light's −Z (down) by 60° about X.
    let a = -PI / 2.0 + PI / 3.0;
    let q = [(a / 2.0).sin(), 0.0, 0.0, (a / 2.0).cos()];
    let mut g = plane_scene(rho, 5.0);
    g.light(
        json!({"type": "directional", "intensity": e_lux}),
        [0.0, 1.0, 0.0],
        q,
    );
    let out = render_scene::<C>(
        &g.scene(),
        &Options {
            max_depth: 2,
            spp: 16,
            ..Options::default()
        },
    );
    within(
        mean_luminance(&out),
        (rho * e_lux * 0.5 / PI) as f64,
        0.01,
        "directional at 60°",
    );
}

#[test]
fn directional_light_gives_rho_e_over_pi_spectral() {
    directional::<Spectral>();
}

#[test]
fn directional_light_gives_rho_e_over_pi_rgb() {
    directional::<Rgb>();
}

/// A spot light 2 units above the plane pointing down; the camera looks at a point at angle θ
/// from the axis, where E = I · falloff(θ) · cos θ / r² with KHR_lights_punctual's falloff.
fn spot<C: Carrier>() {
    let (i_cd, h, rho) = (400.0f32, 2.0f32, 0.8f32);
    let (inner, outer) = (0.3f32, 0.6f32);
    for theta in [0.0f32, 0.2, 0.45, 0.7] {
        let x = h * theta.tan();
        let mut g = GltfBuilder::default();
        let m = g.lambertian([rho; 3], None, None);
        g.square([0.0, 0.0, 0.0], 50.0, 1, false, m);
        g.camera([x, 5.0, 0.0], LOOK_DOWN, 0.002);
        g.light(json!({"type": "spot", "intensity": i_cd, "spot": {"innerConeAngle": inner, "outerConeAngle": outer}}), [0.0, h, 0.0], LOOK_DOWN);
        let out = render_scene::<C>(
            &g.scene(),
            &Options {
                max_depth: 2,
                spp: 8,
                ..Options::default()
            },
        );
        let r2 = h * h + x * x;
        let cos = h / r2.sqrt();
        let t = ((theta.cos() - outer.cos()) / (inner.cos() - outer.cos())).clamp(0.0, 1.0);
        let expected = rho * i_cd * t * t * cos / r2 / PI;
        let measured = mean_luminance(&out);
        if expected == 0.0 {
            assert!(measured < 1e-6, "outside the cone: {measured}");
        } else {
            within(
                measured,
                expected as f64,
                0.015,
                &format!("spot at θ = {theta}"),
            );
        }
    }
}

#[test]
fn spot_light_cone_and_falloff_spectral() {
    spot::<Spectral>();
}

#[test]
fn spot_light_cone_and_falloff_rgb() {
    spot::<Rgb>();
}

/// Mean luminance of a 10 × 10 quad emitting `rgb` × `strength` cd/m², facing +Y, seen from above
/// so that it fills the view.
fn emissive_quad_seen<C: Carrier>(rgb: [f32; 3], strength: f32, o: &Options) -> f64 {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.0; 3], Some((rgb, strength)), None);
    g.square([0.0, 0.0, 0.0], 10.0, 1, false, m);
    g.camera([0.0, 3.0, 0.0], LOOK_DOWN, 0.3);
    mean_luminance(&render_scene::<C>(&g.scene(), o))
}

fn emissive_quad<C: Carrier>() {
    let l = 1234.0f32;
    let o = Options {
        spp: 256,
        ..Options::default()
    };
    // Exact in RGB; in spectral mode only the wavelength sampling noise remains (~0.1 %).
    within(
        emissive_quad_seen::<C>([1.0; 3], l, &o),
        l as f64,
        0.005,
        "emissive quad",
    );
}

#[test]
fn emissive_quad_reads_its_luminance_spectral() {
    emissive_quad::<Spectral>();
}

#[test]
fn emissive_quad_reads_its_luminance_rgb() {
    emissive_quad::<Rgb>();
}

/// A coloured RGB emitter in spectral mode has the luminance of its RGB: the uplifted spectrum is
/// scaled by its own integral, not by the table's nominal one, whose interpolation left saturated
/// colours 0.05–0.13 % dark.
#[test]
fn coloured_emission_keeps_its_luminance_spectral() {
    let strength = 100.0f32;
    for rgb in [
        [0.2f32, 0.5, 0.9],
        [0.8, 0.3, 0.1],
        [0.05, 0.1, 0.8],
        [0.0, 0.0, 1.0],
    ] {
        let o = Options {
            res: 16,
            spp: 256,
            ..Options::default()
        };
        let expected = f64::from(strength)
            * (0.212_639 * f64::from(rgb[0])
                + 0.715_169 * f64::from(rgb[1])
                + 0.072_192 * f64::from(rgb[2]));
        let measured = emissive_quad_seen::<Spectral>(rgb, strength, &o);
        // Measured within 1e-5 (−0.057 % for the first colour before).
        within(measured, expected, 1e-4, &format!("emission {rgb:?}"));
    }
}

/// Radiance is invariant with distance: a lit plane looks equally bright from 2 and 20 units.
fn distance_invariance<C: Carrier>() {
    let mut near = plane_scene(0.5, 2.0);
    near.light(
        json!({"type": "directional", "intensity": 500.0}),
        [0.0, 1.0, 0.0],
        LOOK_DOWN,
    );
    let mut far = plane_scene(0.5, 20.0);
    far.light(
        json!({"type": "directional", "intensity": 500.0}),
        [0.0, 1.0, 0.0],
        LOOK_DOWN,
    );
    let o = Options {
        max_depth: 2,
        spp: 16,
        ..Options::default()
    };
    let a = mean_luminance(&render_scene::<C>(&near.scene(), &o));
    let b = mean_luminance(&render_scene::<C>(&far.scene(), &o));
    within(a, b, 0.01, "near vs far");
}

#[test]
fn radiance_is_invariant_with_distance_spectral() {
    distance_invariance::<Spectral>();
}

#[test]
fn radiance_is_invariant_with_distance_rgb() {
    distance_invariance::<Rgb>();
}

/// A closed box, inward-facing Lambertian walls of albedo ρ emitting Le: L = Le / (1 − ρ).
fn furnace<C: Carrier>(rho: f32) {
    let le = 10.0f32;
    let mut g = GltfBuilder::default();
    let m = g.lambertian([rho; 3], Some(([1.0, 1.0, 1.0], le)), None);
    for axis in 0..3 {
        let mut c = [0.0f32; 3];
        c[axis] = -1.0;
        g.square(c, 1.0, axis, false, m); // at −1 facing +axis (inward)
        c[axis] = 1.0;
        g.square(c, 1.0, axis, true, m); // at +1 facing −axis
    }
    g.camera([0.0, 0.0, 0.0], IDENTITY, 1.0);
    let out = render_scene::<C>(
        &g.scene(),
        &Options {
            res: 16,
            spp: 256,
            max_depth: 1000,
            rr_depth: 5,
            seed: 3,
            ..Options::default()
        },
    );
    within(
        mean_luminance(&out),
        (le / (1.0 - rho)) as f64,
        0.01,
        &format!("furnace ρ = {rho}"),
    );
}

#[test]
fn white_furnace_converges_spectral() {
    furnace::<Spectral>(0.5);
    furnace::<Spectral>(0.8);
}

#[test]
fn white_furnace_converges_rgb() {
    furnace::<Rgb>(0.5);
    furnace::<Rgb>(0.8);
}

/// A flat grey plane lit by a D65 spectral emitter quad: both modes see the same XYZ.
#[test]
fn spectral_and_rgb_agree_on_a_flat_grey_scene_under_d65() {
    let mut g = GltfBuilder::default();
    let grey = g.lambertian([0.4; 3], None, Some(json!({"reflectance": "constant:0.4"})));
    g.square([0.0, 0.0, 0.0], 3.0, 1, false, grey);
    let lamp = g.lambertian(
        [0.0; 3],
        Some(([1.0, 1.0, 1.0], 800.0)),
        Some(json!({"emission": "D65"})),
    );
    g.square([0.0, 2.0, 0.0], 0.5, 1, true, lamp);
    g.camera(
        [0.0, 1.0, 2.5],
        [(-0.35f32).sin(), 0.0, 0.0, (-0.35f32).cos()],
        0.8,
    );
    let scene = g.scene();
    let o = Options {
        res: 16,
        spp: 256,
        ..Options::default()
    };
    let s = render_scene::<Spectral>(&scene, &o);
    let r = render_scene::<Rgb>(&scene, &o);
    let (ls, lr) = (mean_luminance(&s), mean_luminance(&r));
    within(ls, lr, 0.01, "spectral vs rgb luminance");
    // Chromaticity: both neutral (D65 white ⇒ R ≈ G ≈ B in linear sRGB).
    let mean = |o: &unweave::integrator::RenderOutput| {
        o.rgb.iter().fold(glam::Vec3::ZERO, |a, c| a + *c) / o.rgb.len() as f32
    };
    let (ms, mr) = (mean(&s), mean(&r));
    for k in 0..3 {
        within(ms[k] as f64, mr[k] as f64, 0.015, &format!("channel {k}"));
    }
}

/// The image is bitwise identical with 1 and 2 threads.
#[test]
fn image_is_identical_for_any_thread_count() {
    let scene = unweave::scene::Scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/cornell-box.gltf"
    )))
    .unwrap();
    let o = Options {
        res: 32,
        spp: 4,
        ..Options::default()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| render_scene::<Spectral>(&scene, &o));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| render_scene::<Spectral>(&scene, &o));
    assert!(one
        .rgb
        .iter()
        .zip(&two.rgb)
        .all(|(a, b)| a.to_array().map(f32::to_bits) == b.to_array().map(f32::to_bits)));
    assert!(one.rgb.iter().any(|c| c.max_element() > 0.0));
}

/// A smooth glass slab (parallel faces, η = 1.5) between the camera and an emitter of luminance
/// Le, seen at normal incidence: the radiance through it is Le · (1 − R)² Σₖ R²ᵏ = Le (1 − R)/(1 + R)
/// with R = ((η − 1)/(η + 1))² (Fresnel at normal incidence), here 0.9231 Le. Checks the
/// dielectric's Fresnel split and that the 1/η² radiance scaling at entry is undone at exit.
fn glass_slab<C: Carrier>(material: serde_json::Value, extension: &'static str) {
    let le = 500.0f32;
    let mut g = GltfBuilder::default();
    let emitter = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], le)), None);
    g.square([0.0, 0.0, 0.0], 10.0, 1, false, emitter);
    g.use_ext(extension);
    g.materials.push(material);
    let glass = g.materials.len() - 1;
    // A closed box 0.5 ≤ y ≤ 0.7, wider than the camera's footprint, faces pointing outward.
    g.square([0.0, 0.7, 0.0], 3.0, 1, false, glass);
    g.square([0.0, 0.5, 0.0], 3.0, 1, true, glass);
    for (axis, sign) in [(0, false), (0, true), (2, false), (2, true)] {
        let mut c = [0.0, 0.6, 0.0];
        c[axis] = if sign { -3.0 } else { 3.0 };
        let h = 3.0;
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut pts = Vec::new();
        for (a, b) in [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let mut p = c;
            // Side walls: 3 wide along the other horizontal axis, 0.1 high.
            p[u] += a * if u == 1 { 0.1 } else { h };
            p[v] += b * if v == 1 { 0.1 } else { h };
            pts.push(p);
        }
        let tris: &[[u32; 3]] = if sign {
            &[[0, 2, 1], [0, 3, 2]]
        } else {
            &[[0, 1, 2], [0, 2, 3]]
        };
        g.mesh(&pts, tris, glass);
    }
    g.camera([0.0, 3.0, 0.0], LOOK_DOWN, 0.05);
    let out = render_scene::<C>(
        &g.scene(),
        &Options {
            spp: 256,
            max_depth: 16,
            ..Options::default()
        },
    );
    let r = ((1.5f64 - 1.0) / (1.5 + 1.0)).powi(2);
    within(
        mean_luminance(&out),
        le as f64 * (1.0 - r) / (1.0 + r),
        0.003,
        "glass slab transmittance",
    );
}

fn unweave_dielectric() -> serde_json::Value {
    json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {"UNWEAVE_spectral": {"model": "dielectric", "ior": 1.5}}
    })
}

fn gltf_transmission() -> serde_json::Value {
    json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}}
    })
}

#[test]
fn glass_slab_transmits_one_minus_r_over_one_plus_r_spectral() {
    glass_slab::<Spectral>(unweave_dielectric(), "UNWEAVE_spectral");
}

#[test]
fn glass_slab_transmits_one_minus_r_over_one_plus_r_rgb() {
    glass_slab::<Rgb>(unweave_dielectric(), "UNWEAVE_spectral");
}

#[test]
fn gltf_transmission_slab_transmits_one_minus_r_over_one_plus_r() {
    glass_slab::<Spectral>(gltf_transmission(), "KHR_materials_transmission");
}

/// A thin-walled sheet (glTF `KHR_materials_transmission` without `KHR_materials_volume`: no
/// refraction, no medium) between the camera and a black emitter of luminance Le, seen at θ from
/// its normal: one Fresnel event, L = Le (1 − R(θ)), with R the unpolarised Fresnel reflectance
/// of η = 1.5 (`fresnel_glass`, written out in this file). A refracting single interface would instead carry
/// the 1/η² of entering glass.
fn thin_sheet<C: Carrier>(theta_deg: f64) -> (f64, f64) {
    let le = 400.0f32;
    let mut g = GltfBuilder::default();
    let emitter = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], le)), None);
    g.square([0.0, 0.0, 0.0], 20.0, 1, false, emitter);
    g.use_ext("KHR_materials_transmission");
    g.materials.push(gltf_transmission());
    let sheet = g.materials.len() - 1;
    g.square([0.0, 0.6, 0.0], 20.0, 1, false, sheet);
    let t = theta_deg.to_radians() as f32;
    let view = glam::Vec3::new(t.sin(), t.cos(), 0.0);
    let eye = glam::Vec3::new(0.0, 0.6, 0.0) + view * 2.0;
    g.camera(eye.to_array(), look_along((-view).to_array()), 0.01);
    // A ray passes the sheet (weight 1) or reflects off it (to black) with probability R: the
    // binomial noise per sample is √(R(1 − R)) Le, 0.3 Le at 60°. 2048 spp over the image's
    // 64 pixels hold the mean to 0.09 %, under a third of the tolerance.
    let out = render_scene::<C>(
        &g.scene(),
        &Options {
            spp: 2048,
            max_depth: 8,
            ..Options::default()
        },
    );
    let r = fresnel_glass(theta_deg.to_radians().cos(), 1.5);
    (mean_luminance(&out), f64::from(le) * (1.0 - r))
}

fn thin_sheet_cases<C: Carrier>() {
    for theta in [0.0, 60.0] {
        let (got, want) = thin_sheet::<C>(theta);
        println!("thin sheet at {theta}°: {got:.4} cd/m², closed form {want:.4}");
        within(got, want, 0.003, &format!("thin sheet at {theta}°"));
    }
}

#[test]
fn thin_walled_transmission_passes_one_minus_fresnel_unrefracted_rgb() {
    thin_sheet_cases::<Rgb>();
}

#[test]
fn thin_walled_transmission_passes_one_minus_fresnel_unrefracted_spectral() {
    thin_sheet_cases::<Spectral>();
}

/// A Lambertian plane under a uniform environment of luminance L sees it over its whole upper
/// hemisphere: E = π L, so its radiance is ρ L; with a point light added the two add up. Checks
/// environment sampling, escaped BSDF rays and their MIS weights (a wrong weight double-counts
/// or loses part of ρ L).
fn environment<C: Carrier>(with_point_light: bool) {
    let (l_env, rho, i_cd, d) = (200.0f32, 0.5f32, 300.0f32, 2.0f32);
    let mut g = plane_scene(rho, 5.0);
    if with_point_light {
        g.light(
            json!({"type": "point", "intensity": i_cd}),
            [0.0, d, 0.0],
            IDENTITY,
        );
    }
    let mut scene = g.scene();
    scene.environment = Some(unweave::scene::Environment::Uniform(
        unweave::scene::ColorSpec::rgb(glam::Vec3::splat(l_env)),
    ));
    let out = render_scene::<C>(
        &scene,
        &Options {
            spp: 256,
            ..Options::default()
        },
    );
    let point = if with_point_light {
        rho * i_cd / (PI * d * d)
    } else {
        0.0
    };
    within(
        mean_luminance(&out),
        (rho * l_env + point) as f64,
        0.01,
        "plane under a uniform environment",
    );
    // The environment itself is seen where camera rays leave the scene.
    let mut sky = GltfBuilder::default();
    let m = sky.lambertian([rho; 3], None, None);
    sky.square([0.0, -10.0, 0.0], 1.0, 1, false, m);
    sky.camera([0.0, 0.0, 0.0], IDENTITY, 0.1);
    let mut empty = sky.scene();
    empty.environment = Some(unweave::scene::Environment::Uniform(
        unweave::scene::ColorSpec::rgb(glam::Vec3::splat(l_env)),
    ));
    let bg = render_scene::<C>(&empty, &Options::default());
    within(
        mean_luminance(&bg),
        l_env as f64,
        0.005,
        "environment seen directly",
    );
}

#[test]
fn uniform_environment_lights_a_plane_to_rho_l_spectral() {
    environment::<Spectral>(false);
}

#[test]
fn uniform_environment_lights_a_plane_to_rho_l_rgb() {
    environment::<Rgb>(false);
}

#[test]
fn uniform_environment_and_point_light_add_up() {
    environment::<Spectral>(true);
    environment::<Rgb>(true);
}

/// glTF 2.0 §3.9.4: BLEND alpha is coverage, so a quad of alpha α between a directional light
/// and the plane passes 1 − α of the light — to shadow rays as to bounce rays (which pass it
/// with probability 1 − α). Shadow rays once treated BLEND as a cutoff at 0.5 (α = 0.3 gave the
/// full light, 0.6 none).
#[test]
fn blended_occluder_passes_one_minus_alpha() {
    let (e_lux, rho) = (10.0f32, 0.5f32);
    for alpha in [0.3f32, 0.6] {
        let mut g = plane_scene(rho, 0.5);
        let black = g.lambertian([0.0; 3], None, None);
        g.materials[black]["alphaMode"] = json!("BLEND");
        g.materials[black]["pbrMetallicRoughness"]["baseColorFactor"][3] = json!(alpha);
        g.materials[black]["doubleSided"] = json!(true);
        g.square([0.0, 1.0, 0.0], 20.0, 1, false, black);
        g.light(
            json!({"type": "directional", "intensity": e_lux}),
            [0.0, 3.0, 0.0],
            LOOK_DOWN,
        );
        let o = Options {
            max_depth: 2,
            spp: 16,
            ..Options::default()
        };
        let expected = f64::from(rho * e_lux / PI * (1.0 - alpha));
        within(
            mean_luminance(&render_scene::<Rgb>(&g.scene(), &o)),
            expected,
            0.01,
            &format!("under a BLEND quad of alpha {alpha}, rgb"),
        );
        within(
            mean_luminance(&render_scene::<Spectral>(&g.scene(), &o)),
            expected,
            0.01,
            &format!("under a BLEND quad of alpha {alpha}, spectral"),
        );
    }
}

/// An emitter's alpha applies to the light it sends as to how it is seen: a MASK emitter cut
/// out entirely (alpha 0 below the cutoff) lights nothing, and a BLEND one of alpha 0.5 half
/// as much as an opaque one. Light sampling once counted the full emission of cut-out parts
/// (11.3 cd/m² on the plane instead of 0).
#[test]
fn emitter_alpha_scales_the_light_it_sends() {
    let rho = 0.5f32;
    let lit = |alpha_mode: &str, alpha: f32| {
        let mut g = plane_scene(rho, 0.5);
        let lamp = g.lambertian([0.0; 3], Some(([1.0; 3], 100.0)), None);
        g.materials[lamp]["alphaMode"] = json!(alpha_mode);
        g.materials[lamp]["pbrMetallicRoughness"]["baseColorFactor"][3] = json!(alpha);
        // A 2 × 2 lamp 1 unit above the plane, facing down.
        g.square([0.0, 1.0, 0.0], 1.0, 1, true, lamp);
        let o = Options {
            max_depth: 2,
            spp: 256,
            ..Options::default()
        };
        mean_luminance(&render_scene::<Rgb>(&g.scene(), &o))
    };
    let opaque = lit("OPAQUE", 1.0);
    // Illuminance under the centre of a square of radiance L, half-size a at height 1 (four
    // corner rectangles' form factors): E = 4 L A/√(1 + A²) atan(A/√(1 + A²)), A = a.
    let l = 100.0f64;
    let k = 1.0 / 2f64.sqrt();
    let e = 4.0 * l * k * k.atan();
    within(
        opaque,
        f64::from(rho) * e / std::f64::consts::PI,
        0.02,
        "under the opaque lamp",
    );
    assert!(
        lit("MASK", 0.0) < 1e-3 * opaque,
        "a cut-out lamp lights the plane"
    );
    within(
        lit("BLEND", 0.5),
        0.5 * opaque,
        0.02,
        "under a BLEND lamp of alpha 0.5",
    );
}

/// Exact Fresnel reflectance of an unpolarised ray meeting glass of index `n` from air at
/// `cos_i` (Born & Wolf §1.5.3), written out here independently of the library.
fn fresnel_glass(cos_i: f64, n: f64) -> f64 {
    let sin_t2 = (1.0 - cos_i * cos_i) / (n * n);
    let cos_t = (1.0 - sin_t2).sqrt();
    let rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
    let rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// A smooth thin glass wall (glTF `KHR_materials_transmission` without a volume) between a light
/// and the plane passes (1 − F(θ)) × baseColor of it straight through, also to light sampling:
/// shadow rays used to stop at the wall, so the directional (sun) and point lights — which only
/// light sampling reaches — lit nothing behind a window.
#[test]
fn thin_glass_wall_passes_point_and_directional_light() {
    let (e_lux, rho) = (10.0f32, 0.5f32);
    let window = |g: &mut GltfBuilder, tint: [f32; 3]| {
        let glass = g.lambertian([1.0; 3], None, None);
        let m = &mut g.materials[glass];
        m.as_object_mut().unwrap().remove("extensions");
        m["pbrMetallicRoughness"] = json!({
            "baseColorFactor": [tint[0], tint[1], tint[2], 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": 0.0
        });
        m["extensions"] = json!({"KHR_materials_transmission": {"transmissionFactor": 1.0}});
        m["doubleSided"] = json!(true);
        g.use_ext("KHR_materials_transmission");
        g.square([0.0, 1.0, 0.0], 20.0, 1, false, glass);
    };
    let o = Options {
        max_depth: 2,
        spp: 64,
        ..Options::default()
    };
    for (angle_deg, tint) in [
        (0.0f32, [1.0f32; 3]),
        (60.0, [1.0; 3]),
        (0.0, [0.5, 0.8, 0.3]),
    ] {
        let a = -PI / 2.0 + angle_deg.to_radians();
        let q = [(a / 2.0).sin(), 0.0, 0.0, (a / 2.0).cos()];
        let mut g = plane_scene(rho, 0.5);
        window(&mut g, tint);
        g.light(
            json!({"type": "directional", "intensity": e_lux}),
            [0.0, 3.0, 0.0],
            q,
        );
        let cos = f64::from(angle_deg.to_radians().cos());
        let tint_y = 0.2126 * tint[0] + 0.7152 * tint[1] + 0.0722 * tint[2];
        let expected = f64::from(rho * e_lux) / std::f64::consts::PI
            * cos
            * (1.0 - fresnel_glass(cos, 1.5))
            * f64::from(tint_y);
        let what = format!("sun at {angle_deg}° through glass of tint {tint:?}");
        within(
            mean_luminance(&render_scene::<Rgb>(&g.scene(), &o)),
            expected,
            0.01,
            &format!("{what}, rgb"),
        );
        if tint == [1.0; 3] {
            within(
                mean_luminance(&render_scene::<Spectral>(&g.scene(), &o)),
                expected,
                0.01,
                &format!("{what}, spectral"),
            );
        }
    }
    // A point light of I cd 2 units above the plane, the wall halfway: E = I/d² at normal
    // incidence, × (1 − F(0)) = 0.96.
    let i_cd = 40.0f32;
    let mut g = plane_scene(rho, 0.5);
    window(&mut g, [1.0; 3]);
    g.light(
        json!({"type": "point", "intensity": i_cd}),
        [0.0, 2.0, 0.0],
        IDENTITY,
    );
    let expected = f64::from(rho * i_cd / (PI * 4.0)) * (1.0 - fresnel_glass(1.0, 1.5));
    within(
        mean_luminance(&render_scene::<Spectral>(&g.scene(), &o)),
        expected,
        0.01,
        "point light through glass, spectral",
    );
}

/// A spot with a hard edge (inner = outer cone, as Blender writes a spot of blend 0) beside
/// another light: the light hierarchy gave it no importance (its test `cos θ′ > cos θ_e` fails
/// everywhere at θ_e = 0), so the floor under it got only the other light.
#[test]
fn hard_edged_spot_beside_another_light() {
    let rho = 0.5f32;
    let (spot_cd, point_cd, h) = (100.0f32, 50.0f32, 2.0f32);
    let mut g = plane_scene(rho, 0.5);
    g.light(
        json!({"type": "spot", "intensity": spot_cd,
               "spot": {"innerConeAngle": 0.4, "outerConeAngle": 0.4}}),
        [0.0, h, 0.0],
        LOOK_DOWN,
    );
    g.light(
        json!({"type": "point", "intensity": point_cd}),
        [5.0, h, 0.0],
        IDENTITY,
    );
    let o = Options {
        max_depth: 2,
        spp: 256,
        ..Options::default()
    };
    let d2 = 25.0 + h * h;
    let e_lux = spot_cd / (h * h) + point_cd * (h / d2.sqrt()) / d2;
    let expected = f64::from(rho * e_lux / PI);
    within(
        mean_luminance(&render_scene::<Rgb>(&g.scene(), &o)),
        expected,
        0.01,
        "floor under a hard-edged spot, rgb",
    );
    within(
        mean_luminance(&render_scene::<Spectral>(&g.scene(), &o)),
        expected,
        0.01,
        "floor under a hard-edged spot, spectral",
    );
}

/// A shadow ray through the edge two triangles of a thin wall (or a BLEND sheet) share hits both
/// triangles: the surface is still crossed once. The light at (0.3, 2, 0.3) is seen from the
/// floor's centre through the quad's diagonal x = z; it got T² (and (1 − α)²) instead of T.
#[test]
fn shadow_ray_through_a_shared_edge_crosses_the_surface_once() {
    let (rho, i_cd) = (0.5f32, 100.0f32);
    let light = [0.3f32, 2.0, 0.3];
    let r2 = f64::from(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
    let cos = f64::from(light[1]) / r2.sqrt();
    let unblocked = f64::from(rho * i_cd) / std::f64::consts::PI * cos / r2;
    let o = Options {
        max_depth: 2,
        spp: 4,
        ..Options::default()
    };
    for (what, expected) in [
        ("glass", unblocked * (1.0 - fresnel_glass(cos, 1.5))),
        ("blend", unblocked * 0.5),
    ] {
        let mut g = plane_scene(rho, 0.5);
        let sheet = g.lambertian([0.0; 3], None, None);
        let m = &mut g.materials[sheet];
        m["doubleSided"] = json!(true);
        if what == "glass" {
            m.as_object_mut().unwrap().remove("extensions");
            m["pbrMetallicRoughness"] = json!({"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0});
            m["extensions"] = json!({"KHR_materials_transmission": {"transmissionFactor": 1.0}});
            g.use_ext("KHR_materials_transmission");
        } else {
            m["alphaMode"] = json!("BLEND");
            m["pbrMetallicRoughness"]["baseColorFactor"][3] = json!(0.5);
        }
        // Corners (±20, 1, ±20), triangles split along x = z.
        g.square([0.0, 1.0, 0.0], 20.0, 1, false, sheet);
        g.light(json!({"type": "point", "intensity": i_cd}), light, IDENTITY);
        within(
            mean_luminance(&render_scene::<Rgb>(&g.scene(), &o)),
            expected,
            0.002,
            &format!("light through the diagonal of a {what} quad"),
        );
    }
}
