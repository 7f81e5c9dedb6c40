//! Dominant wavelength, complementary wavelength, excitation purity and colorimetric purity
//! of a chromaticity relative to a white point (CIE 015:2018 §9.1–9.2).
//!
//! The ray from the white `xy_n` through the stimulus `xy` is intersected with the boundary of
//! the observer's chromaticity diagram: the spectral locus (the 1 nm samples joined by straight
//! segments) closed by the line of purples between its two ends. If the ray meets the locus,
//! the dominant wavelength λ_d is the wavelength at the intersection, interpolated linearly
//! along that segment. If it meets the line of purples, the stimulus has no dominant wavelength
//! and CIE writes the complementary wavelength λ_c (the opposite ray's intersection) with a
//! minus sign; [`DominantWavelength::wavelength_nm`] follows that convention.
//!
//! Excitation purity p_e = |xy − xy_n| / |xy_b − xy_n| with xy_b the boundary point (on the
//! locus or the purple line); colorimetric purity p_c = p_e · y_b / y (§9.2, eq. 9.3).
//!
//! colour-science snaps λ to the nearest 1 nm locus sample; here λ is the interpolated value,
//! which rounds to the same integer except at a tie.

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

/// First intersection of the ray `origin + t·dir` (t > 0) with the diagram's boundary.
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
        if t > 0.0 && (0.0..=1.0).contains(&s) && best.as_ref().is_none_or(|(bt, _)| t < *bt) {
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

/// The observer's spectral locus in xy, without the degenerate samples where x̄ȳz̄ sum to 0 and
/// without repeated points.
fn spectral_locus(observer: &Observer) -> Vec<(f64, DVec2)> {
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
    locus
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
}
