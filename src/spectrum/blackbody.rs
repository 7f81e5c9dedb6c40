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

/// `L(λ, T) / L(λ_ref, T)`: the blackbody's radiance at `lambda_nm` relative to that at
/// `reference_nm`, finite for every T > 0 K.
///
/// Where `e^x` with `x = hc / (λ k T)` would overflow, it is evaluated in logarithms,
/// `5 ln(λ_ref/λ) + ln(e^{x_ref} − 1) − ln(e^{x} − 1)`: below about 150 K the radiance itself
/// is too small for f32 (and below about 25 K for f64) across the visible range, while the
/// ratio stays well defined.
#[must_use]
pub fn planck_relative(lambda_nm: f64, reference_nm: f64, temperature_k: f64) -> f64 {
    if temperature_k <= 0.0 || lambda_nm <= 0.0 || reference_nm <= 0.0 {
        return 0.0;
    }
    let c2_m_k = PLANCK_H_J_S * SPEED_OF_LIGHT_M_S / BOLTZMANN_K_J_PER_K;
    let x = c2_m_k / (lambda_nm * 1e-9 * temperature_k);
    let x_ref = c2_m_k / (reference_nm * 1e-9 * temperature_k);
    if x.max(x_ref) < 700.0 {
        // e^x stays finite: the plain quotient.
        return (reference_nm / lambda_nm).powi(5) * x_ref.exp_m1() / x.exp_m1();
    }
    // ln(e^x − 1) = x + ln(1 − e^{−x}), which does not overflow for large x.
    let ln_exp_m1 = |x: f64| x + (-(-x).exp()).ln_1p();
    (5.0 * (reference_nm / lambda_nm).ln() + ln_exp_m1(x_ref) - ln_exp_m1(x)).exp()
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
    fn relative_radiance_is_the_ratio_of_radiances() {
        for t in [800.0, 2856.0, 6500.0, 25_000.0] {
            for (l, r) in [(400.0, 555.0), (830.0, 360.0), (500.0, 500.0)] {
                let direct = planck_radiance(l, t) / planck_radiance(r, t);
                assert!(
                    (planck_relative(l, r, t) / direct - 1.0).abs() < 1e-12,
                    "{t} K"
                );
            }
        }
    }

    #[test]
    fn relative_radiance_is_finite_where_the_radiance_underflows() {
        // Where hc/(λkT) ≫ 1, Planck's law tends to Wien's approximation
        // L ∝ λ⁻⁵ exp(−hc/(λkT)), whose ratio needs no exponential of a large number.
        let c2 = PLANCK_H_J_S * SPEED_OF_LIGHT_M_S / BOLTZMANN_K_J_PER_K * 1e9; // nm·K
        for t in [1.0, 20.0, 100.0, 150.0] {
            let (l, r) = (829.0_f64, 830.0_f64);
            let wien = (r / l).powi(5) * (c2 / t * (1.0 / r - 1.0 / l)).exp();
            let ratio = planck_relative(l, r, t);
            assert!(ratio > 0.0, "{t} K: {ratio}");
            assert!(
                (ratio / wien - 1.0).abs() < 1e-9,
                "{t} K: {ratio} vs {wien}"
            );
        }
        // The direct route fails there: the normalisation 1 / L(830 nm) overflows f32 at 100 K.
        assert!((1.0 / (planck_radiance(830.0, 100.0) * 1e-9)) as f32 == f32::INFINITY);
    }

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
