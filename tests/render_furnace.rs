//! White-furnace tests: objects in a uniform environment of radiance L, rendered with both
//! carriers, against references computed here from the published formulas (not from the
//! renderer's BSDF code).
//!
//! - An energy-conserving, non-absorbing object (Lambertian albedo 1, a smooth IOR-1.5
//!   dielectric, a glTF mirror of white base colour) is invisible: every pixel reads L.
//! - A smooth conductor of complex IOR η + i k reflects F(cos θ) L, F from the Fresnel equations
//!   for a conducting medium (Born & Wolf, *Principles of Optics*, 7th ed., §14.2, written with
//!   the a², b² substitution).
//! - A rough GGX surface with F = 1 reflects E(μo) L with E the single-scattering directional
//!   albedo `E(μo) = ∫ D(h) G2(ωo, ωi) / (4 μo) dωi` over the upper hemisphere: Trowbridge–Reitz
//!   D (Walter et al. 2007 eq. 33), height-correlated Smith `G2 = 1/(1 + Λ(ωo) + Λ(ωi))` with
//!   `Λ = (√(1 + α² tan²θ) − 1)/2` (Heitz 2014, JCGT 3(2), eqs. 72 and 99), α = roughness² (glTF
//!   2.0 Appendix B.3.2). It is integrated over the half vector with the GGX inverse CDF
//!   `tan²θh = α² ξ/(1 − ξ)` (Walter et al. 2007 eq. 35), for which `D cos θh dωh = dξ dφ/2π`, and
//!   `dωi = 4 (ωo·h) dωh`.
//! - The glTF BRDF with metallic 0 (Appendix B.3.5 `fresnel_mix`): `f = (1 − F) ρ/π + F D V`
//!   with `F = f0 + (1 − f0)(1 − |v·h|)⁵`, f0 = 0.04, `V = G2/(4 μo μi)`; its directional albedo is
//!   integrated the same way (the diffuse part over cosine-weighted directions).
//! - `KHR_materials_clearcoat` (the extension's README, "Implementation"): the coated material is
//!   `(1 − c F_c) f_base + c F_c D V` with `F_c = 0.04 + 0.96 (1 − μo)⁵` at the view angle, so its
//!   albedo is `(1 − c F_c(μo)) E_base(μo) + c F_c(μo) E(μo)` with E the GGX albedo above at the
//!   coat's α. Over a black base without specular (`KHR_materials_specular` factor 0) only the
//!   coat's term remains.
//! - `KHR_materials_sheen` (the extension's README, "Implementation"): the Charlie sheen
//!   `D = (2 + 1/α) sin^(1/α)θh / 2π` (Estevez & Kulla 2017) with the README's visibility
//!   `V = 1/((1 + Λ(μo) + Λ(μi)) 4 μo μi)`, α = sheenRoughness², Λ from the README's fitted
//!   l(x); its directional albedo E(μo) = ∫ D V μi dωi is integrated here by the midpoint rule in
//!   (μi = 1 − t², φ). Over a black base (base colour 0, metallic 0, specular 0) a white sheen
//!   reflects E(μo); over a white Lambertian-like base (specular 0) the layering
//!   `sheen + base (1 − E(μo))` reflects everything, so the object vanishes.
//! - `KHR_materials_anisotropy`: a white metal (F = 1) with α_t = mix(α, 1, strength²) along the
//!   anisotropy direction and α_b = α across it reflects E(ωo) L, the single-scattering albedo of
//!   the anisotropic GGX: D from Heitz 2014 eq. 85 (through its slope distribution
//!   `P22 = 1/(π α_x α_y (1 + x̃²/α_x² + ỹ²/α_y²)²)`), `Λ = (√(1 + (α_x² ω_x² + α_y² ω_y²)/ω_z²)
//!   − 1)/2` (eq. 86) and G2 of eq. 99. It is integrated over slopes `(x̃, ỹ) = r (α_x cos φ,
//!   α_y sin φ)`, `r² = ξ/(1 − ξ)`, for which `P22 dx̃ dỹ = D cos θh dωh = dξ dφ/2π`; cross-checked
//!   by a direct midpoint integration over ωi. The view's azimuth relative to the direction
//!   decides E.
//!
//! Tolerances: each assertion states the relative error measured at these seeds and sample
//! counts and the per-image standard error σ estimated from the pixel spread; the tolerance is a
//! few σ and always below 2 %.

mod common;

use common::*;
use glam::Vec3;
use serde_json::{json, Value};
use std::f64::consts::PI;
use unweave::integrator::RenderOutput;
use unweave::scene::{ColorSpec, Environment, Scene};
use unweave::spectrum::carrier::{Carrier, Rgb, Spectral};

/// Environment radiance (luminance, cd/m²).
const L_ENV: f32 = 100.0;

fn with_environment(g: &GltfBuilder) -> Scene {
    let mut s = g.scene();
    s.environment = Some(Environment::Uniform(ColorSpec::rgb(Vec3::splat(L_ENV))));
    s
}

/// Image statistics: mean luminance, its standard error from the pixel spread, and the largest
/// per-pixel deviation from `expected`, relative to `expected`.
struct Stats {
    mean: f64,
    sigma_rel: f64,
    worst_pixel_rel: f64,
}

fn stats(out: &RenderOutput, expected: f64) -> Stats {
    let y = luminances(out);
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let var = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let worst = y
        .iter()
        .map(|v| (v - expected).abs() / expected)
        .fold(0.0, f64::max);
    Stats {
        mean,
        sigma_rel: (var / n).sqrt() / expected,
        worst_pixel_rel: worst,
    }
}

/// Asserts |mean − expected| ≤ `tol` · expected and prints what was measured.
fn check_mean(s: &Stats, expected: f64, tol: f64, what: &str) {
    let e = (s.mean - expected) / expected;
    println!(
        "{what}: mean {:.5}, expected {expected:.5}, rel. error {:+.5}, σ {:.5}, worst pixel {:.4}",
        s.mean, e, s.sigma_rel, s.worst_pixel_rel
    );
    assert!(
        e.abs() <= tol,
        "{what}: measured {}, expected {expected} (rel. error {e:+.5}, tolerance {tol}, σ {:.5})",
        s.mean,
        s.sigma_rel
    );
}

// ---------------------------------------------------------------------------------------------
// Independent references
// ---------------------------------------------------------------------------------------------

/// Unpolarised reflectance of a conductor n + i k at incidence cos θ (Born & Wolf §14.2 in the
/// a², b² form: Rs = (a²+b² − 2a cos θ + cos²θ)/(a²+b² + 2a cos θ + cos²θ),
/// Rp = Rs (a²+b² − 2a sin θ tan θ + sin²θ tan²θ)/(a²+b² + 2a sin θ tan θ + sin²θ tan²θ)).
fn conductor_fresnel(cos: f64, n: f64, k: f64) -> f64 {
    let sin2 = 1.0 - cos * cos;
    let t = n * n - k * k - sin2;
    let a2b2 = (t * t + 4.0 * n * n * k * k).sqrt();
    let a = (0.5 * (a2b2 + t)).max(0.0).sqrt();
    let rs = (a2b2 - 2.0 * a * cos + cos * cos) / (a2b2 + 2.0 * a * cos + cos * cos);
    if cos <= 0.0 {
        return 1.0;
    }
    let st = sin2 / cos; // sin θ tan θ
    let rp = rs * (a2b2 - 2.0 * a * st + st * st) / (a2b2 + 2.0 * a * st + st * st);
    0.5 * (rs + rp)
}

/// Smith Λ for isotropic GGX at cos θ (Heitz 2014 eq. 72).
fn smith_lambda(alpha: f64, cos: f64) -> f64 {
    let tan2 = (1.0 - cos * cos).max(0.0) / (cos * cos);
    0.5 * ((1.0 + alpha * alpha * tan2).sqrt() - 1.0)
}

/// ∫ over the upper hemisphere of ωi of `D(h) G2(ωo, ωi) / (4 μo) · weight(ωo·h)`, through the
/// half vector h with the GGX inverse CDF (see the module docs). `mu_o` = cos θo.
fn ggx_specular_albedo(alpha: f64, mu_o: f64, weight: impl Fn(f64) -> f64) -> f64 {
    let wo = [(1.0 - mu_o * mu_o).sqrt(), 0.0, mu_o];
    let (nx, np) = (4000, 256);
    let lo = smith_lambda(alpha, mu_o);
    let mut sum = 0.0;
    for i in 0..nx {
        let xi = (i as f64 + 0.5) / nx as f64;
        let tan2 = alpha * alpha * xi / (1.0 - xi);
        let cos_h = 1.0 / (1.0 + tan2).sqrt();
        let sin_h = (1.0 - cos_h * cos_h).sqrt();
        for j in 0..np {
            let phi = 2.0 * PI * (j as f64 + 0.5) / np as f64;
            let h = [sin_h * phi.cos(), sin_h * phi.sin(), cos_h];
            let o_h = wo[0] * h[0] + wo[2] * h[2];
            if o_h <= 0.0 {
                continue;
            }
            let mu_i = 2.0 * o_h * h[2] - wo[2];
            if mu_i <= 0.0 {
                continue;
            }
            let g2 = 1.0 / (1.0 + lo + smith_lambda(alpha, mu_i));
            // D G2/(4 μo) dωi = D G2/(4 μo) · 4 (o·h) dωh = G2 (o·h)/(μo cos θh) · dξ dφ/2π.
            sum += g2 * o_h / (mu_o * cos_h) * weight(o_h);
        }
    }
    sum / (nx * np) as f64
}

/// Schlick's Fresnel `f0 + (1 − f0)(1 − c)⁵` (glTF 2.0 Appendix B.3.4).
fn schlick(f0: f64, c: f64) -> f64 {
    f0 + (1.0 - f0) * (1.0 - c).powi(5)
}

/// Directional albedo of the glTF BRDF with metallic 0, base colour ρ, ior 1.5:
/// `∫ [(1 − F(v·h)) ρ/π + F(v·h) D V] μi dωi` (Appendix B.3.5).
fn gltf_dielectric_albedo(rho: f64, alpha: f64, mu_o: f64) -> f64 {
    let f0 = 0.04;
    let specular = ggx_specular_albedo(alpha, mu_o, |c| schlick(f0, c));
    // Diffuse: ρ/π μi dωi = ρ d(u) dφ/π over the unit disk u = sin²θi ∈ [0, 1] (μi dωi =
    // ½ d(sin²θ) dφ); h = normalize(ωo + ωi).
    let wo = [(1.0 - mu_o * mu_o).sqrt(), 0.0, mu_o];
    let (nu, np) = (1000, 512);
    let mut diffuse = 0.0;
    for i in 0..nu {
        let u = (i as f64 + 0.5) / nu as f64;
        let (sin_i, cos_i) = (u.sqrt(), (1.0 - u).sqrt());
        for j in 0..np {
            let phi = 2.0 * PI * (j as f64 + 0.5) / np as f64;
            let wi = [sin_i * phi.cos(), sin_i * phi.sin(), cos_i];
            let h = [wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]];
            let len = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            let v_h = (wo[0] * h[0] + wo[1] * h[1] + wo[2] * h[2]) / len;
            diffuse += 1.0 - schlick(f0, v_h);
        }
    }
    // ∫ ρ/π μi dωi = ρ/π · ½ ∫du ∫dφ → mean over the grid × ρ/π · ½ · 2π = ρ · mean.
    specular + rho * diffuse / (nu * np) as f64
}

// ---------------------------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------------------------

/// A material pushed as raw glTF JSON, with the extensions it names declared.
fn material(g: &mut GltfBuilder, m: Value) -> usize {
    if let Some(ext) = m.get("extensions").and_then(Value::as_object) {
        for k in ext.keys() {
            let name: &'static str = match k.as_str() {
                "UNWEAVE_spectral" => "UNWEAVE_spectral",
                "KHR_materials_emissive_strength" => "KHR_materials_emissive_strength",
                "KHR_materials_transmission" => "KHR_materials_transmission",
                "KHR_materials_specular" => "KHR_materials_specular",
                "KHR_materials_clearcoat" => "KHR_materials_clearcoat",
                "KHR_materials_sheen" => "KHR_materials_sheen",
                "KHR_materials_anisotropy" => "KHR_materials_anisotropy",
                other => panic!("add {other} to the test's extension list"),
            };
            g.use_ext(name);
        }
    }
    g.materials.push(m);
    g.materials.len() - 1
}

/// glTF metallic-roughness material of base colour ρ (grey).
fn gltf_metal_rough(rho: f32, metallic: f32, roughness: f32) -> Value {
    json!({"pbrMetallicRoughness": {"baseColorFactor": [rho, rho, rho, 1.0], "metallicFactor": metallic, "roughnessFactor": roughness}})
}

/// `UNWEAVE_spectral` conductor with wavelength-independent η and k.
fn conductor(eta: f32, k: f32, roughness: f32) -> Value {
    let flat = |v: f32| json!({"wavelengths": [360, 830], "values": [v, v]});
    json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 1.0, "roughnessFactor": roughness},
        "extensions": {"UNWEAVE_spectral": {"model": "conductor", "conductor": {"eta": flat(eta), "k": flat(k)}}}
    })
}

/// A unit sphere at the origin, filling most of a 16 × 16 view from +Z, in the environment.
fn sphere_scene(m: Value) -> Scene {
    let mut g = GltfBuilder::default();
    let mat = material(&mut g, m);
    g.sphere([0.0; 3], 1.0, 48, 24, false, mat);
    g.camera([0.0, 0.0, 4.0], IDENTITY, 0.6);
    with_environment(&g)
}

/// A large plane y = 0 seen at θ from its normal by a narrow camera: every pixel has cos θo = cos θ.
fn tilted_view_scene(m: Value, theta: f32) -> Scene {
    let mut g = GltfBuilder::default();
    let mat = material(&mut g, m);
    g.square([0.0; 3], 50.0, 1, false, mat);
    let eye = [5.0 * theta.sin(), 5.0 * theta.cos(), 0.0];
    g.camera(eye, look_along([-eye[0], -eye[1], -eye[2]]), 0.002);
    with_environment(&g)
}

// ---------------------------------------------------------------------------------------------
// Invisible objects
// ---------------------------------------------------------------------------------------------

fn invisible<C: Carrier>(m: Value, o: &Options, tol_mean: f64, tol_pixel: f64, what: &str) {
    let out = render_scene::<C>(&sphere_scene(m), o);
    let s = stats(&out, L_ENV as f64);
    check_mean(&s, L_ENV as f64, tol_mean, what);
    assert!(
        s.worst_pixel_rel <= tol_pixel,
        "{what}: a pixel is {:.4} away from L (tolerance {tol_pixel})",
        s.worst_pixel_rel
    );
}

fn lambertian_white() -> Value {
    json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
        "extensions": {"UNWEAVE_spectral": {"model": "lambertian"}}
    })
}

/// A dark grey base colour, uplifted to a spectrum, reflects its own fraction of the light: with
/// the uplift table interpolated linearly in brightness, 0.0027 reflected 6 % too little, 0.01
/// 2.2 % and 0.18 0.28 % (spectral mode only; RGB mode multiplies the value itself).
#[test]
fn dark_grey_base_colours_reflect_their_value_spectral() {
    let o = Options {
        res: 8,
        spp: 64,
        max_depth: 2,
        ..Options::default()
    };
    for g in [0.0027f32, 0.01, 0.05, 0.18] {
        let m = json!({
            "pbrMetallicRoughness": {"baseColorFactor": [g, g, g, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extensions": {"UNWEAVE_spectral": {"model": "lambertian"}}
        });
        let out = render_scene::<Spectral>(&tilted_view_scene(m, 0.3), &o);
        let expected = f64::from(g * L_ENV);
        // Measured −0.018 % at each value (the same samples; σ 0.076 %).
        check_mean(&stats(&out, expected), expected, 1e-3, &format!("grey {g}"));
    }
}

#[test]
fn lambertian_albedo_one_sphere_vanishes_rgb() {
    invisible::<Rgb>(
        lambertian_white(),
        &Options {
            res: 16,
            spp: 64,
            ..Options::default()
        },
        // Measured −0.075 % (σ 0.063 %); worst pixel 3.9 % at 64 spp (σ per pixel ≈ 1 %).
        0.003,
        0.1,
        "Lambertian sphere, rgb",
    );
}

#[test]
fn lambertian_albedo_one_sphere_vanishes_spectral() {
    invisible::<Spectral>(
        lambertian_white(),
        &Options {
            res: 16,
            spp: 64,
            ..Options::default()
        },
        // Measured −0.086 % (σ 0.063 %); worst pixel 3.8 %.
        0.003,
        0.1,
        "Lambertian sphere, spectral",
    );
}

fn glass() -> Value {
    json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {"UNWEAVE_spectral": {"model": "dielectric", "ior": 1.5}}
    })
}

fn deep() -> Options {
    Options {
        res: 16,
        spp: 64,
        // Facets let a few paths circle inside the glass by total internal reflection for
        // hundreds of bounces: at depth 200, 0.07 % of the paths were still inside.
        max_depth: 1000,
        rr_depth: 1000,
        seed: 2,
        ..Options::default()
    }
}

#[test]
fn smooth_glass_sphere_vanishes_rgb() {
    // Exact: every path that leaves the glass carries L (measured 0.0000 %, σ 0, worst pixel 0).
    invisible::<Rgb>(glass(), &deep(), 1e-4, 1e-4, "glass sphere, rgb");
}

#[test]
fn smooth_glass_sphere_vanishes_spectral() {
    // Measured −0.021 % (σ 0.004 %), worst pixel 0.15 %: the transmission tint is the uplifted
    // white baseColor, 1 within 3e-3 by design of the sigmoid fit (spectrum::uplift's
    // grey_uplifts_to_a_flat_spectrum), about 1 − 1e-4 per crossing here; the environment alone
    // reads −0.002 % with the same seeds.
    invisible::<Spectral>(glass(), &deep(), 1e-3, 0.01, "glass sphere, spectral");
}

#[test]
fn gltf_white_mirror_sphere_vanishes_rgb() {
    invisible::<Rgb>(
        gltf_metal_rough(1.0, 1.0, 0.0),
        &deep(),
        // Measured +0.001 % (σ 0.014 %); worst pixel 1.5 % (α clamped to 1e-3: not a delta).
        1e-3,
        0.05,
        "glTF white metal, roughness 0, rgb",
    );
}

#[test]
fn gltf_white_mirror_sphere_vanishes_spectral() {
    invisible::<Spectral>(
        gltf_metal_rough(1.0, 1.0, 0.0),
        &deep(),
        // Measured −0.011 % (σ 0.015 %); worst pixel 1.7 %.
        1e-3,
        0.05,
        "glTF white metal, roughness 0, spectral",
    );
}

// ---------------------------------------------------------------------------------------------
// Smooth conductor
// ---------------------------------------------------------------------------------------------

/// η, k of the test conductor (about gold at 550 nm, Johnson & Christy 1972).
const ETA: f32 = 0.43;
const K: f32 = 2.455;

fn smooth_conductor_at_angles<C: Carrier>(tol: f64) {
    for deg in [0.0f32, 45.0, 70.0, 85.0] {
        let theta = deg.to_radians();
        let out = render_scene::<C>(
            &tilted_view_scene(conductor(ETA, K, 0.0), theta),
            &Options {
                spp: 16,
                max_depth: 4,
                ..Options::default()
            },
        );
        let expected = L_ENV as f64 * conductor_fresnel(theta.cos() as f64, ETA as f64, K as f64);
        check_mean(
            &stats(&out, expected),
            expected,
            tol,
            &format!("smooth conductor at {deg}°"),
        );
    }
}

#[test]
fn smooth_conductor_reflects_fresnel_rgb() {
    // Measured |error| ≤ 0.0005 % at 0°, 45°, 70°, 85° (no noise: one mirror bounce, RGB).
    smooth_conductor_at_angles::<Rgb>(2e-4);
}

#[test]
fn smooth_conductor_reflects_fresnel_spectral() {
    // Measured +0.057 % at every angle (σ 0.038 %: the wavelength estimate of L, same seeds).
    smooth_conductor_at_angles::<Spectral>(0.002);
}

/// The smooth conductor sphere: the image mean is L minus L (1 − F) over the projected area of
/// the visible facets, summed here over the exact facets the test built (camera far away and
/// narrow, so the view direction is the same for every facet to 1e-4).
fn conductor_sphere<C: Carrier>(tol: f64) {
    let mut g = GltfBuilder::default();
    let mat = material(&mut g, conductor(ETA, K, 0.0));
    let facets = g.sphere([0.0; 3], 1.0, 64, 32, false, mat);
    let (dist, yfov) = (1000.0f32, 2.0f32 * (1.2f32 / 1000.0).atan());
    g.camera([0.0, 0.0, dist], IDENTITY, yfov);
    let scene = with_environment(&g);
    let out = render_scene::<C>(
        &scene,
        &Options {
            res: 24,
            spp: 64,
            max_depth: 4,
            ..Options::default()
        },
    );
    // Film area at the sphere's distance: (2 · 1.2)².
    let film_area = 2.4f64 * 2.4;
    let mut absorbed = 0.0;
    let mut disk = 0.0;
    for [a, b, c] in facets {
        let n = (b - a).cross(c - a);
        let area = 0.5 * n.length() as f64;
        if area == 0.0 {
            continue;
        }
        let mu = (n.normalize().z) as f64; // the view direction is +Z toward the camera
        if mu > 0.0 {
            absorbed += area * mu * (1.0 - conductor_fresnel(mu, ETA as f64, K as f64));
            disk += area * mu;
        }
    }
    let expected = L_ENV as f64 * (1.0 - absorbed / film_area);
    println!(
        "visible-disk Fresnel average {:.5} (smooth-sphere ∫F 2μ dμ: {:.5})",
        1.0 - absorbed / disk,
        (0..10_000)
            .map(|i| {
                let mu = (i as f64 + 0.5) / 10_000.0;
                conductor_fresnel(mu, ETA as f64, K as f64) * 2.0 * mu / 10_000.0
            })
            .sum::<f64>()
    );
    check_mean(
        &stats(&out, expected),
        expected,
        tol,
        &format!("{:?} conductor sphere", C::MODE),
    );
}

#[test]
fn smooth_conductor_sphere_reflects_the_disk_averaged_fresnel_rgb() {
    // Measured +0.001 % (the pixel spread, 0.48 %, is the sphere's shading, not noise). A 2 %
    // error in F moves the mean by 0.9 %. Before the hit-point fix (integrator/surface.rs):
    // −12 % spectral, and −49 % in RGB before the Fresnel padding-lane fix.
    conductor_sphere::<Rgb>(0.002);
}

#[test]
fn smooth_conductor_sphere_reflects_the_disk_averaged_fresnel_spectral() {
    // Measured −0.003 %.
    conductor_sphere::<Spectral>(0.002);
}

// ---------------------------------------------------------------------------------------------
// Rough GGX with F = 1, and the glTF dielectric mix
// ---------------------------------------------------------------------------------------------

const ROUGHNESSES: [f32; 3] = [0.3, 0.6, 1.0];
const VIEW_DEG: [f32; 3] = [0.0, 45.0, 75.0];

fn rough_white<C: Carrier>(make: fn(f32) -> Value, label: &str, tol: f64) {
    for r in ROUGHNESSES {
        for deg in VIEW_DEG {
            let theta = deg.to_radians();
            let out = render_scene::<C>(
                &tilted_view_scene(make(r), theta),
                &Options {
                    spp: 256,
                    max_depth: 2,
                    ..Options::default()
                },
            );
            let alpha = (r * r) as f64;
            let e = ggx_specular_albedo(alpha, theta.cos() as f64, |_| 1.0);
            assert!(e <= 1.0 + 1e-9, "single scattering cannot exceed 1: {e}");
            let expected = L_ENV as f64 * e;
            check_mean(
                &stats(&out, expected),
                expected,
                tol,
                &format!("{label}, roughness {r}, θo {deg}° (E = {e:.5})"),
            );
        }
    }
}

fn conductor_f1(r: f32) -> Value {
    conductor(1.0, 1.0e4, r)
}

fn gltf_metal_white(r: f32) -> Value {
    gltf_metal_rough(1.0, 1.0, r)
}

#[test]
fn rough_conductor_f1_matches_ggx_albedo_rgb() {
    // Over the 9 cases: |error| ≤ 0.028 %, σ 0.011–0.037 %.
    rough_white::<Rgb>(conductor_f1, "conductor k = 1e4", 0.002);
}

#[test]
fn rough_conductor_f1_matches_ggx_albedo_spectral() {
    // |error| ≤ 0.036 %, σ 0.018–0.037 %.
    rough_white::<Spectral>(conductor_f1, "conductor k = 1e4", 0.002);
}

#[test]
fn gltf_white_metal_matches_ggx_albedo_rgb() {
    // |error| ≤ 0.026 %, σ 0.011–0.035 %.
    rough_white::<Rgb>(gltf_metal_white, "glTF metal", 0.002);
}

#[test]
fn gltf_white_metal_matches_ggx_albedo_spectral() {
    // |error| ≤ 0.028 %, σ 0.018–0.037 %.
    rough_white::<Spectral>(gltf_metal_white, "glTF metal", 0.002);
}

fn gltf_dielectric<C: Carrier>(rho: f32, tol: f64) {
    for r in ROUGHNESSES {
        for deg in VIEW_DEG {
            let theta = deg.to_radians();
            let out = render_scene::<C>(
                &tilted_view_scene(gltf_metal_rough(rho, 0.0, r), theta),
                &Options {
                    spp: 256,
                    max_depth: 2,
                    ..Options::default()
                },
            );
            let e = gltf_dielectric_albedo(rho as f64, (r * r) as f64, theta.cos() as f64);
            let expected = L_ENV as f64 * e;
            check_mean(
                &stats(&out, expected),
                expected,
                tol,
                &format!("glTF dielectric ρ {rho}, roughness {r}, θo {deg}° (E = {e:.5})"),
            );
        }
    }
}

#[test]
fn gltf_dielectric_mix_matches_appendix_b_rgb() {
    // |error| ≤ 0.14 % (ρ 1) and 0.17 % (ρ 0.5), σ 0.03–0.21 % (largest at 75°). At 1024 spp
    // and other seeds the worst cases read −0.08 … +0.06 %. Note E > 1 at grazing view for
    // low roughness (1.149 at roughness 0.3, 75°): Appendix B's mix weights the diffuse by
    // 1 − F(v·h), not by 1 − E_specular, so it is not energy-conserving; the renderer follows
    // the specification.
    gltf_dielectric::<Rgb>(1.0, 0.006);
    gltf_dielectric::<Rgb>(0.5, 0.006);
}

#[test]
fn gltf_dielectric_mix_matches_appendix_b_spectral() {
    // |error| ≤ 0.098 %, σ 0.03–0.17 %.
    gltf_dielectric::<Spectral>(1.0, 0.006);
}

// ---------------------------------------------------------------------------------------------
// KHR_materials_clearcoat
// ---------------------------------------------------------------------------------------------

/// A glTF material of grey base ρ (metallic 0, roughness `r`) under a coat of weight `cc` and
/// roughness `cc_r`; `base_specular` 0 removes the base's specular lobe.
fn coated(rho: f32, r: f32, base_specular: f32, cc: f32, cc_r: f32) -> Value {
    json!({
        "pbrMetallicRoughness": {"baseColorFactor": [rho, rho, rho, 1.0], "metallicFactor": 0.0, "roughnessFactor": r},
        "extensions": {
            "KHR_materials_specular": {"specularFactor": base_specular},
            "KHR_materials_clearcoat": {"clearcoatFactor": cc, "clearcoatRoughnessFactor": cc_r}
        }
    })
}

/// The extension's layer weight `c (0.04 + 0.96 (1 − μo)⁵)` (IOR 1.5).
fn coat_weight(cc: f64, mu_o: f64) -> f64 {
    cc * schlick(0.04, mu_o)
}

fn coat_over_black<C: Carrier>(tol: f64) {
    for cc_r in ROUGHNESSES {
        for deg in VIEW_DEG {
            let theta = deg.to_radians();
            let out = render_scene::<C>(
                &tilted_view_scene(coated(0.0, 0.5, 0.0, 1.0, cc_r), theta),
                &Options {
                    spp: 256,
                    max_depth: 2,
                    ..Options::default()
                },
            );
            let mu_o = theta.cos() as f64;
            let e =
                coat_weight(1.0, mu_o) * ggx_specular_albedo((cc_r * cc_r) as f64, mu_o, |_| 1.0);
            let expected = L_ENV as f64 * e;
            check_mean(
                &stats(&out, expected),
                expected,
                tol,
                &format!("clearcoat 1 over black, coat roughness {cc_r}, θo {deg}° (E = {e:.5})"),
            );
        }
    }
}

#[test]
fn clearcoat_over_black_base_reflects_the_coat_albedo_rgb() {
    // Over the 9 cases: |error| ≤ 0.029 %, σ 0.011–0.051 %.
    coat_over_black::<Rgb>(0.002);
}

#[test]
fn clearcoat_over_black_base_reflects_the_coat_albedo_spectral() {
    // |error| ≤ 0.029 %, σ 0.018–0.052 %.
    coat_over_black::<Spectral>(0.002);
}

#[test]
fn half_clearcoat_over_dielectric_mixes_by_the_coat_fresnel_rgb() {
    // |error| ≤ 0.089 % (at 75°), σ 0.08–0.14 %.
    let (rho, r, cc, cc_r) = (0.5f32, 0.6f32, 0.5f64, 0.3f32);
    for deg in VIEW_DEG {
        let theta = deg.to_radians();
        let out = render_scene::<Rgb>(
            &tilted_view_scene(coated(rho, r, 1.0, cc as f32, cc_r), theta),
            &Options {
                spp: 256,
                max_depth: 2,
                ..Options::default()
            },
        );
        let mu_o = theta.cos() as f64;
        let w = coat_weight(cc, mu_o);
        let e = (1.0 - w) * gltf_dielectric_albedo(rho as f64, (r * r) as f64, mu_o)
            + w * ggx_specular_albedo((cc_r * cc_r) as f64, mu_o, |_| 1.0);
        let expected = L_ENV as f64 * e;
        check_mean(
            &stats(&out, expected),
            expected,
            0.006,
            &format!("clearcoat 0.5 over glTF dielectric ρ 0.5, θo {deg}° (E = {e:.5})"),
        );
    }
}

#[test]
fn clearcoat_factor_zero_renders_bit_identically_to_no_coat() {
    let o = Options {
        res: 16,
        spp: 16,
        ..Options::default()
    };
    let plain = gltf_metal_rough(0.5, 0.0, 0.5);
    let mut zero = plain.clone();
    zero["extensions"] = json!({"KHR_materials_clearcoat": {"clearcoatFactor": 0.0, "clearcoatRoughnessFactor": 0.4}});
    let mut one = plain.clone();
    one["extensions"] = json!({"KHR_materials_clearcoat": {"clearcoatFactor": 1.0}});
    let render = |m: &Value| render_scene::<Spectral>(&sphere_scene(m.clone()), &o).rgb;
    let reference = render(&plain);
    assert_eq!(render(&zero), reference);
    // The comparison can tell: a coat of weight 1 changes the image.
    assert_ne!(render(&one), reference);
}

// ---------------------------------------------------------------------------------------------
// KHR_materials_sheen
// ---------------------------------------------------------------------------------------------

/// The README's fitted exponent of the Charlie Λ: `a/(1 + b x^c) + d x + e`, its five
/// coefficients interpolated between the two published sets by (1 − α)².
fn charlie_l(x: f64, alpha: f64) -> f64 {
    let t = (1.0 - alpha).powi(2);
    let lerp = |a: f64, b: f64| (1.0 - t) * a + t * b;
    lerp(21.5473, 25.3245) / (1.0 + lerp(3.82987, 3.32435) * x.powf(lerp(0.19823, 0.16801)))
        + lerp(-1.97760, -1.27393) * x
        + lerp(-4.32054, -4.85967)
}

fn charlie_lambda(mu: f64, alpha: f64) -> f64 {
    if mu < 0.5 {
        charlie_l(mu, alpha).exp()
    } else {
        (2.0 * charlie_l(0.5, alpha) - charlie_l(1.0 - mu, alpha)).exp()
    }
}

/// E(μo) of the Charlie sheen at perceptual roughness `r` (α = r²): midpoint rule over
/// μi = 1 − t² (t in (0, 1), dμi = 2t dt, dense near the horizon) × φ in (0, 2π), 600 × 600.
fn charlie_albedo(r: f64, mu_o: f64) -> f64 {
    let alpha = r * r;
    let (n_t, n_phi) = (600, 600);
    let so = (1.0 - mu_o * mu_o).max(0.0).sqrt();
    let lo = charlie_lambda(mu_o, alpha);
    let mut sum = 0.0;
    for a in 0..n_t {
        let t = (a as f64 + 0.5) / n_t as f64;
        let mu_i = 1.0 - t * t;
        let si = (1.0 - mu_i * mu_i).max(0.0).sqrt();
        let li = charlie_lambda(mu_i, alpha);
        for b in 0..n_phi {
            let phi = 2.0 * PI * (b as f64 + 0.5) / n_phi as f64;
            // h ∝ ωo + ωi, ωo at φ = 0.
            let (hx, hy, hz) = (so + si * phi.cos(), si * phi.sin(), mu_o + mu_i);
            let cos_h2 = hz * hz / (hx * hx + hy * hy + hz * hz);
            let d = (2.0 + 1.0 / alpha) * (1.0 - cos_h2).powf(0.5 / alpha) / (2.0 * PI);
            let v = 1.0 / ((1.0 + lo + li) * 4.0 * mu_o * mu_i);
            sum += d * v * mu_i * 2.0 * t;
        }
    }
    sum * 2.0 * PI / (n_t * n_phi) as f64
}

/// A glTF material of grey base ρ (metallic 0, roughness 0.5, no specular lobe) under a sheen of
/// colour `c` (grey) and roughness `r`.
fn sheened(rho: f32, c: f32, r: f32) -> Value {
    json!({
        "pbrMetallicRoughness": {"baseColorFactor": [rho, rho, rho, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5},
        "extensions": {
            "KHR_materials_specular": {"specularFactor": 0.0},
            "KHR_materials_sheen": {"sheenColorFactor": [c, c, c], "sheenRoughnessFactor": r}
        }
    })
}

fn sheen_over_black<C: Carrier>(tol: f64) {
    for r in ROUGHNESSES {
        for deg in VIEW_DEG {
            let theta = deg.to_radians();
            let out = render_scene::<C>(
                &tilted_view_scene(sheened(0.0, 1.0, r), theta),
                &Options {
                    spp: 256,
                    max_depth: 2,
                    ..Options::default()
                },
            );
            let e = charlie_albedo(r as f64, theta.cos() as f64);
            let expected = L_ENV as f64 * e;
            check_mean(
                &stats(&out, expected),
                expected,
                tol,
                &format!("sheen 1 over black, sheen roughness {r}, θo {deg}° (E = {e:.5})"),
            );
        }
    }
}

#[test]
fn sheen_over_black_base_reflects_the_charlie_albedo_rgb() {
    // Over the 9 cases: |error| ≤ 0.095 %, σ 0.011–0.054 %.
    sheen_over_black::<Rgb>(0.003);
}

#[test]
fn sheen_over_black_base_reflects_the_charlie_albedo_spectral() {
    // |error| ≤ 0.085 %, σ 0.016–0.065 %.
    sheen_over_black::<Spectral>(0.003);
}

#[test]
fn white_sheen_over_white_diffuse_base_vanishes() {
    // sheen E(μo) + Lambert 1 × (1 − E(μo)) = 1 at every view angle, up to the renderer's
    // tabulated E; one bounce (max_depth 2) so the base's own energy loss does not enter.
    // Over the 9 cases: |error| ≤ 0.10 %, σ 0.02–0.11 %.
    for r in ROUGHNESSES {
        for deg in VIEW_DEG {
            let theta = deg.to_radians();
            let out = render_scene::<Rgb>(
                &tilted_view_scene(sheened(1.0, 1.0, r), theta),
                &Options {
                    spp: 256,
                    max_depth: 2,
                    ..Options::default()
                },
            );
            let expected = L_ENV as f64;
            check_mean(
                &stats(&out, expected),
                expected,
                0.004,
                &format!("sheen 1 over white diffuse, sheen roughness {r}, θo {deg}°"),
            );
        }
    }
}

#[test]
fn sheen_colour_zero_renders_bit_identically_to_no_sheen() {
    let o = Options {
        res: 16,
        spp: 16,
        ..Options::default()
    };
    let plain = gltf_metal_rough(0.5, 0.0, 0.5);
    let mut zero = plain.clone();
    zero["extensions"] = json!({"KHR_materials_sheen": {"sheenColorFactor": [0.0, 0.0, 0.0], "sheenRoughnessFactor": 0.4}});
    let mut one = plain.clone();
    one["extensions"] = json!({"KHR_materials_sheen": {"sheenColorFactor": [1.0, 1.0, 1.0]}});
    for render in [
        |m: &Value, o: &Options| render_scene::<Spectral>(&sphere_scene(m.clone()), o).rgb,
        |m: &Value, o: &Options| render_scene::<Rgb>(&sphere_scene(m.clone()), o).rgb,
    ] {
        let reference = render(&plain, &o);
        assert_eq!(render(&zero, &o), reference);
        // The comparison can tell: a white sheen changes the image.
        assert_ne!(render(&one, &o), reference);
    }
}

// ---------------------------------------------------------------------------------------------
// KHR_materials_anisotropy
// ---------------------------------------------------------------------------------------------

/// Anisotropic Smith Λ (Heitz 2014 eq. 86) of the local direction `w`.
fn smith_lambda_aniso(ax: f64, ay: f64, w: [f64; 3]) -> f64 {
    let t2 = (ax * ax * w[0] * w[0] + ay * ay * w[1] * w[1]) / (w[2] * w[2]);
    0.5 * ((1.0 + t2).sqrt() - 1.0)
}

/// E(ωo) = ∫ D(h) G2(ωo, ωi) / (4 μo) dωi of the anisotropic GGX (α_x along local x), over the
/// slope parametrisation of the module docs; `wo` is a local unit direction.
fn ggx_anisotropic_albedo(ax: f64, ay: f64, wo: [f64; 3]) -> f64 {
    let (nx, np) = (4000, 512);
    let lo = smith_lambda_aniso(ax, ay, wo);
    let mut sum = 0.0;
    for i in 0..nx {
        let xi = (i as f64 + 0.5) / nx as f64;
        let r = (xi / (1.0 - xi)).sqrt();
        for j in 0..np {
            let phi = 2.0 * PI * (j as f64 + 0.5) / np as f64;
            let (sx, sy) = (ax * r * phi.cos(), ay * r * phi.sin());
            // Microfacet normal of slopes (x̃, ỹ): (−x̃, −ỹ, 1)/√(1 + x̃² + ỹ²).
            let len = (1.0 + sx * sx + sy * sy).sqrt();
            let h = [-sx / len, -sy / len, 1.0 / len];
            let o_h = wo[0] * h[0] + wo[1] * h[1] + wo[2] * h[2];
            if o_h <= 0.0 {
                continue;
            }
            let wi = [
                2.0 * o_h * h[0] - wo[0],
                2.0 * o_h * h[1] - wo[1],
                2.0 * o_h * h[2] - wo[2],
            ];
            if wi[2] <= 0.0 {
                continue;
            }
            let g2 = 1.0 / (1.0 + lo + smith_lambda_aniso(ax, ay, wi));
            sum += g2 * o_h / (wo[2] * h[2]);
        }
    }
    sum / (nx * np) as f64
}

/// The same E by the midpoint rule over ωi in (μi = 1 − t², φi), with D written out (Heitz
/// 2014 eq. 85): `D(h) = 1/(π α_x α_y (h_x²/α_x² + h_y²/α_y² + h_z²)²)`.
fn ggx_anisotropic_albedo_direct(ax: f64, ay: f64, wo: [f64; 3]) -> f64 {
    let (nt, np) = (3000, 1024);
    let lo = smith_lambda_aniso(ax, ay, wo);
    let mut sum = 0.0;
    for i in 0..nt {
        let t = (i as f64 + 0.5) / nt as f64;
        let z = 1.0 - t * t;
        let dz = 2.0 * t / nt as f64;
        let rho = (1.0 - z * z).max(0.0).sqrt();
        for j in 0..np {
            let phi = 2.0 * PI * (j as f64 + 0.5) / np as f64;
            let wi = [rho * phi.cos(), rho * phi.sin(), z];
            let h = [wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]];
            let l = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            let h = [h[0] / l, h[1] / l, h[2] / l];
            let e = (h[0] / ax).powi(2) + (h[1] / ay).powi(2) + h[2] * h[2];
            let d = 1.0 / (PI * ax * ay * e * e);
            let g2 = 1.0 / (1.0 + lo + smith_lambda_aniso(ax, ay, wi));
            sum += d * g2 / (4.0 * wo[2]) * dz * 2.0 * PI / np as f64;
        }
    }
    sum
}

#[test]
fn anisotropic_ggx_albedo_references_agree() {
    // The two integrations of the reference, and the isotropic closed form at α = 1, θo = 0:
    // E = 1 − ln 2 (D = 1/π, V = 1/(2(1 + cos θi))).
    let e = ggx_anisotropic_albedo(1.0, 1.0, [0.0, 0.0, 1.0]);
    assert!((e - (1.0 - 2f64.ln())).abs() < 1e-5, "{e}");
    let t = 1.1f64;
    for (ax, ay, phi) in [(0.64, 0.25, 0.0), (1.0, 0.25, 1.2), (0.3, 0.3, 0.5)] {
        let wo = [t.sin() * f64::cos(phi), t.sin() * f64::sin(phi), t.cos()];
        let (a, b) = (
            ggx_anisotropic_albedo(ax, ay, wo),
            ggx_anisotropic_albedo_direct(ax, ay, wo),
        );
        println!("α ({ax}, {ay}), φo {phi}: slopes {a:.6}, direct {b:.6}");
        assert!((a - b).abs() < 5e-4, "α ({ax}, {ay}) φ {phi}: {a} vs {b}");
    }
}

/// The plane y = 0 (NORMAL +Y, TANGENT +X, so the bitangent N × T is −Z) seen at θ from its
/// normal and azimuth φ_w from +X toward +Z by a narrow camera, in the environment.
fn anisotropic_view_scene(m: Value, theta: f32, phi_w: f32) -> Scene {
    let mut g = GltfBuilder::default();
    let mat = material(&mut g, m);
    let h = 50.0;
    let pts = [[-h, 0.0, -h], [h, 0.0, -h], [h, 0.0, h], [-h, 0.0, h]];
    // Counter-clockwise seen from +Y: (−,−) → (−,+) → (+,+).
    g.mesh_with_attributes(
        &pts,
        &[[0, 3, 2], [0, 2, 1]],
        mat,
        Some(&[[0.0, 1.0, 0.0]; 4]),
        None,
        Some(&[[1.0, 0.0, 0.0, 1.0]; 4]),
    );
    let d = [
        theta.sin() * phi_w.cos(),
        theta.cos(),
        theta.sin() * phi_w.sin(),
    ];
    let eye = [5.0 * d[0], 5.0 * d[1], 5.0 * d[2]];
    g.camera(eye, look_along([-d[0], -d[1], -d[2]]), 0.002);
    with_environment(&g)
}

fn anisotropic_white_metal<C: Carrier>(tol: f64, cases: &[(f32, f32, f32, f32)]) {
    let roughness = 0.5f32;
    let alpha = (roughness * roughness) as f64;
    for &(s, deg, phi_deg, rot_deg) in cases {
        let (theta, phi_w, rot) = (deg.to_radians(), phi_deg.to_radians(), rot_deg.to_radians());
        let mut m = gltf_metal_rough(1.0, 1.0, roughness);
        m["extensions"] = json!({"KHR_materials_anisotropy": {"anisotropyStrength": s, "anisotropyRotation": rot}});
        let out = render_scene::<C>(
            &anisotropic_view_scene(m, theta, phi_w),
            &Options {
                spp: 256,
                max_depth: 2,
                ..Options::default()
            },
        );
        // ωo in (T, B = −Z): (sin θ cos φ_w, −sin θ sin φ_w); relative to the direction rotated
        // by `rot` from T toward B its azimuth is −φ_w − rot.
        let phi = -(phi_w as f64) - rot as f64;
        let st = (theta as f64).sin();
        let wo = [st * phi.cos(), st * phi.sin(), (theta as f64).cos()];
        let at = alpha * (1.0 - (s * s) as f64) + (s * s) as f64;
        let e = ggx_anisotropic_albedo(at, alpha, wo);
        let expected = L_ENV as f64 * e;
        check_mean(
            &stats(&out, expected),
            expected,
            tol,
            &format!(
                "anisotropic white metal, roughness {roughness}, strength {s}, θo {deg}°, view azimuth {phi_deg}°, rotation {rot_deg}° (E = {e:.5})"
            ),
        );
    }
}

/// (strength, θo°, view azimuth°, anisotropyRotation°): along the direction, across it, and
/// across it by a rotation of 90° instead of a turned view; one normal incidence.
const ANISOTROPIC_CASES: [(f32, f32, f32, f32); 13] = [
    (0.6, 45.0, 0.0, 0.0),
    (0.6, 45.0, 90.0, 0.0),
    (0.6, 45.0, 0.0, 90.0),
    (0.6, 75.0, 0.0, 0.0),
    (0.6, 75.0, 90.0, 0.0),
    (0.6, 75.0, 0.0, 90.0),
    (1.0, 45.0, 0.0, 0.0),
    (1.0, 45.0, 90.0, 0.0),
    (1.0, 45.0, 0.0, 90.0),
    (1.0, 75.0, 0.0, 0.0),
    (1.0, 75.0, 90.0, 0.0),
    (1.0, 75.0, 30.0, 60.0),
    (1.0, 0.0, 0.0, 0.0),
];

#[test]
fn anisotropic_white_metal_matches_anisotropic_ggx_albedo_rgb() {
    anisotropic_white_metal::<Rgb>(0.002, &ANISOTROPIC_CASES);
}

#[test]
fn anisotropic_white_metal_matches_anisotropic_ggx_albedo_spectral() {
    anisotropic_white_metal::<Spectral>(0.002, &ANISOTROPIC_CASES[6..12]);
}
