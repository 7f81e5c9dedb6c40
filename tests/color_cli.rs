//! Integration tests of `unweave color`: runs the binary and checks output against
//! independent values (reference_values.json, published constants) and error messages.

use std::process::{Command, Output};

use serde_json::Value;

fn unweave(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_unweave"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = unweave(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

fn reference() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/reference_values.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn arr(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn failure(args: &[&str]) -> String {
    let out = unweave(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    err
}

#[test]
fn spectrum_json_has_exactly_the_issue_keys() {
    let v = json(&["color", "spectrum", "colorchecker:dark_skin", "--json"]);
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "Lab",
            "XYZ",
            "dominant_wavelength_nm",
            "excitation_purity",
            "srgb_encoded",
            "srgb_linear",
            "uv_prime",
            "xyY"
        ]
    );
    // Ohta dark skin under D65: colour's Lab (ASTM E308) is (37.30, 13.69, 15.57); our 1 nm
    // linear path is within 0.15 ΔE*ab of it (see tests/color_reference.rs), 8-bit sRGB 116 79 63.
    let r = reference();
    let want =
        arr(&r["colorchecker_lab_d65_2deg"]["ColorChecker N Ohta"]["01 dark skin"]["Lab_D65"]);
    let lab = arr(&v["Lab"]);
    let d = ((lab[0] - want[0]).powi(2) + (lab[1] - want[1]).powi(2) + (lab[2] - want[2]).powi(2))
        .sqrt();
    assert!(d < 0.15, "Lab {lab:?} vs {want:?}");
    let enc = arr(&v["srgb_encoded"]);
    let bytes: Vec<i64> = enc.iter().map(|c| (c * 255.0).round() as i64).collect();
    assert_eq!(bytes, [116, 79, 63]);
    assert!(
        (arr(&v["XYZ"])[1] - 100.0 * 0.097_027_86).abs() < 0.02,
        "{}",
        v["XYZ"]
    );
}

#[test]
fn perfect_white_under_illuminant_is_y_100_and_neutral() {
    let v = json(&[
        "color",
        "spectrum",
        "constant:1",
        "--illuminant",
        "A",
        "--json",
    ]);
    let xyz = arr(&v["XYZ"]);
    assert!((xyz[1] - 100.0).abs() < 1e-9);
    let lab = arr(&v["Lab"]);
    assert!((lab[0] - 100.0).abs() < 1e-9 && lab[1].abs() < 1e-9 && lab[2].abs() < 1e-9);
    // No dominant wavelength for the white itself.
    assert!(v["dominant_wavelength_nm"].is_null());
    // Without adaptation, a white under A is orange in sRGB; with Bradford it is neutral.
    let rgb = arr(&v["srgb_linear"]);
    assert!(rgb[0] > 1.2 && rgb[2] < 0.5, "{rgb:?}");
    let adapted = json(&[
        "color",
        "spectrum",
        "constant:1",
        "--illuminant",
        "A",
        "--adapt",
        "bradford",
        "--json",
    ]);
    let rgb = arr(&adapted["srgb_linear"]);
    assert!(rgb.iter().all(|c| (c - 1.0).abs() < 2e-3), "{rgb:?}");
}

#[test]
fn black_is_achromatic() {
    // CIE 015:2018 §9.1 defines dominant wavelength and purity only for a stimulus with a
    // chromaticity; black has none, and is given the white's (colour-science's XYZ_to_xyY
    // convention): no dominant wavelength, purity 0 — not a purity above 1 towards (0, 0).
    let white = json(&[
        "color",
        "spectrum",
        "constant:1",
        "--illuminant",
        "A",
        "--json",
    ]);
    for black in ["constant:0", "constant:-1"] {
        let v = json(&["color", "spectrum", black, "--illuminant", "A", "--json"]);
        assert!(v["dominant_wavelength_nm"].is_null(), "{black}: {v}");
        assert_eq!(v["excitation_purity"].as_f64(), Some(0.0), "{black}: {v}");
        let (xyy, w) = (arr(&v["xyY"]), arr(&white["xyY"]));
        assert_eq!(xyy[2], 0.0);
        assert!(
            (xyy[0] - w[0]).abs() < 1e-12 && (xyy[1] - w[1]).abs() < 1e-12,
            "{xyy:?}"
        );
        assert_eq!(arr(&v["uv_prime"]), arr(&white["uv_prime"]));
    }
}

#[test]
fn emissive_blackbody_at_any_temperature_is_finite() {
    // Below ~150 K Planck's radiance underflows f32 across 360–830 nm; the shape, normalised at
    // its maximum in the domain (830 nm), is still defined and tends to the 830 nm end of the
    // locus (CIE 1931 2°: x = 0.734690, y = 0.265310 in ../shared/data/cmfs).
    for t in ["1", "100", "150"] {
        let v = json(&[
            "color",
            "spectrum",
            &format!("blackbody:{t}"),
            "--emissive",
            "--json",
        ]);
        let xyy = arr(&v["xyY"]);
        assert!(
            xyy.iter().all(|c| c.is_finite()) && xyy[2] > 0.0,
            "{t} K: {v}"
        );
        assert!(
            (xyy[0] - 0.734_69).abs() < 1e-5 && (xyy[1] - 0.265_31).abs() < 1e-5,
            "{t} K: {xyy:?}"
        );
    }
    // The range's ends are CCTs: 1000 K and 100 000 K blackbodies are their own temperature.
    for t in [1000.0, 100_000.0] {
        let v = json(&[
            "color",
            "spectrum",
            &format!("blackbody:{t}"),
            "--emissive",
            "--json",
        ]);
        let cct = v["cct_k"].as_f64().unwrap_or(f64::NAN);
        assert!((cct / t - 1.0).abs() < 1e-5, "{t} K: {v}");
    }
}

#[test]
fn emissive_blackbody_cct_and_efficacy() {
    let v = json(&[
        "color",
        "spectrum",
        "blackbody:2856",
        "--emissive",
        "--json",
    ]);
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "XYZ",
            "cct_k",
            "luminance_cd_m2",
            "luminous_efficacy_lm_w",
            "xyY"
        ]
    );
    assert!((v["cct_k"].as_f64().unwrap() - 2856.0).abs() < 1.0);
    // reference_values.json blackbody 2856 K xy.
    let r = reference();
    let want = arr(&r["blackbody"]["chromaticity"]["2856"]["xy"]);
    let xyy = arr(&v["xyY"]);
    assert!((xyy[0] - want[0]).abs() < 1e-5 && (xyy[1] - want[1]).abs() < 1e-5);
    // Luminance = 683 ∫ L V dλ, with L in W·sr⁻¹·m⁻²·nm⁻¹ (Planck per metre / 1e9 — the
    // built-in blackbody's scale is the spectrum module's choice, so only the ratio is checked).
    let y = v["luminance_cd_m2"].as_f64().unwrap();
    assert_eq!(y, arr(&v["XYZ"])[1]);
    // Efficacy of a 2856 K blackbody over 360–830 nm: ≈ 122–123 lm/W (not over all wavelengths,
    // where it is ≈ 15 lm/W).
    let k = v["luminous_efficacy_lm_w"].as_f64().unwrap();
    assert!((120.0..125.0).contains(&k), "{k}");
}

#[test]
fn emissive_luminance_uses_v_lambda_whatever_the_observer() {
    // Luminance is K_m ∫ L V(λ) dλ (CIE 015:2018 §7.2): for L = 1 W·sr⁻¹·m⁻²·nm⁻¹ at every
    // wavelength, 683 × Σ V over 360–830 nm at 1 nm, with V the CIE 1924 table in
    // ../shared/data/lef. It must not depend on --observer (the 10° observer's Y is ~10 % higher).
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/lef/cie1924_photopic_v.csv"
    );
    let sum_v: f64 = std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("wavelength"))
        .map(|l| l.split(',').nth(1).unwrap().trim().parse::<f64>().unwrap())
        .sum();
    let want = 683.0 * sum_v;
    for observer in ["cie1931-2", "cie1964-10", "cie2015-2"] {
        let v = json(&[
            "color",
            "spectrum",
            "constant:1",
            "--emissive",
            "--observer",
            observer,
            "--json",
        ]);
        let y = v["luminance_cd_m2"].as_f64().unwrap();
        assert!((y / want - 1.0).abs() < 1e-9, "{observer}: {y} vs {want}");
    }
    let ten = json(&[
        "color",
        "spectrum",
        "constant:1",
        "--emissive",
        "--observer",
        "cie1964-10",
        "--json",
    ]);
    assert!(
        arr(&ten["XYZ"])[1] > 1.05 * want,
        "Y10 is the 10° tristimulus value"
    );
}

#[test]
fn convert_matches_reference_matrices_and_ictcp() {
    let r = reference();
    // sRGB red → XYZ is the first column of the derived sRGB matrix.
    let v = json(&[
        "color", "convert", "--from", "srgb", "--to", "xyz", "1", "0", "0", "--json",
    ]);
    let m = &r["rgb_colourspaces"]["sRGB"]["matrix_RGB_to_XYZ_derived_npm"];
    let col: Vec<f64> = (0..3).map(|i| m[i][0].as_f64().unwrap()).collect();
    for (a, b) in arr(&v["value"]).iter().zip(&col) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    // XYZ of the sample "sRGB red at 100 cd/m²" → ICtCp with Y = 1 ↔ 100 cd/m² (the default).
    let e = &r["ictcp_jzazbz"]["samples"]["sRGB red at 100 cd/m2 (XYZ=100*M_sRGB[:,0])"];
    let xyz: Vec<String> = arr(&e["XYZ_cd_m2"])
        .iter()
        .map(|x| (x / 100.0).to_string())
        .collect();
    let mut args = vec!["color", "convert", "--from", "xyz", "--to", "ictcp"];
    args.extend(xyz.iter().map(String::as_str));
    args.push("--json");
    let got = arr(&json(&args)["value"]);
    for (a, b) in got.iter().zip(arr(&e["ICtCp"])) {
        assert!((a - b).abs() < 1e-9, "{got:?} vs {}", e["ICtCp"]);
    }
    // Round trip lab → srgb → lab with negative components.
    let v = json(&[
        "color", "convert", "--from", "lab", "--to", "acescg", "50", "-20", "-30", "--json",
    ]);
    let rgb: Vec<String> = arr(&v["value"]).iter().map(f64::to_string).collect();
    let mut args = vec!["color", "convert", "--from", "acescg", "--to", "lab"];
    args.extend(rgb.iter().map(String::as_str));
    args.push("--json");
    let back = arr(&json(&args)["value"]);
    for (a, b) in back.iter().zip([50.0, -20.0, -30.0]) {
        assert!((a - b).abs() < 1e-9, "{back:?}");
    }
}

#[test]
fn convert_with_adaptation_keeps_white() {
    let v = json(&[
        "color", "convert", "--from", "srgb", "--to", "acescg", "1", "1", "1", "--adapt", "cat02",
        "--json",
    ]);
    assert!(
        arr(&v["value"]).iter().all(|c| (c - 1.0).abs() < 1e-12),
        "{}",
        v["value"]
    );
    let v = json(&[
        "color", "convert", "--from", "srgb", "--to", "acescg", "1", "1", "1", "--json",
    ]);
    assert!(
        arr(&v["value"]).iter().any(|c| (c - 1.0).abs() > 1e-3),
        "{}",
        v["value"]
    );
}

#[test]
fn delta_e_formulas() {
    // Sharma et al. 2005 pair 1: ΔE00 = 2.0425. ΔE76 is the Euclidean distance.
    let args = [
        "color", "delta-e", "50", "2.6772", "-79.7751", "50", "0", "-82.7485", "--json",
    ];
    let d = json(&args)["delta_e"].as_f64().unwrap();
    assert!((d - 2.0425).abs() < 5e-5);
    let mut a76 = args.to_vec();
    a76.extend(["--formula", "76"]);
    let d76 = json(&a76)["delta_e"].as_f64().unwrap();
    assert!((d76 - (2.6772f64.powi(2) + (82.7485f64 - 79.7751).powi(2)).sqrt()).abs() < 1e-12);
    let mut a94 = args.to_vec();
    a94.extend(["--formula", "94"]);
    assert!(json(&a94)["delta_e"].as_f64().unwrap() < d76);
}

#[test]
fn list_names_everything() {
    let out = unweave(&["color", "list"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for name in [
        "D65",
        "F11",
        "colorchecker:dark_skin",
        "cie1931-2",
        "judd-vos-1978",
        "acescg",
        "adobe-rgb",
        "jzazbz",
        "bradford",
    ] {
        assert!(text.contains(name), "list lacks {name}");
    }
    let v = json(&["color", "list", "--json"]);
    assert!(v["illuminants"]
        .as_array()
        .unwrap()
        .iter()
        .any(|n| n == "D65"));
}

#[test]
fn help_teaches_units_and_defaults() {
    let out = unweave(&["color", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("D65")
            && text.contains("CIE 1931 2°")
            && text.contains("cd/m²")
            && text.contains("Y = 100"),
        "{text}"
    );
    let out = unweave(&["color", "convert", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("--white-cd-m2") && text.contains("D65"),
        "{text}"
    );
}

#[test]
fn bad_arguments_give_clear_errors() {
    let e = failure(&["color", "spectrum", "colorchecker:dark_skn"]);
    assert!(e.contains("colorchecker:dark_skin"), "{e}");
    let e = failure(&["color", "spectrum", "D65", "--observer", "cie1930"]);
    assert!(e.contains("--observer") && e.contains("cie1931-2"), "{e}");
    let e = failure(&["color", "spectrum", "D65", "--illuminant", "D66"]);
    assert!(e.contains("--illuminant") && e.contains("D65"), "{e}");
    let e = failure(&[
        "color", "convert", "--from", "srbg", "--to", "lab", "1", "0", "0",
    ]);
    assert!(e.contains("--from") && e.contains("srgb"), "{e}");
    let e = failure(&[
        "color", "convert", "--from", "srgb", "--to", "lab", "1", "0",
    ]);
    assert!(e.contains("3 values required"), "{e}");
    let e = failure(&[
        "color",
        "convert",
        "--from",
        "srgb",
        "--to",
        "ictcp",
        "1",
        "0",
        "0",
        "--white-cd-m2",
        "-5",
    ]);
    assert!(e.contains("--white-cd-m2"), "{e}");
    let e = failure(&["color", "delta-e", "1", "2", "3", "4", "5", "x"]);
    assert!(e.contains("'x'"), "{e}");
    let e = failure(&[
        "color",
        "delta-e",
        "1",
        "2",
        "3",
        "4",
        "5",
        "6",
        "--formula",
        "95",
    ]);
    assert!(e.contains("2000"), "{e}");
    let e = failure(&["color", "spectrum", "does/not/exist.csv"]);
    assert!(e.contains("does/not/exist.csv"), "{e}");
}

#[test]
fn csv_spectrum_with_bad_line_names_the_line() {
    let dir = std::env::temp_dir().join(format!("unweave-color-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "wavelength_nm,value\n400,0.5\n500,abc\n").unwrap();
    let e = failure(&["color", "spectrum", bad.to_str().unwrap()]);
    assert!(e.contains("bad.csv") && e.contains(":3"), "{e}");
    let over = dir.join("over.csv");
    std::fs::write(&over, "wavelength_nm,value\n400,0.5\n700,1.5\n").unwrap();
    let out = unweave(&["color", "spectrum", over.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("warning"),
        "reflectance > 1 should warn"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// An emission has no illuminant and nothing to adapt from: `--emissive` with `--illuminant` or
/// `--adapt` is refused, where both were silently ignored.
#[test]
fn emission_refuses_reflectance_options() {
    for extra in [["--illuminant", "A"], ["--adapt", "bradford"]] {
        let mut args = vec!["color", "spectrum", "blackbody:3000", "--emissive"];
        args.extend(extra);
        let e = failure(&args);
        assert!(
            e.contains("cannot be used with") && e.contains(extra[0]),
            "{e}"
        );
    }
    // Their defaults are no conflict.
    assert!(
        unweave(&["color", "spectrum", "blackbody:3000", "--emissive"])
            .status
            .success()
    );
}
