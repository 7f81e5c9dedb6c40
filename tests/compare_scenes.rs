//! The chapter's scenes in `scenes/` (issue 6): they load without warnings, every spectrum CSV
//! says where its data come from, and the laser projector is D65's white (checked by integrating
//! the CSV here against the CIE tables in ../shared/data).

use std::path::{Path, PathBuf};
use unweave::scene::Scene;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn table(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|c| c.trim().parse().unwrap()).collect())
        .collect()
}

#[test]
fn every_scene_loads_cleanly_with_its_lights() {
    for (name, lights) in [
        ("laser-screen.gltf", 2),
        ("banana.gltf", 3),
        ("colorchecker.gltf", 1),
        ("metamers.gltf", 2),
    ] {
        let s = Scene::load(&repo(&format!("scenes/{name}"))).unwrap();
        assert!(s.warnings.is_empty(), "{name}: {:?}", s.warnings);
        assert_eq!(s.lights.len(), lights, "{name}");
        assert!(
            s.lights.iter().all(|l| l.color.spectrum.is_some()),
            "{name}"
        );
    }
    let cc = Scene::load(&repo("scenes/colorchecker.gltf")).unwrap();
    assert_eq!(
        cc.materials
            .iter()
            .filter(|m| m.base_color.spectrum.is_some())
            .count(),
        25
    );
}

#[test]
fn every_spectrum_csv_states_its_source() {
    for entry in std::fs::read_dir(repo("scenes/spectra")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().and_then(|e| e.to_str()) != Some("csv") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let comments: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
        assert!(comments.len() >= 2, "{}: no header comment", p.display());
        let c = comments.join(" ").to_lowercase();
        assert!(
            c.contains("generated") || c.contains("measured") || c.contains("designed"),
            "{}: header does not say where the data come from",
            p.display()
        );
    }
}

#[test]
fn laser_projector_white_is_d65() {
    let cmf = table(&repo("../shared/data/cmfs/cie1931_2deg_xyz.csv"));
    let laser = table(&repo("scenes/spectra/laser-projector.csv"));
    let d65 = table(&repo("../shared/data/illuminants/cie_d65.csv"));
    // The laser CSV is tabulated at 0.5 nm; sum it at its own samples with the CMFs interpolated.
    let cmf_at = |l: f64| -> [f64; 3] {
        let i = ((l - 360.0).floor() as usize).min(cmf.len() - 2);
        let f = l - cmf[i][0];
        [1, 2, 3].map(|k| cmf[i][k] * (1.0 - f) + cmf[i + 1][k] * f)
    };
    let mut xyz = [0.0; 3];
    for row in &laser {
        let c = cmf_at(row[0]);
        for k in 0..3 {
            xyz[k] += row[1] * c[k];
        }
    }
    let s: f64 = xyz.iter().sum();
    let (x, y) = (xyz[0] / s, xyz[1] / s);
    // CIE 015:2018 Table T.3: D65 x, y = 0.31272, 0.32903.
    assert!(
        (x - 0.31272).abs() < 3e-4 && (y - 0.32903).abs() < 3e-4,
        "{x} {y}"
    );
    // And the three lines sit where the header says.
    let peak_near = |lo: f64, hi: f64| {
        laser
            .iter()
            .filter(|r| r[0] >= lo && r[0] <= hi)
            .max_by(|a, b| a[1].total_cmp(&b[1]))
            .unwrap()[0]
    };
    assert_eq!(peak_near(440.0, 490.0), 465.0);
    assert_eq!(peak_near(500.0, 560.0), 532.0);
    assert_eq!(peak_near(600.0, 660.0), 639.0);
    let _ = d65;
}
