//! Dispersion: a white emitter strip seen through a dense-flint wedge prism (Schott N-SF11, Sellmeier) splits
//! into colours in spectral mode — the secondaries are terminated at the dispersive interface and
//! each wavelength takes its own path — and stays white in RGB mode, which refracts all three
//! channels with n at 589.3 nm.
//!
//! `KHR_materials_dispersion`: a narrow emitter strip under a single laser line, seen through a
//! wedge of a transmissive glTF material, appears where an independent ray trace through the wedge
//! with the extension's Abbe law n(λ) puts it — per wavelength in spectral mode, at n(589.3 nm)
//! for every wavelength in RGB mode.

mod common;

use common::*;
use serde_json::json;
use unweave::spectrum::carrier::{Rgb, Spectral};

fn prism_scene() -> GltfBuilder {
    let mut g = GltfBuilder::default();
    g.use_ext("UNWEAVE_spectral");
    g.materials.push(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {"UNWEAVE_spectral": {"model": "dielectric", "ior": {"sellmeier": {
            "B": [1.737_596_95, 0.313_747_346, 1.898_781_01], "C": [0.013_188_707, 0.062_306_814_2, 155.236_29]}}}}
    }));
    let glass = g.materials.len() - 1;
    // A 30° wedge: front face z = 1 facing the camera, back face z = −1 + x·tan 30° (so light
    // leaves it at θ = asin(n sin 30°), about 62° for n = 1.77 and 65° for n = 1.81), extruded
    // along y. Vertices: front 0..3, back 4..7.
    let t = 30f32.to_radians().tan();
    let back = |x: f32| -1.0 + x * t;
    let pos = [
        [-1.5, -2.0, 1.0],
        [1.5, -2.0, 1.0],
        [1.5, 2.0, 1.0],
        [-1.5, 2.0, 1.0],
        [-1.5, -2.0, back(-1.5)],
        [1.5, -2.0, back(1.5)],
        [1.5, 2.0, back(1.5)],
        [-1.5, 2.0, back(-1.5)],
    ];
    let tris = [
        [0, 1, 2],
        [0, 2, 3], // front (+z)
        [4, 6, 5],
        [4, 7, 6], // back
        [0, 4, 5],
        [0, 5, 1], // bottom (−y)
        [3, 2, 6],
        [3, 6, 7], // top (+y)
        [0, 3, 7],
        [0, 7, 4], // left (−x)
        [1, 5, 6],
        [1, 6, 2], // right (+x)
    ];
    g.mesh(&pos, &tris, glass);
    // A white emitter strip behind the wedge, facing +z, where the deviated view lands.
    let lamp = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], 100.0)), None);
    g.mesh(
        &[
            [-2.3, -1.0, -7.0],
            [-1.7, -1.0, -7.0],
            [-1.7, 1.0, -7.0],
            [-2.3, 1.0, -7.0],
        ],
        &[[0, 1, 2], [0, 2, 3]],
        lamp,
    );
    g.camera([0.0, 0.0, 8.0], IDENTITY, 0.6);
    g
}

/// Horizontal centroids (pixels) of the red and blue channels over the image.
fn red_blue_centroids(out: &unweave::integrator::RenderOutput) -> (f64, f64) {
    let (mut r, mut rx, mut b, mut bx) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (i, c) in out.rgb.iter().enumerate() {
        let x = (i % out.width) as f64;
        r += c.x.max(0.0) as f64;
        rx += c.x.max(0.0) as f64 * x;
        b += c.z.max(0.0) as f64;
        bx += c.z.max(0.0) as f64 * x;
    }
    (rx / r, bx / b)
}

#[test]
fn a_prism_splits_white_light_only_in_spectral_mode() {
    let scene = prism_scene();
    let scene = scene.scene();
    let o = Options {
        res: 96,
        spp: 256,
        max_depth: 12,
        ..Options::default()
    };
    let spectral = render_scene::<Spectral>(&scene, &o);
    let rgb = render_scene::<Rgb>(&scene, &o);
    assert!(
        mean_luminance(&rgb) > 0.0 && mean_luminance(&spectral) > 0.0,
        "the strip is visible through the prism"
    );
    // Blue is refracted more than red (n_F > n_C): its image of the strip sits elsewhere.
    let (sr, sb) = red_blue_centroids(&spectral);
    let (rr, rb) = red_blue_centroids(&rgb);
    assert!(
        (rr - rb).abs() < 0.05,
        "RGB mode cannot disperse: red at {rr} px, blue at {rb} px"
    );
    assert!(
        (sr - sb).abs() > 1.0,
        "spectral mode separates red ({sr} px) from blue ({sb} px)"
    );
}

/// Half-angle of the wedge below, degrees.
const WEDGE_DEG: f32 = 30.0;
/// Camera on +z, and the plane of the emitter strip.
const CAMERA_Z: f32 = 8.0;
const LAMP_Z: f32 = -7.0;
/// Centre and width of the emitter strip (scene units, along x).
const LAMP_X: f32 = -2.0;
const LAMP_WIDTH: f32 = 0.08;
/// Image: wide and short, so that all rows look along (almost) the same x–z plane.
const WIDTH: usize = 200;
const HEIGHT: usize = 8;
/// tan of the horizontal half field of view.
const TAN_HALF_X: f32 = 0.12;

/// The wedge of `prism_scene` made of a glTF transmissive material (`KHR_materials_ior` = `n_d`,
/// `KHR_materials_dispersion` = `dispersion`), and a strip behind it emitting a 2 nm line at
/// `laser_nm`.
fn laser_wedge_scene(n_d: f32, dispersion: f32, laser_nm: f32) -> GltfBuilder {
    let mut g = GltfBuilder::default();
    for e in [
        "KHR_materials_transmission",
        "KHR_materials_volume",
        "KHR_materials_ior",
        "KHR_materials_dispersion",
    ] {
        g.use_ext(e);
    }
    g.materials.push(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {
            "KHR_materials_transmission": {"transmissionFactor": 1.0},
            "KHR_materials_volume": {"thicknessFactor": 2.0},
            "KHR_materials_ior": {"ior": n_d},
            "KHR_materials_dispersion": {"dispersion": dispersion}
        }
    }));
    let glass = g.materials.len() - 1;
    let t = WEDGE_DEG.to_radians().tan();
    let back = |x: f32| -1.0 + x * t;
    let pos = [
        [-2.5, -2.0, 1.0],
        [2.5, -2.0, 1.0],
        [2.5, 2.0, 1.0],
        [-2.5, 2.0, 1.0],
        [-2.5, -2.0, back(-2.5)],
        [2.5, -2.0, back(2.5)],
        [2.5, 2.0, back(2.5)],
        [-2.5, 2.0, back(-2.5)],
    ];
    let tris = [
        [0, 1, 2],
        [0, 2, 3],
        [4, 6, 5],
        [4, 7, 6],
        [0, 4, 5],
        [0, 5, 1],
        [3, 2, 6],
        [3, 6, 7],
        [0, 3, 7],
        [0, 7, 4],
        [1, 5, 6],
        [1, 6, 2],
    ];
    g.mesh(&pos, &tris, glass);
    let line = json!({"emission": {
        "wavelengths": [laser_nm - 1.0, laser_nm, laser_nm + 1.0],
        "values": [0.0, 1.0, 0.0]
    }});
    let lamp = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], 100.0)), Some(line));
    let (x0, x1) = (LAMP_X - 0.5 * LAMP_WIDTH, LAMP_X + 0.5 * LAMP_WIDTH);
    g.mesh(
        &[
            [x0, -1.0, LAMP_Z],
            [x1, -1.0, LAMP_Z],
            [x1, 1.0, LAMP_Z],
            [x0, 1.0, LAMP_Z],
        ],
        &[[0, 1, 2], [0, 2, 3]],
        lamp,
    );
    let aspect = WIDTH as f32 / HEIGHT as f32;
    g.camera(
        [0.0, 0.0, CAMERA_Z],
        IDENTITY,
        2.0 * (TAN_HALF_X / aspect).atan(),
    );
    g
}

/// Snell refraction of unit `d` through a surface of unit normal `n` facing `d`'s origin side,
/// with η = n_incident / n_transmitted (in the x–z plane, as vectors of f64).
fn refract(d: [f64; 2], n: [f64; 2], eta: f64) -> [f64; 2] {
    let cos_i = -(d[0] * n[0] + d[1] * n[1]);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    assert!(
        sin2_t < 1.0,
        "total internal reflection in the reference trace"
    );
    let cos_t = (1.0 - sin2_t).sqrt();
    let k = eta * cos_i - cos_t;
    [eta * d[0] + k * n[0], eta * d[1] + k * n[1]]
}

/// Where the camera ray through horizontal NDC `ndc_x` meets the lamp plane, x, after refracting
/// through the wedge's front (z = 1) and back (z = −1 + x tan α) faces with index `n`.
fn lamp_x_seen_at(ndc_x: f64, n: f64) -> f64 {
    let norm = |v: [f64; 2]| {
        let l = v[0].hypot(v[1]);
        [v[0] / l, v[1] / l]
    };
    let d = norm([ndc_x * f64::from(TAN_HALF_X), -1.0]);
    // Front face.
    let t = (f64::from(CAMERA_Z) - 1.0) / -d[1];
    let p = [d[0] * t, 1.0];
    let d = refract(d, [0.0, 1.0], 1.0 / n);
    // Back face: z − x tan α = −1, outward normal (tan α, −1)/|…|, which faces the ray inside.
    let ta = f64::from(WEDGE_DEG).to_radians().tan();
    let t = (-1.0 - p[1] + p[0] * ta) / (d[1] - d[0] * ta);
    let p = [p[0] + t * d[0], p[1] + t * d[1]];
    let n_out = norm([ta, -1.0]);
    let d = refract(d, [-n_out[0], -n_out[1]], n);
    // Lamp plane.
    let t = (f64::from(LAMP_Z) - p[1]) / d[1];
    p[0] + t * d[0]
}

/// The pixel column (fractional, centres at i + ½ − ½ = i) at which the strip centre appears
/// through glass of index `n`, by bisection on the reference trace.
fn predicted_column(n: f64) -> f64 {
    let target = f64::from(LAMP_X);
    let (mut lo, mut hi) = (-1.0f64, 1.0f64);
    let f = |x: f64| lamp_x_seen_at(x, n) - target;
    assert!(f(lo) * f(hi) < 0.0, "the strip is in view");
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (0.5 * (lo + hi) + 1.0) * WIDTH as f64 / 2.0 - 0.5
}

/// Luminance centroid of the image, in pixel columns.
fn centroid_column(out: &unweave::integrator::RenderOutput) -> f64 {
    let y = luminances(out);
    let (mut w, mut wx) = (0.0, 0.0);
    for (i, l) in y.iter().enumerate() {
        w += l.max(0.0);
        wx += l.max(0.0) * (i % out.width) as f64;
    }
    assert!(w > 0.0, "the strip is visible through the wedge");
    wx / w
}

/// n(λ) of `KHR_materials_dispersion` as its README states it.
fn khr_dispersion_ior(n_d: f64, dispersion: f64, lambda_nm: f64) -> f64 {
    if dispersion == 0.0 {
        return n_d;
    }
    let v_d = 20.0 / dispersion;
    (n_d + (n_d - 1.0) / v_d * (523_655.0 / (lambda_nm * lambda_nm) - 1.5168)).max(1.0)
}

#[test]
fn khr_materials_dispersion_refracts_each_wavelength_by_its_abbe_law() {
    let o = Options {
        spp: 128,
        max_depth: 6,
        ..Options::default()
    };
    let (n_d, dispersion) = (1.5, 2.0);
    let render = |d: f32, laser_nm: f32, spectral: bool| {
        let scene = laser_wedge_scene(n_d as f32, d, laser_nm).scene();
        let out = if spectral {
            render_scene_sized::<Spectral>(&scene, &o, WIDTH, HEIGHT)
        } else {
            render_scene_sized::<Rgb>(&scene, &o, WIDTH, HEIGHT)
        };
        centroid_column(&out)
    };
    let mut columns = Vec::new();
    for laser_nm in [450.0, 650.0] {
        let n = khr_dispersion_ior(n_d, dispersion, f64::from(laser_nm));
        let want = predicted_column(n);
        let got = render(dispersion as f32, laser_nm, true);
        assert!(
            (got - want).abs() < 0.4,
            "spectral, {laser_nm} nm: strip at column {got:.2}, the trace with n = {n:.5} puts it at {want:.2}"
        );
        eprintln!("{laser_nm} nm: n {n:.5} column {got:.3} predicted {want:.3}");
        columns.push(got);
    }
    // The two lines part by many pixels: the test would see a missing or halved dispersion.
    let spread = predicted_column(khr_dispersion_ior(n_d, dispersion, 450.0))
        - predicted_column(khr_dispersion_ior(n_d, dispersion, 650.0));
    assert!(
        spread.abs() > 6.0,
        "geometry resolves the dispersion ({spread:.2} px)"
    );
    // Without dispersion, and in RGB mode, every wavelength refracts alike: at n_d and at
    // n(589.3 nm) respectively.
    let want = predicted_column(n_d);
    let got = render(0.0, 450.0, true);
    assert!(
        (got - want).abs() < 0.4,
        "dispersion 0: column {got:.2}, want {want:.2}"
    );
    let want = predicted_column(khr_dispersion_ior(n_d, dispersion, 589.3));
    for laser_nm in [450.0, 650.0] {
        let got = render(dispersion as f32, laser_nm, false);
        assert!(
            (got - want).abs() < 0.4,
            "RGB mode, {laser_nm} nm: column {got:.2}, want {want:.2} (no dispersion)"
        );
    }
}

/// A sheet whose base transmits diffusely (`KHR_materials_diffuse_transmission` 1) beside a weak
/// dispersive refracting interface (`KHR_materials_transmission` 0.05 into a
/// `KHR_materials_volume`, `KHR_materials_dispersion` 5), in front of a white emitter. Only the
/// refraction bends light by wavelength; the lambertian transmission (η = 1) does not, so after it
/// all four hero wavelengths go on. The refracted paths, terminated to their hero wavelength, still
/// make the pixels' colour noise 3.3× that of the same sheet without dispersion (16 spp, 32²
/// px); terminating after the lambertian transmission too made it 5.5×.
#[test]
fn diffuse_transmission_keeps_all_four_wavelengths_beside_a_dispersive_refraction() {
    let colour_noise = |dispersion: f64| {
        let mut g = GltfBuilder::default();
        let emitter = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], 400.0)), None);
        g.square([0.0, 0.0, 0.0], 20.0, 1, false, emitter);
        for e in [
            "KHR_materials_transmission",
            "KHR_materials_volume",
            "KHR_materials_dispersion",
            "KHR_materials_diffuse_transmission",
        ] {
            g.use_ext(e);
        }
        g.materials.push(json!({
            "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extensions": {
                "KHR_materials_transmission": {"transmissionFactor": 0.05},
                "KHR_materials_volume": {"thicknessFactor": 0.01},
                "KHR_materials_dispersion": {"dispersion": dispersion},
                "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 1.0}
            }
        }));
        let sheet = g.materials.len() - 1;
        g.square([0.0, 0.6, 0.0], 20.0, 1, false, sheet);
        g.camera([0.0, 2.0, 0.0], LOOK_DOWN, 0.5);
        let out = render_scene::<Spectral>(
            &g.scene(),
            &Options {
                res: 32,
                spp: 16,
                ..Options::default()
            },
        );
        // Spread of the pixels' red-to-green ratio in the working space.
        let ratios: Vec<f64> = out
            .rgb
            .iter()
            .map(|c| f64::from(c.x) / f64::from(c.y))
            .collect();
        let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
        (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / ratios.len() as f64).sqrt()
    };
    let (without, with) = (colour_noise(0.0), colour_noise(5.0));
    assert!(
        with < 4.0 * without,
        "colour noise {with} with dispersion against {without} without"
    );
}
