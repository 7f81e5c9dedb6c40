//! Many lights over a Lambertian floor (direct light only), with the light chosen per shadow ray
//! by the light hierarchy and by power. Both must converge to the analytic floor radiance; the
//! hierarchy, which prefers the lights near each point, must do it with far less noise.
//!
//! - Punctual lights: L = ρ/π Σₖ Iₖ fₖ cos θₖ / dₖ² (fₖ the spot falloff of
//!   `KHR_lights_punctual`).
//! - Emissive squares, all at one height so that none shadows another: L = ρ Σₖ Lₖ Fₖ with Fₖ the
//!   point-to-parallel-rectangle configuration factor; this also checks the MIS weight of
//!   BSDF-sampled hits on the squares, whose selection probability the hierarchy gives.

mod common;

use common::*;
use serde_json::json;
use unweave::light::LightSelection;
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

const RHO: f64 = 0.5;
/// Half-size of the floor region the orthographic camera sees.
const VIEW: f64 = 2.0;

/// A light: position, intensity (cd), and for a spot its (inner, outer) cone in radians,
/// pointing straight down.
struct Lamp {
    position: [f64; 3],
    intensity_cd: f64,
    cone_rad: Option<(f64, f64)>,
}

/// 36 lamps of 0.2–5 cd from 0.1 to 1.5 units above the floor, over and around the view, every
/// fourth a spot light.
fn lamps() -> Vec<Lamp> {
    let mut out = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            let k = i * 6 + j;
            let x = -3.0 + 1.2 * i as f64 + 0.17 * (k % 5) as f64;
            let z = -3.0 + 1.2 * j as f64 - 0.13 * (k % 3) as f64;
            let y = 0.1 + 1.4 * ((k * 7) % 11) as f64 / 10.0;
            out.push(Lamp {
                position: [x, y, z],
                intensity_cd: 0.2 + 4.8 * ((k * 5) % 13) as f64 / 12.0,
                cone_rad: (k % 4 == 3).then_some((0.4, 0.9)),
            });
        }
    }
    out
}

fn scene() -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let floor = g.lambertian([RHO as f32; 3], None, None);
    g.square([0.0, 0.0, 0.0], 20.0, 1, false, floor);
    for l in lamps() {
        let p = l.position.map(|v| v as f32);
        match l.cone_rad {
            None => g.light(
                json!({"type": "point", "intensity": l.intensity_cd}),
                p,
                [0.0, 0.0, 0.0, 1.0],
            ),
            Some((inner, outer)) => g.light(
                json!({"type": "spot", "intensity": l.intensity_cd,
                       "spot": {"innerConeAngle": inner, "outerConeAngle": outer}}),
                p,
                LOOK_DOWN,
            ),
        }
    }
    g.camera_orthographic([0.0, 3.0, 0.0], LOOK_DOWN, VIEW as f32, VIEW as f32);
    g
}

/// The analytic floor radiance at (x, 0, z), cd/m².
fn floor_radiance(x: f64, z: f64) -> f64 {
    let mut e_lux = 0.0;
    for l in lamps() {
        let d = [l.position[0] - x, l.position[1], l.position[2] - z];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let cos_floor = d[1] / d2.sqrt();
        let falloff = l.cone_rad.map_or(1.0, |(inner, outer)| {
            // The spot points down (−Y): the angle from its axis has cosine d_y/|d|.
            let t = (cos_floor - f64::cos(outer)) / (f64::cos(inner) - f64::cos(outer));
            t.clamp(0.0, 1.0).powi(2)
        });
        e_lux += l.intensity_cd * falloff * cos_floor / d2;
    }
    RHO / std::f64::consts::PI * e_lux
}

/// Renders `scene` with `selection`, checks the image against the analytic radiance `expected`
/// (per 4 × 4 block within `block_tolerance`, over the image within 1 %) and returns the RMS of
/// the pixels' relative errors.
fn floor_error<C: Carrier>(
    scene: &GltfBuilder,
    floor_radiance: impl Fn(f64, f64) -> f64,
    selection: LightSelection,
    spp: u64,
    block_tolerance: f64,
) -> f64 {
    let res = 16;
    let out = render_scene::<C>(
        &scene.scene(),
        &Options {
            res,
            spp,
            max_depth: 2,
            light_selection: selection,
            ..Options::default()
        },
    );
    let floor = FloorComparison::new(&luminances(&out), res, VIEW, 6, floor_radiance);
    floor.assert_within(block_tolerance, 0.01, &format!("{selection:?}"));
    floor.rms_relative_error
}

#[test]
fn many_lights_converge_to_the_analytic_sum_with_either_selection() {
    let bvh = floor_error::<Rgb>(&scene(), floor_radiance, LightSelection::Bvh, 1024, 0.03);
    let power = floor_error::<Rgb>(&scene(), floor_radiance, LightSelection::Power, 1024, 0.15);
    eprintln!("per-pixel RMS relative error at 1024 spp: hierarchy {bvh:.4}, power {power:.4}");
    assert!(
        bvh < 0.5 * power,
        "the hierarchy should at least halve the noise: {bvh} vs {power}"
    );
}

#[test]
fn many_lights_converge_to_the_analytic_sum_spectral() {
    floor_error::<Spectral>(&scene(), floor_radiance, LightSelection::Bvh, 1024, 0.03);
}

/// Height of the emissive squares.
const PANEL_HEIGHT: f64 = 0.4;

/// Emissive squares facing down at `PANEL_HEIGHT`: centre (x, z), half-size, luminance cd/m².
fn panels() -> Vec<([f64; 2], f64, f64)> {
    let mut out = Vec::new();
    for i in 0..5 {
        for j in 0..5 {
            let k = i * 5 + j;
            let c = [
                -3.0 + 1.5 * i as f64,
                -3.0 + 1.5 * j as f64 + 0.2 * (k % 2) as f64,
            ];
            out.push((
                c,
                0.1 + 0.05 * (k % 4) as f64,
                5.0 + 45.0 * ((k * 7) % 9) as f64 / 8.0,
            ));
        }
    }
    out
}

fn panel_scene() -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let floor = g.lambertian([RHO as f32; 3], None, None);
    g.square([0.0, 0.0, 0.0], 20.0, 1, false, floor);
    for (c, h, l) in panels() {
        let lamp = g.lambertian([0.0; 3], Some(([1.0; 3], l as f32)), None);
        g.square(
            [c[0] as f32, PANEL_HEIGHT as f32, c[1] as f32],
            h as f32,
            1,
            true,
            lamp,
        );
    }
    // Between floor and panels, looking down: the panels are behind the image plane.
    g.camera_orthographic(
        [0.0, (0.5 * PANEL_HEIGHT) as f32, 0.0],
        LOOK_DOWN,
        VIEW as f32,
        VIEW as f32,
    );
    g
}

fn panel_floor_radiance(x: f64, z: f64) -> f64 {
    panels()
        .iter()
        .map(|&(c, h, l)| {
            let f = parallel_rectangle_factor(
                [c[0] - h - x, c[0] + h - x],
                [c[1] - h - z, c[1] + h - z],
                PANEL_HEIGHT,
            );
            RHO * l * f
        })
        .sum()
}

#[test]
fn many_area_lights_converge_to_the_configuration_factors_with_either_selection() {
    let scene = panel_scene();
    let bvh = floor_error::<Rgb>(
        &scene,
        panel_floor_radiance,
        LightSelection::Bvh,
        1024,
        0.03,
    );
    let power = floor_error::<Rgb>(
        &scene,
        panel_floor_radiance,
        LightSelection::Power,
        1024,
        0.15,
    );
    eprintln!("per-pixel RMS relative error at 1024 spp: hierarchy {bvh:.4}, power {power:.4}");
    assert!(
        bvh < 0.5 * power,
        "the hierarchy should at least halve the noise: {bvh} vs {power}"
    );
}

/// The two triangles of a quad light are one choice of the hierarchy, split between them by
/// area (their bounds could not tell them apart); two triangles folded along their common edge
/// are two choices, weighted by what each sends to the receiver.
#[test]
fn a_quad_light_is_one_choice_and_a_folded_one_two() {
    use glam::Vec3;
    use unweave::light::{LightRef, Lights};
    let ctx = unweave::spectrum::carrier::ColorContext::new(
        unweave::color::RgbSpace::srgb(),
        unweave::color::Observer::cie1931_2(),
    );
    let pmfs = |g: &GltfBuilder, p: Vec3, n: Vec3| -> Vec<f32> {
        let scene = g.scene();
        let lights = Lights::<Rgb>::new(&scene, &ctx);
        assert_eq!(lights.area.len(), 2);
        let total: f32 = (0..2).map(|i| lights.power_share(LightRef::Area(i))).sum();
        assert!((total - 1.0).abs() < 1e-6);
        lights
            .area
            .iter()
            .map(|a| lights.area_light_of(a.triangle, p, n).unwrap().1)
            .collect()
    };
    // A flat-shaded square (the loader gives each triangle its own vertices), facing down.
    let mut quad = GltfBuilder::default();
    let lamp = quad.lambertian([0.0; 3], Some(([1.0; 3], 10.0)), None);
    quad.square([0.0, 1.0, 0.0], 0.5, 1, true, lamp);
    quad.camera([0.0, 0.0, 5.0], IDENTITY, 0.5);
    for p in [
        Vec3::ZERO,
        Vec3::new(3.0, 0.0, -0.4),
        Vec3::new(-0.4, 0.2, 0.4),
    ] {
        let q = pmfs(&quad, p, Vec3::Y);
        assert!(
            (q[0] - 0.5).abs() < 1e-6 && (q[1] - 0.5).abs() < 1e-6,
            "{q:?} at {p}"
        );
    }
    // Two triangles folded along their common diagonal: one faces up, away from a receiver
    // below, the other sideways.
    let mut folded = GltfBuilder::default();
    let lamp = folded.lambertian([0.0; 3], Some(([1.0; 3], 10.0)), None);
    folded.mesh(
        &[
            [-0.5, 1.0, -0.5],
            [0.5, 1.0, 0.5],
            [0.5, 1.0, -0.5],
            [0.0, 1.5, 0.0],
        ],
        &[[0, 1, 2], [0, 3, 1]],
        lamp,
    );
    folded.camera([0.0, 0.0, 5.0], IDENTITY, 0.5);
    let below = pmfs(&folded, Vec3::new(0.2, 0.0, -0.2), Vec3::Y);
    assert!((below[0] + below[1] - 1.0).abs() < 1e-5, "{below:?}");
    assert!(
        (below[0] - 0.5).abs() > 0.05,
        "a folded pair is chosen by what each sends: {below:?}"
    );
}

/// Inside a closed emitter: a convex Lambertian sphere of albedo ρ within a black, inward-facing
/// emissive sphere of luminance L (1600 facets, every receiver inside the hierarchy's bounds)
/// reflects exactly ρ L at every point — the enclosure covers every direction and the convex
/// object does not see itself — whatever the path depth, with either light selection.
#[test]
fn inside_a_closed_emitter_a_convex_object_reflects_rho_l() {
    const L: f64 = 20.0;
    const ALBEDO: f64 = 0.6;
    let mut g = GltfBuilder::default();
    let object = g.lambertian([ALBEDO as f32; 3], None, None);
    let enclosure = g.lambertian([0.0; 3], Some(([1.0; 3], L as f32)), None);
    g.sphere([0.0, 0.0, 0.0], 0.5, 24, 12, false, object);
    g.sphere([0.0, 0.0, 0.0], 4.0, 40, 20, true, enclosure);
    // A narrow view from inside the enclosure sees only the object.
    g.camera([0.0, 0.0, 2.0], IDENTITY, 0.2);
    let scene = g.scene();
    for selection in [LightSelection::Bvh, LightSelection::Power] {
        let out = render_scene::<Rgb>(
            &scene,
            &Options {
                res: 8,
                spp: 512,
                max_depth: 4,
                light_selection: selection,
                ..Options::default()
            },
        );
        let y = luminances(&out);
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        assert!(
            (mean / (ALBEDO * L) - 1.0).abs() < 5e-3,
            "{selection:?}: {mean} vs ρL = {}",
            ALBEDO * L
        );
        for (i, v) in y.iter().enumerate() {
            assert!(
                (v / (ALBEDO * L) - 1.0).abs() < 0.05,
                "{selection:?}, pixel {i}: {v}"
            );
        }
    }
}

/// `Lights::sample` over the whole mixture — the environment and a directional light (1/(n + 1)
/// each) and the hierarchy over a point, a spot and two emissive quads — chooses each light
/// with the probability it reports, and an area light's reported probability is the one
/// `area_light_of` gives the MIS weight; the probabilities sum to 1.
#[test]
fn the_light_mixture_chooses_each_light_with_the_probability_it_reports() {
    use glam::Vec3;
    use std::collections::HashMap;
    use unweave::light::{LightRef, Lights};
    use unweave::scene::{ColorSpec, Environment};
    let mut g = GltfBuilder::default();
    let floor = g.lambertian([0.5; 3], None, None);
    let lamp = g.lambertian([0.0; 3], Some(([1.0, 0.8, 0.6], 30.0)), None);
    let dim = g.lambertian([0.0; 3], Some(([0.2, 0.4, 1.0], 5.0)), None);
    g.square([0.0, 0.0, 0.0], 5.0, 1, false, floor);
    g.square([1.0, 1.0, 0.0], 0.3, 1, true, lamp);
    g.square([-2.0, 0.7, 1.0], 0.2, 1, true, dim);
    g.light(
        json!({"type": "point", "intensity": 3.0}),
        [0.5, 0.5, -1.0],
        IDENTITY,
    );
    g.light(
        json!({"type": "spot", "intensity": 8.0, "spot": {"innerConeAngle": 0.3, "outerConeAngle": 0.6}}),
        [-1.0, 2.0, -1.0],
        LOOK_DOWN,
    );
    g.light(
        json!({"type": "directional", "intensity": 2.0}),
        [0.0, 5.0, 0.0],
        LOOK_DOWN,
    );
    g.camera([0.0, 1.0, 5.0], IDENTITY, 0.8);
    let mut scene = g.scene();
    scene.environment = Some(Environment::Uniform(ColorSpec::rgb(Vec3::splat(1.0))));
    let ctx = unweave::spectrum::carrier::ColorContext::new(
        unweave::color::RgbSpace::srgb(),
        unweave::color::Observer::cie1931_2(),
    );
    let lights = Lights::<Rgb>::new(&scene, &ctx);
    assert_eq!(lights.area.len(), 4);
    let key = |l: LightRef| match l {
        LightRef::Punctual(i) => format!("punctual {i}"),
        LightRef::Area(i) => format!("area {i}"),
        LightRef::Environment => "environment".to_owned(),
    };
    for (p, n) in [
        (Vec3::new(0.2, 0.0, 0.3), Vec3::Y),
        (Vec3::new(-2.5, 0.0, 1.2), Vec3::Y),
        (Vec3::new(3.0, 0.0, -3.0), Vec3::Y),
    ] {
        let samples = 400_000;
        let mut count: HashMap<String, (usize, f32)> = HashMap::new();
        for k in 0..samples {
            let u = (k as f32 + 0.5) / samples as f32;
            let (light, pmf) = lights.sample(p, n, u).expect("every light reaches p");
            if let LightRef::Area(i) = light {
                let (_, mis) = lights.area_light_of(lights.area[i].triangle, p, n).unwrap();
                assert!((mis - pmf).abs() <= 1e-6 * pmf, "area {i}: {mis} vs {pmf}");
            }
            let e = count.entry(key(light)).or_insert((0, pmf));
            e.0 += 1;
            assert!(
                (e.1 - pmf).abs() <= 1e-6 * pmf,
                "{}: pmf varies",
                key(light)
            );
        }
        assert_eq!(count["environment"].1, 1.0 / 3.0);
        assert_eq!(count["punctual 2"].1, 1.0 / 3.0, "the directional light");
        let total: f64 = count.values().map(|&(_, q)| f64::from(q)).sum();
        assert!((total - 1.0).abs() < 1e-5, "Σ pmf = {total} at {p}");
        for (name, &(c, q)) in &count {
            let expect = f64::from(q) * samples as f64;
            let sigma = (expect * (1.0 - f64::from(q))).sqrt().max(1.0);
            // Stratified u: far tighter than binomial; 4σ is a loose bound.
            assert!(
                (c as f64 - expect).abs() < 4.0 * sigma,
                "{name}: {c} vs {expect}"
            );
        }
    }
}

/// Height of the half-lit panel of the textured-emitter test.
const HALF_LIT_HEIGHT: f64 = 0.5;

/// A 1 × 0.5 emissive panel facing the floor whose emissive texture is white on its left half
/// (x < 0) and black on its right, each half a quad of two triangles.
fn half_lit_panel() -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let floor = g.lambertian([RHO as f32; 3], None, None);
    g.square([0.0, 0.0, 0.0], 20.0, 1, false, floor);
    let texture = g.png_texture(2, 1, &[255, 255, 255, 0, 0, 0]);
    let panel = g.lambertian([0.0; 3], Some(([1.0; 3], 50.0)), None);
    g.materials[panel]["emissiveTexture"] = json!({"index": texture});
    let h = HALF_LIT_HEIGHT as f32;
    let corners = [-0.5f32, 0.0, 0.5];
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for z in [-0.25f32, 0.25] {
        for x in corners {
            positions.push([x, h, z]);
            uvs.push([x + 0.5, 2.0 * (z + 0.25)]);
        }
    }
    // Facing −Y: (p1 − p0) × (p2 − p0) points down for each of these windings.
    let triangles = [[0, 1, 3], [1, 4, 3], [1, 2, 4], [2, 5, 4]];
    g.mesh_with_attributes(&positions, &triangles, panel, None, Some(&uvs), None);
    g.camera_orthographic(
        [0.0, (0.5 * HALF_LIT_HEIGHT) as f32, 0.0],
        LOOK_DOWN,
        1.0,
        1.0,
    );
    g
}

/// An emissive texture weighs each triangle by its own part of the texture, not the texture's
/// mean: the black half's triangles get ~1 % of the light choices (a floor of 1 % of the
/// material's mean keeps them reachable), and the floor still reads ρ L F of the white half
/// alone (point-to-rectangle configuration factor).
#[test]
fn a_half_lit_emissive_texture_spends_its_samples_on_the_lit_half() {
    use unweave::light::{LightRef, Lights};
    let scene = half_lit_panel().scene();
    let ctx = unweave::spectrum::carrier::ColorContext::new(
        unweave::color::RgbSpace::srgb(),
        unweave::color::Observer::cie1931_2(),
    );
    let lights = Lights::<Rgb>::new(&scene, &ctx);
    assert_eq!(lights.area.len(), 4);
    // The area lights in triangle order: the panel's triangles follow the floor's two.
    let lit: f32 = (0..4)
        .filter(|&i| lights.area[i].triangle < 4)
        .map(|i| lights.power_share(LightRef::Area(i)))
        .sum();
    assert!(lit > 0.98, "the lit half's share of the choices: {lit}");
    let expected = |x: f64, z: f64| {
        RHO * 50.0
            * parallel_rectangle_factor([-0.5 - x, -x], [-0.25 - z, 0.25 - z], HALF_LIT_HEIGHT)
    };
    for selection in [LightSelection::Bvh, LightSelection::Power] {
        let out = render_scene::<Rgb>(
            &scene,
            &Options {
                res: 16,
                spp: 1024,
                max_depth: 2,
                light_selection: selection,
                ..Options::default()
            },
        );
        let floor = FloorComparison::new(&luminances(&out), 16, 1.0, 6, expected);
        floor.assert_within(0.03, 5e-3, &format!("half-lit panel, {selection:?}"));
        eprintln!(
            "half-lit panel, {selection:?}: per-pixel RMS relative error {:.4}",
            floor.rms_relative_error
        );
        // 0.99 % (hierarchy) and 0.97 % (power); 2.01 % and 1.59 % when the texture's mean
        // weighed both halves alike.
        assert!(
            floor.rms_relative_error < 0.013,
            "{selection:?}: {}",
            floor.rms_relative_error
        );
    }
}
