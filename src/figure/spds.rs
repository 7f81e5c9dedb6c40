//! `spds` (Fig. 8.3), `laser-screen` (Fig. 8.10) and `banana` (Fig. 8.11): spectral power
//! distributions and reflectances.
//!
//! D65 is the CIE table (CIE 015:2018 Table T.1, built in); the RGB laser projector, the
//! narrow-band laser screen and the banana are the chapter's scene spectra in
//! `scenes/spectra/` (`laser-projector.csv`, `laser-screen.csv`, `banana.csv`; their headers
//! say where each curve comes from), read with [`Spectrum::from_csv_file`]. The green laser is
//! the projector's 532 nm line on its own. SPDs are relative (each scaled to peak 1).
//!
//! The reflected fraction printed on `laser-screen` is luminance-weighted, the fraction of the
//! light's luminance the screen returns: `Y(ρ·S) / Y(S) = Σ ρ S ȳ / Σ S ȳ` with the CIE 1931 2°
//! ȳ at 1 nm over 360–830 nm ([`Observer::reflectance_to_xyz`], CIE 015:2018 eq. 7.4).

use std::path::Path;

use super::cmfs::{BLUE, GREEN, RED};
use super::draw::{Curve, Drawing, LegendAt, LinePlot};
use super::FigureError;
use crate::color::xyz::xyz_to_xy;
use crate::color::Observer;
use crate::spectrum::{Spectrum, LAMBDA_MAX_NM, LAMBDA_MIN_NM};

/// File name of the RGB laser projector SPD in the spectra folder.
pub const LASER_PROJECTOR_CSV: &str = "laser-projector.csv";
/// File name of the laser-screen reflectance.
pub const LASER_SCREEN_CSV: &str = "laser-screen.csv";
/// File name of the banana reflectance.
pub const BANANA_CSV: &str = "banana.csv";
/// Half-width of the window around 532 nm that isolates the projector's green line, nm.
pub const GREEN_LINE_HALF_WIDTH_NM: f64 = 15.0;

/// A sampled curve: (λ nm, value).
pub type Samples = Vec<(f64, f64)>;

/// The project's copies of the chapter's spectra (`scenes/spectra/`), built in so that the
/// figures draw from any directory.
const EMBEDDED: [(&str, &str); 3] = [
    (
        LASER_PROJECTOR_CSV,
        include_str!("../../scenes/spectra/laser-projector.csv"),
    ),
    (
        LASER_SCREEN_CSV,
        include_str!("../../scenes/spectra/laser-screen.csv"),
    ),
    (BANANA_CSV, include_str!("../../scenes/spectra/banana.csv")),
];

/// `file` from `dir`, or the built-in copy when `dir` is `None`.
fn load(dir: Option<&Path>, file: &str, what: &str) -> Result<Spectrum, FigureError> {
    let spectrum_error = |source| FigureError::Spectrum {
        what: what.to_owned(),
        source,
    };
    let Some(dir) = dir else {
        let (_, text) = EMBEDDED
            .iter()
            .find(|(name, _)| *name == file)
            .expect("every figure spectrum is built in");
        return Spectrum::from_csv_text(text, &format!("built-in {file}")).map_err(spectrum_error);
    };
    let path = dir.join(file);
    if !path.is_file() {
        return Err(FigureError::MissingSpectrum {
            what: what.to_owned(),
            file: file.to_owned(),
            dir: dir.to_path_buf(),
        });
    }
    Spectrum::from_csv_file(&path).map_err(spectrum_error)
}

fn builtin(name: &str) -> Result<Spectrum, FigureError> {
    Spectrum::from_reference(name, Path::new(".")).map_err(|source| FigureError::Spectrum {
        what: name.to_owned(),
        source,
    })
}

/// The spectrum's samples over 360–830 nm: the table's own knots when tabulated (so narrow
/// lines keep their shape), else every 1 nm.
#[must_use]
pub fn samples(s: &Spectrum) -> Samples {
    let (lo, hi) = (f64::from(LAMBDA_MIN_NM), f64::from(LAMBDA_MAX_NM));
    match s {
        Spectrum::Tabulated(t) => t
            .wavelengths_nm()
            .iter()
            .zip(t.values())
            .map(|(&l, &v)| (f64::from(l), f64::from(v)))
            .filter(|(l, _)| (lo..=hi).contains(l))
            .collect(),
        _ => (360..=830)
            .map(|l| (f64::from(l), f64::from(s.eval(l as f32))))
            .collect(),
    }
}

fn peak_normalised(s: Samples) -> Samples {
    let peak = s.iter().map(|p| p.1).fold(0.0, f64::max);
    if peak > 0.0 {
        s.into_iter().map(|(l, v)| (l, v / peak)).collect()
    } else {
        s
    }
}

/// The `spds` series, each scaled to peak 1.
#[derive(Debug, Clone, PartialEq)]
pub struct SpdsData {
    /// The projector's 532 nm line alone.
    pub green_laser: Samples,
    /// The RGB laser projector showing white.
    pub laser_projector: Samples,
    /// CIE D65.
    pub d65: Samples,
}

/// The `spds` data from the library's D65 and `dir`'s laser projector.
///
/// # Errors
/// [`FigureError::MissingSpectrum`] / [`FigureError::Spectrum`] for the projector CSV.
pub fn data(dir: Option<&Path>) -> Result<SpdsData, FigureError> {
    let laser = samples(&load(dir, LASER_PROJECTOR_CSV, "laser projector SPD")?);
    let green = laser
        .iter()
        .map(|&(l, v)| {
            let inside = (l - 532.0).abs() <= GREEN_LINE_HALF_WIDTH_NM;
            (l, if inside { v } else { 0.0 })
        })
        .collect();
    Ok(SpdsData {
        green_laser: peak_normalised(green),
        laser_projector: peak_normalised(laser),
        d65: peak_normalised(samples(&builtin("D65")?)),
    })
}

/// The `spds` plot.
#[must_use]
pub fn drawing(d: &SpdsData) -> Drawing {
    let mut plot = LinePlot::new(
        "Spectral power distributions",
        "wavelength λ (nm)",
        "relative spectral power (peak = 1)",
        (360.0, 830.0),
        (0.0, 1.1),
    );
    plot.curves.push(Curve::new(
        "RGB laser projector showing white (465/532/639 nm)",
        d.laser_projector.clone(),
        RED,
    ));
    plot.curves
        .push(Curve::new("green laser (532 nm line)", d.green_laser.clone(), GREEN).dashed());
    plot.curves.push(Curve::new("CIE D65", d.d65.clone(), BLUE));
    Drawing::Plot(plot)
}

/// The `laser-screen` series and the reflected fractions.
#[derive(Debug, Clone, PartialEq)]
pub struct LaserScreenData {
    /// Screen reflectance factor.
    pub screen: Samples,
    /// Laser projector SPD, peak 1.
    pub laser_projector: Samples,
    /// D65, peak 1.
    pub d65: Samples,
    /// Luminance-weighted fraction reflected under the laser projector.
    pub reflected_laser: f64,
    /// Luminance-weighted fraction reflected under D65.
    pub reflected_d65: f64,
}

/// Luminance-weighted reflected fraction `Y(ρ·S)/Y(S)` for the CIE 1931 2° observer.
#[must_use]
pub fn reflected_fraction(reflectance: &Spectrum, light: &Spectrum) -> f64 {
    Observer::cie1931_2()
        .reflectance_to_xyz(
            |l| f64::from(reflectance.eval(l as f32)),
            |l| f64::from(light.eval(l as f32)),
        )
        .y
        / 100.0
}

/// The `laser-screen` data from `dir`'s screen and projector CSVs and the built-in D65.
///
/// # Errors
/// [`FigureError::MissingSpectrum`] / [`FigureError::Spectrum`] for either CSV.
pub fn laser_screen_data(dir: Option<&Path>) -> Result<LaserScreenData, FigureError> {
    let screen = load(dir, LASER_SCREEN_CSV, "laser-screen reflectance")?;
    let laser = load(dir, LASER_PROJECTOR_CSV, "laser projector SPD")?;
    let d65 = builtin("D65")?;
    Ok(LaserScreenData {
        screen: samples(&screen),
        laser_projector: peak_normalised(samples(&laser)),
        d65: peak_normalised(samples(&d65)),
        reflected_laser: reflected_fraction(&screen, &laser),
        reflected_d65: reflected_fraction(&screen, &d65),
    })
}

/// The `laser-screen` plots: reflectance above the two SPDs.
#[must_use]
pub fn laser_screen_drawing(d: &LaserScreenData) -> Drawing {
    let mut top = LinePlot::new(
        "Narrow-band laser projection screen",
        "wavelength λ (nm)",
        "reflectance factor",
        (360.0, 830.0),
        (0.0, 1.0),
    );
    top.curves.push(Curve::new(
        "screen reflectance",
        d.screen.clone(),
        [0, 0, 0],
    ));
    top.notes = vec![
        format!(
            "reflects {:.1} % of the laser projector's luminance",
            100.0 * d.reflected_laser
        ),
        format!(
            "reflects {:.1} % of D65's luminance",
            100.0 * d.reflected_d65
        ),
    ];
    let mut bottom = LinePlot::new(
        "Light sources with the same white (D65 chromaticity)",
        "wavelength λ (nm)",
        "relative spectral power (peak = 1)",
        (360.0, 830.0),
        (0.0, 1.1),
    );
    bottom.curves.push(Curve::new(
        "RGB laser projector",
        d.laser_projector.clone(),
        RED,
    ));
    bottom
        .curves
        .push(Curve::new("CIE D65", d.d65.clone(), BLUE));
    Drawing::Stack(vec![top, bottom])
}

/// The `banana` series.
#[derive(Debug, Clone, PartialEq)]
pub struct BananaData {
    /// Reflectance factor at the CSV's wavelengths.
    pub reflectance: Samples,
    /// CIE 1931 xy under D65.
    pub xy_d65: (f64, f64),
    /// Luminance factor Y under D65 (perfect diffuser 100).
    pub y_d65: f64,
}

/// The `banana` data from `dir`'s `banana.csv`.
///
/// # Errors
/// [`FigureError::MissingSpectrum`] / [`FigureError::Spectrum`] for the CSV.
pub fn banana_data(dir: Option<&Path>) -> Result<BananaData, FigureError> {
    let banana = load(dir, BANANA_CSV, "banana reflectance")?;
    let d65 = builtin("D65")?;
    let xyz = Observer::cie1931_2().reflectance_to_xyz(
        |l| f64::from(banana.eval(l as f32)),
        |l| f64::from(d65.eval(l as f32)),
    );
    let xy = xyz_to_xy(xyz);
    Ok(BananaData {
        reflectance: samples(&banana),
        xy_d65: (xy.x, xy.y),
        y_d65: xyz.y,
    })
}

/// The `banana` plot.
#[must_use]
pub fn banana_drawing(d: &BananaData) -> Drawing {
    let lo = d.reflectance.first().map_or(400.0, |p| p.0);
    let hi = d.reflectance.last().map_or(700.0, |p| p.0);
    let mut plot = LinePlot::new(
        "Banana reflectance (PMC chart 'Banana' patch, Luo 2024)",
        "wavelength λ (nm)",
        "reflectance factor",
        (lo.min(380.0), hi.max(730.0)),
        (0.0, 1.0),
    );
    plot.curves
        .push(Curve::new("banana", d.reflectance.clone(), [200, 160, 0]).width(3));
    plot.notes = vec![
        format!(
            "under D65 (CIE 1931 2°): x = {:.4}, y = {:.4}, Y = {:.1}",
            d.xy_d65.0, d.xy_d65.1, d.y_d65
        ),
        format!("measured {lo:.0}–{hi:.0} nm; a printed patch, see scenes/spectra/banana.csv"),
    ];
    plot.legend = LegendAt::LowerRight;
    Drawing::Plot(plot)
}
