//! `unweave metamer` checked independently (issue 6, done-when 2): the test reads the written
//! CSVs and integrates them itself against the CIE tables in ../shared/data (1 nm sums, its own
//! CSV reader, interpolation and CIELAB), not through the library's colorimetry.

use glam::DVec3;
use std::path::{Path, PathBuf};
use std::process::Command;
use unweave::color::delta_e::delta_e_2000;

fn unweave() -> Command {
    Command::new(env!("CARGO_BIN_EXE_unweave"))
}

fn shared(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(p)
}

/// (wavelength, columns) from a CSV with `#` comments and a header row.
fn read_table(path: &Path) -> (Vec<String>, Vec<(f64, Vec<f64>)>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.trim().parse().unwrap()).collect();
            (v[0], v[1..].to_vec())
        })
        .collect();
    (header, rows)
}

fn column(path: &Path, name: &str) -> Vec<(f64, f64)> {
    let (h, rows) = read_table(path);
    let k = h.iter().position(|c| c == name).unwrap() - 1;
    rows.into_iter().map(|(l, v)| (l, v[k])).collect()
}

/// Linear interpolation, zero outside the table (a different convention from the renderer's
/// hold, on purpose: the check must not depend on it more than the CMF tails do).
fn at(t: &[(f64, f64)], l: f64) -> f64 {
    if l < t[0].0 || l > t[t.len() - 1].0 {
        return 0.0;
    }
    let i = t.partition_point(|p| p.0 <= l).clamp(1, t.len() - 1);
    let ((l0, v0), (l1, v1)) = (t[i - 1], t[i]);
    if l1 == l0 {
        v0
    } else {
        v0 + (v1 - v0) * (l - l0) / (l1 - l0)
    }
}

struct Cie {
    cmf: Vec<(f64, [f64; 3])>,
}

impl Cie {
    fn load() -> Self {
        let (_, rows) = read_table(&shared("cmfs/cie1931_2deg_xyz.csv"));
        Cie {
            cmf: rows
                .into_iter()
                .map(|(l, v)| (l, [v[0], v[1], v[2]]))
                .collect(),
        }
    }
    /// XYZ (perfect white Y = 100) of reflectance r under s, 1 nm over 380–780 nm.
    fn xyz(&self, r: &[(f64, f64)], s: &[(f64, f64)]) -> (DVec3, DVec3) {
        let (mut xyz, mut white) = (DVec3::ZERO, DVec3::ZERO);
        for (l, c) in &self.cmf {
            if *l < 380.0 || *l > 780.0 {
                continue;
            }
            let bar = DVec3::from_array(*c) * at(s, *l);
            xyz += bar * at(r, *l);
            white += bar;
        }
        (xyz * (100.0 / white.y), white * (100.0 / white.y))
    }
}

/// CIELAB (CIE 015:2018 eq. 8.1–8.3), written out here.
fn lab(xyz: DVec3, white: DVec3) -> DVec3 {
    let f = |t: f64| {
        if t > 216.0 / 24389.0 {
            t.cbrt()
        } else {
            (24389.0 / 27.0 * t + 16.0) / 116.0
        }
    };
    let (fx, fy, fz) = (f(xyz.x / white.x), f(xyz.y / white.y), f(xyz.z / white.z));
    DVec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
}

#[test]
fn metamers_match_under_d65_and_fail_under_a_or_f11() {
    let out = std::env::temp_dir().join(format!("unweave-test-metamer-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = unweave()
        .args(["metamer", "--under", "D65", "--against", "A,F11", "-o"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let r1 = column(&out.join("spectra/metamer-1.csv"), "metamer_1");
    let r2 = column(&out.join("spectra/metamer-2.csv"), "metamer_2");
    assert!(r1.len() >= 41 && r2.len() == r1.len());
    for (l, v) in r1.iter().chain(&r2) {
        assert!((0.0..=1.0).contains(v), "{v} at {l} nm");
    }
    let cie = Cie::load();
    let d65 = column(&shared("illuminants/cie_d65.csv"), "D65");
    let a = column(&shared("illuminants/cie_a.csv"), "A");
    let f11 = column(&shared("illuminants/cie_fl1-fl12.csv"), "F11");
    let de = |s: &[(f64, f64)]| {
        let (x1, w) = cie.xyz(&r1, s);
        let (x2, _) = cie.xyz(&r2, s);
        delta_e_2000(lab(x1, w), lab(x2, w))
    };
    let (de_d65, de_a, de_f11) = (de(&d65), de(&a), de(&f11));
    eprintln!("ΔE00: D65 {de_d65:.4}, A {de_a:.3}, F11 {de_f11:.3}");
    assert!(de_d65 < 0.1, "{de_d65}");
    assert!(de_a > 2.0 || de_f11 > 2.0, "A {de_a}, F11 {de_f11}");
    // The scene and the plot are written too, and the scene loads.
    assert!(out.join("curves.svg").is_file());
    let scene = unweave::scene::Scene::load(&out.join("metamers.gltf")).unwrap();
    assert_eq!(scene.lights.len(), 2);
    assert_eq!(
        scene
            .materials
            .iter()
            .filter(|m| m.name.starts_with("metamer"))
            .count(),
        4
    );
    let _ = std::fs::remove_dir_all(&out);
}

fn run_err(args: &[&str]) -> String {
    let out = unweave()
        .args(["metamer", "-o", "/tmp/unweave-never-written"])
        .args(args)
        .output()
        .unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    err
}

#[test]
fn bad_inputs_say_why() {
    let e = run_err(&["--under", "D56"]);
    assert!(
        e.contains("--under D56") && e.contains("not a spectrum"),
        "{e}"
    );
    let e = run_err(&["--under", "colorchecker:dark_skin"]);
    assert!(e.contains("reflectance, not an illuminant"), "{e}");
    let e = run_err(&["--under", "D65", "--target-xyz", "95", "120", "108"]);
    assert!(e.contains("outside the object-colour solid"), "{e}");
    // A saturated green at high lightness: inside the spectrum locus, outside the solid.
    let e = run_err(&["--under", "D65", "--target-xyz", "20", "80", "5"]);
    assert!(e.contains("outside the object-colour solid"), "{e}");
    assert!(!Path::new("/tmp/unweave-never-written").exists());
}

#[test]
fn a_target_inside_the_solid_gets_a_matching_first_curve() {
    let out = std::env::temp_dir().join(format!("unweave-test-target-{}", std::process::id()));
    let status = unweave()
        .args([
            "metamer",
            "--under",
            "D65",
            "--target-xyz",
            "30",
            "25",
            "10",
            "-o",
        ])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let r1 = column(&out.join("spectra/metamer-1.csv"), "metamer_1");
    let cie = Cie::load();
    let d65 = column(&shared("illuminants/cie_d65.csv"), "D65");
    let (x, w) = cie.xyz(&r1, &d65);
    let de = delta_e_2000(lab(x, w), lab(DVec3::new(30.0, 25.0, 10.0), w));
    assert!(de < 0.1, "{x} ΔE {de}");
    let _ = std::fs::remove_dir_all(&out);
}
