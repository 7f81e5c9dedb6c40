//! `chromaticity` (Fig. 8.8) and `dominant-wavelength`: the CIE 1931 xy chromaticity diagram.
//!
//! The spectral locus is the chromaticity of each 1 nm sample of the observer's x̄ȳz̄
//! (CIE 015:2018 §7.3, x = X/(X+Y+Z), y = Y/(X+Y+Z)), closed by the line of purples between the
//! ends of its convex hull ([`crate::color::spectral_locus`]). The inside is filled with the colour of each chromaticity on an sRGB display:
//! xy at Y = 1 → linear sRGB (IEC 61966-2-1 matrix derived from the primaries), negative
//! components removed by the display module's luminance-preserving `desaturate` gamut map, scaled
//! so the largest channel is 1, sRGB-encoded. The sRGB triangle and D65 (0.3127, 0.3290) are
//! drawn over it.
//!
//! `dominant-wavelength` draws, for two ColorChecker patches under D65 (N. Ohta reflectances),
//! the construction of CIE 015:2018 §9.1: the ray from the white through the stimulus to the
//! boundary gives the dominant wavelength λ_d (or, for a purple, the complementary λ_c of the
//! opposite ray) and the excitation purity p_e = |xy − xy_n| / |xy_b − xy_n|, computed by
//! [`crate::color::dominant_wavelength`].

use std::path::Path;

use glam::{DVec2, DVec3};

use super::cmfs::{BLUE, RED};
use super::draw::{Curve, Drawing, Fill, Label, LegendAt, LinePlot, Marker};
use super::FigureError;
use crate::color::xyz::{xy_to_xyz, xyz_to_xy};
use crate::color::{dominant_wavelength, spectral_locus, DominantWavelength, Observer, RgbSpace};
use crate::display::transfer::srgb_encode;
use crate::display::GamutMap;
use crate::spectrum::Spectrum;

/// Wavelengths labelled on the locus, nm.
pub const LABELLED_NM: [f64; 17] = [
    460.0, 470.0, 480.0, 490.0, 500.0, 510.0, 520.0, 530.0, 540.0, 550.0, 560.0, 570.0, 580.0,
    590.0, 600.0, 620.0, 700.0,
];

/// The xy diagram's series.
#[derive(Debug, Clone, PartialEq)]
pub struct ChromaticityData {
    /// Observer name.
    pub observer: String,
    /// The spectral locus, (λ nm, xy).
    pub locus: Vec<(f64, DVec2)>,
    /// Labelled locus points, (λ nm, xy), at [`LABELLED_NM`].
    pub labelled: Vec<(f64, DVec2)>,
    /// The line of purples: the locus's two ends (the ends of its convex hull).
    pub purple_line: [DVec2; 2],
    /// sRGB primaries R, G, B.
    pub srgb_primaries: [DVec2; 3],
    /// D65 as the sRGB white.
    pub white: DVec2,
}

/// The xy diagram's data for `observer`.
#[must_use]
pub fn data(observer: &Observer) -> ChromaticityData {
    let locus = spectral_locus(observer);
    let labelled = LABELLED_NM
        .iter()
        .map(|&l| (l, xyz_to_xy(observer.xyz_bar(l))))
        .collect();
    let srgb = RgbSpace::srgb();
    ChromaticityData {
        observer: observer.name().to_owned(),
        purple_line: [locus[0].1, locus[locus.len() - 1].1],
        locus,
        labelled,
        srgb_primaries: srgb.primaries_xy,
        white: srgb.white_xy,
    }
}

/// The fill colour of chromaticity `xy` as 8-bit sRGB (see the module docs).
#[must_use]
pub fn display_colour(xy: DVec2) -> [u8; 3] {
    let srgb = RgbSpace::srgb();
    if xy.y <= 1e-6 {
        return [0, 0, 0];
    }
    let linear = srgb.xyz_to_rgb * xy_to_xyz(xy, 1.0);
    let mapped = GamutMap::Desaturate.map(linear, srgb.luminance_coefficients(), f64::INFINITY);
    let peak = mapped.max_element();
    if peak <= 0.0 || !peak.is_finite() {
        return [0, 0, 0];
    }
    let c = mapped / peak;
    [c.x, c.y, c.z].map(|v| (srgb_encode(v.clamp(0.0, 1.0)) * 255.0).round() as u8)
}

fn xy_identity(p: (f64, f64)) -> DVec2 {
    DVec2::new(p.0, p.1)
}

fn pt(v: DVec2) -> (f64, f64) {
    (v.x, v.y)
}

/// A diagram skeleton: filled locus, locus outline, purple line, wavelength ticks and labels.
pub(crate) fn diagram_base(
    title: String,
    axes: (&str, &str),
    range: ((f64, f64), (f64, f64)),
    locus: &[(f64, DVec2)],
    labelled: &[(f64, DVec2)],
    white: DVec2,
    to_xy: fn((f64, f64)) -> DVec2,
) -> LinePlot {
    let mut plot = LinePlot::new(title, axes.0, axes.1, range.0, range.1);
    plot.fill = Some(Fill {
        polygon: locus.iter().map(|(_, p)| pt(*p)).collect(),
        to_xy,
        colour: display_colour,
    });
    plot.curves.push(Curve::new(
        "spectral locus",
        locus.iter().map(|(_, p)| pt(*p)).collect(),
        [0, 0, 0],
    ));
    let (first, last) = (locus[0].1, locus[locus.len() - 1].1);
    plot.curves
        .push(Curve::new("line of purples", vec![pt(first), pt(last)], [120, 40, 140]).dashed());
    let span = (range.0 .1 - range.0 .0).max(range.1 .1 - range.1 .0);
    for &(l, p) in labelled {
        let dir = (p - white).normalize_or_zero();
        let tick_end = p + dir * 0.012 * span;
        plot.curves
            .push(Curve::new("", vec![pt(p), pt(tick_end)], [0, 0, 0]).width(1));
        plot.labels.push(Label {
            at: pt(p + dir * 0.04 * span),
            text: format!("{l:.0}"),
            size: 13,
        });
    }
    plot
}

/// The `chromaticity` plot.
#[must_use]
pub fn drawing(d: &ChromaticityData) -> Drawing {
    let mut plot = diagram_base(
        format!(
            "CIE 1931 xy chromaticity diagram ({}; locus in nm)",
            d.observer
        ),
        ("x", "y"),
        ((0.0, 0.8), (0.0, 0.9)),
        &d.locus,
        &d.labelled,
        d.white,
        xy_identity,
    );
    let tri = d.srgb_primaries;
    plot.curves.push(Curve::new(
        "sRGB gamut (IEC 61966-2-1)",
        vec![pt(tri[0]), pt(tri[1]), pt(tri[2]), pt(tri[0])],
        [0, 0, 0],
    ));
    plot.markers.push(Marker {
        at: pt(d.white),
        label: "D65".into(),
        color: [255, 255, 255],
        offset_px: (8, -10),
    });
    plot.legend = LegendAt::UpperRight;
    Drawing::Plot(plot)
}

/// One stimulus of the `dominant-wavelength` figure.
#[derive(Debug, Clone, PartialEq)]
pub struct DominantCase {
    /// What it is, e.g. `colorchecker:orange under D65`.
    pub name: String,
    /// Its chromaticity.
    pub xy: DVec2,
    /// Dominant wavelength, purities and the boundary point.
    pub result: DominantWavelength,
    /// Where the opposite ray from the white meets the boundary (λ_c's locus point for a purple).
    pub opposite_xy: DVec2,
}

/// The `dominant-wavelength` series.
#[derive(Debug, Clone, PartialEq)]
pub struct DominantData {
    /// The xy diagram underneath.
    pub diagram: ChromaticityData,
    /// The white point (D65).
    pub white: DVec2,
    /// The stimuli.
    pub cases: Vec<DominantCase>,
}

/// The dominant-wavelength construction for `xy` against `white`.
///
/// # Errors
/// [`FigureError::Render`] when `xy` is the white or the white lies outside the locus.
pub fn dominant_case(
    observer: &Observer,
    name: &str,
    xy: DVec2,
    white: DVec2,
) -> Result<DominantCase, FigureError> {
    let result = dominant_wavelength(observer, xy, white)
        .map_err(|e| FigureError::Render(format!("{name}: {e}")))?;
    // The opposite boundary point is the boundary point of the reflected stimulus.
    let opposite = dominant_wavelength(observer, white - (xy - white), white)
        .map_err(|e| FigureError::Render(format!("{name}: {e}")))?;
    Ok(DominantCase {
        name: name.to_owned(),
        xy,
        result,
        opposite_xy: opposite.boundary_xy,
    })
}

/// The chromaticity of built-in reflectance `patch` under D65 for `observer`.
///
/// # Errors
/// [`FigureError::Spectrum`] if the built-in is missing.
pub fn patch_xy(observer: &Observer, patch: &str) -> Result<DVec2, FigureError> {
    let get = |name: &str| {
        Spectrum::from_reference(name, Path::new(".")).map_err(|source| FigureError::Spectrum {
            what: name.to_owned(),
            source,
        })
    };
    let (r, d65) = (get(patch)?, get("D65")?);
    let xyz: DVec3 = observer.reflectance_to_xyz(
        |l| f64::from(r.eval(l as f32)),
        |l| f64::from(d65.eval(l as f32)),
    );
    Ok(xyz_to_xy(xyz))
}

/// Two ColorChecker patches under D65: orange (has a dominant wavelength) and magenta (a purple:
/// complementary wavelength), against the D65 white.
///
/// # Errors
/// As [`dominant_case`] and [`patch_xy`].
pub fn dominant_data(observer: &Observer) -> Result<DominantData, FigureError> {
    let white = RgbSpace::srgb().white_xy;
    let mut cases = Vec::new();
    for patch in ["colorchecker:orange", "colorchecker:magenta"] {
        let xy = patch_xy(observer, patch)?;
        cases.push(dominant_case(
            observer,
            &format!("{} under D65", patch.trim_start_matches("colorchecker:")),
            xy,
            white,
        )?);
    }
    Ok(DominantData {
        diagram: data(observer),
        white,
        cases,
    })
}

/// The `dominant-wavelength` plot.
#[must_use]
pub fn dominant_drawing(d: &DominantData) -> Drawing {
    let mut plot = diagram_base(
        format!(
            "Dominant wavelength and excitation purity ({}; locus in nm)",
            d.diagram.observer
        ),
        ("x", "y"),
        ((0.0, 0.8), (0.0, 0.9)),
        &d.diagram.locus,
        &d.diagram.labelled,
        d.white,
        xy_identity,
    );
    for (i, c) in d.cases.iter().enumerate() {
        let r = &c.result;
        let color = if i == 0 { RED } else { BLUE };
        if r.is_purple {
            plot.curves.push(Curve::new(
                format!(
                    "{}: purple, λc = {:.1} nm (λd written −{:.1}), pe = {:.3}",
                    c.name, -r.wavelength_nm, -r.wavelength_nm, r.excitation_purity
                ),
                vec![pt(d.white), pt(r.boundary_xy)],
                color,
            ));
            plot.curves
                .push(Curve::new("", vec![pt(d.white), pt(c.opposite_xy)], color).dashed());
            plot.markers.push(Marker {
                at: pt(c.opposite_xy),
                label: format!("λc {:.1} nm", -r.wavelength_nm),
                color,
                offset_px: (10, 0),
            });
            plot.markers.push(Marker {
                at: pt(r.boundary_xy),
                label: "on the line of purples".into(),
                color,
                offset_px: (10, 8),
            });
        } else {
            plot.curves.push(Curve::new(
                format!(
                    "{}: λd = {:.1} nm, pe = {:.3}",
                    c.name, r.wavelength_nm, r.excitation_purity
                ),
                vec![pt(d.white), pt(r.boundary_xy)],
                color,
            ));
            plot.curves.push(
                Curve::new("", vec![pt(d.white), pt(c.opposite_xy)], color)
                    .dashed()
                    .width(1),
            );
            plot.markers.push(Marker {
                at: pt(r.boundary_xy),
                label: format!("λd {:.1} nm", r.wavelength_nm),
                color,
                offset_px: (12, -16),
            });
        }
        plot.markers.push(Marker {
            at: pt(c.xy),
            label: c.name.split(' ').next().unwrap_or("").to_owned(),
            color,
            offset_px: (10, 10),
        });
    }
    plot.markers.push(Marker {
        at: pt(d.white),
        label: "D65".into(),
        color: [255, 255, 255],
        offset_px: (-40, -12),
    });
    plot.notes = vec![
        "white: D65 (0.3127, 0.3290); patches: ColorChecker (N. Ohta) under D65".into(),
        "pe = |xy − white| / |boundary − white| (CIE 015:2018 §9.1)".into(),
        "dashed: the opposite ray (complementary wavelength)".into(),
    ];
    plot.notes_at = LegendAt::LowerRight;
    plot.legend = LegendAt::UpperRight;
    Drawing::Plot(plot)
}
