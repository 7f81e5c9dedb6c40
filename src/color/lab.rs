//! CIELAB (CIE 1976 L*a*b*) and CIELUV (CIE 1976 L*u*v*), both ways (CIE 015:2018 §8.2.1 and
//! §8.2.2; ISO/CIE 11664-4 and -5).
//!
//! XYZ and the reference white `white_xyz` must share one scale (Y = 100 for both, or Y = 1 for
//! both); L* is 0–100 for Y/Yn in 0–1. The cube-root function uses the exact CIE constants
//! ε = (6/29)³ = 216/24389 and κ = (29/3)³ = 24389/27 (§8.2.1.1, eq. 8.9), for which the two
//! branches join continuously.

use glam::{DVec2, DVec3};

use super::xyz::xyz_to_uv_prime;

const EPSILON: f64 = 216.0 / 24389.0;
const KAPPA: f64 = 24389.0 / 27.0;

fn f(t: f64) -> f64 {
    if t > EPSILON {
        t.cbrt()
    } else {
        (KAPPA * t + 16.0) / 116.0
    }
}

fn f_inv(ft: f64) -> f64 {
    let t = ft * ft * ft;
    if t > EPSILON {
        t
    } else {
        (116.0 * ft - 16.0) / KAPPA
    }
}

/// L* of a relative luminance Y/Yn (CIE 015:2018 eq. 8.1).
#[must_use]
pub fn lightness(y_relative: f64) -> f64 {
    116.0 * f(y_relative) - 16.0
}

/// Y/Yn of a lightness L* (inverse of [`lightness`]).
#[must_use]
pub fn lightness_to_y_relative(l_star: f64) -> f64 {
    f_inv((l_star + 16.0) / 116.0)
}

/// XYZ → CIELAB (L*, a*, b*) relative to `white_xyz`.
#[must_use]
pub fn xyz_to_lab(xyz: DVec3, white_xyz: DVec3) -> DVec3 {
    let r = xyz / white_xyz;
    let (fx, fy, fz) = (f(r.x), f(r.y), f(r.z));
    DVec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
}

/// CIELAB → XYZ relative to `white_xyz` (same scale as the white).
#[must_use]
pub fn lab_to_xyz(lab: DVec3, white_xyz: DVec3) -> DVec3 {
    let fy = (lab.x + 16.0) / 116.0;
    let fx = fy + lab.y / 500.0;
    let fz = fy - lab.z / 200.0;
    DVec3::new(f_inv(fx), lightness_to_y_relative(lab.x), f_inv(fz)) * white_xyz
}

/// XYZ → CIELUV (L*, u*, v*) relative to `white_xyz` (CIE 015:2018 eq. 8.16–8.18).
#[must_use]
pub fn xyz_to_luv(xyz: DVec3, white_xyz: DVec3) -> DVec3 {
    let l = lightness(xyz.y / white_xyz.y);
    if xyz.x + 15.0 * xyz.y + 3.0 * xyz.z == 0.0 {
        return DVec3::new(l, 0.0, 0.0);
    }
    let d = xyz_to_uv_prime(xyz) - xyz_to_uv_prime(white_xyz);
    DVec3::new(l, 13.0 * l * d.x, 13.0 * l * d.y)
}

/// CIELUV → XYZ relative to `white_xyz`.
#[must_use]
pub fn luv_to_xyz(luv: DVec3, white_xyz: DVec3) -> DVec3 {
    let l = luv.x;
    if l <= 0.0 {
        return DVec3::ZERO;
    }
    let y = lightness_to_y_relative(l) * white_xyz.y;
    let uv = xyz_to_uv_prime(white_xyz) + DVec2::new(luv.y, luv.z) / (13.0 * l);
    // From u′ = 4X/D, v′ = 9Y/D with D = X + 15Y + 3Z.
    let x = y * 9.0 * uv.x / (4.0 * uv.y);
    let z = y * (12.0 - 3.0 * uv.x - 20.0 * uv.y) / (4.0 * uv.y);
    DVec3::new(x, y, z)
}

/// CIELAB (or CIELUV) chroma C* and hue angle h in degrees, 0–360 (CIE 015:2018 eq. 8.10–8.11).
#[must_use]
pub fn lch(lab: DVec3) -> DVec3 {
    let h = lab.z.atan2(lab.y).to_degrees();
    DVec3::new(
        lab.x,
        lab.y.hypot(lab.z),
        if h < 0.0 { h + 360.0 } else { h },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const D65: DVec3 = DVec3::new(95.047, 100.0, 108.883);

    #[test]
    fn lab_published_example() {
        // colour-science docs example (colour.XYZ_to_Lab): XYZ (0.20654008, 0.12197225,
        // 0.05136952) with D65 xy (0.3127, 0.3290) → Lab (41.5278752, 52.6385830, 26.9231792).
        let white = crate::color::xyz::xy_to_xyz(DVec2::new(0.3127, 0.3290), 1.0);
        let xyz = DVec3::new(0.20654008, 0.12197225, 0.05136952);
        let lab = xyz_to_lab(xyz, white);
        assert!(
            (lab - DVec3::new(41.527_875_2, 52.638_583_0, 26.923_179_2))
                .abs()
                .max_element()
                < 1e-6,
            "{lab}"
        );
        assert!((lab_to_xyz(lab, white) - xyz).abs().max_element() < 1e-14);
    }

    #[test]
    fn luv_published_example() {
        // colour-science docs examples (colour.XYZ_to_Luv / Luv_to_XYZ), same XYZ and white →
        // Luv (41.52787529, 96.83626054, 17.75210149);
        // Luv (41.5278752, 96.8362609, 17.7521029).
        let white = crate::color::xyz::xy_to_xyz(DVec2::new(0.3127, 0.3290), 1.0);
        let xyz = DVec3::new(0.20654008, 0.12197225, 0.05136952);
        let luv = xyz_to_luv(xyz, white);
        assert!(
            (luv - DVec3::new(41.527_875_29, 96.836_260_54, 17.752_101_49))
                .abs()
                .max_element()
                < 1e-6,
            "{luv}"
        );
        assert!((luv_to_xyz(luv, white) - xyz).abs().max_element() < 1e-14);
    }

    #[test]
    fn branches_join_at_epsilon() {
        // At Y/Yn = ε = (6/29)³ the cube root is 6/29, so L* = 116·6/29 − 16 = 8 exactly, and
        // just above ε the cube-root branch applies (CIE 015:2018 eq. 8.1a).
        assert!((lightness(216.0 / 24389.0) - 8.0).abs() < 1e-12);
        let t = 0.00887;
        assert!((lightness(t) - (116.0 * t.cbrt() - 16.0)).abs() < 1e-12);
        assert!((lightness(216.0 / 24389.0 - 1e-12) - 8.0).abs() < 1e-8);
    }

    #[test]
    fn dark_branch_and_white() {
        // Below ε the linear branch: L* = κ Y/Yn (CIE 015:2018 eq. 8.1b), e.g. Y/Yn = 0.001 → 0.9033.
        assert!((lightness(0.001) - 0.903_296_3).abs() < 1e-6);
        assert!((lightness_to_y_relative(lightness(0.001)) - 0.001).abs() < 1e-15);
        let lab = xyz_to_lab(D65, D65);
        assert!((lab - DVec3::new(100.0, 0.0, 0.0)).abs().max_element() < 1e-12);
        let luv = xyz_to_luv(DVec3::ZERO, D65);
        assert_eq!(luv, DVec3::ZERO);
        assert_eq!(luv_to_xyz(DVec3::ZERO, D65), DVec3::ZERO);
        let dark = DVec3::new(0.5, 0.4, 0.3);
        assert!(
            (lab_to_xyz(xyz_to_lab(dark, D65), D65) - dark)
                .abs()
                .max_element()
                < 1e-13
        );
    }
}
