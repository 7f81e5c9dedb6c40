//! Metamer pairs by the metameric-black construction: two reflectances with the same CIE XYZ
//! under a reference illuminant and as different as possible under test illuminants.
//!
//! **Colorimetry.** A reflectance is represented by its samples on the grid [`grid_nm`] (380–780 nm every
//! 5 nm), interpolated linearly and held at the ends — exactly how the renderer reads a CSV
//! (`DESIGN.md`). Its XYZ under an illuminant S is the CIE 015:2018 §7.2 sum at 1 nm over
//! 360–830 nm, normalised so the perfect diffuser has Y = 100; because interpolation is linear,
//! that is a 3×N matrix `A` (observer × illuminant) acting on the N samples ([`Colorimeter`]).
//!
//! **Metameric blacks** (Wyszecki & Stiles 1982 §3.8.5; Cohen & Kappauf 1982): every b with
//! `A_ref b = 0` adds nothing to the XYZ under the reference, so `r₂ = r₁ + b` matches `r₁`
//! exactly there. Blacks are drawn from the null space of `A_ref Φ`, where Φ is a smooth basis of
//! [`BASIS_SIZE`] cosines cos(kπ(λ−380)/400), k = 0…11 (shortest half-period 36 nm), so every
//! black — and hence the metamer — is smooth by construction; the report states the largest
//! second difference |Δ²r|/Δλ² actually reached.
//!
//! **What is optimised** ([`construct`]): over unit directions z in that (K−3)-dimensional null
//! space, the black is scaled as far as the box 0 ≤ r₂ ≤ 1 allows (`r₂ = r₁ + α_max(z)·Bz`), and
//! the objective is the sum over the test illuminants of CIEDE2000(r₁, r₂) in CIELAB under each
//! test illuminant's own white. Search: 4000 seeded random directions, then a shrinking random
//! local search. Deterministic (fixed seed).
//!
//! **Targets** ([`fit_target`]): for `--target-xyz`, r₁ = S(Φ_s c) with the Jakob–Hanika sigmoid
//! S(x) = ½ + x / (2√(1+x²)) (Jakob & Hanika 2019) of a 6-term cosine series, fitted by damped
//! Gauss–Newton, so it is smooth and strictly inside (0, 1). A target outside the object-colour
//! solid is proven impossible by a separating direction d with d·t > h(d) = Σᵢ max(0, (Aᵀd)ᵢ),
//! the support function of the solid {A r : 0 ≤ r ≤ 1} (Schrödinger's optimal colours).

mod construct;
mod write;

pub use construct::{construct, fit_target, MetamerPair, MetamerSettings};
pub use write::{curves_svg, spectrum_csv, two_patch_scene, IlluminantRow};

use crate::color::Observer;
use crate::spectrum::{Spectrum, SpectrumError};
use glam::DVec3;
use std::path::Path;

/// First wavelength of the reflectance grid, nm.
pub const GRID_START_NM: f64 = 380.0;
/// Step of the reflectance grid, nm.
pub const GRID_STEP_NM: f64 = 5.0;
/// Number of grid samples (380–780 nm).
pub const GRID_LEN: usize = 81;
/// Number of cosine terms of the smooth basis of metameric blacks.
pub const BASIS_SIZE: usize = 12;

/// Grid wavelength `i`, nm.
#[must_use]
pub fn grid_nm(i: usize) -> f64 {
    GRID_START_NM + GRID_STEP_NM * i as f64
}

/// The RGB laser projector of `scenes/spectra/laser-projector.csv` (465/532/639 nm lines).
pub const LASER_PROJECTOR_CSV: &str = include_str!("../../scenes/spectra/laser-projector.csv");

/// Errors of the metamer construction.
#[derive(Debug, thiserror::Error)]
pub enum MetamerError {
    /// An illuminant reference that does not resolve to a spectrum.
    #[error("`{reference}` is not a spectrum: {source}")]
    NotASpectrum {
        /// As given.
        reference: String,
        /// Why.
        source: SpectrumError,
    },
    /// A spectrum that cannot be an illuminant: negative somewhere over 360–830 nm, or zero there.
    #[error("`{reference}` cannot be an illuminant: {source}")]
    NotAnEmission {
        /// As given.
        reference: String,
        /// Which rule of [`Spectrum::check_emission_shape`] fails.
        source: SpectrumError,
    },
    /// A reflectance name given where an illuminant is expected.
    #[error("`{0}` is a reflectance, not an illuminant; give an SPD (D65, A, F11, laser, blackbody:3200, a CSV)")]
    NotAnIlluminant(String),
    /// An illuminant with no luminance.
    #[error("`{0}` has no luminance over 360–830 nm (Σ S ȳ ≤ 0); it cannot light anything")]
    Dark(String),
    /// A starting reflectance outside [0, 1].
    #[error("the starting reflectance `{name}` is {value:.4} at {lambda_nm} nm, outside [0, 1]")]
    StartOutOfRange {
        /// The reference.
        name: String,
        /// Wavelength, nm.
        lambda_nm: f64,
        /// Value there.
        value: f64,
    },
    /// A target outside the object-colour solid.
    #[error("target XYZ ({x}, {y}, {z}) is outside the object-colour solid under {under}: no reflectance between 0 and 1 reaches it (along direction ({dx:.3}, {dy:.3}, {dz:.3}) the target needs {need:.3} but the brightest possible surface gives {most:.3}; with the perfect white at Y = 100, Y must be 0–100 and the chromaticity inside the optimal-colour boundary for that Y)")]
    OutsideSolid {
        /// Target.
        x: f64,
        /// Target.
        y: f64,
        /// Target.
        z: f64,
        /// The reference illuminant.
        under: String,
        /// Separating direction.
        dx: f64,
        /// Separating direction.
        dy: f64,
        /// Separating direction.
        dz: f64,
        /// d·t.
        need: f64,
        /// h(d).
        most: f64,
    },
    /// A target inside the solid but too near its boundary for a smooth reflectance.
    #[error("target XYZ ({x}, {y}, {z}) is inside the object-colour solid under {under} but so close to its boundary that no smooth reflectance reaches it (best ΔE00 {residual:.3}); choose a less saturated or less extreme target")]
    NearBoundary {
        /// Target.
        x: f64,
        /// Target.
        y: f64,
        /// Target.
        z: f64,
        /// The reference illuminant.
        under: String,
        /// Best ΔE00 reached.
        residual: f64,
    },
    /// No black can move the curve (it touches 0 or 1 everywhere the blacks are non-zero).
    #[error("the starting reflectance leaves no room for a metameric black inside [0, 1]")]
    NoRoom,
}

/// Resolves an illuminant reference: `laser` / `laser-projector` (the RGB laser projector), a
/// built-in name or a CSV path relative to `base_dir`.
///
/// # Errors
/// [`MetamerError::NotASpectrum`] for an unknown name or a bad CSV, [`MetamerError::NotAnIlluminant`]
/// for a built-in reflectance (`colorchecker:…`), [`MetamerError::NotAnEmission`] for a spectrum
/// negative somewhere or zero everywhere over 360–830 nm.
pub fn resolve_illuminant(reference: &str, base_dir: &Path) -> Result<Spectrum, MetamerError> {
    let lower = reference.to_ascii_lowercase();
    if lower == "laser" || lower == "laser-projector" {
        return Spectrum::from_csv_text(LASER_PROJECTOR_CSV, "laser-projector.csv").map_err(
            |source| MetamerError::NotASpectrum {
                reference: reference.into(),
                source,
            },
        );
    }
    if lower.starts_with("colorchecker:") {
        return Err(MetamerError::NotAnIlluminant(reference.into()));
    }
    let spectrum = Spectrum::from_reference(reference, base_dir).map_err(|source| {
        MetamerError::NotASpectrum {
            reference: reference.into(),
            source,
        }
    })?;
    spectrum
        .check_emission_shape()
        .map_err(|source| MetamerError::NotAnEmission {
            reference: reference.into(),
            source,
        })?;
    Ok(spectrum)
}

/// The linear map from grid reflectance samples to XYZ (perfect diffuser Y = 100) under one
/// illuminant, with its white.
#[derive(Clone, Debug)]
pub struct Colorimeter {
    /// Illuminant name, as given.
    pub name: String,
    /// Row i: the XYZ contributed by a unit value at grid sample i.
    pub weights: Vec<DVec3>,
    /// XYZ of the perfect diffuser (Y = 100).
    pub white: DVec3,
}

/// Interpolation weights of the grid samples at `lambda_nm` (linear, ends held).
fn grid_weights(lambda_nm: f64) -> [(usize, f64); 2] {
    let t = (lambda_nm - GRID_START_NM) / GRID_STEP_NM;
    if t <= 0.0 {
        return [(0, 1.0), (0, 0.0)];
    }
    let last = (GRID_LEN - 1) as f64;
    if t >= last {
        return [(GRID_LEN - 1, 1.0), (GRID_LEN - 1, 0.0)];
    }
    let i = t.floor() as usize;
    let f = t - i as f64;
    [(i, 1.0 - f), (i + 1, f)]
}

impl Colorimeter {
    /// The colorimeter of `illuminant` for `observer`.
    ///
    /// # Errors
    /// [`MetamerError::Dark`] when the illuminant has no luminance.
    pub fn new(
        name: &str,
        illuminant: &Spectrum,
        observer: &Observer,
    ) -> Result<Self, MetamerError> {
        let mut weights = vec![DVec3::ZERO; GRID_LEN];
        let mut white_y = 0.0;
        for (lambda_nm, bar) in observer.samples() {
            let s = f64::from(illuminant.eval(lambda_nm as f32)).max(0.0);
            white_y += s * bar.y;
            for (i, w) in grid_weights(lambda_nm) {
                weights[i] += w * s * bar;
            }
        }
        if !(white_y > 0.0 && white_y.is_finite()) {
            return Err(MetamerError::Dark(name.into()));
        }
        let k = 100.0 / white_y;
        for w in &mut weights {
            *w *= k;
        }
        let white = weights.iter().copied().sum();
        Ok(Self {
            name: name.into(),
            weights,
            white,
        })
    }

    /// XYZ (perfect diffuser Y = 100) of grid samples `r`.
    #[must_use]
    pub fn xyz(&self, r: &[f64]) -> DVec3 {
        self.weights.iter().zip(r).map(|(w, v)| *w * *v).sum()
    }

    /// CIELAB of grid samples `r` relative to this illuminant's white.
    #[must_use]
    pub fn lab(&self, r: &[f64]) -> DVec3 {
        crate::color::lab::xyz_to_lab(self.xyz(r), self.white)
    }
}

/// Samples `s` on the grid.
#[must_use]
pub fn sample_on_grid(s: &Spectrum) -> Vec<f64> {
    (0..GRID_LEN)
        .map(|i| f64::from(s.eval(grid_nm(i) as f32)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colorimeter_white_of_d65_matches_cie() {
        // reference_values.json: D65 white (CIE 1931 2°) x, y = 0.31272, 0.32903 (within 1e-4
        // between integration methods).
        let d65 = resolve_illuminant("D65", Path::new(".")).unwrap();
        let c = Colorimeter::new("D65", &d65, Observer::cie1931_2()).unwrap();
        let w = c.white;
        let (x, y) = (w.x / w.element_sum(), w.y / w.element_sum());
        assert!((w.y - 100.0).abs() < 1e-9);
        assert!(
            (x - 0.31272).abs() < 2e-4 && (y - 0.32903).abs() < 2e-4,
            "{x} {y}"
        );
    }

    #[test]
    fn illuminant_errors_say_why() {
        let e = resolve_illuminant("D6", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a spectrum") && e.contains("D65"), "{e}");
        let e = resolve_illuminant("colorchecker:red", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("reflectance, not an illuminant"), "{e}");
        let dark = Spectrum::Constant(0.0);
        let e = Colorimeter::new("zero", &dark, Observer::cie1931_2())
            .unwrap_err()
            .to_string();
        assert!(e.contains("no luminance"), "{e}");
        assert!(resolve_illuminant("laser", Path::new(".")).is_ok());
    }
}
