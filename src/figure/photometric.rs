//! `photometric` (Fig. 8.4): the CIE luminous efficiency functions.
//!
//! Photopic V(λ) = CIE 1931 2° ȳ(λ) (CIE 015:2018 §7.2; peak 1 at 555 nm, K_m = 683 lm/W) and
//! scotopic V′(λ) (CIE 1951; peak 1 at 507 nm, K′_m = 1700 lm/W), dashed, both from
//! [`crate::color::photometry`], sampled every 1 nm over 360–830 nm.

use super::cmfs::{BLUE, GREEN};
use super::draw::{Curve, Drawing, LinePlot};
use crate::color::photometry::{photopic_v, scotopic_v_prime, K_M_LM_PER_W, K_M_SCOTOPIC_LM_PER_W};

/// V(λ) and V′(λ) as plotted.
#[derive(Debug, Clone, PartialEq)]
pub struct PhotometricData {
    /// Wavelengths, nm (360–830 at 1 nm).
    pub wavelengths_nm: Vec<f64>,
    /// Photopic V(λ).
    pub photopic: Vec<f64>,
    /// Scotopic V′(λ).
    pub scotopic: Vec<f64>,
}

impl PhotometricData {
    /// Wavelength of the largest value of `values`, nm: the middle of the plateau when the
    /// table repeats its maximum (V′ is 1 at 506, 507 and 508 nm).
    #[must_use]
    pub fn peak_nm(&self, values: &[f64]) -> f64 {
        let max = values.iter().copied().fold(f64::MIN, f64::max);
        let at: Vec<f64> = self
            .wavelengths_nm
            .iter()
            .zip(values)
            .filter(|(_, &v)| v == max)
            .map(|(&l, _)| l)
            .collect();
        at.iter().sum::<f64>() / at.len().max(1) as f64
    }
}

/// V(λ), V′(λ) at every nm of 360–830 nm.
#[must_use]
pub fn data() -> PhotometricData {
    let wavelengths_nm: Vec<f64> = (360..=830).map(f64::from).collect();
    PhotometricData {
        photopic: wavelengths_nm.iter().map(|&l| photopic_v(l)).collect(),
        scotopic: wavelengths_nm
            .iter()
            .map(|&l| scotopic_v_prime(l))
            .collect(),
        wavelengths_nm,
    }
}

/// The `photometric` plot.
#[must_use]
pub fn drawing(d: &PhotometricData) -> Drawing {
    let mut plot = LinePlot::new(
        "CIE luminous efficiency: photopic V(λ) and scotopic V′(λ)",
        "wavelength λ (nm)",
        "relative luminous efficiency",
        (360.0, 830.0),
        (0.0, 1.08),
    );
    let pts = |v: &[f64]| -> Vec<(f64, f64)> {
        d.wavelengths_nm
            .iter()
            .copied()
            .zip(v.iter().copied())
            .collect()
    };
    plot.curves.push(Curve::new(
        format!("photopic V(λ), K_m = {K_M_LM_PER_W} lm/W"),
        pts(&d.photopic),
        GREEN,
    ));
    plot.curves.push(
        Curve::new(
            format!("scotopic V′(λ), K′_m = {K_M_SCOTOPIC_LM_PER_W} lm/W"),
            pts(&d.scotopic),
            BLUE,
        )
        .dashed(),
    );
    let (p, s) = (d.peak_nm(&d.photopic), d.peak_nm(&d.scotopic));
    plot.vlines.push((p, format!(" {p} nm")));
    plot.vlines.push((s, format!(" {s} nm")));
    Drawing::Plot(plot)
}
