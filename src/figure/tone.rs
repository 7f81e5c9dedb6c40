//! `tone-curves` and `tone-transforms` (Fig. 8.15): the display module's tone reproduction
//! operators ([`crate::display::tonemap`]).
//!
//! `tone-curves` evaluates every operator of [`TONE_CURVE_NAMES`] with its default parameters
//! on a grey (R = G = B) scene value through [`ToneCurve::apply`] per channel, the path a
//! pixel takes in [`crate::display::render_to_display`], for an SDR sRGB display (peak 1 =
//! reference white, Drago with L_wmax = 16), and plots display value against scene value on a
//! log₁₀ axis with middle grey 0.18 marked.
//!
//! `tone-transforms` takes one high-dynamic-range image — a spectral render of the built-in
//! Cornell box (Mitsuba 3's `cornell_box()`, `scenes/cornell-box.gltf`), of `--scene`, or the
//! EXR given with `--hdr` — and sends it through the complete display transform with the
//! default exposure (log-average to 0.18), `desaturate` gamut map and sRGB encoding, changing
//! only the tone operator: `clip`, `reinhard` (per channel), `hable2010` (a filmic curve) and
//! `frostbite` (hue-preserving, on ICtCp intensity).

use std::path::Path;
use std::str::FromStr;
use std::sync::atomic::AtomicBool;

use glam::DVec3;

use super::draw::{Curve, Drawing, ImageGrid, ImagePanel, LegendAt, LinePlot};
use super::{FigureError, FigureOptions};
use crate::accel::Accel;
use crate::color::{Observer, RgbSpace};
use crate::display::tonemap::TONE_CURVE_NAMES;
use crate::display::{
    render_to_display, DisplayPixels, DisplayTransform, ToneContext, ToneCurve, ToneOn,
};
use crate::film::PixelFilter;
use crate::integrator::{render, RenderSettings};
use crate::io::{read_exr, ExrImage};
use crate::scene::Scene;
use crate::spectrum::carrier::{ColorContext, Spectral};

/// Middle grey, the scene value marked on `tone-curves`.
pub const MIDDLE_GREY: f64 = 0.18;

/// One operator's curve.
#[derive(Debug, Clone, PartialEq)]
pub struct ToneCurveSeries {
    /// The `--tonemap` name.
    pub name: String,
    /// The operator with default parameters.
    pub curve: ToneCurve,
    /// Display value (units of reference white) at each of [`ToneCurvesData::scene_values`].
    pub display_values: Vec<f64>,
    /// Display value of middle grey.
    pub at_middle_grey: f64,
}

/// The `tone-curves` series.
#[derive(Debug, Clone, PartialEq)]
pub struct ToneCurvesData {
    /// Scene values (after exposure), log-spaced over 10⁻³–10³.
    pub scene_values: Vec<f64>,
    /// One series per operator, in [`TONE_CURVE_NAMES`] order (`none` = `clip` left out).
    pub curves: Vec<ToneCurveSeries>,
}

impl ToneCurvesData {
    /// The series of operator `name`.
    #[must_use]
    pub fn curve(&self, name: &str) -> Option<&ToneCurveSeries> {
        self.curves.iter().find(|c| c.name == name)
    }
}

/// Display value of the grey scene value `x` through `curve` (per channel, SDR sRGB context):
/// the luminance of the result.
#[must_use]
pub fn grey_response(curve: &ToneCurve, x: f64, ctx: &ToneContext) -> f64 {
    ctx.luminance
        .dot(curve.apply(DVec3::splat(x), ToneOn::Rgb, ctx))
}

/// Every operator's grey response.
#[must_use]
pub fn curves_data() -> ToneCurvesData {
    let ctx = ToneContext::sdr_srgb();
    let n = 241;
    let scene_values: Vec<f64> = (0..n)
        .map(|i| 10f64.powf(-3.0 + 6.0 * i as f64 / (n - 1) as f64))
        .collect();
    let curves = TONE_CURVE_NAMES
        .iter()
        .filter(|&&name| name != "none")
        .filter_map(|&name| {
            let curve = ToneCurve::from_str(name).ok()?;
            Some(ToneCurveSeries {
                name: name.to_owned(),
                display_values: scene_values
                    .iter()
                    .map(|&x| grey_response(&curve, x, &ctx))
                    .collect(),
                at_middle_grey: grey_response(&curve, MIDDLE_GREY, &ctx),
                curve,
            })
        })
        .collect();
    ToneCurvesData {
        scene_values,
        curves,
    }
}

const PALETTE: [[u8; 3]; 13] = [
    [0, 0, 0],
    [214, 39, 40],
    [255, 127, 14],
    [188, 189, 34],
    [44, 160, 44],
    [23, 190, 207],
    [31, 119, 180],
    [148, 103, 189],
    [227, 119, 194],
    [140, 86, 75],
    [127, 127, 127],
    [0, 100, 0],
    [90, 0, 140],
];

/// The `tone-curves` plot.
#[must_use]
pub fn curves_drawing(d: &ToneCurvesData) -> Drawing {
    let mut plot = LinePlot::new(
        "Tone operators (SDR sRGB, peak = reference white = 1)",
        "scene value after exposure (log scale; 0.18 = middle grey)",
        "display value (× reference white)",
        (1e-3, 1e3),
        (0.0, 1.05),
    );
    plot.log_x = true;
    for (i, c) in d.curves.iter().enumerate() {
        let label = format!("{} (0.18 → {:.3})", c.name, c.at_middle_grey);
        let points = d
            .scene_values
            .iter()
            .copied()
            .zip(c.display_values.iter().copied())
            .collect();
        let curve = Curve::new(label, points, PALETTE[i % PALETTE.len()]);
        plot.curves
            .push(if i % 2 == 1 { curve.dashed() } else { curve });
    }
    plot.vlines.push((MIDDLE_GREY, " 0.18".into()));
    plot.legend = LegendAt::UpperLeft;
    Drawing::Plot(plot)
}

/// One tone-mapped image.
#[derive(Debug, Clone, PartialEq)]
pub struct TonePanel {
    /// The `--tonemap` name.
    pub name: String,
    /// Caption.
    pub caption: String,
    /// 8-bit sRGB, interleaved.
    pub rgb: Vec<u8>,
}

/// The `tone-transforms` images.
#[derive(Debug, Clone, PartialEq)]
pub struct ToneTransformsData {
    /// Where the HDR image came from.
    pub source: String,
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// The scene-referred image (luminance in cd/m²).
    pub hdr: ExrImage,
    /// Scene value = scale × cd/m², the exposure used.
    pub exposure_scale: f64,
    /// Brightest pixel luminance over the log-average, a measure of the dynamic range.
    pub brightest_over_mean: f64,
    /// clip, reinhard, hable2010, frostbite.
    pub panels: Vec<TonePanel>,
}

/// The four operators of `tone-transforms` with their captions.
pub const TRANSFORMS: [(&str, &str); 4] = [
    ("clip", "clip"),
    ("reinhard", "Reinhard 2002, per channel"),
    ("hable2010", "filmic: Hable 2010"),
    ("frostbite", "hue-preserving: Frostbite (ICtCp)"),
];

const CORNELL_BOX_GLTF: &[u8] = include_bytes!("../../scenes/cornell-box.gltf");

/// A spectral render (CIE 1931 2°, linear sRGB working space) as a scene-referred EXR image.
///
/// # Errors
/// [`FigureError::Render`] when the scene cannot be loaded or has no camera.
pub fn render_hdr(
    scene_path: Option<&Path>,
    size: usize,
    spp: u64,
) -> Result<(ExrImage, String), FigureError> {
    let (scene, source) = match scene_path {
        Some(p) => (
            Scene::load(p).map_err(|e| FigureError::Render(e.to_string()))?,
            p.display().to_string(),
        ),
        None => (
            Scene::load_from_slice(
                CORNELL_BOX_GLTF,
                Path::new("cornell-box.gltf (built-in)"),
                Path::new("."),
            )
            .map_err(|e| FigureError::Render(e.to_string()))?,
            "built-in Cornell box (Mitsuba 3 cornell_box())".to_owned(),
        ),
    };
    let camera = scene
        .camera(None)
        .map_err(|e| FigureError::Render(e.to_string()))?
        .clone();
    let accel = Accel::build(&scene.positions, &scene.triangles);
    let space = RgbSpace::srgb();
    let ctx = ColorContext::new(space, Observer::cie1931_2());
    let settings = RenderSettings {
        width: size,
        height: size,
        sample_start: 0,
        sample_end: spp,
        seed: 0, // `unweave render`'s default seed
        max_depth: 8,
        rr_depth: 5,
        filter: PixelFilter::Box,
        sampler: crate::integrator::SamplerKind::default(),
        light_sampling: crate::light::TriangleSampling::default(),
        light_selection: crate::light::LightSelection::default(),
        ray_batches: crate::integrator::RayBatches::Auto,
    };
    let out = render::<Spectral>(
        &scene,
        &accel,
        &ctx,
        &camera,
        &settings,
        &|_| {},
        &AtomicBool::new(false),
    );
    let image = ExrImage::rgb(size, size, space, |i| out.rgb[i].to_array());
    Ok((
        image,
        format!("{source}, spectral, {size}×{size}, {spp} spp"),
    ))
}

/// Tone-maps `hdr` with the four operators of [`TRANSFORMS`].
///
/// # Errors
/// [`FigureError::Render`] if the display transform fails (no RGB layer, no usable pixel).
pub fn transforms_from_image(
    hdr: ExrImage,
    source: String,
) -> Result<ToneTransformsData, FigureError> {
    let mut panels = Vec::new();
    let mut exposure_scale = 0.0;
    for (name, caption) in TRANSFORMS {
        let tone = ToneCurve::from_str(name).map_err(|e| FigureError::Render(e.to_string()))?;
        let transform = DisplayTransform {
            tone,
            tone_on: ToneOn::Rgb,
            dither: false,
            ..DisplayTransform::default()
        };
        let image = render_to_display(&hdr, &transform)
            .map_err(|e| FigureError::Render(format!("{source}: {e}")))?;
        exposure_scale = image.exposure.scale;
        let DisplayPixels::Png { rgb, bits, .. } = image.pixels else {
            return Err(FigureError::Render("expected an SDR image".into()));
        };
        let shift = if bits == 16 { 8 } else { 0 };
        panels.push(TonePanel {
            name: name.to_owned(),
            caption: caption.to_owned(),
            rgb: rgb.iter().map(|&v| (v >> shift) as u8).collect(),
        });
    }
    let lum = luminance_cd_m2(&hdr);
    // The log-average that the panels' exposure metered (black pixels left out): key / scale.
    let log_mean = crate::display::exposure::MIDDLE_GREY / exposure_scale;
    let brightest = lum.iter().copied().fold(0.0, f64::max);
    Ok(ToneTransformsData {
        source,
        width: hdr.width,
        height: hdr.height,
        exposure_scale,
        brightest_over_mean: brightest / log_mean,
        hdr,
        panels,
    })
}

/// Per-pixel luminance in cd/m² of a linear sRGB/Rec.709 EXR (its own primaries if tagged).
#[must_use]
pub fn luminance_cd_m2(hdr: &ExrImage) -> Vec<f64> {
    let space = hdr.rgb_space();
    let k = space.luminance_coefficients();
    let white = hdr.white_luminance.map_or(1.0, f64::from);
    match hdr.layer("") {
        Some(l) => match (l.channel("R"), l.channel("G"), l.channel("B")) {
            (Some(r), Some(g), Some(b)) => (0..r.len())
                .map(|i| {
                    white
                        * k.dot(DVec3::new(
                            f64::from(r[i]),
                            f64::from(g[i]),
                            f64::from(b[i]),
                        ))
                })
                .collect(),
            _ => Vec::new(),
        },
        None => Vec::new(),
    }
}

/// The `tone-transforms` data: the EXR of `options.hdr_image`, or a render of
/// `options.scene` (the built-in Cornell box when `None`).
///
/// # Errors
/// EXR read errors naming the file; scene errors; display transform errors.
pub fn transforms_data(options: &FigureOptions) -> Result<ToneTransformsData, FigureError> {
    let (hdr, source) = match &options.hdr_image {
        Some(path) => (read_exr(path)?, path.display().to_string()),
        None => render_hdr(options.scene.as_deref(), options.render_size, options.spp)?,
    };
    transforms_from_image(hdr, source)
}

/// The `tone-transforms` 2×2 grid.
#[must_use]
pub fn transforms_drawing(d: &ToneTransformsData) -> Drawing {
    Drawing::Images(ImageGrid {
        title: "One HDR image, four tone operators (same exposure, sRGB display)".into(),
        columns: 2,
        panels: d
            .panels
            .iter()
            .map(|p| ImagePanel {
                caption: p.caption.clone(),
                width: d.width,
                height: d.height,
                rgb: p.rgb.clone(),
            })
            .collect(),
        notes: vec![
            format!("source: {}", d.source),
            format!(
                "exposure: log-average → 0.18 (scene value = {:.4} × cd/m²); brightest pixel = {:.0} × log-average",
                d.exposure_scale, d.brightest_over_mean
            ),
        ],
    })
}
