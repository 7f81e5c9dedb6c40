//! Round trip RGB → sigmoid spectrum (table lookup, as the renderer does it) → XYZ → RGB for
//! every shipped uplift table (issue 2: within 2e-3 absolute on a 32³ grid of in-gamut values,
//! reflectances within [0, 1]).
//!
//! Everything except the table lookup is computed here, independently of the library: the CIE
//! 1931 2° observer and the illuminants are read from `../shared/data` (the CSVs exported from
//! CIE publications), the XYZ → RGB matrices from `reference_values.json` (colour-science's
//! derivation from the primaries), and the CIE daylight SPD for the ACES white from the S0/S1/S2
//! basis with CIE 015:2018 eq. 4.7–4.9.
//!
//! "In gamut" for a reflectance means inside the object-colour solid of the illuminant (the set
//! of XYZ that some reflectance in [0, 1] produces, a zonotope). The whole sRGB cube lies inside
//! it; the saturated corners of Rec.2020, ACEScg and Display P3 do not, and no reflectance — of
//! any form — reproduces them. For those spaces the bound is asserted at every grid point whose
//! XYZ is inside the solid shrunk toward its centre by [`SOLID_MARGIN`] (its gauge, computed
//! from the zonotope's support function, is below 1 − margin).

use serde_json::Value;
use std::collections::HashMap;
use unweave::spectrum::uplift::UpliftTable;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/");
const BOUND: f64 = 2e-3;
const GRID: usize = 32;
/// Relative shrink of the object-colour solid defining "in gamut" for the wide spaces.
const SOLID_MARGIN: f64 = 0.1;

/// `wavelength_nm,<columns>` CSV → (wavelengths, columns by name).
fn read_csv(file: &str) -> (Vec<f64>, HashMap<String, Vec<f64>>) {
    let path = format!("{DATA}{file}");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_owned)
        .collect();
    let mut wl = Vec::new();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len() - 1];
    for line in lines {
        let v: Vec<f64> = line
            .split(',')
            .map(|s| s.trim().parse().expect("number"))
            .collect();
        wl.push(v[0]);
        for (c, x) in cols.iter_mut().zip(&v[1..]) {
            c.push(*x);
        }
    }
    (wl, header[1..].iter().cloned().zip(cols).collect())
}

/// Linear interpolation with end values held.
fn interp(wl: &[f64], v: &[f64], l: f64) -> f64 {
    if l <= wl[0] {
        return v[0];
    }
    if l >= wl[wl.len() - 1] {
        return v[v.len() - 1];
    }
    let k = wl.iter().position(|&w| w > l).expect("inside");
    let f = (l - wl[k - 1]) / (wl[k] - wl[k - 1]);
    v[k - 1] + f * (v[k] - v[k - 1])
}

/// Wavelengths of the sums: 360..=830 nm at 1 nm.
fn lambdas() -> Vec<f64> {
    (360..=830).map(f64::from).collect()
}

fn cmfs() -> Vec<[f64; 3]> {
    let (wl, c) = read_csv("cmfs/cie1931_2deg_xyz.csv");
    lambdas()
        .iter()
        .map(|&l| ["x_bar", "y_bar", "z_bar"].map(|n| interp(&wl, &c[n], l)))
        .collect()
}

fn d65() -> Vec<f64> {
    let (wl, c) = read_csv("illuminants/cie_d65.csv");
    lambdas()
        .iter()
        .map(|&l| interp(&wl, &c["D65"], l))
        .collect()
}

/// CIE daylight with chromaticity (x, y): S0 + M1 S1 + M2 S2 (CIE 015:2018 eq. 4.7–4.9).
fn daylight(x: f64, y: f64) -> Vec<f64> {
    let (wl, c) = read_csv("illuminants/cie_d_series_basis_s0_s1_s2.csv");
    let d = 0.0241 + 0.2562 * x - 0.7341 * y;
    let m1 = (-1.3515 - 1.7703 * x + 5.9114 * y) / d;
    let m2 = (0.0300 - 31.4424 * x + 30.0717 * y) / d;
    lambdas()
        .iter()
        .map(|&l| {
            interp(&wl, &c["S0"], l) + m1 * interp(&wl, &c["S1"], l) + m2 * interp(&wl, &c["S2"], l)
        })
        .collect()
}

fn xyz_to_rgb(space_key: &str) -> [[f64; 3]; 3] {
    let path = format!("{DATA}reference_values.json");
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("json")).expect("json");
    let m = &json["rgb_colourspaces"][space_key]["matrix_XYZ_to_RGB_derived_npm"];
    let row = |i: usize| [0, 1, 2].map(|j| m[i][j].as_f64().expect("matrix entry"));
    [row(0), row(1), row(2)]
}

fn mul(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

/// Per-wavelength RGB weights: illuminant × CMF, normalised so Σ I ȳ = 1, in the space's RGB.
fn rgb_weights(illuminant: &[f64], m: &[[f64; 3]; 3]) -> Vec<[f64; 3]> {
    let cmf = cmfs();
    let norm: f64 = illuminant.iter().zip(&cmf).map(|(i, c)| i * c[1]).sum();
    illuminant
        .iter()
        .zip(&cmf)
        .map(|(i, c)| mul(m, c.map(|v| v * i / norm)))
        .collect()
}

/// Gauge of `rgb` in the object-colour solid (zonotope Σ w_i φ_i, w ∈ [0, 1]), about its centre
/// ½ Σ φ_i: max over directions n of n·(rgb − centre) / (½ Σ |n·φ_i|). Below 1 inside. The
/// maximum is taken over a dense set of directions (Fibonacci sphere), so this slightly
/// underestimates the true gauge; the margin absorbs that.
struct Solid {
    centre: [f64; 3],
    dirs: Vec<([f64; 3], f64)>,
}

impl Solid {
    fn new(phi: &[[f64; 3]]) -> Self {
        let centre = [0, 1, 2].map(|k| 0.5 * phi.iter().map(|p| p[k]).sum::<f64>());
        let n_dirs = 6000;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let dirs = (0..n_dirs)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n_dirs as f64;
                let r = (1.0 - z * z).sqrt();
                let n = [
                    r * (golden * i as f64).cos(),
                    r * (golden * i as f64).sin(),
                    z,
                ];
                let half_width: f64 = 0.5
                    * phi
                        .iter()
                        .map(|p| (n[0] * p[0] + n[1] * p[1] + n[2] * p[2]).abs())
                        .sum::<f64>();
                (n, half_width)
            })
            .collect();
        Self { centre, dirs }
    }

    fn gauge(&self, rgb: [f64; 3]) -> f64 {
        let d = [0, 1, 2].map(|k| rgb[k] - self.centre[k]);
        self.dirs
            .iter()
            .map(|(n, h)| (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / h)
            .fold(0.0, f64::max)
    }
}

struct Stats {
    tested: usize,
    max_err: f64,
    worst_rgb: [f64; 3],
    mean_err: f64,
    min_refl: f32,
    max_refl: f32,
}

fn round_trip(name: &str, illuminant: &[f64], space_key: &str, whole_cube: bool) -> Stats {
    let table = UpliftTable::for_space(name).unwrap_or_else(|| panic!("no table for {name}"));
    let m = xyz_to_rgb(space_key);
    let w = rgb_weights(illuminant, &m);
    let solid = Solid::new(&w);
    let lambda: Vec<f32> = lambdas().iter().map(|&l| l as f32).collect();
    let mut s = Stats {
        tested: 0,
        max_err: 0.0,
        worst_rgb: [0.0; 3],
        mean_err: 0.0,
        min_refl: 1.0,
        max_refl: 0.0,
    };
    let coord = |i: usize| i as f64 / (GRID - 1) as f64;
    for ri in 0..GRID {
        for gi in 0..GRID {
            for bi in 0..GRID {
                let rgb = [coord(ri), coord(gi), coord(bi)];
                let poly = table.lookup(rgb.map(|v| v as f32));
                let mut out = [0.0f64; 3];
                for (l, wk) in lambda.iter().zip(&w) {
                    let r = poly.eval(*l);
                    s.min_refl = s.min_refl.min(r);
                    s.max_refl = s.max_refl.max(r);
                    for k in 0..3 {
                        out[k] += f64::from(r) * wk[k];
                    }
                }
                let err = (0..3).map(|k| (out[k] - rgb[k]).abs()).fold(0.0, f64::max);
                if !whole_cube && solid.gauge(rgb) > 1.0 - SOLID_MARGIN {
                    continue;
                }
                s.tested += 1;
                s.mean_err += err;
                if err > s.max_err {
                    s.max_err = err;
                    s.worst_rgb = rgb;
                }
            }
        }
    }
    s.mean_err /= s.tested as f64;
    println!(
        "{name}: {} of {} grid points tested; round-trip error max {:.2e} at rgb {:?}, mean {:.2e}; reflectance in [{}, {}]",
        s.tested,
        GRID * GRID * GRID,
        s.max_err,
        s.worst_rgb,
        s.mean_err,
        s.min_refl,
        s.max_refl
    );
    s
}

fn check(s: &Stats, name: &str) {
    assert!(
        (0.0..=1.0).contains(&s.min_refl) && (0.0..=1.0).contains(&s.max_refl),
        "{name}: reflectance outside [0, 1]"
    );
    assert!(
        s.max_err <= BOUND,
        "{name}: round-trip error {:.3e} at rgb {:?} exceeds {BOUND}",
        s.max_err,
        s.worst_rgb
    );
}

#[test]
fn srgb_whole_cube_round_trips() {
    let s = round_trip("srgb", &d65(), "sRGB", true);
    assert_eq!(s.tested, GRID * GRID * GRID);
    check(&s, "srgb");
}

#[test]
fn rec2020_round_trips_inside_the_object_colour_solid() {
    let s = round_trip("rec2020", &d65(), "ITU-R BT.2020", false);
    check(&s, "rec2020");
}

#[test]
fn acescg_round_trips_inside_the_object_colour_solid() {
    // ACES white (ACES S-2014-004): xy = (0.32168, 0.33767).
    let s = round_trip("acescg", &daylight(0.32168, 0.33767), "ACEScg", false);
    check(&s, "acescg");
}

#[test]
fn display_p3_round_trips_inside_the_object_colour_solid() {
    let s = round_trip("display_p3", &d65(), "Display P3", false);
    check(&s, "display_p3");
}

/// RGB of a spectrum given per 1 nm sample, with the weights of [`rgb_weights`].
fn rgb_of(values: impl Iterator<Item = f64>, w: &[[f64; 3]]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (v, wk) in values.zip(w) {
        for k in 0..3 {
            out[k] += v * wk[k];
        }
    }
    out
}

#[test]
fn unbounded_rgb_round_trips_at_its_scale() {
    // pbrt-v4's unbounded role: scale = 2 max, shape = bounded lookup of rgb / scale.
    let table = UpliftTable::for_space("srgb").expect("srgb table");
    let w = rgb_weights(&d65(), &xyz_to_rgb("sRGB"));
    for rgb in [
        [2.0, 1.0, 0.5],
        [0.1, 0.3, 0.05],
        [10.0, 10.0, 10.0],
        [0.0, 3.0, 0.0],
    ] {
        let up = table.unbounded(rgb.map(|v| v as f32));
        let out = rgb_of(lambdas().iter().map(|&l| f64::from(up.eval(l as f32))), &w);
        let scale = 2.0 * rgb.iter().copied().fold(0.0, f64::max);
        for k in 0..3 {
            assert!(
                (out[k] - rgb[k]).abs() <= BOUND * scale,
                "{rgb:?} -> {out:?}"
            );
        }
    }
}

#[test]
fn illuminant_rgb_has_the_colour_of_the_rgb() {
    // An emitter's spectrum seen directly: XYZ = Σ E x̄ / Σ ȳ (luminance of the constant 1 is 1),
    // so RGB (1, 1, 1) must come out as the space's white, (1, 1, 1).
    let cmf = cmfs();
    let y_sum: f64 = cmf.iter().map(|c| c[1]).sum();
    for (name, key) in [
        ("srgb", "sRGB"),
        ("acescg", "ACEScg"),
        ("rec2020", "ITU-R BT.2020"),
    ] {
        let table = UpliftTable::for_space(name).expect("table");
        let m = xyz_to_rgb(key);
        for rgb in [[1.0, 1.0, 1.0], [0.2, 0.5, 0.8], [3.0, 1.0, 0.25]] {
            let up = table.illuminant_rgb(rgb.map(|v| v as f32));
            let mut xyz = [0.0; 3];
            for (l, c) in lambdas().iter().zip(&cmf) {
                let e = f64::from(up.eval(*l as f32));
                for k in 0..3 {
                    xyz[k] += e * c[k] / y_sum;
                }
            }
            let out = mul(&m, xyz);
            let scale = 2.0 * rgb.iter().copied().fold(0.0, f64::max);
            for k in 0..3 {
                assert!(
                    (out[k] - rgb[k]).abs() <= BOUND * scale,
                    "{name} {rgb:?} -> {out:?}"
                );
            }
        }
    }
}

/// Largest relative luminance error of the round trip, for neutral colours and for colours of
/// six chromaticities (channel ratios), at brightnesses from 5e-4 to 0.95: (brightness, error of
/// the greys, error of the colours) per brightness. The absolute bound above cannot see dark
/// colours (a 6 % error at a grey of 0.0027 is 1.6e-4 absolute); a render can, since in an
/// enclosure every bounce multiplies by it.
fn relative_luminance_errors(
    name: &str,
    illuminant: &[f64],
    space_key: &str,
    ratios: &[(f64, f64)],
) -> Vec<(f64, f64, f64)> {
    let table = UpliftTable::for_space(name).expect("table");
    let m = xyz_to_rgb(space_key);
    let w = rgb_weights(illuminant, &m);
    // Luminance of RGB: the middle row of RGB → XYZ (the inverse of the matrix), Y = 1 for white.
    let y_row = invert(&m)[1];
    let y = |c: [f64; 3]| (0..3).map(|k| y_row[k] * c[k]).sum::<f64>();
    let mut brightness = vec![
        0.0005, 0.001, 0.0027, 0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.18,
    ];
    brightness.extend((5..=19).map(|k| f64::from(k) * 0.05));
    let error = |rgb: [f64; 3]| {
        let poly = table.lookup(rgb.map(|v| v as f32));
        let out = rgb_of(
            lambdas().iter().map(|&l| f64::from(poly.eval(l as f32))),
            &w,
        );
        (y(out) / y(rgb) - 1.0).abs()
    };
    brightness
        .iter()
        .map(|&z| {
            let grey = error([z; 3]);
            let mut colour = 0.0f64;
            for &(a, b) in ratios {
                for rgb in [[z, a * z, b * z], [b * z, z, a * z], [a * z, b * z, z]] {
                    colour = colour.max(error(rgb));
                }
            }
            (z, grey, colour)
        })
        .collect()
}

fn invert(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let cofactor = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| cofactor(j, i) / det))
}

#[test]
fn dark_colours_keep_their_luminance() {
    // Measured with interpolation in S⁻¹(z) along the brightness axis: greys within 1e-6 in
    // every space; sRGB colours within 4.6e-3 below a brightness of 0.02 and 9e-4 above it, the
    // wide spaces' within 1.2e-2 at 5e-4, 5e-3 below 0.02 and 1.8e-3 up to 0.8. Interpolated
    // linearly in z, as before, sRGB greys were off by up to 6.6 % (0.0027) and 0.36 % (0.18),
    // its colours by up to 9 %.
    // The primaries and secondaries of the wide spaces lie on or near the spectrum locus, out of
    // reach of any reflectance (see the module docs): their colours keep a channel ≥ 0.1 × z.
    let srgb_ratios = [
        (0.5, 0.25),
        (0.1, 0.6),
        (0.9, 0.95),
        (0.3, 0.0),
        (0.7, 0.7),
        (0.0, 0.0),
    ];
    let wide_ratios = [(0.5, 0.25), (0.1, 0.6), (0.9, 0.95), (0.3, 0.1), (0.7, 0.7)];
    for (name, illuminant, key, ratios) in [
        ("srgb", d65(), "sRGB", &srgb_ratios[..]),
        ("rec2020", d65(), "ITU-R BT.2020", &wide_ratios[..]),
        ("display_p3", d65(), "Display P3", &wide_ratios[..]),
        (
            "acescg",
            daylight(0.32168, 0.33767),
            "ACEScg",
            &wide_ratios[..],
        ),
    ] {
        for (z, grey, colour) in relative_luminance_errors(name, &illuminant, key, ratios) {
            println!("{name} brightness {z}: grey {grey:.2e}, colours {colour:.2e}");
            assert!(grey < 1e-5, "{name}: grey {z} off by {grey:.3e}");
            if name != "srgb" && z > 0.8 {
                continue; // bright and saturated: outside the wide spaces' object-colour solids
            }
            let bound = if z < 0.001 {
                1.5e-2
            } else if z < 0.02 {
                6e-3
            } else {
                2e-3
            };
            assert!(
                colour < bound,
                "{name}: colours of brightness {z} off by {colour:.3e}"
            );
        }
    }
}
