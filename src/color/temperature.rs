//! Correlated colour temperature and Duv of a chromaticity (CIE 015:2018 §9.5): the CCT is the
//! temperature of the Planckian radiator whose CIE 1960 (u, v) is nearest to the stimulus's;
//! Duv is that distance, positive above the locus (greener), negative below (pinker), as in
//! ANSI C78.377 and Ohno 2014 ("Practical use and calculation of CCT and Duv", LEUKOS 10(1)).
//!
//! Rather than Ohno's or Robertson's table approximations, this computes the minimum-distance
//! definition directly: the locus is Planck's law (`spectrum::blackbody::planck_radiance`,
//! CODATA 2018 constants) integrated with the observer at 1 nm over 360–830 nm; a coarse search
//! over 1000–100 000 K on a mired grid brackets the minimum and golden-section search refines it
//! to 10⁻⁶ in mired. Ohno 2013 agrees with this definition to well under 1 K. CCT is only
//! meaningful for |Duv| ≤ 0.05; callers should check [`Cct::duv`].

use glam::DVec2;

use super::xyz::{xy_to_uv_1960, xyz_to_uv_1960};
use super::{ColorError, Observer};
use crate::spectrum::blackbody::planck_radiance;

/// Lowest temperature searched, K.
pub const CCT_MIN_K: f64 = 1000.0;
/// Highest temperature searched, K.
pub const CCT_MAX_K: f64 = 100_000.0;

/// CCT and Duv of a chromaticity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cct {
    /// Correlated colour temperature, K.
    pub cct_k: f64,
    /// Signed distance from the Planckian locus in CIE 1960 uv (positive above it).
    pub duv: f64,
}

/// CIE 1960 (u, v) of a blackbody at `temperature_k` seen by `observer`.
#[must_use]
pub fn planckian_uv(observer: &Observer, temperature_k: f64) -> DVec2 {
    xyz_to_uv_1960(observer.spectrum_to_xyz(|l| planck_radiance(l, temperature_k)))
}

/// CIE 1931 (x, y) of a blackbody at `temperature_k` seen by `observer`.
#[must_use]
pub fn planckian_xy(observer: &Observer, temperature_k: f64) -> DVec2 {
    super::xyz::xyz_to_xy(observer.spectrum_to_xyz(|l| planck_radiance(l, temperature_k)))
}

/// CCT and Duv of CIE 1931 `xy` with the CIE 1931 2° observer's Planckian locus.
///
/// # Errors
/// [`ColorError::OutOfDomain`] when the nearest point of the locus is at or beyond the searched
/// range 1000–100 000 K, or `xy` is not finite.
pub fn cct_duv(xy: DVec2) -> Result<Cct, ColorError> {
    cct_duv_with(Observer::cie1931_2(), xy)
}

/// As [`cct_duv`] with a chosen observer (CCT is conventionally defined with CIE 1931 2°).
///
/// # Errors
/// As [`cct_duv`].
pub fn cct_duv_with(observer: &Observer, xy: DVec2) -> Result<Cct, ColorError> {
    if !xy.is_finite() {
        return Err(ColorError::OutOfDomain {
            what: "chromaticity for CCT",
            value: f64::NAN,
            expected: "finite x, y",
        });
    }
    let uv = xy_to_uv_1960(xy);
    let dist2 = |mired: f64| planckian_uv(observer, 1e6 / mired).distance_squared(uv);
    // Coarse grid in mired over 10–1000 (100 000–1000 K), reaching a step or more past both ends
    // (5–1020 mired) so that a chromaticity whose nearest locus point is at or just inside an end
    // is found as such.
    let (lo_mired, hi_mired) = (0.5e6 / CCT_MAX_K, 1.02e6 / CCT_MIN_K);
    let steps = 200;
    let grid = |i: usize| lo_mired + (hi_mired - lo_mired) * i as f64 / steps as f64;
    let best = (0..=steps)
        .map(|i| (dist2(grid(i)), i))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, i)| i)
        .expect("grid is not empty");
    let out_of_range = |t_k: f64| ColorError::OutOfDomain {
        what: "correlated colour temperature, K",
        value: t_k,
        expected: "1000–100000 K (the chromaticity is too far from the Planckian locus ends)",
    };
    if best == 0 || best == steps {
        return Err(out_of_range(1e6 / grid(best)));
    }
    // Golden-section search on [grid(best−1), grid(best+1)].
    let (mut a, mut b) = (grid(best - 1), grid(best + 1));
    let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - inv_phi * (b - a);
    let mut d = a + inv_phi * (b - a);
    let (mut fc, mut fd) = (dist2(c), dist2(d));
    while b - a > 1e-7 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - inv_phi * (b - a);
            fc = dist2(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + inv_phi * (b - a);
            fd = dist2(d);
        }
    }
    let mired = 0.5 * (a + b);
    let cct_k = 1e6 / mired;
    // The search resolves 1e-7 mired: 1e-4 K at 1000 K.
    if !(CCT_MIN_K - 1e-3..=CCT_MAX_K * (1.0 + 1e-6)).contains(&cct_k) {
        return Err(out_of_range(cct_k));
    }
    let cct_k = cct_k.clamp(CCT_MIN_K, CCT_MAX_K);
    let locus = planckian_uv(observer, cct_k);
    let duv = locus.distance(uv).copysign(uv.y - locus.y);
    Ok(Cct { cct_k, duv })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blackbody_chromaticity_has_its_own_temperature() {
        // A point on the locus has CCT = its temperature and Duv = 0.
        let o = Observer::cie1931_2();
        for t_k in [
            1000.0, 1001.0, 1500.0, 2856.0, 6500.0, 20000.0, 99_000.0, 100_000.0,
        ] {
            let c = cct_duv(planckian_xy(o, t_k)).unwrap();
            assert!((c.cct_k - t_k).abs() < 1e-3 * t_k / 1000.0, "{t_k}: {c:?}");
            assert!(c.duv.abs() < 1e-9, "{c:?}");
        }
    }

    #[test]
    fn d65_published_cct() {
        // CIE 015:2018 Table 11.3 (and Ohno 2014): D65 (0.31272, 0.32903) has CCT ≈ 6504 K,
        // Duv ≈ +0.0032.
        let c = cct_duv(DVec2::new(0.31272, 0.32903)).unwrap();
        assert!((c.cct_k - 6504.0).abs() < 2.0, "{c:?}");
        assert!((c.duv - 0.0032).abs() < 1e-4, "{c:?}");
    }

    #[test]
    fn out_of_range_is_an_error() {
        assert!(cct_duv(DVec2::new(0.7, 0.29)).is_err());
        assert!(cct_duv(DVec2::new(f64::NAN, 0.3)).is_err());
        // Blackbodies just outside the range: their nearest locus point is outside it too.
        let o = Observer::cie1931_2();
        for t_k in [980.0, 900.0, 102_000.0, 150_000.0] {
            assert!(cct_duv(planckian_xy(o, t_k)).is_err(), "{t_k} K");
        }
    }
}
