//! Scene-to-screen transform: a scene-referred linear EXR (luminance in cd/m²) → display code
//! values for an SDR monitor or an HDR10/HLG television.
//!
//! ```text
//! EXR RGB (primaries from `chromaticities`, Rec.709 if absent; × whiteLuminance → cd/m²)
//!   → exposure            scale × cd/m² → scene value (0.18 = middle grey)       [exposure]
//!   → display primaries   colorimetric matrix (Bradford if the whites differ)
//!   → gamut map (scene)   the gamut mapper with an open top: negatives removed   [gamut]
//!   → (scene LUT)         shaper → 3D LUT → inverse shaper                       [lut]
//!   → tone curve          per channel or on luminance, to [0, peak]              [tonemap]
//!   → gamut map (display) into [0, peak]³ (compress: by desaturation, once only) [gamut]
//!   → encode              sRGB / BT.1886 / gamma 2.2 / PQ / HLG / scRGB          [encode, transfer]
//!   → (display LUT)       3D LUT on the signal
//!   → quantise            8-bit with TPDF dither, or 16-bit; or half-float EXR
//! ```
//!
//! Scene-referred, display-linear and encoded values are the distinct types [`SceneLinear`],
//! [`DisplayLinear`] and [`Encoded`], so the stages cannot be wired in the wrong order.
//! A *baked* LUT (`unweave lut bake`) replaces tone curve, gamut map and encoding: scene value →
//! shaper → LUT → signal. Entry point: [`render_to_display`].

pub mod encode;
pub mod exposure;
pub mod gamut;
pub mod lut;
pub mod options;
pub mod tonemap;
pub mod transfer;

use std::path::Path;

use glam::{DMat3, DVec3};
use rayon::prelude::*;

pub use encode::DisplayEncoding;
pub use exposure::{Exposure, ExposureChoice, ExposureInput};
pub use gamut::GamutMap;
pub use lut::{CubeFile, Interpolation, Lut3d, LutError, Shaper};
pub use tonemap::{ToneContext, ToneCurve, ToneOn};

use crate::color::space::conversion_matrix;
use crate::color::{ChromaticAdaptation, RgbSpace};
use crate::io::{
    write_exr, write_png_with_metadata, AttributeValue, ExrImage, HdrMetadata, IoError, PngColour,
};

/// Scene-referred linear RGB after exposure (0.18 = middle grey), in the display's primaries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneLinear(pub DVec3);

/// Display-referred linear light in units of the display's reference white (SDR white = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayLinear(pub DVec3);

/// The encoded display signal (0–1), or linear scRGB values for the scRGB encoding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoded(pub DVec3);

/// An error of the display transform; one line, naming the option or layer concerned.
#[derive(Debug, thiserror::Error)]
pub enum DisplayError {
    /// A malformed option value.
    #[error("{option} {given:?}: {message}")]
    BadOption {
        /// The command-line option, e.g. `--tonemap`.
        option: &'static str,
        /// What was given.
        given: String,
        /// What was wrong and what is expected.
        message: String,
    },
    /// An unknown operator, display, shaper or method name.
    #[error("unknown {what} {given:?}; valid: {valid}")]
    UnknownName {
        /// What kind of name.
        what: &'static str,
        /// What was given.
        given: String,
        /// The valid names.
        valid: String,
    },
    /// A layer the transform needs is absent.
    #[error("the image has no {layer:?} layer, needed by {needed_by}")]
    MissingLayer {
        /// The layer name.
        layer: String,
        /// Which option needs it.
        needed_by: String,
    },
    /// The beauty layer lacks R, G or B.
    #[error(
        "layer {layer:?} has no {missing} channel (found channels: {found}; layers: {layers})"
    )]
    MissingChannels {
        /// The layer searched.
        layer: String,
        /// The first missing channel.
        missing: String,
        /// Channels present in that layer.
        found: String,
        /// All layer names.
        layers: String,
    },
    /// An automatic exposure could not be computed.
    #[error("{0}")]
    Exposure(String),
    /// The output file does not fit the display encoding.
    #[error("{0}")]
    Output(String),
    /// File input/output.
    #[error(transparent)]
    Io(#[from] IoError),
    /// A LUT error.
    #[error(transparent)]
    Lut(#[from] LutError),
}

impl DisplayError {
    /// A [`DisplayError::BadOption`].
    #[must_use]
    pub fn option(option: &'static str, given: &str, message: impl Into<String>) -> Self {
        DisplayError::BadOption {
            option,
            given: given.to_string(),
            message: message.into(),
        }
    }
}

/// Where a LUT is applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LutPlacement {
    /// On the encoded signal (display-referred grading).
    Display,
    /// Before the tone curve, through a shaper (scene-referred grading).
    Scene(Shaper),
    /// A baked LUT replacing tone curve, gamut map and encoding (scene → shaper → LUT → signal).
    Baked(Shaper),
}

/// A LUT grade.
#[derive(Debug, Clone, PartialEq)]
pub struct LutGrade {
    /// The table.
    pub cube: CubeFile,
    /// Interpolation of the 3D table.
    pub interpolation: Interpolation,
    /// Where it is applied.
    pub placement: LutPlacement,
}

/// The complete scene-to-screen transform.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayTransform {
    /// Exposure method.
    pub exposure: Exposure,
    /// Tone curve.
    pub tone: ToneCurve,
    /// Per channel or on luminance.
    pub tone_on: ToneOn,
    /// Gamut mapping.
    pub gamut: GamutMap,
    /// Optional LUT grade.
    pub lut: Option<LutGrade>,
    /// Display encoding.
    pub display: DisplayEncoding,
    /// PNG bits per sample (8 or 16; HDR always 16).
    pub bits: u8,
    /// TPDF dither before 8-bit quantisation.
    pub dither: bool,
    /// The beauty layer ("" = main).
    pub layer: String,
}

impl Default for DisplayTransform {
    fn default() -> Self {
        DisplayTransform {
            exposure: Exposure::default(),
            tone: ToneCurve::default(),
            tone_on: ToneOn::default(),
            gamut: GamutMap::default(),
            lut: None,
            display: DisplayEncoding::default(),
            bits: 8,
            dither: true,
            layer: String::new(),
        }
    }
}

/// The pixels of a display image.
#[derive(Debug, Clone, PartialEq)]
pub enum DisplayPixels {
    /// PNG code values, interleaved RGB.
    Png {
        /// Code values (0–255 or 0–65535).
        rgb: Vec<u16>,
        /// 8 or 16.
        bits: u8,
        /// The colour tag.
        colour: PngColour,
        /// HDR10's static metadata (PQ output only).
        hdr: Option<HdrMetadata>,
    },
    /// A linear (scRGB) half-float EXR.
    Exr(ExrImage),
}

/// The result of [`render_to_display`].
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The exposure used.
    pub exposure: ExposureChoice,
    /// The pixels.
    pub pixels: DisplayPixels,
    /// Non-fatal notes (e.g. "HDR10 is always 16-bit").
    pub warnings: Vec<String>,
}

impl DisplayImage {
    /// Writes the image atomically; PNG encodings need a `.png` path, scRGB a `.exr` path.
    ///
    /// # Errors
    /// [`DisplayError::Output`] for a mismatched extension; [`DisplayError::Io`] otherwise.
    pub fn write(&self, path: &Path) -> Result<(), DisplayError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match &self.pixels {
            DisplayPixels::Png {
                rgb,
                bits,
                colour,
                hdr,
            } => {
                if ext != "png" {
                    return Err(DisplayError::Output(format!(
                        "{}: this display encoding writes PNG; name the output *.png (or use --display scrgb for EXR)",
                        path.display()
                    )));
                }
                write_png_with_metadata(
                    path,
                    self.width,
                    self.height,
                    rgb,
                    *bits,
                    *colour,
                    hdr.as_ref(),
                )?;
            }
            DisplayPixels::Exr(image) => {
                if ext != "exr" {
                    return Err(DisplayError::Output(format!(
                        "{}: --display scrgb writes a half-float EXR; name the output *.exr",
                        path.display()
                    )));
                }
                write_exr(path, image)?;
            }
        }
        Ok(())
    }
}

fn rgb_channels<'a>(image: &'a ExrImage, layer: &str) -> Result<[&'a [f32]; 3], DisplayError> {
    let layers = || {
        image
            .layers
            .iter()
            .map(|l| format!("{:?}", l.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let l = image
        .layer(layer)
        .ok_or_else(|| DisplayError::MissingLayer {
            layer: layer.to_string(),
            needed_by: format!("the display transform (layers present: {})", layers()),
        })?;
    let get = |name: &str| {
        l.channel(name)
            .ok_or_else(|| DisplayError::MissingChannels {
                layer: layer.to_string(),
                missing: name.to_string(),
                found: l
                    .channels
                    .iter()
                    .map(|(n, _)| n.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                layers: layers(),
            })
    };
    // A luminance-only image (OpenEXR's `Y` without `RY`/`BY`) is grey: R = G = B = Y, which has
    // luminance Y in every RGB space whose white is (1, 1, 1).
    if l.channel("R").is_none() && l.channel("G").is_none() && l.channel("B").is_none() {
        if let Some(y) = l.channel("Y") {
            if l.channel("RY").is_none() && l.channel("BY").is_none() {
                return Ok([y, y, y]);
            }
        }
    }
    Ok([get("R")?, get("G")?, get("B")?])
}

/// Deterministic TPDF dither in (−1, 1) LSB for pixel `i`, channel `c`.
fn tpdf(i: usize, c: usize) -> f64 {
    let hash = |mut x: u64| {
        x ^= x >> 33;
        x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
        x ^= x >> 33;
        x = x.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        x ^= x >> 33;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let k = (i as u64) * 6 + (c as u64) * 2;
    hash(k) + hash(k + 1) - 1.0
}

/// A prepared transform: everything resolved, ready to map pixels.
struct Prepared<'a> {
    t: &'a DisplayTransform,
    to_display: DMat3,
    scale: f64,
    ctx: ToneContext,
}

impl Prepared<'_> {
    fn scene(&self, rgb_file: DVec3) -> SceneLinear {
        let scene = self.to_display * (rgb_file * self.scale);
        SceneLinear(self.t.gamut.map(scene, self.ctx.luminance, f64::INFINITY))
    }

    fn signal(&self, scene: SceneLinear) -> Encoded {
        let mut scene = scene;
        if let Some(grade) = &self.t.lut {
            match grade.placement {
                LutPlacement::Baked(shaper) => {
                    return Encoded(
                        grade
                            .cube
                            .apply(shaper.encode_rgb(scene.0), grade.interpolation),
                    );
                }
                LutPlacement::Scene(shaper) => {
                    scene = SceneLinear(
                        shaper.decode_rgb(
                            grade
                                .cube
                                .apply(shaper.encode_rgb(scene.0), grade.interpolation),
                        ),
                    );
                }
                LutPlacement::Display => {}
            }
        }
        let toned = self.t.tone.apply(scene.0, self.t.tone_on, &self.ctx);
        let mapped = DisplayLinear(self.t.gamut.after_tone_curve().map(
            toned,
            self.ctx.luminance,
            self.ctx.peak,
        ));
        let encoded = self.t.display.encode(mapped);
        match &self.t.lut {
            Some(LutGrade {
                cube,
                interpolation,
                placement: LutPlacement::Display,
            }) => Encoded(cube.apply(encoded.0, *interpolation)),
            _ => encoded,
        }
    }
}

/// Applies the display transform to a scene-referred EXR.
///
/// # Errors
/// [`DisplayError::MissingLayer`]/[`DisplayError::MissingChannels`] if the beauty layer or its
/// R, G, B (or the `albedo` layer for `auto:lighting`) is missing; [`DisplayError::Exposure`] if
/// an automatic exposure finds no usable pixel.
pub fn render_to_display(
    image: &ExrImage,
    t: &DisplayTransform,
) -> Result<DisplayImage, DisplayError> {
    let [r, g, b] = rgb_channels(image, &t.layer)?;
    let space = image.rgb_space();
    let white = image.white_luminance.map_or(1.0, f64::from);
    let k = space.luminance_coefficients();
    let n = image.width * image.height;
    // A NaN or infinite pixel has no colour to show: it is shown black, and counted for a warning.
    let pixel = |i: usize| {
        let rgb = DVec3::new(f64::from(r[i]), f64::from(g[i]), f64::from(b[i])) * white;
        if rgb.is_finite() {
            rgb
        } else {
            DVec3::ZERO
        }
    };
    let non_finite = (0..n)
        .into_par_iter()
        .filter(|&i| !(r[i].is_finite() && g[i].is_finite() && b[i].is_finite()))
        .count();
    let luminance: Vec<f64> = (0..n).into_par_iter().map(|i| k.dot(pixel(i))).collect();
    let albedo = if t.exposure.needs_albedo() {
        let layer = image
            .layer("albedo")
            .ok_or_else(|| DisplayError::MissingLayer {
                layer: "albedo".into(),
                needed_by: "--exposure auto:lighting (render with the albedo AOV)".into(),
            })?;
        let [ar, ag, ab] = rgb_channels(image, &layer.name)?;
        Some(
            (0..n)
                .map(|i| {
                    k.dot(DVec3::new(
                        f64::from(ar[i]),
                        f64::from(ag[i]),
                        f64::from(ab[i]),
                    ))
                })
                .collect::<Vec<f64>>(),
        )
    } else {
        None
    };
    let exposure = t.exposure.resolve(&ExposureInput {
        luminance_cd_m2: &luminance,
        albedo_luminance: albedo.as_deref(),
    })?;
    let scene_max = luminance
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        * exposure.scale;

    let display_space = t.display.space();
    let ctx = ToneContext::new(
        display_space,
        t.display.peak(),
        t.display.white_cd_m2(),
        scene_max.max(1e-6),
    );
    let to_display = conversion_matrix(&space, display_space, Some(ChromaticAdaptation::Bradford));
    let prepared = Prepared {
        t,
        to_display,
        scale: exposure.scale,
        ctx,
    };

    let mut warnings = Vec::new();
    if exposure.nothing_to_meter {
        warnings.push(format!(
            "the image is black (no pixel has positive luminance): --exposure {} has nothing to meter, so the display image is black; {} is used",
            t.exposure, exposure
        ));
    }
    if non_finite > 0 {
        warnings.push(format!(
            "{non_finite} of {n} pixels have a NaN or infinite R, G or B; they are shown black"
        ));
    }
    let signal: Vec<DVec3> = (0..n)
        .into_par_iter()
        .map(|i| prepared.signal(prepared.scene(pixel(i))).0)
        .collect();
    let pixels = if t.display.is_exr() {
        DisplayPixels::Exr(ExrImage {
            white_luminance: Some(encode::SCRGB_UNIT_CD_M2 as f32),
            attributes: vec![
                (
                    "unweave:display".into(),
                    AttributeValue::Text("scRGB (linear BT.709, 1.0 = 80 cd/m2)".into()),
                ),
                (
                    "unweave:ev100".into(),
                    AttributeValue::F64(exposure.ev100()),
                ),
            ],
            half: true,
            ..ExrImage::rgb(image.width, image.height, RgbSpace::srgb(), |i| {
                signal[i].as_vec3().to_array()
            })
        })
    } else {
        let mut bits = t.bits;
        if t.display.needs_16_bit() && bits != 16 {
            warnings.push(format!(
                "HDR signals are written as 16-bit PNG (--bits {bits} ignored)"
            ));
            bits = 16;
        }
        let max = f64::from((1u32 << bits) - 1);
        let dither = t.dither && bits == 8;
        let rgb: Vec<u16> = signal
            .par_iter()
            .enumerate()
            .flat_map_iter(|(i, v)| {
                (0..3).map(move |c| {
                    let code = v[c].clamp(0.0, 1.0) * max;
                    // Not within a code of either end, where the clamp would keep only part of
                    // the noise: black would be lifted (and peak white lowered) by up to a
                    // quarter code on average. There the value is rounded.
                    let noise = if dither && code >= 1.0 && code <= max - 1.0 {
                        tpdf(i, c)
                    } else {
                        0.0
                    };
                    (code + noise).round().clamp(0.0, max) as u16
                })
            })
            .collect();
        let colour = t
            .display
            .png_colour()
            .expect("PNG encodings have a colour tag");
        // HDR10 static metadata: the light levels of the PQ signal as written, in cd/m².
        let hdr = matches!(colour, PngColour::Bt2100Pq).then(|| {
            let pixel_max: Vec<f64> = rgb
                .par_chunks_exact(3)
                .map(|c| {
                    c.iter()
                        .map(|&v| transfer::pq_eotf(f64::from(v) / max))
                        .fold(0.0, f64::max)
                })
                .collect();
            HdrMetadata {
                mastering_peak_cd_m2: t.display.peak() * t.display.white_cd_m2(),
                max_cll_cd_m2: pixel_max.iter().copied().fold(0.0, f64::max),
                max_fall_cd_m2: pixel_max.iter().sum::<f64>() / pixel_max.len().max(1) as f64,
            }
        });
        DisplayPixels::Png {
            rgb,
            bits,
            colour,
            hdr,
        }
    };
    Ok(DisplayImage {
        width: image.width,
        height: image.height,
        exposure,
        pixels,
        warnings,
    })
}

/// Bakes tone curve, gamut map and encoding (and a scene- or display-referred grade already in
/// `t.lut`) into one 3D LUT of `size`, indexed by `shaper` values of exposed scene RGB in the
/// display's primaries — the input a [`LutPlacement::Baked`] grade expects. `scene_max` is the
/// largest scene value (for Drago). The exposure of `t` is not baked (it is applied before the
/// shaper, so automatic exposure keeps working).
#[must_use]
pub fn bake_lut(t: &DisplayTransform, shaper: Shaper, size: usize, scene_max: f64) -> Lut3d {
    let ctx = ToneContext::new(
        t.display.space(),
        t.display.peak(),
        t.display.white_cd_m2(),
        scene_max,
    );
    let p = Prepared {
        t,
        to_display: DMat3::IDENTITY,
        scale: 1.0,
        ctx,
    };
    Lut3d::from_fn(size, |s| p.signal(SceneLinear(shaper.decode_rgb(s))).0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grey_image(values: &[f32], w: usize) -> ExrImage {
        ExrImage {
            chromaticities: None,
            white_luminance: None,
            ..ExrImage::rgb(w, values.len() / w, RgbSpace::srgb(), |i| [values[i]; 3])
        }
    }

    #[test]
    fn srgb_mid_grey_through_clip() {
        // 18 cd/m² grey, nits:100 → scene 0.18 → clip → sRGB 0.4614 → 8-bit 118 (no dither).
        let image = grey_image(&[18.0; 4], 2);
        let t = DisplayTransform {
            exposure: "nits:100".parse().unwrap(),
            tone: ToneCurve::Clip,
            dither: false,
            ..Default::default()
        };
        let out = render_to_display(&image, &t).unwrap();
        let DisplayPixels::Png { rgb, bits, .. } = out.pixels else {
            panic!()
        };
        assert_eq!(bits, 8);
        assert!(rgb.iter().all(|&v| v == 118), "{rgb:?}");
        assert!((out.exposure.scale - 0.01).abs() < 1e-15);
    }

    #[test]
    fn white_luminance_scales_input() {
        let mut image = grey_image(&[0.18; 4], 2);
        image.white_luminance = Some(100.0);
        let t = DisplayTransform {
            exposure: "nits:100".parse().unwrap(),
            tone: ToneCurve::Clip,
            dither: false,
            ..Default::default()
        };
        let DisplayPixels::Png { rgb, .. } = render_to_display(&image, &t).unwrap().pixels else {
            panic!()
        };
        assert!(rgb.iter().all(|&v| v == 118));
    }

    #[test]
    fn missing_rgb_is_a_clear_error() {
        let mut image = grey_image(&[1.0; 4], 2);
        image.layers[0].channels.retain(|(n, _)| n != "G");
        let err = render_to_display(&image, &DisplayTransform::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("no G channel") && err.contains("R, B"),
            "{err}"
        );
        let t = DisplayTransform {
            exposure: "auto:lighting".parse().unwrap(),
            ..Default::default()
        };
        let err = render_to_display(&grey_image(&[1.0; 4], 2), &t)
            .unwrap_err()
            .to_string();
        assert!(err.contains("\"albedo\""), "{err}");
    }

    #[test]
    fn dither_averages_to_the_exact_value() {
        // A flat 0.3 sRGB signal (between codes 76 and 77) dithers to a mean within 0.01 code.
        let target = 0.3f64;
        let linear = transfer::srgb_decode(target);
        let image = grey_image(&vec![(linear * 100.0) as f32; 64 * 64], 64);
        let t = DisplayTransform {
            exposure: "nits:100".parse().unwrap(),
            tone: ToneCurve::Clip,
            gamut: GamutMap::Clip,
            ..Default::default()
        };
        let DisplayPixels::Png { rgb, .. } = render_to_display(&image, &t).unwrap().pixels else {
            panic!()
        };
        let mean = rgb.iter().map(|&v| f64::from(v)).sum::<f64>() / rgb.len() as f64;
        let exact = transfer::srgb_encode(f64::from((linear * 100.0) as f32) / 100.0) * 255.0;
        assert!((mean - exact).abs() < 0.02, "mean {mean}, exact {exact}");
        assert!(
            rgb.iter().any(|&v| v != rgb[0]),
            "dither produces varying codes"
        );
    }

    #[test]
    fn hdr10_png_carries_its_light_levels() {
        // Patches of 100 and 50 cd/m² at nits:100 through clip: scene 1.0 and 0.5 of reference
        // white, 203 and 101.5 cd/m² on the display. MaxCLL is the brighter, MaxFALL their mean;
        // the mastering display is the target (1000 cd/m², Rec.2020, D65). Read back by the png
        // crate's decoder, which parses the chunks by PNG 3rd edition.
        let image = grey_image(&[100.0, 50.0], 2);
        let t = DisplayTransform {
            exposure: "nits:100".parse().unwrap(),
            tone: ToneCurve::Clip,
            gamut: GamutMap::Clip,
            display: "hdr10".parse().unwrap(),
            ..Default::default()
        };
        let path =
            std::env::temp_dir().join(format!("unweave-hdr-meta-{}.png", std::process::id()));
        render_to_display(&image, &t).unwrap().write(&path).unwrap();
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let reader = decoder.read_info().unwrap();
        let info = reader.info();
        let clli = info.content_light_level.expect("a cLLI chunk");
        let units = |cd_m2: f64| (cd_m2 * 1e4).round() as u32;
        // 16-bit PQ codes hold these to about 0.01 %.
        let near =
            |got: u32, want: f64| (f64::from(got) / f64::from(units(want)) - 1.0).abs() < 2e-4;
        assert!(near(clli.max_content_light_level, 203.0), "{clli:?}");
        assert!(near(clli.max_frame_average_light_level, 152.25), "{clli:?}");
        let mdcv = info.mastering_display_color_volume.expect("an mDCV chunk");
        assert_eq!(mdcv.max_luminance, units(1000.0));
        assert_eq!(mdcv.min_luminance, 0);
        let c = mdcv.chromaticities;
        let xy = |v: (png::ScaledFloat, png::ScaledFloat)| (v.0.into_value(), v.1.into_value());
        assert_eq!(xy(c.red), (0.708, 0.292));
        assert_eq!(xy(c.green), (0.17, 0.797));
        assert_eq!(xy(c.blue), (0.131, 0.046));
        assert_eq!(xy(c.white), (0.3127, 0.329));
        std::fs::remove_file(path).unwrap();
        // SDR output has neither chunk.
        let sdr = render_to_display(&image, &DisplayTransform::default()).unwrap();
        assert!(matches!(sdr.pixels, DisplayPixels::Png { hdr: None, .. }));
    }

    #[test]
    fn dither_leaves_black_and_clipped_white_alone() {
        // Black and a signal clipped at peak are exact codes: noise there could only be clamped
        // on one side, lifting black to a mean of about a quarter code.
        for (nits, code) in [(0.0f32, 0u16), (500.0, 255)] {
            let image = grey_image(&vec![nits; 32 * 32], 32);
            let t = DisplayTransform {
                exposure: "nits:100".parse().unwrap(),
                tone: ToneCurve::Clip,
                gamut: GamutMap::Clip,
                ..Default::default()
            };
            let DisplayPixels::Png { rgb, .. } = render_to_display(&image, &t).unwrap().pixels
            else {
                panic!()
            };
            assert!(
                rgb.iter().all(|&v| v == code),
                "{nits} cd/m²: {:?}",
                &rgb[..6]
            );
        }
    }
}
