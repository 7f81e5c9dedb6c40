//! `KHR_materials_iridescence` rendered: a smooth black dielectric (IOR 1.5) under a thin film,
//! seen head-on under a uniform environment, reflects the film's Airy reflectance — checked
//! against the quarter-wave anti-reflection formula R = ((n₁n₃ − n₂²)/(n₁n₃ + n₂²))² (Hecht,
//! *Optics*, §9.9.1), which does not depend on the renderer's thin-film code.

mod common;

use common::*;
use glam::Vec3;
use serde_json::json;
use unweave::scene::{ColorSpec, Environment};
use unweave::spectrum::carrier::{Rgb, Spectral};
use unweave::spectrum::Spectrum;

/// A plane with the film (`film_ior`, thickness in nm; factor 1) over a black IOR-1.5
/// dielectric, looked at straight down.
fn film_plane(film_ior: f32, thickness_nm: f32) -> GltfBuilder {
    let mut g = GltfBuilder::default();
    g.use_ext("KHR_materials_iridescence");
    g.use_ext("KHR_materials_ior");
    g.materials.push(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {
            "KHR_materials_ior": {"ior": 1.5},
            "KHR_materials_iridescence": {"iridescenceFactor": 1.0, "iridescenceIor": film_ior, "iridescenceThicknessMaximum": thickness_nm}
        }
    }));
    let m = g.materials.len() - 1;
    g.square([0.0, 0.0, 0.0], 50.0, 1, false, m);
    g.camera([0.0, 5.0, 0.0], LOOK_DOWN, 0.002);
    g
}

/// A uniform environment of luminance `l` whose spectrum is a 2 nm band at `lambda_nm`.
fn narrow_band_sky(l: f32, lambda_nm: f32) -> Environment {
    let band = Spectrum::tabulated(
        vec![
            360.0,
            lambda_nm - 1.5,
            lambda_nm - 1.0,
            lambda_nm + 1.0,
            lambda_nm + 1.5,
            830.0,
        ],
        vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0],
    )
    .unwrap();
    Environment::Uniform(ColorSpec {
        rgb: Vec3::splat(l),
        spectrum: Some(band),
    })
}

fn within(measured: f64, expected: f64, rel: f64, what: &str) {
    let e = (measured - expected) / expected;
    println!("{what}: measured {measured:.6}, expected {expected:.6}, rel. error {e:+.5}");
    assert!(
        e.abs() <= rel,
        "{what}: measured {measured}, expected {expected} ({e:+.5})"
    );
}

#[test]
fn quarter_wave_film_is_the_antireflection_minimum_spectral() {
    // MgF₂-like film (1.38) a quarter wave thick at 550 nm: R = 0.014110; half a wave: the bare
    // 0.04. Under a 550 nm environment of luminance L the plane reads R·L (GGX at roughness 0 is
    // clamped to α = 1e-3, a mirror to within 1e-5 here).
    let (l, lambda) = (1000.0f32, 550.0f32);
    let quarter = lambda / (4.0 * 1.38);
    let r_quarter = ((1.5f64 - 1.38 * 1.38) / (1.5 + 1.38 * 1.38)).powi(2);
    for (thickness, expected, what) in [
        (quarter, r_quarter, "quarter-wave film"),
        (2.0 * quarter, 0.04, "half-wave film"),
    ] {
        let mut scene = film_plane(1.38, thickness).scene();
        scene.environment = Some(narrow_band_sky(l, lambda));
        let out = render_scene::<Spectral>(
            &scene,
            &Options {
                spp: 64,
                ..Options::default()
            },
        );
        // The band is 2 nm wide: R varies by < 0.1 % across it.
        within(mean_luminance(&out), expected * f64::from(l), 0.01, what);
    }
}

#[test]
fn film_colours_stay_within_the_airy_bounds_and_differ_between_modes() {
    // A 300 nm film (IOR 1.3) over the IOR-1.5 dielectric under a white sky. At normal
    // incidence the film reflects between ((r₁₂ − r₂₃)/(1 − r₁₂r₂₃))² = 0.0035 and
    // ((r₁₂ + r₂₃)/(1 + r₁₂r₂₃))² = 0.04 at every wavelength (r₁₂ = −0.3/2.3, r₂₃ = −0.2/2.8), so
    // every channel of both modes lies within those fractions of L (plus the working space's
    // small negative lobes of a saturated colour). Spectral mode integrates the interference over
    // all wavelengths, RGB mode samples it at the primaries' dominant wavelengths: their colours
    // differ (measured: spectral (2.54, 0.40, 2.05), RGB (1.91, 0.59, 1.43): magenta, the minimum
    // near 520 nm where the optical path 2·1.3·300 nm is 1.5 wavelengths).
    let l = 100.0f32;
    let (r12, r23) = (-0.3f32 / 2.3, -0.2f32 / 2.8);
    let lo = ((r12 - r23) / (1.0 - r12 * r23)).powi(2);
    let hi = ((r12 + r23) / (1.0 + r12 * r23)).powi(2);
    let mut scene = film_plane(1.3, 300.0).scene();
    scene.environment = Some(Environment::Uniform(ColorSpec::rgb(Vec3::splat(l))));
    let o = Options {
        spp: 64,
        ..Options::default()
    };
    let mean = |out: &unweave::integrator::RenderOutput| {
        out.rgb.iter().copied().sum::<Vec3>() / out.rgb.len() as f32
    };
    let spectral = mean(&render_scene::<Spectral>(&scene, &o));
    let rgb = mean(&render_scene::<Rgb>(&scene, &o));
    println!(
        "spectral {spectral}, rgb {rgb}, bounds {} .. {}",
        lo * l,
        hi * l
    );
    for c in [spectral, rgb] {
        for v in c.to_array() {
            assert!(
                v > 0.5 * lo * l && v < 1.05 * hi * l,
                "{c} outside {lo}..{hi} × {l}"
            );
        }
    }
    assert!(
        (spectral - rgb).abs().max_element() > 0.2,
        "{spectral} vs {rgb}"
    );
}
