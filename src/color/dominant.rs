//! Dominant wavelength, complementary wavelength, excitation purity and colorimetric purity
//! of a chromaticity relative to a white point (CIE 015:2018 §9.1–9.2).
//!
//! The ray from the white `xy_n` through the stimulus `xy` is intersected with the boundary of
//! the observer's chromaticity diagram: the spectral locus (the 1 nm samples joined by straight
//! segments) closed by the line of purples. If the ray meets the locus, the dominant wavelength
//! λ_d is the wavelength at the intersection, interpolated linearly along that segment. If it
//! meets the line of purples, the stimulus has no dominant wavelength and CIE writes the
//! complementary wavelength λ_c (the opposite ray's intersection) with a minus sign;
//! [`DominantWavelength::wavelength_nm`] follows that convention.
//!
//! The line of purples joins the two ends of the locus's **convex hull**, not the table's first
//! and last samples: the CIE 1964 10° locus turns back on itself after its reddest point
//! (701 nm, x = 0.7204) and ends at 830 nm at x = 0.7115, so a chord from 830 nm to the violet
//! end would cut through colours that are mixtures of white and 650–701 nm light (the CIE 2015
//! observers do the same). The samples beyond the hull's ends are dropped, and where the ray
//! meets the remaining polyline more than once (a table wiggle) the farthest point — the
//! diagram's outer boundary — is used; at a tie the shorter wavelength wins.
//!
//! Excitation purity p_e = |xy − xy_n| / |xy_b − xy_n| with xy_b the boundary point (on the
//! locus or the purple line); colorimetric purity p_c = p_e · y_b / y (§9.2, eq. 9.3).
//!
//! colour-science snaps λ to the nearest 1 nm locus sample; here λ is the interpolated value,
//! which rounds to the same integer except at a tie. colour-science (0.4.7) also closes the
//! diagram between the table's first and last samples, so for the CIE 1964 and 2015 observers
//! its purple line is the chord this module avoids (`tools/colour_check.py` compares with the
//! convex hull instead).

use glam::DVec2;

use super::xyz::xyz_to_xy;
use super::{ColorError, Observer};

/// Result of [`dominant_wavelength`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DominantWavelength {
    /// λ_d in nm, or −λ_c for a purple stimulus (CIE convention).
    pub wavelength_nm: f64,
    /// Complementary wavelength in nm (the opposite ray's boundary), negative if that ray meets
    /// the line of purples (then it is minus the dominant wavelength, as colour-science gives it).
    pub complementary_wavelength_nm: f64,
    /// True when the stimulus lies toward the line of purples (λ_d does not exist).
    pub is_purple: bool,
    /// Where the ray from the white through the stimulus meets the boundary.
    pub boundary_xy: DVec2,
    /// Excitation purity p_e, 0 at the white, 1 on the boundary.
    pub excitation_purity: f64,
    /// Colorimetric purity p_c = p_e · y_b / y.
    pub colorimetric_purity: f64,
}

/// Where a ray meets the boundary: the point, and the wavelength if it is on the locus.
struct Hit {
    xy: DVec2,
    wavelength_nm: Option<f64>,
}

fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Farthest intersection of the ray `origin + t·dir` (t > 0) with the diagram's boundary
/// (ties within 10⁻⁹ relative keep the earlier segment, i.e. the shorter wavelength).
fn boundary_hit(locus: &[(f64, DVec2)], origin: DVec2, dir: DVec2) -> Option<Hit> {
    let mut best: Option<(f64, Hit)> = None;
    let n = locus.len();
    for i in 0..n {
        // Segment i joins sample i to i+1; the last one (n−1 → 0) is the line of purples.
        let (l0, p0) = locus[i];
        let (l1, p1) = locus[(i + 1) % n];
        let e = p1 - p0;
        let denom = cross(dir, e);
        if denom.abs() < 1e-300 {
            continue;
        }
        let w = p0 - origin;
        let t = cross(w, e) / denom;
        let s = cross(w, dir) / denom;
        let farther = best.as_ref().is_none_or(|(bt, _)| t > *bt * (1.0 + 1e-9));
        if t > 0.0 && (0.0..=1.0).contains(&s) && farther {
            let wavelength_nm = (i + 1 < n).then_some(l0 + s * (l1 - l0));
            best = Some((
                t,
                Hit {
                    xy: p0 + s * e,
                    wavelength_nm,
                },
            ));
        }
    }
    best.map(|(_, h)| h)
}

/// The observer's spectral locus in xy, (λ in nm, xy) at each 1 nm sample, as the boundary of
/// the chromaticity diagram: without the degenerate samples where x̄ȳz̄ sum to 0, without repeated
/// points, and cut at the ends of the line of purples (the edge of the locus's convex hull that
/// closes the diagram), so that a locus that turns back on itself beyond them (the CIE 1964 10°
/// one after about 701 nm, the CIE 2015 ones before 410 nm) is not part of the boundary.
#[must_use]
pub fn spectral_locus(observer: &Observer) -> Vec<(f64, DVec2)> {
    let mut locus: Vec<(f64, DVec2)> = Vec::new();
    for (lambda_nm, bar) in observer.samples() {
        if bar.element_sum() <= 0.0 {
            continue;
        }
        let xy = xyz_to_xy(bar);
        if locus.last().is_some_and(|(_, p)| p.distance(xy) < 1e-12) {
            continue;
        }
        locus.push((lambda_nm, xy));
    }
    let (first, last) = purple_line_ends(&locus);
    locus.truncate(last + 1);
    locus.drain(..first);
    locus
}

/// Indices of the ends of the line of purples: the two locus points joined by the edge of the
/// locus's convex hull that closes the diagram, so that every sample lies on the inner side of
/// it (on or above the chord, as seen going from the red end to the violet end).
/// Found by alternating gift-wrapping steps from each end until neither moves.
fn purple_line_ends(locus: &[(f64, DVec2)]) -> (usize, usize) {
    let (mut first, mut last) = (0, locus.len() - 1);
    for _ in 0..locus.len() {
        // The violet end fixed, the red end is the sample with the smallest turn clockwise.
        let violet = locus[first].1;
        let mut red = last;
        for (j, (_, p)) in locus.iter().enumerate() {
            if cross(locus[red].1 - violet, *p - violet) < 0.0 {
                red = j;
            }
        }
        // The red end fixed, the violet end is the sample with the smallest turn the other way.
        let red_xy = locus[red].1;
        let mut blue = first;
        for (j, (_, p)) in locus.iter().enumerate() {
            if cross(locus[blue].1 - red_xy, *p - red_xy) > 0.0 {
                blue = j;
            }
        }
        if (blue, red) == (first, last) {
            break;
        }
        (first, last) = (blue, red);
    }
    (first.min(last), first.max(last))
}

/// Dominant (or complementary) wavelength and purities of `xy` against the white `white_xy`,
/// using `observer`'s spectral locus.
///
/// # Errors
/// [`ColorError::AtWhitePoint`] when `xy` is the white point; [`ColorError::OutOfDomain`] when
/// the inputs are not finite or the ray misses the diagram (white outside the diagram).
pub fn dominant_wavelength(
    observer: &Observer,
    xy: DVec2,
    white_xy: DVec2,
) -> Result<DominantWavelength, ColorError> {
    if !xy.is_finite() || !white_xy.is_finite() {
        return Err(ColorError::OutOfDomain {
            what: "chromaticity",
            value: f64::NAN,
            expected: "finite x, y",
        });
    }
    let dir = xy - white_xy;
    if dir.length() < 1e-12 {
        return Err(ColorError::AtWhitePoint { x: xy.x, y: xy.y });
    }
    let locus = spectral_locus(observer);
    let miss = || ColorError::OutOfDomain {
        what: "white point x",
        value: white_xy.x,
        expected: "a white inside the spectral locus",
    };
    let forward = boundary_hit(&locus, white_xy, dir).ok_or_else(miss)?;
    let backward = boundary_hit(&locus, white_xy, -dir).ok_or_else(miss)?;
    let excitation_purity = dir.length() / (forward.xy - white_xy).length();
    let colorimetric_purity = excitation_purity * forward.xy.y / xy.y;
    let (wavelength_nm, is_purple) = match forward.wavelength_nm {
        Some(l) => (l, false),
        None => (-backward.wavelength_nm.ok_or_else(miss)?, true),
    };
    let complementary_wavelength_nm = match backward.wavelength_nm {
        Some(l) => l,
        None => -wavelength_nm,
    };
    Ok(DominantWavelength {
        wavelength_nm,
        complementary_wavelength_nm,
        is_purple,
        boundary_xy: forward.xy,
        excitation_purity,
        colorimetric_purity,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monochromatic_stimulus_is_its_own_wavelength() {
        // A point on the locus has λ_d = its wavelength and p_e = p_c = 1 (CIE 015 §9.1).
        let o = Observer::cie1931_2();
        let white = DVec2::new(0.3127, 0.3290);
        for nm in [470.0, 520.0, 580.0, 600.5] {
            let xy = xyz_to_xy(o.xyz_bar(nm));
            let d = dominant_wavelength(o, xy, white).unwrap();
            assert!((d.wavelength_nm - nm).abs() < 0.05, "{nm}: {d:?}");
            assert!((d.excitation_purity - 1.0).abs() < 1e-3, "{d:?}");
            // For λ on the locus, p_c = p_e · y_b / y = 1.
            assert!((d.colorimetric_purity - 1.0).abs() < 1e-2, "{d:?}");
        }
        assert!(matches!(
            dominant_wavelength(o, white, white),
            Err(ColorError::AtWhitePoint { .. })
        ));
    }

    #[test]
    fn red_mixtures_are_not_purple_where_the_10_degree_locus_turns_back() {
        // The CIE 1964 10° table (CIE 015:2018 Table T.5) reaches its largest x at 701 nm
        // (0.7204) and ends at 830 nm at x = 0.7115. A stimulus half-way (in xy) between D65 and
        // the locus point at λ is, by the definition of CIE 015:2018 §9.1, a mixture of white
        // and λ: λ_d = λ, p_e = 0.5. A purple line from the 830 nm sample crosses these rays
        // before the locus and called them purple.
        let o = Observer::cie1964_10();
        let white = DVec2::new(0.3127, 0.3290);
        for nm in [650.0, 680.0, 690.0, 700.0] {
            let xy = white + 0.5 * (xyz_to_xy(o.xyz_bar(nm)) - white);
            let d = dominant_wavelength(o, xy, white).unwrap();
            assert!(!d.is_purple, "{nm}: {d:?}");
            assert!((d.wavelength_nm - nm).abs() < 1e-6, "{nm}: {d:?}");
            assert!((d.excitation_purity - 0.5).abs() < 1e-9, "{nm}: {d:?}");
        }
        // The convex hull of the 10° table's xy (computed with scipy.spatial.ConvexHull) closes
        // with the edge 360–701 nm, and that of the CIE 2015 2° table with 410–703 nm (its
        // violet end turns back too). A point on that edge is on the line of purples: half-way
        // to it from white, p_e = 0.5.
        for (o, violet_nm, red_nm) in [
            (Observer::cie1964_10(), 360.0, 701.0),
            (Observer::cie2015_2(), 410.0, 703.0),
        ] {
            let edge = 0.3 * xyz_to_xy(o.xyz_bar(violet_nm)) + 0.7 * xyz_to_xy(o.xyz_bar(red_nm));
            let d = dominant_wavelength(o, white + 0.5 * (edge - white), white).unwrap();
            assert!(d.is_purple, "{}: {d:?}", o.name());
            assert!(
                (d.excitation_purity - 0.5).abs() < 1e-9,
                "{}: {d:?}",
                o.name()
            );
            assert!((d.boundary_xy - edge).abs().max_element() < 1e-12, "{d:?}");
        }
        // A mixture of 420 nm and 680 nm light is still purple, its complementary wavelength
        // in the green.
        let purple = 0.5 * (xyz_to_xy(o.xyz_bar(420.0)) + xyz_to_xy(o.xyz_bar(680.0)));
        let d = dominant_wavelength(o, purple, white).unwrap();
        assert!(
            d.is_purple && (-560.0..-490.0).contains(&d.wavelength_nm),
            "{d:?}"
        );
    }
}
