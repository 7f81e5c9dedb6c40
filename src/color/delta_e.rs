//! Colour differences between two CIELAB colours: ΔE*ab (CIE 1976, CIE 015:2018 §8.3.1),
//! ΔE*94 (CIE 116-1995) and ΔE00 (CIEDE2000, CIE 142-2001, implemented after Sharma, Wu &
//! Dalal 2005, "The CIEDE2000 color-difference formula: implementation notes, supplementary
//! test data, and mathematical observations", Color Res. Appl. 30(1), eq. 1–22).
//!
//! ΔE94 uses the **graphic-arts** weights k_L = 1, K₁ = 0.045, K₂ = 0.015 (the textile set is
//! k_L = 2, K₁ = 0.048, K₂ = 0.014) and is asymmetric: the first argument is the reference,
//! whose chroma sets S_C and S_H. CIEDE2000 uses k_L = k_C = k_H = 1.

use glam::DVec3;

/// Which ΔE formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeltaEFormula {
    /// CIE 1976 ΔE*ab: Euclidean distance in CIELAB.
    Cie76,
    /// CIE 1994 ΔE*94, graphic-arts weights.
    Cie94,
    /// CIEDE2000.
    Ciede2000,
}

/// ΔE with the chosen formula; `reference` matters for ΔE94 only.
#[must_use]
pub fn delta_e(formula: DeltaEFormula, reference: DVec3, sample: DVec3) -> f64 {
    match formula {
        DeltaEFormula::Cie76 => delta_e_76(reference, sample),
        DeltaEFormula::Cie94 => delta_e_94(reference, sample),
        DeltaEFormula::Ciede2000 => delta_e_2000(reference, sample),
    }
}

/// CIE 1976 ΔE*ab.
#[must_use]
pub fn delta_e_76(lab1: DVec3, lab2: DVec3) -> f64 {
    lab1.distance(lab2)
}

/// CIE 1994 ΔE*94 with graphic-arts weights; `reference` is the standard.
#[must_use]
pub fn delta_e_94(reference: DVec3, sample: DVec3) -> f64 {
    let (k_l, k1, k2) = (1.0, 0.045, 0.015);
    let c1 = reference.y.hypot(reference.z);
    let c2 = sample.y.hypot(sample.z);
    let d_l = reference.x - sample.x;
    let d_c = c1 - c2;
    let d_a = reference.y - sample.y;
    let d_b = reference.z - sample.z;
    let d_h_sq = (d_a * d_a + d_b * d_b - d_c * d_c).max(0.0);
    let s_c = 1.0 + k1 * c1;
    let s_h = 1.0 + k2 * c1;
    ((d_l / k_l).powi(2) + (d_c / s_c).powi(2) + d_h_sq / (s_h * s_h)).sqrt()
}

/// CIEDE2000 ΔE00 (k_L = k_C = k_H = 1), Sharma et al. 2005 eq. 1–22.
#[must_use]
pub fn delta_e_2000(lab1: DVec3, lab2: DVec3) -> f64 {
    let (l1, a1, b1) = (lab1.x, lab1.y, lab1.z);
    let (l2, a2, b2) = (lab2.x, lab2.y, lab2.z);
    // eq. 2–5
    let c_bar = 0.5 * (a1.hypot(b1) + a2.hypot(b2));
    let c7 = c_bar.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + 25f64.powi(7))).sqrt());
    let a1p = (1.0 + g) * a1;
    let a2p = (1.0 + g) * a2;
    // eq. 6–7
    let c1p = a1p.hypot(b1);
    let c2p = a2p.hypot(b2);
    let hue = |b: f64, a: f64| {
        if a == 0.0 && b == 0.0 {
            0.0
        } else {
            let h = b.atan2(a).to_degrees();
            if h < 0.0 {
                h + 360.0
            } else {
                h
            }
        }
    };
    let h1p = hue(b1, a1p);
    let h2p = hue(b2, a2p);
    // eq. 8–10
    let d_lp = l2 - l1;
    let d_cp = c2p - c1p;
    let d_hp_deg = if c1p * c2p == 0.0 {
        0.0
    } else if (h2p - h1p).abs() <= 180.0 {
        h2p - h1p
    } else if h2p - h1p > 180.0 {
        h2p - h1p - 360.0
    } else {
        h2p - h1p + 360.0
    };
    let d_hp = 2.0 * (c1p * c2p).sqrt() * (0.5 * d_hp_deg).to_radians().sin();
    // eq. 12–14
    let l_bar = 0.5 * (l1 + l2);
    let c_bar_p = 0.5 * (c1p + c2p);
    let h_bar_p = if c1p * c2p == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        0.5 * (h1p + h2p)
    } else if h1p + h2p < 360.0 {
        0.5 * (h1p + h2p + 360.0)
    } else {
        0.5 * (h1p + h2p - 360.0)
    };
    // eq. 15–21
    let t = 1.0 - 0.17 * (h_bar_p - 30.0).to_radians().cos()
        + 0.24 * (2.0 * h_bar_p).to_radians().cos()
        + 0.32 * (3.0 * h_bar_p + 6.0).to_radians().cos()
        - 0.20 * (4.0 * h_bar_p - 63.0).to_radians().cos();
    let d_theta = 30.0 * (-((h_bar_p - 275.0) / 25.0).powi(2)).exp();
    let c7p = c_bar_p.powi(7);
    let r_c = 2.0 * (c7p / (c7p + 25f64.powi(7))).sqrt();
    let l50 = (l_bar - 50.0).powi(2);
    let s_l = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
    let s_c = 1.0 + 0.045 * c_bar_p;
    let s_h = 1.0 + 0.015 * c_bar_p * t;
    let r_t = -(2.0 * d_theta).to_radians().sin() * r_c;
    // eq. 22
    let (tl, tc, th) = (d_lp / s_l, d_cp / s_c, d_hp / s_h);
    (tl * tl + tc * tc + th * th + r_t * tc * th).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cie76_is_euclidean() {
        let d = delta_e_76(DVec3::new(50.0, 0.0, 0.0), DVec3::new(53.0, 4.0, 0.0));
        assert!((d - 5.0).abs() < 1e-15);
    }

    #[test]
    fn cie94_graphic_arts_example() {
        // colour-science docs examples (colour.delta_E, v0.3.11–0.4.4): Lab1 (100, 21.57210357,
        // 272.2281935), Lab2 (100, 426.67945353, 72.39590835) → ΔE94 83.7792255 (graphic arts),
        // ΔE76 451.7133019, ΔE00 94.0356490.
        let a = DVec3::new(100.0, 21.572_103_57, 272.228_193_5);
        let b = DVec3::new(100.0, 426.679_453_53, 72.395_908_35);
        let d = delta_e_94(a, b);
        assert!((d - 83.779_225_5).abs() < 1e-6, "{d}");
        assert!((delta_e_76(a, b) - 451.713_301_9).abs() < 1e-6);
        assert!((delta_e_2000(a, b) - 94.035_649_0).abs() < 1e-6);
        assert!(
            (delta_e(DeltaEFormula::Cie94, b, a) - d).abs() > 1.0,
            "ΔE94 is asymmetric"
        );
    }

    #[test]
    fn ciede2000_first_sharma_pair_and_symmetry() {
        // Sharma et al. 2005 Table 1, pair 1: ΔE00 = 2.0425.
        let a = DVec3::new(50.0, 2.6772, -79.7751);
        let b = DVec3::new(50.0, 0.0, -82.7485);
        assert!((delta_e_2000(a, b) - 2.0425).abs() < 5e-5);
        assert!((delta_e_2000(a, b) - delta_e_2000(b, a)).abs() < 1e-12);
        assert_eq!(delta_e_2000(a, a), 0.0);
    }
}
