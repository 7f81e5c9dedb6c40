//! Linear RGB colour spaces defined by three primaries and a white point, with the RGB ↔ XYZ
//! matrices **derived** from those chromaticities (SMPTE RP 177-1993 §3.3, the normalised
//! primary matrix): with P the matrix whose columns are the primaries' (x/y, 1, z/y) and W the
//! white's XYZ (Y = 1), `M = P · diag(P⁻¹ W)`, so that RGB (1, 1, 1) is the white with Y = 1.
//!
//! Chromaticities: IEC 61966-2-1 (sRGB = ITU-R BT.709 primaries, D65), SMPTE EG 432-1 (Display
//! P3, D65) and RP 431-2 (DCI-P3, DCI white 0.314, 0.351), ITU-R BT.2020, ACES S-2014-004
//! (ACEScg, AP1) and SMPTE ST 2065-1 (ACES2065-1, AP0), both with the ACES white
//! (0.32168, 0.33767), and Adobe RGB (1998) (D65). D65 here is the 4-decimal (0.3127, 0.3290)
//! the standards use, not the computed white of the CIE table.
//!
//! The spaces are linear: transfer functions (sRGB, PQ, …) live in `display::transfer`.

use std::sync::OnceLock;

use glam::{DMat3, DVec2, DVec3, Mat3};

use super::adaptation::{adaptation_matrix, ChromaticAdaptation};
use super::xyz::xy_to_xyz;
use super::ColorError;

/// Names accepted by [`RgbSpace::by_name`], canonical spellings.
pub const SPACE_NAMES: [&str; 7] = [
    "srgb",
    "display-p3",
    "dci-p3",
    "rec2020",
    "acescg",
    "aces2065-1",
    "adobe-rgb",
];

/// D65 as specified by IEC 61966-2-1 / ITU-R BT.709 / BT.2020.
pub const D65_XY: DVec2 = DVec2::new(0.3127, 0.3290);
/// The ACES white (ACES S-2014-004 / SMPTE ST 2065-1), close to D60.
pub const ACES_WHITE_XY: DVec2 = DVec2::new(0.32168, 0.33767);
/// The DCI projector white (SMPTE RP 431-2).
pub const DCI_WHITE_XY: DVec2 = DVec2::new(0.314, 0.351);

/// A linear RGB colour space: primaries, white, and the derived matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct RgbSpace {
    /// Name, e.g. `"srgb"`.
    pub name: String,
    /// CIE 1931 xy of the R, G and B primaries.
    pub primaries_xy: [DVec2; 3],
    /// CIE 1931 xy of the white (RGB = 1, 1, 1).
    pub white_xy: DVec2,
    /// RGB → XYZ (columns are the primaries' XYZ; white has Y = 1).
    pub rgb_to_xyz: DMat3,
    /// XYZ → RGB, the inverse of `rgb_to_xyz`.
    pub xyz_to_rgb: DMat3,
}

/// The normalised primary matrix of SMPTE RP 177 for primaries `p` and white `w`.
#[must_use]
pub fn normalised_primary_matrix(p: [DVec2; 3], w: DVec2) -> DMat3 {
    let col = |c: DVec2| DVec3::new(c.x / c.y, 1.0, (1.0 - c.x - c.y) / c.y);
    let primaries = DMat3::from_cols(col(p[0]), col(p[1]), col(p[2]));
    let scale = primaries.inverse() * xy_to_xyz(w, 1.0);
    primaries * DMat3::from_diagonal(scale)
}

macro_rules! static_space {
    ($fn:ident, $name:literal, $doc:literal, [$r:expr, $g:expr, $b:expr], $w:expr) => {
        #[doc = $doc]
        #[must_use]
        pub fn $fn() -> &'static RgbSpace {
            static CELL: OnceLock<RgbSpace> = OnceLock::new();
            CELL.get_or_init(|| {
                let xy = |c: [f64; 2]| DVec2::new(c[0], c[1]);
                RgbSpace::from_chromaticities($name, xy($r), xy($g), xy($b), $w)
            })
        }
    };
}

impl RgbSpace {
    /// Builds a space from the xy of its primaries and white, deriving both matrices.
    #[must_use]
    pub fn from_chromaticities(
        name: impl Into<String>,
        r: DVec2,
        g: DVec2,
        b: DVec2,
        white: DVec2,
    ) -> RgbSpace {
        let rgb_to_xyz = normalised_primary_matrix([r, g, b], white);
        RgbSpace {
            name: name.into(),
            primaries_xy: [r, g, b],
            white_xy: white,
            rgb_to_xyz,
            xyz_to_rgb: rgb_to_xyz.inverse(),
        }
    }

    static_space!(
        srgb,
        "srgb",
        "Linear sRGB = ITU-R BT.709 primaries, D65 (IEC 61966-2-1).",
        [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]],
        D65_XY
    );
    static_space!(
        display_p3,
        "display-p3",
        "Display P3: P3 primaries with D65 (SMPTE EG 432-1).",
        [[0.680, 0.320], [0.265, 0.690], [0.150, 0.060]],
        D65_XY
    );
    static_space!(
        dci_p3,
        "dci-p3",
        "DCI-P3: P3 primaries with the DCI white (0.314, 0.351) (SMPTE RP 431-2).",
        [[0.680, 0.320], [0.265, 0.690], [0.150, 0.060]],
        DCI_WHITE_XY
    );
    static_space!(
        rec2020,
        "rec2020",
        "ITU-R BT.2020 (and BT.2100) primaries, D65.",
        [[0.708, 0.292], [0.170, 0.797], [0.131, 0.046]],
        D65_XY
    );
    static_space!(
        acescg,
        "acescg",
        "ACEScg: AP1 primaries, ACES white (ACES S-2014-004).",
        [[0.713, 0.293], [0.165, 0.830], [0.128, 0.044]],
        ACES_WHITE_XY
    );
    static_space!(
        aces2065_1,
        "aces2065-1",
        "ACES2065-1: AP0 primaries, ACES white (SMPTE ST 2065-1).",
        [[0.7347, 0.2653], [0.0, 1.0], [0.0001, -0.0770]],
        ACES_WHITE_XY
    );
    static_space!(
        adobe_rgb,
        "adobe-rgb",
        "Adobe RGB (1998), D65 (Adobe RGB (1998) Color Image Encoding, 2005).",
        [[0.64, 0.33], [0.21, 0.71], [0.15, 0.06]],
        D65_XY
    );

    /// Every built-in space, in [`SPACE_NAMES`] order.
    #[must_use]
    pub fn builtins() -> [&'static RgbSpace; 7] {
        [
            RgbSpace::srgb(),
            RgbSpace::display_p3(),
            RgbSpace::dci_p3(),
            RgbSpace::rec2020(),
            RgbSpace::acescg(),
            RgbSpace::aces2065_1(),
            RgbSpace::adobe_rgb(),
        ]
    }

    /// Looks a built-in space up by name (case-insensitive, `_`/space = `-`): `srgb`, `rec709`,
    /// `linear-srgb`, `p3`, `display-p3`, `dci-p3`, `rec2020`, `bt2020`, `acescg`, `ap1`,
    /// `aces2065-1`, `ap0`, `aces`, `adobe-rgb`, `adobe-rgb-1998`.
    ///
    /// # Errors
    /// [`ColorError::UnknownName`] with the nearest known names.
    pub fn by_name(name: &str) -> Result<&'static RgbSpace, ColorError> {
        let key = name
            .trim()
            .to_ascii_lowercase()
            .replace(['_', ' ', '.'], "-");
        Ok(match key.as_str() {
            "srgb" | "rec709" | "rec-709" | "bt709" | "bt-709" | "linear-srgb" | "srgb-linear"
            | "lin-srgb" => RgbSpace::srgb(),
            "p3" | "display-p3" | "p3-d65" | "displayp3" => RgbSpace::display_p3(),
            "dci-p3" | "dcip3" | "p3-dci" => RgbSpace::dci_p3(),
            "rec2020" | "rec-2020" | "bt2020" | "bt-2020" | "rec2100" | "bt2100" => {
                RgbSpace::rec2020()
            }
            "acescg" | "ap1" | "aces-cg" => RgbSpace::acescg(),
            "aces2065-1" | "aces" | "ap0" | "aces2065" => RgbSpace::aces2065_1(),
            "adobe-rgb" | "adobergb" | "adobe-rgb-1998" | "adobe" => RgbSpace::adobe_rgb(),
            _ => return Err(ColorError::unknown("colour space", name, &SPACE_NAMES)),
        })
    }

    /// White point XYZ with Y = 1.
    #[must_use]
    pub fn white_xyz(&self) -> DVec3 {
        xy_to_xyz(self.white_xy, 1.0)
    }

    /// Luminance coefficients: the Y row of `rgb_to_xyz`, so Y = k · RGB. For sRGB
    /// (0.2126, 0.7152, 0.0722) to 4 decimals (ITU-R BT.709 item 3.2).
    #[must_use]
    pub fn luminance_coefficients(&self) -> DVec3 {
        self.rgb_to_xyz.row(1)
    }

    /// `rgb_to_xyz` as f32, for the renderer.
    #[must_use]
    pub fn rgb_to_xyz_f32(&self) -> Mat3 {
        self.rgb_to_xyz.as_mat3()
    }

    /// `xyz_to_rgb` as f32, for the renderer.
    #[must_use]
    pub fn xyz_to_rgb_f32(&self) -> Mat3 {
        self.xyz_to_rgb.as_mat3()
    }
}

/// The RGB → RGB matrix from `from` to `to`. With `adaptation` and different whites, colours
/// are adapted from `from`'s white to `to`'s (so `from` white maps to `to` white); with `None`
/// the conversion is colorimetric (same XYZ), and `from` white generally is not `to` white.
#[must_use]
pub fn conversion_matrix(
    from: &RgbSpace,
    to: &RgbSpace,
    adaptation: Option<ChromaticAdaptation>,
) -> DMat3 {
    match adaptation {
        Some(method) if from.white_xy != to.white_xy => {
            to.xyz_to_rgb
                * adaptation_matrix(method, from.white_xyz(), to.white_xyz())
                * from.rgb_to_xyz
        }
        _ => to.xyz_to_rgb * from.rgb_to_xyz,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_matches_iec_61966_2_1_to_4_decimals() {
        // IEC 61966-2-1 publishes the sRGB matrix rounded to 4 decimals.
        let m = RgbSpace::srgb().rgb_to_xyz;
        let iec = [
            [0.4124, 0.3576, 0.1805],
            [0.2126, 0.7152, 0.0722],
            [0.0193, 0.1192, 0.9505],
        ];
        for (i, row) in iec.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert!((m.row(i)[j] - v).abs() < 5e-5 + 1e-12, "({i},{j})");
            }
        }
        let k = RgbSpace::srgb().luminance_coefficients();
        assert!(
            (k - DVec3::new(0.2126, 0.7152, 0.0722)).abs().max_element() < 5e-5,
            "{k}"
        );
    }

    #[test]
    fn white_is_rgb_one() {
        for space in RgbSpace::builtins() {
            let w = space.rgb_to_xyz * DVec3::ONE;
            assert!(
                (w - space.white_xyz()).abs().max_element() < 1e-12,
                "{}",
                space.name
            );
            assert!((space.xyz_to_rgb * space.rgb_to_xyz - DMat3::IDENTITY)
                .abs_diff_eq(DMat3::ZERO, 1e-12));
            assert!(std::ptr::eq(RgbSpace::by_name(&space.name).unwrap(), space));
        }
    }

    #[test]
    fn conversion_with_and_without_adaptation() {
        let (p3, dci) = (RgbSpace::display_p3(), RgbSpace::dci_p3());
        // Same primaries, different white: without adaptation white moves, with it, it doesn't.
        let adapted = conversion_matrix(p3, dci, Some(ChromaticAdaptation::Bradford));
        assert!((adapted * DVec3::ONE - DVec3::ONE).abs().max_element() < 1e-12);
        let plain = conversion_matrix(p3, dci, None);
        assert!((plain * DVec3::ONE - DVec3::ONE).abs().max_element() > 1e-2);
        // XYZ is preserved by the colorimetric conversion.
        let rgb = DVec3::new(0.2, 0.5, 0.9);
        assert!(
            (dci.rgb_to_xyz * (plain * rgb) - p3.rgb_to_xyz * rgb)
                .abs()
                .max_element()
                < 1e-12
        );
    }

    #[test]
    fn unknown_space() {
        let e = RgbSpace::by_name("rec2021").unwrap_err().to_string();
        assert!(e.contains("nearest: rec2020"), "{e}");
        assert_eq!(RgbSpace::by_name("Linear_sRGB").unwrap().name, "srgb");
    }
}
