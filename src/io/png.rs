//! PNG write and read for display-referred images (PNG 3rd edition, W3C 2025).
//!
//! SDR images carry the classic colour chunks: `sRGB` + `gAMA` + `cHRM` for IEC 61966-2-1
//! output; `gAMA` + `cHRM` + `cICP` for BT.1886 and gamma-2.2 output. HDR images (BT.2100 PQ
//! or HLG, Rec.2020 primaries) carry a `cICP` chunk with the ITU-T H.273 code points (colour
//! primaries 9 = BT.2020, transfer 16 = SMPTE ST 2084 or 18 = ARIB STD-B67 HLG, matrix 0 = RGB,
//! full range), which HDR-aware viewers use to show the image as HDR; PQ images also carry HDR10's
//! static metadata ([`HdrMetadata`]): `mDCV` (the mastering display: Rec.2020, D65, the target
//! peak) and `cLLI` (MaxCLL and MaxFALL of the image), for viewers that map to another peak.

use std::path::Path;

use png::{BitDepth, ColorType, ScaledFloat, SourceChromaticities, SrgbRenderingIntent};

use super::{write_atomically, IoError};

/// The colour encoding a PNG is tagged with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PngColour {
    /// IEC 61966-2-1 sRGB (Rec.709 primaries, D65, sRGB piecewise curve): `sRGB`, `gAMA`, `cHRM`.
    Srgb,
    /// Rec.709 primaries on a BT.1886 (gamma 2.4) display: `gAMA` 1/2.4, `cHRM`, `cICP` 1/1/0/1.
    Bt1886,
    /// Rec.709 primaries, pure gamma 2.2: `gAMA` 1/2.2, `cHRM`, `cICP` 1/4/0/1.
    Gamma22,
    /// HDR10: Rec.2020 primaries, SMPTE ST 2084 PQ, full range: `cICP` 9/16/0/1.
    Bt2100Pq,
    /// Rec.2020 primaries, ITU-R BT.2100 HLG, full range: `cICP` 9/18/0/1.
    Bt2100Hlg,
}

impl PngColour {
    /// The ITU-T H.273 code points written in `cICP` (primaries, transfer, matrix, full range),
    /// or `None` for plain sRGB (tagged by its `sRGB` chunk).
    #[must_use]
    pub fn cicp(self) -> Option<[u8; 4]> {
        match self {
            Self::Srgb => None,
            Self::Bt1886 => Some([1, 1, 0, 1]),
            Self::Gamma22 => Some([1, 4, 0, 1]),
            Self::Bt2100Pq => Some([9, 16, 0, 1]),
            Self::Bt2100Hlg => Some([9, 18, 0, 1]),
        }
    }
}

/// A decoded PNG, expanded to 3 channels (grey is replicated, alpha dropped).
#[derive(Debug, Clone, PartialEq)]
pub struct PngImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Bits per sample of the stored image: 8 or 16 (lower depths are expanded to 8).
    pub bits: u8,
    /// Interleaved RGB code values, row-major, top row first (0–255 or 0–65535).
    pub rgb: Vec<u16>,
    /// The `cICP` chunk (primaries, transfer, matrix, full range), if present.
    pub cicp: Option<[u8; 4]>,
    /// Whether an `sRGB` chunk is present.
    pub srgb: bool,
    /// The `gAMA` value (the encoding exponent, e.g. 0.45455), if present.
    pub gamma: Option<f64>,
}

fn rec709_chromaticities() -> SourceChromaticities {
    // PNG 3rd edition §11.3.3.5 sRGB substitute values (×100 000).
    let s = ScaledFloat::from_scaled;
    SourceChromaticities {
        white: (s(31270), s(32900)),
        red: (s(64000), s(33000)),
        green: (s(30000), s(60000)),
        blue: (s(15000), s(6000)),
    }
}

fn rec2020_chromaticities() -> SourceChromaticities {
    // ITU-R BT.2020 Table 3.
    let s = ScaledFloat::from_scaled;
    SourceChromaticities {
        white: (s(31270), s(32900)),
        red: (s(70800), s(29200)),
        green: (s(17000), s(79700)),
        blue: (s(13100), s(4600)),
    }
}

/// Writes an RGB PNG atomically. `rgb` is interleaved code values, row-major, top row first;
/// `bits` is 8 (values 0–255) or 16 (0–65535).
///
/// # Errors
/// [`IoError::InvalidImage`] (nothing written) for a wrong buffer length, zero size, `bits` not
/// 8 or 16, or an 8-bit value above 255; [`IoError::Io`] if the file cannot be written.
pub fn write_png(
    path: &Path,
    width: usize,
    height: usize,
    rgb: &[u16],
    bits: u8,
    colour: PngColour,
) -> Result<(), IoError> {
    write_png_with_metadata(path, width, height, rgb, bits, colour, None)
}

/// [`write_png`] with HDR10 static metadata (`mDCV`, `cLLI`) after the `cICP` chunk.
///
/// # Errors
/// As [`write_png`].
pub fn write_png_with_metadata(
    path: &Path,
    width: usize,
    height: usize,
    rgb: &[u16],
    bits: u8,
    colour: PngColour,
    hdr: Option<&HdrMetadata>,
) -> Result<(), IoError> {
    let invalid = |message: String| IoError::InvalidImage {
        path: path.to_path_buf(),
        message,
    };
    if width == 0 || height == 0 || u32::try_from(width).is_err() || u32::try_from(height).is_err()
    {
        return Err(invalid(format!(
            "image size {width}×{height} is not a valid PNG size"
        )));
    }
    if rgb.len() != width * height * 3 {
        return Err(invalid(format!(
            "{} RGB samples given, expected {width}×{height}×3 = {}",
            rgb.len(),
            width * height * 3
        )));
    }
    let bytes: Vec<u8> = match bits {
        8 => {
            if let Some(i) = rgb.iter().position(|&v| v > 255) {
                return Err(invalid(format!(
                    "8-bit sample {} (index {i}) exceeds 255",
                    rgb[i]
                )));
            }
            rgb.iter().map(|&v| v as u8).collect()
        }
        16 => rgb.iter().flat_map(|v| v.to_be_bytes()).collect(),
        _ => {
            return Err(invalid(format!(
                "bit depth {bits} is not supported (expected 8 or 16)"
            )))
        }
    };
    write_atomically(path, |writer| {
        let mut info = png::Info::with_size(width as u32, height as u32);
        info.color_type = ColorType::Rgb;
        info.bit_depth = if bits == 8 {
            BitDepth::Eight
        } else {
            BitDepth::Sixteen
        };
        match colour {
            PngColour::Srgb => {
                info.srgb = Some(SrgbRenderingIntent::Perceptual);
                info.source_gamma = Some(ScaledFloat::from_scaled(45455));
                info.source_chromaticities = Some(rec709_chromaticities());
            }
            PngColour::Bt1886 => {
                info.source_gamma = Some(ScaledFloat::from_scaled(41667));
                info.source_chromaticities = Some(rec709_chromaticities());
            }
            PngColour::Gamma22 => {
                info.source_gamma = Some(ScaledFloat::from_scaled(45455));
                info.source_chromaticities = Some(rec709_chromaticities());
            }
            PngColour::Bt2100Pq | PngColour::Bt2100Hlg => {
                info.source_chromaticities = Some(rec2020_chromaticities());
            }
        }
        let to_io = |e: png::EncodingError| std::io::Error::other(e.to_string());
        let encoder = png::Encoder::with_info(&mut *writer, info).map_err(to_io)?;
        let mut png_writer = encoder.write_header().map_err(to_io)?;
        if let Some(cicp) = colour.cicp() {
            // PNG 3rd edition §11.3.2.6: cICP precedes PLTE and IDAT.
            png_writer
                .write_chunk(png::chunk::cICP, &cicp)
                .map_err(to_io)?;
        }
        if let Some(hdr) = hdr {
            // PNG 3rd edition §11.3.2.7–8: both precede PLTE and IDAT.
            png_writer
                .write_chunk(png::chunk::mDCV, &hdr.mdcv())
                .map_err(to_io)?;
            png_writer
                .write_chunk(png::chunk::cLLI, &hdr.clli())
                .map_err(to_io)?;
        }
        png_writer.write_image_data(&bytes).map_err(to_io)?;
        png_writer.finish().map_err(to_io)
    })
}

/// HDR10 static metadata, written as the PNG 3rd edition `mDCV` (SMPTE ST 2086 mastering
/// display colour volume) and `cLLI` (CTA-861.3 content light level) chunks, which HDR viewers
/// use to map the image to a display of another peak.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HdrMetadata {
    /// Peak luminance of the display the image was made for (`--display hdr10`'s peak), cd/m²;
    /// its primaries and white are Rec.2020's and D65.
    pub mastering_peak_cd_m2: f64,
    /// MaxCLL: the largest max(R, G, B) of any pixel, cd/m².
    pub max_cll_cd_m2: f64,
    /// MaxFALL: the image's average of each pixel's max(R, G, B), cd/m².
    pub max_fall_cd_m2: f64,
}

impl HdrMetadata {
    /// The `mDCV` chunk's 24 bytes: red, green, blue and white x, y in units of 0.00002, then
    /// the peak and the minimum luminance (0) in units of 0.0001 cd/m², big-endian.
    fn mdcv(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(24);
        let [r, g, b, w] = [
            [0.708, 0.292],
            [0.170, 0.797],
            [0.131, 0.046],
            [0.3127, 0.3290],
        ];
        for [x, y] in [r, g, b, w] {
            for v in [x, y] {
                out.extend(((v / 0.00002f64).round() as u16).to_be_bytes());
            }
        }
        out.extend(luminance_units(self.mastering_peak_cd_m2).to_be_bytes());
        out.extend(0u32.to_be_bytes());
        out
    }

    /// The `cLLI` chunk's 8 bytes: MaxCLL and MaxFALL in units of 0.0001 cd/m², big-endian.
    fn clli(&self) -> Vec<u8> {
        let mut out = luminance_units(self.max_cll_cd_m2).to_be_bytes().to_vec();
        out.extend(luminance_units(self.max_fall_cd_m2).to_be_bytes());
        out
    }
}

/// A luminance in the chunks' units of 0.0001 cd/m² (held within u32).
fn luminance_units(cd_m2: f64) -> u32 {
    (cd_m2.max(0.0) * 1e4).round().min(f64::from(u32::MAX)) as u32
}

/// Reads a PNG of any colour type and depth, expanded to 8- or 16-bit RGB.
///
/// # Errors
/// [`IoError::Io`] if the file cannot be opened; [`IoError::Format`] if it is not a valid PNG.
pub fn read_png(path: &Path) -> Result<PngImage, IoError> {
    let file = std::fs::File::open(path).map_err(|source| IoError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let format = |e: png::DecodingError| IoError::Format {
        path: path.to_path_buf(),
        message: format!("not a readable PNG file: {e}"),
    };
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(format)?;
    let (cicp, srgb, gamma) = {
        let info = reader.info();
        (
            info.coding_independent_code_points.map(|c| {
                [
                    c.color_primaries,
                    c.transfer_function,
                    c.matrix_coefficients,
                    u8::from(c.is_video_full_range_image),
                ]
            }),
            info.srgb.is_some(),
            info.gama_chunk
                .map(|g| f64::from(g.into_scaled()) / 100_000.0),
        )
    };
    let (width, height) = reader.info().size();
    super::check_image_size(path, "PNG", width as usize, height as usize)?;
    let size = reader.output_buffer_size().ok_or_else(|| IoError::Format {
        path: path.to_path_buf(),
        message: "PNG image is too large".into(),
    })?;
    let mut buf = vec![0; size];
    let out = reader.next_frame(&mut buf).map_err(format)?;
    let (width, height) = (out.width as usize, out.height as usize);
    let channels = out.color_type.samples();
    let sixteen = out.bit_depth == BitDepth::Sixteen;
    let sample = |row: &[u8], i: usize| -> u16 {
        if sixteen {
            u16::from_be_bytes([row[2 * i], row[2 * i + 1]])
        } else {
            u16::from(row[i])
        }
    };
    let mut rgb = Vec::with_capacity(width * height * 3);
    for y in 0..height {
        let row = &buf[y * out.line_size..(y + 1) * out.line_size];
        for x in 0..width {
            let base = x * channels;
            match channels {
                1 | 2 => {
                    let g = sample(row, base);
                    rgb.extend_from_slice(&[g, g, g]);
                }
                _ => rgb.extend((0..3).map(|c| sample(row, base + c))),
            }
        }
    }
    Ok(PngImage {
        width,
        height,
        bits: if sixteen { 16 } else { 8 },
        rgb,
        cicp,
        srgb,
        gamma,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("unweave-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    /// Finds a chunk by type in raw PNG bytes (independent of the png crate's decoder).
    fn raw_chunk(bytes: &[u8], kind: &[u8; 4]) -> Option<Vec<u8>> {
        let mut at = 8;
        while at + 8 <= bytes.len() {
            let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
            if &bytes[at + 4..at + 8] == kind {
                return Some(bytes[at + 8..at + 8 + len].to_vec());
            }
            at += 12 + len;
        }
        None
    }

    #[test]
    fn round_trip_8_and_16_bit_with_chunks() {
        let (w, h) = (5, 3);
        let rgb16: Vec<u16> = (0..w * h * 3)
            .map(|i| (i as u16).wrapping_mul(4099))
            .collect();
        let rgb8: Vec<u16> = rgb16.iter().map(|v| v >> 8).collect();

        let p = scratch("srgb8.png");
        write_png(&p, w, h, &rgb8, 8, PngColour::Srgb).unwrap();
        let back = read_png(&p).unwrap();
        assert_eq!((back.width, back.height, back.bits), (w, h, 8));
        assert_eq!(back.rgb, rgb8);
        assert!(back.srgb);
        assert_eq!(back.gamma, Some(0.45455));
        assert_eq!(back.cicp, None);
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(raw_chunk(&bytes, b"sRGB"), Some(vec![0]));
        assert!(raw_chunk(&bytes, b"cHRM").is_some());

        let p = scratch("pq16.png");
        write_png(&p, w, h, &rgb16, 16, PngColour::Bt2100Pq).unwrap();
        let back = read_png(&p).unwrap();
        assert_eq!(back.rgb, rgb16);
        assert_eq!(back.cicp, Some([9, 16, 0, 1]));
        let bytes = std::fs::read(&p).unwrap();
        // cICP must come before IDAT (PNG 3rd edition chunk ordering).
        let cicp_at = bytes.windows(4).position(|c| c == b"cICP").unwrap();
        let idat_at = bytes.windows(4).position(|c| c == b"IDAT").unwrap();
        assert!(cicp_at < idat_at);
        assert_eq!(raw_chunk(&bytes, b"cICP"), Some(vec![9, 16, 0, 1]));

        let p = scratch("hlg16.png");
        write_png(&p, w, h, &rgb16, 16, PngColour::Bt2100Hlg).unwrap();
        assert_eq!(read_png(&p).unwrap().cicp, Some([9, 18, 0, 1]));
    }

    #[test]
    fn bad_input_is_refused_without_a_file() {
        let p = scratch("bad.png");
        let _ = std::fs::remove_file(&p);
        let err = write_png(&p, 2, 2, &[0; 11], 8, PngColour::Srgb)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("bad.png") && err.contains("expected 2×2×3 = 12"),
            "{err}"
        );
        let err = write_png(&p, 2, 2, &[300; 12], 8, PngColour::Srgb)
            .unwrap_err()
            .to_string();
        assert!(err.contains("exceeds 255"), "{err}");
        assert!(write_png(&p, 2, 2, &[0; 12], 12, PngColour::Srgb).is_err());
        assert!(!p.exists());
        std::fs::write(&p, b"\x89PNG\r\n\x1a\nnot really").unwrap();
        let err = read_png(&p).unwrap_err().to_string();
        assert!(err.contains("bad.png") && err.contains("PNG"), "{err}");
    }
}
