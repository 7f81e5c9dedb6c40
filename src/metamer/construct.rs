//! The construction itself: smooth basis, null space, target fit and the search for the most
//! different metamer (see the module docs of [`super`]).

use super::{grid_nm, Colorimeter, MetamerError, BASIS_SIZE, GRID_LEN, GRID_START_NM};
use crate::color::delta_e::delta_e_2000;
use glam::{DMat3, DVec3};

/// Lowest and highest value a constructed reflectance may take (a hair inside [0, 1], so that
/// the 6-significant-digit CSV stays inside too).
const LO: f64 = 1e-4;
const HI: f64 = 1.0 - 1e-4;

/// Search settings.
#[derive(Clone, Copy, Debug)]
pub struct MetamerSettings {
    /// Random directions tried before the local search.
    pub random_directions: usize,
    /// Local-search iterations.
    pub local_iterations: usize,
    /// Seed of the search (default 0, as the renderer's sampler seed).
    pub seed: u64,
}

impl Default for MetamerSettings {
    fn default() -> Self {
        Self {
            random_directions: 4000,
            local_iterations: 1500,
            seed: 0,
        }
    }
}

/// A constructed pair.
#[derive(Clone, Debug)]
pub struct MetamerPair {
    /// The first curve (the start), on the grid.
    pub first: Vec<f64>,
    /// The metamer, on the grid.
    pub second: Vec<f64>,
    /// Sum of ΔE00 under the test illuminants (the objective).
    pub objective: f64,
    /// Largest |Δ²r| / Δλ² of the metamer, nm⁻².
    pub max_second_derivative_per_nm2: f64,
}

/// SplitMix64 (Steele, Lea & Flood 2014): the search's deterministic random numbers.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Cosine basis function k at grid sample i: cos(kπ(λ − 380)/400).
fn cosine(k: usize, i: usize) -> f64 {
    let t = (grid_nm(i) - GRID_START_NM) / (grid_nm(GRID_LEN - 1) - GRID_START_NM);
    (k as f64 * std::f64::consts::PI * t).cos()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Orthonormal basis (grid inner product) of the smooth metameric blacks of `reference`:
/// combinations of the first [`BASIS_SIZE`] cosines with A_ref b = 0.
fn black_basis(reference: &Colorimeter) -> Vec<Vec<f64>> {
    // Rows of M = A_ref Φ (3 × K), orthonormalised in R^K.
    let k = BASIS_SIZE;
    let phi: Vec<Vec<f64>> = (0..k)
        .map(|j| (0..GRID_LEN).map(|i| cosine(j, i)).collect())
        .collect();
    let mut rows: Vec<Vec<f64>> = (0..3)
        .map(|c| {
            phi.iter()
                .map(|f| reference.xyz(f)[c])
                .collect::<Vec<f64>>()
        })
        .collect();
    let mut ortho: Vec<Vec<f64>> = Vec::new();
    for r in rows.iter_mut() {
        for q in &ortho {
            let d = dot(r, q);
            for (x, y) in r.iter_mut().zip(q) {
                *x -= d * y;
            }
        }
        let n = dot(r, r).sqrt();
        for x in r.iter_mut() {
            *x /= n;
        }
        ortho.push(r.clone());
    }
    // Complete to R^K with unit vectors; the new vectors span the null space of M.
    let mut null: Vec<Vec<f64>> = Vec::new();
    for e in 0..k {
        let mut v = vec![0.0; k];
        v[e] = 1.0;
        for q in ortho.iter().chain(null.iter()) {
            let d = dot(&v, q);
            for (x, y) in v.iter_mut().zip(q) {
                *x -= d * y;
            }
        }
        let n = dot(&v, &v).sqrt();
        if n > 1e-8 {
            for x in v.iter_mut() {
                *x /= n;
            }
            null.push(v);
        }
        if null.len() == k - 3 {
            break;
        }
    }
    // Map to the grid (b = Φ c) and orthonormalise there (still blacks: linear combinations).
    let mut blacks: Vec<Vec<f64>> = Vec::new();
    for c in &null {
        let mut b: Vec<f64> = (0..GRID_LEN)
            .map(|i| (0..k).map(|j| c[j] * phi[j][i]).sum())
            .collect();
        for q in &blacks {
            let d = dot(&b, q);
            for (x, y) in b.iter_mut().zip(q) {
                *x -= d * y;
            }
        }
        let n = dot(&b, &b).sqrt();
        if n > 1e-10 {
            for x in b.iter_mut() {
                *x /= n;
            }
            blacks.push(b);
        }
    }
    blacks
}

/// Largest step α ≥ 0 with LO ≤ r + α b ≤ HI everywhere.
fn max_step(r: &[f64], b: &[f64]) -> f64 {
    let mut alpha = f64::INFINITY;
    for (v, d) in r.iter().zip(b) {
        if *d > 1e-15 {
            alpha = alpha.min((HI - v) / d);
        } else if *d < -1e-15 {
            alpha = alpha.min((LO - v) / d);
        }
    }
    alpha.max(0.0)
}

/// Largest |Δ²r| / Δλ² over the grid, nm⁻².
fn max_second_derivative(r: &[f64]) -> f64 {
    let h2 = super::GRID_STEP_NM * super::GRID_STEP_NM;
    r.windows(3)
        .map(|w| ((w[0] - 2.0 * w[1] + w[2]) / h2).abs())
        .fold(0.0, f64::max)
}

/// Builds the metamer of `first` under `reference` that differs most under `tests`.
///
/// # Errors
/// [`MetamerError::StartOutOfRange`] when `first` leaves [0, 1]; [`MetamerError::NoRoom`] when
/// no black can move it.
pub fn construct(
    first_name: &str,
    first: &[f64],
    reference: &Colorimeter,
    tests: &[Colorimeter],
    settings: &MetamerSettings,
) -> Result<MetamerPair, MetamerError> {
    if let Some((i, v)) = first
        .iter()
        .enumerate()
        .find(|(_, v)| !(0.0..=1.0).contains(*v) || !v.is_finite())
    {
        return Err(MetamerError::StartOutOfRange {
            name: first_name.into(),
            lambda_nm: grid_nm(i),
            value: *v,
        });
    }
    // Keep the start a hair inside the box so that both directions are open everywhere.
    let start: Vec<f64> = first.iter().map(|v| v.clamp(LO, HI)).collect();
    let blacks = black_basis(reference);
    let labs: Vec<DVec3> = tests.iter().map(|t| t.lab(&start)).collect();
    let candidate = |z: &[f64]| -> Vec<f64> {
        let b: Vec<f64> = (0..GRID_LEN)
            .map(|i| blacks.iter().zip(z).map(|(bb, zz)| bb[i] * zz).sum())
            .collect();
        let alpha = max_step(&start, &b);
        start.iter().zip(&b).map(|(v, d)| v + alpha * d).collect()
    };
    let objective = |r: &[f64]| -> f64 {
        tests
            .iter()
            .zip(&labs)
            .map(|(t, lab)| delta_e_2000(*lab, t.lab(r)))
            .sum()
    };
    let mut rng = SplitMix(settings.seed ^ 0x0005_eed0_fb1a);
    let dim = blacks.len();
    let unit = |v: Vec<f64>| {
        let n = dot(&v, &v).sqrt().max(1e-300);
        v.into_iter().map(|x| x / n).collect::<Vec<f64>>()
    };
    let mut best_z = vec![0.0; dim];
    let mut best = f64::NEG_INFINITY;
    for _ in 0..settings.random_directions.max(1) {
        let z = unit((0..dim).map(|_| rng.normal()).collect());
        let f = objective(&candidate(&z));
        if f > best {
            best = f;
            best_z = z;
        }
    }
    let mut sigma = 0.3;
    for it in 0..settings.local_iterations {
        let z = unit(best_z.iter().map(|x| x + sigma * rng.normal()).collect());
        let f = objective(&candidate(&z));
        if f > best {
            best = f;
            best_z = z;
        } else if it % 50 == 49 {
            sigma = (sigma * 0.7).max(1e-3);
        }
    }
    let second = candidate(&best_z);
    if best.is_nan() || best <= 0.0 {
        return Err(MetamerError::NoRoom);
    }
    Ok(MetamerPair {
        first: start,
        max_second_derivative_per_nm2: max_second_derivative(&second),
        second,
        objective: best,
    })
}

/// Jakob–Hanika sigmoid and its derivative.
fn sigmoid(x: f64) -> f64 {
    0.5 + x / (2.0 * (1.0 + x * x).sqrt())
}
fn sigmoid_prime(x: f64) -> f64 {
    0.5 / (1.0 + x * x).powf(1.5)
}

/// Terms of the sigmoid's argument.
const FIT_TERMS: usize = 6;

/// A smooth reflectance with `target` XYZ (perfect diffuser Y = 100) under `reference`.
///
/// # Errors
/// [`MetamerError::OutsideSolid`] with a separating direction when no reflectance in [0, 1] can
/// reach the target; [`MetamerError::NearBoundary`] when one could but no smooth one does.
pub fn fit_target(target: DVec3, reference: &Colorimeter) -> Result<Vec<f64>, MetamerError> {
    if let Some((d, need, most)) = separating_direction(target, reference) {
        return Err(MetamerError::OutsideSolid {
            x: target.x,
            y: target.y,
            z: target.z,
            under: reference.name.clone(),
            dx: d.x,
            dy: d.y,
            dz: d.z,
            need,
            most,
        });
    }
    let target_lab = crate::color::lab::xyz_to_lab(target, reference.white);
    let phi: Vec<Vec<f64>> = (0..FIT_TERMS)
        .map(|j| (0..GRID_LEN).map(|i| cosine(j, i)).collect())
        .collect();
    let curve = |c: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let u: Vec<f64> = (0..GRID_LEN)
            .map(|i| (0..FIT_TERMS).map(|j| c[j] * phi[j][i]).sum())
            .collect();
        (u.iter().map(|x| sigmoid(*x)).collect(), u)
    };
    let mut c = vec![0.0; FIT_TERMS];
    let mut mu = 1e-3;
    let mut best = f64::INFINITY;
    for _ in 0..400 {
        let (r, u) = curve(&c);
        let xyz = reference.xyz(&r);
        let de = delta_e_2000(
            crate::color::lab::xyz_to_lab(xyz, reference.white),
            target_lab,
        );
        best = best.min(de);
        if de < 1e-4 {
            return Ok(r);
        }
        let f = xyz - target;
        // J (3 × terms): ∂XYZ/∂c_j = Σ_i A_i S'(u_i) φ_j(i).
        let jac: Vec<DVec3> = (0..FIT_TERMS)
            .map(|j| {
                (0..GRID_LEN)
                    .map(|i| reference.weights[i] * (sigmoid_prime(u[i]) * phi[j][i]))
                    .sum()
            })
            .collect();
        // Minimum-norm damped step δ = −Jᵀ (J Jᵀ + μ I)⁻¹ f.
        let mut jjt = DMat3::ZERO;
        for col in &jac {
            jjt += DMat3::from_cols(*col * col.x, *col * col.y, *col * col.z);
        }
        let scale = jjt.x_axis.x + jjt.y_axis.y + jjt.z_axis.z;
        let m = jjt + DMat3::from_diagonal(DVec3::splat(mu * scale.max(1e-12)));
        if m.determinant().abs() < 1e-300 {
            break;
        }
        let y = m.inverse() * f;
        let trial: Vec<f64> = c.iter().zip(&jac).map(|(cj, j)| cj - j.dot(y)).collect();
        let (rt, _) = curve(&trial);
        let ft = reference.xyz(&rt) - target;
        if ft.length() < f.length() {
            c = trial;
            mu = (mu * 0.3).max(1e-9);
        } else {
            mu *= 10.0;
            if mu > 1e6 {
                break;
            }
        }
    }
    Err(MetamerError::NearBoundary {
        x: target.x,
        y: target.y,
        z: target.z,
        under: reference.name.clone(),
        residual: best,
    })
}

/// A direction d with d·t > h(d) (the target lies beyond the solid's supporting plane), with
/// d·t and h(d); `None` when none of the directions searched separates.
fn separating_direction(t: DVec3, reference: &Colorimeter) -> Option<(DVec3, f64, f64)> {
    let support = |d: DVec3| -> f64 { reference.weights.iter().map(|w| d.dot(*w).max(0.0)).sum() };
    let check = |d: DVec3| -> Option<(DVec3, f64, f64)> {
        let d = d.normalize();
        let need = d.dot(t);
        let most = support(d);
        (need > most + 1e-9 * (1.0 + most.abs())).then_some((d, need, most))
    };
    // Axis directions first (Y > 100, negative components), then a Fibonacci sphere.
    for d in [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        DVec3::NEG_X,
        DVec3::NEG_Y,
        DVec3::NEG_Z,
    ] {
        if let Some(s) = check(d) {
            return Some(s);
        }
    }
    let n = 20_000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    for i in 0..n {
        let y = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let r = (1.0 - y * y).sqrt();
        let th = golden * i as f64;
        if let Some(s) = check(DVec3::new(r * th.cos(), y, r * th.sin())) {
            return Some(s);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::super::{resolve_illuminant, Colorimeter};
    use super::*;
    use crate::color::Observer;
    use std::path::Path;

    fn colorimeter(name: &str) -> Colorimeter {
        let s = resolve_illuminant(name, Path::new(".")).unwrap();
        Colorimeter::new(name, &s, Observer::cie1931_2()).unwrap()
    }

    #[test]
    fn blacks_are_black_under_the_reference_only() {
        let d65 = colorimeter("D65");
        let a = colorimeter("A");
        let blacks = black_basis(&d65);
        assert_eq!(blacks.len(), BASIS_SIZE - 3);
        let mut largest_under_a = 0.0f64;
        for b in &blacks {
            assert!(d65.xyz(b).length() < 1e-10, "{}", d65.xyz(b));
            largest_under_a = largest_under_a.max(a.xyz(b).length());
        }
        assert!(largest_under_a > 0.1, "{largest_under_a}");
    }

    #[test]
    fn target_fit_reaches_a_colorchecker_xyz() {
        // ColorChecker 'moderate red' under D65 (reference_values.json, Ohta, Y = 1 scale):
        // reproduce its XYZ from the built-in spectrum and fit a smooth curve to it.
        let d65 = colorimeter("D65");
        let s =
            crate::spectrum::Spectrum::from_reference("colorchecker:moderate_red", Path::new("."))
                .unwrap();
        let target = d65.xyz(&super::super::sample_on_grid(&s));
        let r = fit_target(target, &d65).unwrap();
        assert!(r.iter().all(|v| *v > 0.0 && *v < 1.0));
        let de = delta_e_2000(
            crate::color::lab::xyz_to_lab(d65.xyz(&r), d65.white),
            crate::color::lab::xyz_to_lab(target, d65.white),
        );
        assert!(de < 1e-3, "{de}");
    }

    #[test]
    fn impossible_targets_are_refused_with_a_reason() {
        let d65 = colorimeter("D65");
        // Brighter than the perfect white.
        let e = fit_target(DVec3::new(95.0, 120.0, 108.0), &d65).unwrap_err();
        assert!(matches!(e, MetamerError::OutsideSolid { .. }), "{e}");
        // Spectral-locus chromaticity (520 nm, x ≈ 0.074, y ≈ 0.834) at Y = 50: no surface is
        // that saturated at that lightness.
        let (x, y) = (0.0743, 0.8338);
        let t = DVec3::new(x / y * 50.0, 50.0, (1.0 - x - y) / y * 50.0);
        let e = fit_target(t, &d65).unwrap_err().to_string();
        assert!(e.contains("outside the object-colour solid"), "{e}");
    }
}
