//! End-to-end tests of the scene-to-screen transform: HDR10 PNG decoded independently to
//! absolute luminance, baked LUT vs direct transform, and the CLI's bad-input errors.

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::DVec3;
use unweave::display::{
    bake_lut, render_to_display, CubeFile, DisplayPixels, DisplayTransform, GamutMap, LutGrade,
    LutPlacement, Shaper, ToneCurve,
};
use unweave::io::{write_exr, ExrImage, ExrLayer};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("unweave-display-it-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn reference() -> serde_json::Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/reference_values.json"
    ))
    .unwrap();
    serde_json::from_str(&text).unwrap()
}

/// A 1-row image of grey patches with the given luminances (cd/m², Rec.709, no whiteLuminance).
fn patches(luminances: &[f32]) -> ExrImage {
    let ch = |n: &str| (n.to_string(), luminances.to_vec());
    ExrImage {
        width: luminances.len(),
        height: 1,
        layers: vec![ExrLayer::new("", vec![ch("R"), ch("G"), ch("B")])],
        chromaticities: None,
        white_luminance: None,
        attributes: vec![],
        half: false,
    }
}

/// SMPTE ST 2084 EOTF, written out here independently of the library.
fn st2084_eotf(n: f64) -> f64 {
    let (m1, m2) = (2610.0 / 16384.0, 2523.0 / 4096.0 * 128.0);
    let (c1, c2, c3) = (
        3424.0 / 4096.0,
        2413.0 / 4096.0 * 32.0,
        2392.0 / 4096.0 * 32.0,
    );
    let p = n.powf(1.0 / m2);
    10_000.0 * ((p - c1).max(0.0) / (c2 - c3 * p)).powf(1.0 / m1)
}

#[test]
fn hdr10_png_decodes_to_intended_absolute_luminance() {
    // Exposure nits:203 puts 203 cd/m² at reference white, which HDR10 shows at 203 cd/m²,
    // so with `clip` every grey up to the 1000 cd/m² peak is shown at its scene luminance.
    let luminances = [0.1f32, 1.0, 10.0, 100.0, 203.0, 1000.0, 5000.0];
    let input = scratch("hdr10_in.exr");
    write_exr(&input, &patches(&luminances)).unwrap();
    let out_path = scratch("hdr10.png");
    let status = Command::new(env!("CARGO_BIN_EXE_unweave"))
        .args([
            "display",
            input.to_str().unwrap(),
            "-o",
            out_path.to_str().unwrap(),
        ])
        .args([
            "--exposure",
            "nits:203",
            "--tonemap",
            "clip",
            "--display",
            "hdr10:peak=1000",
        ])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    assert!(String::from_utf8_lossy(&status.stderr).contains("EV100"));

    // Independent decode: the `image` crate for pixels, raw chunk walk for cICP.
    let bytes = std::fs::read(&out_path).unwrap();
    let cicp = bytes
        .windows(4)
        .position(|w| w == b"cICP")
        .expect("cICP chunk");
    assert_eq!(
        &bytes[cicp + 4..cicp + 8],
        &[9, 16, 0, 1],
        "BT.2020 primaries, PQ, RGB, full range"
    );
    let img = image::open(&out_path).unwrap().into_rgb16();
    assert_eq!(img.dimensions(), (luminances.len() as u32, 1));
    let r = reference();
    let table = &r["pq_st2084"]["inverse_eotf"];
    for (i, &l) in luminances.iter().enumerate() {
        let px = img.get_pixel(i as u32, 0);
        assert!(px[0] == px[1] && px[1] == px[2], "grey stays grey: {px:?}");
        let shown = st2084_eotf(f64::from(px[1]) / 65535.0);
        let intended = f64::from(l).min(1000.0);
        // Within one 16-bit code value: compare codes.
        let expected_code = match table.get(format!("{}", intended as i64)) {
            Some(e) if intended.fract() == 0.0 => (e["N"].as_f64().unwrap() * 65535.0).round(),
            _ => {
                // PQ inverse by bisection of the independent EOTF.
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if st2084_eotf(mid) < intended {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                (lo * 65535.0).round()
            }
        };
        assert!(
            (f64::from(px[1]) - expected_code).abs() <= 1.0,
            "{l} cd/m²: code {} vs {expected_code}",
            px[1]
        );
        assert!(
            (shown - intended).abs() <= 0.002 * intended + 1e-3,
            "{l} cd/m² shown at {shown}"
        );
    }
}

#[test]
fn baked_lut_matches_direct_transform() {
    let shaper = Shaper::Log2 {
        min_stops: -10.0,
        max_stops: 6.5,
    };
    let direct = DisplayTransform {
        exposure: "nits:100".parse().unwrap(),
        tone: "aces-narkowicz".parse().unwrap(),
        gamut: GamutMap::Clip,
        dither: false,
        bits: 16,
        ..Default::default()
    };
    let lut = bake_lut(&direct, shaper, 65, 16.0);
    let baked = DisplayTransform {
        lut: Some(LutGrade {
            cube: CubeFile {
                title: None,
                lut1d: None,
                lut3d: Some(lut),
            },
            interpolation: unweave::display::Interpolation::Tetrahedral,
            placement: LutPlacement::Baked(shaper),
        }),
        ..direct.clone()
    };
    let lum: Vec<f32> = (0..200).map(|i| 0.05 * 1.05f32.powi(i)).collect();
    let mut image = patches(&lum);
    // Give the patches some colour.
    for (j, (_, data)) in image.layers[0].channels.iter_mut().enumerate() {
        for (i, v) in data.iter_mut().enumerate() {
            *v *= 1.0 + 0.3 * (((i + j * 7) % 5) as f32 - 2.0) / 2.0;
        }
    }
    let a = render_to_display(&image, &direct).unwrap();
    let b = render_to_display(&image, &baked).unwrap();
    let (DisplayPixels::Png { rgb: a, .. }, DisplayPixels::Png { rgb: b, .. }) =
        (a.pixels, b.pixels)
    else {
        panic!()
    };
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (f64::from(*x) - f64::from(*y)).abs() / 65535.0)
        .fold(0.0, f64::max);
    assert!(
        worst < 0.01,
        "baked LUT differs from the direct transform by {worst} of full scale"
    );
    let _ = DVec3::ZERO;
    let _ = ToneCurve::Clip;
}

fn run_cli(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_unweave"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn bad_input_gives_one_line_errors_and_no_output() {
    let good = scratch("good.exr");
    write_exr(&good, &patches(&[1.0, 10.0])).unwrap();
    let out = scratch("never.png");
    let _ = std::fs::remove_file(&out);

    // EXR without RGB channels (nor a luminance-only Y).
    let mut no_rgb = patches(&[1.0, 2.0]);
    no_rgb.layers = vec![ExrLayer::new("", vec![("A".into(), vec![1.0, 2.0])])];
    let no_rgb_path = scratch("no_rgb.exr");
    write_exr(&no_rgb_path, &no_rgb).unwrap();
    let (ok, err) = run_cli(&["display", s(&no_rgb_path), "-o", s(&out)]);
    assert!(
        !ok && err.contains("no_rgb.exr")
            && err.contains("no R channel")
            && err.contains("found channels: A"),
        "{err}"
    );

    // LUT with the wrong number of entries, and one over 256.
    let short = scratch("short.cube");
    std::fs::write(&short, "LUT_3D_SIZE 2\n0 0 0\n1 0 0\n").unwrap();
    let (ok, err) = run_cli(&["display", s(&good), "-o", s(&out), "--lut", s(&short)]);
    assert!(
        !ok && err.contains("short.cube") && err.contains("needs 2³ = 8 entries; found 2"),
        "{err}"
    );
    let huge = scratch("huge.cube");
    std::fs::write(&huge, "TITLE \"x\"\nLUT_3D_SIZE 257\n").unwrap();
    let (ok, err) = run_cli(&["display", s(&good), "-o", s(&out), "--lut", s(&huge)]);
    assert!(
        !ok && err.contains("huge.cube:2") && err.contains("outside 2..=256"),
        "{err}"
    );

    // Unknown operator / display list the valid ones.
    let (ok, err) = run_cli(&["display", s(&good), "-o", s(&out), "--tonemap", "filmic"]);
    assert!(
        !ok && err.contains("filmic")
            && err.contains("khronos-pbr-neutral")
            && err.contains("frostbite"),
        "{err}"
    );
    let (ok, err) = run_cli(&["display", s(&good), "-o", s(&out), "--display", "hdr12"]);
    assert!(
        !ok && err.contains("srgb, bt1886, gamma2.2, hdr10, hlg, scrgb"),
        "{err}"
    );

    // Negative exposure time.
    let (ok, err) = run_cli(&[
        "display",
        s(&good),
        "-o",
        s(&out),
        "--exposure",
        "camera:iso=100,shutter=-0.01,aperture=8",
    ]);
    assert!(
        !ok && err.contains("shutter") && err.contains("positive"),
        "{err}"
    );

    // Wrong extension for the encoding.
    let (ok, err) = run_cli(&["display", s(&good), "-o", s(&scratch("x.exr"))]);
    assert!(!ok && err.contains("*.png"), "{err}");

    assert!(!out.exists(), "no partial output file");
}

#[test]
fn scrgb_exr_and_sdr_png_are_written() {
    let input = scratch("scrgb_in.exr");
    write_exr(&input, &patches(&[80.0, 160.0])).unwrap();
    let out = scratch("scrgb.exr");
    let (ok, err) = run_cli(&[
        "display",
        s(&input),
        "-o",
        s(&out),
        "--display",
        "scrgb",
        "--exposure",
        "nits:80",
        "--tonemap",
        "clip",
    ]);
    assert!(ok, "{err}");
    let back = unweave::io::read_exr(&out).unwrap();
    assert!(back.half);
    // scRGB 1.0 = 80 cd/m²: 80 cd/m² at reference white 80 → 1.0; 160 → 2.0 (below the 1000 cd/m² peak).
    let r = back.layer("").unwrap().channel("R").unwrap();
    assert!(
        (r[0] - 1.0).abs() < 1e-3 && (r[1] - 2.0).abs() < 2e-3,
        "{r:?}"
    );
    let png = scratch("sdr16.png");
    let (ok, err) = run_cli(&[
        "display",
        s(&input),
        "-o",
        s(&png),
        "--bits",
        "16",
        "--tonemap",
        "agx:look=punchy",
    ]);
    assert!(ok, "{err}");
    assert_eq!(unweave::io::read_png(&png).unwrap().bits, 16);
}

/// `unweave display` with 80 cd/m² mapped to display white through the clip curve, as a 16-bit
/// PNG (no dither, so every code value is exact): (success, stderr).
fn display_at_80_cd_m2_white(input: &Path, out: &Path) -> (bool, String) {
    display_at_80_cd_m2_white_with(input, out, &[])
}

/// As [`display_at_80_cd_m2_white`], with `extra` options.
fn display_at_80_cd_m2_white_with(input: &Path, out: &Path, extra: &[&str]) -> (bool, String) {
    let mut args = vec![
        "display",
        s(input),
        "-o",
        s(out),
        "--exposure",
        "nits:80",
        "--tonemap",
        "clip",
        "--bits",
        "16",
    ];
    args.extend_from_slice(extra);
    run_cli(&args)
}

#[test]
fn nan_and_infinite_pixels_are_shown_black_with_a_warning() {
    // Patches 80 cd/m², NaN, +∞, −∞, 80: the finite ones keep their code value (the same as in an
    // image without the bad pixels), the others are black, and the command says how many.
    // Written with the exr crate: unweave's own writer refuses non-finite samples.
    let input = scratch("nonfinite_in.exr");
    let values = [80.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 80.0];
    exr::prelude::write_rgb_file(&input, values.len(), 1, |x, _| {
        (values[x], values[x], values[x])
    })
    .unwrap();
    let out = scratch("nonfinite.png");
    let (ok, err) = display_at_80_cd_m2_white(&input, &out);
    assert!(ok, "{err}");
    assert!(
        err.contains(
            "warning: 3 of 5 pixels have a NaN or infinite R, G or B; they are shown black"
        ),
        "{err}"
    );
    let png = unweave::io::read_png(&out).unwrap();
    let code = |x: usize| png.rgb[3 * x];
    assert_eq!(code(0), 65535, "80 cd/m² at 80 cd/m² white, clipped curve");
    assert_eq!(code(4), 65535);
    for x in 1..4 {
        assert_eq!(&png.rgb[3 * x..3 * x + 3], &[0, 0, 0], "pixel {x}");
    }
}

#[test]
fn a_luminance_only_exr_is_shown_grey() {
    // OpenEXR's luminance-only layout: one `Y` channel (cd/m² here, no whiteLuminance). Patches
    // of 80 and 20 cd/m² at an 80 cd/m² white through the clip curve: code values 1 and the sRGB
    // encoding of 0.25 (IEC 61966-2-1: 1.055 · 0.25^(1/2.4) − 0.055 = 0.53709), equal in R, G, B.
    let input = scratch("luminance_only.exr");
    let mut luminance_only = patches(&[80.0, 20.0]);
    luminance_only.layers = vec![ExrLayer::new("", vec![("Y".into(), vec![80.0, 20.0])])];
    write_exr(&input, &luminance_only).unwrap();
    let out = scratch("luminance_only.png");
    let (ok, err) = display_at_80_cd_m2_white(&input, &out);
    assert!(ok, "{err}");
    let png = unweave::io::read_png(&out).unwrap();
    let encoded = 1.055 * 0.25f64.powf(1.0 / 2.4) - 0.055;
    let want = [65535, (encoded * 65535.0).round() as u16];
    for (x, w) in want.iter().enumerate() {
        assert_eq!(&png.rgb[3 * x..3 * x + 3], &[*w; 3], "pixel {x}");
    }
}

/// The default gamut map (`compress`, ACES S-2020-001's curve with threshold 0.8, power 1.2)
/// acts once: a colour on the gamut's non-negative boundary, linear Rec.709 (0.5, 0, 0) at
/// 80 cd/m² white, has relative chroma q = 1, which the curve maps to
/// q' = 0.8 + 0.2 / (1 + 1^1.2)^(1/1.2) = 0.912 25 along the line to the grey of its luminance
/// Y = 0.2126 × 0.5; compressing it again after the tone curve gave (0.453, 0.013, 0.013).
/// `desaturate` and `clip` leave an in-gamut colour alone.
#[test]
fn compress_gamut_map_acts_once() {
    let srgb = unweave::color::RgbSpace::srgb();
    let input = scratch("primary.exr");
    write_exr(&input, &ExrImage::rgb(1, 1, srgb, |_| [40.0, 0.0, 0.0])).unwrap();
    let decode = |extra: &[&str]| {
        let out = scratch(&format!("primary{}.png", extra.len()));
        let (ok, err) = display_at_80_cd_m2_white_with(&input, &out, extra);
        assert!(ok, "{err}");
        let png = unweave::io::read_png(&out).unwrap();
        png.rgb
            .iter()
            .map(|&v| unweave::display::transfer::srgb_decode(f64::from(v) / 65535.0))
            .collect::<Vec<f64>>()
    };
    let y = 0.212_639 * 0.5;
    let t = 0.8 + 0.2 / 2f64.powf(1.0 / 1.2);
    let want = [y + (0.5 - y) * t, y * (1.0 - t), y * (1.0 - t)];
    let got = decode(&[]);
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 2e-4, "{got:?} vs {want:?}");
    }
    for map in ["desaturate", "clip"] {
        let got = decode(&["--gamut-map", map]);
        assert!(
            (got[0] - 0.5).abs() < 1e-4 && got[1] < 1e-4 && got[2] < 1e-4,
            "{map}: {got:?}"
        );
    }
}
