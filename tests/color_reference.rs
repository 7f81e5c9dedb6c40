//! Reproduces the colorimetric oracles in `../shared/data/reference_values.json` (computed with
//! colour-science 0.4.7 from CIE/ITU/SMPTE tables; see `../shared/data/README.md`).
//!
//! Each test prints the largest deviation it saw, so `cargo test -- --nocapture` shows how close
//! the implementation is, not just that it is within tolerance.

use std::path::Path;

use glam::{DMat3, DVec2, DVec3};
use serde_json::Value;
use unweave::color::delta_e::delta_e_2000;
use unweave::color::dominant::dominant_wavelength;
use unweave::color::ictcp::{ictcp_to_xyz, xyz_to_ictcp};
use unweave::color::jzazbz::{jzazbz_to_xyz, xyz_to_jzazbz};
use unweave::color::lab::xyz_to_lab;
use unweave::color::temperature::{cct_duv, planckian_xy};
use unweave::color::xyz::{xy_to_uv_1960, xy_to_xyz, xyz_to_xy};
use unweave::color::{Observer, RgbSpace};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data");

fn reference() -> Value {
    let text = std::fs::read_to_string(format!("{SHARED}/reference_values.json"))
        .expect("reference_values.json is readable");
    serde_json::from_str(&text).expect("reference_values.json is valid JSON")
}

fn v3(v: &Value) -> DVec3 {
    let a: Vec<f64> = serde_json::from_value(v.clone()).expect("3 numbers");
    DVec3::new(a[0], a[1], a[2])
}

fn v2(v: &Value) -> DVec2 {
    let a: Vec<f64> = serde_json::from_value(v.clone()).expect("2 numbers");
    DVec2::new(a[0], a[1])
}

/// A row-major 3×3 JSON matrix as a glam (column-major) matrix.
fn mat(v: &Value) -> DMat3 {
    let rows: [[f64; 3]; 3] = serde_json::from_value(v.clone()).expect("3×3 matrix");
    DMat3::from_cols_array_2d(&rows).transpose()
}

/// A shared multi-column spectral CSV: wavelengths and named columns.
struct Csv {
    wavelengths_nm: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
}

fn read_csv(relative: &str) -> Csv {
    let text = std::fs::read_to_string(Path::new(SHARED).join(relative)).expect("csv readable");
    let mut lines = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let mut columns: Vec<(String, Vec<f64>)> = header[1..]
        .iter()
        .map(|h| (h.clone(), Vec::new()))
        .collect();
    let mut wavelengths_nm = Vec::new();
    for line in lines {
        let mut f = line.split(',').map(|x| x.trim().parse::<f64>().unwrap());
        wavelengths_nm.push(f.next().unwrap());
        for (c, v) in columns.iter_mut().zip(f) {
            c.1.push(v);
        }
    }
    Csv {
        wavelengths_nm,
        columns,
    }
}

impl Csv {
    fn column(&self, name: &str) -> &[f64] {
        &self
            .columns
            .iter()
            .find(|c| c.0 == name)
            .unwrap_or_else(|| panic!("{name}"))
            .1
    }

    /// Linear interpolation of a column; zero outside the table (numpy `interp` with
    /// `left=right=0`, the reference's `linear_1nm_zero_outside` convention).
    fn linear_zero_outside(&self, name: &str, lambda_nm: f64) -> f64 {
        let v = self.column(name);
        let w = &self.wavelengths_nm;
        if lambda_nm < w[0] || lambda_nm > w[w.len() - 1] {
            return 0.0;
        }
        let k = w.partition_point(|x| *x <= lambda_nm).clamp(1, w.len() - 1);
        let t = (lambda_nm - w[k - 1]) / (w[k] - w[k - 1]);
        v[k - 1] + t * (v[k] - v[k - 1])
    }

    /// Linear interpolation, held at the end values outside (the product's convention).
    fn linear_held(&self, name: &str, lambda_nm: f64) -> f64 {
        let w = &self.wavelengths_nm;
        let l = lambda_nm.clamp(w[0], w[w.len() - 1]);
        self.linear_zero_outside(name, l)
    }
}

fn rel_err(a: DVec3, b: DVec3) -> f64 {
    ((a - b).abs() / b.abs().max(DVec3::splat(1e-300))).max_element()
}

/// XYZ within 1e-3 relative or 0.01 absolute (per component), the tolerance.
fn xyz_close(a: DVec3, b: DVec3, rel: f64, abs: f64) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() <= abs.max(rel * b[i].abs()))
}

const ILLUMINANTS: [(&str, &str, &str); 7] = [
    ("D65", "illuminants/cie_d65.csv", "D65"),
    ("D50", "illuminants/cie_d50.csv", "D50"),
    ("A", "illuminants/cie_a.csv", "A"),
    ("E", "illuminants/cie_e.csv", "E"),
    ("F2", "illuminants/cie_fl1-fl12.csv", "F2"),
    ("F7", "illuminants/cie_fl1-fl12.csv", "F7"),
    ("F11", "illuminants/cie_fl1-fl12.csv", "F11"),
];

#[test]
fn illuminant_white_points_linear_1nm_zero_outside() {
    // Same input convention as the reference: exact to rounding.
    let r = reference();
    let obs = Observer::cie1931_2();
    let mut worst = 0.0f64;
    for (key, file, column) in ILLUMINANTS {
        let csv = read_csv(file);
        let xyz = obs.white_point_xyz(|l| csv.linear_zero_outside(column, l));
        let e = &r["illuminants_cie1931_2deg"][key]["linear_1nm_zero_outside"];
        let err = rel_err(xyz, v3(&e["XYZ"]));
        worst = worst.max(err);
        assert!(err < 1e-12, "{key}: {xyz} vs {}", e["XYZ"]);
        assert!(
            (xyz_to_xy(xyz) - v2(&e["xy"])).abs().max_element() < 1e-12,
            "{key}"
        );
    }
    println!("white points (1 nm, zero outside): worst relative XYZ error {worst:.2e}");
}

#[test]
fn illuminant_white_points_astm_e308_5nm() {
    // colour's ASTM E308 result for these 5 nm SPDs is the 5 nm sum over the SPD's own range
    // (CMFs sub-sampled at 5 nm). Feeding the same samples through `white_point_xyz` must
    // reproduce it to rounding.
    let r = reference();
    let obs = Observer::cie1931_2();
    // Only the SPDs that start at or below 360 nm (D65, D50, A, from 300 nm): for E and the
    // F series (380–780 nm) colour extrapolates differently, which moves XYZ by up to 4e-5.
    for (key, file, column) in &ILLUMINANTS[..3] {
        let csv = read_csv(file);
        let xyz = obs.white_point_xyz(|l| {
            if l.rem_euclid(5.0) == 0.0 {
                csv.linear_zero_outside(column, l)
            } else {
                0.0
            }
        });
        let want = v3(&r["illuminants_cie1931_2deg"][key]["astm_e308"]["XYZ"]);
        assert!(rel_err(xyz, want) < 1e-12, "{key}: {xyz} vs {want}");
    }
}

#[test]
fn illuminant_white_points_from_builtin_spectra() {
    // The product path: the built-in illuminants (f32, linear interpolation, ends held) at 1 nm.
    // Against the same interpolation with zero outside: within 1e-3 relative / 0.01 absolute
    // (f32 storage and the held ends are the only differences). Against colour's ASTM E308 and
    // Integration methods — different spectral interpolations — within 4e-4 in xy, which is
    // the spread between those methods for the line spectra of F2/F7/F11.
    let r = reference();
    let obs = Observer::cie1931_2();
    let (mut worst_xyz, mut worst_xy) = (0.0f64, 0.0f64);
    for (key, _, _) in ILLUMINANTS {
        let s = unweave::spectrum::builtin::lookup(key).unwrap().unwrap();
        let xyz = obs.white_point_xyz(|l| f64::from(s.eval(l as f32)));
        let e = &r["illuminants_cie1931_2deg"][key];
        let want = v3(&e["linear_1nm_zero_outside"]["XYZ"]);
        worst_xyz = worst_xyz.max(rel_err(xyz, want));
        assert!(xyz_close(xyz, want, 1e-3, 0.01), "{key}: {xyz} vs {want}");
        for method in ["astm_e308", "integration"] {
            let want_xy = v2(&e[method]["xy"]);
            let dxy = (xyz_to_xy(xyz) - want_xy).abs().max_element();
            worst_xy = worst_xy.max(dxy);
            assert!(
                dxy < 4e-4,
                "{key} {method}: xy {} vs {want_xy}",
                xyz_to_xy(xyz)
            );
        }
        let cie = v2(&e["cie_tabulated_xy"]);
        assert!(
            (xyz_to_xy(xyz) - cie).abs().max_element() < 4e-4,
            "{key}: CIE tabulated {cie}"
        );
    }
    println!("built-in white points: worst relative XYZ {worst_xyz:.2e} (vs 1 nm linear), worst xy {worst_xy:.2e} (vs ASTM E308/Integration)");
}

#[test]
fn illuminant_cct_and_duv() {
    // Reference: Ohno 2013 (colour) on the ASTM E308 xy. We compute the exact minimum-distance
    // CCT; Ohno 2013 approximates it within well under 1 K.
    let r = reference();
    let (mut worst_k, mut worst_duv) = (0.0f64, 0.0f64);
    for (key, _, _) in ILLUMINANTS {
        let e = &r["illuminants_cie1931_2deg"][key];
        let xy = v2(&e["astm_e308"]["xy"]);
        let c = cct_duv(xy).unwrap();
        let want_k = e["CCT_K_ohno2013_from_astm_xy"].as_f64().unwrap();
        let want_duv = e["Duv_ohno2013_from_astm_xy"].as_f64().unwrap();
        worst_k = worst_k.max((c.cct_k - want_k).abs());
        worst_duv = worst_duv.max((c.duv - want_duv).abs());
        assert!(
            (c.cct_k - want_k).abs() < 1.0,
            "{key}: {} K vs {want_k} K",
            c.cct_k
        );
        assert!(
            (c.duv - want_duv).abs() < 1e-5,
            "{key}: Duv {} vs {want_duv}",
            c.duv
        );
    }
    println!("CCT: worst |ΔT| {worst_k:.3} K, worst |ΔDuv| {worst_duv:.2e}");
}

#[test]
fn blackbody_chromaticity_and_cct() {
    let r = reference();
    let obs = Observer::cie1931_2();
    let (mut worst_xy, mut worst_k) = (0.0f64, 0.0f64);
    for (t, e) in r["blackbody"]["chromaticity"].as_object().unwrap() {
        let t_k: f64 = t.parse().unwrap();
        let xy = planckian_xy(obs, t_k);
        let dxy = (xy - v2(&e["xy"])).abs().max_element();
        let duv = (xy_to_uv_1960(xy) - v2(&e["uv_1960"])).abs().max_element();
        worst_xy = worst_xy.max(dxy);
        // colour uses c2 = 0.014388 m·K, we the CODATA 2018 value 0.01438777; the shift is < 1e-5.
        assert!(dxy < 1e-5 && duv < 1e-5, "{t_k} K: {xy} vs {}", e["xy"]);
        if (2000.0..=10000.0).contains(&t_k) {
            // The CCT of a blackbody's own chromaticity is its temperature (to the c2 difference).
            let c = cct_duv(v2(&e["xy"])).unwrap();
            worst_k = worst_k.max((c.cct_k - t_k).abs());
            assert!((c.cct_k - t_k).abs() < 1.0, "{t_k} K: CCT {}", c.cct_k);
            assert!(c.duv.abs() < 1e-6, "{t_k} K: Duv {}", c.duv);
        }
    }
    println!("blackbody: worst xy {worst_xy:.2e}, worst CCT {worst_k:.3} K");
}

#[test]
fn rgb_colourspace_matrices_are_derived_exactly() {
    let r = reference();
    let names = [
        ("sRGB", "srgb"),
        ("DCI-P3", "dci-p3"),
        ("Display P3", "display-p3"),
        ("ACEScg", "acescg"),
        ("ACES2065-1", "aces2065-1"),
        ("ITU-R BT.2020", "rec2020"),
        ("Adobe RGB (1998)", "adobe-rgb"),
    ];
    let mut worst = 0.0f64;
    for (key, ours) in names {
        let e = &r["rgb_colourspaces"][key];
        let space = RgbSpace::by_name(ours).unwrap();
        for (i, p) in ["R", "G", "B"].iter().enumerate() {
            assert_eq!(
                space.primaries_xy[i],
                v2(&e["primaries_xy"][p]),
                "{key} {p}"
            );
        }
        assert_eq!(space.white_xy, v2(&e["whitepoint_xy"]), "{key}");
        for (m, field) in [
            (space.rgb_to_xyz, "matrix_RGB_to_XYZ_derived_npm"),
            (space.xyz_to_rgb, "matrix_XYZ_to_RGB_derived_npm"),
            (
                space.rgb_to_xyz_f32().as_dmat3(),
                "matrix_RGB_to_XYZ_derived_npm",
            ),
        ] {
            let d = (m - mat(&e[field]))
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f64::max);
            if field.contains("RGB_to") || !field.is_empty() {
                worst = worst.max(d);
            }
            assert!(d < 1e-6, "{key} {field}: max deviation {d:e}\n{m}");
        }
        // The standards' rounded matrices (IEC 61966-2-1: 4 decimals, Adobe: 5) agree with the
        // derived ones to their rounding.
        let d = (space.rgb_to_xyz - mat(&e["matrix_RGB_to_XYZ_colour"]))
            .abs()
            .max_element_all();
        assert!(d < 6e-5, "{key} published matrix: {d:e}");
    }
    // sRGB luminance coefficients (ITU-R BT.709: 0.2126, 0.7152, 0.0722).
    let k = RgbSpace::srgb().luminance_coefficients();
    assert!(
        (k - DVec3::new(0.2126, 0.7152, 0.0722)).abs().max_element() < 5e-5,
        "{k}"
    );
    println!("colour-space matrices: worst deviation {worst:.2e}");
}

trait MaxAll {
    fn max_element_all(&self) -> f64;
}
impl MaxAll for DMat3 {
    fn max_element_all(&self) -> f64 {
        self.to_cols_array().into_iter().fold(0.0, f64::max)
    }
}

fn patch_names(r: &Value, set: &str) -> Vec<String> {
    r["colorchecker_lab_d65_2deg"][set]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect()
}

/// "01 dark skin" → "dark skin" (the CSV column) and "colorchecker:dark_skin" (built-in name).
fn patch_column(key: &str) -> &str {
    &key[3..]
}

#[test]
fn colorchecker_ohta_astm_e308_reproduced() {
    // colour's ASTM E308 for the 5 nm N. Ohta set: the 5 nm sum over 360–780 nm (D65's range
    // within the CMFs'), reflectance held at its 380 nm value below 380 nm. Same samples through
    // `reflectance_to_xyz`, then CIELAB against D65 xy (0.3127, 0.3290) with Y = 1 and linear
    // sRGB: XYZ within 1e-9 relative, Lab within 1e-6, sRGB within 3e-4 (matrix rounding, see below).
    let r = reference();
    let obs = Observer::cie1931_2();
    let d65 = read_csv("illuminants/cie_d65.csv");
    let refl = read_csv("reflectances/colorchecker_n_ohta.csv");
    let white = xy_to_xyz(DVec2::new(0.3127, 0.3290), 1.0);
    let set = "ColorChecker N Ohta";
    let (mut worst_xyz, mut worst_lab) = (0.0f64, 0.0f64);
    for key in patch_names(&r, set) {
        let e = &r["colorchecker_lab_d65_2deg"][set][&key];
        let col = patch_column(&key);
        let on_grid = |l: f64| l.rem_euclid(5.0) == 0.0;
        let xyz = obs.reflectance_to_xyz(
            |l| refl.linear_held(col, l),
            |l| {
                if on_grid(l) {
                    d65.linear_zero_outside("D65", l)
                } else {
                    0.0
                }
            },
        ) / 100.0;
        let lab = xyz_to_lab(xyz, white);
        worst_xyz = worst_xyz.max(rel_err(xyz, v3(&e["XYZ_Y1"])));
        worst_lab = worst_lab.max((lab - v3(&e["Lab_D65"])).abs().max_element());
        assert!(
            rel_err(xyz, v3(&e["XYZ_Y1"])) < 1e-9,
            "{key}: XYZ {xyz} vs {}",
            e["XYZ_Y1"]
        );
        assert!(
            (lab - v3(&e["Lab_D65"])).abs().max_element() < 1e-6,
            "{key}: Lab {lab}"
        );
        // colour's sRGB uses the rounded IEC 61966-2-1 matrix; ours is derived, so they agree
        // to that rounding (≤ 5e-5 per coefficient → ≤ 3e-4 on these values).
        let rgb = RgbSpace::srgb().xyz_to_rgb * xyz;
        assert!(
            (rgb - v3(&e["sRGB_linear"])).abs().max_element() < 3e-4,
            "{key}: sRGB {rgb}"
        );
    }
    println!("Ohta ASTM E308: worst XYZ rel {worst_xyz:.2e}, worst Lab {worst_lab:.2e}");
}

#[test]
fn colorchecker_product_path_close_to_reference() {
    // The product path (built-in spectra, 1 nm linear interpolation) is a different spectral
    // interpolation from both of colour's methods, so it is compared with a measured bound:
    // ΔE*ab ≤ 0.15 (measured 0.14) for the 5 nm Ohta set (built-in `colorchecker:*`) and ≤ 0.6 (measured 0.50) for the 10 nm
    // BabelColor set (test data only; 10 nm linear interpolation vs ASTM E2022 weights).
    let r = reference();
    let obs = Observer::cie1931_2();
    let d65 = unweave::spectrum::builtin::lookup("D65").unwrap().unwrap();
    let babel = read_csv("reflectances/colorchecker_babelcolor_average.csv");
    let white = xy_to_xyz(DVec2::new(0.3127, 0.3290), 1.0);
    for (set, bound) in [("ColorChecker N Ohta", 0.15), ("BabelColor Average", 0.6)] {
        let mut worst = 0.0f64;
        for key in patch_names(&r, set) {
            let col = patch_column(&key);
            let xyz = if set == "BabelColor Average" {
                obs.reflectance_to_xyz(
                    |l| babel.linear_held(col, l),
                    |l| f64::from(d65.eval(l as f32)),
                )
            } else {
                // "white 9.5 (.05 D)" → "colorchecker:white_9_5" (the built-in naming).
                let base = col.split('(').next().unwrap().trim();
                let snake: String = base
                    .chars()
                    .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                    .collect();
                let name = format!("colorchecker:{snake}");
                let s = unweave::spectrum::builtin::lookup(&name)
                    .unwrap()
                    .unwrap_or_else(|| panic!("{name}"));
                obs.reflectance_to_xyz(
                    |l| f64::from(s.eval(l as f32)),
                    |l| f64::from(d65.eval(l as f32)),
                )
            } / 100.0;
            let lab = xyz_to_lab(xyz, white);
            for field in ["Lab_D65", "Lab_D65_integration_method"] {
                let want = v3(&r["colorchecker_lab_d65_2deg"][set][&key][field]);
                let d = lab.distance(want);
                worst = worst.max(d);
                assert!(
                    d < bound,
                    "{set} {key} {field}: Lab {lab} vs {want} (ΔE {d:.3})"
                );
            }
        }
        println!("{set} via 1 nm linear: worst ΔE*ab {worst:.3} vs colour");
    }
}

#[test]
fn ictcp_and_jzazbz_samples() {
    let r = reference();
    let (mut worst_i, mut worst_j) = (0.0f64, 0.0f64);
    for (name, e) in r["ictcp_jzazbz"]["samples"].as_object().unwrap() {
        let xyz = v3(&e["XYZ_cd_m2"]);
        let ictcp = xyz_to_ictcp(xyz);
        let jab = xyz_to_jzazbz(xyz);
        let di = (ictcp - v3(&e["ICtCp"])).abs().max_element();
        let dj = (jab - v3(&e["Jzazbz"])).abs().max_element();
        worst_i = worst_i.max(di);
        worst_j = worst_j.max(dj);
        assert!(di < 1e-9, "{name}: ICtCp {ictcp} vs {}", e["ICtCp"]);
        assert!(dj < 1e-9, "{name}: Jzazbz {jab} vs {}", e["Jzazbz"]);
        let bt2020 = RgbSpace::rec2020().xyz_to_rgb * xyz;
        assert!(
            (bt2020 - v3(&e["BT2020_linear_RGB_cd_m2"]))
                .abs()
                .max_element()
                < 1e-9,
            "{name}"
        );
        if xyz.y > 0.0 {
            assert!(
                rel_err(ictcp_to_xyz(ictcp), xyz) < 1e-8,
                "{name}: ICtCp inverse"
            );
            assert!(
                rel_err(jzazbz_to_xyz(jab), xyz) < 1e-8,
                "{name}: Jzazbz inverse"
            );
        }
    }
    println!("ICtCp worst {worst_i:.2e}, Jzazbz worst {worst_j:.2e}");
}

#[test]
fn dominant_wavelength_and_purity_against_d65() {
    let r = reference();
    let obs = Observer::cie1931_2();
    let white = DVec2::new(0.3127, 0.3290);
    let mut worst_pe = 0.0f64;
    for (name, e) in r["dominant_wavelength_d65"]["points"].as_object().unwrap() {
        let d = dominant_wavelength(obs, v2(&e["xy"]), white).unwrap();
        let want = e["dominant_wavelength_nm"].as_f64().unwrap();
        let want_c = e["complementary_wavelength_nm"].as_f64().unwrap();
        // colour snaps to 1 nm samples; ours is interpolated along the locus segment.
        assert!(
            (d.wavelength_nm - want).abs() <= 0.5,
            "{name}: λd {} vs {want}",
            d.wavelength_nm
        );
        assert!(
            (d.complementary_wavelength_nm - want_c).abs() <= 0.5,
            "{name}: λc {} vs {want_c}",
            d.complementary_wavelength_nm
        );
        assert_eq!(d.is_purple, want < 0.0, "{name}");
        let pe = e["excitation_purity"].as_f64().unwrap();
        let pc = e["colorimetric_purity"].as_f64().unwrap();
        worst_pe = worst_pe.max((d.excitation_purity - pe).abs());
        assert!(
            (d.excitation_purity - pe).abs() < 1e-6,
            "{name}: pe {} vs {pe}",
            d.excitation_purity
        );
        assert!(
            (d.colorimetric_purity - pc).abs() < 1e-6,
            "{name}: pc {} vs {pc}",
            d.colorimetric_purity
        );
        assert!(
            (d.boundary_xy - v2(&e["xy_on_locus_dominant"]))
                .abs()
                .max_element()
                < 1e-6,
            "{name}"
        );
    }
    println!("dominant wavelength: worst excitation purity {worst_pe:.2e}");
}

#[test]
fn ciede2000_sharma_pairs() {
    let r = reference();
    let pairs = r["ciede2000_sharma2005"]["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 34);
    let mut worst = 0.0f64;
    for p in pairs {
        let d = delta_e_2000(v3(&p["Lab1"]), v3(&p["Lab2"]));
        let published = p["dE00_published"].as_f64().unwrap();
        let colour = p["dE00_colour"].as_f64().unwrap();
        worst = worst.max((d - published).abs());
        assert!(
            (d - published).abs() <= 5e-5 + 1e-12,
            "pair {}: {d} vs {published}",
            p["pair"]
        );
        assert!(
            (d - colour).abs() < 1e-4,
            "pair {}: {d} vs colour {colour}",
            p["pair"]
        );
    }
    println!("CIEDE2000: worst deviation from Sharma's 4-decimal values {worst:.2e}");
}

#[test]
fn photopic_v_is_the_cie_1924_table() {
    // V(λ) is tabulated separately in data/lef (CIE 1924); the 1931 ȳ must equal it.
    let v = read_csv("lef/cie1924_photopic_v.csv");
    for (l, want) in v.wavelengths_nm.iter().zip(v.column("V")) {
        let got = unweave::color::photometry::photopic_v(*l);
        assert!(
            (got - want).abs() <= 1e-9 * want.max(1e-3),
            "{l} nm: {got} vs {want}"
        );
    }
}
