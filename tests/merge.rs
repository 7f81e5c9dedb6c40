//! `unweave merge` end to end with the real binary: split renders of the built-in Cornell box
//! (16×16, 0..4 + 4..8, and 0..3 + 3..5 + 5..8) merged and compared with the single 0..8 render,
//! in both modes; refusals of parts from another seed, overlapping ranges and another resolution.
//!
//! Measured (this machine, 2024 toolchain): the largest difference of a merged main-layer value
//! from the single render is 0 to ~1.2e-7 of the pixel's largest channel (f32 rounding of the
//! parts' means and of the XYZ → RGB matrix); `albedo` likewise; `depth` and `material_id`
//! are bitwise equal. The test allows 1e-6.

use std::path::{Path, PathBuf};
use std::process::Command;
use unweave::io::exr::{read_exr, AttributeValue, ExrImage};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("unweave-merge-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn render(dir: &Path, name: &str, mode: &str, seed: &str, range: &str, res: &str) -> PathBuf {
    let out = dir.join(name);
    let status = Command::new(env!("CARGO_BIN_EXE_unweave"))
        .args([
            "render", "--quiet", "--mode", mode, "--seed", seed, "--res", res,
        ])
        .args([
            "--aov",
            "albedo,normal,depth,material-id",
            "--sample-range",
            range,
        ])
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "render {range}: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    out
}

fn merge(parts: &[&Path], out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_unweave"))
        .arg("merge")
        .args(parts)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap()
}

/// Largest |a − b| relative to the pixel's largest channel magnitude in `b` (floored at 1e-20,
/// so black pixels compare absolutely).
fn max_relative_difference(a: &ExrImage, b: &ExrImage, layer: &str) -> f64 {
    let (la, lb) = (a.layer(layer).unwrap(), b.layer(layer).unwrap());
    let n = a.width * a.height;
    let mut worst = 0.0f64;
    for p in 0..n {
        let scale = lb
            .channels
            .iter()
            .map(|(_, v)| f64::from(v[p]).abs())
            .fold(1e-20, f64::max);
        for (name, vb) in &lb.channels {
            let va = la.channel(name).unwrap();
            worst = worst.max((f64::from(va[p]) - f64::from(vb[p])).abs() / scale);
        }
    }
    worst
}

fn check_split(mode: &str, splits: &[&str]) {
    let dir = scratch(&format!("{mode}-{}", splits.len()));
    let single = render(&dir, "single.exr", mode, "3", "0..8", "16x16");
    let parts: Vec<PathBuf> = splits
        .iter()
        .enumerate()
        .map(|(k, r)| render(&dir, &format!("part_{k}.exr"), mode, "3", r, "16x16"))
        .collect();
    let merged_path = dir.join("merged.exr");
    let refs: Vec<&Path> = parts.iter().rev().map(PathBuf::as_path).collect();
    let out = merge(&refs, &merged_path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (merged, single) = (read_exr(&merged_path).unwrap(), read_exr(&single).unwrap());
    assert_eq!(
        merged.attribute("unweave:spp"),
        Some(&AttributeValue::I32(8))
    );
    assert_eq!(
        merged.attribute("unweave:sampleStart"),
        Some(&AttributeValue::I32(0))
    );
    let main = max_relative_difference(&merged, &single, "");
    let albedo = max_relative_difference(&merged, &single, "albedo");
    eprintln!("{mode} {splits:?}: max relative difference main {main:.3e}, albedo {albedo:.3e}");
    assert!(main <= 1e-6, "main layer differs by {main:e}");
    assert!(albedo <= 1e-6, "albedo differs by {albedo:e}");
    // A part alone is a different estimate: the comparison can tell (the test can fail).
    let half = read_exr(&parts[0]).unwrap();
    assert!(max_relative_difference(&half, &single, "") > 1e-3);
    for layer in ["depth", "material_id"] {
        assert_eq!(merged.layer(layer), single.layer(layer), "{layer}");
    }
    // Normals: the parts store normalised sums, so only pixels whose parts agree (not on an
    // edge) merge exactly; elsewhere the renormalised spp-weighted mean is an approximation.
    let part_images: Vec<ExrImage> = parts.iter().map(|p| read_exr(p).unwrap()).collect();
    let normal = |im: &ExrImage, p: usize| {
        let l = im.layer("normal").unwrap();
        ["X", "Y", "Z"].map(|c| f64::from(l.channel(c).unwrap()[p]))
    };
    let angle = |a: [f64; 3], b: [f64; 3]| {
        // atan2(|a × b|, a · b): well conditioned at small angles, unlike acos.
        let dot: f64 = (0..3).map(|k| a[k] * b[k]).sum();
        let cross = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        cross.iter().map(|c| c * c).sum::<f64>().sqrt().atan2(dot)
    };
    let (mut interior_worst, mut edge_worst, mut edges) = (0.0f64, 0.0f64, 0);
    for p in 0..single.width * single.height {
        let n0 = normal(&part_images[0], p);
        let agree = part_images.iter().all(|im| angle(normal(im, p), n0) < 1e-5);
        let d = angle(normal(&merged, p), normal(&single, p));
        if agree {
            interior_worst = interior_worst.max(d);
        } else {
            edge_worst = edge_worst.max(d);
            edges += 1;
        }
    }
    eprintln!(
        "{mode}: normal angle to the single render: {interior_worst:.2e} rad where the parts agree, \
         up to {edge_worst:.3} rad on {edges} edge pixels"
    );
    assert!(interior_worst < 1e-5, "{interior_worst}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn split_and_merge_equals_the_single_render_spectral() {
    check_split("spectral", &["0..4", "4..8"]);
}

#[test]
fn split_and_merge_equals_the_single_render_rgb_three_parts() {
    check_split("rgb", &["0..3", "3..5", "5..8"]);
}

#[test]
fn refuses_parts_of_other_renders_naming_files_and_attribute() {
    let dir = scratch("refuse");
    let a = render(&dir, "a.exr", "rgb", "1", "0..2", "8x8");
    let b = render(&dir, "b.exr", "rgb", "2", "2..4", "8x8");
    let c = render(&dir, "c.exr", "rgb", "1", "1..3", "8x8");
    let d = render(&dir, "d.exr", "rgb", "1", "2..4", "8x4");
    let out_path = dir.join("out.exr");
    let cases: [(&Path, String); 3] = [
        (
            &b,
            format!(
                "{} and {} differ in unweave:seed (\"1\" vs \"2\")",
                a.display(),
                b.display()
            ),
        ),
        (
            &c,
            format!(
                "{} (samples 0..2) and {} (samples 1..3) overlap",
                a.display(),
                c.display()
            ),
        ),
        (
            &d,
            format!(
                "{} and {} differ in resolution (8x8 vs 8x4)",
                a.display(),
                d.display()
            ),
        ),
    ];
    for (other, expected) in cases {
        let out = merge(&[&a, other], &out_path);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(
            stderr.contains(&expected),
            "expected `{expected}` in: {stderr}"
        );
        assert!(!out_path.exists(), "nothing is written on refusal");
    }
    // A setting that is in no attribute of its own (--rr-depth) is caught by the settings hash.
    let e = dir.join("e.exr");
    let r = Command::new(env!("CARGO_BIN_EXE_unweave"))
        .args([
            "render", "--quiet", "--mode", "rgb", "--seed", "1", "--res", "8x8",
        ])
        .args(["--rr-depth", "2", "--sample-range", "2..4", "-o"])
        .arg(&e)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let out = merge(&[&a, &e], &out_path);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let expected = format!(
        "{} and {} differ in unweave:settingsHash",
        a.display(),
        e.display()
    );
    assert!(
        stderr.contains(&expected),
        "expected `{expected}` in: {stderr}"
    );
    assert!(!out_path.exists());
    let out = merge(&[&a, &a], &a);
    assert!(String::from_utf8_lossy(&out.stderr).contains("the output is also a part"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A part with a NaN sample is damaged (a render never writes one): the merge names that part,
/// where it once blamed its own output ("out.exr: refusing to write: … NaN").
#[test]
fn a_part_with_a_nan_sample_is_named() {
    let dir = scratch("nan-part");
    let a = render(&dir, "a.exr", "rgb", "1", "0..2", "8x8");
    let b = render(&dir, "b.exr", "rgb", "1", "2..4", "8x8");
    let mut image = unweave::io::read_exr(&b).unwrap();
    image.layers[0].channels[0].1[8 * 3 + 5] = f32::NAN;
    // Written by hand: the library's writer refuses NaN, a damaged file need not.
    let damaged = dir.join("damaged.exr");
    write_by_hand(&image, &damaged, (0, 0));
    let out_path = dir.join("out.exr");
    let out = merge(&[&a, &damaged], &out_path);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains(&format!("{}: channel", damaged.display()))
            && stderr.contains("non-finite sample (NaN) at pixel (5, 3)"),
        "{stderr}"
    );
    assert!(!out_path.exists());
}

/// Writes `image`'s main layer and its text and integer attributes with the `exr` crate directly
/// (the library's writer refuses what these tests need), its data window at `origin`.
fn write_by_hand(image: &ExrImage, path: &Path, origin: (i32, i32)) {
    use exr::prelude::*;
    let channels: Vec<AnyChannel<FlatSamples>> = image.layers[0]
        .channels
        .iter()
        .map(|(n, d)| AnyChannel::new(n.as_str(), FlatSamples::F32(d.clone())))
        .collect();
    let mut layer_attributes = LayerAttributes {
        layer_position: Vec2(origin.0, origin.1),
        ..Default::default()
    };
    for (k, v) in &image.attributes {
        let value = match v {
            unweave::io::AttributeValue::Text(t) => AttributeValue::Text(Text::from(t.as_str())),
            unweave::io::AttributeValue::I32(i) => AttributeValue::I32(*i),
            _ => continue,
        };
        layer_attributes.other.insert(Text::from(k.as_str()), value);
    }
    Image::from_layer(Layer::new(
        (image.width, image.height),
        layer_attributes,
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    ))
    .write()
    .to_file(path)
    .unwrap();
}

/// A part whose data window starts elsewhere than (0, 0) (a crop) lies over other pixels than a
/// render's parts: refused, where only the resolution was compared.
#[test]
fn a_part_with_a_moved_data_window_is_refused() {
    let dir = scratch("moved-window");
    let a = render(&dir, "a.exr", "rgb", "1", "0..2", "8x8");
    let b = render(&dir, "b.exr", "rgb", "1", "2..4", "8x8");
    let moved = dir.join("moved.exr");
    write_by_hand(&unweave::io::read_exr(&b).unwrap(), &moved, (5, 5));
    let out_path = dir.join("out.exr");
    let out = merge(&[&a, &moved], &out_path);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains(&format!(
            "{}: its data window starts at (5, 5)",
            moved.display()
        )),
        "{stderr}"
    );
    assert!(!out_path.exists());
    // At (0, 0) the same hand-written part gets past the window (to the attributes it lacks).
    write_by_hand(&unweave::io::read_exr(&b).unwrap(), &moved, (0, 0));
    let out = merge(&[&a, &moved], &out_path);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("data window"));
}
