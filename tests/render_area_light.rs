//! An emissive square above a Lambertian floor: the floor's radiance at every pixel against the
//! analytic irradiance of a parallel rectangle (the point-to-rectangle configuration factor,
//! e.g. Howell's catalogue of configuration factors, case B-3; superposed over the four
//! rectangles that meet below the point). This checks the area light's emitter sampling, the
//! BSDF-sampled hits on it and their MIS weights together, close to the light where its
//! solid-angle density varies most, and outside its footprint where it is seen at grazing angles.

mod common;

use common::*;
use unweave::light::TriangleSampling;
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

/// Height of the emitter above the floor.
const H: f64 = 0.5;
/// Half-size of the emitter.
const A: f64 = 0.5;
/// Emitter luminance, cd/m².
const L_CD_M2: f64 = 100.0;
/// Floor albedo.
const RHO: f64 = 0.5;
/// Half-size of the floor region the orthographic camera sees.
const VIEW: f64 = 1.25;

/// Irradiance factor E/(π L) at floor point (x, z) below the emitter [−A, A]².
fn rectangle_factor(x: f64, z: f64) -> f64 {
    parallel_rectangle_factor([-A - x, A - x], [-A - z, A - z], H)
}

fn scene(double_sided: bool) -> GltfBuilder {
    let mut g = GltfBuilder::default();
    let floor = g.lambertian([RHO as f32; 3], None, None);
    let lamp = g.lambertian([0.0; 3], Some(([1.0; 3], L_CD_M2 as f32)), None);
    g.materials[lamp]["doubleSided"] = serde_json::json!(double_sided);
    g.square([0.0, 0.0, 0.0], 20.0, 1, false, floor);
    // Faces −Y, toward the floor.
    g.square([0.0, H as f32, 0.0], A as f32, 1, true, lamp);
    // Between floor and lamp, looking down: the lamp is behind the camera's image plane.
    g.camera_orthographic(
        [0.0, (0.5 * H) as f32, 0.0],
        LOOK_DOWN,
        VIEW as f32,
        VIEW as f32,
    );
    g
}

/// Renders the floor with `strategy`, checks it against the configuration factor and returns
/// the RMS of the pixels' relative errors.
fn floor_under_a_lamp<C: Carrier>(double_sided: bool, strategy: TriangleSampling) -> f64 {
    let res = 16;
    let out = render_scene::<C>(
        &scene(double_sided).scene(),
        &Options {
            res,
            spp: 1024,
            // Direct light only: the lamp is black and the floor sees nothing else.
            max_depth: 2,
            light_sampling: strategy,
            ..Options::default()
        },
    );
    // The pixel's footprint averaged over 8 × 8 points. The blocks' mean luminance spans 1.5
    // (corners, the lamp seen at grazing angles) to 17.7 cd/m² (below it); per pixel 1024
    // samples leave 1–5 % noise, per block ≤ 1.3 % (all three tests).
    let floor = FloorComparison::new(&luminances(&out), res, VIEW, 8, |x, z| {
        RHO * L_CD_M2 * rectangle_factor(x, z)
    });
    floor.assert_within(0.03, 5e-3, "floor under the lamp");
    floor.rms_relative_error
}

#[test]
fn floor_under_a_square_lamp_matches_the_configuration_factor_rgb() {
    floor_under_a_lamp::<Rgb>(false, TriangleSampling::Area);
}

#[test]
fn floor_under_a_square_lamp_matches_the_configuration_factor_spectral() {
    floor_under_a_lamp::<Spectral>(false, TriangleSampling::Area);
}

/// A double-sided lamp lights the floor exactly as a one-sided one facing it (its back faces
/// the empty sky).
#[test]
fn double_sided_lamp_lights_the_floor_the_same() {
    floor_under_a_lamp::<Rgb>(true, TriangleSampling::Area);
}

/// Solid-angle sampling is unbiased too (spectral, one- and double-sided), and near the lamp it
/// is what it is for: the pixels' RMS error at equal samples falls to a fifth of area
/// sampling's (measured 0.35 % against 1.74 %; 0.53 % without the receiver's cosine warp, which
/// this bound rejects).
#[test]
fn solid_angle_sampling_agrees_and_is_less_noisy() {
    floor_under_a_lamp::<Spectral>(false, TriangleSampling::SolidAngle);
    floor_under_a_lamp::<Rgb>(true, TriangleSampling::SolidAngle);
    let by_area = floor_under_a_lamp::<Rgb>(false, TriangleSampling::Area);
    let by_solid_angle = floor_under_a_lamp::<Rgb>(false, TriangleSampling::SolidAngle);
    assert!(
        by_solid_angle < 0.25 * by_area,
        "RMS relative error {by_solid_angle} (solid angle) vs {by_area} (area)"
    );
}

/// The factor itself, against its two limits: an unbounded emitter gives E = π L (factor 1),
/// and a small far one the point-source law A · cos θ_e · cos θ_r / (π d²).
#[test]
fn configuration_factor_limits() {
    assert!((parallel_rectangle_factor([-1e7, 1e7], [-1e7, 1e7], H) - 1.0).abs() < 1e-6);
    let (x, z) = (30.0, 0.0);
    let d2 = x * x + H * H;
    let cos = H / d2.sqrt();
    let point = (2.0 * A) * (2.0 * A) * cos * cos / (std::f64::consts::PI * d2);
    assert!((rectangle_factor(x, z) / point - 1.0).abs() < 1e-2);
}
