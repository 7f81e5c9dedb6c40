//! `unweave figure` output: every figure draws to SVG and PNG, with its texts, fills and
//! images; names and formats are validated; `tone-transforms` tone-maps one render four ways.

use std::path::{Path, PathBuf};

use unweave::figure::draw::render;
use unweave::figure::{build, tone, write_figure, Figure, FigureError, FigureOptions, ImageFormat};

fn options() -> FigureOptions {
    FigureOptions {
        spectra_dir: Some(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spectra")).into()),
        render_size: 24,
        spp: 2,
        ..FigureOptions::default()
    }
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unweave-figure-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_figure_draws_to_svg_and_png() {
    let o = options();
    for figure in Figure::ALL {
        let drawing = build(figure, &o).unwrap_or_else(|e| panic!("{}: {e}", figure.name()));
        let size = (400, 300);
        let svg =
            String::from_utf8(render(&drawing, figure.name(), ImageFormat::Svg, size).unwrap())
                .unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{}",
            figure.name()
        );
        assert!(svg.contains("<text"), "{}: no text", figure.name());
        let embeds = svg.contains("href=\"data:image/png;base64,");
        let should = matches!(
            figure,
            Figure::Chromaticity
                | Figure::UcsGamuts
                | Figure::DominantWavelength
                | Figure::ToneTransforms
        );
        assert_eq!(embeds, should, "{}: embedded image", figure.name());
        // The image goes right after the background, under every line and label.
        if should {
            let image = svg.find("<image").unwrap();
            assert!(
                svg[..image].matches("<rect").count() == 1,
                "{}",
                figure.name()
            );
            assert!(svg[..image].find("<text").is_none());
        }

        let px = render(&drawing, figure.name(), ImageFormat::Png, size).unwrap();
        assert_eq!(px.len(), 400 * 300 * 3);
        let dark = px.chunks(3).filter(|c| c.iter().all(|&v| v < 60)).count();
        let white = px.chunks(3).filter(|c| c.iter().all(|&v| v == 255)).count();
        assert!(
            dark > 100,
            "{}: only {dark} dark pixels (text, axes)",
            figure.name()
        );
        assert!(
            white > 2_000 || figure == Figure::ToneTransforms,
            "{}: background",
            figure.name()
        );
    }
}

#[test]
fn titles_and_units_are_in_the_svg() {
    let o = options();
    let svg = |f: Figure| {
        String::from_utf8(
            render(
                &build(f, &o).unwrap(),
                f.name(),
                ImageFormat::Svg,
                (900, 560),
            )
            .unwrap(),
        )
        .unwrap()
    };
    let xyz = svg(Figure::XyzCmfs);
    assert!(
        xyz.contains("wavelength λ (nm)") && xyz.contains("x̄(λ)"),
        "axis and legend"
    );
    let tone_curves = svg(Figure::ToneCurves);
    assert!(
        tone_curves.contains("reinhard (0.18 → 0.153)"),
        "legend with middle grey"
    );
    assert!(
        tone_curves.contains("0.001") && tone_curves.contains(">1000<")
            || tone_curves.contains("1000")
    );
    let laser = svg(Figure::LaserScreen);
    assert!(
        laser.contains("reflects 82.") && laser.contains("reflects 14."),
        "fractions printed"
    );
}

#[test]
fn figures_are_written_as_svg_and_png_files() {
    let dir = temp_dir("write");
    let o = FigureOptions {
        size: Some((320, 240)),
        ..options()
    };
    let svg = dir.join("photometric.svg");
    write_figure(Figure::Photometric, &o, &svg).unwrap();
    assert!(std::fs::read_to_string(&svg).unwrap().contains("V′(λ)"));
    let png = dir.join("chromaticity.png");
    write_figure(Figure::Chromaticity, &o, &png).unwrap();
    let image = unweave::io::read_png(&png).unwrap();
    assert_eq!((image.width, image.height), (320, 240));
    // Nothing else is left in the folder (atomic writes clean up their temporaries).
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["chromaticity.png", "photometric.svg"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_names_formats_and_sizes_are_one_line_errors() {
    let e = Figure::from_name("chromaticty").unwrap_err().to_string();
    assert!(
        e.contains("chromaticity") && e.contains("tone-curves") && !e.contains('\n'),
        "{e}"
    );
    assert_eq!(Figure::from_name("UCS_GAMUTS").unwrap(), Figure::UcsGamuts);
    let e = write_figure(Figure::Banana, &options(), Path::new("out.jpg")).unwrap_err();
    assert!(
        matches!(e, FigureError::Format(_)) && e.to_string().contains(".svg or .png"),
        "{e}"
    );
    let d = build(Figure::Photometric, &options()).unwrap();
    let e = render(&d, "photometric", ImageFormat::Png, (10, 10))
        .unwrap_err()
        .to_string();
    assert!(e.contains("10×10"), "{e}");
    let dir = temp_dir("nodir");
    let missing = dir.join("no/such/folder/x.svg");
    let e = write_figure(Figure::Photometric, &options(), &missing)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no/such/folder/x.svg"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn names_are_unique_and_every_one_has_a_summary() {
    let mut names: Vec<&str> = Figure::ALL.iter().map(|f| f.name()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), Figure::ALL.len());
    for f in Figure::ALL {
        assert_eq!(Figure::from_name(f.name()).unwrap(), f);
        assert!(!f.summary().is_empty());
    }
}

#[test]
fn tone_transforms_clip_the_light_and_reinhard_does_not() {
    let d = tone::transforms_data(&options()).unwrap();
    assert_eq!(d.panels.len(), 4);
    let names: Vec<&str> = d.panels.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["clip", "reinhard", "hable2010", "frostbite"]);
    // The brightest pixel of the render (on the light) is far above middle grey.
    let lum = tone::luminance_cd_m2(&d.hdr);
    let (i, _) = lum
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |b, (i, &y)| if y > b.1 { (i, y) } else { b });
    assert!(d.brightest_over_mean > 20.0, "{}", d.brightest_over_mean);
    let code = |panel: usize| d.panels[panel].rgb[i * 3 + 1];
    assert_eq!(code(0), 255, "clip saturates the light");
    // Reinhard x/(1+x) stays below 1 for a finite scene value: below code 255 at the light.
    let x = d.exposure_scale * lum[i];
    let expected = unweave::display::transfer::srgb_encode(x / (1.0 + x)) * 255.0;
    assert!(
        code(1) < 255 && (f64::from(code(1)) - expected).abs() <= 6.0,
        "{} vs {expected}",
        code(1)
    );
    // Where the scene is dark the operators nearly agree (all are close to linear at the toe).
    let (j, _) = lum
        .iter()
        .enumerate()
        .filter(|(_, &y)| y > 0.0)
        .fold((0, f64::MAX), |b, (j, &y)| if y < b.1 { (j, y) } else { b });
    let spread = d
        .panels
        .iter()
        .map(|p| i32::from(p.rgb[j * 3 + 1]))
        .collect::<Vec<_>>();
    assert!(
        spread.iter().max().unwrap() - spread.iter().min().unwrap() <= 40,
        "{spread:?}"
    );
}
