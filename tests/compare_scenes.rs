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

/// `scenes/cornell-box-measured.gltf` (tools/make_measured_cornell_box.py) holds the Cornell
/// data of ../shared/data/cornell_box: every quad's vertices in metres, the measured reflectances,
/// and a light whose luminance is 683 lm/W × ∫ ȳ L dλ of the page's emission spectrum, integrated
/// here from the CIE table; rendered with emission only, the light's pixels read that luminance.
#[test]
fn measured_cornell_box_holds_the_shared_data_and_its_light_reads_its_luminance() {
    let dir = repo("../shared/data/cornell_box");
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cornell_box_data.json")).unwrap())
            .unwrap();
    let scene = Scene::load(&repo("scenes/cornell-box-measured.gltf")).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);

    // Geometry: each quad of the page (mm) among the scene's vertices (m); the light 0.1 mm lower.
    let mut quads = 0;
    for (name, q) in data["quads"].as_object().unwrap() {
        let faces: Vec<&serde_json::Value> = if q[0][0].is_array() {
            q.as_array().unwrap().iter().collect()
        } else {
            vec![q]
        };
        for face in faces {
            quads += 1;
            for p in face.as_array().unwrap() {
                let mut v = glam::Vec3::new(
                    p[0].as_f64().unwrap() as f32,
                    p[1].as_f64().unwrap() as f32,
                    p[2].as_f64().unwrap() as f32,
                ) * 1e-3;
                if name == "light" {
                    v.y -= 1e-4;
                }
                assert!(
                    scene.positions.iter().any(|s| (*s - v).length() < 1e-6),
                    "{name}: vertex {v} missing"
                );
            }
        }
    }
    assert_eq!(scene.triangles.len(), 2 * quads);

    // Reflectances: the page's values at every tabulated wavelength.
    let reflectance = table(&dir.join("cornell_box_reflectance.csv"));
    for (column, name) in ["white", "green", "red"].iter().enumerate() {
        let m = scene.materials.iter().find(|m| m.name == *name).unwrap();
        let s = m.base_color.spectrum.as_ref().expect("measured");
        for row in &reflectance {
            let got = f64::from(s.eval(row[0] as f32));
            assert!(
                (got - row[1 + column]).abs() < 1e-6,
                "{name} at {} nm",
                row[0]
            );
        }
    }

    // The light's luminance: 683 ∫ ȳ L over 360–830 nm at 1 nm, L interpolated linearly and held
    // at its end values (the project's convention for tabulated curves).
    let emission = table(&dir.join("cornell_box_light_emission.csv"));
    let l = |nm: f64| {
        let (first, last) = (&emission[0], &emission[emission.len() - 1]);
        if nm <= first[0] {
            return first[1];
        }
        if nm >= last[0] {
            return last[1];
        }
        let i = emission.iter().position(|r| r[0] >= nm).unwrap();
        let (a, b) = (&emission[i - 1], &emission[i]);
        a[1] + (nm - a[0]) / (b[0] - a[0]) * (b[1] - a[1])
    };
    let cmf = table(&repo("../shared/data/cmfs/cie1931_2deg_xyz.csv"));
    let luminance_cd_m2: f64 = 683.0
        * cmf
            .iter()
            .filter(|r| (360.0..=830.0).contains(&r[0]))
            .map(|r| r[2] * l(r[0]))
            .sum::<f64>();
    let light = scene.materials.iter().find(|m| m.name == "light").unwrap();
    let scene_luminance = f64::from(unweave::spectrum::carrier::ColorContext::rec709_luminance(
        light.emission.rgb,
    ));
    assert!(
        (scene_luminance / luminance_cd_m2 - 1.0).abs() < 1e-5,
        "{scene_luminance} vs {luminance_cd_m2} cd/m²"
    );

    // Emission only (max depth 1): the pixels wholly on the light read its luminance.
    let out = std::env::temp_dir().join(format!(
        "unweave-measured-cornell-{}.exr",
        std::process::id()
    ));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_unweave"))
        .args([
            "render",
            "-q",
            "--max-depth",
            "1",
            "--spp",
            "64",
            "--res",
            "128x128",
            "-o",
        ])
        .arg(&out)
        .arg(repo("scenes/cornell-box-measured.gltf"))
        .status()
        .unwrap();
    assert!(status.success());
    let image = unweave::io::read_exr(&out).unwrap();
    let _ = std::fs::remove_file(&out);
    let layer = image.layer("").unwrap();
    let ch = |c: &str| layer.channel(c).unwrap();
    let white = f64::from(image.white_luminance.unwrap_or(1.0));
    let y: Vec<f64> = (0..image.width * image.height)
        .map(|i| {
            white
                * (0.2126 * f64::from(ch("R")[i])
                    + 0.7152 * f64::from(ch("G")[i])
                    + 0.0722 * f64::from(ch("B")[i]))
        })
        .collect();
    // Pixels whose 4-neighbours are lit too lie inside the light.
    let w = image.width;
    let inside: Vec<f64> = (w + 1..y.len() - w - 1)
        .filter(|&i| {
            [i, i - 1, i + 1, i - w, i + w]
                .iter()
                .all(|&j| y[j] > 0.5 * luminance_cd_m2)
        })
        .map(|i| y[i])
        .collect();
    assert!(
        inside.len() > 20,
        "{} pixels inside the light",
        inside.len()
    );
    let mean = inside.iter().sum::<f64>() / inside.len() as f64;
    assert!(
        (mean / luminance_cd_m2 - 1.0).abs() < 0.01,
        "light pixels {mean} cd/m² vs {luminance_cd_m2}"
    );
}
