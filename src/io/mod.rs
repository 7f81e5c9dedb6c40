//! File formats: OpenEXR (scene-referred images with layers and attributes, via the `exr`
//! crate), PNG (display-referred 8/16-bit with sRGB/gAMA/cHRM or PNG 3rd-edition `cICP`
//! chunks), and atomic writes (temporary file in the same directory, fsync, rename).
//!
//! Every error names the file and what was wrong ([`IoError`]); no reader panics on malformed
//! input, and no writer leaves a partial output file.

pub mod atomic;
pub mod base64;
pub mod bounded;
pub mod exr;
pub mod merge;
pub mod mitsuba;
pub mod png;

pub use self::atomic::write_atomically;
pub use self::exr::{read_exr, write_exr, AttributeValue, ExrImage, ExrLayer};
pub use self::png::{
    read_png, write_png, write_png_with_metadata, HdrMetadata, PngColour, PngImage,
};

use std::path::PathBuf;

/// An error reading or writing an image file; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The operating system refused a read, write, fsync or rename. The message is the path;
    /// the OS error is the [`std::error::Error::source`] (printed by `{:#}` in the CLI).
    #[error("{}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not a valid image of the expected format (truncated, garbage, unsupported).
    #[error("{}: {message}", path.display())]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What was wrong, e.g. "not a readable OpenEXR file: ...".
        message: String,
    },
    /// The image given to a writer is invalid (NaN pixels, wrong buffer length, bad name).
    #[error("{}: refusing to write: {message}", path.display())]
    InvalidImage {
        /// The file that was not written.
        path: PathBuf,
        /// What was wrong with the image.
        message: String,
    },
}

/// Largest image read, pixels (16384 × 16384): a PNG or EXR declares its size in a header that
/// a few kilobytes of compressed zeros can follow, so the size is checked before decoding.
pub const MAX_IMAGE_PIXELS: usize = 1 << 28;

/// That a `format` image of `width` × `height` pixels is within [`MAX_IMAGE_PIXELS`].
///
/// # Errors
/// [`IoError::Format`] naming the file and its size.
pub fn check_image_size(
    path: &std::path::Path,
    format: &str,
    width: usize,
    height: usize,
) -> Result<(), IoError> {
    if width.saturating_mul(height) > MAX_IMAGE_PIXELS {
        return Err(IoError::Format {
            path: path.to_path_buf(),
            message: format!(
                "the {format} image is {width}×{height} pixels; unweave reads at most {MAX_IMAGE_PIXELS} pixels (16384×16384)"
            ),
        });
    }
    Ok(())
}

impl IoError {
    /// The same error about `path` (a file written under another name, then renamed to `path`).
    #[must_use]
    pub fn about(self, path: &std::path::Path) -> Self {
        let path = path.to_path_buf();
        match self {
            IoError::Io { source, .. } => IoError::Io { path, source },
            IoError::Format { message, .. } => IoError::Format { path, message },
            IoError::InvalidImage { message, .. } => IoError::InvalidImage { path, message },
        }
    }
}
