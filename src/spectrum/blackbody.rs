//! Planck's law for a blackbody (CIE 015:2018 §3.1, with the CODATA 2018 exact constants).
//!
//! Spectral radiance `L(λ, T) = 2hc² / λ⁵ / (exp(hc / (λ k T)) − 1)` in W·sr⁻¹·m⁻³ (per metre of
//! wavelength; divide by 10⁹ for per nm). Valid for any T > 0 K and λ > 0.

/// Planck constant, J·s (exact, SI 2019).
pub const PLANCK_H_J_S: f64 = 6.626_070_15e-34;
/// Speed of light in vacuum, m/s (exact).
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;
/// Boltzmann constant, J/K (exact, SI 2019).
pub const BOLTZMANN_K_J_PER_K: f64 = 1.380_649e-23;

/// Blackbody spectral radiance at `lambda_nm` for `temperature_k`, in W·sr⁻¹·m⁻³.
#[must_use]
pub fn planck_radiance(lambda_nm: f64, temperature_k: f64) -> f64 {
    if temperature_k <= 0.0 || lambda_nm <= 0.0 {
        return 0.0;
    }
    let lambda_m = lambda_nm * 1e-9;
    let c1 = 2.0 * PLANCK_H_J_S * SPEED_OF_LIGHT_M_S * SPEED_OF_LIGHT_M_S;
    let c2 = PLANCK_H_J_S * SPEED_OF_LIGHT_M_S / BOLTZMANN_K_J_PER_K;
    c1 / lambda_m.powi(5) / ((c2 / (lambda_m * temperature_k)).exp_m1())
}

/// Wavelength of the blackbody's radiance peak (Wien's displacement law), in nm.
#[must_use]
pub fn wien_peak_nm(temperature_k: f64) -> f64 {
    // b = hc / (k x), x the root of x = 5 (1 − e^{−x}) = 4.965114231744276…
    let b_m_k = PLANCK_H_J_S * SPEED_OF_LIGHT_M_S / (BOLTZMANN_K_J_PER_K * 4.965_114_231_744_276);
    b_m_k / temperature_k * 1e9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wien_constant_matches_codata() {
        // CODATA 2018: b = 2.897771955e-3 m·K.
        assert!((wien_peak_nm(1.0) * 1e-9 - 2.897_771_955e-3).abs() < 1e-12);
    }

    #[test]
    fn peak_is_a_maximum() {
        let t = 5778.0;
        let p = wien_peak_nm(t);
        assert!(planck_radiance(p, t) > planck_radiance(p - 1.0, t));
        assert!(planck_radiance(p, t) > planck_radiance(p + 1.0, t));
    }
}
