//! Chromaticity coordinates: CIE xyY (CIE 015:2018 §7.3), CIE 1960 UCS uv (used for CCT,
//! §9.5) and CIE 1976 UCS u′v′ (§8.1), both ways.
//!
//! Black (X + Y + Z = 0) has no chromaticity; the forward functions return (0, 0) for it, and
//! `xyy_to_xyz` with y = 0 returns black. All functions are scale-free (any Y units).

use glam::{DVec2, DVec3};

/// XYZ → (x, y, Y).
#[must_use]
pub fn xyz_to_xyy(xyz: DVec3) -> DVec3 {
    let xy = xyz_to_xy(xyz);
    DVec3::new(xy.x, xy.y, xyz.y)
}

/// XYZ → CIE 1931 (x, y).
#[must_use]
pub fn xyz_to_xy(xyz: DVec3) -> DVec2 {
    let sum = xyz.element_sum();
    if sum == 0.0 {
        return DVec2::ZERO;
    }
    DVec2::new(xyz.x / sum, xyz.y / sum)
}

/// (x, y, Y) → XYZ.
#[must_use]
pub fn xyy_to_xyz(xyy: DVec3) -> DVec3 {
    if xyy.y == 0.0 {
        return DVec3::ZERO;
    }
    DVec3::new(
        xyy.x * xyy.z / xyy.y,
        xyy.z,
        (1.0 - xyy.x - xyy.y) * xyy.z / xyy.y,
    )
}

/// (x, y) → XYZ with Y = `y_lum`.
#[must_use]
pub fn xy_to_xyz(xy: DVec2, y_lum: f64) -> DVec3 {
    xyy_to_xyz(DVec3::new(xy.x, xy.y, y_lum))
}

/// XYZ → CIE 1976 (u′, v′) = (4X, 9Y) / (X + 15Y + 3Z).
#[must_use]
pub fn xyz_to_uv_prime(xyz: DVec3) -> DVec2 {
    let d = xyz.x + 15.0 * xyz.y + 3.0 * xyz.z;
    if d == 0.0 {
        return DVec2::ZERO;
    }
    DVec2::new(4.0 * xyz.x / d, 9.0 * xyz.y / d)
}

/// CIE 1976 (u′, v′) → (x, y) = (9u′, 4v′) / (6u′ − 16v′ + 12).
#[must_use]
pub fn uv_prime_to_xy(uv: DVec2) -> DVec2 {
    let d = 6.0 * uv.x - 16.0 * uv.y + 12.0;
    DVec2::new(9.0 * uv.x / d, 4.0 * uv.y / d)
}

/// (x, y) → CIE 1976 (u′, v′) = (4x, 9y) / (−2x + 12y + 3).
#[must_use]
pub fn xy_to_uv_prime(xy: DVec2) -> DVec2 {
    let d = -2.0 * xy.x + 12.0 * xy.y + 3.0;
    DVec2::new(4.0 * xy.x / d, 9.0 * xy.y / d)
}

/// (x, y) → CIE 1960 (u, v) = (4x, 6y) / (−2x + 12y + 3); v = 2v′/3.
#[must_use]
pub fn xy_to_uv_1960(xy: DVec2) -> DVec2 {
    let d = -2.0 * xy.x + 12.0 * xy.y + 3.0;
    DVec2::new(4.0 * xy.x / d, 6.0 * xy.y / d)
}

/// CIE 1960 (u, v) → (x, y) = (3u, 2v) / (2u − 8v + 4).
#[must_use]
pub fn uv_1960_to_xy(uv: DVec2) -> DVec2 {
    let d = 2.0 * uv.x - 8.0 * uv.y + 4.0;
    DVec2::new(3.0 * uv.x / d, 2.0 * uv.y / d)
}

/// XYZ → CIE 1960 (u, v) = (4X, 6Y) / (X + 15Y + 3Z).
#[must_use]
pub fn xyz_to_uv_1960(xyz: DVec3) -> DVec2 {
    let d = xyz.x + 15.0 * xyz.y + 3.0 * xyz.z;
    if d == 0.0 {
        return DVec2::ZERO;
    }
    DVec2::new(4.0 * xyz.x / d, 6.0 * xyz.y / d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d65_published_coordinates() {
        // D65 as used by sRGB/Rec.709, (0.3127, 0.3290), is u′v′ = (0.1978, 0.4683) to the four
        // decimals published e.g. in ITU-R BT.2100 / CIE 015 tables.
        let xy = DVec2::new(0.3127, 0.3290);
        let uv = xy_to_uv_prime(xy);
        assert!(
            (uv - DVec2::new(0.1978, 0.4683)).abs().max_element() < 5e-5,
            "{uv}"
        );
        let uv60 = xy_to_uv_1960(xy);
        assert!((uv60.y - uv.y * 2.0 / 3.0).abs() < 1e-15);
        assert!((uv_prime_to_xy(uv) - xy).abs().max_element() < 1e-14);
        assert!((uv_1960_to_xy(uv60) - xy).abs().max_element() < 1e-14);
    }

    #[test]
    fn round_trips() {
        let xyz = DVec3::new(41.24, 21.26, 1.93);
        let back = xyy_to_xyz(xyz_to_xyy(xyz));
        assert!((back - xyz).abs().max_element() < 1e-12);
        assert!(
            (xyz_to_uv_prime(xyz) - xy_to_uv_prime(xyz_to_xy(xyz)))
                .abs()
                .max_element()
                < 1e-15
        );
        assert!(
            (xyz_to_uv_1960(xyz) - xy_to_uv_1960(xyz_to_xy(xyz)))
                .abs()
                .max_element()
                < 1e-15
        );
        assert_eq!(xyz_to_xy(DVec3::ZERO), DVec2::ZERO);
        assert_eq!(xyy_to_xyz(DVec3::new(0.3, 0.0, 1.0)), DVec3::ZERO);
    }
}
