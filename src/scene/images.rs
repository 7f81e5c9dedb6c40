//! Texture images of a glTF file: PNG and JPEG (glTF 2.0 §3.8.2, decoded by the `gltf` crate's
//! importer) and WebP through `EXT_texture_webp` (Khronos vendor extension: a texture's
//! `extensions.EXT_texture_webp.source` names a WebP image, preferred over the optional PNG/JPEG
//! fallback in `source`), decoded by the `image` crate. Texels are kept as stored (8-bit, 16-bit
//! or float per channel, expanded to RGBA); colour decoding happens at lookup
//! ([`super::texture`]).

use super::texture::{Texels, Texture, Wrap};
use super::SceneError;
use std::path::Path;

/// Largest texture accepted, texels.
const MAX_TEXELS: u64 = 1 << 27;

/// Name of the WebP texture extension.
pub const WEBP: &str = "EXT_texture_webp";

/// True when `image` is declared as WebP (its `mimeType`, or a `.webp` / `data:image/webp` URI).
fn is_webp(image: &gltf::Image<'_>) -> bool {
    let webp_mime = |m: Option<&str>| m.is_some_and(|m| m.eq_ignore_ascii_case("image/webp"));
    match image.source() {
        gltf::image::Source::View { mime_type, .. } => webp_mime(Some(mime_type)),
        gltf::image::Source::Uri { uri, mime_type } => {
            webp_mime(mime_type)
                || uri.to_ascii_lowercase().ends_with(".webp")
                || uri.starts_with("data:image/webp")
        }
    }
}

/// The encoded bytes of `image`: from its buffer view, or its URI (a file beside the glTF or a
/// data URI).
fn encoded_bytes<'a>(
    image: &gltf::Image<'_>,
    buffers: &'a [gltf::buffer::Data],
    base_dir: &Path,
) -> Result<std::borrow::Cow<'a, [u8]>, String> {
    Ok(match image.source() {
        gltf::image::Source::View { view, .. } => {
            let buffer = buffers
                .get(view.buffer().index())
                .ok_or("its buffer view's buffer is missing")?;
            std::borrow::Cow::Borrowed(
                buffer
                    .get(view.offset()..view.offset() + view.length())
                    .ok_or("its buffer view lies outside the buffer")?,
            )
        }
        gltf::image::Source::Uri { uri, .. } => std::borrow::Cow::Owned(
            gltf::buffer::Data::from_source(gltf::buffer::Source::Uri(uri), Some(base_dir))
                .map_err(|e| match e {
                    gltf::Error::Base64(b) => format!("its data: URI is not valid base64 ({b})"),
                    e => e.to_string(),
                })?
                .0,
        ),
    })
}

/// The format the first bytes of an encoded image show: `image/png` or `image/jpeg`.
fn sniffed_mime(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xff, 0xd8, 0xff]) {
        Some("image/jpeg")
    } else {
        None
    }
}

/// Checks what the decoders let pass: data of another format than the `mimeType` declares
/// (named as such rather than as the other decoder's parse error), and a JPEG that ends before
/// its end-of-image marker — a truncated file, which the decoder fills in silently.
fn check_encoded(image: &gltf::Image<'_>, bytes: &[u8]) -> Result<(), String> {
    let declared = match image.source() {
        gltf::image::Source::View { mime_type, .. } => Some(mime_type),
        gltf::image::Source::Uri { uri, mime_type } => mime_type.or_else(|| {
            uri.strip_prefix("data:")
                .and_then(|rest| rest.split([';', ',']).next())
        }),
    };
    let found = sniffed_mime(bytes);
    if let (Some(declared), Some(found)) = (declared, found) {
        let known = ["image/png", "image/jpeg"];
        if known.iter().any(|k| declared.eq_ignore_ascii_case(k))
            && !declared.eq_ignore_ascii_case(found)
        {
            return Err(format!(
                "its mimeType is {declared} but its data is {found} (the file's signature)"
            ));
        }
    }
    if found == Some("image/jpeg") {
        let end = bytes
            .iter()
            .rposition(|&b| !matches!(b, 0 | b' ' | b'\n' | b'\r' | b'\t'))
            .map_or(0, |i| i + 1);
        if !bytes[..end].ends_with(&[0xff, 0xd9]) {
            return Err(format!(
                "the JPEG data ({} bytes) ends without its end-of-image marker (FF D9): the file is truncated",
                bytes.len()
            ));
        }
    }
    Ok(())
}

/// Decodes a WebP image ([`encoded_bytes`], then the `image` crate's decoder).
fn decode_webp(
    image: &gltf::Image<'_>,
    buffers: &[gltf::buffer::Data],
    base_dir: &Path,
) -> Result<gltf::image::Data, String> {
    let bytes = encoded_bytes(image, buffers, base_dir)?;
    let decoded = image::load_from_memory_with_format(&bytes, image::ImageFormat::WebP)
        .map_err(|e| format!("not a decodable WebP image: {e}"))?;
    let (width, height) = (decoded.width(), decoded.height());
    let (format, pixels) = if decoded.color().has_alpha() {
        (
            gltf::image::Format::R8G8B8A8,
            decoded.into_rgba8().into_raw(),
        )
    } else {
        (gltf::image::Format::R8G8B8, decoded.into_rgb8().into_raw())
    };
    Ok(gltf::image::Data {
        pixels,
        format,
        width,
        height,
    })
}

/// The image a texture samples: `EXT_texture_webp`'s source when given, else `source`.
fn texture_image(t: &gltf::Texture<'_>, file: &Path) -> Result<usize, SceneError> {
    let pointer = format!("/textures/{}", t.index());
    if let Some(ext) = t.extension_value(WEBP) {
        return ext
            .get("source")
            .and_then(serde_json::Value::as_u64)
            .map(|i| i as usize)
            .ok_or_else(|| {
                SceneError::new(
                    file,
                    &format!("{pointer}/extensions/{WEBP}/source"),
                    "expected the index of a WebP image",
                )
            });
    }
    t.source().map(|image| image.index()).ok_or_else(|| {
        SceneError::new(
            file,
            &pointer,
            format!("has no image: neither `source` nor `extensions/{WEBP}/source`"),
        )
    })
}

/// Decodes every image of `document` and builds its textures (with their samplers).
pub fn load_textures(
    document: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    file: &Path,
    base_dir: &Path,
) -> Result<Vec<Texture>, SceneError> {
    let mut images = Vec::new();
    for image in document.images() {
        let pointer = format!("/images/{}", image.index());
        if let gltf::image::Source::Uri { uri, .. } = image.source() {
            super::gltf_loader::check_external_uri(uri, base_dir).map_err(|e| {
                SceneError::new(
                    file,
                    &format!("{pointer}/uri"),
                    format!("cannot load the image: {e}"),
                )
            })?;
        }
        let data = if is_webp(&image) {
            decode_webp(&image, buffers, base_dir)
        } else {
            encoded_bytes(&image, buffers, base_dir)
                .and_then(|bytes| check_encoded(&image, &bytes))
                .map_err(|e| SceneError::new(file, &pointer, format!("cannot load the image: {e}")))?;
            gltf::image::Data::from_source(image.source(), Some(base_dir), buffers).map_err(
                |e| match e {
                    gltf::Error::Base64(b) => format!("its data: URI is not valid base64 ({b})"),
                    gltf::Error::Image(image::ImageError::Limits(l)) => format!(
                        "decoding it would exceed the image decoder's memory limit ({l}); textures are limited to {MAX_TEXELS} texels"
                    ),
                    e => e.to_string(),
                },
            )
        }
        .map_err(|e| SceneError::new(file, &pointer, format!("cannot load the image: {e}")))?;
        if data.width as u64 * data.height as u64 > MAX_TEXELS {
            return Err(SceneError::new(
                file,
                &pointer,
                format!(
                    "{}×{} texels exceeds the limit of {MAX_TEXELS}",
                    data.width, data.height
                ),
            ));
        }
        images.push(data);
    }
    let mut textures = Vec::new();
    for t in document.textures() {
        let pointer = format!("/textures/{}", t.index());
        let image = images.get(texture_image(&t, file)?).ok_or_else(|| {
            SceneError::new(
                file,
                &format!("{pointer}/source"),
                "refers to a missing image",
            )
        })?;
        let sampler = t.sampler();
        let wrap = |w: gltf::texture::WrappingMode| match w {
            gltf::texture::WrappingMode::ClampToEdge => Wrap::Clamp,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::Mirror,
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        };
        let texels = convert_texels(image).ok_or_else(|| {
            SceneError::new(
                file,
                &pointer,
                format!("unsupported pixel format {:?}", image.format),
            )
        })?;
        textures.push(Texture {
            width: image.width as usize,
            height: image.height as usize,
            texels,
            wrap_u: wrap(sampler.wrap_s()),
            wrap_v: wrap(sampler.wrap_t()),
            nearest: matches!(
                sampler.mag_filter(),
                Some(gltf::texture::MagFilter::Nearest)
            ),
        });
    }
    Ok(textures)
}

fn convert_texels(image: &gltf::image::Data) -> Option<Texels> {
    use gltf::image::Format;
    let p = &image.pixels;
    let n = image.width as usize * image.height as usize;
    let u16_at = |i: usize| u16::from_le_bytes([p[2 * i], p[2 * i + 1]]);
    let f32_at =
        |i: usize| f32::from_le_bytes([p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]]);
    let channels = match image.format {
        Format::R8 | Format::R16 => 1,
        Format::R8G8 | Format::R16G16 => 2,
        Format::R8G8B8 | Format::R16G16B16 | Format::R32G32B32FLOAT => 3,
        Format::R8G8B8A8 | Format::R16G16B16A16 | Format::R32G32B32A32FLOAT => 4,
    };
    // Grey and grey+alpha expand to RGB (glTF images are RGB(A); PNG greyscale is grey).
    let expand = |get: &dyn Fn(usize) -> f32, one: f32| -> Vec<[f32; 4]> {
        (0..n)
            .map(|i| {
                let c = |k: usize| get(i * channels + k);
                match channels {
                    1 => [c(0), c(0), c(0), one],
                    2 => [c(0), c(0), c(0), c(1)],
                    3 => [c(0), c(1), c(2), one],
                    _ => [c(0), c(1), c(2), c(3)],
                }
            })
            .collect()
    };
    if p.len()
        < n * channels
            * match image.format {
                Format::R8 | Format::R8G8 | Format::R8G8B8 | Format::R8G8B8A8 => 1,
                Format::R16 | Format::R16G16 | Format::R16G16B16 | Format::R16G16B16A16 => 2,
                _ => 4,
            }
    {
        return None;
    }
    Some(match image.format {
        Format::R8 | Format::R8G8 | Format::R8G8B8 | Format::R8G8B8A8 => Texels::U8(
            expand(&|i| p[i] as f32, 255.0)
                .into_iter()
                .map(|v| v.map(|x| x as u8))
                .collect(),
        ),
        Format::R16 | Format::R16G16 | Format::R16G16B16 | Format::R16G16B16A16 => Texels::U16(
            expand(&|i| u16_at(i) as f32, 65535.0)
                .into_iter()
                .map(|v| v.map(|x| x as u16))
                .collect(),
        ),
        _ => Texels::F32(expand(&|i| f32_at(i), 1.0)),
    })
}
