//! Latitude-longitude environment maps (`--environment-map`): orientation, units and
//! importance-sampled lighting, against values worked out from the map's definition.

mod common;

use common::*;
use glam::Vec3;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use unweave::io::{write_exr, ExrImage, ExrLayer};
use unweave::scene::{Environment, EnvironmentMap};
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unweave-envmap-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes a W×H grey map whose texel (i, j) is `f(i, j)` as an EXR with `white_luminance`.
fn write_map(
    path: &Path,
    width: usize,
    height: usize,
    white_luminance: Option<f32>,
    f: impl Fn(usize, usize) -> [f32; 3],
) {
    let texels: Vec<[f32; 3]> = (0..width * height)
        .map(|k| f(k % width, k / width))
        .collect();
    let image = ExrImage {
        chromaticities: None,
        white_luminance,
        ..ExrImage::rgb(width, height, unweave::color::RgbSpace::srgb(), |k| {
            texels[k]
        })
    };
    write_exr(path, &image).unwrap();
}

fn within(measured: f64, expected: f64, rel: f64, what: &str) {
    let e = (measured - expected).abs() / expected.abs().max(1e-12);
    assert!(
        e <= rel,
        "{what}: measured {measured}, expected {expected} (rel. error {e:.4} > {rel})"
    );
}

/// Sun-and-sky map, 64 × 32: a uniform sky of `SKY` cd/m² over the upper hemisphere
/// (rows 0–15 end exactly at the horizon), a 4 × 4-texel "sun" of `SUN` cd/m² at rows 6–9
/// (θ 33.75°–56.25°), columns 20–23, and a black ground.
const SKY: f64 = 50.0;
const SUN: f64 = 5000.0;
fn sun_and_sky(i: usize, j: usize) -> f64 {
    if (6..10).contains(&j) && (20..24).contains(&i) {
        SUN
    } else if j < 16 {
        SKY
    } else {
        0.0
    }
}

/// Irradiance (lux) on an upward-facing plane from the piecewise-constant map: over each texel,
/// ∫∫ L cos θ sin θ dθ dφ = L Δφ (sin² θ₂ − sin² θ₁)/2, summed over the upper hemisphere.
fn sun_and_sky_irradiance_lux() -> f64 {
    let (w, h) = (64usize, 32usize);
    let mut e = 0.0;
    for j in 0..h / 2 {
        let (t1, t2) = (PI * j as f64 / h as f64, PI * (j + 1) as f64 / h as f64);
        let band = (t2.sin().powi(2) - t1.sin().powi(2)) / 2.0;
        for i in 0..w {
            e += sun_and_sky(i, j) * (2.0 * PI / w as f64) * band;
        }
    }
    e
}

fn sun_and_sky_plane<C: Carrier>() {
    let dir = temp_dir(&format!(
        "sun-{}",
        std::any::type_name::<C>().replace("::", "-")
    ));
    let path = dir.join("sun.exr");
    // The file holds a quarter of the radiance; whiteLuminance 2 and scale 2 restore it.
    write_map(&path, 64, 32, Some(2.0), |i, j| {
        [(sun_and_sky(i, j) / 4.0) as f32; 3]
    });
    let map = EnvironmentMap::from_file(&path, 2.0, 0.0).unwrap();
    let rho = 0.5f32;
    let mut g = GltfBuilder::default();
    let m = g.lambertian([rho; 3], None, None);
    g.square([0.0, 0.0, 0.0], 50.0, 1, false, m);
    g.camera([0.0, 5.0, 0.0], LOOK_DOWN, 0.002);
    let mut scene = g.scene();
    scene.environment = Some(Environment::Map(Arc::new(map)));
    let out = render_scene::<C>(
        &scene,
        &Options {
            spp: 256,
            ..Options::default()
        },
    );
    // L = ρ E / π. Bilinear interpolation blurs the sun's and the horizon's edges by half a
    // texel, which lowers E by 0.125 % (quadrature of the interpolated map); at 4096 spp five
    // seeds land within 0.03 % of that, at 256 spp they spread by ±0.3 % (measured +0.32 %
    // with this seed in both modes).
    let expected = f64::from(rho) * sun_and_sky_irradiance_lux() / PI;
    within(
        mean_luminance(&out),
        expected,
        0.01,
        "plane under sun and sky",
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn sun_and_sky_map_lights_a_plane_to_rho_e_over_pi_spectral() {
    sun_and_sky_plane::<Spectral>();
}

#[test]
fn sun_and_sky_map_lights_a_plane_to_rho_e_over_pi_rgb() {
    sun_and_sky_plane::<Rgb>();
}

/// The documented orientation: top row +Y, image centre +Z, edges −Z, u = ¼ at +X, and
/// `rotation_y_deg` turning the map counter-clockwise seen from above. Each camera looks at
/// the map through a tiny field of view; columns carry distinct luminances.
#[test]
fn map_orientation_follows_the_documented_convention() {
    let dir = temp_dir("orient");
    let path = dir.join("columns.exr");
    let (w, h) = (16usize, 8usize);
    // Column i has luminance 10 + i, except the top row (20 cd/m² → +Y) and bottom row (1).
    write_map(&path, w, h, None, |i, j| {
        let v = match j {
            0 => 100.0,
            7 => 1.0,
            _ => 10.0 + i as f32,
        };
        [v; 3]
    });
    // Camera looking along `look` (a rotation taking −Z onto it).
    let seen = |rotation_y_deg: f32, camera_rotation: [f32; 4]| {
        let map = EnvironmentMap::from_file(&path, 1.0, rotation_y_deg).unwrap();
        let mut g = GltfBuilder::default();
        let m = g.lambertian([0.5; 3], None, None);
        // A speck far below, only so the scene is not empty.
        g.square([0.0, -1000.0, 0.0], 0.001, 1, false, m);
        g.camera([0.0, 0.0, 0.0], camera_rotation, 0.001);
        let mut scene = g.scene();
        scene.environment = Some(Environment::Map(Arc::new(map)));
        mean_luminance(&render_scene::<Rgb>(
            &scene,
            &Options {
                res: 2,
                spp: 4,
                ..Options::default()
            },
        ))
    };
    let (s, c) = (
        std::f32::consts::FRAC_1_SQRT_2,
        std::f32::consts::FRAC_1_SQRT_2,
    );
    // Rotations of the camera's −Z view: about +Y by 180° looks along +Z; by −90° along +X.
    let look_pos_z = [0.0, 1.0, 0.0, 0.0];
    let look_pos_x = [0.0, -s, 0.0, c];
    let look_up = [s, 0.0, 0.0, c];
    // Texel centres: column i at u = (i + ½)/16. +Z is u = ½, between columns 7 and 8.
    within(
        seen(0.0, look_pos_z),
        10.0 + 7.5,
        1e-3,
        "+Z at the image centre",
    );
    // +X at u = ¼ = between columns 3 and 4.
    within(seen(0.0, look_pos_x), 10.0 + 3.5, 1e-3, "+X a quarter in");
    // −Z at the seam: halfway between column 15 and column 0.
    within(seen(0.0, IDENTITY), 10.0 + 7.5, 1e-3, "−Z at the seam");
    // Straight up: the top row, clamped at the pole.
    within(seen(0.0, look_up), 100.0, 1e-3, "+Y at the top row");
    // Rotating the map by +90° about +Y brings its +Z (u = ½) to world +X, and its −X
    // (u = ¾, between columns 11 and 12) to world +Z.
    within(
        seen(90.0, look_pos_x),
        10.0 + 7.5,
        1e-3,
        "rotated: map +Z at world +X",
    );
    within(
        seen(90.0, look_pos_z),
        10.0 + 11.5,
        1e-3,
        "rotated: map −X at world +Z",
    );
    std::fs::remove_dir_all(dir).ok();
}

/// A constant map is the uniform environment: a Lambertian plane reads ρ L in spectral mode too,
/// with the map's colour (not only its luminance) carried through the uplift.
#[test]
fn constant_coloured_map_matches_the_uniform_environment() {
    let dir = temp_dir("constant");
    let path = dir.join("constant.exr");
    let rgb = [30.0f32, 20.0, 10.0];
    write_map(&path, 8, 4, None, |_, _| rgb);
    let render = |env: Environment| {
        let mut g = GltfBuilder::default();
        let m = g.lambertian([0.5; 3], None, None);
        g.square([0.0, 0.0, 0.0], 50.0, 1, false, m);
        g.camera([0.0, 5.0, 0.0], LOOK_DOWN, 0.002);
        let mut scene = g.scene();
        scene.environment = Some(env);
        let out = render_scene::<Spectral>(
            &scene,
            &Options {
                spp: 256,
                ..Options::default()
            },
        );
        let n = out.rgb.len() as f32;
        out.rgb.iter().copied().sum::<Vec3>() / n
    };
    let map = render(Environment::Map(Arc::new(
        EnvironmentMap::from_file(&path, 1.0, 0.0).unwrap(),
    )));
    let uniform = render(Environment::Uniform(unweave::scene::ColorSpec::rgb(
        Vec3::from(rgb),
    )));
    // Expected ρ·RGB = (15, 10, 5) within the spectral round trip and noise (measured ≤ 0.5 %).
    for c in 0..3 {
        let expected = 0.5 * f64::from(rgb[c]);
        within(f64::from(map[c]), expected, 0.02, "map channel");
        within(f64::from(uniform[c]), expected, 0.02, "uniform channel");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_environment_maps_are_clear_errors() {
    let dir = temp_dir("bad");
    let missing = dir.join("missing.exr");
    let e = EnvironmentMap::from_file(&missing, 1.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.exr"), "{e}");
    let garbage = dir.join("garbage.exr");
    std::fs::write(&garbage, b"not an exr").unwrap();
    let e = EnvironmentMap::from_file(&garbage, 1.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("garbage.exr") && e.contains("OpenEXR"), "{e}");
    let ok = dir.join("ok.exr");
    write_map(&ok, 4, 2, None, |_, _| [1.0; 3]);
    let e = EnvironmentMap::from_file(&ok, -1.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("ok.exr") && e.contains("scale"), "{e}");
    // A layer without B.
    let rg = dir.join("rg.exr");
    let image = ExrImage {
        width: 4,
        height: 2,
        layers: vec![ExrLayer::new(
            "",
            vec![("R".into(), vec![1.0; 8]), ("G".into(), vec![1.0; 8])],
        )],
        chromaticities: None,
        white_luminance: None,
        attributes: Vec::new(),
        half: false,
    };
    write_exr(&rg, &image).unwrap();
    let e = EnvironmentMap::from_file(&rg, 1.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("rg.exr") && e.contains("R, G and B"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

/// The command line: a negative rotation parses, the map lights the render, and a uniform
/// `--environment` together with a map is refused.
#[test]
fn environment_map_options_on_the_command_line() {
    let dir = temp_dir("cli");
    let map = dir.join("sky.exr");
    write_map(&map, 16, 8, None, |_, j| {
        [if j < 4 { 100.0 } else { 0.0 }; 3]
    });
    let out = dir.join("out.exr");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/punctual.gltf");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_unweave"))
            .args(["render", scene, "-o"])
            .arg(&out)
            .args(["--res", "8x8", "--spp", "4", "-q"])
            .args(extra)
            .output()
            .unwrap()
    };
    let map_arg = map.to_str().unwrap();
    let ok = run(&[
        "--environment-map",
        map_arg,
        "--environment-rotation",
        "-30",
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(out.exists());
    let both = run(&["--environment-map", map_arg, "--environment", "10"]);
    assert!(!both.status.success());
    let err = String::from_utf8_lossy(&both.stderr);
    assert!(err.contains("--environment"), "{err}");
    // The quiet map gives no warning; one with negative components (outside Rec.709) says how
    // many texels were clipped, and whether anything is left.
    assert!(!String::from_utf8_lossy(&ok.stderr).contains("warning"));
    let negative = dir.join("negative.exr");
    write_map(&negative, 16, 8, None, |i, _| {
        [if i < 4 { -10.0 } else { 1.0 }, 1.0, 1.0]
    });
    let clipped = run(&["--environment-map", negative.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&clipped.stderr);
    assert!(clipped.status.success(), "{err}");
    assert!(
        err.contains("32 of 128 texels have negative components") && !err.contains("is black"),
        "{err}"
    );
    write_map(&negative, 16, 8, None, |_, _| [-10.0, -1.0, -1.0]);
    let black = run(&["--environment-map", negative.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&black.stderr);
    assert!(
        err.contains("128 of 128 texels") && err.contains("the map is black"),
        "{err}"
    );
    let missing = run(&["--environment-map", "no-such-map.exr"]);
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(
        !missing.status.success() && err.contains("no-such-map.exr"),
        "{err}"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// A Radiance .hdr map reads as the same radiance as the EXR it was made from (RGBE keeps 8 bits
/// of mantissa per channel: within 1 %), scaled by --environment-scale.
#[test]
fn radiance_hdr_maps_read_like_exr() {
    let dir = temp_dir("hdr");
    let (w, h) = (8usize, 4usize);
    let value = |i: usize, j: usize| [1.0 + i as f32 * 0.5, 2.0 + j as f32, 0.25 * (i + j) as f32];
    let exr = dir.join("map.exr");
    write_map(&exr, w, h, None, value);
    let hdr = dir.join("map.hdr");
    let pixels: Vec<image::Rgb<f32>> = (0..w * h)
        .map(|k| image::Rgb(value(k % w, k / w)))
        .collect();
    let file = std::io::BufWriter::new(std::fs::File::create(&hdr).unwrap());
    image::codecs::hdr::HdrEncoder::new(file)
        .encode(&pixels, w, h)
        .unwrap();
    let from_exr = EnvironmentMap::from_file(&exr, 3.0, 0.0).unwrap();
    let from_hdr = EnvironmentMap::from_file(&hdr, 3.0, 0.0).unwrap();
    assert_eq!((from_hdr.width, from_hdr.height), (w, h));
    for (a, b) in from_exr.texels_rec709.iter().zip(&from_hdr.texels_rec709) {
        assert!(
            (*a - *b).abs().max_element() <= 0.01 * a.max_element(),
            "{a} vs {b}"
        );
    }
    // The same file under the `#?RGBE` signature (Mitsuba's, pbrt's, stb_image_write's).
    let rgbe = dir.join("rgbe.hdr");
    let radiance = std::fs::read(&hdr).unwrap();
    let body = radiance
        .strip_prefix(b"#?RADIANCE".as_slice())
        .expect("the encoder writes #?RADIANCE");
    std::fs::write(&rgbe, [b"#?RGBE".as_slice(), body].concat()).unwrap();
    let from_rgbe = EnvironmentMap::from_file(&rgbe, 3.0, 0.0).unwrap();
    assert_eq!(from_rgbe.texels_rec709, from_hdr.texels_rec709);
    let (i, j) = (5, 2);
    let expected = Vec3::from(value(i, j)) * 3.0;
    assert!(
        (from_exr.texels_rec709[j * w + i] - expected)
            .abs()
            .max_element()
            < 1e-5
    );
    let garbage = dir.join("garbage.hdr");
    std::fs::write(&garbage, b"#?RADIANCE\nnot really\n").unwrap();
    let e = EnvironmentMap::from_file(&garbage, 1.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("garbage.hdr") && e.contains("Radiance"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

/// Alpha cut-outs: a camera ray passes up to 63 fully cut-out layers and sees the sky behind;
/// the 64th layer in a row is treated as opaque (documented limit), so the ray is shaded there
/// (ρ L under the uniform sky in front of it) instead of escaping to the sky.
#[test]
fn the_64th_cut_out_layer_is_opaque_and_does_not_leak_the_sky() {
    let (l_env, rho) = (100.0f32, 0.5f32);
    let seen = |layers: usize| {
        let mut g = GltfBuilder::default();
        let m = g.lambertian([rho; 3], None, None);
        g.materials[m]["alphaMode"] = serde_json::json!("MASK");
        g.materials[m]["pbrMetallicRoughness"]["baseColorFactor"][3] = serde_json::json!(0.0);
        for k in 0..layers {
            g.square([0.0, 0.0, -1.0 - 0.01 * k as f32], 1.0, 2, false, m);
        }
        g.camera([0.0, 0.0, 0.0], IDENTITY, 0.01);
        let mut scene = g.scene();
        scene.environment = Some(Environment::Uniform(unweave::scene::ColorSpec::rgb(
            Vec3::splat(l_env),
        )));
        mean_luminance(&render_scene::<Rgb>(
            &scene,
            &Options {
                res: 2,
                spp: 64,
                ..Options::default()
            },
        ))
    };
    within(
        seen(63),
        f64::from(l_env),
        1e-4,
        "63 cut-out layers: the sky",
    );
    within(
        seen(64),
        f64::from(rho * l_env),
        0.02,
        "64 layers: the last one, shaded",
    );
}
