//! Statistical and physical tests of every BSDF lobe.
//!
//! **Chi-square goodness of fit** (the method of Mitsuba 3's `chi2.py`, re-implemented): draw N
//! directions with `Bsdf::sample`, histogram them over a (cos θ, φ) grid covering the whole
//! sphere, integrate `Bsdf::pdf` over every cell numerically (adaptive Gauss–Legendre), pool the
//! cells whose expected count is below 5, and compare with Pearson's χ². Samples that `sample`
//! rejects (`None`) form one more bin whose expected count is N·(1 − ∫pdf), so the pdf's total
//! mass is tested too. Each case must pass at the Šidák-corrected level
//! `1 − (1 − 0.01)^(1/n_cases)` (overall significance 0.01). Every sample is also checked for
//! `pdf == Bsdf::pdf` and `weight == eval / pdf`. On failure the observed and expected
//! histograms are printed and written to `target/chi2/<case>.txt`.
//!
//! Also: reciprocity of `eval`, white-furnace energy bounds, smooth-lobe sampling frequencies.

use glam::{Vec2, Vec3};
use std::f64::consts::{FRAC_PI_2, PI};
use unweave::bsdf::{Bsdf, Clearcoat, MetalRoughParams, Sheen};
use unweave::spectrum::SampledSpectrum;

// ------------------------------------------------------------------------------------------
// Random numbers (SplitMix64; deterministic per case)
// ------------------------------------------------------------------------------------------

struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1) with 24 random bits.
    fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / 16_777_216.0)
    }
}

fn hash(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

// ------------------------------------------------------------------------------------------
// χ² distribution: regularised upper incomplete gamma Q(a, x) (series / continued fraction,
// Numerical Recipes §6.2 algorithms, written from the formulas)
// ------------------------------------------------------------------------------------------

fn ln_gamma(x: f64) -> f64 {
    // Lanczos approximation, g = 7, n = 9 (Godfrey's coefficients), |error| < 1e-15.
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Q(a, x) = Γ(a, x)/Γ(a).
fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        // P by its series, Q = 1 − P.
        let (mut ap, mut sum, mut del) = (a, 1.0 / a, 1.0 / a);
        for _ in 0..10_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - gln).exp()
    } else {
        // Continued fraction (modified Lentz).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - gln).exp() * h
    }
}

/// P(χ²_dof ≥ x).
fn chi2_survival(x: f64, dof: usize) -> f64 {
    gamma_q(dof as f64 / 2.0, x / 2.0)
}

#[test]
fn chi2_distribution_matches_published_quantiles() {
    // Upper critical values of χ² (NIST/SEMATECH e-Handbook of Statistical Methods, §1.3.6.7.4).
    for (dof, x, p) in [
        (1, 3.841, 0.05),
        (10, 18.307, 0.05),
        (10, 23.209, 0.01),
        (100, 124.342, 0.05),
        (100, 135.807, 0.01),
        (1000, 1106.969, 0.01),
    ] {
        let got = chi2_survival(x, dof);
        assert!(
            (got - p).abs() < 2e-4 * p.max(0.01) / 0.01,
            "dof {dof}: {got} vs {p}"
        );
    }
}

// ------------------------------------------------------------------------------------------
// Spherical grid and numerical integration of a density over a (cos θ, φ) cell
// ------------------------------------------------------------------------------------------

fn dir(z: f64, phi: f64) -> Vec3 {
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
}

/// 3×3 Gauss–Legendre over [z0, z1] × [p0, p1] of f(dir) (dω = dz dφ).
fn gl3(f: &impl Fn(Vec3) -> f64, z0: f64, z1: f64, p0: f64, p1: f64) -> f64 {
    const X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
    const W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
    let (zc, zh, pc, ph) = (
        0.5 * (z0 + z1),
        0.5 * (z1 - z0),
        0.5 * (p0 + p1),
        0.5 * (p1 - p0),
    );
    let mut s = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            s += W[i] * W[j] * f(dir(zc + zh * X[i], pc + ph * X[j]));
        }
    }
    s * zh * ph
}

/// Adaptive integration: split in four until the estimate is stable to `tol` (absolute).
fn integrate_cell(f: &impl Fn(Vec3) -> f64, z0: f64, z1: f64, p0: f64, p1: f64, tol: f64) -> f64 {
    fn rec(
        f: &impl Fn(Vec3) -> f64,
        r: (f64, f64, f64, f64),
        whole: f64,
        tol: f64,
        depth: u32,
    ) -> f64 {
        let (z0, z1, p0, p1) = r;
        let (zm, pm) = (0.5 * (z0 + z1), 0.5 * (p0 + p1));
        let quads = [
            (z0, zm, p0, pm),
            (zm, z1, p0, pm),
            (z0, zm, pm, p1),
            (zm, z1, pm, p1),
        ];
        let parts = quads.map(|q| gl3(f, q.0, q.1, q.2, q.3));
        let sum: f64 = parts.iter().sum();
        if depth >= 9 || (sum - whole).abs() <= tol {
            return sum;
        }
        quads
            .iter()
            .zip(parts)
            .map(|(q, w)| rec(f, *q, w, tol * 0.5, depth + 1))
            .sum()
    }
    // A fixed 4×4 split first, so that a thin sliver of support at a cell's edge (e.g. the
    // grazing-microfacet boundary of refraction) is not missed by every quadrature point.
    const K: usize = 4;
    let mut sum = 0.0;
    for i in 0..K {
        for j in 0..K {
            let (a0, a1) = (
                z0 + (z1 - z0) * i as f64 / K as f64,
                z0 + (z1 - z0) * (i + 1) as f64 / K as f64,
            );
            let (b0, b1) = (
                p0 + (p1 - p0) * j as f64 / K as f64,
                p0 + (p1 - p0) * (j + 1) as f64 / K as f64,
            );
            let whole = gl3(f, a0, a1, b0, b1);
            sum += rec(f, (a0, a1, b0, b1), whole, tol / (K * K) as f64, 0);
        }
    }
    sum
}

/// ∫ f dω over the whole sphere on a fixed grid of adaptively integrated cells.
fn integrate_sphere(f: impl Fn(Vec3) -> f64) -> f64 {
    let (nz, np) = (32, 32);
    let mut s = 0.0;
    for i in 0..nz {
        for j in 0..np {
            let z0 = -1.0 + 2.0 * i as f64 / nz as f64;
            let z1 = -1.0 + 2.0 * (i + 1) as f64 / nz as f64;
            let p0 = 2.0 * PI * j as f64 / np as f64;
            let p1 = 2.0 * PI * (j + 1) as f64 / np as f64;
            s += integrate_cell(&f, z0, z1, p0, p1, 1e-8);
        }
    }
    s
}

// ------------------------------------------------------------------------------------------
// The χ² helper
// ------------------------------------------------------------------------------------------

/// Grid resolution in cos θ (over [−1, 1]; a cell edge lies on the horizon) and in φ.
const RES_Z: usize = 24;
const RES_PHI: usize = 48;
const N_SAMPLES: usize = 1_000_000;
/// Overall significance level of all χ² cases together (Šidák-corrected per case).
const ALPHA: f64 = 0.01;

struct Chi2Outcome {
    p_value: f64,
    chi2: f64,
    dof: usize,
    report: String,
}

/// Runs the goodness-of-fit test of `bsdf.sample` against `bsdf.pdf` for one ωo.
fn chi2(name: &str, bsdf: &Bsdf, wo: Vec3) -> Result<Chi2Outcome, String> {
    let n_cells = RES_Z * RES_PHI;
    let mut observed = vec![0u64; n_cells];
    let mut rejected = 0u64;
    let mut rng = Rng::new(hash(name));
    let mut worst_pdf = 0.0f64;
    let mut worst_weight = 0.0f64;
    let mut mismatches = 0u64;
    for _ in 0..N_SAMPLES {
        let u_lobe = rng.f32();
        let u = Vec2::new(rng.f32(), rng.f32());
        let Some(s) = bsdf.sample(wo, u_lobe, u) else {
            rejected += 1;
            continue;
        };
        let wi = s.wi_local;
        if !wi.is_finite() || (wi.length() - 1.0).abs() > 1e-4 {
            return Err(format!("{name}: sampled a non-unit direction {wi:?}"));
        }
        if s.pdf.is_nan() || s.pdf <= 0.0 || !s.weight.is_finite() || s.weight.has_negative() {
            return Err(format!("{name}: bad sample {s:?}"));
        }
        if s.is_transmission != (wi.z * wo.z < 0.0) {
            return Err(format!("{name}: is_transmission wrong for {s:?}"));
        }
        // Consistency with pdf() and eval().
        let pdf = bsdf.pdf(wo, wi);
        let f = bsdf.eval(wo, wi);
        let e_pdf = ((s.pdf - pdf).abs() / pdf.max(1e-30)) as f64;
        let expected_w = f / pdf;
        let mut e_w = 0.0f64;
        for l in 0..4 {
            let d = (s.weight[l] - expected_w[l]).abs() / expected_w[l].abs().max(1e-3);
            e_w = e_w.max(d as f64);
        }
        if e_pdf > 1e-3 || e_w > 1e-3 {
            mismatches += 1;
        }
        worst_pdf = worst_pdf.max(e_pdf);
        worst_weight = worst_weight.max(e_w);
        let iz = (((wi.z as f64 + 1.0) * 0.5 * RES_Z as f64) as usize).min(RES_Z - 1);
        let mut phi = (wi.y as f64).atan2(wi.x as f64);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        let ip = ((phi / (2.0 * PI) * RES_PHI as f64) as usize).min(RES_PHI - 1);
        observed[iz * RES_PHI + ip] += 1;
    }
    // f32 round-off at grazing angles makes a few samples differ slightly; a real
    // inconsistency shows up in most of them.
    if mismatches as f64 > 1e-4 * N_SAMPLES as f64 {
        return Err(format!(
            "{name}: {mismatches} samples whose pdf/weight disagree with pdf()/eval()/pdf() \
             (worst relative error: pdf {worst_pdf:.3e}, weight {worst_weight:.3e})"
        ));
    }

    // Expected counts.
    let pdf = |w: Vec3| bsdf.pdf(wo, w) as f64;
    let mut expected = vec![0.0f64; n_cells];
    for iz in 0..RES_Z {
        for ip in 0..RES_PHI {
            let z0 = -1.0 + 2.0 * iz as f64 / RES_Z as f64;
            let z1 = -1.0 + 2.0 * (iz + 1) as f64 / RES_Z as f64;
            let p0 = 2.0 * PI * ip as f64 / RES_PHI as f64;
            let p1 = 2.0 * PI * (ip + 1) as f64 / RES_PHI as f64;
            expected[iz * RES_PHI + ip] =
                integrate_cell(&pdf, z0, z1, p0, p1, 1e-7) * N_SAMPLES as f64;
        }
    }
    let integral = expected.iter().sum::<f64>() / N_SAMPLES as f64;

    // Pearson χ² with pooling of cells whose expected count is below 5.
    let mut chi2 = 0.0;
    let mut bins = 0usize;
    let (mut pool_obs, mut pool_exp) = (0.0f64, 0.0f64);
    // Samples in cells where the integrated pdf is exactly 0: a few are legitimate (support
    // slivers thinner than the quadrature, e.g. at the poles of the (cos θ, φ) grid, worth
    // < 1 expected sample), many mean `sample` produces directions `pdf` does not know.
    let stray: u64 = observed
        .iter()
        .zip(&expected)
        .filter(|(_, e)| **e == 0.0)
        .map(|(o, _)| *o)
        .sum();
    if stray > 20 {
        return Err(dump(
            name,
            &observed,
            &expected,
            &format!("{stray} samples in cells where the integrated pdf is 0"),
        ));
    }
    for (o, e) in observed.iter().zip(&expected) {
        let o = *o as f64;
        if *e < 5.0 {
            pool_obs += o;
            pool_exp += e;
        } else {
            chi2 += (o - e) * (o - e) / e;
            bins += 1;
        }
    }
    // The rejected samples form a bin of their own when the pdf's mass is visibly below 1;
    // otherwise they must be rare (the integration is accurate to ~1e-5).
    let missing = (1.0 - integral) * N_SAMPLES as f64;
    if missing >= 5.0 {
        let o = rejected as f64;
        chi2 += (o - missing) * (o - missing) / missing;
        bins += 1;
    } else if rejected as f64 > 20.0 + 2.0 * missing.max(0.0) {
        return Err(dump(
            name,
            &observed,
            &expected,
            &format!("{rejected} rejected samples but ∫pdf = {integral:.6}"),
        ));
    } else {
        pool_obs += rejected as f64;
        pool_exp += missing.max(0.0);
    }
    if pool_exp >= 5.0 {
        chi2 += (pool_obs - pool_exp) * (pool_obs - pool_exp) / pool_exp;
        bins += 1;
    } else if pool_obs > 20.0 + 4.0 * pool_exp {
        return Err(dump(
            name,
            &observed,
            &expected,
            &format!("{pool_obs} samples in pooled low cells expecting {pool_exp:.2}"),
        ));
    }
    let dof = bins.saturating_sub(1).max(1);
    let p_value = chi2_survival(chi2, dof);
    let report = format!(
        "{name}: χ² = {chi2:.1}, dof = {dof}, p = {p_value:.4}, ∫pdf = {integral:.5}, \
         rejected = {rejected}, worst rel. err. pdf {worst_pdf:.1e} weight {worst_weight:.1e}"
    );
    Ok(Chi2Outcome {
        p_value,
        chi2,
        dof,
        report,
    })
}

/// Writes the histograms to `target/chi2/<name>.txt`, prints them, and returns the message.
fn dump(name: &str, observed: &[u64], expected: &[f64], why: &str) -> String {
    let mut text = format!(
        "{name}: {why}\nrows: cos θ from −1 (top) to 1; columns: φ from 0 to 2π\n\nobserved:\n"
    );
    for iz in 0..RES_Z {
        for ip in 0..RES_PHI {
            text += &format!("{:7}", observed[iz * RES_PHI + ip]);
        }
        text.push('\n');
    }
    text += "\nexpected:\n";
    for iz in 0..RES_Z {
        for ip in 0..RES_PHI {
            text += &format!("{:7.1}", expected[iz * RES_PHI + ip]);
        }
        text.push('\n');
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/target/chi2");
    let _ = std::fs::create_dir_all(dir);
    let file: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let _ = std::fs::write(format!("{dir}/{file}.txt"), &text);
    println!("{text}");
    format!("{name}: {why} (histograms in {dir}/{file}.txt)")
}

// ------------------------------------------------------------------------------------------
// The cases
// ------------------------------------------------------------------------------------------

/// ωo at polar angle θ (rad) and azimuth φ = 0.7 rad (off the frame axes).
fn wo_at(theta: f64) -> Vec3 {
    let phi = 0.7f64;
    Vec3::new(
        (theta.sin() * phi.cos()) as f32,
        (theta.sin() * phi.sin()) as f32,
        theta.cos() as f32,
    )
}

const ALPHAS: [f32; 4] = [0.05, 0.2, 0.5, 1.0];

fn gold_eta() -> SampledSpectrum {
    // Johnson & Christy Au at ~450, 550, 650 nm and 700 nm (approximate per-lane values).
    SampledSpectrum::new(1.5, 0.43, 0.17, 0.13)
}
fn gold_k() -> SampledSpectrum {
    SampledSpectrum::new(1.88, 2.455, 3.15, 3.84)
}

fn metal_rough(metallic: f32, alpha: f32, transmission: f32) -> Bsdf {
    Bsdf::metal_rough(&MetalRoughParams {
        base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
        metallic,
        roughness: alpha.sqrt(),
        ior: 1.5,
        transmission,
        dispersive: false,
        thin_walled: false,
        specular_factor: 1.0,
        specular_color: SampledSpectrum::ONE,
        clearcoat: None,
        thin_film: None,
        sheen: None,
        anisotropy: 0.0,
        diffuse_transmission: 0.0,
        diffuse_transmission_color: SampledSpectrum::ONE,
    })
}

/// `metal_rough` under a `KHR_materials_clearcoat` coat of weight `cc`, perceptual roughness
/// `cc_roughness` and normal `cc_normal` (local frame).
fn coated(
    metallic: f32,
    alpha: f32,
    transmission: f32,
    cc: f32,
    cc_roughness: f32,
    cc_normal: Vec3,
) -> Bsdf {
    Bsdf::metal_rough(&MetalRoughParams {
        base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
        metallic,
        roughness: alpha.sqrt(),
        ior: 1.5,
        transmission,
        dispersive: false,
        thin_walled: false,
        specular_factor: 1.0,
        specular_color: SampledSpectrum::ONE,
        clearcoat: Some(Clearcoat::new(cc, cc_roughness, cc_normal)),
        thin_film: None,
        sheen: None,
        anisotropy: 0.0,
        diffuse_transmission: 0.0,
        diffuse_transmission_color: SampledSpectrum::ONE,
    })
}

/// Every χ² case: (family, name, bsdf, ωo). The Šidák correction counts all of them.
fn cases() -> Vec<(&'static str, String, Bsdf, Vec3)> {
    let mut v = Vec::new();
    let albedo = SampledSpectrum::new(0.8, 0.5, 0.2, 0.0);
    for theta in [0.3, 1.2, 2.5] {
        v.push((
            "diffuse",
            format!("diffuse θo={theta}"),
            Bsdf::diffuse(albedo),
            wo_at(theta),
        ));
    }
    for a in ALPHAS {
        for theta in [0.1, 0.8, 1.4] {
            v.push((
                "conductor",
                format!("rough conductor α={a} θo={theta}"),
                Bsdf::conductor(gold_eta(), gold_k(), a, a),
                wo_at(theta),
            ));
        }
    }
    for theta in [0.4, 1.2] {
        v.push((
            "conductor",
            format!("anisotropic conductor α=(0.1,0.5) θo={theta}"),
            Bsdf::conductor(gold_eta(), gold_k(), 0.1, 0.5),
            wo_at(theta),
        ));
    }
    let tint = SampledSpectrum::new(1.0, 0.9, 0.7, 0.5);
    for a in ALPHAS {
        // Outside at three angles; inside below (0.3 rad) and beyond (1.0 rad) the critical angle.
        for theta in [0.1, 0.8, 1.4, PI - 0.3, PI - 1.0] {
            v.push((
                "dielectric",
                format!("rough dielectric η=1.5 α={a} θo={theta:.3}"),
                Bsdf::dielectric(1.5, a, a, tint, false),
                wo_at(theta),
            ));
        }
    }
    for theta in [0.5, PI - 0.5] {
        v.push((
            "dielectric",
            format!("rough dielectric η=1/1.33 α=0.3 θo={theta:.3}"),
            Bsdf::dielectric(1.0 / 1.33, 0.3, 0.3, SampledSpectrum::ONE, false),
            wo_at(theta),
        ));
    }
    for a in [0.1, 0.4] {
        for theta in [0.5, 1.3, PI - 0.5] {
            v.push((
                "dielectric",
                format!("thin dielectric wall η=1.5 α={a} θo={theta:.3}"),
                Bsdf::thin_dielectric(1.5, a, a, tint),
                wo_at(theta),
            ));
        }
    }
    v.push((
        "dielectric",
        "anisotropic dielectric α=(0.05,0.4) θo=0.9".to_string(),
        Bsdf::dielectric(1.5, 0.05, 0.4, SampledSpectrum::ONE, false),
        wo_at(0.9),
    ));
    for m in [0.0, 0.5, 1.0] {
        for a in ALPHAS {
            for theta in [0.3, 1.2] {
                v.push((
                    "metal_rough",
                    format!("glTF metallic={m} α={a} θo={theta}"),
                    metal_rough(m, a, 0.0),
                    wo_at(theta),
                ));
            }
        }
    }
    v.push((
        "metal_rough",
        "glTF metallic=0.5 α=0.2 back face θo=2.2".to_string(),
        metal_rough(0.5, 0.2, 0.0),
        wo_at(2.2),
    ));
    v.push((
        "metal_rough",
        "glTF KHR_materials_specular 0.5 × (1, 0.5, 0.2) α=0.2 θo=0.6".to_string(),
        Bsdf::metal_rough(&MetalRoughParams {
            base_color: SampledSpectrum::new(0.3, 0.6, 0.9, 0.0),
            metallic: 0.0,
            roughness: 0.2f32.sqrt(),
            ior: 1.7,
            transmission: 0.0,
            dispersive: false,
            thin_walled: false,
            specular_factor: 0.5,
            specular_color: SampledSpectrum::new(1.0, 0.5, 0.2, 0.0),
            clearcoat: None,
            thin_film: None,
            sheen: None,
            anisotropy: 0.0,
            diffuse_transmission: 0.0,
            diffuse_transmission_color: SampledSpectrum::ONE,
        }),
        wo_at(0.6),
    ));
    // KHR_materials_iridescence changes only the Fresnel terms: the sampled weight must still be
    // eval / pdf with the film's reflectance in eval.
    for metallic in [0.0, 1.0] {
        v.push((
            "metal_rough",
            format!("glTF iridescence 350 nm IOR 1.3 metallic={metallic} α=0.2 θo=0.9"),
            Bsdf::metal_rough(&MetalRoughParams {
                base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
                metallic,
                roughness: 0.2f32.sqrt(),
                thin_film: Some(unweave::bsdf::ThinFilm {
                    factor: 1.0,
                    ior: 1.3,
                    thickness_nm: 350.0,
                    lambda_nm: glam::Vec4::new(450.0, 530.0, 610.0, 680.0),
                }),
                ..MetalRoughParams::default()
            }),
            wo_at(0.9),
        ));
    }
    for t in [0.5, 1.0] {
        for a in ALPHAS {
            for theta in [0.3, 1.2] {
                v.push((
                    "metal_rough_transmission",
                    format!("glTF transmission={t} α={a} θo={theta}"),
                    metal_rough(0.0, a, t),
                    wo_at(theta),
                ));
            }
        }
    }
    for a in [0.2, 0.5] {
        v.push((
            "metal_rough_transmission",
            format!("glTF transmission=1 metallic=0.3 α={a} inside θo=2.6"),
            metal_rough(0.3, a, 1.0),
            wo_at(2.6),
        ));
    }
    // Thin walls (glTF transmission without a volume): two-sided, transmission unrefracted.
    for (m, t, a) in [(0.0f32, 1.0f32, 0.2f32), (0.0, 0.5, 0.5), (0.3, 1.0, 0.05)] {
        for theta in [0.4, 1.2, 2.5] {
            v.push((
                "metal_rough_transmission",
                format!("glTF thin-walled transmission={t} metallic={m} α={a} θo={theta}"),
                Bsdf::metal_rough(&MetalRoughParams {
                    base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
                    metallic: m,
                    roughness: a.sqrt(),
                    transmission: t,
                    thin_walled: true,
                    ..MetalRoughParams::default()
                }),
                wo_at(theta),
            ));
        }
    }
    // KHR_materials_clearcoat: coat weight × coat roughness over a rough dielectric and a metal
    // base, at two view angles (the coat's sampling probability follows its Fresnel weight).
    for cc in [0.5, 1.0] {
        for cc_r in [0.2, 0.5, 0.8] {
            for (m, a) in [(0.0, 0.5), (1.0, 0.2)] {
                for theta in [0.3, 1.2] {
                    v.push((
                        "metal_rough_clearcoat",
                        format!("glTF clearcoat={cc} coat roughness={cc_r} metallic={m} α={a} θo={theta}"),
                        coated(m, a, 0.0, cc, cc_r, Vec3::Z),
                        wo_at(theta),
                    ));
                }
            }
        }
    }
    // A tilted coat normal (clearcoatNormalTexture), a back face (mirrored), a coated
    // transmissive material from outside and from inside (the coat scales what leaves).
    let tilted = Vec3::new(0.35, -0.2, 1.0).normalize();
    for theta in [0.4, 1.3] {
        v.push((
            "metal_rough_clearcoat",
            format!("glTF clearcoat=1 tilted coat normal coat roughness=0.3 θo={theta}"),
            coated(0.0, 0.5, 0.0, 1.0, 0.3, tilted),
            wo_at(theta),
        ));
    }
    v.push((
        "metal_rough_clearcoat",
        "glTF clearcoat=1 tilted coat normal back face θo=2.2".to_string(),
        coated(0.5, 0.2, 0.0, 1.0, 0.3, tilted),
        wo_at(2.2),
    ));
    for theta in [0.5, 2.6] {
        v.push((
            "metal_rough_clearcoat",
            format!("glTF clearcoat=1 transmission=1 coat roughness=0.3 α=0.2 θo={theta}"),
            coated(0.0, 0.2, 1.0, 1.0, 0.3, Vec3::Z),
            wo_at(theta),
        ));
    }
    // KHR_materials_sheen: a coloured sheen at two roughnesses over a rough dielectric and a
    // metal base, at two view angles; then under a coat, on a back face, and on a transmissive
    // material from outside and from inside (the albedo scaling applies at ωi).
    let sheen_color = SampledSpectrum::new(1.0, 0.7, 0.4, 0.9);
    let sheened = |m: f32, a: f32, t: f32, r: f32, coat: Option<Clearcoat>| {
        Bsdf::metal_rough(&MetalRoughParams {
            base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
            metallic: m,
            roughness: a.sqrt(),
            transmission: t,
            clearcoat: coat,
            sheen: Some(Sheen::new(sheen_color, r)),
            ..MetalRoughParams::default()
        })
    };
    for r in [0.3, 0.8] {
        for (m, a) in [(0.0, 0.5), (1.0, 0.2)] {
            for theta in [0.3, 1.2] {
                v.push((
                    "metal_rough_sheen",
                    format!("glTF sheen roughness={r} metallic={m} α={a} θo={theta}"),
                    sheened(m, a, 0.0, r, None),
                    wo_at(theta),
                ));
            }
        }
    }
    v.push((
        "metal_rough_sheen",
        "glTF sheen roughness=0.5 under clearcoat=1 roughness=0.3 α=0.5 θo=1.0".to_string(),
        sheened(0.0, 0.5, 0.0, 0.5, Some(Clearcoat::new(1.0, 0.3, Vec3::Z))),
        wo_at(1.0),
    ));
    v.push((
        "metal_rough_sheen",
        "glTF sheen roughness=0.5 back face α=0.5 θo=2.2".to_string(),
        sheened(0.0, 0.5, 0.0, 0.5, None),
        wo_at(2.2),
    ));
    for theta in [0.5, 2.6] {
        v.push((
            "metal_rough_sheen",
            format!("glTF sheen roughness=0.5 transmission=1 α=0.2 θo={theta}"),
            sheened(0.0, 0.2, 1.0, 0.5, None),
            wo_at(theta),
        ));
    }
    // KHR_materials_anisotropy: α_x = mix(α, 1, s²) along the frame's s axis, α_y = α, for the
    // metal and the dielectric specular (metallic 0 and 1), at view azimuths on, off and across
    // the anisotropy axis (a rotated direction is a rotated ωo in the local frame); the
    // transmission interface from outside and inside; and under a coat and a sheen.
    for m in [0.0, 1.0] {
        for s in [0.4, 1.0] {
            for (a, theta, phi) in [(0.05, 0.3, 0.7), (0.3, 1.2, 2.0), (0.3, 0.6, FRAC_PI_2)] {
                v.push((
                    "metal_rough_anisotropy",
                    format!("glTF anisotropy={s} metallic={m} α={a} θo={theta} φo={phi}"),
                    anisotropic(m, a, 0.0, s, None),
                    wo_at_azimuth(theta, phi),
                ));
            }
        }
    }
    for s in [0.5, 1.0] {
        for theta in [0.5, PI - 0.5] {
            v.push((
                "metal_rough_anisotropy",
                format!("glTF anisotropy={s} transmission=1 α=0.2 θo={theta:.3} φo=2.4"),
                anisotropic(0.0, 0.2, 1.0, s, None),
                wo_at_azimuth(theta, 2.4),
            ));
        }
    }
    v.push((
        "metal_rough_anisotropy",
        "glTF anisotropy=0.8 metallic=0.5 α=0.1 under clearcoat=1 and sheen θo=0.9".to_string(),
        anisotropic(0.5, 0.1, 0.0, 0.8, Some(Clearcoat::new(1.0, 0.3, Vec3::Z))),
        wo_at(0.9),
    ));
    // KHR_materials_diffuse_transmission: the lambertian transmission at two strengths, over a
    // dielectric and a partly metallic base, seen from the front and the back (two-sided); then
    // with a thin-walled and a volume transmission (from outside and from inside, where the
    // lambertian lobe leads out), and under a sheen and a coat.
    for dt in [0.5, 1.0] {
        for m in [0.0, 0.3] {
            for theta in [0.5, 2.4] {
                v.push((
                    "metal_rough_diffuse_transmission",
                    format!("glTF diffuse transmission={dt} metallic={m} α=0.3 θo={theta}"),
                    diffuse_transmitting(m, 0.3, 0.0, false, dt, None),
                    wo_at(theta),
                ));
            }
        }
    }
    for (thin, theta) in [(true, 0.5), (true, 2.6), (false, 0.5), (false, 2.6)] {
        v.push((
            "metal_rough_diffuse_transmission",
            format!("glTF diffuse transmission=0.5 transmission=0.5 thin={thin} α=0.2 θo={theta}"),
            diffuse_transmitting(0.0, 0.2, 0.5, thin, 0.5, None),
            wo_at(theta),
        ));
    }
    v.push((
        "metal_rough_diffuse_transmission",
        "glTF diffuse transmission=0.7 metallic=0.2 under sheen and clearcoat=1 θo=1.0".to_string(),
        diffuse_transmitting(
            0.2,
            0.3,
            0.0,
            false,
            0.7,
            Some(Clearcoat::new(1.0, 0.3, Vec3::Z)),
        ),
        wo_at(1.0),
    ));
    v
}

/// `KHR_materials_diffuse_transmission` of factor `dt` and colour (0.3, 0.9, 0.6, 0.8) over the
/// glTF material (and, with a coat, a sheen too); `thin` makes the transmission a thin wall.
fn diffuse_transmitting(
    metallic: f32,
    alpha: f32,
    transmission: f32,
    thin: bool,
    dt: f32,
    coat: Option<Clearcoat>,
) -> Bsdf {
    let sheen = coat.map(|_| Sheen::new(SampledSpectrum::new(0.5, 0.4, 0.3, 0.2), 0.5));
    Bsdf::metal_rough(&MetalRoughParams {
        base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
        metallic,
        roughness: alpha.sqrt(),
        transmission,
        thin_walled: thin,
        clearcoat: coat,
        sheen,
        diffuse_transmission: dt,
        diffuse_transmission_color: DT_COLOR,
        ..MetalRoughParams::default()
    })
}

/// The diffuse transmission colour of the test materials, per lane.
const DT_COLOR: SampledSpectrum = SampledSpectrum(glam::Vec4::new(0.3, 0.9, 0.6, 0.8));

/// ωo at polar angle θ and azimuth φ (rad) from the frame's s axis.
fn wo_at_azimuth(theta: f64, phi: f64) -> Vec3 {
    Vec3::new(
        (theta.sin() * phi.cos()) as f32,
        (theta.sin() * phi.sin()) as f32,
        theta.cos() as f32,
    )
}

/// `metal_rough` with `KHR_materials_anisotropy` strength `s` (and, with a coat, a sheen too).
fn anisotropic(
    metallic: f32,
    alpha: f32,
    transmission: f32,
    s: f32,
    coat: Option<Clearcoat>,
) -> Bsdf {
    let sheen = coat.map(|_| Sheen::new(SampledSpectrum::new(0.5, 0.4, 0.3, 0.2), 0.5));
    Bsdf::metal_rough(&MetalRoughParams {
        base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
        metallic,
        roughness: alpha.sqrt(),
        transmission,
        clearcoat: coat,
        sheen,
        anisotropy: s,
        ..MetalRoughParams::default()
    })
}

/// Number of discrete (two-bin) χ² tests of the smooth lobes, also part of the Šidák count.
const N_DISCRETE: usize = 4;

fn sidak_level() -> f64 {
    let n = cases().len() + N_DISCRETE;
    1.0 - (1.0 - ALPHA).powf(1.0 / n as f64)
}

fn run_family(family: &str) {
    let level = sidak_level();
    let mut failures = Vec::new();
    let mut count = 0;
    for (fam, name, bsdf, wo) in cases() {
        if fam != family {
            continue;
        }
        count += 1;
        match chi2(&name, &bsdf, wo) {
            Ok(out) => {
                println!("{}", out.report);
                if out.p_value < level {
                    failures.push(format!("{} — rejected at level {level:.2e}", out.report));
                    let _ = (out.chi2, out.dof);
                }
            }
            Err(e) => failures.push(e),
        }
    }
    assert!(count > 0);
    assert!(
        failures.is_empty(),
        "{} of {count} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn chi2_diffuse() {
    run_family("diffuse");
}

#[test]
fn chi2_rough_conductor() {
    run_family("conductor");
}

#[test]
fn chi2_rough_dielectric() {
    run_family("dielectric");
}

#[test]
fn chi2_gltf_metal_rough() {
    run_family("metal_rough");
}

#[test]
fn chi2_gltf_clearcoat() {
    run_family("metal_rough_clearcoat");
}

#[test]
fn chi2_gltf_sheen() {
    run_family("metal_rough_sheen");
}

#[test]
fn chi2_gltf_anisotropy() {
    run_family("metal_rough_anisotropy");
}

#[test]
fn chi2_gltf_diffuse_transmission() {
    run_family("metal_rough_diffuse_transmission");
}

#[test]
fn chi2_gltf_transmission() {
    run_family("metal_rough_transmission");
}

/// Two-bin χ² (reflect / transmit) of a smooth lobe against the expected probability.
fn binomial_chi2(n: u64, k: u64, p: f64) -> f64 {
    let (e1, e2) = (n as f64 * p, n as f64 * (1.0 - p));
    let (o1, o2) = (k as f64, (n - k) as f64);
    chi2_survival((o1 - e1).powi(2) / e1 + (o2 - e2).powi(2) / e2, 1)
}

#[test]
fn smooth_dielectric_reflects_with_fresnel_probability_and_snell_direction() {
    // R from the Fresnel sine/tangent laws (Born & Wolf eq. 1.5.(21)), independent of the library.
    let level = sidak_level();
    let eta = 1.5f64;
    for (theta, inside) in [(0.4f64, false), (1.3, false), (0.5, true), (0.9, true)] {
        let (n1, n2) = if inside { (eta, 1.0) } else { (1.0, eta) };
        let st = n1 / n2 * theta.sin();
        let r_expected = if st >= 1.0 {
            1.0
        } else {
            let tt = st.asin();
            let rs = ((theta - tt).sin() / (theta + tt).sin()).powi(2);
            let rp = ((theta - tt).tan() / (theta + tt).tan()).powi(2);
            0.5 * (rs + rp)
        };
        let mut wo = wo_at(theta);
        if inside {
            wo.z = -wo.z;
        }
        let tint = SampledSpectrum::new(1.0, 0.8, 0.6, 0.4);
        let bsdf = Bsdf::dielectric(eta as f32, 0.0, 0.0, tint, false);
        assert!(bsdf.is_delta() && bsdf.has_transmission());
        assert_eq!(bsdf.pdf(wo, -wo), 0.0);
        assert!(bsdf.eval(wo, Vec3::new(-wo.x, -wo.y, wo.z)).is_black());
        let mut rng = Rng::new(7);
        let n = 200_000u64;
        let mut reflected = 0u64;
        for _ in 0..n {
            let s = bsdf
                .sample(wo, rng.f32(), Vec2::new(rng.f32(), rng.f32()))
                .expect("smooth dielectric always scatters");
            assert!(s.is_delta);
            if s.is_transmission {
                let wi = s.wi_local;
                // Snell: n1 sin θo = n2 sin θi, in the plane of incidence, other side.
                let sin_i = (wi.x * wi.x + wi.y * wi.y).sqrt() as f64;
                assert!((n1 * theta.sin() - n2 * sin_i).abs() < 1e-5);
                assert!(wi.z * wo.z < 0.0 && (wi.x * wo.x + wi.y * wo.y) < 0.0);
                let etap = n2 / n1;
                assert!((s.eta as f64 - etap).abs() < 1e-6);
                // Weight: tint / η′² (radiance), the T of the pdf cancels.
                for l in 0..4 {
                    let w = tint[l] as f64 / (etap * etap);
                    assert!((s.weight[l] as f64 - w).abs() < 1e-5, "{s:?}");
                }
            } else {
                reflected += 1;
                assert_eq!(s.wi_local, Vec3::new(-wo.x, -wo.y, wo.z));
                assert_eq!(s.weight, SampledSpectrum::ONE);
                assert!((s.pdf as f64 - r_expected).abs() < 1e-5);
            }
        }
        if r_expected >= 1.0 {
            assert_eq!(reflected, n, "TIR must always reflect");
        } else {
            let p = binomial_chi2(n, reflected, r_expected);
            assert!(
                p >= level,
                "θ {theta} inside {inside}: {reflected}/{n} vs R = {r_expected}, p = {p}"
            );
        }
    }
}

#[test]
fn smooth_conductor_mirrors_with_fresnel_weight() {
    let bsdf = Bsdf::conductor(gold_eta(), gold_k(), 0.0, 0.0);
    assert!(bsdf.is_delta() && !bsdf.has_transmission());
    let wo = wo_at(0.0);
    let s = bsdf.sample(wo, 0.5, Vec2::new(0.3, 0.3)).expect("mirror");
    assert!(s.is_delta && !s.is_transmission);
    assert!((s.wi_local - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-6);
    // Normal incidence: ((n − 1)² + k²)/((n + 1)² + k²) per lane.
    for l in 0..4 {
        let (n, k) = (gold_eta()[l] as f64, gold_k()[l] as f64);
        let r = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
        assert!((s.weight[l] as f64 - r).abs() < 1e-5, "lane {l}");
    }
    assert_eq!(bsdf.pdf(wo, s.wi_local), 0.0);
    assert!(bsdf.eval(wo, s.wi_local).is_black());
}

// ------------------------------------------------------------------------------------------
// Reciprocity and energy
// ------------------------------------------------------------------------------------------

fn random_dir(rng: &mut Rng) -> Vec3 {
    let z = 2.0 * rng.f32() as f64 - 1.0;
    dir(z, 2.0 * PI * rng.f32() as f64)
}

#[test]
fn eval_is_reciprocal() {
    // f(ωo, ωi) = eval/|cos θi|. Reflection: f(ωo, ωi) = f(ωi, ωo). Refraction (radiance
    // BSDF, Veach 1997 §5.2): f(ωo, ωi) η_i² = f(ωi, ωo) η_o², η_i/η_o the indices on ωi/ωo's side.
    let eta = 1.5f32;
    let bsdfs = [
        Bsdf::diffuse(SampledSpectrum::new(0.8, 0.5, 0.2, 0.0)),
        Bsdf::conductor(gold_eta(), gold_k(), 0.3, 0.3),
        Bsdf::conductor(gold_eta(), gold_k(), 0.1, 0.6),
        Bsdf::dielectric(eta, 0.3, 0.3, SampledSpectrum::ONE, false),
        Bsdf::dielectric(eta, 0.05, 0.5, SampledSpectrum::ONE, false),
        metal_rough(0.0, 0.2, 0.0),
        metal_rough(0.5, 0.5, 0.0),
        metal_rough(1.0, 0.05, 0.0),
        metal_rough(0.0, 0.3, 1.0),
        anisotropic(1.0, 0.1, 0.0, 0.8, None),
        anisotropic(0.0, 0.3, 0.0, 1.0, None),
    ];
    let mut rng = Rng::new(11);
    let mut checked = 0;
    for (b, bsdf) in bsdfs.iter().enumerate() {
        for _ in 0..20_000 {
            let (wo, wi) = (random_dir(&mut rng), random_dir(&mut rng));
            if wo.z.abs() < 0.05 || wi.z.abs() < 0.05 {
                continue;
            }
            // The transmissive glTF material is one-sided for its opaque part: only test from outside.
            if b == 8 && (wo.z < 0.0 || wi.z < 0.0) && wo.z * wi.z >= 0.0 {
                continue;
            }
            let side = |w: Vec3| if w.z > 0.0 { 1.0 } else { eta };
            if bsdf.has_transmission() && wo.z * wi.z < 0.0 {
                // Walter's half vector m ∝ −(η_o ωo + η_i ωi). The Fresnel factor is
                // ill-conditioned in f32 on nearly grazing microfacets: skip those pairs.
                let m = (wo * side(wo) + wi * side(wi)).normalize();
                if wo.dot(m).abs() < 0.02 || wi.dot(m).abs() < 0.02 {
                    continue;
                }
            }
            let f_oi = bsdf.eval(wo, wi) / wi.z.abs();
            let f_io = bsdf.eval(wi, wo) / wo.z.abs();
            let (ki, ko) = if bsdf.has_transmission() {
                (side(wi).powi(2), side(wo).powi(2))
            } else {
                (1.0, 1.0)
            };
            for l in 0..4 {
                let (a, c) = (f_oi[l] * ki, f_io[l] * ko);
                let scale = a.abs().max(c.abs());
                if scale > 1e-6 {
                    checked += 1;
                }
                assert!(
                    (a - c).abs() <= 2e-3 * scale + 1e-7,
                    "bsdf {b} {bsdf:?}: ωo {wo:?} ωi {wi:?}: {a} vs {c}"
                );
            }
        }
    }
    assert!(checked > 100_000, "{checked}");
}

/// `KHR_materials_anisotropy`'s `BRDF_specularAnisotropicGGX` as its README writes it (GLSL
/// transcribed to f64): `at = mix(α, 1, s²)`, `ab = α`, `D_GGX_anisotropic`, `V_GGX_anisotropic`;
/// T, B, N are the local x, y, z axes.
fn spec_anisotropic_dv(alpha: f64, s: f64, v: [f64; 3], l: [f64; 3]) -> f64 {
    let mix = |x: f64, y: f64, m: f64| x * (1.0 - m) + y * m;
    let (at, ab) = (mix(alpha, 1.0, s * s), alpha);
    let h = {
        let h = [v[0] + l[0], v[1] + l[1], v[2] + l[2]];
        let n = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        [h[0] / n, h[1] / n, h[2] / n]
    };
    let a2 = at * ab;
    let f = [ab * h[0], at * h[1], a2 * h[2]];
    let w2 = a2 / (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    let d = a2 * w2 * w2 / PI;
    let len = |x: f64, y: f64, z: f64| (x * x + y * y + z * z).sqrt();
    let ggxv = l[2] * len(at * v[0], ab * v[1], v[2]);
    let ggxl = v[2] * len(at * l[0], ab * l[1], l[2]);
    // The README clamps this to [0, 1] (a shader guard, not part of Appendix B's V): that
    // bites only at grazing pairs and is left out here, as in the renderer.
    let vis = 0.5 / (ggxv + ggxl);
    d * vis
}

#[test]
fn anisotropic_eval_matches_the_extension_formulas() {
    // metal:      f = F_Schlick(baseColor, v·h) V D
    // dielectric: f = (1 − F) baseColor/π + F V D with f0 = 0.04 (ior 1.5, specular 1)
    // (glTF 2.0 Appendix B.3.5 with the extension's anisotropic V and D); eval includes cos θi.
    let base = [0.9f64, 0.6, 0.3, 0.0];
    let mut rng = Rng::new(29);
    let mut checked = 0;
    for (metallic, alpha, s) in [(1.0, 0.1, 0.8), (1.0, 0.3, 0.3), (0.0, 0.2, 1.0)] {
        let bsdf = anisotropic(metallic, alpha, 0.0, s, None);
        for _ in 0..10_000 {
            let (wo, wi) = (random_dir(&mut rng), random_dir(&mut rng));
            if wo.z < 0.05 || wi.z < 0.05 {
                continue;
            }
            let (v, l) = (wo.as_dvec3().to_array(), wi.as_dvec3().to_array());
            let dv = spec_anisotropic_dv(alpha as f64, s as f64, v, l);
            let h = (wo + wi).normalize().as_dvec3();
            let v_h = wo.as_dvec3().dot(h);
            let schlick = |f0: f64| f0 + (1.0 - f0) * (1.0 - v_h).powi(5);
            let f = bsdf.eval(wo, wi);
            for lane in 0..4 {
                let brdf = if metallic == 1.0 {
                    schlick(base[lane]) * dv
                } else {
                    let fr = schlick(0.04);
                    (1.0 - fr) * base[lane] / PI + fr * dv
                };
                let want = brdf * l[2];
                let got = f[lane] as f64;
                assert!(
                    (got - want).abs() <= 2e-4 * want.abs() + 1e-7,
                    "metallic {metallic} α {alpha} s {s}: ωo {wo:?} ωi {wi:?} lane {lane}: {got} vs {want}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 20_000, "{checked}");
    // Strength 0 is the isotropic material bit for bit (α (1 − 0) + 0 = α).
    let iso = metal_rough(0.5, 0.2, 0.5);
    let zero = Bsdf::metal_rough(&MetalRoughParams {
        base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
        metallic: 0.5,
        roughness: 0.2f32.sqrt(),
        transmission: 0.5,
        anisotropy: 0.0,
        ..MetalRoughParams::default()
    });
    assert_eq!(iso, zero);
    assert_ne!(iso, anisotropic(0.5, 0.2, 0.5, 0.01, None));
}

#[test]
fn diffuse_transmission_eval_matches_the_extension_formulas() {
    // KHR_materials_diffuse_transmission ("Material Structure Updates" and the non-normative
    // Lambert implementation), in glTF 2.0 Appendix B.3.5's fresnel_mix with f0 = 0.04:
    //   same side:      f = (1 − m) [(1 − F) ((1 − dt) baseColor/π) + F V D] + m F_metal V D
    //   opposite sides: f = (1 − m) (1 − F) dt color/π
    // with F = Schlick(0.04, v·h), h = normalize(v + l) on the same side and, on opposite sides,
    // h = normalize(v + l mirrored into v's hemisphere) (the thin-wall convention). Both sides
    // of the sheet act alike (the material is two-sided), and f is reciprocal.
    let base = [0.9f64, 0.6, 0.3, 0.0];
    let mut rng = Rng::new(hash("diffuse transmission formulas"));
    let mut checked = [0usize; 2];
    for (metallic, alpha, dt) in [(0.0, 0.3, 0.5), (0.3, 0.1, 1.0), (0.0, 1.0, 0.25)] {
        let bsdf = diffuse_transmitting(metallic, alpha, 0.0, false, dt, None);
        for _ in 0..20_000 {
            let (wo, wi) = (random_dir(&mut rng), random_dir(&mut rng));
            if wo.z.abs() < 0.05 || wi.z.abs() < 0.05 {
                continue;
            }
            // ωo's side is "up": both mirrored together when ωo is below.
            let s = wo.z.signum() as f64;
            let v = [wo.x as f64, wo.y as f64, wo.z as f64 * s];
            let l = [wi.x as f64, wi.y as f64, wi.z as f64 * s];
            let opposite = l[2] < 0.0;
            let lr = [l[0], l[1], l[2].abs()];
            let h = {
                let h = [v[0] + lr[0], v[1] + lr[1], v[2] + lr[2]];
                let n = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
                [h[0] / n, h[1] / n, h[2] / n]
            };
            let v_h = v[0] * h[0] + v[1] * h[1] + v[2] * h[2];
            let schlick = |f0: f64| f0 + (1.0 - f0) * (1.0 - v_h).powi(5);
            let dv = spec_anisotropic_dv(alpha as f64, 0.0, v, lr);
            let f = bsdf.eval(wo, wi);
            let f_rev = bsdf.eval(wi, wo);
            for lane in 0..4 {
                let brdf = if opposite {
                    (1.0 - metallic as f64)
                        * (1.0 - schlick(0.04))
                        * dt as f64
                        * DT_COLOR[lane] as f64
                        / PI
                } else {
                    let fr = schlick(0.04);
                    let diel = (1.0 - fr) * (1.0 - dt as f64) * base[lane] / PI + fr * dv;
                    (1.0 - metallic as f64) * diel + metallic as f64 * schlick(base[lane]) * dv
                };
                let want = brdf * l[2].abs();
                let got = f[lane] as f64;
                assert!(
                    (got - want).abs() <= 2e-4 * want.abs() + 1e-7,
                    "metallic {metallic} α {alpha} dt {dt}: ωo {wo:?} ωi {wi:?} lane {lane}: {got} vs {want}"
                );
                // Reciprocity: f(ωo, ωi) = f(ωi, ωo) (no change of medium).
                let (a, b) = (
                    got / wi.z.abs() as f64,
                    f_rev[lane] as f64 / wo.z.abs() as f64,
                );
                assert!(
                    (a - b).abs() <= 1e-3 * a.abs().max(b.abs()) + 1e-7,
                    "not reciprocal: ωo {wo:?} ωi {wi:?} lane {lane}: {a} vs {b}"
                );
                checked[usize::from(opposite)] += 1;
            }
        }
    }
    assert!(checked[0] > 50_000 && checked[1] > 50_000, "{checked:?}");
    // Factor 0 is the material without the extension, bit for bit.
    assert_eq!(
        diffuse_transmitting(0.3, 0.2, 0.5, true, 0.0, None),
        metal_rough_thin(0.3, 0.2, 0.5)
    );
    assert!(!metal_rough_thin(0.3, 0.2, 0.0).has_transmission());
    assert!(diffuse_transmitting(0.3, 0.2, 0.0, true, 0.4, None).has_transmission());
}

/// [`diffuse_transmitting`]'s material without the extension.
fn metal_rough_thin(metallic: f32, alpha: f32, transmission: f32) -> Bsdf {
    Bsdf::metal_rough(&MetalRoughParams {
        base_color: SampledSpectrum::new(0.9, 0.6, 0.3, 0.0),
        metallic,
        roughness: alpha.sqrt(),
        transmission,
        thin_walled: true,
        ..MetalRoughParams::default()
    })
}

#[test]
fn white_diffuse_transmission_splits_the_energy_and_keeps_it() {
    // With baseColor = diffuseTransmissionColor = 1 and no specular layer
    // (KHR_materials_specular factor 0), the base is mix(Lambert BRDF, Lambert BTDF, dt):
    // it reflects 1 − dt and transmits dt of the light, 1 in all, from either side and at any
    // angle (∫ cos θ/π dω = 1 over a hemisphere).
    for dt in [0.5f32, 1.0] {
        let bsdf = Bsdf::metal_rough(&MetalRoughParams {
            base_color: SampledSpectrum::ONE,
            metallic: 0.0,
            roughness: 1.0,
            specular_factor: 0.0,
            diffuse_transmission: dt,
            diffuse_transmission_color: SampledSpectrum::ONE,
            ..MetalRoughParams::default()
        });
        for theta in [0.0, 0.7, 1.4, PI - 0.7] {
            let wo = wo_at(theta);
            let side = |transmitted: bool| {
                integrate_sphere(|wi| {
                    if (wi.z * wo.z < 0.0) == transmitted {
                        bsdf.eval(wo, wi)[0] as f64
                    } else {
                        0.0
                    }
                })
            };
            let (r, t) = (side(false), side(true));
            println!("dt {dt} θo {theta}: reflected {r:.5}, transmitted {t:.5}");
            assert!(
                (r - (1.0 - dt as f64)).abs() < 1e-3,
                "dt {dt} θ {theta}: reflected {r}"
            );
            assert!(
                (t - dt as f64).abs() < 1e-3,
                "dt {dt} θ {theta}: transmitted {t}"
            );
        }
    }
}

fn albedo(bsdf: &Bsdf, wo: Vec3, eta_scale: f32) -> [f64; 4] {
    albedo_lanes(bsdf, wo, eta_scale, 1)
}

/// ∫ eval dωi for the first `lanes` lanes, with transmitted values multiplied by η′² (undoing
/// the radiance scaling).
fn albedo_lanes(bsdf: &Bsdf, wo: Vec3, eta_scale: f32, lanes: usize) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (l, o) in out.iter_mut().enumerate().take(lanes) {
        *o = integrate_sphere(|wi| {
            let f = bsdf.eval(wo, wi)[l] as f64;
            if wi.z * wo.z < 0.0 {
                f * (eta_scale as f64).powi(2)
            } else {
                f
            }
        });
    }
    out
}

#[test]
fn white_furnace() {
    // Lambertian of albedo 1 reflects exactly 1.
    for theta in [0.0, 0.7, 1.4] {
        let a = albedo(&Bsdf::diffuse(SampledSpectrum::ONE), wo_at(theta), 1.0);
        assert!((a[0] - 1.0).abs() < 1e-4, "Lambert θ {theta}: {}", a[0]);
    }
    // White glTF materials against an independent numerical integration of the glTF 2.0
    // Appendix B formulas in their published form (V_GGX with the square roots, D with α²,
    // Schlick F with f0 = 0.04), midpoint rule in (cos θi = 1 − t², φ) on 500 × 1000 points,
    // pure Python, done for this test; ωo at azimuth 0.7 rad. Rows α = 0.05, 0.2, 0.5, 1;
    // columns θo = 0, 0.7, 1.4 rad.
    // The metal (F = 1) loses the multiple-scattering energy; at α = 1, θo = 0 the integral is
    // 1 − ln 2 in closed form (D = 1/π, V = 1/(2(1 + cos θi))). The dielectric exceeds 1 at
    // grazing incidence: the specification's (1 − F(v·h)) diffuse weight is not energy
    // conserving there — a property of glTF's BRDF, reproduced here as specified.
    const METAL: [[f64; 3]; 4] = [
        [0.9974, 0.9962, 0.9518],
        [0.9477, 0.9304, 0.8630],
        [0.6879, 0.6820, 0.8076],
        [0.3069, 0.3605, 0.6721],
    ];
    const DIELECTRIC: [[f64; 3]; 4] = [
        [0.9998, 0.9997, 1.2973],
        [0.9978, 0.9982, 1.1107],
        [0.9875, 0.9877, 1.0206],
        [0.9722, 0.9738, 0.9864],
    ];
    let white = |m: f32, a: f32, t: f32| {
        Bsdf::metal_rough(&MetalRoughParams {
            base_color: SampledSpectrum::ONE,
            metallic: m,
            roughness: a.sqrt(),
            transmission: t,
            ..MetalRoughParams::default()
        })
    };
    let e = albedo(&white(1.0, 1.0, 0.0), wo_at(0.0), 1.0)[0];
    assert!(
        (e - (1.0 - 2f64.ln())).abs() < 1e-4,
        "GGX α = 1 at normal incidence: {e}"
    );
    for (ia, a) in ALPHAS.into_iter().enumerate() {
        for (it, theta) in [0.0, 0.7, 1.4].into_iter().enumerate() {
            let wo = wo_at(theta);
            let metal = albedo(&white(1.0, a, 0.0), wo, 1.0)[0];
            let diel = albedo(&white(0.0, a, 0.0), wo, 1.0)[0];
            println!("glTF α {a} θ {theta}: metal {metal:.4}, dielectric {diel:.4}");
            assert!(
                (metal - METAL[ia][it]).abs() < 4e-3,
                "metal α {a} θ {theta}: {metal}"
            );
            assert!(
                (diel - DIELECTRIC[ia][it]).abs() < 4e-3,
                "dielectric α {a} θ {theta}: {diel}"
            );
            for (label, bsdf, eta) in [
                ("transmission", white(0.0, a, 1.0), 1.5),
                (
                    "rough glass",
                    Bsdf::dielectric(1.5, a, a, SampledSpectrum::ONE, false),
                    1.5,
                ),
            ] {
                let e = albedo(&bsdf, wo, eta)[0];
                println!("{label} α {a} θ {theta}: ∫ = {e:.4}");
                assert!(e <= 1.0 + 2e-3, "{label} α {a} θ {theta}: ∫ eval = {e}");
                if a <= 0.05 && theta < 1.0 {
                    assert!(e > 0.98, "{label} α {a} θ {theta}: ∫ eval = {e}");
                }
            }
        }
    }
    // Rough glass from inside (TIR region included) also conserves energy.
    let glass = Bsdf::dielectric(1.5, 0.05, 0.05, SampledSpectrum::ONE, false);
    for theta in [PI - 0.3, PI - 1.0] {
        let e = albedo(&glass, wo_at(theta), 1.0 / 1.5)[0];
        assert!(e <= 1.0 + 2e-3 && e > 0.97, "inside θ {theta}: {e}");
    }
    // A nearly smooth gold conductor reflects its Fresnel reflectance.
    let gold = Bsdf::conductor(gold_eta(), gold_k(), 0.02, 0.02);
    let a = albedo_lanes(&gold, wo_at(0.0), 1.0, 4);
    for (l, a) in a.iter().enumerate() {
        let (n, k) = (gold_eta()[l] as f64, gold_k()[l] as f64);
        let r = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
        assert!((a - r).abs() < 5e-3, "lane {l}: {a} vs R0 = {r}");
    }
}

#[test]
fn sheened_samples_stay_finite_at_grazing_views() {
    // Random sheened glTF materials (with and without coat and transmission) at random and
    // nearly grazing ωo (cos θo down to 1e-27, as shading normals produce). Before the
    // visibility's cosine clamp, cos θo ≈ 1e-14 gave weights of 1e5–1e10, and a sampled ωi
    // rounded to |ωi| = 1 + 1e-7 a NaN (Λ of a negative power).
    let mut rng = Rng::new(hash("sheen grazing"));
    let mut checked = 0;
    for _ in 0..400_000 {
        let p = MetalRoughParams {
            base_color: SampledSpectrum::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()),
            metallic: [0.0, 1.0, rng.f32()][(rng.f32() * 3.0) as usize],
            roughness: rng.f32(),
            transmission: if rng.f32() < 0.5 { 0.0 } else { rng.f32() },
            clearcoat: (rng.f32() < 0.5).then(|| Clearcoat::new(rng.f32(), rng.f32(), Vec3::Z)),
            sheen: Some(Sheen::new(
                SampledSpectrum::new(rng.f32(), rng.f32(), rng.f32(), rng.f32()),
                rng.f32(),
            )),
            ..MetalRoughParams::default()
        };
        let bsdf = Bsdf::metal_rough(&p);
        let z = if rng.f32() < 0.3 {
            (rng.f32() * 1e-3).powi(3) * if rng.f32() < 0.5 { 1.0 } else { -1.0 }
        } else {
            rng.f32() * 2.0 - 1.0
        };
        let phi = rng.f32() * std::f32::consts::TAU;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let wo = Vec3::new(r * phi.cos(), r * phi.sin(), z);
        let Some(s) = bsdf.sample(wo, rng.f32(), Vec2::new(rng.f32(), rng.f32())) else {
            continue;
        };
        checked += 1;
        let w = s.weight.0;
        assert!(
            w.is_finite() && w.min_element() >= 0.0 && w.max_element() < 1e3 && s.pdf > 0.0,
            "ωo {wo:?} → ωi {:?}: weight {w:?}, pdf {} for {p:?}",
            s.wi_local,
            s.pdf
        );
        assert!(bsdf.eval(wo, s.wi_local).0.is_finite());
    }
    assert!(checked > 100_000, "{checked}");
}
