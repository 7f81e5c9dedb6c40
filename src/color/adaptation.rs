//! Chromatic adaptation transforms of the von Kries type: XYZ → cone-like space (matrix M_A),
//! scale each channel by the ratio of destination to source white, back to XYZ
//! (CIE 160:2004; Fairchild, *Color Appearance Models*, 3rd ed., ch. 9).
//!
//! - von Kries: the Hunt–Pointer–Estévez cone matrix in its D65-normalised form (as used by
//!   CIECAM97s/CIECAM02 and colour-science; the normalisation cancels in the adaptation matrix).
//! - Bradford: Lam (1985) / Luo & Rigg, the linearised form used by ICC v4 (ICC.1:2010 Annex E).
//! - CAT02: CIECAM02's M_CAT02 (CIE 159:2004), complete adaptation (D = 1).
//!
//! The cone matrices are definitions from those sources; the adaptation matrix is derived.

use glam::{DMat3, DVec3};

use super::ColorError;

/// Method for chromatic adaptation between two white points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChromaticAdaptation {
    /// von Kries scaling in Hunt–Pointer–Estévez cone space.
    VonKries,
    /// Bradford (linearised), as in ICC profiles.
    Bradford,
    /// CAT02 (CIECAM02), full adaptation.
    Cat02,
}

/// Names accepted by [`ChromaticAdaptation::by_name`].
pub const ADAPTATION_NAMES: [&str; 3] = ["von-kries", "bradford", "cat02"];

impl ChromaticAdaptation {
    /// Parses `von-kries`, `bradford`, `cat02` (case-insensitive).
    ///
    /// # Errors
    /// [`ColorError::UnknownName`] with the nearest known names.
    pub fn by_name(name: &str) -> Result<ChromaticAdaptation, ColorError> {
        match name
            .trim()
            .to_ascii_lowercase()
            .replace(['_', ' '], "-")
            .as_str()
        {
            "von-kries" | "vonkries" | "hpe" => Ok(ChromaticAdaptation::VonKries),
            "bradford" => Ok(ChromaticAdaptation::Bradford),
            "cat02" => Ok(ChromaticAdaptation::Cat02),
            _ => Err(ColorError::unknown(
                "chromatic adaptation",
                name,
                &ADAPTATION_NAMES,
            )),
        }
    }

    /// The XYZ → cone-space matrix M_A.
    #[must_use]
    pub fn cone_matrix(self) -> DMat3 {
        // Rows as published; glam takes columns, so build from rows by transposing.
        let rows = match self {
            // Hunt–Pointer–Estévez, D65-normalised (Fairchild 2013, §9.5; CIE 159:2004 eq. 13).
            ChromaticAdaptation::VonKries => [
                [0.40024, 0.70760, -0.08081],
                [-0.22630, 1.16532, 0.04570],
                [0.0, 0.0, 0.91822],
            ],
            // Bradford (Lam 1985; ICC.1:2010 Annex E.3).
            ChromaticAdaptation::Bradford => [
                [0.8951, 0.2664, -0.1614],
                [-0.7502, 1.7135, 0.0367],
                [0.0389, -0.0685, 1.0296],
            ],
            // CAT02 (CIE 159:2004, eq. 7).
            ChromaticAdaptation::Cat02 => [
                [0.7328, 0.4296, -0.1624],
                [-0.7036, 1.6975, 0.0061],
                [0.0030, 0.0136, 0.9834],
            ],
        };
        DMat3::from_cols_array_2d(&rows).transpose()
    }
}

/// The XYZ → XYZ matrix that maps colours seen under `src_white_xyz` to corresponding colours
/// under `dst_white_xyz`: `M_A⁻¹ · diag(M_A w_dst / M_A w_src) · M_A`. The whites may have any
/// common scale; only their ratio per cone channel matters.
#[must_use]
pub fn adaptation_matrix(
    method: ChromaticAdaptation,
    src_white_xyz: DVec3,
    dst_white_xyz: DVec3,
) -> DMat3 {
    let m = method.cone_matrix();
    let gain = (m * dst_white_xyz) / (m * src_white_xyz);
    m.inverse() * DMat3::from_diagonal(gain) * m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bradford_d65_to_d50_matches_lindbloom() {
        // Lindbloom's published Bradford D65 → D50 matrix (brucelindbloom.com, "Chromatic
        // Adaptation"), with his whites D65 = (0.95047, 1, 1.08883), D50 = (0.96422, 1, 0.82521).
        let d65 = DVec3::new(0.95047, 1.0, 1.08883);
        let d50 = DVec3::new(0.96422, 1.0, 0.82521);
        let m = adaptation_matrix(ChromaticAdaptation::Bradford, d65, d50);
        let expected = [
            [1.0478112, 0.0228866, -0.0501270],
            [0.0295424, 0.9904844, -0.0170491],
            [-0.0092345, 0.0150436, 0.7521316],
        ];
        for (i, row) in expected.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                assert!(
                    (m.row(i)[j] - e).abs() < 2e-7,
                    "({i},{j}) {} vs {e}",
                    m.row(i)[j]
                );
            }
        }
    }

    #[test]
    fn white_maps_to_white_for_every_method() {
        let a = DVec3::new(1.09850, 1.0, 0.35585);
        let d65 = DVec3::new(0.95047, 1.0, 1.08883);
        for method in [
            ChromaticAdaptation::VonKries,
            ChromaticAdaptation::Bradford,
            ChromaticAdaptation::Cat02,
        ] {
            let m = adaptation_matrix(method, a, d65);
            assert!((m * a - d65).abs().max_element() < 1e-12, "{method:?}");
            let same = adaptation_matrix(method, d65, d65);
            assert!((same - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-12));
        }
        // This HPE form is normalised so that D65 gives equal cone responses.
        let lms = ChromaticAdaptation::VonKries.cone_matrix() * d65;
        // (to the 5-decimal rounding of the published matrix).
        assert!((lms - DVec3::ONE).abs().max_element() < 3e-4, "{lms}");
    }

    #[test]
    fn names() {
        assert_eq!(
            ChromaticAdaptation::by_name("CAT02").unwrap(),
            ChromaticAdaptation::Cat02
        );
        assert!(ChromaticAdaptation::by_name("bradfrod")
            .unwrap_err()
            .to_string()
            .contains("bradford"));
    }
}
