//! Gamut mapping into the display's RGB cube `[0, peak]³` (display-linear, units of reference
//! white), applied after the tone curve and the conversion to the display primaries — the two
//! steps that leave colours outside the display gamut (a luminance-based curve pushes saturated
//! colours past 1; a wide-gamut scene colour is negative in a smaller display space).
//!
//! - `clip`: clamp each channel (changes hue and luminance of out-of-gamut colours).
//! - `desaturate`: move the colour along the line to the achromatic colour of the same
//!   luminance, `c' = Y + t (c − Y)`, with the largest `t ∈ [0, 1]` that is inside. In linear
//!   RGB that line keeps the dominant wavelength (constant hue in the chromaticity diagram) and
//!   the luminance; colours with `Y` above the peak become peak white.
//! - `compress[:threshold=0.8,power=1.2]`: the same line, but a smooth compression of the
//!   relative chroma `q = 1/t_boundary` (0 on the neutral axis, 1 on the gamut boundary): `q` is
//!   unchanged below the threshold and above it follows the curve of the ACES 1.3 Reference
//!   Gamut Compression (ACES S-2020-001) `q' = t + (q−t) / (1 + ((q−t)/(1−t))^p)^(1/p)`, which
//!   approaches the boundary asymptotically, so in-gamut colours near the edge move a little and
//!   far-out colours keep their chroma ordering instead of piling up on the boundary.
//!
//! The same mappers with an unbounded top are used before the tone curve to remove the
//! negative components of out-of-gamut scene colours; `compress` then also compresses, once,
//! the relative chroma above its threshold towards the non-negative boundary (in scene-linear,
//! where ACES applies its gamut compression). After the tone curve, which can push a colour
//! past the peak, `compress` gives way to `desaturate` ([`GamutMap::after_tone_curve`]): a
//! second compression would desaturate every colour near the edge twice (a display primary at
//! half intensity, linear (0.5, 0, 0), came out as (0.453, 0.013, 0.013) instead of
//! (0.466, 0.009, 0.009)).

use std::str::FromStr;

use glam::DVec3;

use super::options::{parse_params, split_name};
use super::DisplayError;

/// Names accepted by `--gamut-map`.
pub const GAMUT_MAP_NAMES: [&str; 3] = ["clip", "desaturate", "compress"];

/// A gamut mapping method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GamutMap {
    /// Per-channel clamp.
    Clip,
    /// Luminance-preserving desaturation to the boundary.
    Desaturate,
    /// Smooth luminance-preserving chroma compression.
    Compress {
        /// Relative chroma where compression starts (0–1).
        threshold: f64,
        /// Power of the compression curve (> 0).
        power: f64,
    },
}

impl Default for GamutMap {
    fn default() -> Self {
        GamutMap::Compress {
            threshold: 0.8,
            power: 1.2,
        }
    }
}

impl FromStr for GamutMap {
    type Err = DisplayError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, rest) = split_name(s);
        let mut p = parse_params("--gamut-map", s, rest)?;
        let map = match name.as_str() {
            "clip" => GamutMap::Clip,
            "desaturate" => GamutMap::Desaturate,
            "compress" => GamutMap::Compress {
                threshold: p.in_range("threshold", 0.8, 0.0..=0.999)?,
                power: p.in_range("power", 1.2, 0.1..=10.0)?,
            },
            _ => {
                return Err(DisplayError::UnknownName {
                    what: "gamut mapping (--gamut-map)",
                    given: s.to_string(),
                    valid: GAMUT_MAP_NAMES.join(", "),
                })
            }
        };
        p.finish()?;
        Ok(map)
    }
}

/// The largest `t ≥ 0` with `y + t·d` inside `[0, top]³` (∞ if `d = 0`).
fn boundary_t(y: f64, d: DVec3, top: f64) -> f64 {
    let mut t = f64::INFINITY;
    for c in d.to_array() {
        if c > 0.0 && top.is_finite() {
            t = t.min((top - y) / c);
        } else if c < 0.0 {
            t = t.min(-y / c);
        }
    }
    t.max(0.0)
}

impl GamutMap {
    /// The mapper for the display-referred pass after the tone curve: `compress` has already
    /// compressed chroma in the scene-referred pass, so there it only desaturates what the
    /// curve pushed out of `[0, peak]³`; the others are themselves.
    #[must_use]
    pub fn after_tone_curve(&self) -> GamutMap {
        match self {
            GamutMap::Compress { .. } => GamutMap::Desaturate,
            other => *other,
        }
    }

    /// Maps `rgb` into `[0, top]³` (`top = f64::INFINITY` removes only negative components),
    /// keeping its luminance `luminance · rgb` where the method is luminance-preserving.
    #[must_use]
    pub fn map(&self, rgb: DVec3, luminance: DVec3, top: f64) -> DVec3 {
        let inside = rgb.min_element() >= 0.0 && rgb.max_element() <= top;
        if inside && !matches!(self, GamutMap::Compress { .. }) {
            return rgb;
        }
        if !rgb.is_finite() {
            return DVec3::ZERO;
        }
        match *self {
            GamutMap::Clip => rgb.clamp(DVec3::ZERO, DVec3::splat(top)),
            GamutMap::Desaturate | GamutMap::Compress { .. } => {
                let y = luminance.dot(rgb);
                if y <= 0.0 {
                    return DVec3::ZERO;
                }
                if y >= top {
                    return DVec3::splat(top);
                }
                let d = rgb - DVec3::splat(y);
                let t_boundary = boundary_t(y, d, top);
                let t = match *self {
                    GamutMap::Desaturate => t_boundary.min(1.0),
                    GamutMap::Compress { threshold, power } => {
                        if !t_boundary.is_finite() {
                            return rgb;
                        }
                        let q = 1.0 / t_boundary.max(1e-300);
                        if q <= threshold {
                            1.0
                        } else {
                            let s = 1.0 - threshold;
                            let e = (q - threshold) / s;
                            let q_new = threshold
                                + (q - threshold) / (1.0 + e.powf(power)).powf(1.0 / power);
                            (q_new / q).min(1.0)
                        }
                    }
                    GamutMap::Clip => unreachable!(),
                };
                (DVec3::splat(y) + d * t).clamp(DVec3::ZERO, DVec3::splat(top))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const K709: DVec3 = DVec3::new(0.2126, 0.7152, 0.0722);

    #[test]
    fn in_gamut_colours_are_untouched_by_clip_and_desaturate() {
        for c in [DVec3::new(0.2, 0.5, 0.9), DVec3::ZERO, DVec3::ONE] {
            assert_eq!(GamutMap::Clip.map(c, K709, 1.0), c);
            assert_eq!(GamutMap::Desaturate.map(c, K709, 1.0), c);
        }
        // Compress leaves colours below the threshold alone (grey, pastel).
        let pastel = DVec3::new(0.5, 0.45, 0.4);
        assert_eq!(GamutMap::default().map(pastel, K709, 1.0), pastel);
    }

    #[test]
    fn desaturate_keeps_luminance_and_hue_line() {
        let c = DVec3::new(1.4, 0.3, -0.05);
        let out = GamutMap::Desaturate.map(c, K709, 1.0);
        assert!(
            out.min_element() >= 0.0 && out.max_element() <= 1.0 + 1e-12,
            "{out}"
        );
        assert!((K709.dot(out) - K709.dot(c)).abs() < 1e-12);
        // On the line from grey: (out − Y) ∥ (c − Y).
        let y = K709.dot(c);
        let (a, b) = (out - DVec3::splat(y), c - DVec3::splat(y));
        assert!(a.cross(b).length() < 1e-12 * b.length_squared().max(1.0));
        // It lands on the boundary (one channel at 0 or 1).
        assert!(out.max_element() > 1.0 - 1e-12 || out.min_element() < 1e-12);
        // Too bright for any colour: white.
        assert_eq!(
            GamutMap::Desaturate.map(DVec3::new(3.0, 2.0, 1.5), K709, 1.0),
            DVec3::ONE
        );
    }

    #[test]
    fn compress_is_smooth_monotone_and_inside() {
        let map = GamutMap::default();
        let y = 0.4;
        let mut prev_chroma = 0.0;
        for i in 0..=400 {
            // Walk from grey outward along a red direction far past the boundary.
            let s = i as f64 * 0.01;
            let dir = DVec3::new(1.0, -0.2, -0.3);
            let dir = dir - DVec3::splat(K709.dot(dir));
            let c = DVec3::splat(y) + dir * s;
            let out = map.map(c, K709, 1.0);
            assert!(
                out.min_element() >= -1e-12 && out.max_element() <= 1.0 + 1e-12,
                "{c} → {out}"
            );
            assert!((K709.dot(out) - y).abs() < 1e-9, "luminance changed: {out}");
            let chroma = (out - DVec3::splat(y)).length();
            assert!(
                chroma >= prev_chroma - 1e-12,
                "chroma ordering broken at {s}"
            );
            prev_chroma = chroma;
        }
        // Negative-only mode (top = ∞) for scene-referred values.
        let out = map.map(DVec3::new(5.0, -0.5, 0.2), K709, f64::INFINITY);
        assert!(out.min_element() >= 0.0);
    }

    #[test]
    fn unknown_method_lists_valid_ones() {
        let err = "squash".parse::<GamutMap>().unwrap_err().to_string();
        assert!(err.contains("clip, desaturate, compress"), "{err}");
    }
}
