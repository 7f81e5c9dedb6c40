//! Photometry: luminous quantities from spectral radiometric ones (CIE 015:2018 §7.2;
//! ISO 23539:2005 / CIE S 010:2004).
//!
//! A luminous quantity is `K_m ∫ X_e,λ(λ) V(λ) dλ` with `K_m = 683 lm/W` and the photopic
//! luminous efficiency V(λ) = CIE 1931 2° ȳ(λ) (360–830 nm); the scotopic counterpart uses
//! `K′_m = 1700 lm/W` and V′(λ) (CIE 1951, 380–780 nm, zero outside). The integral is a Riemann
//! sum at Δλ = 1 nm. One integral serves every quantity; the wrappers only name the units:
//!
//! | spectral input | result |
//! | --- | --- |
//! | flux W·nm⁻¹ | luminous flux lm |
//! | radiance W·sr⁻¹·m⁻²·nm⁻¹ | luminance cd/m² |
//! | irradiance W·m⁻²·nm⁻¹ | illuminance lx |
//! | intensity W·sr⁻¹·nm⁻¹ | luminous intensity cd |

use std::sync::OnceLock;

use super::{table, Observer};

/// Maximum spectral luminous efficacy for photopic vision, lm/W (CIE 015:2018 §7.2).
pub const K_M_LM_PER_W: f64 = 683.0;
/// Maximum spectral luminous efficacy for scotopic vision, lm/W.
pub const K_M_SCOTOPIC_LM_PER_W: f64 = 1700.0;

/// Photopic luminous efficiency V(λ) (= CIE 1931 2° ȳ), linear between 1 nm samples, 0
/// outside 360–830 nm.
#[must_use]
pub fn photopic_v(lambda_nm: f64) -> f64 {
    Observer::cie1931_2().xyz_bar(lambda_nm).y
}

struct ScotopicTable {
    first_nm: f64,
    values: Vec<f64>,
}

fn scotopic_table() -> &'static ScotopicTable {
    static CELL: OnceLock<ScotopicTable> = OnceLock::new();
    CELL.get_or_init(|| {
        let rows = table::parse::<1>(
            "cie1951_scotopic_v_prime.csv",
            include_str!("../../data/lef/cie1951_scotopic_v_prime.csv"),
        );
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.0, rows[0].0 + i as f64, "V′ table must be at 1 nm");
        }
        ScotopicTable {
            first_nm: rows[0].0,
            values: rows.iter().map(|r| r.1[0]).collect(),
        }
    })
}

/// Scotopic luminous efficiency V′(λ) (CIE 1951), linear between 1 nm samples, 0 outside
/// 380–780 nm.
#[must_use]
pub fn scotopic_v_prime(lambda_nm: f64) -> f64 {
    let t = scotopic_table();
    let u = lambda_nm - t.first_nm;
    if u.is_nan() || u < 0.0 || u > (t.values.len() - 1) as f64 {
        return 0.0;
    }
    let i = (u as usize).min(t.values.len() - 2);
    let f = u - i as f64;
    t.values[i] * (1.0 - f) + t.values[i + 1] * f
}

/// Photopic integral `K_m Σ X(λ) V(λ) Δλ` over 360–830 nm (Δλ = 1 nm). `spectral` is any
/// spectral radiometric quantity per nm; the result is its luminous counterpart.
pub fn luminous(spectral: impl Fn(f64) -> f64) -> f64 {
    K_M_LM_PER_W
        * Observer::cie1931_2()
            .samples()
            .map(|(l, bar)| spectral(l) * bar.y)
            .sum::<f64>()
}

/// Scotopic integral `K′_m Σ X(λ) V′(λ) Δλ` over 380–780 nm (Δλ = 1 nm).
pub fn scotopic(spectral: impl Fn(f64) -> f64) -> f64 {
    let t = scotopic_table();
    let sum: f64 = t
        .values
        .iter()
        .enumerate()
        .map(|(i, v)| spectral(t.first_nm + i as f64) * v)
        .sum();
    K_M_SCOTOPIC_LM_PER_W * sum
}

/// Luminous flux in lm from spectral radiant flux in W·nm⁻¹.
pub fn luminous_flux_lm(spectral_flux_w_nm: impl Fn(f64) -> f64) -> f64 {
    luminous(spectral_flux_w_nm)
}

/// Luminance in cd/m² from spectral radiance in W·sr⁻¹·m⁻²·nm⁻¹.
pub fn luminance_cd_m2(spectral_radiance: impl Fn(f64) -> f64) -> f64 {
    luminous(spectral_radiance)
}

/// Illuminance in lx from spectral irradiance in W·m⁻²·nm⁻¹.
pub fn illuminance_lux(spectral_irradiance: impl Fn(f64) -> f64) -> f64 {
    luminous(spectral_irradiance)
}

/// Luminous intensity in cd from spectral radiant intensity in W·sr⁻¹·nm⁻¹.
pub fn luminous_intensity_cd(spectral_intensity: impl Fn(f64) -> f64) -> f64 {
    luminous(spectral_intensity)
}

/// Scotopic luminous flux in (scotopic) lm from spectral radiant flux in W·nm⁻¹.
pub fn scotopic_luminous_flux_lm(spectral_flux_w_nm: impl Fn(f64) -> f64) -> f64 {
    scotopic(spectral_flux_w_nm)
}

/// Scotopic luminance in (scotopic) cd/m² from spectral radiance in W·sr⁻¹·m⁻²·nm⁻¹.
pub fn scotopic_luminance_cd_m2(spectral_radiance: impl Fn(f64) -> f64) -> f64 {
    scotopic(spectral_radiance)
}

/// Scotopic illuminance in (scotopic) lx from spectral irradiance in W·m⁻²·nm⁻¹.
pub fn scotopic_illuminance_lux(spectral_irradiance: impl Fn(f64) -> f64) -> f64 {
    scotopic(spectral_irradiance)
}

/// Scotopic luminous intensity in (scotopic) cd from spectral intensity in W·sr⁻¹·nm⁻¹.
pub fn scotopic_luminous_intensity_cd(spectral_intensity: impl Fn(f64) -> f64) -> f64 {
    scotopic(spectral_intensity)
}

/// Luminous efficacy of radiation of an SPD, lm/W: `K_m Σ S V / Σ S` over 360–830 nm at 1 nm.
/// Returns 0 for an SPD with no power in the range.
pub fn luminous_efficacy_lm_per_w(spd: impl Fn(f64) -> f64) -> f64 {
    let mut radiant = 0.0;
    let mut lum = 0.0;
    for (lambda_nm, bar) in Observer::cie1931_2().samples() {
        let s = spd(lambda_nm);
        radiant += s;
        lum += s * bar.y;
    }
    if radiant == 0.0 {
        0.0
    } else {
        K_M_LM_PER_W * lum / radiant
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monochromatic_555_is_683_lm_per_w() {
        // Definition of the candela (SI): 540 THz (≈ 555.016 nm in air ≈ 555 nm) gives 683 lm/W.
        // A 1 W·nm⁻¹ spike 1 nm wide at 555 nm, where V = 1.
        let lm = luminous_flux_lm(|l| if l == 555.0 { 1.0 } else { 0.0 });
        assert!((lm - 683.0).abs() < 1e-9);
        // Scotopic peak at 507 nm: V′ = 1 (CIE 1951).
        assert!((scotopic_v_prime(507.0) - 1.0).abs() < 1e-12);
        assert!(
            (scotopic_luminance_cd_m2(|l| if l == 507.0 { 1.0 } else { 0.0 }) - 1700.0).abs()
                < 1e-9
        );
    }

    #[test]
    fn equal_energy_efficacy() {
        // Illuminant E over 360–830 nm: K_m ∫V / 471 nm = 683 × 106.856895 / 471 = 154.95 lm/W.
        let k = luminous_efficacy_lm_per_w(|_| 1.0);
        assert!((k - 683.0 * 106.856895 / 471.0).abs() < 1e-3, "{k}");
        // Outside the visible range there is nothing to see.
        assert_eq!(
            luminous_efficacy_lm_per_w(|l| if l > 900.0 { 1.0 } else { 0.0 }),
            0.0
        );
    }

    #[test]
    fn scotopic_table_range() {
        // CIE 1951 V′(λ) at 380 nm is 5.89e-4 (tabulated); zero outside 380–780 nm.
        assert!((scotopic_v_prime(380.0) - 5.89e-4).abs() < 1e-12);
        assert_eq!(scotopic_v_prime(379.0), 0.0);
        assert_eq!(scotopic_v_prime(781.0), 0.0);
    }

    #[test]
    fn photopic_is_cie1931_ybar() {
        // V(λ) tabulated (CIE 1924, data/lef): V(500) = 0.323.
        assert!((photopic_v(500.0) - 0.323).abs() < 1e-6);
        assert!((illuminance_lux(|_| 1.0) - luminous_intensity_cd(|_| 1.0)).abs() < 1e-12);
    }
}
