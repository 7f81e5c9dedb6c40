//! Display encodings: display-linear light (units of the display's reference white) → the
//! signal a display expects, with its primaries, peak and file container.
//!
//! | `--display` | primaries | signal | reference white / peak | file |
//! | --- | --- | --- | --- | --- |
//! | `srgb` | BT.709 / D65 | IEC 61966-2-1 piecewise | 80 cd/m² (IEC reference display) / = white | PNG `sRGB` |
//! | `bt1886[:lw=100,lb=0.1]` | BT.709 | inverse ITU-R BT.1886 EOTF for L_W, L_B cd/m² | L_W | PNG `gAMA`/`cICP` 1/1 |
//! | `gamma2.2` | BT.709 | `L^(1/2.2)` | 80 cd/m² | PNG `gAMA`/`cICP` 1/4 |
//! | `hdr10[:peak=1000,white=203]` | BT.2020 | SMPTE ST 2084 PQ, absolute | 203 cd/m² (ITU-R BT.2408) / peak | 16-bit PNG `cICP` 9/16/0/1 |
//! | `hlg[:peak=1000,white=203]` | BT.2020 | inverse BT.2100 HLG EOTF, system gamma for the peak | 203 cd/m² (75 % HLG at 1000 cd/m²) / peak | 16-bit PNG `cICP` 9/18/0/1 |
//! | `scrgb[:white=80,peak=1000]` | BT.709 | linear, 1.0 = 80 cd/m² (IEC 61966-2-2) | `white` cd/m² / peak | half-float EXR |

use std::str::FromStr;

use glam::DVec3;

use super::options::{parse_params, split_name};
use super::transfer::{
    bt1886_inverse_eotf, gamma_encode, hlg_inverse_eotf, pq_inverse_eotf, srgb_encode,
};
use super::{DisplayError, DisplayLinear, Encoded};
use crate::color::RgbSpace;
use crate::io::PngColour;

/// Names accepted by `--display`.
pub const DISPLAY_NAMES: [&str; 6] = ["srgb", "bt1886", "gamma2.2", "hdr10", "hlg", "scrgb"];

/// scRGB's unit luminance (IEC 61966-2-2): 1.0 = 80 cd/m².
pub const SCRGB_UNIT_CD_M2: f64 = 80.0;

/// A display encoding (see the module table).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DisplayEncoding {
    /// sRGB SDR.
    #[default]
    Srgb,
    /// Rec.709 on a BT.1886 display.
    Bt1886 {
        /// White luminance L_W, cd/m².
        lw_cd_m2: f64,
        /// Black luminance L_B, cd/m².
        lb_cd_m2: f64,
    },
    /// Pure gamma 2.2.
    Gamma22,
    /// HDR10 (PQ, Rec.2020).
    Hdr10 {
        /// Display peak, cd/m².
        peak_cd_m2: f64,
        /// Luminance of reference (graphics) white, cd/m².
        white_cd_m2: f64,
    },
    /// HLG (Rec.2020).
    Hlg {
        /// Nominal display peak L_W, cd/m².
        peak_cd_m2: f64,
        /// Luminance of reference white, cd/m².
        white_cd_m2: f64,
    },
    /// Linear scRGB in a half-float EXR.
    Scrgb {
        /// Luminance of reference white, cd/m².
        white_cd_m2: f64,
        /// Peak the tone curve rolls off to, cd/m².
        peak_cd_m2: f64,
    },
}

impl FromStr for DisplayEncoding {
    type Err = DisplayError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, rest) = split_name(s);
        let mut p = parse_params("--display", s, rest)?;
        let nits = 1e-3..=10_000.0;
        let d = match name.as_str() {
            "srgb" | "sdr" => DisplayEncoding::Srgb,
            "bt1886" | "rec709" | "bt709" => {
                let lw_cd_m2 = p.in_range("lw", 100.0, nits.clone())?;
                let lb_cd_m2 = p.in_range("lb", 0.1, 0.0..=10_000.0)?;
                if lb_cd_m2 >= lw_cd_m2 {
                    return Err(DisplayError::option("--display", s, "lb must be below lw"));
                }
                DisplayEncoding::Bt1886 { lw_cd_m2, lb_cd_m2 }
            }
            "gamma2.2" | "gamma22" => DisplayEncoding::Gamma22,
            "hdr10" | "pq" => {
                let peak_cd_m2 = p.in_range("peak", 1000.0, nits.clone())?;
                let white_cd_m2 = p.in_range("white", 203.0, nits)?;
                if white_cd_m2 > peak_cd_m2 {
                    return Err(DisplayError::option(
                        "--display",
                        s,
                        "white must not exceed peak",
                    ));
                }
                DisplayEncoding::Hdr10 {
                    peak_cd_m2,
                    white_cd_m2,
                }
            }
            "hlg" => {
                let peak_cd_m2 = p.in_range("peak", 1000.0, nits.clone())?;
                let white_cd_m2 = p.in_range("white", 203.0, nits)?;
                if white_cd_m2 > peak_cd_m2 {
                    return Err(DisplayError::option(
                        "--display",
                        s,
                        "white must not exceed peak",
                    ));
                }
                DisplayEncoding::Hlg {
                    peak_cd_m2,
                    white_cd_m2,
                }
            }
            "scrgb" => {
                let white_cd_m2 = p.in_range("white", SCRGB_UNIT_CD_M2, nits.clone())?;
                let peak_cd_m2 = p.in_range("peak", 1000.0, nits)?;
                if white_cd_m2 > peak_cd_m2 {
                    return Err(DisplayError::option(
                        "--display",
                        s,
                        "white must not exceed peak",
                    ));
                }
                DisplayEncoding::Scrgb {
                    white_cd_m2,
                    peak_cd_m2,
                }
            }
            _ => {
                return Err(DisplayError::UnknownName {
                    what: "display (--display)",
                    given: s.to_string(),
                    valid: DISPLAY_NAMES.join(", "),
                })
            }
        };
        p.finish()?;
        Ok(d)
    }
}

impl DisplayEncoding {
    /// The display's RGB primaries.
    #[must_use]
    pub fn space(&self) -> &'static RgbSpace {
        match self {
            DisplayEncoding::Hdr10 { .. } | DisplayEncoding::Hlg { .. } => RgbSpace::rec2020(),
            _ => RgbSpace::srgb(),
        }
    }

    /// Luminance in cd/m² of display-linear 1.0 (reference white).
    #[must_use]
    pub fn white_cd_m2(&self) -> f64 {
        match *self {
            DisplayEncoding::Srgb | DisplayEncoding::Gamma22 => 80.0,
            DisplayEncoding::Bt1886 { lw_cd_m2, .. } => lw_cd_m2,
            DisplayEncoding::Hdr10 { white_cd_m2, .. }
            | DisplayEncoding::Hlg { white_cd_m2, .. }
            | DisplayEncoding::Scrgb { white_cd_m2, .. } => white_cd_m2,
        }
    }

    /// The display peak in units of reference white (1 for SDR).
    #[must_use]
    pub fn peak(&self) -> f64 {
        match *self {
            DisplayEncoding::Hdr10 {
                peak_cd_m2,
                white_cd_m2,
            }
            | DisplayEncoding::Hlg {
                peak_cd_m2,
                white_cd_m2,
            }
            | DisplayEncoding::Scrgb {
                peak_cd_m2,
                white_cd_m2,
            } => peak_cd_m2 / white_cd_m2,
            _ => 1.0,
        }
    }

    /// Whether the output is a (half-float) EXR rather than a PNG.
    #[must_use]
    pub fn is_exr(&self) -> bool {
        matches!(self, DisplayEncoding::Scrgb { .. })
    }

    /// Whether the output must be 16-bit (HDR signals).
    #[must_use]
    pub fn needs_16_bit(&self) -> bool {
        matches!(
            self,
            DisplayEncoding::Hdr10 { .. } | DisplayEncoding::Hlg { .. }
        )
    }

    /// The PNG colour tag, for PNG outputs.
    #[must_use]
    pub fn png_colour(&self) -> Option<PngColour> {
        match self {
            DisplayEncoding::Srgb => Some(PngColour::Srgb),
            DisplayEncoding::Bt1886 { .. } => Some(PngColour::Bt1886),
            DisplayEncoding::Gamma22 => Some(PngColour::Gamma22),
            DisplayEncoding::Hdr10 { .. } => Some(PngColour::Bt2100Pq),
            DisplayEncoding::Hlg { .. } => Some(PngColour::Bt2100Hlg),
            DisplayEncoding::Scrgb { .. } => None,
        }
    }

    /// Encodes display-linear light (units of reference white, in [0, peak]) to the signal:
    /// 0–1 for PNG encodings, linear scRGB values for `scrgb`.
    #[must_use]
    pub fn encode(&self, light: DisplayLinear) -> Encoded {
        let v = light.0.max(DVec3::ZERO);
        let per = |f: &dyn Fn(f64) -> f64| DVec3::new(f(v.x), f(v.y), f(v.z));
        Encoded(match *self {
            DisplayEncoding::Srgb => per(&|c| srgb_encode(c.min(1.0))),
            DisplayEncoding::Gamma22 => per(&|c| gamma_encode(c.min(1.0), 2.2)),
            DisplayEncoding::Bt1886 { lw_cd_m2, lb_cd_m2 } => {
                per(&|c| bt1886_inverse_eotf(c.min(1.0) * lw_cd_m2, lw_cd_m2, lb_cd_m2).min(1.0))
            }
            DisplayEncoding::Hdr10 {
                peak_cd_m2,
                white_cd_m2,
            } => per(&|c| pq_inverse_eotf((c * white_cd_m2).min(peak_cd_m2))),
            DisplayEncoding::Hlg {
                peak_cd_m2,
                white_cd_m2,
            } => {
                let f = (v * white_cd_m2).min(DVec3::splat(peak_cd_m2));
                DVec3::from_array(hlg_inverse_eotf(f.to_array(), peak_cd_m2, 0.0)).min(DVec3::ONE)
            }
            DisplayEncoding::Scrgb {
                white_cd_m2,
                peak_cd_m2,
            } => (v * white_cd_m2).min(DVec3::splat(peak_cd_m2)) / SCRGB_UNIT_CD_M2,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::display::transfer::{hlg_eotf, pq_eotf};

    #[test]
    fn reference_whites_land_where_the_standards_put_them() {
        // BT.2408: HDR reference white 203 cd/m² ↔ PQ 0.5807 (reference_values.json pq_st2084 "203"),
        // and 75 % HLG at a 1000 cd/m² display.
        let pq = DisplayEncoding::Hdr10 {
            peak_cd_m2: 1000.0,
            white_cd_m2: 203.0,
        }
        .encode(DisplayLinear(DVec3::ONE));
        assert!((pq.0.x - 0.580_688_881_041_610_9).abs() < 1e-9);
        let hlg = DisplayEncoding::Hlg {
            peak_cd_m2: 1000.0,
            white_cd_m2: 203.0,
        }
        .encode(DisplayLinear(DVec3::ONE));
        assert!((hlg.0.x - 0.75).abs() < 2e-3, "{}", hlg.0.x);
        // sRGB: 0.18 → 0.46136 (IEC 61966-2-1; reference_values srgb_transfer).
        let s = DisplayEncoding::Srgb.encode(DisplayLinear(DVec3::splat(0.18)));
        assert!((s.0.x - 0.461_356_129_500_441_6).abs() < 1e-12);
        // scRGB: 1.0 = 80 cd/m²; 203 cd/m² white → 2.5375.
        let sc = DisplayEncoding::Scrgb {
            white_cd_m2: 203.0,
            peak_cd_m2: 1000.0,
        }
        .encode(DisplayLinear(DVec3::ONE));
        assert!((sc.0.x - 203.0 / 80.0).abs() < 1e-12);
    }

    #[test]
    fn hdr_encodings_invert_to_absolute_luminance() {
        let hdr10 = DisplayEncoding::Hdr10 {
            peak_cd_m2: 1000.0,
            white_cd_m2: 203.0,
        };
        let hlg = DisplayEncoding::Hlg {
            peak_cd_m2: 1000.0,
            white_cd_m2: 203.0,
        };
        for y in [0.001, 0.1, 0.5, 1.0, 2.0, 4.9] {
            let n = hdr10.encode(DisplayLinear(DVec3::splat(y))).0.x;
            assert!((pq_eotf(n) - y * 203.0).abs() < 1e-6 * y * 203.0);
            let e = hlg.encode(DisplayLinear(DVec3::splat(y))).0;
            let back = hlg_eotf(e.to_array(), 1000.0, 0.0);
            assert!(
                (back[1] - y * 203.0).abs() < 1e-6 * y * 203.0,
                "{y}: {back:?}"
            );
        }
    }

    #[test]
    fn unknown_display_lists_valid_ones() {
        let err = "hdr12".parse::<DisplayEncoding>().unwrap_err().to_string();
        assert!(
            err.contains("hdr12") && err.contains("srgb, bt1886, gamma2.2, hdr10, hlg, scrgb"),
            "{err}"
        );
        assert!("hdr10:peak=100,white=203"
            .parse::<DisplayEncoding>()
            .is_err());
        assert_eq!(
            "hdr10:peak=4000".parse::<DisplayEncoding>().unwrap(),
            DisplayEncoding::Hdr10 {
                peak_cd_m2: 4000.0,
                white_cd_m2: 203.0
            }
        );
    }
}
