//! Jzazbz uniform colour space (Safdar, Cui, Kim & Luo 2017, "Perceptually uniform color space
//! for image signals including high dynamic range and wide gamut", Opt. Express 25(13),
//! eq. 8–14 and the inverse eq. 15–20).
//!
//! Input is **absolute** CIE XYZ (D65-relative) in cd/m² (Y = 1 means 1 cd/m²), 0–10 000.
//! The perceptual curve is PQ-shaped but with its own exponent p = 1.7 · 2523/2⁵ (not
//! SMPTE ST 2084's m₂), so it is implemented here rather than taken from `display::transfer`.

use std::sync::OnceLock;

use glam::{DMat3, DVec3};

const B: f64 = 1.15;
const G: f64 = 0.66;
const D: f64 = -0.56;
/// Offset that makes Jz(black) = 0 (Safdar 2017, eq. 14).
const D0: f64 = 1.629_549_953_282_156_6e-11;
const N: f64 = 2610.0 / 16384.0;
const P: f64 = 1.7 * 2523.0 / 32.0;
const C1: f64 = 3424.0 / 4096.0;
const C2: f64 = 2413.0 / 128.0;
const C3: f64 = 2392.0 / 128.0;
/// Normalising luminance of the curve, cd/m².
const L_P_CD_M2: f64 = 10_000.0;

struct Matrices {
    xyz_to_lms: DMat3,
    lms_to_xyz: DMat3,
    lms_to_izazbz: DMat3,
    izazbz_to_lms: DMat3,
}

fn matrices() -> &'static Matrices {
    static CELL: OnceLock<Matrices> = OnceLock::new();
    CELL.get_or_init(|| {
        // Rows as published (eq. 9 and 12); glam takes columns, hence the transposes.
        let xyz_to_lms = DMat3::from_cols_array_2d(&[
            [0.414_789_72, 0.579_999, 0.014_648],
            [-0.201_51, 1.120_649, 0.053_100_8],
            [-0.016_600_8, 0.264_8, 0.668_479_9],
        ])
        .transpose();
        let lms_to_izazbz = DMat3::from_cols_array_2d(&[
            [0.5, 0.5, 0.0],
            [3.524_000, -4.066_708, 0.542_708],
            [0.199_076, 1.096_799, -1.295_875],
        ])
        .transpose();
        Matrices {
            xyz_to_lms,
            lms_to_xyz: xyz_to_lms.inverse(),
            lms_to_izazbz,
            izazbz_to_lms: lms_to_izazbz.inverse(),
        }
    })
}

fn perceptual(x_cd_m2: f64) -> f64 {
    let y = (x_cd_m2 / L_P_CD_M2).max(0.0).powf(N);
    ((C1 + C2 * y) / (1.0 + C3 * y)).powf(P)
}

fn perceptual_inverse(v: f64) -> f64 {
    let vp = v.max(0.0).powf(1.0 / P);
    L_P_CD_M2 * ((C1 - vp) / (C3 * vp - C2)).max(0.0).powf(1.0 / N)
}

/// Whether absolute XYZ (cd/m²) lies in the model's domain: every cone response of eq. 9 at
/// most the curve's 10 000 cd/m². Beyond it the perceptual curve grows past 1 and Iz towards
/// 1/0.56, where eq. 13's denominator 1 − 0.56 Iz changes sign (Jz of a 10⁴ cd/m² white: −62).
#[must_use]
pub fn in_domain(xyz_cd_m2: DVec3) -> bool {
    cone_responses(xyz_cd_m2).max_element() <= L_P_CD_M2
}

/// The cone responses L, M, S of eq. 8–9 (cd/m²), before the perceptual curve.
fn cone_responses(xyz_cd_m2: DVec3) -> DVec3 {
    let (x, y, z) = (xyz_cd_m2.x, xyz_cd_m2.y, xyz_cd_m2.z);
    let xyz_p = DVec3::new(B * x - (B - 1.0) * z, G * y - (G - 1.0) * x, z);
    matrices().xyz_to_lms * xyz_p
}

/// Absolute XYZ in cd/m² → (Jz, az, bz).
#[must_use]
pub fn xyz_to_jzazbz(xyz_cd_m2: DVec3) -> DVec3 {
    let m = matrices();
    let lms = cone_responses(xyz_cd_m2);
    let lms_p = DVec3::new(perceptual(lms.x), perceptual(lms.y), perceptual(lms.z));
    let iab = m.lms_to_izazbz * lms_p;
    let jz = (1.0 + D) * iab.x / (1.0 + D * iab.x) - D0;
    DVec3::new(jz, iab.y, iab.z)
}

/// (Jz, az, bz) → absolute XYZ in cd/m².
#[must_use]
pub fn jzazbz_to_xyz(jab: DVec3) -> DVec3 {
    let m = matrices();
    let jz = jab.x + D0;
    let iz = jz / (1.0 + D - D * jz);
    let lms_p = m.izazbz_to_lms * DVec3::new(iz, jab.y, jab.z);
    let lms = DVec3::new(
        perceptual_inverse(lms_p.x),
        perceptual_inverse(lms_p.y),
        perceptual_inverse(lms_p.z),
    );
    let xyz_p = m.lms_to_xyz * lms;
    let x = (xyz_p.x + (B - 1.0) * xyz_p.z) / B;
    let y = (xyz_p.y + (G - 1.0) * x) / G;
    DVec3::new(x, y, xyz_p.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn domain_ends_at_the_curves_ten_thousand_cd_m2() {
        let d65 = |y: f64| DVec3::new(0.950_47 * y, y, 1.088_83 * y);
        assert!(in_domain(d65(0.0)));
        assert!(in_domain(d65(1.0e4)));
        assert!(!in_domain(d65(1.2e4)));
        // Inside, Jz grows with luminance; at 10⁶ cd/m² it came out negative.
        assert!(xyz_to_jzazbz(d65(5000.0)).x > xyz_to_jzazbz(d65(1000.0)).x);
    }

    #[test]
    fn black_is_zero_and_round_trip() {
        // Safdar 2017 chose d0 so that Jz(black) = 0.
        assert!(xyz_to_jzazbz(DVec3::ZERO).x.abs() < 1e-15);
        for xyz in [
            DVec3::new(95.047, 100.0, 108.883),
            DVec3::new(41.2, 21.3, 1.9),
            DVec3::new(0.2, 0.12, 0.05),
        ] {
            let back = jzazbz_to_xyz(xyz_to_jzazbz(xyz));
            assert!(
                ((back - xyz) / xyz).abs().max_element() < 1e-9,
                "{xyz} → {back}"
            );
        }
    }
}
