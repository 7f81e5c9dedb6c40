//! ICtCp (ITU-R BT.2100-2 Table 7, PQ variant; Dolby "ICtCp" white paper 2016).
//!
//! Input is **absolute** CIE XYZ in cd/m² with a D65 white (no chromatic adaptation): XYZ →
//! linear BT.2020 RGB (matrix derived from the BT.2020 primaries, see [`RgbSpace::rec2020`]) →
//! LMS (BT.2100 matrix, integers/4096) → SMPTE ST 2084 PQ inverse EOTF of each channel in
//! cd/m² (10 000 cd/m² = 1) → ICtCp (BT.2100 matrix, integers/4096). Note that PQ(0) =
//! 7.3·10⁻⁷, so black has I = 7.3·10⁻⁷, not 0.
//!
//! The PQ curve is not clamped to 0–10 000 cd/m² here (`display::transfer::
//! pq_inverse_eotf_extended`, as colour-science's `XYZ_to_ICtCp`): clamping each LMS channel
//! separately would shift the hue of colours brighter than 10 000 cd/m² or outside the BT.2020
//! LMS gamut; a negative LMS channel gets the curve's odd continuation.

use std::sync::OnceLock;

use glam::{DMat3, DVec3};

use super::RgbSpace;
use crate::display::transfer::{
    pq_eotf_extended as pq_eotf, pq_inverse_eotf_extended as pq_inverse_eotf,
};

struct Matrices {
    xyz_to_lms: DMat3,
    lms_to_xyz: DMat3,
    lms_to_ictcp: DMat3,
    ictcp_to_lms: DMat3,
}

fn matrices() -> &'static Matrices {
    static CELL: OnceLock<Matrices> = OnceLock::new();
    CELL.get_or_init(|| {
        // BT.2100 Table 7, rows as published / 4096 (glam takes columns: transpose).
        let rgb_to_lms = DMat3::from_cols_array_2d(&[
            [1688.0, 2146.0, 262.0],
            [683.0, 2951.0, 462.0],
            [99.0, 309.0, 3688.0],
        ])
        .transpose()
            / 4096.0;
        let lms_to_ictcp = DMat3::from_cols_array_2d(&[
            [2048.0, 2048.0, 0.0],
            [6610.0, -13613.0, 7003.0],
            [17933.0, -17390.0, -543.0],
        ])
        .transpose()
            / 4096.0;
        let xyz_to_lms = rgb_to_lms * RgbSpace::rec2020().xyz_to_rgb;
        Matrices {
            xyz_to_lms,
            lms_to_xyz: xyz_to_lms.inverse(),
            lms_to_ictcp,
            ictcp_to_lms: lms_to_ictcp.inverse(),
        }
    })
}

/// Absolute XYZ in cd/m² (D65 white) → (I, Ct, Cp).
#[must_use]
pub fn xyz_to_ictcp(xyz_cd_m2: DVec3) -> DVec3 {
    let m = matrices();
    let lms = m.xyz_to_lms * xyz_cd_m2;
    let lms_pq = DVec3::new(
        pq_inverse_eotf(lms.x),
        pq_inverse_eotf(lms.y),
        pq_inverse_eotf(lms.z),
    );
    m.lms_to_ictcp * lms_pq
}

/// (I, Ct, Cp) → absolute XYZ in cd/m².
#[must_use]
pub fn ictcp_to_xyz(ictcp: DVec3) -> DVec3 {
    let m = matrices();
    let lms_pq = m.ictcp_to_lms * ictcp;
    m.lms_to_xyz * DVec3::new(pq_eotf(lms_pq.x), pq_eotf(lms_pq.y), pq_eotf(lms_pq.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_beyond_the_pq_range_keep_their_hue_and_round_trip() {
        // colour-science 0.4.7, XYZ_to_ICtCp(RGB_to_XYZ(sRGB, rgb) × 10 000): an out-of-gamut
        // sRGB colour at 10 000 cd/m² (negative and above-range LMS) and a white at 10⁶ cd/m².
        let srgb = RgbSpace::srgb();
        for (rgb, want) in [
            (
                [-0.2, 0.5, 1.3],
                [0.906_787_11, 0.099_797_91, -0.153_899_69],
            ),
            ([100.0, 100.0, 100.0], [1.419_107_54, 0.0, 0.0]),
        ] {
            let xyz = srgb.rgb_to_xyz * DVec3::from_array(rgb) * 10_000.0;
            let v = xyz_to_ictcp(xyz);
            assert!(
                (v - DVec3::from_array(want)).abs().max_element() < 3e-5,
                "{rgb:?}: {v}"
            );
            let back = ictcp_to_xyz(v);
            assert!(
                ((back - xyz).abs() / xyz.abs().max_element()).max_element() < 1e-9,
                "{back} vs {xyz}"
            );
        }
    }

    #[test]
    fn white_is_achromatic_and_round_trips() {
        // BT.2100: for D65 white, L = M = S, so Ct = Cp = 0 (the matrix rows sum to 4096 and 0).
        let white = crate::color::xyz::xy_to_xyz(crate::color::space::D65_XY, 100.0);
        let v = xyz_to_ictcp(white);
        assert!(v.y.abs() < 1e-12 && v.z.abs() < 1e-12, "{v}");
        let xyz = DVec3::new(41.2, 21.3, 1.9);
        let back = ictcp_to_xyz(xyz_to_ictcp(xyz));
        assert!(((back - xyz) / xyz).abs().max_element() < 1e-9, "{back}");
    }
}
