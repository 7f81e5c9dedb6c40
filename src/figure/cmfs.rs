//! `rgb-cmfs` (Fig. 8.5) and `xyz-cmfs` (Fig. 8.6): colour-matching functions.
//!
//! r̄ḡb̄: Stiles & Burch (1955) 2° pilot data, 390–730 nm at 5 nm, primaries 645.16, 526.32 and
//! 444.44 nm ([`crate::color::observer::stiles_burch_1955`]); r̄ is negative between the
//! blue and green primaries, the reason CIE 1931 moved to the all-positive x̄ȳz̄.
//! x̄ȳz̄: the CIE 1931 2° standard observer (CIE 015:2018 Table T.4, 1 nm) and, dashed, the
//! observer chosen with `--observer` ([`crate::color::Observer`]).

use glam::DVec3;

use super::draw::{Curve, Drawing, LegendAt, LinePlot};
use crate::color::observer::stiles_burch_1955;
use crate::color::Observer;

/// The r̄ḡb̄ series as plotted.
#[derive(Debug, Clone, PartialEq)]
pub struct RgbCmfsData {
    /// Sample wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// r̄, ḡ, b̄ per wavelength.
    pub rgb_bar: Vec<DVec3>,
    /// Wavelengths of the three matching primaries, nm.
    pub primaries_nm: [f64; 3],
}

/// Stiles & Burch 1955 r̄ḡb̄ from the library, unresampled.
#[must_use]
pub fn rgb_data() -> RgbCmfsData {
    let t = stiles_burch_1955();
    RgbCmfsData {
        wavelengths_nm: t.wavelengths_nm.clone(),
        rgb_bar: t.rgb_bar.clone(),
        primaries_nm: t.primaries_nm,
    }
}

pub(crate) const RED: [u8; 3] = [214, 39, 40];
pub(crate) const GREEN: [u8; 3] = [44, 160, 44];
pub(crate) const BLUE: [u8; 3] = [31, 119, 180];
pub(crate) const GREY: [u8; 3] = [100, 100, 100];

fn series(lambda: &[f64], values: &[DVec3], k: usize) -> Vec<(f64, f64)> {
    lambda.iter().zip(values).map(|(&l, v)| (l, v[k])).collect()
}

/// The `rgb-cmfs` plot.
#[must_use]
pub fn rgb_drawing(d: &RgbCmfsData) -> Drawing {
    let lo = d
        .rgb_bar
        .iter()
        .map(|v| v.min_element())
        .fold(0.0, f64::min);
    let hi = d
        .rgb_bar
        .iter()
        .map(|v| v.max_element())
        .fold(0.0, f64::max);
    let pad = 0.06 * (hi - lo);
    let mut plot = LinePlot::new(
        "Stiles & Burch (1955) 2° colour-matching functions",
        "wavelength λ (nm)",
        "tristimulus value (relative)",
        (380.0, 740.0),
        (lo - pad, hi + pad),
    );
    let names = ["r̄(λ)", "ḡ(λ)", "b̄(λ)"];
    for (k, color) in [RED, GREEN, BLUE].into_iter().enumerate() {
        plot.curves.push(Curve::new(
            names[k],
            series(&d.wavelengths_nm, &d.rgb_bar, k),
            color,
        ));
    }
    plot.curves
        .push(Curve::new("", vec![(380.0, 0.0), (740.0, 0.0)], GREY).width(1));
    for (k, l) in d.primaries_nm.iter().enumerate() {
        plot.vlines
            .push((*l, format!(" {} {l} nm", ["R", "G", "B"][k])));
    }
    plot.notes
        .push("negative lobe of r̄: colours no positive mix of R, G, B matches".into());
    plot.legend = LegendAt::MiddleRight;
    Drawing::Plot(plot)
}

/// One observer's x̄ȳz̄ as plotted.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverCurves {
    /// Canonical observer name.
    pub name: String,
    /// Description with source.
    pub description: String,
    /// Wavelengths, nm (1 nm steps over the observer's table).
    pub wavelengths_nm: Vec<f64>,
    /// x̄ȳz̄ per wavelength.
    pub xyz_bar: Vec<DVec3>,
}

/// The x̄ȳz̄ series: CIE 1931 2° first, then `observer` if it is another one.
#[derive(Debug, Clone, PartialEq)]
pub struct XyzCmfsData {
    /// The observers drawn.
    pub observers: Vec<ObserverCurves>,
}

fn observer_curves(o: &Observer) -> ObserverCurves {
    let (wavelengths_nm, xyz_bar) = o.samples().unzip();
    ObserverCurves {
        name: o.name().to_owned(),
        description: o.description().to_owned(),
        wavelengths_nm,
        xyz_bar,
    }
}

/// CIE 1931 2° x̄ȳz̄ and, when different, `observer`'s.
#[must_use]
pub fn xyz_data(observer: &Observer) -> XyzCmfsData {
    let base = Observer::cie1931_2();
    let mut observers = vec![observer_curves(base)];
    if observer.name() != base.name() {
        observers.push(observer_curves(observer));
    }
    XyzCmfsData { observers }
}

/// The `xyz-cmfs` plot.
#[must_use]
pub fn xyz_drawing(d: &XyzCmfsData) -> Drawing {
    let hi = d
        .observers
        .iter()
        .flat_map(|o| o.xyz_bar.iter().map(|v| v.max_element()))
        .fold(0.0, f64::max);
    let title = match d.observers.as_slice() {
        [one] => format!("CIE colour-matching functions: {}", one.name),
        [a, b, ..] => format!(
            "CIE colour-matching functions: {} (solid), {} (dashed)",
            a.name, b.name
        ),
        [] => "CIE colour-matching functions".to_owned(),
    };
    let mut plot = LinePlot::new(
        title,
        "wavelength λ (nm)",
        "tristimulus value",
        (360.0, 830.0),
        (0.0, hi * 1.06),
    );
    for (i, o) in d.observers.iter().enumerate() {
        for (k, (bar, color)) in [("x̄", RED), ("ȳ", GREEN), ("z̄", BLUE)]
            .into_iter()
            .enumerate()
        {
            let label = if d.observers.len() > 1 {
                format!("{bar}(λ) {}", o.name)
            } else {
                format!("{bar}(λ)")
            };
            let c = Curve::new(label, series(&o.wavelengths_nm, &o.xyz_bar, k), color);
            plot.curves.push(if i > 0 { c.dashed() } else { c });
        }
    }
    Drawing::Plot(plot)
}
