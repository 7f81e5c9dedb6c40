//! Reading input files with a size limit.
//!
//! A path may name something that never ends (`/dev/zero`, a FIFO) or a file far larger than
//! any valid input of its kind; reading it whole would exhaust memory before any parser could
//! object. Every input file is read through [`read_bounded`] (or checked with
//! [`check_bounded`] where a library reads it), which stops at the limit with an error of kind
//! [`std::io::ErrorKind::InvalidData`] whose message says so.

use std::io::Read;
use std::path::Path;

/// Largest spectral CSV, cube LUT or other text input, bytes (a 1-nm spectrum is 5 KB; a 65³
/// LUT is about 9 MB).
pub const MAX_TEXT_BYTES: u64 = 256 << 20;

fn too_large(limit_bytes: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!("longer than the limit of {limit_bytes} bytes for this kind of input"),
    )
}

/// That `path` is a regular file of at most `limit_bytes` (for files another library reads).
///
/// # Errors
/// The OS error (missing, unreadable), or `InvalidData` for a device, FIFO or directory, or a
/// file over the limit.
pub fn check_bounded(path: &Path, limit_bytes: u64) -> std::io::Result<u64> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "not a regular file",
        ));
    }
    if meta.len() > limit_bytes {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("file is {} bytes; the limit is {limit_bytes}", meta.len()),
        ));
    }
    Ok(meta.len())
}

/// The bytes of `path`, refused beyond `limit_bytes` (also when the file grows while read, or
/// is a device or FIFO that reports no size).
///
/// # Errors
/// The OS error, or `InvalidData` for a directory or over the limit.
pub fn read_bounded(path: &Path, limit_bytes: u64) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    if file.metadata()?.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "a directory, not a file",
        ));
    }
    let mut bytes = Vec::new();
    file.take(limit_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit_bytes {
        return Err(too_large(limit_bytes));
    }
    Ok(bytes)
}

/// As [`read_bounded`], as UTF-8 text.
///
/// # Errors
/// As [`read_bounded`], or `InvalidData` when the bytes are not UTF-8.
pub fn read_text_bounded(path: &Path, limit_bytes: u64) -> std::io::Result<String> {
    String::from_utf8(read_bounded(path, limit_bytes)?).map_err(|_| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endless_and_oversized_inputs_stop_at_the_limit() {
        // /dev/zero reports a size of 0 and never ends.
        if Path::new("/dev/zero").exists() {
            let e = read_bounded(Path::new("/dev/zero"), 1 << 20).unwrap_err();
            assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
            assert!(e.to_string().contains("limit of 1048576 bytes"), "{e}");
            let e = check_bounded(Path::new("/dev/zero"), 1 << 20).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
        let dir = std::env::temp_dir().join(format!("unweave-bounded-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("ten.bin");
        std::fs::write(&f, [7u8; 10]).unwrap();
        assert_eq!(read_bounded(&f, 10).unwrap(), [7u8; 10]);
        assert!(read_bounded(&f, 9).is_err());
        assert_eq!(check_bounded(&f, 10).unwrap(), 10);
        assert!(check_bounded(&f, 9).is_err());
        assert!(read_bounded(&dir, 100).is_err());
        std::fs::remove_dir_all(dir).unwrap();
    }
}
