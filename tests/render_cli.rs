//! `unweave render` end to end: stats, checkpoint/resume bitwise equality, interruption by
//! SIGINT leaving a valid image whose spp matches its content, refused foreign checkpoints.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use unweave::io::exr::{read_exr, AttributeValue, ExrImage};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_unweave"))
}

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unweave-cli-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_ok(args: &[&str]) {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{:?} failed: {}",
        args,
        String::from_utf8_lossy(&out.stderr)
    );
}

fn pixels(image: &ExrImage) -> Vec<u32> {
    let l = image.layer("").expect("main layer");
    ["R", "G", "B"]
        .iter()
        .flat_map(|c| l.channel(c).unwrap().iter().map(|v| v.to_bits()))
        .collect()
}

fn spp(image: &ExrImage) -> i32 {
    match image.attribute("unweave:spp") {
        Some(AttributeValue::I32(n)) => *n,
        other => panic!("no spp attribute: {other:?}"),
    }
}

fn p(d: &Path, f: &str) -> String {
    d.join(f).to_str().unwrap().to_owned()
}

#[test]
fn stats_json_has_the_documented_keys() {
    let d = dir("stats");
    run_ok(&[
        "render",
        "-o",
        &p(&d, "a.exr"),
        "--res",
        "16x16",
        "--spp",
        "16",
        "--stats",
        &p(&d, "s.json"),
        "-q",
    ]);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s.json")).unwrap()).unwrap();
    for k in [
        "render_seconds",
        "load_seconds",
        "build_seconds",
        "lights_seconds",
        "paths_per_second",
        "triangles",
        "invalid_samples",
    ] {
        assert!(s.get(k).is_some(), "missing {k}");
    }
    assert_eq!(s["triangles"], 36);
    // The sampling settings, as the command line spells them (the defaults here).
    assert_eq!(s["rr_depth"], 5);
    assert_eq!(s["sampler"], "sobol");
    assert_eq!(s["light_sampling"], "area");
    assert_eq!(s["light_selection"], "bvh");
    let img = read_exr(&d.join("a.exr")).unwrap();
    assert_eq!(spp(&img), 16);
    assert!(img.chromaticities.is_some() && img.white_luminance == Some(1.0));
    // Every pixel of the closed Cornell box sees a lit surface (catches skipped rows); the
    // ceiling, lit only indirectly, may still have a few black pixels at 16 spp.
    let g = img.layer("").unwrap().channel("G").unwrap();
    for (y, row) in g.chunks(16).enumerate() {
        let lit = row.iter().filter(|v| **v > 0.0).count();
        assert!(lit >= 12, "row {y}: only {lit} of 16 pixels lit");
    }
}

#[test]
fn resumed_render_equals_uninterrupted_bitwise() {
    let d = dir("resume");
    let common = ["--res", "24x24", "--seed", "7", "-q"];
    let full_out = p(&d, "full.exr");
    let mut a = vec!["render", "-o", &full_out as &str, "--spp", "6"];
    a.extend(common);
    run_ok(&a);
    let part = p(&d, "part.exr");
    let mut b = vec![
        "render",
        "-o",
        &part as &str,
        "--spp",
        "3",
        "--checkpoint",
        "1000",
    ];
    b.extend(common);
    run_ok(&b);
    let ckpt = p(&d, "part.ckpt");
    assert!(Path::new(&ckpt).exists());
    let resumed = p(&d, "resumed.exr");
    let mut c = vec![
        "render",
        "-o",
        &resumed as &str,
        "--spp",
        "6",
        "--resume",
        &ckpt,
    ];
    c.extend(common);
    run_ok(&c);
    let full = read_exr(&d.join("full.exr")).unwrap();
    let res = read_exr(Path::new(&resumed)).unwrap();
    assert_eq!(spp(&res), 6);
    assert_eq!(
        pixels(&full),
        pixels(&res),
        "resumed image differs from the uninterrupted one"
    );

    // A checkpoint from other settings is refused, naming the problem.
    let out = bin()
        .args([
            "render",
            "-o",
            &p(&d, "x.exr"),
            "--spp",
            "6",
            "--resume",
            &ckpt,
            "--res",
            "24x24",
            "--seed",
            "8",
            "-q",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("another scene, version or settings"),
        "{err}"
    );
    assert!(!d.join("x.exr").exists());

    // A checkpoint damaged anywhere (one bit of the film, or of the header's sample count) is
    // refused by its checksum, not resumed into a wrong image.
    let good = std::fs::read(&ckpt).unwrap();
    let nl = good.iter().position(|&b| b == b'\n').unwrap();
    let header = std::str::from_utf8(&good[..nl]).unwrap();
    let spp_at = header.find("\"spp\":3").expect("the header records spp 3") + 6;
    for (what, at, bit) in [("film", nl + 1 + 100, 0x10), ("header", spp_at, 0x01)] {
        let mut bad = good.clone();
        bad[at] ^= bit;
        let damaged = p(&d, "damaged.ckpt");
        std::fs::write(&damaged, &bad).unwrap();
        let out = bin()
            .args([
                "render",
                "-o",
                &p(&d, "y.exr"),
                "--spp",
                "6",
                "--resume",
                &damaged,
            ])
            .args(common)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("damaged checkpoint"),
            "{what}: {err}"
        );
        assert!(!d.join("y.exr").exists(), "{what}");
    }
}

#[cfg(unix)]
#[test]
fn sigint_leaves_a_valid_image_whose_spp_matches_its_content() {
    let d = dir("sigint");
    let out = p(&d, "int.exr");
    let mut child = bin()
        .args([
            "render", "-o", &out, "--res", "64x64", "--spp", "100000", "--seed", "3", "-q",
        ])
        .spawn()
        .unwrap();
    // Wait until the render is under way (the film is written only at the end).
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let code = child.wait().unwrap();
    assert!(!code.success(), "an interrupted render exits non-zero");
    let img = read_exr(Path::new(&out)).expect("a valid EXR after SIGINT");
    let n = spp(&img);
    assert!((1..100_000).contains(&n), "spp {n}");
    // The header's spp is what the image holds: a fresh render with that spp is identical.
    let again = p(&d, "again.exr");
    run_ok(&[
        "render",
        "-o",
        &again,
        "--res",
        "64x64",
        "--spp",
        &n.to_string(),
        "--seed",
        "3",
        "-q",
    ]);
    assert_eq!(pixels(&img), pixels(&read_exr(Path::new(&again)).unwrap()));
}

#[test]
fn spectral_bands_follow_the_spectral_exr_layout() {
    let d = dir("bands");
    run_ok(&[
        "render",
        "-o",
        &p(&d, "s.exr"),
        "--res",
        "8x8",
        "--spp",
        "4",
        "--spectral-bands",
        "47",
        "-q",
    ]);
    let img = read_exr(&d.join("s.exr")).unwrap();
    let s0 = img.layer("S0").expect("S0 layer");
    assert_eq!(s0.channels.len(), 47);
    assert!(
        s0.channel("555,000000nm").is_some(),
        "{:?}",
        s0.channels.iter().map(|c| &c.0).collect::<Vec<_>>()
    );
    assert!(img.attribute("spectralLayoutVersion").is_some());
    // Luminance from the bands, 683 Σ ȳ(λ_b) L_b Δλ, agrees with the RGB image's Y.
    let obs = unweave::color::Observer::cie1931_2();
    let main = img.layer("").unwrap();
    let (mut y_bands, mut y_rgb) = (0.0f64, 0.0f64);
    for i in 0..64 {
        for (name, v) in &s0.channels {
            let l: f64 = name
                .trim_end_matches("nm")
                .replace(',', ".")
                .parse()
                .unwrap();
            y_bands += 683.0 * obs.xyz_bar(l).y * v[i] as f64 * 10.0;
        }
        y_rgb += 0.2126 * main.channel("R").unwrap()[i] as f64
            + 0.7152 * main.channel("G").unwrap()[i] as f64
            + 0.0722 * main.channel("B").unwrap()[i] as f64;
    }
    assert!((y_bands / y_rgb - 1.0).abs() < 0.03, "{y_bands} vs {y_rgb}");
}

/// `--camera NAME` selects an orthographic camera (glTF 2.0 §3.10.3), and without `--res` the
/// image is 512 wide at xmag/ymag: a camera with xmag 1, ymag 0.5 at the origin renders
/// 512×256, on which an emissive 0.6 × 0.4 rectangle at (0.2, 0.1) covers
/// (0.6/2)·512 × (0.4/1)·256 = 153.6 × 102.4 pixels centred at ((1 + 0.2/1)·256,
/// (1 − 0.1/0.5)·128), at 2 units
/// or at 20. An unknown name lists the cameras with their projections.
#[test]
fn orthographic_camera_is_selected_by_name_with_its_default_resolution() {
    let d = dir("ortho");
    let le = 50.0f32;
    for dist in [2.0f32, 20.0] {
        let mut g = common::GltfBuilder::default();
        let m = g.lambertian([0.0; 3], Some(([1.0, 1.0, 1.0], le)), None);
        let (cx, cy, hw, hh) = (0.2f32, 0.1f32, 0.3f32, 0.2f32);
        g.mesh(
            &[
                [cx - hw, cy - hh, -dist],
                [cx + hw, cy - hh, -dist],
                [cx + hw, cy + hh, -dist],
                [cx - hw, cy + hh, -dist],
            ],
            &[[0, 1, 2], [0, 2, 3]],
            m,
        );
        g.camera([0.0, 0.0, 5.0], common::IDENTITY, 0.5);
        let mut doc: serde_json::Value = serde_json::from_str(&g.to_json()).unwrap();
        doc["cameras"][0]["name"] = "persp".into();
        doc["cameras"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"name": "plan", "type": "orthographic",
                "orthographic": {"xmag": 1.0, "ymag": 0.5, "znear": 0.0, "zfar": 100.0}}));
        doc["nodes"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"camera": 1}));
        let n = doc["nodes"].as_array().unwrap().len() - 1;
        doc["scenes"][0]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(n.into());
        let scene = d.join(format!("ortho-{dist}.gltf"));
        std::fs::write(&scene, doc.to_string()).unwrap();
        let out = p(&d, &format!("ortho-{dist}.exr"));
        run_ok(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            &out,
            "--camera",
            "plan",
            "--spp",
            "4",
            "--max-depth",
            "1",
            "--mode",
            "rgb",
            "-q",
        ]);
        let img = read_exr(Path::new(&out)).unwrap();
        assert_eq!((img.width, img.height), (512, 256));
        let l = img.layer("").unwrap();
        let (r, gg, b) = (
            l.channel("R").unwrap(),
            l.channel("G").unwrap(),
            l.channel("B").unwrap(),
        );
        let (mut area, mut sx, mut sy) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..img.width * img.height {
            // Rec.709 luminance weights (the default sRGB working space).
            let y = 0.212_639 * r[i] as f64 + 0.715_169 * gg[i] as f64 + 0.072_192 * b[i] as f64;
            let cover = y / le as f64;
            area += cover;
            sx += cover * ((i % img.width) as f64 + 0.5);
            sy += cover * ((i / img.width) as f64 + 0.5);
        }
        let want = 153.6 * 102.4;
        let (x, y) = (sx / area, sy / area);
        println!("distance {dist}: area {area:.2} px (want {want:.2}), centroid ({x:.3}, {y:.3})");
        // Measured: area −0.004 % at both distances (4 spp on the edges).
        assert!(
            (area / want - 1.0).abs() < 0.003,
            "distance {dist}: area {area} px, want {want}"
        );
        assert!(
            (x - 1.2 * 256.0).abs() < 0.1 && (y - 0.8 * 128.0).abs() < 0.1,
            "distance {dist}: centroid ({x}, {y})"
        );
        if dist == 2.0 {
            let wrong = bin()
                .args([
                    "render",
                    scene.to_str().unwrap(),
                    "-o",
                    &p(&d, "never.exr"),
                    "--camera",
                    "top",
                    "-q",
                ])
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&wrong.stderr);
            assert!(!wrong.status.success());
            assert!(
                err.contains(
                    "no camera `top`; available: 0: persp (perspective), 1: plan (orthographic)"
                ),
                "{err}"
            );
        }
    }
}

/// The depth AOV holds the first hit's distance where the camera ray hits something and the
/// largest f32 where it does not (never an infinity): the orthographic scene's camera, 30° down
/// onto an open box, sees past its sides. The box lies a few units away.
#[test]
fn depth_aov_marks_misses_with_the_largest_f32() {
    let d = dir("depth");
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/scenes/orthographic.gltf"
    );
    run_ok(&[
        "render",
        scene,
        "-o",
        &p(&d, "d.exr"),
        "--res",
        "32x32",
        "--spp",
        "1",
        "--aov",
        "depth",
        "-q",
    ]);
    let img = read_exr(&d.join("d.exr")).unwrap();
    let depth = img
        .layer("depth")
        .expect("depth layer")
        .channel("Z")
        .unwrap();
    let misses = depth.iter().filter(|&&z| z == f32::MAX).count();
    let hits: Vec<f32> = depth.iter().copied().filter(|&z| z != f32::MAX).collect();
    assert!(
        misses > 0 && !hits.is_empty(),
        "{misses} misses, {} hits",
        hits.len()
    );
    assert!(
        hits.iter().all(|&z| z.is_finite() && z > 0.0 && z < 100.0),
        "{:?}",
        hits.iter()
            .fold((f32::MAX, 0.0f32), |(lo, hi), &z| (lo.min(z), hi.max(z)))
    );
}
