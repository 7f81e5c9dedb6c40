//! Punctual lights (`KHR_lights_punctual`), emissive surfaces (`doubleSided`,
//! `KHR_materials_emissive_strength`) and the glTF perspective and orthographic cameras, rendered with both
//! carriers against closed forms written here. Cases already in `render_analytic.rs` (a point
//! light head-on at one distance, a directional light rotated to 60°, a spot pointing straight
//! down, a directly seen emissive quad) are not repeated.
//!
//! - Lambertian radiance L = ρ E / π, with E = I cos θ / d² (point, spot; I in cd) or E = E⊥ cos θ
//!   (directional; E⊥ in lux).
//! - Spot cone: KHR_lights_punctual's attenuation `a = saturate((cos θ − cos outer) / (cos inner −
//!   cos outer))²`, defaults inner 0 and outer π/4; `range` absent. (The extension's sample code
//!   floors the denominator at 0.001, which for a cone narrower than that, such as 0.8°/0.9°,
//!   would leave no part of the cone fully lit; the narrow case below checks that it is.)
//! - A differential area facing a parallel rectangle (one corner above it, sides a, b, height c)
//!   has the view factor `F = (1/2π)[X/√(1+X²) atan(Y/√(1+X²)) + Y/√(1+Y²) atan(X/√(1+Y²))]`,
//!   X = a/c, Y = b/c (Howell, *A Catalog of Radiation Heat Transfer Configuration Factors*,
//!   B-3), so under an emitter of luminance Le, L = ρ Le F.
//! - Camera (glTF 2.0 §3.10.3): a point (X, Y, −Z) in camera space lands at
//!   ndc = (X/(Z tan(yfov/2) aspect), Y/(Z tan(yfov/2))) (perspective) or
//!   ndc = (X/(ymag aspect), Y/ymag) (orthographic, independent of Z), +x right and +y up, with
//!   aspect the image's width/height.
//! - Shadows: a directional light straight down (whose direction, negated toward the light, has
//!   components of −0.0) lights an open floor at ρ E⊥ / π and none of it under an opaque sheet.
//!
//! Each assertion states the relative error measured at its seed and sample count.

mod common;

use common::*;
use glam::Vec3;
use serde_json::json;
use std::f64::consts::PI;
use unweave::integrator::RenderOutput;
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

fn within(measured: f64, expected: f64, rel: f64, what: &str) {
    let e = (measured - expected) / expected.abs().max(1e-12);
    println!("{what}: measured {measured:.6}, expected {expected:.6}, rel. error {e:+.5}");
    assert!(
        e.abs() <= rel,
        "{what}: measured {measured}, expected {expected} (rel. error {e:+.5} > {rel})"
    );
}

fn direct() -> Options {
    Options {
        max_depth: 2,
        spp: 16,
        ..Options::default()
    }
}

/// A Lambertian square of half-size 50 through the origin with unit normal `n`, seen along `n`
/// from 4 units by a narrow camera (every pixel sees a neighbourhood of the origin).
fn tilted_plane(g: &mut GltfBuilder, rho: f32, n: Vec3) {
    let m = g.lambertian([rho; 3], None, None);
    g.quad([0.0; 3], n.to_array(), 50.0, m);
    g.camera((n * 4.0).to_array(), look_along((-n).to_array()), 0.002);
}

/// Normal tilted by `deg` from +Y toward +X.
fn tilt(deg: f64) -> Vec3 {
    let t = deg.to_radians() as f32;
    Vec3::new(t.sin(), t.cos(), 0.0)
}

// -- point light: inverse square and cosine law --

fn point_light<C: Carrier>() {
    let (i_cd, rho) = (300.0f64, 0.6f32);
    for (d, deg) in [
        (1.0f32, 0.0f64),
        (3.0, 0.0),
        (7.0, 0.0),
        (2.0, 40.0),
        (2.0, 70.0),
    ] {
        let mut g = GltfBuilder::default();
        tilted_plane(&mut g, rho, tilt(deg));
        // The light straight above the origin: the angle of incidence is the tilt.
        g.light(
            json!({"type": "point", "intensity": i_cd}),
            [0.0, d, 0.0],
            IDENTITY,
        );
        let out = render_scene::<C>(&g.scene(), &direct());
        let expected = rho as f64 * i_cd * deg.to_radians().cos() / (PI * (d * d) as f64);
        // Measured |error| ≤ 0.002 % (rgb) and +0.086 % at every distance and tilt (spectral:
        // the wavelength estimate of the light's luminance, 1024 samples, same seeds each time).
        within(
            mean_luminance(&out),
            expected,
            0.003,
            &format!("{:?} point light, d = {d}, plane tilted {deg}°", C::MODE),
        );
    }
}

#[test]
fn point_light_inverse_square_and_cosine_law_rgb() {
    point_light::<Rgb>();
}

#[test]
fn point_light_inverse_square_and_cosine_law_spectral() {
    point_light::<Spectral>();
}

// -- directional light on a tilted plane --

fn directional<C: Carrier>() {
    let (e_lux, rho) = (2000.0f64, 0.4f32);
    for deg in [30.0f64, 60.0, 80.0] {
        let mut g = GltfBuilder::default();
        tilted_plane(&mut g, rho, tilt(deg));
        g.light(
            json!({"type": "directional", "intensity": e_lux}),
            [0.0, 10.0, 0.0],
            LOOK_DOWN,
        );
        let out = render_scene::<C>(&g.scene(), &direct());
        let expected = rho as f64 * e_lux * deg.to_radians().cos() / PI;
        // Measured |error| ≤ 0.0001 % (rgb) and +0.014 % (spectral).
        within(
            mean_luminance(&out),
            expected,
            0.003,
            &format!("{:?} directional on a plane tilted {deg}°", C::MODE),
        );
    }
}

#[test]
fn directional_lux_on_a_tilted_plane_rgb() {
    directional::<Rgb>();
}

#[test]
fn directional_lux_on_a_tilted_plane_spectral() {
    directional::<Spectral>();
}

// -- spot light: tilted axis, several angles, default cone --

/// KHR_lights_punctual's angular attenuation: 1 inside the inner cone, 0 outside the outer one,
/// the square of the linear ramp in cos θ between them (the extension's curve, without its sample
/// code's 0.001 floor on the ramp's width, which only matters for cones narrower than that).
fn khr_spot_attenuation(cos_theta: f64, inner: f64, outer: f64) -> f64 {
    ((cos_theta - outer.cos()) / (inner.cos() - outer.cos()))
        .clamp(0.0, 1.0)
        .powi(2)
}

/// Points x along the floor, each seen by a camera 5 m above it.
fn spot<C: Carrier>(cone: Option<(f64, f64)>, xs: &[f32]) {
    let (i_cd, h, rho) = (500.0f64, 2.0f32, 0.7f32);
    // The spot's axis is tilted 0.4 rad from straight down toward +X.
    let axis = Vec3::new(0.4f32.sin(), -0.4f32.cos(), 0.0);
    let (inner, outer) = cone.unwrap_or((0.0, std::f64::consts::FRAC_PI_4));
    for &x in xs {
        let mut g = GltfBuilder::default();
        let m = g.lambertian([rho; 3], None, None);
        g.square([0.0; 3], 50.0, 1, false, m);
        g.camera([x, 5.0, 0.0], LOOK_DOWN, 0.002);
        let spot = match cone {
            Some((i, o)) => json!({"innerConeAngle": i, "outerConeAngle": o}),
            None => json!({}),
        };
        g.light(
            json!({"type": "spot", "intensity": i_cd, "spot": spot}),
            [0.0, h, 0.0],
            look_along(axis.to_array()),
        );
        let out = render_scene::<C>(&g.scene(), &direct());
        let to_point = Vec3::new(x, -h, 0.0);
        let r2 = to_point.length_squared() as f64;
        let cos_axis = to_point.normalize().dot(axis) as f64;
        let cos_incidence = h as f64 / r2.sqrt();
        let expected =
            rho as f64 * i_cd * khr_spot_attenuation(cos_axis, inner, outer) * cos_incidence
                / r2
                / PI;
        let what = format!(
            "{:?} spot {cone:?}, point x = {x} ({:.3} rad off the axis)",
            C::MODE,
            cos_axis.acos()
        );
        let measured = mean_luminance(&out);
        if expected == 0.0 {
            assert!(measured < 1e-6, "{what}: outside the cone but {measured}");
        } else {
            // Measured |error| ≤ 0.002 % (rgb) and +0.101 … +0.105 % (spectral, wavelength
            // noise common to every point) where lit.
            within(measured, expected, 0.004, &what);
        }
    }
}

const SPOT_POINTS: [f32; 8] = [-1.0, 0.0, 0.5, 0.85, 1.2, 1.6, 2.6, 4.0];
/// A 0.8°/0.9° spot (cos inner − cos outer = 2.6·10⁻⁵): its axis meets the floor at
/// x = 2 tan 0.4 = 0.8456; the inner cone reaches about ±3.3 cm along the floor, the outer 3.7 cm.
const NARROW_SPOT: (f64, f64) = (0.8 * PI / 180.0, 0.9 * PI / 180.0);
const NARROW_SPOT_POINTS: [f32; 5] = [0.8456, 0.8256, 0.8656, 0.7, 0.9];

#[test]
fn tilted_spot_cone_falloff_rgb() {
    spot::<Rgb>(Some((0.2, 0.7)), &SPOT_POINTS);
    spot::<Rgb>(None, &SPOT_POINTS);
    spot::<Rgb>(Some(NARROW_SPOT), &NARROW_SPOT_POINTS);
}

#[test]
fn tilted_spot_cone_falloff_spectral() {
    spot::<Spectral>(Some((0.2, 0.7)), &SPOT_POINTS);
    spot::<Spectral>(None, &SPOT_POINTS);
    spot::<Spectral>(Some(NARROW_SPOT), &NARROW_SPOT_POINTS);
}

// -- emission: sides, strength --

const SPP_EMISSION: u64 = 1024;
const SEED_EMISSION: u64 = 9;

/// Camera at the centre of a unit sphere of emissive material: which faces emit.
fn emissive_sphere_from_inside<C: Carrier>(inward: bool, double_sided: bool) -> f64 {
    let mut g = GltfBuilder::default();
    let m = g.lambertian([0.0; 3], Some(([0.2, 0.5, 0.8], 40.0)), None);
    g.materials[m]["doubleSided"] = json!(double_sided);
    g.sphere([0.0; 3], 1.0, 32, 16, inward, m);
    g.camera([0.0; 3], IDENTITY, 1.2);
    mean_luminance(&render_scene::<C>(
        &g.scene(),
        &Options {
            res: 8,
            spp: SPP_EMISSION,
            seed: SEED_EMISSION,
            ..Options::default()
        },
    ))
}

fn emission_sides<C: Carrier>() {
    // emissiveFactor (0.2, 0.5, 0.8) × emissiveStrength 40: luminance 40 Y(0.2, 0.5, 0.8) with
    // Rec.709's Y = 0.2126 R + 0.7152 G + 0.0722 B.
    let le = 40.0 * (0.2126 * 0.2 + 0.7152 * 0.5 + 0.0722 * 0.8);
    // Documented (light/mod.rs): emissive surfaces emit from the front face only unless the
    // material is doubleSided. Measured: exactly 0 from the back; −0.003 % (rgb) and −0.061 %
    // (spectral, 1024 spp; the uplifted (0.2, 0.5, 0.8) × illuminant round trip is bounded by
    // 2e-3 per channel in tests/uplift_roundtrip.rs) otherwise.
    within(
        emissive_sphere_from_inside::<C>(true, false),
        le,
        0.002,
        "front faces toward the camera",
    );
    within(
        emissive_sphere_from_inside::<C>(false, true),
        le,
        0.002,
        "back faces, doubleSided",
    );
    let back = emissive_sphere_from_inside::<C>(false, false);
    assert!(back == 0.0, "single-sided emitter seen from behind: {back}");
}

#[test]
fn emission_is_front_face_unless_double_sided_rgb() {
    emission_sides::<Rgb>();
}

#[test]
fn emission_is_front_face_unless_double_sided_spectral() {
    emission_sides::<Spectral>();
}

/// View factor from a differential area to a parallel a × b rectangle with one corner above it
/// at height c (Howell B-3).
fn view_factor_corner(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let sx = (1.0 + x * x).sqrt();
    let sy = (1.0 + y * y).sqrt();
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI)
}

/// A Lambertian floor under an emissive square of half-size 1 at height 1 (facing down, or up
/// when `facing_up`), seen from below the emitter's centre through a gap: L = ρ Le F.
fn area_light<C: Carrier>(facing_up: bool, double_sided: bool) -> f64 {
    let (le, rho) = (500.0f32, 0.5f32);
    let mut g = GltfBuilder::default();
    let floor = g.lambertian([rho; 3], None, None);
    g.square([0.0; 3], 50.0, 1, false, floor);
    let lamp = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], le)), None);
    g.materials[lamp]["doubleSided"] = json!(double_sided);
    g.square([0.0, 1.0, 0.0], 1.0, 1, !facing_up, lamp);
    // The camera sits between floor and lamp, looking down at the floor below the centre.
    g.camera([0.0, 0.5, 0.0], LOOK_DOWN, 0.002);
    let out = render_scene::<C>(
        &g.scene(),
        &Options {
            spp: 256,
            max_depth: 2,
            ..Options::default()
        },
    );
    mean_luminance(&out) / (rho * le) as f64
}

fn area_light_sides<C: Carrier>() {
    let f = 4.0 * view_factor_corner(1.0, 1.0, 1.0);
    // Measured: rgb +0.035 % / +0.054 %, spectral +0.043 % / +0.064 % (area sampling + BSDF
    // sampling with MIS, 256 spp × 64 pixels). View factor 0.55413.
    within(
        area_light::<C>(false, false),
        f,
        0.004,
        "emitter facing the floor",
    );
    within(
        area_light::<C>(true, true),
        f,
        0.004,
        "emitter facing away, doubleSided",
    );
    let away = area_light::<C>(true, false);
    assert!(
        away == 0.0,
        "single-sided emitter facing away lit the floor: {away}"
    );
}

#[test]
fn area_light_view_factor_and_sides_rgb() {
    area_light_sides::<Rgb>();
}

#[test]
fn area_light_view_factor_and_sides_spectral() {
    area_light_sides::<Spectral>();
}

// -- emission under a clear coat (KHR_materials_clearcoat, "Emission") --

/// `clearcoat_fresnel` as the extension states it: 0.04 + 0.96 (1 − |V·Nc|)⁵.
fn coat_fresnel(cos: f64) -> f64 {
    0.04 + 0.96 * (1.0 - cos.abs()).powi(5)
}

/// A black glTF metallic-roughness emitter of luminance `le` under a coat of factor `cc`.
fn coated_emitter(g: &mut GltfBuilder, le: f32, cc: f32) -> usize {
    g.use_ext("KHR_materials_emissive_strength");
    g.use_ext("KHR_materials_clearcoat");
    g.materials.push(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0.0, "roughnessFactor": 1.0},
        "emissiveFactor": [1, 1, 1],
        "extensions": {
            "KHR_materials_emissive_strength": {"emissiveStrength": le},
            "KHR_materials_clearcoat": {"clearcoatFactor": cc}
        }
    }));
    g.materials.len() - 1
}

fn coated_emission<C: Carrier>() {
    let (le, cc) = (100.0f32, 0.8f32);
    // Seen directly at 0° and 60° from the emitter's normal: L = Le (1 − cc F(cos θ)).
    for deg in [0.0f64, 60.0] {
        let mut g = GltfBuilder::default();
        let lamp = coated_emitter(&mut g, le, cc);
        let n = tilt(deg);
        g.quad([0.0; 3], [0.0, 1.0, 0.0], 50.0, lamp);
        g.camera((n * 4.0).to_array(), look_along((-n).to_array()), 0.002);
        let out = render_scene::<C>(&g.scene(), &direct());
        let want = f64::from(le) * (1.0 - f64::from(cc) * coat_fresnel(deg.to_radians().cos()));
        // Measured: rgb within 1e-6 (the emitter is all a pixel sees), spectral +0.06 % at both
        // (the noise of the four sampled wavelengths).
        within(
            mean_luminance(&out),
            want,
            0.002,
            &format!("coated emitter seen at {deg}°"),
        );
    }
    // A Lambertian floor under a coated square emitter (half-size 1, height 1, facing down),
    // seen below its centre: L = ρ Le/π ∫ (1 − cc F(c/r)) c²/r⁴ dA, by a 400 × 400 midpoint
    // quadrature — light sampling and BSDF sampling both meet the angle-dependent emission.
    let rho = 0.5f32;
    let mut g = GltfBuilder::default();
    let floor = g.lambertian([rho; 3], None, None);
    g.square([0.0; 3], 50.0, 1, false, floor);
    let lamp = coated_emitter(&mut g, le, cc);
    g.square([0.0, 1.0, 0.0], 1.0, 1, true, lamp);
    g.camera([0.0, 0.5, 0.0], LOOK_DOWN, 0.002);
    let out = render_scene::<C>(
        &g.scene(),
        &Options {
            spp: 256,
            max_depth: 2,
            ..Options::default()
        },
    );
    let n = 400;
    let h = 2.0 / f64::from(n);
    let mut integral = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (
                -1.0 + (f64::from(i) + 0.5) * h,
                -1.0 + (f64::from(j) + 0.5) * h,
            );
            let r2 = x * x + y * y + 1.0;
            let cos = 1.0 / r2.sqrt();
            integral += (1.0 - f64::from(cc) * coat_fresnel(cos)) / (r2 * r2) * h * h;
        }
    }
    let want = f64::from(rho * le) / PI * integral;
    // The uncoated floor would read ρ Le F = 0.55413 ρ Le; the coat takes 4.5 % of it here.
    // Measured: rgb +0.043 %, spectral +0.035 %.
    within(
        mean_luminance(&out),
        want,
        0.004,
        "floor under a coated emitter",
    );
}

#[test]
fn emission_is_darkened_by_the_clear_coat_rgb() {
    coated_emission::<Rgb>();
}

#[test]
fn emission_is_darkened_by_the_clear_coat_spectral() {
    coated_emission::<Spectral>();
}

// -- camera: yfov / aspectRatio --

/// Luminance of the emissive rectangles of the projection tests, cd/m².
const LE: f32 = 100.0;

/// An emissive rectangle: centre, half-width along x, half-height along y (scene units).
#[derive(Clone, Copy)]
struct Rect {
    cx: f32,
    cy: f32,
    hw: f32,
    hh: f32,
}

/// The rectangle used by both cameras' tests.
const RECT: Rect = Rect {
    cx: 0.9,
    cy: -0.35,
    hw: 0.6,
    hh: 0.25,
};

/// Adds `r` (luminance [`LE`]) in the plane z = −`dist`, facing +Z.
fn emissive_rectangle(g: &mut GltfBuilder, r: Rect, dist: f32) {
    let m = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], LE)), None);
    let pts = [
        [r.cx - r.hw, r.cy - r.hh, -dist],
        [r.cx + r.hw, r.cy - r.hh, -dist],
        [r.cx + r.hw, r.cy + r.hh, -dist],
        [r.cx - r.hw, r.cy + r.hh, -dist],
    ];
    g.mesh(&pts, &[[0, 1, 2], [0, 2, 3]], m);
}

/// Renders `g` (emitters of luminance [`LE`] on black, direct emission only) at `width` ×
/// `height`: (covered area in pixels, centroid x, centroid y, the render).
fn coverage(g: &GltfBuilder, width: usize, height: usize) -> (f64, f64, f64, RenderOutput) {
    let out = render_scene_sized::<Rgb>(
        &g.scene(),
        &Options {
            spp: 64,
            max_depth: 1,
            ..Options::default()
        },
        width,
        height,
    );
    let y = luminances(&out);
    let (mut area, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for r in 0..height {
        for c in 0..width {
            let cover = y[r * width + c] / LE as f64;
            area += cover;
            sx += cover * (c as f64 + 0.5);
            sy += cover * (r as f64 + 0.5);
        }
    }
    (area, sx / area, sy / area, out)
}

/// [`RECT`] at distance `dist` in front of a perspective camera at the origin: (area in pixels,
/// centroid x, centroid y) from the image.
fn project(
    width: usize,
    height: usize,
    aspect_ratio: Option<f32>,
    yfov: f32,
    dist: f32,
) -> (f64, f64, f64) {
    let mut g = GltfBuilder::default();
    emissive_rectangle(&mut g, RECT, dist);
    g.camera_with_aspect([0.0; 3], IDENTITY, yfov, aspect_ratio);
    let (area, x, y, _) = coverage(&g, width, height);
    (area, x, y)
}

/// Pixel area and centre of the film-plane rectangle [x0, x1] × [y0, y1] on a `width` ×
/// `height` image whose film spans ±`half_width` × ±`half_height` (clipped to the frame).
fn film_rectangle(
    width: usize,
    height: usize,
    half_width: f64,
    half_height: f64,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> (f64, f64, f64) {
    let px_x = |x: f64| ((1.0 + x / half_width) * width as f64 / 2.0).clamp(0.0, width as f64);
    let px_y = |y: f64| ((1.0 - y / half_height) * height as f64 / 2.0).clamp(0.0, height as f64);
    let (a0, a1) = (px_x(x0), px_x(x1));
    let (b0, b1) = (px_y(y1), px_y(y0));
    ((a1 - a0) * (b1 - b0), 0.5 * (a0 + a1), 0.5 * (b0 + b1))
}

/// Predicted pixel area and centre of the rectangle of [`project`] for an image `width` ×
/// `height` with horizontal scale from `aspect`: at distance `dist` the film spans
/// ±dist·tan(yfov/2)·aspect × ±dist·tan(yfov/2).
fn predicted(width: usize, height: usize, aspect: f64, yfov: f64, dist: f64) -> (f64, f64, f64) {
    let t = dist * (0.5 * yfov).tan();
    let r = RECT;
    let (cx, cy, hw, hh) = (r.cx as f64, r.cy as f64, r.hw as f64, r.hh as f64);
    film_rectangle(
        width,
        height,
        t * aspect,
        t,
        (cx - hw, cx + hw),
        (cy - hh, cy + hh),
    )
}

#[test]
fn perspective_camera_maps_yfov_and_aspect_ratio() {
    let yfov = 0.5f32;
    for (w, h, aspect) in [
        (64usize, 32usize, Some(2.0f32)),
        (64, 32, None),
        (48, 48, Some(1.0)),
    ] {
        let (area, x, y) = project(w, h, aspect, yfov, 5.0);
        let (pa, px, py) = predicted(w, h, w as f64 / h as f64, yfov as f64, 5.0);
        // Measured: area −0.08 % (64×32) and −0.006 % (48×48, clipped by the frame's right
        // edge); a 1 % error in tan(yfov/2) moves the area by 2 %.
        within(
            area,
            pa,
            0.005,
            &format!("{w}×{h} aspectRatio {aspect:?}: area (px)"),
        );
        assert!(
            (x - px).abs() < 0.05 && (y - py).abs() < 0.05,
            "{w}×{h}: centroid ({x:.3}, {y:.3}), predicted ({px:.3}, {py:.3})"
        );
    }
    // An aspectRatio that disagrees with the image: yfov is kept and the horizontal field follows
    // the image (the design documented in scene/camera.rs; glTF's projection matrix would
    // squeeze the picture horizontally instead).
    let (area, x, y) = project(32, 32, Some(2.0), yfov, 5.0);
    let (pa, px, py) = predicted(32, 32, 1.0, yfov as f64, 5.0);
    // Measured +0.05 %.
    within(area, pa, 0.005, "32×32 with aspectRatio 2: area (px)");
    assert!(
        (x - px).abs() < 0.05 && (y - py).abs() < 0.05,
        "32×32 / aspectRatio 2: centroid ({x:.3}, {y:.3}), predicted ({px:.3}, {py:.3})"
    );
    // Twice as far, a quarter of the area (the contrast with the orthographic camera below).
    let (far, _, _) = project(64, 32, Some(2.0), yfov, 10.0);
    let (pa, _, _) = predicted(64, 32, 2.0, yfov as f64, 10.0);
    within(far, pa, 0.005, "64×32 at distance 10: area (px)");
}

// -- camera: orthographic xmag / ymag --

/// glTF 2.0 §3.10.3: an orthographic camera maps camera-space (X, Y) to
/// ndc = (X/r, Y/t), r = xmag, t = ymag; here r = ymag·W/H (the image's shape, documented in
/// scene/camera.rs), so [`RECT`] covers (2hw/(2 ymag W/H))·W × (2hh/(2 ymag))·H pixels at
/// any distance, and every covered pixel's first hit is `dist` from the camera plane.
#[test]
fn orthographic_camera_maps_xmag_ymag_at_any_distance() {
    let r = RECT;
    let (cx, cy, hw, hh) = (r.cx as f64, r.cy as f64, r.hw as f64, r.hh as f64);
    // (image, xmag, ymag, camera position): xmag/ymag = W/H, then an image wider and one
    // narrower than xmag/ymag (ymag kept, the horizontal extent follows the image).
    for (w, h, xmag, ymag, eye) in [
        (64usize, 32usize, 2.0f32, 1.0f32, [0.0f32, 0.0, 0.0]),
        (64, 16, 2.0, 1.0, [0.0, 0.0, 0.0]),
        (32, 32, 2.0, 0.8, [0.3, -0.1, 0.0]),
    ] {
        let half_width = ymag as f64 * w as f64 / h as f64;
        let (ex, ey) = (eye[0] as f64, eye[1] as f64);
        let (pa, px, py) = film_rectangle(
            w,
            h,
            half_width,
            ymag as f64,
            (cx - hw - ex, cx + hw - ex),
            (cy - hh - ey, cy + hh - ey),
        );
        for dist in [1.0f32, 5.0, 40.0] {
            let mut g = GltfBuilder::default();
            emissive_rectangle(&mut g, r, dist);
            g.camera_orthographic(eye, IDENTITY, xmag, ymag);
            let (area, x, y, out) = coverage(&g, w, h);
            let what = format!("{w}×{h}, xmag {xmag}, ymag {ymag}, eye {eye:?}, distance {dist}");
            // Measured: |area error| ≤ 0.024 % over the 9 cases.
            within(area, pa, 0.005, &format!("{what}: area (px)"));
            assert!(
                (x - px).abs() < 0.05 && (y - py).abs() < 0.05,
                "{what}: centroid ({x:.3}, {y:.3}), predicted ({px:.3}, {py:.3})"
            );
            let y_px = luminances(&out);
            let covered: Vec<f32> = (0..w * h)
                .filter(|&i| y_px[i] > 0.999 * LE as f64)
                .map(|i| out.depth[i])
                .collect();
            assert!(!covered.is_empty(), "{what}: no fully covered pixel");
            for d in covered {
                assert!((d - dist).abs() <= 1e-4 * dist, "{what}: depth {d}");
            }
        }
    }
}

/// A camera tilted down by α (node rotation about +X by −α) looking at an emissive rectangle on
/// the floor y = 0 (half-sizes hw along x, hd along z). In camera space, right = (1, 0, 0) and
/// up = (0, cos α, −sin α), so the rectangle lands on the film as u = x − eye_x,
/// v = −eye_y cos α − (z − eye_z) sin α: a rectangle 2hw × 2hd sin α scene units.
#[test]
fn tilted_orthographic_camera_foreshortens_by_the_sine_of_the_elevation() {
    let (w, h) = (48usize, 32usize);
    let (xmag, ymag) = (1.5f64, 1.0f64);
    let (cx, cz, hw, hd) = (0.4f64, -0.5f64, 0.5f64, 0.8f64);
    for alpha_deg in [35.0f64, 70.0] {
        let a = alpha_deg.to_radians();
        // Five units back along the view from (0.25, 0, −0.3).
        let eye = [0.25, 5.0 * a.sin(), -0.3 + 5.0 * a.cos()];
        let mut g = GltfBuilder::default();
        let m = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], LE)), None);
        let pts = [
            [cx - hw, 0.0, cz - hd],
            [cx - hw, 0.0, cz + hd],
            [cx + hw, 0.0, cz + hd],
            [cx + hw, 0.0, cz - hd],
        ]
        .map(|p| p.map(|c| c as f32));
        g.mesh(&pts, &[[0, 1, 2], [0, 2, 3]], m);
        let q = [(-a / 2.0).sin() as f32, 0.0, 0.0, (-a / 2.0).cos() as f32];
        g.camera_orthographic(eye.map(|c| c as f32), q, xmag as f32, ymag as f32);
        let v = |z: f64| -eye[1] * a.cos() - (z - eye[2]) * a.sin();
        let (pa, px, py) = film_rectangle(
            w,
            h,
            ymag * w as f64 / h as f64,
            ymag,
            (cx - hw - eye[0], cx + hw - eye[0]),
            (v(cz + hd), v(cz - hd)),
        );
        let (area, x, y, _) = coverage(&g, w, h);
        let what = format!("camera tilted {alpha_deg}°");
        // Measured: area +0.007 % (35°), −0.010 % (70°).
        within(area, pa, 0.005, &format!("{what}: area (px)"));
        assert!(
            (x - px).abs() < 0.05 && (y - py).abs() < 0.05,
            "{what}: centroid ({x:.3}, {y:.3}), predicted ({px:.3}, {py:.3})"
        );
    }
}

/// A Lambertian plane under a directional light seen by an orthographic camera along its normal:
/// L = ρ E⊥ cos θ / π in every pixel (the closed form of [`directional`]; the parallel rays see
/// points up to ±1 unit apart, all lit alike).
fn orthographic_radiometry<C: Carrier>() {
    let (e_lux, rho) = (2000.0f64, 0.4f32);
    for deg in [0.0f64, 60.0] {
        let n = tilt(deg);
        let mut g = GltfBuilder::default();
        let m = g.lambertian([rho; 3], None, None);
        g.quad([0.0; 3], n.to_array(), 50.0, m);
        g.camera_orthographic((n * 4.0).to_array(), look_along((-n).to_array()), 1.0, 1.0);
        g.light(
            json!({"type": "directional", "intensity": e_lux}),
            [0.0, 10.0, 0.0],
            LOOK_DOWN,
        );
        let out = render_scene::<C>(&g.scene(), &direct());
        let expected = rho as f64 * e_lux * deg.to_radians().cos() / PI;
        let y = luminances(&out);
        let worst = y
            .iter()
            .map(|&l| (l - expected) / expected)
            .fold(0.0f64, |m, e| if e.abs() > m.abs() { e } else { m });
        println!(
            "{:?} orthographic, plane tilted {deg}°: worst pixel {worst:+.5}",
            C::MODE
        );
        // Measured worst pixel: RGB −0.000002 %, spectral +0.64 % (wavelength noise at 16 spp).
        assert!(
            worst.abs() <= 0.01,
            "{:?}, tilted {deg}°: a pixel is off by {worst:+.5} of {expected}",
            C::MODE
        );
        within(
            mean_luminance(&out),
            expected,
            0.003,
            &format!("{:?} orthographic, plane tilted {deg}°: mean", C::MODE),
        );
    }
}

#[test]
fn orthographic_camera_sees_rho_e_cos_over_pi_in_every_pixel_rgb() {
    orthographic_radiometry::<Rgb>();
}

#[test]
fn orthographic_camera_sees_rho_e_cos_over_pi_in_every_pixel_spectral() {
    orthographic_radiometry::<Spectral>();
}

/// Power shares (`--light-selection power`, the wavelength guide) weigh an emissive texture by
/// its mean: two equal emissive squares, one modulated by a texture whose texels are 128/255
/// and 0 (mean in linear light ½ · 0.2158605, IEC 61966-2-1), get power shares in the ratio of
/// their mean luminances.
#[test]
fn emissive_textures_weigh_light_selection_by_their_mean() {
    use unweave::scene::{Texels, Texture, TextureRef, Wrap};
    let mut g = GltfBuilder::default();
    let plain = g.lambertian([0.5; 3], Some(([1.0, 1.0, 1.0], 10.0)), None);
    let textured = g.lambertian([0.5; 3], Some(([1.0, 1.0, 1.0], 10.0)), None);
    g.square([-2.0, 1.0, 0.0], 0.5, 1, true, plain);
    g.square([2.0, 1.0, 0.0], 0.5, 1, true, textured);
    g.camera([0.0, 0.0, 5.0], IDENTITY, 0.5);
    let mut scene = g.scene();
    scene.textures.push(Texture {
        width: 2,
        height: 1,
        texels: Texels::U8(vec![[128, 128, 128, 255], [0, 0, 0, 255]]),
        wrap_u: Wrap::Repeat,
        wrap_v: Wrap::Repeat,
        nearest: false,
    });
    scene.materials[textured].emissive_texture = Some(TextureRef {
        texture: scene.textures.len() - 1,
        tex_coord: 0,
        transform: TextureRef::IDENTITY,
    });
    let ctx = unweave::spectrum::carrier::ColorContext::new(
        unweave::color::RgbSpace::srgb(),
        unweave::color::Observer::cie1931_2(),
    );
    let lights = unweave::light::Lights::<Rgb>::new(&scene, &ctx);
    let pmf_of = |material: usize| -> f32 {
        (0..scene.triangles.len())
            .filter(|&t| scene.triangle_materials[t] as usize == material)
            .filter_map(|t| lights.area_index(t as u32))
            .map(|i| lights.power_share(unweave::light::LightRef::Area(i)))
            .sum()
    };
    let ratio = f64::from(pmf_of(textured) / pmf_of(plain));
    within(
        ratio,
        0.2158605 / 2.0,
        1e-4,
        "selection ratio textured / plain",
    );
}

/// A directional light straight down (`LOOK_DOWN`: its direction has components of −0.0 once
/// negated toward the light) is blocked by an opaque sheet between it and the floor. Before the
/// BVH node test took the near plane from the sign of 1/d, such rays passed through everything.
#[test]
fn directional_light_straight_down_casts_a_shadow() {
    let (e_lux, rho) = (2000.0f64, 0.4f32);
    for blocked in [false, true] {
        let mut g = GltfBuilder::default();
        let m = g.lambertian([rho; 3], None, None);
        g.quad([0.0; 3], [0.0, 1.0, 0.0], 50.0, m);
        g.camera([0.0, 0.5, 0.0], look_along([0.0, -1.0, 0.0]), 0.002);
        if blocked {
            let black = g.lambertian([0.0; 3], None, None);
            g.quad([0.0, 1.0, 0.0], [0.0, 1.0, 0.0], 50.0, black);
        }
        g.light(
            json!({"type": "directional", "intensity": e_lux}),
            [0.0, 10.0, 0.0],
            LOOK_DOWN,
        );
        let y = mean_luminance(&render_scene::<Rgb>(&g.scene(), &direct()));
        let lit = rho as f64 * e_lux / PI;
        if blocked {
            assert!(y < 1e-6 * lit, "shadowed floor at {y} cd/m² (lit: {lit})");
        } else {
            within(y, lit, 0.003, "unblocked floor");
        }
    }
}
