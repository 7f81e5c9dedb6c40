//! OpenEXR read and write (OpenEXR 2 file format, via the `exr` crate), for scene-referred
//! linear images with arbitrary layers and header attributes.
//!
//! # Layers and channel names
//! An [`ExrImage`] is a list of [`ExrLayer`]s. A layer is written as channels named
//! `<layer>.<channel>` in one single-part scan-line file (the OpenEXR "layer" naming
//! convention, as Blender, Nuke and the spectral EXR format of Fichet et al. 2021 use); the main
//! layer has the empty name and its channels are written bare (`R`, `G`, `B`). On reading, each
//! channel name is split at its **last** `.`: `albedo.R` → layer `albedo`, channel `R`;
//! `S0.550,000000nm` (Fichet et al. 2021, *An OpenEXR Layout for Spectral Images*, JCGT 10(3))
//! → layer `S0`, channel `550,000000nm`. Multi-part files are read too; a part's name is
//! prefixed to its layers' names. Channels are returned in file order (the format sorts them by
//! name), so look them up by name with [`ExrLayer::channel`].
//!
//! # Samples
//! Pixels are row-major, top row first, one `Vec<f32>` per channel. Files with `half`, `float`
//! or `uint` channels are all read (uint converted to f32, exact below 2²⁴). Writing stores
//! every channel as `half` when [`ExrImage::half`] is set, otherwise as 32-bit float, with
//! lossless ZIP compression. NaN or infinite samples are refused.
//!
//! # Attributes
//! `chromaticities` (CIE 1931 xy of R, G, B and white) and `whiteLuminance` (cd/m² of RGB
//! (1, 1, 1)) have their own fields; other attributes of type string, float, int or double are
//! in [`ExrImage::attributes`] (sorted by name when read).

use std::path::Path;

use exr::meta::attribute::{AttributeValue as ExrValue, Chromaticities, Text};
use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Image, ImageAttributes, Layer, LayerAttributes,
    ReadChannels, ReadLayers, Vec2, WritableImage,
};

use super::{write_atomically, IoError};

/// The `chromaticities` attribute of a linear RGB space: xy of R, G, B and white.
#[must_use]
pub fn chromaticities_of(space: &crate::color::RgbSpace) -> [[f32; 2]; 4] {
    let xy = |v: glam::DVec2| [v.x as f32, v.y as f32];
    let p = space.primaries_xy;
    [xy(p[0]), xy(p[1]), xy(p[2]), xy(space.white_xy)]
}

/// A header attribute value of one of the types unweave writes.
#[derive(Debug, Clone, PartialEq)]
pub enum AttributeValue {
    /// `string`
    Text(String),
    /// `float`
    F32(f32),
    /// `int`
    I32(i32),
    /// `double`
    F64(f64),
}

/// One layer: a name (`""` for the main RGB layer) and its channels, each a full-resolution
/// row-major buffer (top row first).
#[derive(Debug, Clone, PartialEq)]
pub struct ExrLayer {
    /// Layer name; `""` is the main layer.
    pub name: String,
    /// `(channel name, samples)`, e.g. `("R", data)`.
    pub channels: Vec<(String, Vec<f32>)>,
}

impl ExrLayer {
    /// A layer from its name and channels.
    #[must_use]
    pub fn new(name: impl Into<String>, channels: Vec<(String, Vec<f32>)>) -> Self {
        Self {
            name: name.into(),
            channels,
        }
    }

    /// The samples of the channel called `name`, if present.
    #[must_use]
    pub fn channel(&self, name: &str) -> Option<&[f32]> {
        self.channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// A scene-referred image with layers and header attributes (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ExrImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The layers; the main RGB layer is named `""`.
    pub layers: Vec<ExrLayer>,
    /// CIE 1931 xy of the red, green, blue primaries and the white point.
    pub chromaticities: Option<[[f32; 2]; 4]>,
    /// Luminance in cd/m² of RGB (1, 1, 1) (the `whiteLuminance` attribute).
    pub white_luminance: Option<f32>,
    /// Other header attributes.
    pub attributes: Vec<(String, AttributeValue)>,
    /// Store every channel as 16-bit half float (on reading: every channel was half).
    pub half: bool,
}

impl ExrImage {
    /// The layer called `name` (`""` for the main layer), if present.
    #[must_use]
    pub fn layer(&self, name: &str) -> Option<&ExrLayer> {
        self.layers.iter().find(|l| l.name == name)
    }

    /// A float image with one main R, G, B layer in `space` (its `chromaticities` in the
    /// header), `whiteLuminance` 1 and no other attributes; `rgb(i)` is pixel i, row-major from
    /// the top.
    #[must_use]
    pub fn rgb(
        width: usize,
        height: usize,
        space: &crate::color::RgbSpace,
        rgb: impl Fn(usize) -> [f32; 3],
    ) -> Self {
        let pixels: Vec<[f32; 3]> = (0..width * height).map(rgb).collect();
        let channel = |c: usize| pixels.iter().map(|p| p[c]).collect::<Vec<f32>>();
        Self {
            width,
            height,
            layers: vec![ExrLayer::new(
                "",
                vec![
                    ("R".into(), channel(0)),
                    ("G".into(), channel(1)),
                    ("B".into(), channel(2)),
                ],
            )],
            chromaticities: Some(chromaticities_of(space)),
            white_luminance: Some(1.0),
            attributes: Vec::new(),
            half: false,
        }
    }

    /// The RGB space of the pixels: from `chromaticities`, or Rec.709/D65 when absent (the
    /// OpenEXR default).
    #[must_use]
    pub fn rgb_space(&self) -> crate::color::RgbSpace {
        match self.chromaticities {
            Some(c) => {
                let xy = |v: [f32; 2]| glam::DVec2::new(f64::from(v[0]), f64::from(v[1]));
                crate::color::RgbSpace::from_chromaticities(
                    "exr",
                    xy(c[0]),
                    xy(c[1]),
                    xy(c[2]),
                    xy(c[3]),
                )
            }
            None => crate::color::RgbSpace::srgb().clone(),
        }
    }

    /// The attribute called `name`, if present.
    #[must_use]
    pub fn attribute(&self, name: &str) -> Option<&AttributeValue> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
    }
}

/// Attribute names that the file structure or a dedicated field owns; not allowed in
/// [`ExrImage::attributes`].
const RESERVED: &[&str] = &[
    "tiles",
    "name",
    "type",
    "version",
    "chunkCount",
    "maxSamplesPerPixel",
    "channels",
    "compression",
    "dataWindow",
    "displayWindow",
    "lineOrder",
    "pixelAspectRatio",
    "screenWindowCenter",
    "screenWindowWidth",
    "whiteLuminance",
    "chromaticities",
    "adoptedNeutral",
    "envmap",
    "keyCode",
    "timeCode",
    "framesPerSecond",
    "multiView",
    "worldToCamera",
    "worldToNDC",
    "deepImageState",
    "originalDataWindow",
    "dwaCompressionLevel",
    "preview",
];

/// Standard text attributes that the `exr` crate parses into typed fields.
const TEXT_FIELDS: &[&str] = &[
    "owner",
    "comments",
    "capDate",
    "software",
    "renderingTransform",
    "lookModTransform",
    "view",
    "wrapmodes",
];

/// Standard float attributes that the `exr` crate parses into typed fields.
const FLOAT_FIELDS: &[&str] = &[
    "utcOffset",
    "longitude",
    "latitude",
    "altitude",
    "focus",
    "expTime",
    "aperture",
    "isoSpeed",
    "xDensity",
    "near",
    "far",
    "fieldOfViewHorizontal",
    "fieldOfViewVertical",
];

fn text_field<'a>(a: &'a mut LayerAttributes, name: &str) -> Option<&'a mut Option<Text>> {
    Some(match name {
        "owner" => &mut a.owner,
        "comments" => &mut a.comments,
        "capDate" => &mut a.capture_date,
        "software" => &mut a.software_name,
        "renderingTransform" => &mut a.rendering_transform_name,
        "lookModTransform" => &mut a.look_modification_transform_name,
        "view" => &mut a.view_name,
        "wrapmodes" => &mut a.wrap_mode_name,
        _ => return None,
    })
}

fn float_field<'a>(a: &'a mut LayerAttributes, name: &str) -> Option<&'a mut Option<f32>> {
    Some(match name {
        "utcOffset" => &mut a.utc_offset,
        "longitude" => &mut a.longitude,
        "latitude" => &mut a.latitude,
        "altitude" => &mut a.altitude,
        "focus" => &mut a.focus,
        "expTime" => &mut a.exposure,
        "aperture" => &mut a.aperture,
        "isoSpeed" => &mut a.iso_speed,
        "xDensity" => &mut a.horizontal_density,
        "near" => &mut a.near_clip_plane,
        "far" => &mut a.far_clip_plane,
        "fieldOfViewHorizontal" => &mut a.horizontal_field_of_view,
        "fieldOfViewVertical" => &mut a.vertical_field_of_view,
        _ => return None,
    })
}

fn exr_text(s: &str, what: &str) -> Result<Text, String> {
    Text::new_or_none(s)
        .ok_or_else(|| format!("{what} {s:?} has characters OpenEXR text cannot hold"))
}

/// An attribute value as OpenEXR text, which the `exr` crate holds in Latin-1: characters beyond
/// it (a scene called `日本.gltf`) are written as `\u{65e5}` escapes rather than refused after
/// the render.
fn exr_value_text(s: &str) -> Result<Text, String> {
    let latin1: String = s
        .chars()
        .map(|c| {
            if u32::from(c) <= 0xff {
                c.to_string()
            } else {
                format!("\\u{{{:x}}}", u32::from(c))
            }
        })
        .collect();
    exr_text(&latin1, "attribute value")
}

fn validate_and_build(image: &ExrImage) -> Result<Image<Layer<AnyChannels<FlatSamples>>>, String> {
    let (w, h) = (image.width, image.height);
    if w == 0 || h == 0 {
        return Err(format!("image size {w}×{h} is empty"));
    }
    if i32::try_from(w).is_err() || i32::try_from(h).is_err() {
        return Err(format!("image size {w}×{h} is too large for OpenEXR"));
    }
    let pixels = w * h;
    let mut channels = Vec::new();
    let mut names = std::collections::HashSet::new();
    for layer in &image.layers {
        for (channel, data) in &layer.channels {
            if channel.is_empty() {
                return Err(format!(
                    "layer {:?} has a channel with an empty name",
                    layer.name
                ));
            }
            let full = if layer.name.is_empty() {
                channel.clone()
            } else {
                format!("{}.{channel}", layer.name)
            };
            if !names.insert(full.clone()) {
                return Err(format!("channel {full:?} appears twice"));
            }
            if data.len() != pixels {
                return Err(format!(
                    "channel {full:?} has {} samples, expected {w}×{h} = {pixels}",
                    data.len()
                ));
            }
            if let Some(i) = data.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "channel {full:?} has a non-finite sample ({}) at pixel ({}, {})",
                    data[i],
                    i % w,
                    i / w
                ));
            }
            let samples = if image.half {
                if let Some(i) = data.iter().position(|v| v.abs() > 65504.0) {
                    return Err(format!(
                        "channel {full:?} sample {} at pixel ({}, {}) exceeds the half-float range ±65504",
                        data[i],
                        i % w,
                        i / w
                    ));
                }
                FlatSamples::F16(
                    data.iter()
                        .map(|&v| exr::prelude::f16::from_f32(v))
                        .collect(),
                )
            } else {
                FlatSamples::F32(data.clone())
            };
            channels.push(AnyChannel::new(exr_text(&full, "channel name")?, samples));
        }
    }
    if channels.is_empty() {
        return Err("image has no channels".into());
    }

    let mut layer_attributes = LayerAttributes::default();
    if let Some(white) = image.white_luminance {
        if !white.is_finite() || white <= 0.0 {
            return Err(format!("whiteLuminance {white} is not a positive number"));
        }
        layer_attributes.white_luminance = Some(white);
    }
    for (name, value) in &image.attributes {
        if RESERVED.contains(&name.as_str()) {
            return Err(format!(
                "attribute {name:?} is reserved (set it through its own field)"
            ));
        }
        if let Some(field) = text_field(&mut layer_attributes, name) {
            let AttributeValue::Text(text) = value else {
                return Err(format!("attribute {name:?} must be text"));
            };
            *field = Some(exr_value_text(text)?);
            continue;
        }
        if let Some(field) = float_field(&mut layer_attributes, name) {
            let AttributeValue::F32(v) = value else {
                return Err(format!("attribute {name:?} must be a 32-bit float"));
            };
            *field = Some(*v);
            continue;
        }
        let value = match value {
            AttributeValue::Text(t) => ExrValue::Text(exr_value_text(t)?),
            AttributeValue::F32(v) => ExrValue::F32(*v),
            AttributeValue::I32(v) => ExrValue::I32(*v),
            AttributeValue::F64(v) => ExrValue::F64(*v),
        };
        layer_attributes
            .other
            .insert(exr_text(name, "attribute name")?, value);
    }

    let layer = Layer::new(
        Vec2(w, h),
        layer_attributes,
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    let mut exr_image = Image::from_layer(layer);
    exr_image.attributes =
        ImageAttributes::new(exr::prelude::IntegerBounds::from_dimensions(Vec2(w, h)));
    if let Some([r, g, b, white]) = image.chromaticities {
        exr_image.attributes.chromaticities = Some(Chromaticities {
            red: Vec2(r[0], r[1]),
            green: Vec2(g[0], g[1]),
            blue: Vec2(b[0], b[1]),
            white: Vec2(white[0], white[1]),
        });
    }
    Ok(exr_image)
}

/// Writes `image` to `path` atomically (see [`write_atomically`]).
///
/// # Errors
/// [`IoError::InvalidImage`] (nothing written) if the image is empty, a channel has the wrong
/// number of samples or a NaN/infinite sample (or, with `half`, one beyond ±65504), a name is
/// duplicated or not representable, or an attribute is reserved or mistyped;
/// [`IoError::Io`] if the file cannot be written.
pub fn write_exr(path: &Path, image: &ExrImage) -> Result<(), IoError> {
    let exr_image = validate_and_build(image).map_err(|message| IoError::InvalidImage {
        path: path.to_path_buf(),
        message,
    })?;
    write_atomically(path, |writer| {
        exr_image
            .write()
            .to_buffered(writer)
            .map_err(|e| std::io::Error::other(e.to_string()))
    })
}

type AnyImage = Image<exr::prelude::Layers<AnyChannels<FlatSamples>>>;

fn format_error(path: &Path, message: impl Into<String>) -> IoError {
    IoError::Format {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Most samples (pixels × channels, over all parts) an OpenEXR file read may hold: 16384 × 16384
/// RGBA, 4 GiB as f32.
pub const MAX_EXR_SAMPLES: usize = 1 << 30;

/// Reads any flat (non-deep) OpenEXR file: every part, every channel (half, float or uint),
/// the largest mip/rip level, and the header attributes (see the module docs).
///
/// # Errors
/// [`IoError::Io`] if the file cannot be opened; [`IoError::Format`] if it is not a readable
/// OpenEXR file (truncated, garbage, deep data) or its parts differ in size.
pub fn read_exr(path: &Path) -> Result<ExrImage, IoError> {
    if let Err(source) = std::fs::metadata(path) {
        return Err(IoError::Io {
            path: path.to_path_buf(),
            source,
        });
    }
    // A few kilobytes of compressed zeros can declare gigapixels: the size is checked on the
    // headers before any pixel is allocated. Headers that do not parse are left to the reader,
    // whose message says why.
    if let Ok(meta) = exr::meta::MetaData::read_from_file(path, false) {
        let mut samples = 0usize;
        for header in meta.headers.iter() {
            let size = header.layer_size;
            super::check_image_size(path, "OpenEXR", size.0, size.1)?;
            samples = samples
                .saturating_add((size.0 * size.1).saturating_mul(header.channels.list.len()));
        }
        // Every sample is decoded to an f32 (and its file type first): the channels count too.
        if samples > MAX_EXR_SAMPLES {
            return Err(format_error(
                path,
                format!(
                    "its parts hold {samples} samples (pixels × channels); unweave reads at most {MAX_EXR_SAMPLES} (16384×16384 RGBA)"
                ),
            ));
        }
        // Decoded (up to 4 bytes a sample) and converted to f32: about 8 bytes a sample.
        let need = samples as u64 * 8;
        if let Some(available) = crate::scene::available_memory_bytes().filter(|&a| need > a) {
            return Err(format_error(
                path,
                format!(
                    "reading its {samples} samples needs about {:.1} GB, more than the {:.1} GB of memory available",
                    need as f64 / 1e9,
                    available as f64 / 1e9
                ),
            ));
        }
    }
    let read = || {
        exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .pedantic()
            .from_file(path)
    };
    // The decoder is third-party code fed untrusted bytes: contain any panic as an error.
    let result: Result<AnyImage, _> = std::panic::catch_unwind(std::panic::AssertUnwindSafe(read))
        .map_err(|_| format_error(path, "not a readable OpenEXR file (the decoder failed)"))?;
    let image =
        result.map_err(|e| format_error(path, format!("not a readable OpenEXR file: {e}")))?;

    let first = image
        .layer_data
        .first()
        .ok_or_else(|| format_error(path, "OpenEXR file has no image parts"))?;
    let (width, height) = (first.size.0, first.size.1);
    let mut layers: Vec<ExrLayer> = Vec::new();
    let mut all_half = true;
    for part in &image.layer_data {
        if part.size != first.size {
            return Err(format_error(
                path,
                format!(
                    "OpenEXR parts differ in size ({}×{} and {}×{}); unweave needs one size",
                    width, height, part.size.0, part.size.1
                ),
            ));
        }
        let part_name = part
            .attributes
            .layer_name
            .as_ref()
            .map(|t| t.to_string())
            .unwrap_or_default();
        for channel in &part.channel_data.list {
            let full = channel.name.to_string();
            let (prefix, base) = match full.rfind('.') {
                Some(i) if i + 1 < full.len() => (&full[..i], &full[i + 1..]),
                _ => ("", full.as_str()),
            };
            let layer_name = match (part_name.is_empty(), prefix.is_empty()) {
                (true, _) => prefix.to_string(),
                (false, true) => part_name.clone(),
                (false, false) => format!("{part_name}.{prefix}"),
            };
            if !matches!(channel.sample_data, FlatSamples::F16(_)) {
                all_half = false;
            }
            let data: Vec<f32> = channel.sample_data.values_as_f32().collect();
            match layers.iter_mut().find(|l| l.name == layer_name) {
                Some(layer) => layer.channels.push((base.to_string(), data)),
                None => layers.push(ExrLayer::new(layer_name, vec![(base.to_string(), data)])),
            }
        }
    }
    // The main layer first, the others in file order.
    layers.sort_by_key(|l| !l.name.is_empty());

    let chromaticities = image.attributes.chromaticities.map(|c| {
        [
            [c.red.0, c.red.1],
            [c.green.0, c.green.1],
            [c.blue.0, c.blue.1],
            [c.white.0, c.white.1],
        ]
    });
    let mut own = first.attributes.clone();
    let mut attributes = Vec::new();
    for name in TEXT_FIELDS {
        if let Some(Some(text)) = text_field(&mut own, name) {
            attributes.push((name.to_string(), AttributeValue::Text(text.to_string())));
        }
    }
    for name in FLOAT_FIELDS {
        if let Some(Some(v)) = float_field(&mut own, name) {
            attributes.push((name.to_string(), AttributeValue::F32(*v)));
        }
    }
    for (name, value) in own.other.iter().chain(image.attributes.other.iter()) {
        let value = match value.clone() {
            ExrValue::Text(t) => AttributeValue::Text(t.to_string()),
            ExrValue::F32(v) => AttributeValue::F32(v),
            ExrValue::I32(v) => AttributeValue::I32(v),
            ExrValue::F64(v) => AttributeValue::F64(v),
            _ => continue,
        };
        attributes.push((name.to_string(), value));
    }
    attributes.sort_by(|a, b| a.0.cmp(&b.0));
    let white_luminance = first.attributes.white_luminance;
    if let Some(w) = white_luminance.filter(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(format_error(
            path,
            format!("attribute whiteLuminance is {w}; expected a positive number (the cd/m² of RGB 1, 1, 1)"),
        ));
    }
    if let Some(c) = chromaticities {
        // Finite, the white inside the diagram (y > 0), the primaries spanning a triangle.
        let [r, g, b, w] = c.map(|p| glam::DVec2::new(f64::from(p[0]), f64::from(p[1])));
        let area = (g - r).perp_dot(b - r).abs() / 2.0;
        if !(c.iter().flatten().all(|v| v.is_finite()) && w.y > 0.0 && area > 1e-6) {
            return Err(format_error(
                path,
                format!(
                    "attribute chromaticities {c:?} is not an RGB space: expected finite CIE xy of three primaries that span a triangle and a white with y > 0"
                ),
            ));
        }
    }
    Ok(ExrImage {
        width,
        height,
        layers,
        chromaticities,
        white_luminance,
        attributes,
        half: all_half,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("unweave-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn ramp(n: usize, scale: f32) -> Vec<f32> {
        (0..n).map(|i| (i as f32 * 0.37 + 0.01) * scale).collect()
    }

    fn sample_image(half: bool) -> ExrImage {
        let (w, h) = (7, 5);
        let n = w * h;
        let ch = |name: &str, s: f32| (name.to_string(), ramp(n, s));
        ExrImage {
            width: w,
            height: h,
            layers: vec![
                ExrLayer::new("", vec![ch("R", 1.0), ch("G", 2.0), ch("B", 3.0)]),
                ExrLayer::new("albedo", vec![ch("R", 0.1), ch("G", 0.2), ch("B", 0.3)]),
                ExrLayer::new("normal", vec![ch("X", -0.1), ch("Y", 0.05), ch("Z", 0.02)]),
                ExrLayer::new("depth", vec![ch("Z", 10.0)]),
                ExrLayer::new("material_id", vec![ch("ID", 1.0)]),
                ExrLayer::new("S0", vec![ch("550,000000nm", 0.5), ch("560,000000nm", 0.6)]),
            ],
            chromaticities: Some([
                [0.708, 0.292],
                [0.170, 0.797],
                [0.131, 0.046],
                [0.3127, 0.3290],
            ]),
            white_luminance: Some(179.0),
            attributes: vec![
                ("owner".into(), AttributeValue::Text("unweave tests".into())),
                ("spp".into(), AttributeValue::I32(64)),
                (
                    "unweave:mode".into(),
                    AttributeValue::Text("spectral".into()),
                ),
                ("unweave:render_time_s".into(), AttributeValue::F64(12.5)),
                ("unweave:scale".into(), AttributeValue::F32(0.25)),
            ],
            half,
        }
    }

    fn assert_same(written: &ExrImage, read: &ExrImage, tolerance: f32) {
        assert_eq!((read.width, read.height), (written.width, written.height));
        assert_eq!(read.layers.len(), written.layers.len());
        assert_eq!(read.layers[0].name, "", "main layer comes first");
        for layer in &written.layers {
            let back = read
                .layer(&layer.name)
                .unwrap_or_else(|| panic!("layer {:?} missing", layer.name));
            assert_eq!(
                back.channels.len(),
                layer.channels.len(),
                "layer {:?}",
                layer.name
            );
            for (name, data) in &layer.channels {
                let got = back
                    .channel(name)
                    .unwrap_or_else(|| panic!("{}.{name} missing", layer.name));
                for (a, b) in data.iter().zip(got) {
                    assert!(
                        (a - b).abs() <= tolerance * a.abs().max(1e-3),
                        "{}.{name}: {a} vs {b}",
                        layer.name
                    );
                }
            }
        }
        assert_eq!(read.chromaticities, written.chromaticities);
        assert_eq!(read.white_luminance, written.white_luminance);
        assert_eq!(read.attributes, written.attributes);
        assert_eq!(read.half, written.half);
    }

    #[test]
    fn round_trip_f32_is_exact() {
        let path = scratch("round_trip.exr");
        let image = sample_image(false);
        write_exr(&path, &image).unwrap();
        let back = read_exr(&path).unwrap();
        assert_same(&image, &back, 0.0);
        // Exactly the channel names of the OpenEXR layer convention.
        assert!(back.layer("S0").unwrap().channel("550,000000nm").is_some());
    }

    #[test]
    fn round_trip_half_within_half_precision() {
        let path = scratch("round_trip_half.exr");
        let image = sample_image(true);
        write_exr(&path, &image).unwrap();
        let back = read_exr(&path).unwrap();
        // half has an 11-bit significand: relative error ≤ 2^-11.
        assert_same(&image, &back, 1.0 / 2048.0);
        // And it really is half: the file is smaller than the f32 one.
        let full = scratch("round_trip_full_size.exr");
        let mut noisy = sample_image(false);
        noisy.width = 64;
        noisy.height = 64;
        for layer in &mut noisy.layers {
            for (_, data) in &mut layer.channels {
                *data = (0..64 * 64)
                    .map(|i| ((i * 7919) % 1000) as f32 * 0.001_37)
                    .collect();
            }
        }
        write_exr(&full, &noisy).unwrap();
        noisy.half = true;
        write_exr(&path, &noisy).unwrap();
        let (half_size, full_size) = (
            std::fs::metadata(&path).unwrap().len(),
            std::fs::metadata(&full).unwrap().len(),
        );
        assert!(
            half_size * 10 < full_size * 7,
            "half {half_size} B vs float {full_size} B"
        );
    }

    #[test]
    fn refuses_non_finite_and_bad_shapes_without_writing() {
        let path = scratch("refused.exr");
        let _ = std::fs::remove_file(&path);
        let mut image = sample_image(false);
        image.layers[0].channels[1].1[9] = f32::NAN;
        let err = write_exr(&path, &image).unwrap_err().to_string();
        assert!(
            err.contains("refused.exr") && err.contains("non-finite") && err.contains("(2, 1)"),
            "{err}"
        );
        assert!(!path.exists());
        let mut image = sample_image(false);
        image.layers[1].channels[0].1.pop();
        let err = write_exr(&path, &image).unwrap_err().to_string();
        assert!(
            err.contains("albedo.R") && err.contains("34 samples"),
            "{err}"
        );
        let mut image = sample_image(false);
        image
            .attributes
            .push(("whiteLuminance".into(), AttributeValue::F32(1.0)));
        assert!(write_exr(&path, &image)
            .unwrap_err()
            .to_string()
            .contains("reserved"));
        let mut image = sample_image(true);
        image.layers[0].channels[0].1[0] = 1e6;
        assert!(write_exr(&path, &image)
            .unwrap_err()
            .to_string()
            .contains("65504"));
        assert!(!path.exists());
    }

    #[test]
    fn truncated_or_garbage_files_are_errors() {
        let good = scratch("good.exr");
        write_exr(&good, &sample_image(false)).unwrap();
        let bytes = std::fs::read(&good).unwrap();
        for cut in [0, 4, 100, bytes.len() / 2, bytes.len() - 10] {
            let path = scratch(&format!("cut{cut}.exr"));
            std::fs::write(&path, &bytes[..cut]).unwrap();
            let err = read_exr(&path).expect_err("truncated file must not read");
            assert!(err.to_string().contains(&format!("cut{cut}.exr")), "{err}");
        }
        let garbage = scratch("garbage.exr");
        std::fs::write(
            &garbage,
            b"this is not an OpenEXR file at all, just some text",
        )
        .unwrap();
        let err = read_exr(&garbage).unwrap_err().to_string();
        assert!(
            err.contains("garbage.exr") && err.contains("OpenEXR"),
            "{err}"
        );
        // Corrupt bytes in the middle of the pixel data.
        let mut corrupt = bytes.clone();
        let mid = corrupt.len() / 2;
        for b in &mut corrupt[mid..mid + 64] {
            *b ^= 0x5a;
        }
        let path = scratch("corrupt.exr");
        std::fs::write(&path, &corrupt).unwrap();
        let _ = read_exr(&path); // must not panic; an error or (rarely) a decodable image
        let missing = read_exr(&scratch("does-not-exist.exr"))
            .unwrap_err()
            .to_string();
        assert!(missing.contains("does-not-exist.exr"), "{missing}");
    }

    #[test]
    fn reads_files_written_by_other_layouts() {
        // A multi-part file with a uint channel, as other tools write: part names prefix layers.
        let path = scratch("multipart.exr");
        let size = Vec2(3, 2);
        let rgb = AnyChannels::sort(
            vec![
                AnyChannel::new("R", FlatSamples::F32(vec![1.0; 6])),
                AnyChannel::new(
                    "G",
                    FlatSamples::F16(vec![exr::prelude::f16::from_f32(0.5); 6]),
                ),
                AnyChannel::new("B", FlatSamples::F32(vec![0.25; 6])),
            ]
            .into(),
        );
        let ids = AnyChannels::sort(
            vec![AnyChannel::new(
                "ID",
                FlatSamples::U32(vec![0, 1, 2, 3, 4, 5]),
            )]
            .into(),
        );
        let image = Image::from_layers(
            ImageAttributes::new(exr::prelude::IntegerBounds::from_dimensions(size)),
            vec![
                Layer::new(
                    size,
                    LayerAttributes::named("beauty"),
                    Encoding::FAST_LOSSLESS,
                    rgb,
                ),
                Layer::new(
                    size,
                    LayerAttributes::named("material_id"),
                    Encoding::UNCOMPRESSED,
                    ids,
                ),
            ],
        );
        image.write().to_file(&path).unwrap();
        let back = read_exr(&path).unwrap();
        assert_eq!((back.width, back.height), (3, 2));
        assert_eq!(
            back.layer("beauty").unwrap().channel("G").unwrap(),
            &[0.5; 6]
        );
        assert_eq!(
            back.layer("material_id").unwrap().channel("ID").unwrap(),
            &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
        );
        assert!(!back.half);
        assert_eq!(back.chromaticities, None);
    }
}
