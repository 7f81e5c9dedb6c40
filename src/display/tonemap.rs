//! Tone reproduction operators: scene-referred values (after exposure; 0.18 = middle grey) →
//! display-linear values relative to the display's reference white (1.0 = SDR white).
//!
//! Each operator is a curve `f` with `f(0) = 0`, non-decreasing, saturating at the display
//! peak `m` (in units of reference white: 1 for SDR; `peak / white`, e.g. 1000/203, for HDR).
//! Operators with a published peak parameter use it (Reinhard, extended Reinhard, Drago,
//! Frostbite); Khronos PBR Neutral keeps its toe in units of reference white and moves its
//! shoulder to the peak (`khronos_pbr_neutral`); the others have no published HDR form and are
//! stretched to the peak, `y = m · f(x / m)`, documented as such — which also stretches their
//! toes, so that on HDR displays their middle grey is darker than on SDR (aces-hill 0.04 of
//! reference white against 0.11, aces-narkowicz and lottes about half; reinhard, agx,
//! hable2010, frostbite and khronos-pbr-neutral keep it within 10 %). `aces-hill` and `agx` are
//! defined on linear sRGB: their output stays within Rec.709 on any display (colours outside
//! it are clipped to it first). `--tonemap-on rgb` applies the curve to each channel
//! (hue shifts and desaturation of bright colours, the "filmic" look); `luminance` applies it to
//! luminance Y and scales RGB by `f(Y)/Y` (hue- and saturation-preserving, may leave the gamut:
//! the gamut mapper brings such colours back).
//!
//! | name | source | scene 0.18 → (SDR) |
//! | --- | --- | --- |
//! | `clip` | — | 0.18 |
//! | `reinhard` | Reinhard et al. 2002, *Photographic Tone Reproduction*, eq. 3: `L/(1+L)` | 0.1525 |
//! | `reinhard-extended[:white=4]` | ibid. eq. 4: `L(1+L/W²)/(1+L)` | 0.1542 |
//! | `drago[:bias=0.85,lmax=<image max>]` | Drago et al. 2003, *Adaptive Logarithmic Mapping*, eq. 4, L_dmax = display peak | depends on L_wmax (0.0858 at L_wmax = 16) |
//! | `hable2010[:exposure-bias=2,white=11.2]` | Hable 2010, *Filmic Tonemapping Operators* (Uncharted 2), A–F = 0.15, 0.50, 0.10, 0.20, 0.02, 0.30 | 0.1283 |
//! | `hable-piecewise[:toe-strength=0.5,toe-length=0.5,shoulder-strength=2,shoulder-length=0.5,shoulder-angle=1,gamma=1]` | Hable 2017, *Filmic Tonemapping with Piecewise Power Curves* | 0.0665 |
//! | `day[:white=8,black=0,toe=0.2,shoulder=0.95,cross=0.4]` | Day 2012, *An efficient and user-friendly tone mapping operator* (Insomniac) | 0.1810 |
//! | `lottes[:contrast=1.6,shoulder=0.977,hdr-max=8,mid-in=0.18,mid-out=0.267]` | Lottes 2016, *Advanced Techniques and Optimization of HDR Color Pipelines* (GDC) | 0.267 |
//! | `aces-narkowicz` | Narkowicz 2015, *ACES Filmic Tone Mapping Curve* | 0.2669 |
//! | `aces-hill` | Hill 2016, BakingLab `ACES.hlsl` (RRT+ODT fit with the sRGB→AP1 matrices) | 0.1056 |
//! | `agx[:look=base\|punchy\|golden]` | Sobotka's AgX, minimal fit of Wrensch 2023 (iolite), sRGB primaries, 2.2 display EOTF | 0.2145 |
//! | `khronos-pbr-neutral` | Khronos PBR Neutral tone mapper specification (2024) | 0.14 |
//! | `frostbite[:hue-shift=0,knee=0.5]` | after Fry 2017, *HDR Color Grading and Display in Frostbite* (GDC): luminance curve in ICtCp, desaturating towards white | 0.18 |

use std::str::FromStr;

use glam::{DMat3, DVec3};

use super::options::{parse_params, split_name};
use super::DisplayError;
use crate::color::ictcp::{ictcp_to_xyz, xyz_to_ictcp};
use crate::color::space::conversion_matrix;
use crate::color::RgbSpace;
use crate::display::transfer::{pq_eotf, pq_inverse_eotf};

/// Names accepted by `--tonemap`.
pub const TONE_CURVE_NAMES: [&str; 14] = [
    "clip",
    "reinhard",
    "reinhard-extended",
    "drago",
    "hable2010",
    "hable-piecewise",
    "day",
    "lottes",
    "aces-narkowicz",
    "aces-hill",
    "agx",
    "khronos-pbr-neutral",
    "frostbite",
    "none",
];

/// Whether the curve is applied per channel or to luminance (`--tonemap-on`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ToneOn {
    /// Each RGB channel separately.
    #[default]
    Rgb,
    /// Luminance; RGB scaled by `f(Y)/Y`.
    Luminance,
}

impl FromStr for ToneOn {
    type Err = DisplayError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rgb" => Ok(ToneOn::Rgb),
            "luminance" | "lum" | "y" => Ok(ToneOn::Luminance),
            _ => Err(DisplayError::option(
                "--tonemap-on",
                s,
                "expected rgb or luminance",
            )),
        }
    }
}

/// AgX looks (Blender / Wrensch 2023), an ASC CDL applied before the display EOTF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AgxLook {
    /// No look (slope 1, power 1, saturation 1).
    Base,
    /// Power 1.35, saturation 1.4.
    Punchy,
    /// Slope (1, 0.9, 0.5), power 0.8, saturation 0.8.
    Golden,
}

/// The user parameters of Hable's 2017 piecewise power curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiecewiseParams {
    /// 0–1: how far the toe drops below the linear segment.
    pub toe_strength: f64,
    /// 0–1 (perceptual): how long the toe is.
    pub toe_length: f64,
    /// Stops of extra headroom the shoulder compresses (≥ 0).
    pub shoulder_strength: f64,
    /// 0–1: how long the shoulder is.
    pub shoulder_length: f64,
    /// 0–1: overshoot that makes the shoulder reach white at an angle.
    pub shoulder_angle: f64,
    /// Gamma applied to the curve.
    pub gamma: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    offset_x: f64,
    offset_y: f64,
    scale_x: f64,
    scale_y: f64,
    ln_a: f64,
    b: f64,
}

impl Segment {
    fn eval(&self, x: f64) -> f64 {
        let x0 = (x - self.offset_x) * self.scale_x;
        let y0 = if x0 > 0.0 {
            (self.ln_a + self.b * x0.ln()).exp()
        } else {
            0.0
        };
        y0 * self.scale_y + self.offset_y
    }
}

/// Hable's piecewise curve in direct form (toe, linear, shoulder power segments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiecewiseCurve {
    /// The user parameters it was built from.
    pub params: PiecewiseParams,
    /// White point: input that maps to 1.
    pub white: f64,
    x0: f64,
    x1: f64,
    segments: [Segment; 3],
}

impl PiecewiseCurve {
    /// Builds the curve following Hable 2017 (`CalcDirectParamsFromUser` + `CreateCurve`).
    #[must_use]
    pub fn new(params: PiecewiseParams) -> Self {
        let perceptual_gamma = 2.2;
        let toe_length = params
            .toe_length
            .clamp(0.0, 1.0)
            .powf(perceptual_gamma)
            .max(1e-5);
        let toe_strength = params.toe_strength.clamp(0.0, 1.0);
        let shoulder_angle = params.shoulder_angle.clamp(0.0, 1.0);
        let shoulder_length = params.shoulder_length.clamp(1e-5, 1.0);
        let shoulder_strength = params.shoulder_strength.max(0.0);
        let gamma = params.gamma;

        let x0 = toe_length * 0.5;
        let y0 = ((1.0 - toe_strength) * x0).max(1e-7);
        let remaining_y = 1.0 - y0;
        let initial_w = x0 + remaining_y;
        let y1_offset = (1.0 - shoulder_length) * remaining_y;
        let x1 = x0 + y1_offset;
        let y1 = y0 + y1_offset;
        let extra_w = shoulder_strength.exp2() - 1.0;
        let w = initial_w + extra_w;
        let overshoot_x = (w * 2.0) * shoulder_angle * shoulder_strength;
        let overshoot_y = 0.5 * shoulder_angle * shoulder_strength;

        // Normalise x to the white point.
        let (nx0, nx1, n_overshoot_x) = (x0 / w, x1 / w, overshoot_x / w);
        let (dx, dy) = (nx1 - nx0, y1 - y0);
        let m = if dx == 0.0 { 1.0 } else { dy / dx };
        let b = y0 - nx0 * m;
        let mid = Segment {
            offset_x: -(b / m),
            offset_y: 0.0,
            scale_x: 1.0,
            scale_y: 1.0,
            ln_a: gamma * m.ln(),
            b: gamma,
        };
        let derivative = |x: f64| gamma * m * (m * x + b).powf(gamma - 1.0);
        let toe_m = derivative(nx0);
        let shoulder_m = derivative(nx1);
        let gy0 = y0.powf(gamma).max(1e-5);
        let gy1 = y1.powf(gamma).max(1e-5);
        let g_overshoot_y = (1.0 + overshoot_y).powf(gamma) - 1.0;
        let solve = |x0: f64, y0: f64, m: f64| {
            let b = m * x0 / y0;
            (y0.ln() - b * x0.ln(), b)
        };
        let (ln_a, tb) = solve(nx0, gy0, toe_m);
        let toe = Segment {
            offset_x: 0.0,
            offset_y: 0.0,
            scale_x: 1.0,
            scale_y: 1.0,
            ln_a,
            b: tb,
        };
        let (sx0, sy0) = ((1.0 + n_overshoot_x) - nx1, (1.0 + g_overshoot_y) - gy1);
        let (ln_a, sb) = solve(sx0, sy0, shoulder_m);
        let shoulder = Segment {
            offset_x: 1.0 + n_overshoot_x,
            offset_y: 1.0 + g_overshoot_y,
            scale_x: -1.0,
            scale_y: -1.0,
            ln_a,
            b: sb,
        };
        let mut segments = [toe, mid, shoulder];
        let inv_scale = 1.0 / shoulder.eval(1.0);
        for s in &mut segments {
            s.offset_y *= inv_scale;
            s.scale_y *= inv_scale;
        }
        PiecewiseCurve {
            params,
            white: w,
            x0: nx0,
            x1: nx1,
            segments,
        }
    }

    /// Evaluates the curve at scene value `x` (not clamped).
    #[must_use]
    pub fn eval(&self, x: f64) -> f64 {
        let nx = x / self.white;
        let i = if nx < self.x0 {
            0
        } else if nx < self.x1 {
            1
        } else {
            2
        };
        self.segments[i].eval(nx)
    }

    /// The joints between the segments, in scene units (toe end, shoulder start).
    #[must_use]
    pub fn joints(&self) -> (f64, f64) {
        (self.x0 * self.white, self.x1 * self.white)
    }
}

/// A tone reproduction operator (see the module docs for sources and parameters).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum ToneCurve {
    /// Clamp at the display peak.
    Clip,
    /// Reinhard 2002 simple: `x / (1 + x/m)`.
    Reinhard,
    /// Reinhard 2002 extended with the white point `white` (scene value mapped to the peak).
    ReinhardExtended {
        /// Scene value that maps to the display peak.
        white: f64,
    },
    /// Drago 2003 adaptive logarithmic mapping.
    Drago {
        /// Bias b (0.7–0.9 recommended; 0.85 default).
        bias: f64,
        /// Maximum scene value L_wmax; `None` = the image maximum.
        scene_max: Option<f64>,
    },
    /// Hable 2010 (Uncharted 2) filmic curve.
    Hable2010 {
        /// Exposure bias applied before the curve (2.0 in Hable's post).
        exposure_bias: f64,
        /// Linear white point W (11.2).
        white: f64,
    },
    /// Hable 2017 piecewise power curve.
    HablePiecewise(PiecewiseCurve),
    /// Day 2012 (Insomniac) rational sigmoid.
    Day {
        /// White point (maps to 1).
        white: f64,
        /// Black point (maps to 0).
        black: f64,
        /// Toe strength 0–1.
        toe: f64,
        /// Shoulder strength 0–1.
        shoulder: f64,
        /// Cross-over point between toe and shoulder.
        cross: f64,
    },
    /// Lottes 2016.
    Lottes {
        /// Contrast a.
        contrast: f64,
        /// Shoulder d.
        shoulder: f64,
        /// Scene value mapped to 1.
        hdr_max: f64,
        /// Scene mid grey.
        mid_in: f64,
        /// Display value of mid grey.
        mid_out: f64,
    },
    /// Narkowicz 2015 ACES fit.
    AcesNarkowicz,
    /// Hill 2016 ACES fit with the input/output matrices.
    AcesHill,
    /// AgX with a look.
    Agx(AgxLook),
    /// Khronos PBR Neutral (the default).
    #[default]
    KhronosPbrNeutral,
    /// Frostbite-style hue-preserving luminance curve in ICtCp.
    Frostbite {
        /// 0 = hue-preserving, 1 = per-channel curve; in between blends.
        hue_shift: f64,
        /// Start of the shoulder as a fraction of the peak.
        knee: f64,
    },
}

impl FromStr for ToneCurve {
    type Err = DisplayError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, rest) = split_name(s);
        let mut p = parse_params("--tonemap", s, rest)?;
        let positive = 1e-6..=1e9;
        let curve = match name.as_str() {
            "clip" | "none" => ToneCurve::Clip,
            "reinhard" => ToneCurve::Reinhard,
            "reinhard-extended" => ToneCurve::ReinhardExtended {
                white: p.in_range("white", 4.0, positive)?,
            },
            "drago" => ToneCurve::Drago {
                bias: p.in_range("bias", 0.85, 0.5..=1.0)?,
                scene_max: match p.optional("lmax")? {
                    Some(v) if v > 0.0 => Some(v),
                    Some(v) => {
                        return Err(DisplayError::option(
                            "--tonemap",
                            s,
                            format!("lmax={v} must be positive"),
                        ))
                    }
                    None => None,
                },
            },
            "hable2010" | "hable" | "uncharted2" => ToneCurve::Hable2010 {
                exposure_bias: p.in_range("exposure-bias", 2.0, positive.clone())?,
                white: p.in_range("white", 11.2, positive)?,
            },
            "hable-piecewise" => ToneCurve::HablePiecewise(PiecewiseCurve::new(PiecewiseParams {
                toe_strength: p.in_range("toe-strength", 0.5, 0.0..=1.0)?,
                toe_length: p.in_range("toe-length", 0.5, 0.0..=1.0)?,
                shoulder_strength: p.in_range("shoulder-strength", 2.0, 0.0..=10.0)?,
                shoulder_length: p.in_range("shoulder-length", 0.5, 0.0..=1.0)?,
                shoulder_angle: p.in_range("shoulder-angle", 1.0, 0.0..=1.0)?,
                gamma: p.in_range("gamma", 1.0, 0.1..=10.0)?,
            })),
            "day" | "insomniac" => {
                let white = p.in_range("white", 8.0, positive)?;
                let black = p.in_range("black", 0.0, 0.0..=1e9)?;
                let toe = p.in_range("toe", 0.2, 0.0..=0.999)?;
                let shoulder = p.in_range("shoulder", 0.95, 0.0..=0.999)?;
                let cross = p.in_range("cross", 0.4, 0.0..=1e9)?;
                if !(black < cross && cross < white) {
                    return Err(DisplayError::option(
                        "--tonemap",
                        s,
                        "day needs black < cross < white",
                    ));
                }
                ToneCurve::Day {
                    white,
                    black,
                    toe,
                    shoulder,
                    cross,
                }
            }
            "lottes" => {
                let curve = ToneCurve::Lottes {
                    contrast: p.in_range("contrast", 1.6, 0.1..=10.0)?,
                    shoulder: p.in_range("shoulder", 0.977, 0.1..=2.0)?,
                    hdr_max: p.in_range("hdr-max", 8.0, positive.clone())?,
                    mid_in: p.in_range("mid-in", 0.18, positive)?,
                    mid_out: p.in_range("mid-out", 0.267, 1e-6..=0.999)?,
                };
                if let ToneCurve::Lottes {
                    hdr_max, mid_in, ..
                } = curve
                {
                    if mid_in >= hdr_max {
                        return Err(DisplayError::option(
                            "--tonemap",
                            s,
                            "lottes needs mid-in < hdr-max",
                        ));
                    }
                }
                curve
            }
            "aces-narkowicz" | "aces" => ToneCurve::AcesNarkowicz,
            "aces-hill" => ToneCurve::AcesHill,
            "agx" => {
                let look = match p
                    .optional_text("look")
                    .as_deref()
                    .map(str::to_ascii_lowercase)
                    .as_deref()
                {
                    None | Some("base") | Some("none") => AgxLook::Base,
                    Some("punchy") => AgxLook::Punchy,
                    Some("golden") => AgxLook::Golden,
                    Some(other) => {
                        return Err(DisplayError::option(
                            "--tonemap",
                            s,
                            format!("unknown AgX look {other:?}; valid: base, punchy, golden"),
                        ))
                    }
                };
                ToneCurve::Agx(look)
            }
            "khronos-pbr-neutral" | "pbr-neutral" | "khronos" => ToneCurve::KhronosPbrNeutral,
            "frostbite" => ToneCurve::Frostbite {
                hue_shift: p.in_range("hue-shift", 0.0, 0.0..=1.0)?,
                knee: p.in_range("knee", 0.5, 0.01..=0.99)?,
            },
            _ => {
                return Err(DisplayError::UnknownName {
                    what: "tone curve (--tonemap)",
                    given: s.to_string(),
                    valid: TONE_CURVE_NAMES.join(", "),
                })
            }
        };
        p.finish()?;
        Ok(curve)
    }
}

/// What a tone curve needs to know about the display and the image.
#[derive(Debug, Clone)]
pub struct ToneContext {
    /// Display peak in units of reference white (1 for SDR).
    pub peak: f64,
    /// Absolute luminance of reference white 1.0, cd/m² (for the ICtCp-based operator).
    pub white_cd_m2: f64,
    /// Luminance weights of the working RGB.
    pub luminance: DVec3,
    /// Working RGB → XYZ (Y = 1 white).
    pub to_xyz: DMat3,
    /// XYZ → working RGB.
    pub from_xyz: DMat3,
    /// Working RGB → linear sRGB/Rec.709 (for the operators defined on sRGB: aces-hill, agx).
    pub to_srgb: DMat3,
    /// Linear sRGB → working RGB.
    pub from_srgb: DMat3,
    /// The largest scene value in the image (after exposure), for Drago.
    pub scene_max: f64,
}

impl ToneContext {
    /// An SDR context in linear sRGB.
    #[must_use]
    pub fn sdr_srgb() -> Self {
        Self::new(RgbSpace::srgb(), 1.0, 100.0, 16.0)
    }

    /// A context for working space `space`, display `peak` (× reference white), reference white in
    /// cd/m², and the image's largest scene value.
    #[must_use]
    pub fn new(space: &RgbSpace, peak: f64, white_cd_m2: f64, scene_max: f64) -> Self {
        let srgb = RgbSpace::srgb();
        ToneContext {
            peak,
            white_cd_m2,
            luminance: space.luminance_coefficients(),
            to_xyz: space.rgb_to_xyz,
            from_xyz: space.xyz_to_rgb,
            to_srgb: conversion_matrix(space, srgb, None),
            from_srgb: conversion_matrix(srgb, space, None),
            scene_max,
        }
    }
}

fn hable_partial(x: f64) -> f64 {
    const A: f64 = 0.15;
    const B: f64 = 0.50;
    const C: f64 = 0.10;
    const D: f64 = 0.20;
    const E: f64 = 0.02;
    const F: f64 = 0.30;
    ((x * (A * x + C * B) + D * E) / (x * (A * x + B) + D * F)) - E / F
}

fn aces_narkowicz(x: f64) -> f64 {
    (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)
}

fn rrt_odt_fit(v: f64) -> f64 {
    let a = v * (v + 0.024_578_6) - 0.000_090_537;
    let b = v * (0.983_729 * v + 0.432_951_0) + 0.238_081;
    a / b
}

/// Hill's `ACESInputMat` (sRGB → AP1 with the RRT saturation), rows as published.
fn aces_input() -> DMat3 {
    DMat3::from_cols_array_2d(&[
        [0.59719, 0.35458, 0.04823],
        [0.07600, 0.90834, 0.01566],
        [0.02840, 0.13383, 0.83777],
    ])
    .transpose()
}

/// Hill's `ACESOutputMat` (ODT saturation, AP1 → sRGB), rows as published.
fn aces_output() -> DMat3 {
    DMat3::from_cols_array_2d(&[
        [1.60475, -0.53108, -0.07367],
        [-0.10208, 1.10813, -0.00605],
        [-0.00327, -0.07276, 1.07602],
    ])
    .transpose()
}

/// AgX inset matrix (Wrensch 2023; GLSL column-major, so these are columns).
fn agx_inset() -> DMat3 {
    DMat3::from_cols_array_2d(&[
        [
            0.842_479_062_253_094,
            0.042_328_242_261_012_3,
            0.042_375_654_905_705_1,
        ],
        [0.078_433_599_999_999_2, 0.878_468_636_469_772, 0.078_433_6],
        [
            0.079_223_745_147_764_3,
            0.079_166_127_460_543_4,
            0.879_142_973_793_104,
        ],
    ])
}

/// AgX outset matrix (the inverse-ish of the inset, as published).
fn agx_outset() -> DMat3 {
    DMat3::from_cols_array_2d(&[
        [
            1.196_879_005_120_17,
            -0.052_896_851_757_456_2,
            -0.052_971_635_514_443_8,
        ],
        [
            -0.098_020_881_140_136_8,
            1.151_903_129_904_17,
            -0.098_043_450_117_124_1,
        ],
        [
            -0.099_029_744_079_720_5,
            -0.098_961_176_844_843_3,
            1.151_073_672_641_16,
        ],
    ])
}

const AGX_MIN_EV: f64 = -12.473_931_188_332_41;
const AGX_MAX_EV: f64 = 4.026_068_811_667_588;

fn agx_contrast(x: f64) -> f64 {
    let x2 = x * x;
    let x4 = x2 * x2;
    15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x
        - 0.00232
}

fn agx_srgb(rgb: DVec3, look: AgxLook) -> DVec3 {
    let v = agx_inset() * rgb.max(DVec3::ZERO);
    let v = v.max(DVec3::splat(1e-10));
    let v = DVec3::new(v.x.log2(), v.y.log2(), v.z.log2())
        .clamp(DVec3::splat(AGX_MIN_EV), DVec3::splat(AGX_MAX_EV));
    let v = (v - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV);
    let mut v =
        DVec3::new(agx_contrast(v.x), agx_contrast(v.y), agx_contrast(v.z)).max(DVec3::ZERO);
    let (slope, power, sat) = match look {
        AgxLook::Base => (DVec3::ONE, DVec3::ONE, 1.0),
        AgxLook::Punchy => (DVec3::ONE, DVec3::splat(1.35), 1.4),
        AgxLook::Golden => (DVec3::new(1.0, 0.9, 0.5), DVec3::splat(0.8), 0.8),
    };
    if look != AgxLook::Base {
        let luma = v.dot(DVec3::new(0.2126, 0.7152, 0.0722));
        let c = (v * slope).max(DVec3::ZERO);
        let c = DVec3::new(c.x.powf(power.x), c.y.powf(power.y), c.z.powf(power.z));
        v = DVec3::splat(luma) + sat * (c - DVec3::splat(luma));
    }
    let v = (agx_outset() * v).max(DVec3::ZERO);
    DVec3::new(v.x.powf(2.2), v.y.powf(2.2), v.z.powf(2.2)).min(DVec3::ONE)
}

/// Khronos PBR Neutral for a display of peak `m` (units of reference white). At m = 1 it is the
/// specification's curve. For HDR the specification has no form; stretching it to the peak,
/// m · f(x/m), would put its black offset (0.04 of the peak) at up to 0.2 of reference white and
/// show middle grey at 0.04 instead of 0.14. Here the toe stays where SDR has it, in units of
/// reference white, and the shoulder moves to the peak: compression starts at 0.8 m − 0.04 and
/// approaches m (the same C¹ join), and the desaturation acts on the compressed share of the
/// peak, (peak − new peak)/m.
fn khronos_pbr_neutral(c: DVec3, m: f64) -> DVec3 {
    const FLARE: f64 = 0.04;
    const DESATURATION: f64 = 0.15;
    let start_compression = 0.8 * m - FLARE;
    let x = c.min_element();
    let offset = if x < 2.0 * FLARE {
        x - x * x / (4.0 * FLARE)
    } else {
        FLARE
    };
    let c = c - DVec3::splat(offset);
    let peak = c.max_element();
    if peak < start_compression {
        return c;
    }
    let d = m - start_compression;
    let new_peak = m - d * d / (peak + d - start_compression);
    let c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) / m + 1.0);
    c.lerp(DVec3::splat(new_peak), g)
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The Frostbite-style luminance curve: linear to `knee·m`, then an exponential shoulder that
/// approaches `m` with slope continuity.
fn frostbite_curve(x: f64, m: f64, knee: f64) -> f64 {
    let k = knee * m;
    if x <= k {
        x
    } else {
        k + (m - k) * (1.0 - (-(x - k) / (m - k)).exp())
    }
}

impl ToneCurve {
    /// The SDR curve (peak 1) for a grey scene value `x ≥ 0`.
    fn sdr(&self, x: f64) -> f64 {
        match *self {
            ToneCurve::Clip => x.min(1.0),
            ToneCurve::Reinhard => x / (1.0 + x),
            ToneCurve::ReinhardExtended { white } => {
                if x >= white {
                    1.0
                } else {
                    x * (1.0 + x / (white * white)) / (1.0 + x)
                }
            }
            ToneCurve::Drago { .. } => unreachable!("Drago is evaluated with its peak"),
            ToneCurve::Hable2010 {
                exposure_bias,
                white,
            } => (hable_partial(exposure_bias * x) / hable_partial(white)).min(1.0),
            ToneCurve::HablePiecewise(curve) => curve.eval(x).clamp(0.0, 1.0),
            ToneCurve::Day {
                white,
                black,
                toe,
                shoulder,
                cross,
            } => {
                if x <= black {
                    return 0.0;
                }
                if x >= white {
                    return 1.0;
                }
                let k = (1.0 - toe) * (cross - black)
                    / ((1.0 - shoulder) * (white - cross) + (1.0 - toe) * (cross - black));
                if x < cross {
                    k * (1.0 - toe) * (x - black) / (cross - (1.0 - toe) * black - toe * x)
                } else {
                    (1.0 - k) * (x - cross) / (shoulder * x + (1.0 - shoulder) * white - cross) + k
                }
            }
            ToneCurve::Lottes {
                contrast: a,
                shoulder: d,
                hdr_max,
                mid_in,
                mid_out,
            } => {
                let (h, m) = (hdr_max.powf(a), mid_in.powf(a));
                let den = (h.powf(d) - m.powf(d)) * mid_out;
                let b = (-m + h * mid_out) / den;
                let c = (h.powf(d) * m - h * m.powf(d) * mid_out) / den;
                let z = x.powf(a);
                (z / (z.powf(d) * b + c)).min(1.0)
            }
            ToneCurve::AcesNarkowicz => aces_narkowicz(x).clamp(0.0, 1.0),
            ToneCurve::AcesHill => rrt_odt_fit(x).clamp(0.0, 1.0),
            ToneCurve::Agx(look) => agx_srgb(DVec3::splat(x), look).y,
            ToneCurve::KhronosPbrNeutral => {
                khronos_pbr_neutral(DVec3::splat(x), 1.0).x.clamp(0.0, 1.0)
            }
            ToneCurve::Frostbite { knee, .. } => frostbite_curve(x, 1.0, knee),
        }
        .max(0.0)
    }

    /// The curve for one scene value `x` (a grey, a channel, or a luminance), in units of
    /// reference white, saturating at `ctx.peak`.
    #[must_use]
    pub fn scalar(&self, x: f64, ctx: &ToneContext) -> f64 {
        let x = if x.is_finite() {
            x.max(0.0)
        } else if x > 0.0 {
            f64::MAX
        } else {
            0.0
        };
        let m = ctx.peak;
        match *self {
            ToneCurve::Clip => x.min(m),
            ToneCurve::Reinhard => x / (1.0 + x / m),
            ToneCurve::ReinhardExtended { white } => {
                if x >= white {
                    m
                } else {
                    let (u, w) = (x / m, white / m);
                    m * u * (1.0 + u / (w * w)) / (1.0 + u)
                }
            }
            ToneCurve::Drago { bias, scene_max } => {
                let l_max = scene_max.unwrap_or(ctx.scene_max).max(1e-6);
                let x = x.min(l_max);
                let exponent = bias.ln() / 0.5f64.ln();
                m / (l_max + 1.0).log10() * (x + 1.0).ln()
                    / (2.0 + 8.0 * (x / l_max).powf(exponent)).ln()
            }
            ToneCurve::Frostbite { knee, .. } => frostbite_curve(x, m, knee),
            ToneCurve::KhronosPbrNeutral => khronos_pbr_neutral(DVec3::splat(x), m).x.clamp(0.0, m),
            _ => m * self.sdr(x / m),
        }
    }

    /// Tone-maps a scene-referred working-space RGB to display-linear (units of reference white).
    #[must_use]
    pub fn apply(&self, rgb: DVec3, on: ToneOn, ctx: &ToneContext) -> DVec3 {
        let m = ctx.peak;
        match (self, on) {
            (ToneCurve::Frostbite { hue_shift, knee }, _) => {
                let preserved = self.frostbite(rgb, *knee, ctx);
                if *hue_shift > 0.0 {
                    let per_channel = rgb
                        .max(DVec3::ZERO)
                        .to_array()
                        .map(|c| frostbite_curve(c, m, *knee));
                    preserved.lerp(DVec3::from_array(per_channel), *hue_shift)
                } else {
                    preserved
                }
            }
            (_, ToneOn::Luminance) => {
                let y = ctx.luminance.dot(rgb);
                if y <= 0.0 || !y.is_finite() {
                    return DVec3::ZERO;
                }
                rgb * (self.scalar(y, ctx) / y)
            }
            (ToneCurve::AcesHill, ToneOn::Rgb) => {
                let v = aces_input() * (ctx.to_srgb * (rgb.max(DVec3::ZERO) / m));
                let v = DVec3::new(rrt_odt_fit(v.x), rrt_odt_fit(v.y), rrt_odt_fit(v.z));
                let v = (aces_output() * v).clamp(DVec3::ZERO, DVec3::ONE);
                ctx.from_srgb * v * m
            }
            (ToneCurve::Agx(look), ToneOn::Rgb) => {
                ctx.from_srgb * agx_srgb(ctx.to_srgb * (rgb.max(DVec3::ZERO) / m), *look) * m
            }
            (ToneCurve::KhronosPbrNeutral, ToneOn::Rgb) => {
                khronos_pbr_neutral(rgb.max(DVec3::ZERO), m).clamp(DVec3::ZERO, DVec3::splat(m))
            }
            (_, ToneOn::Rgb) => DVec3::new(
                self.scalar(rgb.x, ctx),
                self.scalar(rgb.y, ctx),
                self.scalar(rgb.z, ctx),
            ),
        }
    }

    /// Hue-preserving luminance mapping in ICtCp: I is rescaled so the colour's luminance
    /// follows the curve, Ct/Cp scaled with I (constant hue angle atan2(Cp, Ct)) and reduced
    /// towards 0 (display white) as the mapped luminance approaches the peak.
    fn frostbite(&self, rgb: DVec3, knee: f64, ctx: &ToneContext) -> DVec3 {
        let m = ctx.peak;
        let y = ctx.luminance.dot(rgb);
        if y <= 0.0 || !y.is_finite() {
            return DVec3::ZERO;
        }
        let y_out = frostbite_curve(y, m, knee);
        let w = ctx.white_cd_m2;
        let ictcp = xyz_to_ictcp(ctx.to_xyz * rgb * w);
        let i_target = pq_inverse_eotf(y_out * w);
        let ratio = i_target / pq_inverse_eotf(y * w);
        let i = ictcp.x * ratio;
        let desaturate = smoothstep(knee * m, m, y_out);
        let chroma = DVec3::new(
            i,
            ictcp.y * ratio * (1.0 - desaturate),
            ictcp.z * ratio * (1.0 - desaturate),
        );
        let out = ctx.from_xyz * ictcp_to_xyz(chroma) / w;
        // Restore the exact target luminance (I is only approximately luminance for colours).
        let y_got = ctx.luminance.dot(out);
        let _ = pq_eotf;
        if y_got > 0.0 {
            out * (y_out / y_got)
        } else {
            DVec3::splat(y_out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_curves() -> Vec<(String, ToneCurve)> {
        let mut v: Vec<(String, ToneCurve)> = TONE_CURVE_NAMES
            .iter()
            .map(|n| (n.to_string(), n.parse::<ToneCurve>().unwrap()))
            .collect();
        for extra in [
            "agx:look=punchy",
            "agx:look=golden",
            "drago:lmax=100",
            "frostbite:hue-shift=0.5",
            "reinhard-extended:white=11",
        ] {
            v.push((extra.to_string(), extra.parse().unwrap()));
        }
        v
    }

    #[test]
    fn every_operator_maps_zero_to_zero_and_is_monotonic() {
        for peak in [1.0, 1000.0 / 203.0] {
            let mut ctx = ToneContext::sdr_srgb();
            ctx.peak = peak;
            for (name, curve) in all_curves() {
                for on in [ToneOn::Rgb, ToneOn::Luminance] {
                    let at = |x: f64| curve.apply(DVec3::splat(x), on, &ctx);
                    assert!(
                        at(0.0).abs().max_element() < 1e-12,
                        "{name} {on:?}: f(0) = {}",
                        at(0.0)
                    );
                    let mut prev = 0.0;
                    for i in 1..=4000 {
                        // Log-spaced 1e-4 … 1e4.
                        let x = 10f64.powf(-4.0 + 8.0 * i as f64 / 4000.0);
                        let y = at(x).y;
                        assert!(
                            y >= prev - 1e-12,
                            "{name} {on:?} peak {peak}: not monotonic at {x}: {y} < {prev}"
                        );
                        assert!(
                            y <= peak * (1.0 + 1e-9),
                            "{name} exceeds the peak at {x}: {y}"
                        );
                        prev = y;
                    }
                    assert!(prev > 0.5 * peak, "{name} {on:?} never gets bright: {prev}");
                }
            }
        }
    }

    fn sdr(curve: &str, x: f64) -> f64 {
        curve
            .parse::<ToneCurve>()
            .unwrap()
            .scalar(x, &ToneContext::sdr_srgb())
    }

    #[test]
    fn reinhard_published_points() {
        // Reinhard et al. 2002 eq. 3: L_d = L/(1+L) → 0.5 at 1, 1/3 at 0.5.
        assert!((sdr("reinhard", 1.0) - 0.5).abs() < 1e-15);
        assert!((sdr("reinhard", 0.5) - 1.0 / 3.0).abs() < 1e-15);
        // Eq. 4: L_white maps to exactly 1; with L_white → ∞ it tends to eq. 3.
        assert!((sdr("reinhard-extended:white=4", 4.0) - 1.0).abs() < 1e-15);
        assert!((sdr("reinhard-extended:white=4", 1.0) - 0.5 * (1.0 + 1.0 / 16.0)).abs() < 1e-15);
        assert!((sdr("reinhard-extended:white=1e6", 1.0) - 0.5).abs() < 1e-9);
        // HDR variant: slope 1 at 0, asymptote at the peak.
        let mut ctx = ToneContext::sdr_srgb();
        ctx.peak = 5.0;
        let r = ToneCurve::Reinhard;
        assert!((r.scalar(5.0, &ctx) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn drago_published_properties() {
        // Drago et al. 2003 eq. 4: L_wmax maps to L_dmax/100 (= 1 for SDR) whatever the bias,
        // Hand/Python evaluation of eq. 4 at L_wmax = 99, L_w = 9, b = 0.85: 0.612090714840404
        for bias in [0.6, 0.85, 0.95] {
            let c = ToneCurve::Drago {
                bias,
                scene_max: Some(50.0),
            };
            assert!((c.scalar(50.0, &ToneContext::sdr_srgb()) - 1.0).abs() < 1e-12);
        }
        let c = ToneCurve::Drago {
            bias: 0.85,
            scene_max: Some(99.0),
        };
        assert!(
            (c.scalar(9.0, &ToneContext::sdr_srgb()) - 0.612_090_714_840_404).abs() < 1e-12,
            "{}",
            c.scalar(9.0, &ToneContext::sdr_srgb())
        );
    }

    #[test]
    fn hable_and_aces_match_independent_evaluations() {
        // Values computed independently (Python, from the published formulas):
        // Hable 2010: f(x) = ((x(Ax+CB)+DE)/(x(Ax+B)+DF)) − E/F, out = f(2x)/f(11.2).
        assert!(
            (sdr("hable2010", 0.18) - 0.128_338_448_855_627).abs() < 1e-9,
            "{}",
            sdr("hable2010", 0.18)
        );
        assert!((sdr("hable2010", 1.0) - 0.492_918_545_991_164).abs() < 1e-9);
        assert!(
            (sdr("hable2010", 5.6) - 1.0).abs() < 1e-12,
            "2·5.6 = W maps to 1"
        );
        // Narkowicz 2015: x(2.51x+0.03)/(x(2.43x+0.59)+0.14).
        assert!((sdr("aces-narkowicz", 0.18) - 0.266_898_920_389_496).abs() < 1e-9);
        assert!((sdr("aces-narkowicz", 1.0) - 0.803_797_468_354_430).abs() < 1e-9);
        // Hill 2016 fit on grey (the matrices preserve grey): (v(v+0.0245786)−0.000090537)/(v(0.983729v+0.4329510)+0.238081).
        assert!(
            (sdr("aces-hill", 0.18) - 0.105_591_247_228_930).abs() < 1e-9,
            "{}",
            sdr("aces-hill", 0.18)
        );
        let rgb =
            ToneCurve::AcesHill.apply(DVec3::splat(0.18), ToneOn::Rgb, &ToneContext::sdr_srgb());
        assert!(
            (rgb - DVec3::splat(0.105_591_247_228_930))
                .abs()
                .max_element()
                < 2e-4,
            "{rgb}"
        );
    }

    #[test]
    fn lottes_and_day_meet_their_constraints() {
        // Lottes 2016: b, c are solved so that mid-in → mid-out and hdr-max → 1.
        assert!((sdr("lottes", 0.18) - 0.267).abs() < 1e-12);
        assert!((sdr("lottes", 8.0) - 1.0).abs() < 1e-12);
        assert!((sdr("lottes:mid-out=0.3,hdr-max=16", 0.18) - 0.3).abs() < 1e-12);
        // Day 2012: f(black) = 0, f(white) = 1, continuous with equal slopes at the cross-over.
        let c: ToneCurve = "day:white=8,black=0.01,toe=0.4,shoulder=0.7,cross=0.3"
            .parse()
            .unwrap();
        let ctx = ToneContext::sdr_srgb();
        assert_eq!(c.scalar(0.01, &ctx), 0.0);
        assert!((c.scalar(8.0 - 1e-12, &ctx) - 1.0).abs() < 1e-9);
        let h = 1e-7;
        let (below, at, above) = (
            c.scalar(0.3 - h, &ctx),
            c.scalar(0.3, &ctx),
            c.scalar(0.3 + h, &ctx),
        );
        assert!((below - at).abs() < 1e-6 && (above - at).abs() < 1e-6);
        assert!(
            ((at - below) / h - (above - at) / h).abs() < 1e-4,
            "slopes differ at the cross-over"
        );
    }

    #[test]
    fn hable_piecewise_is_c1_and_hits_white() {
        let ToneCurve::HablePiecewise(curve) = "hable-piecewise".parse::<ToneCurve>().unwrap()
        else {
            panic!()
        };
        // Hable 2017: normalised so the white point W maps to 1; segments join with equal value and slope.
        assert!(
            (curve.eval(curve.white) - 1.0).abs() < 1e-12,
            "{}",
            curve.eval(curve.white)
        );
        assert_eq!(curve.eval(0.0), 0.0);
        let (a, b) = curve.joints();
        for x in [a, b] {
            let h = 1e-7 * curve.white;
            let (l, c, r) = (curve.eval(x - h), curve.eval(x), curve.eval(x + h));
            assert!((l - c).abs() < 1e-5 && (r - c).abs() < 1e-5, "jump at {x}");
            let (sl, sr) = ((c - l) / h, (r - c) / h);
            assert!(
                (sl - sr).abs() < 1e-3 * sl.abs().max(1.0),
                "kink at {x}: {sl} vs {sr}"
            );
        }
        // Default user parameters: W = 0.5·0.5^2.2·… + 2² − 1 (CalcDirectParamsFromUser) = 4.0544.
        let x0 = 0.5f64.powf(2.2) * 0.5;
        let w = x0 + (1.0 - 0.5 * x0) + 3.0;
        assert!((curve.white - w).abs() < 1e-12);
    }

    #[test]
    fn khronos_pbr_neutral_spec_points() {
        // Khronos PBR Neutral spec: offset 0.04 above x = 0.08, no compression below 0.76.
        assert!((sdr("khronos-pbr-neutral", 0.18) - 0.14).abs() < 1e-15);
        // x = 0.04 < 0.08: offset = x − 6.25x² = 0.03 → 0.01.
        assert!((sdr("khronos-pbr-neutral", 0.04) - 0.01).abs() < 1e-15);
        // x = 1: peak 0.96, d = 0.24, newPeak = 1 − 0.0576/0.44; grey stays grey.
        assert!((sdr("khronos-pbr-neutral", 1.0) - (1.0 - 0.0576 / 0.44)).abs() < 1e-12);
    }

    #[test]
    fn khronos_pbr_neutral_on_hdr_keeps_its_toe_and_reaches_the_peak() {
        // HDR10 at 1000 cd/m² with a 203 cd/m² reference white: the toe and the linear part are
        // the SDR curve's, in units of reference white (grey 0.18 → 0.14, 0.04 → 0.01); the
        // shoulder starts at 0.8 m − 0.04 and approaches m, with slope 1 at its start.
        let m = 1000.0 / 203.0;
        let mut ctx = ToneContext::sdr_srgb();
        ctx.peak = m;
        let f = |x: f64| ToneCurve::KhronosPbrNeutral.scalar(x, &ctx);
        assert!((f(0.18) - 0.14).abs() < 1e-15, "{}", f(0.18));
        assert!((f(0.04) - 0.01).abs() < 1e-15);
        let start = 0.8 * m - 0.04;
        let x0 = start + 0.04;
        assert!((f(x0) - start).abs() < 1e-12);
        let slope = (f(x0 + 1e-6) - f(x0 - 1e-6)) / 2e-6;
        assert!((slope - 1.0).abs() < 1e-5, "slope {slope} at the shoulder");
        assert!(f(1e4) < m && f(1e4) > 0.99 * m);
        // On RGB: grey stays grey, and a colour keeps SDR's look below the shoulder.
        let grey = ToneCurve::KhronosPbrNeutral.apply(DVec3::splat(0.18), ToneOn::Rgb, &ctx);
        assert!((grey - DVec3::splat(0.14)).abs().max_element() < 1e-15);
        let sdr_ctx = ToneContext::sdr_srgb();
        let c = DVec3::new(0.3, 0.2, 0.1);
        let hdr = ToneCurve::KhronosPbrNeutral.apply(c, ToneOn::Rgb, &ctx);
        let sdr = ToneCurve::KhronosPbrNeutral.apply(c, ToneOn::Rgb, &sdr_ctx);
        assert!((hdr - sdr).abs().max_element() < 1e-15, "{hdr} vs {sdr}");
    }

    #[test]
    fn agx_grey_matches_independent_evaluation() {
        // Python evaluation of Wrensch's minimal AgX for grey 0.18 (inset, log2 clamp to
        // [−12.47393, 4.026069], 6th-order polynomial, outset, ^2.2): 0.21453 (G channel)
        assert!(
            (sdr("agx", 0.18) - 0.214_53).abs() < 5e-4,
            "{}",
            sdr("agx", 0.18)
        );
    }

    #[test]
    fn frostbite_preserves_hue_and_desaturates_highlights() {
        let ctx = ToneContext::sdr_srgb();
        let curve: ToneCurve = "frostbite".parse().unwrap();
        let hue = |rgb: DVec3| {
            let v = xyz_to_ictcp(ctx.to_xyz * rgb * ctx.white_cd_m2);
            v.z.atan2(v.y)
        };
        for rgb in [
            DVec3::new(0.8, 0.3, 0.1),
            DVec3::new(0.05, 0.4, 0.9),
            DVec3::new(3.0, 2.0, 0.5),
        ] {
            let out = curve.apply(rgb, ToneOn::Rgb, &ctx);
            assert!((hue(out) - hue(rgb)).abs() < 0.02, "{rgb} → {out}");
            let y_out = ctx.luminance.dot(out);
            assert!((y_out - frostbite_curve(ctx.luminance.dot(rgb), 1.0, 0.5)).abs() < 1e-9);
        }
        // Grey passes unchanged below the knee: 0.18 → 0.18.
        assert!((sdr("frostbite", 0.18) - 0.18).abs() < 1e-15);
        // A very bright saturated colour comes out nearly white.
        let out = curve.apply(DVec3::new(200.0, 20.0, 2.0), ToneOn::Rgb, &ctx);
        assert!(out.min_element() / out.max_element() > 0.8, "{out}");
    }

    #[test]
    fn documented_mid_grey_values() {
        // The table in the module docs.
        for (name, expected) in [
            ("clip", 0.18),
            ("reinhard", 0.1525),
            ("reinhard-extended", 0.1542),
            ("hable2010", 0.1283),
            ("hable-piecewise", 0.0665),
            ("day", 0.1810),
            ("lottes", 0.267),
            ("aces-narkowicz", 0.2669),
            ("aces-hill", 0.1056),
            ("agx", 0.2145),
            ("khronos-pbr-neutral", 0.14),
            ("frostbite", 0.18),
            ("drago:lmax=16", 0.0858),
        ] {
            let got = sdr(name, 0.18);
            assert!(
                (got - expected).abs() < 6e-4,
                "{name}: 0.18 → {got:.4}, documented {expected}"
            );
        }
    }

    #[test]
    fn unknown_operator_lists_the_valid_ones() {
        let err = "filmic-magic".parse::<ToneCurve>().unwrap_err().to_string();
        assert!(
            err.contains("filmic-magic")
                && err.contains("khronos-pbr-neutral")
                && err.contains("agx"),
            "{err}"
        );
        let err = "reinhard-extended:whitee=3"
            .parse::<ToneCurve>()
            .unwrap_err()
            .to_string();
        assert!(err.contains("whitee") && err.contains("white"), "{err}");
    }
}
