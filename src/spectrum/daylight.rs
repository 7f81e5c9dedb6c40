//! CIE daylight illuminants for any correlated colour temperature (CIE 015:2018 §4.1.2).
//!
//! The chromaticity of a D illuminant of CCT T (4000–25 000 K) is
//! `x_D = −4.6070e9/T³ + 2.9678e6/T² + 0.09911e3/T + 0.244063` (T ≤ 7000 K) or
//! `−2.0064e9/T³ + 1.9018e6/T² + 0.24748e3/T + 0.237040` (above), `y_D = −3 x_D² + 2.87 x_D − 0.275`;
//! the SPD is `S(λ) = S₀(λ) + M₁ S₁(λ) + M₂ S₂(λ)` with M₁, M₂ from (x_D, y_D), on the CIE basis
//! table (300–830 nm at 5 nm, interpolated linearly as CIE recommends). Relative units (the
//! basis gives S ≈ 100 at 560 nm).

use super::{SpectrumError, Tabulated};
use std::sync::OnceLock;

const BASIS_CSV: &str = include_str!("../../data/illuminants/cie_d_series_basis_s0_s1_s2.csv");

fn basis() -> &'static super::csv::SpectralTable {
    static BASIS: OnceLock<super::csv::SpectralTable> = OnceLock::new();
    BASIS.get_or_init(|| {
        super::csv::parse_spectral_csv(BASIS_CSV, "cie_d_series_basis_s0_s1_s2.csv")
            .expect("embedded table is valid")
    })
}

/// Chromaticity (x, y) of the CIE daylight locus at `cct_k`.
///
/// # Errors
/// [`SpectrumError::OutOfRange`] unless 4000 K ≤ T ≤ 25 000 K, the range of the CIE formula.
pub fn daylight_xy(cct_k: f64) -> Result<(f64, f64), SpectrumError> {
    if !(4000.0..=25_000.0).contains(&cct_k) {
        return Err(SpectrumError::OutOfRange(format!(
            "CIE daylight is defined for 4000–25000 K, got {cct_k} K"
        )));
    }
    let t = cct_k;
    let x = if t <= 7000.0 {
        -4.6070e9 / t.powi(3) + 2.9678e6 / t.powi(2) + 0.09911e3 / t + 0.244063
    } else {
        -2.0064e9 / t.powi(3) + 1.9018e6 / t.powi(2) + 0.24748e3 / t + 0.237040
    };
    Ok((x, -3.0 * x * x + 2.87 * x - 0.275))
}

/// The CIE daylight SPD whose chromaticity is (x, y) (CIE 015:2018 eq. 4.7–4.9).
#[must_use]
pub fn daylight_from_xy(x: f64, y: f64) -> Tabulated {
    let m = 0.0241 + 0.2562 * x - 0.7341 * y;
    let m1 = (-1.3515 - 1.7703 * x + 5.9114 * y) / m;
    let m2 = (0.0300 - 31.4424 * x + 30.0717 * y) / m;
    let b = basis();
    let s0 = b.column("S0").expect("S0");
    let s1 = b.column("S1").expect("S1");
    let s2 = b.column("S2").expect("S2");
    let values = (0..b.wavelengths_nm.len())
        .map(|i| (s0[i] as f64 + m1 * s1[i] as f64 + m2 * s2[i] as f64) as f32)
        .collect();
    Tabulated::new(b.wavelengths_nm.clone(), values).expect("basis wavelengths increase")
}

/// The CIE daylight SPD of correlated colour temperature `cct_k` (4000–25 000 K).
///
/// # Errors
/// As [`daylight_xy`].
pub fn cie_daylight(cct_k: f64) -> Result<Tabulated, SpectrumError> {
    let (x, y) = daylight_xy(cct_k)?;
    Ok(daylight_from_xy(x, y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d65_chromaticity_from_its_cct() {
        // CIE 015:2018 Table T.3: D65 is the daylight of T = 6504 K, x = 0.31271, y = 0.32902.
        // The tabulated y is that of the SPD built with M1, M2 rounded to 3 decimals; the locus
        // formula itself gives y = 0.32912 at that x, hence 2e-4 on y.
        let (x, y) = daylight_xy(6504.0).unwrap();
        assert!(
            (x - 0.31271).abs() < 5e-5 && (y - 0.32902).abs() < 2e-4,
            "{x} {y}"
        );
    }

    #[test]
    fn reconstructs_tabulated_d65_within_rounding() {
        // The tabulated D65 was made with M1, M2 rounded to 3 decimals; the SPD agrees to ~0.1.
        let d65 = super::super::csv::parse_spectral_csv(
            include_str!("../../data/illuminants/cie_d65.csv"),
            "cie_d65.csv",
        )
        .unwrap();
        let ours = cie_daylight(6504.0).unwrap();
        let col = &d65.columns[0].1;
        for (l, v) in d65.wavelengths_nm.iter().zip(col) {
            let o = ours.eval(*l);
            assert!((o - v).abs() < 0.05 * v.max(1.0), "{l} nm: {o} vs {v}");
        }
    }

    #[test]
    fn refuses_outside_the_formula_range() {
        assert!(cie_daylight(3000.0).is_err());
    }
}
