//! The plotted series of `unweave figure` checked against independent references: the CIE
//! tables in ../shared/data read here with a parser of our own, published chromaticities,
//! reference_values.json (colour-science), the headers of the scene spectra (computed by
//! scenes/generate.py) and closed-form tone curves.

use std::path::{Path, PathBuf};

use glam::DVec2;
use unweave::color::Observer;
use unweave::figure::{chromaticity, cmfs, photometric, spds, tone, ucs};

fn shared(rel: &str) -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data")).join(rel)
}

fn spectra_dir() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/spectra")).to_path_buf()
}

/// Rows of a numeric CSV (header and `#` lines skipped).
fn csv(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
                .ok()
        })
        .collect()
}

fn row(table: &[Vec<f64>], lambda_nm: f64) -> &[f64] {
    table
        .iter()
        .find(|r| (r[0] - lambda_nm).abs() < 1e-9)
        .unwrap_or_else(|| panic!("no row at {lambda_nm} nm"))
}

fn xy_of(r: &[f64]) -> DVec2 {
    let s = r[1] + r[2] + r[3];
    DVec2::new(r[1] / s, r[2] / s)
}

fn uv_of(xy: DVec2) -> DVec2 {
    let d = -2.0 * xy.x + 12.0 * xy.y + 3.0;
    DVec2::new(4.0 * xy.x / d, 9.0 * xy.y / d)
}

fn json() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(shared("reference_values.json")).unwrap())
        .unwrap()
}

#[test]
fn locus_at_520_nm_is_the_cie_chromaticity() {
    let d = chromaticity::data(Observer::cie1931_2());
    let table = csv(&shared("cmfs/cie1931_2deg_xyz.csv"));
    let (_, plotted) = d.labelled.iter().find(|(l, _)| *l == 520.0).unwrap();
    // From the 1 nm CIE table, and as CIE 015:2018 Table T.4 publishes it (x 0.07430, y 0.83380).
    assert!(
        plotted.distance(xy_of(row(&table, 520.0))) < 1e-9,
        "{plotted}"
    );
    assert!((plotted.x - 0.07430).abs() < 5e-5 && (plotted.y - 0.83380).abs() < 5e-5);
    // The locus polyline passes through every table row's chromaticity, in order.
    for lambda in [380.0, 450.0, 505.0, 555.0, 610.0, 690.0] {
        let want = xy_of(row(&table, lambda));
        let got = d.locus.iter().find(|(l, _)| *l == lambda).unwrap().1;
        assert!(got.distance(want) < 1e-9, "{lambda} nm: {got} vs {want}");
    }
    // The purple line joins the ends of the table (360 nm and the folded long-wavelength end).
    assert!(d.purple_line[0].distance(xy_of(row(&table, 360.0))) < 1e-9);
    assert!(d.purple_line[1].distance(xy_of(row(&table, 830.0))) < 1e-3);
    // The CIE 1964 10° locus turns back after about 701 nm: the drawn line of purples ends where
    // the locus's convex hull does, so that every locus point (from the table) lies on or inside it.
    let ten = chromaticity::data(Observer::cie1964_10());
    let table10 = csv(&shared("cmfs/cie1964_10deg_xyz.csv"));
    let [violet, red] = ten.purple_line;
    let red_nm = ten.locus.last().unwrap().0;
    assert!((690.0..715.0).contains(&red_nm), "red end at {red_nm} nm");
    for lambda in (360..=830).step_by(5) {
        let p = xy_of(row(&table10, f64::from(lambda)));
        let (e, q) = (red - violet, p - violet);
        let side = e.x * q.y - e.y * q.x;
        assert!(
            side >= -1e-9,
            "{lambda} nm lies outside the line of purples ({side:e})"
        );
    }
    // sRGB triangle and D65 as IEC 61966-2-1 gives them.
    let r = &json()["rgb_colourspaces"]["sRGB"];
    for (k, name) in ["R", "G", "B"].into_iter().enumerate() {
        let p = &r["primaries_xy"][name];
        let want = DVec2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        assert!(d.srgb_primaries[k].distance(want) < 1e-12, "{name}");
    }
    assert!(d.white.distance(DVec2::new(0.3127, 0.3290)) < 1e-12);
}

#[test]
fn fill_colour_is_white_at_d65_and_saturated_on_the_primaries() {
    assert_eq!(
        chromaticity::display_colour(DVec2::new(0.3127, 0.3290)),
        [255, 255, 255]
    );
    // The sRGB primaries themselves are pure display primaries.
    assert_eq!(
        chromaticity::display_colour(DVec2::new(0.64, 0.33)),
        [255, 0, 0]
    );
    assert_eq!(
        chromaticity::display_colour(DVec2::new(0.30, 0.60)),
        [0, 255, 0]
    );
    assert_eq!(
        chromaticity::display_colour(DVec2::new(0.15, 0.06)),
        [0, 0, 255]
    );
    // A spectral green outside sRGB keeps a green hue after gamut mapping.
    let c = chromaticity::display_colour(DVec2::new(0.0743, 0.8338));
    assert!(c[1] == 255 && c[0] < c[1] && c[2] < c[1], "{c:?}");
}

#[test]
fn ucs_gamuts_match_published_uv_prime() {
    let d = ucs::data(Observer::cie1931_2());
    let srgb = d.gamut("sRGB").unwrap();
    // u′v′ of the BT.709 primaries and D65, to 4 decimals (e.g. ITU-R BT.2020/BT.709 tables).
    let published = [(0.4507, 0.5229), (0.1250, 0.5625), (0.1754, 0.1579)];
    for (k, (u, v)) in published.into_iter().enumerate() {
        let p = srgb.primaries_uv[k];
        assert!(
            (p.x - u).abs() < 1e-4 && (p.y - v).abs() < 1e-4,
            "sRGB {k}: {p}"
        );
    }
    assert!((srgb.white_uv.x - 0.1978).abs() < 1e-4 && (srgb.white_uv.y - 0.4683).abs() < 1e-4);
    // Every plotted primary is the u′v′ (formula applied here) of the colour-science xy.
    let json = json();
    for (name, key) in [
        ("sRGB", "sRGB"),
        ("DCI-P3", "DCI-P3"),
        ("ACEScg", "ACEScg"),
        ("Rec.2020", "ITU-R BT.2020"),
    ] {
        let g = d.gamut(name).unwrap();
        let r = &json["rgb_colourspaces"][key];
        for (k, c) in ["R", "G", "B"].into_iter().enumerate() {
            let p = &r["primaries_xy"][c];
            let xy = DVec2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            assert!(g.primaries_uv[k].distance(uv_of(xy)) < 1e-9, "{name} {c}");
        }
        let w = &r["whitepoint_xy"];
        let white = DVec2::new(w[0].as_f64().unwrap(), w[1].as_f64().unwrap());
        assert!(g.white_uv.distance(uv_of(white)) < 1e-4, "{name} white");
    }
    // The gamuts nest by area as the chapter says: sRGB < DCI-P3 < Rec.2020 < ACEScg.
    let area = |n: &str| d.gamut(n).unwrap().area;
    assert!(area("sRGB") < area("DCI-P3") && area("DCI-P3") < area("Rec.2020"));
    assert!(area("Rec.2020") < area("ACEScg"));
    // Locus at 520 nm in u′v′ from the CIE table.
    let table = csv(&shared("cmfs/cie1931_2deg_xyz.csv"));
    let (_, p) = d.labelled.iter().find(|(l, _)| *l == 520.0).unwrap();
    assert!(p.distance(uv_of(xy_of(row(&table, 520.0)))) < 1e-9);
}

#[test]
fn dominant_wavelength_lines_end_on_the_locus() {
    let o = Observer::cie1931_2();
    let table = csv(&shared("cmfs/cie1931_2deg_xyz.csv"));
    let d = chromaticity::dominant_data(o).unwrap();
    assert_eq!(d.cases.len(), 2);
    let orange = &d.cases[0];
    assert!(!orange.result.is_purple);
    // The drawn end point lies on the locus segment at λd (from the CIE table).
    let l = orange.result.wavelength_nm;
    let (a, b) = (xy_of(row(&table, l.floor())), xy_of(row(&table, l.ceil())));
    let on_locus = a.lerp(b, l - l.floor());
    assert!(orange.result.boundary_xy.distance(on_locus) < 1e-6, "{l}");
    // The magenta patch is a purple: complementary wavelength in the green.
    let magenta = &d.cases[1];
    assert!(magenta.result.is_purple);
    assert!((490.0..=570.0).contains(&-magenta.result.wavelength_nm));
    // The sRGB red primary against D65, as colour-science gives it (611 nm, p_e 0.9168).
    let case = chromaticity::dominant_case(o, "red", DVec2::new(0.64, 0.33), d.white).unwrap();
    let r = &json()["dominant_wavelength_d65"]["points"]["sRGB red primary"];
    assert!(
        (case.result.wavelength_nm - r["dominant_wavelength_nm"].as_f64().unwrap()).abs() <= 0.5
    );
    assert!(
        (case.result.excitation_purity - r["excitation_purity"].as_f64().unwrap()).abs() < 1e-3
    );
}

#[test]
fn photometric_curves_are_the_cie_tables() {
    let d = photometric::data();
    assert_eq!(d.peak_nm(&d.photopic), 555.0);
    assert_eq!(d.peak_nm(&d.scotopic), 507.0);
    let v = csv(&shared("cmfs/cie1931_2deg_xyz.csv"));
    let vp = csv(&shared("lef/cie1951_scotopic_v_prime.csv"));
    for (i, &l) in d.wavelengths_nm.iter().enumerate().step_by(7) {
        assert!((d.photopic[i] - row(&v, l)[2]).abs() < 1e-12, "V({l})");
        let want = vp.iter().find(|r| r[0] == l).map_or(0.0, |r| r[1]);
        assert!((d.scotopic[i] - want).abs() < 1e-12, "V′({l})");
    }
}

#[test]
fn rgb_cmfs_have_the_negative_lobe_of_the_measurements() {
    let d = cmfs::rgb_data();
    let table = csv(&shared("cmfs/stiles_burch_1955_2deg_rgb.csv"));
    assert_eq!(d.wavelengths_nm.len(), table.len());
    for (i, r) in table.iter().enumerate() {
        assert_eq!(d.wavelengths_nm[i], r[0]);
        for k in 0..3 {
            assert!((d.rgb_bar[i][k] - r[k + 1]).abs() < 1e-12);
        }
    }
    // r̄ at 500 nm: −0.295 (Stiles & Burch 1955 via CVRL).
    let i = d.wavelengths_nm.iter().position(|&l| l == 500.0).unwrap();
    assert!((d.rgb_bar[i].x + 0.295).abs() < 1e-9);
    assert_eq!(d.primaries_nm, [645.16, 526.32, 444.44]);
}

#[test]
fn xyz_cmfs_plot_the_1931_table_and_the_chosen_observer() {
    let only = cmfs::xyz_data(Observer::cie1931_2());
    assert_eq!(only.observers.len(), 1);
    let table = csv(&shared("cmfs/cie1931_2deg_xyz.csv"));
    let o = &only.observers[0];
    assert_eq!(o.wavelengths_nm.len(), table.len());
    for l in [400.0, 555.0, 600.0, 700.0] {
        let i = o.wavelengths_nm.iter().position(|&w| w == l).unwrap();
        let r = row(&table, l);
        assert!(
            (o.xyz_bar[i] - glam::DVec3::new(r[1], r[2], r[3]))
                .abs()
                .max_element()
                < 1e-12
        );
    }
    let both = cmfs::xyz_data(Observer::by_name("cie1964-10").unwrap());
    assert_eq!(both.observers.len(), 2);
    let ten = csv(&shared("cmfs/cie1964_10deg_xyz.csv"));
    let o = &both.observers[1];
    let i = o.wavelengths_nm.iter().position(|&w| w == 600.0).unwrap();
    assert!((o.xyz_bar[i].x - row(&ten, 600.0)[1]).abs() < 1e-12);
}

#[test]
fn tone_curves_follow_their_closed_forms() {
    let d = tone::curves_data();
    assert_eq!(d.curves.len(), 13, "every operator but the `none` alias");
    let at = |name: &str, x: f64| {
        let c = d.curve(name).unwrap();
        let i = d
            .scene_values
            .iter()
            .position(|&s| (s - x).abs() < 1e-12 * x.max(1.0))
            .unwrap_or_else(|| panic!("{x} not on the grid"));
        c.display_values[i]
    };
    // Reinhard et al. 2002 eq. 3: L/(1+L); 1 → 0.5.
    assert!((at("reinhard", 1.0) - 0.5).abs() < 1e-9);
    assert!((at("reinhard", 10.0) - 10.0 / 11.0).abs() < 1e-9);
    assert!((d.curve("reinhard").unwrap().at_middle_grey - 0.18 / 1.18).abs() < 1e-9);
    // Clip: identity below the peak, 1 above.
    assert!((at("clip", 0.1) - 0.1).abs() < 1e-9);
    assert!((at("clip", 10.0) - 1.0).abs() < 1e-9);
    // Narkowicz 2015: x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14).
    let nark = |x: f64| x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
    assert!((d.curve("aces-narkowicz").unwrap().at_middle_grey - nark(0.18)).abs() < 1e-9);
    // Hable 2010 with exposure bias 2 and W = 11.2.
    let f = |x: f64| ((x * (0.15 * x + 0.05) + 0.004) / (x * (0.15 * x + 0.5) + 0.06)) - 0.02 / 0.3;
    let hable = f(2.0 * 0.18) / f(11.2);
    assert!((d.curve("hable2010").unwrap().at_middle_grey - hable).abs() < 1e-9);
    // Every curve starts at 0, never decreases, and stays within the SDR peak.
    for c in &d.curves {
        assert!(c.display_values[0] < 0.02, "{}", c.name);
        for w in c.display_values.windows(2) {
            assert!(w[1] >= w[0] - 1e-9, "{} decreases", c.name);
        }
        assert!(
            c.display_values
                .iter()
                .all(|&v| (0.0..=1.0 + 1e-9).contains(&v)),
            "{}",
            c.name
        );
    }
}

#[test]
fn laser_screen_fractions_match_the_spectra_headers() {
    // scenes/spectra/laser-screen.csv header (scenes/generate.py, 1 nm sums): 0.8255 under the
    // laser projector, 0.1465 under D65.
    let d = spds::laser_screen_data(Some(&spectra_dir())).unwrap();
    assert!(
        (d.reflected_laser - 0.8255).abs() < 2e-3,
        "{}",
        d.reflected_laser
    );
    assert!(
        (d.reflected_d65 - 0.1465).abs() < 2e-3,
        "{}",
        d.reflected_d65
    );
    assert!(d.reflected_laser / d.reflected_d65 > 3.0);
    let peak = |s: &spds::Samples| s.iter().map(|p| p.1).fold(0.0, f64::max);
    assert!((peak(&d.laser_projector) - 1.0).abs() < 1e-12);
}

#[test]
fn spds_show_the_green_line_the_projector_and_d65() {
    let d = spds::data(Some(&spectra_dir())).unwrap();
    let argmax = |s: &spds::Samples| {
        s.iter()
            .fold((0.0, f64::MIN), |b, &p| if p.1 > b.1 { p } else { b })
            .0
    };
    assert!((argmax(&d.green_laser) - 532.0).abs() <= 1.0);
    assert!(d
        .green_laser
        .iter()
        .all(|&(l, v)| v == 0.0 || (l - 532.0).abs() <= 15.0));
    // D65 relative to its peak, against the CIE table (peak 117.812 at 460 nm).
    let table = csv(&shared("illuminants/cie_d65.csv"));
    let peak = table
        .iter()
        .filter(|r| r[0] >= 360.0)
        .map(|r| r[1])
        .fold(0.0, f64::max);
    for (l, v) in d.d65.iter().filter(|p| p.0 % 50.0 == 0.0) {
        assert!((v - row(&table, *l)[1] / peak).abs() < 1e-6, "{l}");
    }
}

#[test]
fn banana_chromaticity_is_its_csv_under_d65() {
    let d = spds::banana_data(Some(&spectra_dir())).unwrap();
    // Integrate the CSVs here: 1 nm, linear interpolation, end values held, CIE 1931 2°.
    let banana = csv(&spectra_dir().join("banana.csv"));
    let d65 = csv(&shared("illuminants/cie_d65.csv"));
    let cmf = csv(&shared("cmfs/cie1931_2deg_xyz.csv"));
    let interp = |t: &[Vec<f64>], l: f64| {
        if l <= t[0][0] {
            return t[0][1];
        }
        for w in t.windows(2) {
            if l <= w[1][0] {
                let f = (l - w[0][0]) / (w[1][0] - w[0][0]);
                return w[0][1] + f * (w[1][1] - w[0][1]);
            }
        }
        t[t.len() - 1][1]
    };
    let (mut x, mut y, mut z) = (0.0, 0.0, 0.0);
    for r in &cmf {
        let w = interp(&banana, r[0]) * interp(&d65, r[0]);
        x += w * r[1];
        y += w * r[2];
        z += w * r[3];
    }
    let s = x + y + z;
    assert!(
        (d.xy_d65.0 - x / s).abs() < 2e-4 && (d.xy_d65.1 - y / s).abs() < 2e-4,
        "{:?}",
        d.xy_d65
    );
    assert_eq!(d.reflectance.len(), banana.len());
}

#[test]
fn missing_spectra_name_the_file_and_folder() {
    let e = spds::banana_data(Some(Path::new("/nonexistent/spectra"))).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("banana.csv") && msg.contains("/nonexistent/spectra"),
        "{msg}"
    );
}

/// Without `--spectra` the figures draw the built-in copies of `scenes/spectra/`, so
/// `unweave figure all` works from any directory; they are the repository's files.
#[test]
fn built_in_spectra_are_the_repository_files() {
    let dir = spectra_dir();
    let (a, b) = (spds::data(None).unwrap(), spds::data(Some(&dir)).unwrap());
    assert_eq!(a.laser_projector, b.laser_projector);
    assert_eq!(a.green_laser, b.green_laser);
    let (a, b) = (
        spds::laser_screen_data(None).unwrap(),
        spds::laser_screen_data(Some(&dir)).unwrap(),
    );
    assert_eq!(a.reflected_laser, b.reflected_laser);
    assert_eq!(a.reflected_d65, b.reflected_d65);
    let (a, b) = (
        spds::banana_data(None).unwrap(),
        spds::banana_data(Some(&dir)).unwrap(),
    );
    assert_eq!(a.reflectance, b.reflectance);
    assert_eq!(a.xy_d65, b.xy_d65);
}
