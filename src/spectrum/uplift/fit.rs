//! The coefficient optimiser behind the uplifting tables (Jakob & Hanika 2019, §3–4).
//!
//! For a target linear RGB colour, find the coefficients c = (c0, c1, c2) of the reflectance
//! s(t) = S(c0 t² + c1 t + c2), S(x) = ½ + x / (2√(1 + x²)), with t = (λ − 360 nm) / 470 nm the
//! normalised wavelength, that minimise the CIELAB distance (CIE 015:2018 §8.2.1) between the
//! target and the colour of s under the space's illuminant for the CIE 1931 2° observer. The
//! solver is Gauss–Newton (Jakob & Hanika 2019, §4): the XYZ Jacobian is exact (one pass over the
//! wavelengths computes XYZ and ∂XYZ/∂c together), the Lab Jacobian is a central difference of
//! `xyz_to_lab`, and each step is shortened by halving until the error falls (a plain line search,
//! so a bad starting point cannot make the iteration diverge).
//!
//! The colorimetric integral is a sum at 1 nm over 360–830 nm, the same grid the embedded
//! observer tables use, normalised so that the perfect reflector has Y = 1.
//!
//! [`generate`] fills a whole table. For each max channel and each brightness z it starts at the
//! grey point, where the answer is known in closed form (a constant spectrum), and walks outward
//! over the two chromatic coordinates, starting every fit from an already-solved neighbour — the
//! continuation strategy of the paper (§4), which keeps Gauss–Newton inside its basin of
//! convergence all the way to the saturated corners. Slices are solved in parallel with rayon.

use glam::{DMat3, DVec3};
use rayon::prelude::*;

/// Shortest wavelength of the fit, nm.
pub const FIT_LAMBDA_MIN_NM: f64 = 360.0;
/// Longest wavelength of the fit, nm.
pub const FIT_LAMBDA_MAX_NM: f64 = 830.0;
/// Number of 1 nm samples over 360–830 nm.
pub const FIT_SAMPLES: usize = 471;

/// Everything the optimiser needs to know about one RGB colour space.
#[derive(Clone, Debug)]
pub struct FitSpace {
    /// Per 1 nm sample (360, 361, …, 830 nm): illuminant × (x̄, ȳ, z̄) / Σ illuminant · ȳ.
    weights: Vec<DVec3>,
    /// Normalised wavelength t = (λ − 360) / 470 per sample.
    t: Vec<f64>,
    /// The illuminant per sample, scaled so that Σ I ȳ = Σ ȳ (the luminance of a constant 1).
    illuminant_1nm: Vec<f64>,
    /// XYZ of the perfect reflector under the illuminant (Y = 1): the CIELAB reference white.
    white_xyz: DVec3,
    /// Linear RGB → XYZ of the space (white RGB (1,1,1) ↦ the space's white with Y = 1).
    rgb_to_xyz: DMat3,
    /// CIELAB conversion, XYZ (and reference white) → L*a*b*.
    xyz_to_lab: fn(DVec3, DVec3) -> DVec3,
}

/// The result of one fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// Coefficients for the normalised wavelength t = (λ − 360 nm) / 470 nm.
    pub coeffs_t: [f64; 3],
    /// Remaining CIELAB error (Euclidean, i.e. ΔE*ab 1976) against the target.
    pub delta_e: f64,
}

impl FitSpace {
    /// Sets up a space from its illuminant and the observer, both sampled at 1 nm from 360 to
    /// 830 nm, and its RGB → XYZ matrix.
    ///
    /// `xyz_to_lab` is the CIELAB conversion (XYZ, reference white XYZ) → L*a*b*.
    ///
    /// # Panics
    /// If the slices do not have [`FIT_SAMPLES`] entries (a programming error in the caller).
    #[must_use]
    pub fn new(
        illuminant_1nm: &[f64],
        cmfs_1nm: &[DVec3],
        rgb_to_xyz: DMat3,
        xyz_to_lab: fn(DVec3, DVec3) -> DVec3,
    ) -> Self {
        assert_eq!(
            illuminant_1nm.len(),
            FIT_SAMPLES,
            "illuminant must be 360..=830 nm at 1 nm"
        );
        assert_eq!(
            cmfs_1nm.len(),
            FIT_SAMPLES,
            "CMFs must be 360..=830 nm at 1 nm"
        );
        let norm: f64 = illuminant_1nm
            .iter()
            .zip(cmfs_1nm)
            .map(|(i, c)| i * c.y)
            .sum();
        let weights: Vec<DVec3> = illuminant_1nm
            .iter()
            .zip(cmfs_1nm)
            .map(|(i, c)| *c * (*i / norm))
            .collect();
        let white_xyz = weights.iter().copied().sum();
        let t = (0..FIT_SAMPLES)
            .map(|i| i as f64 / (FIT_LAMBDA_MAX_NM - FIT_LAMBDA_MIN_NM))
            .collect();
        let y_sum: f64 = cmfs_1nm.iter().map(|c| c.y).sum();
        let illuminant_1nm = illuminant_1nm.iter().map(|i| i * y_sum / norm).collect();
        Self {
            weights,
            t,
            illuminant_1nm,
            white_xyz,
            rgb_to_xyz,
            xyz_to_lab,
        }
    }

    /// XYZ of the perfect reflector under the illuminant (Y = 1).
    #[must_use]
    pub fn white_xyz(&self) -> DVec3 {
        self.white_xyz
    }

    /// XYZ (Y = 1 for the perfect reflector) of the sigmoid spectrum and its Jacobian
    /// ∂XYZ/∂c (columns c0, c1, c2).
    fn xyz_and_jacobian(&self, c: [f64; 3]) -> (DVec3, DMat3) {
        let mut xyz = DVec3::ZERO;
        let mut d0 = DVec3::ZERO;
        let mut d1 = DVec3::ZERO;
        let mut d2 = DVec3::ZERO;
        for (w, &t) in self.weights.iter().zip(&self.t) {
            let x = (c[0] * t + c[1]) * t + c[2];
            let q = 1.0 / (1.0 + x * x);
            let rs = q.sqrt();
            let s = 0.5 + 0.5 * x * rs;
            let ds = 0.5 * q * rs; // dS/dx = ½ (1 + x²)^(−3/2)
            xyz += *w * s;
            let dw = *w * ds;
            d2 += dw;
            d1 += dw * t;
            d0 += dw * (t * t);
        }
        (xyz, DMat3::from_cols(d0, d1, d2))
    }

    fn lab(&self, xyz: DVec3) -> DVec3 {
        (self.xyz_to_lab)(xyz, self.white_xyz)
    }

    /// Lab Jacobian at `xyz` by central differences (columns X, Y, Z).
    fn lab_jacobian(&self, xyz: DVec3) -> DMat3 {
        let h = 1e-7_f64.max(1e-6 * xyz.max_element());
        let col = |e: DVec3| (self.lab(xyz + e * h) - self.lab(xyz - e * h)) / (2.0 * h);
        DMat3::from_cols(col(DVec3::X), col(DVec3::Y), col(DVec3::Z))
    }

    /// The CIELAB error of coefficients `c` against `target_lab`.
    fn residual(&self, c: [f64; 3], target_lab: DVec3) -> DVec3 {
        self.lab(self.xyz_and_jacobian(c).0) - target_lab
    }

    /// Fits the sigmoid polynomial for linear `rgb`, starting at `init` (normalised-t
    /// coefficients).
    #[must_use]
    pub fn fit(&self, rgb: DVec3, init: [f64; 3]) -> Fit {
        const MAX_ITERATIONS: usize = 40;
        const TOLERANCE_DELTA_E: f64 = 1e-6;
        let target_lab = self.lab(self.rgb_to_xyz * rgb);
        let mut c = init;
        let (mut xyz, mut jac_xyz) = self.xyz_and_jacobian(c);
        let mut r = self.lab(xyz) - target_lab;
        let mut err = r.length();
        for _ in 0..MAX_ITERATIONS {
            if err < TOLERANCE_DELTA_E {
                break;
            }
            let jac = self.lab_jacobian(xyz) * jac_xyz;
            if jac.determinant().abs() < 1e-300 {
                break;
            }
            let step = jac.inverse() * r;
            if !step.is_finite() {
                break;
            }
            // Backtracking: halve the Gauss–Newton step until the error drops.
            let mut alpha = 1.0;
            let mut improved = false;
            for _ in 0..30 {
                let trial = [
                    c[0] - alpha * step.x,
                    c[1] - alpha * step.y,
                    c[2] - alpha * step.z,
                ];
                let r_trial = self.residual(trial, target_lab);
                let e_trial = r_trial.length();
                if e_trial.is_finite() && e_trial < err {
                    c = trial;
                    improved = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !improved {
                break;
            }
            (xyz, jac_xyz) = self.xyz_and_jacobian(c);
            r = self.lab(xyz) - target_lab;
            err = r.length();
        }
        Fit {
            coeffs_t: c,
            delta_e: err,
        }
    }
}

/// Node positions of the brightness axis: z_k = smoothstep(smoothstep(k / (res − 1))), denser
/// near black and near the maximum, as in Jakob & Hanika 2019 §4.
#[must_use]
pub fn scale_nodes(res: usize) -> Vec<f32> {
    fn smoothstep(x: f64) -> f64 {
        x * x * (3.0 - 2.0 * x)
    }
    (0..res)
        .map(|k| smoothstep(smoothstep(k as f64 / (res - 1) as f64)) as f32)
        .collect()
}

/// Converts normalised-t coefficients to coefficients for λ in nm:
/// c0 t² + c1 t + c2 with t = (λ − 360) / 470 expanded in powers of λ.
#[must_use]
pub fn coeffs_t_to_nm(c: [f64; 3]) -> [f64; 3] {
    let a = FIT_LAMBDA_MIN_NM;
    let k = 1.0 / (FIT_LAMBDA_MAX_NM - FIT_LAMBDA_MIN_NM);
    [
        c[0] * k * k,
        c[1] * k - 2.0 * c[0] * a * k * k,
        c[2] - c[1] * a * k + c[0] * a * a * k * k,
    ]
}

/// A generated table: coefficients for λ in nm, laid out `[max channel][z][y][x][c0,c1,c2]`.
#[derive(Clone, Debug)]
pub struct GeneratedTable {
    /// Resolution of each axis.
    pub res: usize,
    /// The illuminant at 1 nm, 360–830 nm, with Σ I ȳ = Σ ȳ.
    pub illuminant_1nm: Vec<f32>,
    /// Brightness nodes (see [`scale_nodes`]).
    pub scale: Vec<f32>,
    /// `3 × res³ × 3` coefficients for λ in nm.
    pub coeffs_nm: Vec<f32>,
    /// Largest remaining ΔE*ab over all nodes, and the RGB where it occurs.
    pub worst: (f64, [f64; 3]),
    /// Mean remaining ΔE*ab over all nodes.
    pub mean_delta_e: f64,
}

/// The RGB colour of node (`max_channel`, z, x, y): the max channel holds z, the next two
/// (cyclically) hold x·z and y·z.
#[must_use]
pub fn node_rgb(max_channel: usize, z: f64, x: f64, y: f64) -> DVec3 {
    let mut rgb = [0.0; 3];
    rgb[max_channel] = z;
    rgb[(max_channel + 1) % 3] = x * z;
    rgb[(max_channel + 2) % 3] = y * z;
    DVec3::from_array(rgb)
}

/// The best of the fits from several starting points (stops at the first that converges).
fn fit_from(space: &FitSpace, rgb: DVec3, inits: impl IntoIterator<Item = [f64; 3]>) -> Fit {
    let mut best: Option<Fit> = None;
    for init in inits {
        let f = space.fit(rgb, init);
        let better = match best {
            Some(b) => f.delta_e < b.delta_e,
            None => true,
        };
        if better {
            best = Some(f);
        }
        if f.delta_e < 1e-4 {
            break;
        }
    }
    best.expect("at least one starting point")
}

/// Solves the start slice z = `z` of one max channel, walking from the grey corner x = y = 1
/// (whose answer is the constant spectrum z) outward; result indexed `[yi * res + xi]`.
fn solve_start_slice(space: &FitSpace, res: usize, max_channel: usize, z: f64) -> Vec<[f64; 3]> {
    let grey = [0.0, 0.0, (z - 0.5) / (z * (1.0 - z)).sqrt()];
    let coord = |i: usize| i as f64 / (res - 1) as f64;
    let mut sol = vec![grey; res * res];
    for xi in (0..res).rev() {
        for yi in (0..res).rev() {
            let rgb = node_rgb(max_channel, z, coord(xi), coord(yi));
            let mut inits = Vec::with_capacity(2);
            if yi + 1 < res {
                inits.push(sol[(yi + 1) * res + xi]);
            }
            if xi + 1 < res {
                inits.push(sol[yi * res + xi + 1]);
            }
            if inits.is_empty() {
                inits.push(grey);
            }
            sol[yi * res + xi] = fit_from(space, rgb, inits).coeffs_t;
        }
    }
    sol
}

/// Solves the column (max channel, x, y) over all z, walking up and down from the start slice
/// with each fit starting from its neighbour's solution; result indexed by z.
fn solve_column(
    space: &FitSpace,
    scale: &[f32],
    start: usize,
    max_channel: usize,
    x: f64,
    y: f64,
    start_coeffs: [f64; 3],
) -> Vec<Fit> {
    let rgb = |k: usize| node_rgb(max_channel, f64::from(scale[k]), x, y);
    let mut fits = vec![
        Fit {
            coeffs_t: start_coeffs,
            delta_e: f64::INFINITY
        };
        scale.len()
    ];
    fits[start] = fit_from(space, rgb(start), [start_coeffs]);
    for k in start + 1..scale.len() {
        fits[k] = fit_from(space, rgb(k), [fits[k - 1].coeffs_t]);
    }
    for k in (0..start).rev() {
        fits[k] = fit_from(space, rgb(k), [fits[k + 1].coeffs_t]);
    }
    fits
}

/// Generates the full `3 × res³` table for a space (rayon-parallel over columns).
#[must_use]
pub fn generate(space: &FitSpace, res: usize) -> GeneratedTable {
    assert!(res >= 2, "table resolution must be at least 2");
    let scale = scale_nodes(res);
    // The paper's (and pbrt-v4's) start slice, a dark level where every chromaticity is easy.
    let start = res / 5;
    let z_start = f64::from(scale[start]);
    let start_slices: Vec<Vec<[f64; 3]>> = (0..3)
        .into_par_iter()
        .map(|m| solve_start_slice(space, res, m, z_start))
        .collect();
    let columns: Vec<(usize, usize)> = (0..3)
        .flat_map(|m| (0..res * res).map(move |i| (m, i)))
        .collect();
    let coord = |i: usize| i as f64 / (res - 1) as f64;
    let solved: Vec<Vec<Fit>> = columns
        .par_iter()
        .map(|&(m, i)| {
            let (xi, yi) = (i % res, i / res);
            solve_column(
                space,
                &scale,
                start,
                m,
                coord(xi),
                coord(yi),
                start_slices[m][i],
            )
        })
        .collect();
    // Reorder [m][y][x][z] -> [m][z][y][x].
    let mut coeffs_nm = vec![0.0f32; 3 * res * res * res * 3];
    let mut worst = (0.0, [0.0; 3]);
    let mut sum = 0.0;
    for (&(m, i), column) in columns.iter().zip(&solved) {
        let (xi, yi) = (i % res, i / res);
        for (k, f) in column.iter().enumerate() {
            let o = 3 * (((m * res + k) * res + yi) * res + xi);
            let nm = coeffs_t_to_nm(f.coeffs_t);
            for j in 0..3 {
                coeffs_nm[o + j] = nm[j] as f32;
            }
            sum += f.delta_e;
            if f.delta_e > worst.0 {
                worst = (
                    f.delta_e,
                    node_rgb(m, f64::from(scale[k]), coord(xi), coord(yi)).to_array(),
                );
            }
        }
    }
    GeneratedTable {
        res,
        illuminant_1nm: space.illuminant_1nm.iter().map(|&v| v as f32).collect(),
        scale,
        coeffs_nm,
        worst,
        mean_delta_e: sum / (3 * res * res * res) as f64,
    }
}

/// Serialises a table: the one-line text `header` (a `#` comment ending in a newline is added),
/// then little-endian `u32` res, `u32` n = 471, n × `f32` illuminant (360–830 nm at 1 nm),
/// `res` × `f32` brightness nodes, `3 × res³ × 3` × `f32` coefficients for λ in nm.
#[must_use]
pub fn encode(table: &GeneratedTable, header: &str) -> Vec<u8> {
    let mut out =
        Vec::with_capacity(header.len() + 8 + 4 * (table.scale.len() + table.coeffs_nm.len()));
    out.extend_from_slice(b"# ");
    out.extend_from_slice(header.replace('\n', " ").as_bytes());
    out.push(b'\n');
    out.extend_from_slice(&(table.res as u32).to_le_bytes());
    out.extend_from_slice(&(table.illuminant_1nm.len() as u32).to_le_bytes());
    for v in table
        .illuminant_1nm
        .iter()
        .chain(&table.scale)
        .chain(&table.coeffs_nm)
    {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nm_conversion_matches_the_polynomial_in_t() {
        let c = [12.5, -7.25, 3.0];
        let nm = coeffs_t_to_nm(c);
        for lambda in [360.0, 455.5, 600.0, 830.0] {
            let t = (lambda - 360.0) / 470.0;
            let in_t = (c[0] * t + c[1]) * t + c[2];
            let in_nm = (nm[0] * lambda + nm[1]) * lambda + nm[2];
            assert!((in_t - in_nm).abs() < 1e-9, "{lambda}: {in_t} vs {in_nm}");
        }
    }

    #[test]
    fn scale_nodes_span_zero_to_one_and_increase() {
        let s = scale_nodes(64);
        assert_eq!(s[0], 0.0);
        assert_eq!(s[63], 1.0);
        assert!(s.windows(2).all(|w| w[1] > w[0]));
        // smoothstep(smoothstep(0.5)) = 0.5 (the curve is symmetric about the middle).
        assert!((scale_nodes(3)[1] - 0.5).abs() < 1e-7);
    }

    #[test]
    fn recovers_known_coefficients() {
        // The RGB of a known sigmoid spectrum, integrated by the colour module (not by the fit):
        // Gauss–Newton from the flat start must find the same coefficients (the map is
        // one-to-one inside the space) and a zero CIELAB error.
        use crate::color::{lab::xyz_to_lab, Observer, RgbSpace};
        let observer = Observer::cie1931_2();
        let d65 = crate::spectrum::builtin::lookup("D65").unwrap().unwrap();
        let illum = |l: f64| f64::from(d65.eval(l as f32));
        let srgb = RgbSpace::srgb();
        let lambdas: Vec<f64> = (0..FIT_SAMPLES)
            .map(|i| FIT_LAMBDA_MIN_NM + i as f64)
            .collect();
        let space = FitSpace::new(
            &lambdas.iter().map(|&l| illum(l)).collect::<Vec<_>>(),
            &lambdas
                .iter()
                .map(|&l| observer.xyz_bar(l))
                .collect::<Vec<_>>(),
            srgb.rgb_to_xyz,
            xyz_to_lab,
        );
        for truth in [[-8.0, 6.0, -1.0], [3.0, -5.0, 0.5], [0.0, 2.0, -1.5]] {
            let s = |l: f64| {
                let t = (l - 360.0) / 470.0;
                let x = (truth[0] * t + truth[1]) * t + truth[2];
                0.5 + x / (2.0 * (1.0 + x * x).sqrt())
            };
            let rgb = srgb.xyz_to_rgb * (observer.reflectance_to_xyz(s, illum) / 100.0);
            let f = space.fit(rgb, [0.0, 0.0, 0.0]);
            assert!(f.delta_e < 1e-4, "{truth:?}: residual {}", f.delta_e);
            for k in 0..3 {
                assert!(
                    (f.coeffs_t[k] - truth[k]).abs() < 1e-3,
                    "{truth:?} -> {:?}",
                    f.coeffs_t
                );
            }
        }
    }
}
