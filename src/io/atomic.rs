//! Atomic file output: write to `<path>.tmp-<pid>` in the same directory, flush, fsync, then
//! rename over `path` (rename is atomic on POSIX within one file system). On any error the
//! temporary file is removed, so a failed or interrupted write never leaves a partial output.
//!
//! A symbolic link is followed: the file it names is replaced and the link kept. A path that
//! names something other than a regular file — `/dev/null`, `/dev/stdout`, a FIFO — is written
//! through directly (a rename would replace the device node or the pipe with a file).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::IoError;

/// The temporary name used while `path` is being written: `<path>.tmp-<pid>`.
#[must_use]
pub fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".tmp-{}", std::process::id()));
    path.with_file_name(name)
}

/// Writes `path` atomically: `write` fills a buffered temporary file in the same directory,
/// which is then flushed, fsynced and renamed to `path`.
///
/// # Errors
/// [`IoError::Io`] naming `path` if the temporary file cannot be created, `write` fails, or the
/// flush, fsync or rename fails; the temporary file is removed in every error case.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), IoError> {
    let io_error = |source| IoError::Io {
        path: path.to_path_buf(),
        source,
    };
    // The file a link names (the link itself stays); `path` when nothing exists there yet.
    let target = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    if std::fs::metadata(&target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        let result = (|| -> std::io::Result<()> {
            let mut writer = BufWriter::new(std::fs::OpenOptions::new().write(true).open(&target)?);
            write(&mut writer)?;
            writer.flush()
        })();
        return result.map_err(io_error);
    }
    let path = target.as_path();
    let temporary = temporary_path(path);
    let result = (|| -> std::io::Result<()> {
        let file = File::create(&temporary)?;
        let mut writer = BufWriter::new(file);
        write(&mut writer)?;
        writer.flush()?;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&temporary, path)?;
        // Best effort: make the rename itself durable.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if let Ok(dir) = File::open(dir) {
                let _ = dir.sync_all();
            }
        }
        Ok(())
    })();
    result.map_err(|source| {
        let _ = std::fs::remove_file(&temporary);
        IoError::Io {
            path: path.to_path_buf(),
            source,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("unweave-atomic-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[cfg(unix)]
    #[test]
    fn links_are_followed_and_pipes_written_through() {
        use std::os::unix::fs::FileTypeExt;
        let dir = scratch_dir("special");
        let file = dir.join("data.txt");
        std::fs::write(&file, b"old").unwrap();
        let link = dir.join("link.txt");
        std::os::unix::fs::symlink(&file, &link).unwrap();
        write_atomically(&link, |w| w.write_all(b"new")).unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
        assert_eq!(std::fs::read(&file).unwrap(), b"new");

        let fifo = dir.join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read(fifo).unwrap())
            };
            write_atomically(&fifo, |w| w.write_all(b"through")).unwrap();
            assert_eq!(reader.join().unwrap(), b"through");
            let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
            assert!(kind.is_fifo(), "the FIFO was replaced: {kind:?}");
        }
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn writes_and_replaces() {
        let dir = scratch_dir("ok");
        let path = dir.join("out.txt");
        write_atomically(&path, |w| w.write_all(b"first")).unwrap();
        write_atomically(&path, |w| w.write_all(b"second")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert!(!temporary_path(&path).exists());
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn failure_leaves_no_file_and_keeps_old_one() {
        let dir = scratch_dir("fail");
        let path = dir.join("out.txt");
        std::fs::write(&path, b"old").unwrap();
        let err = write_atomically(&path, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("out.txt"), "{err}");
        let cause = std::error::Error::source(&err)
            .map(ToString::to_string)
            .unwrap_or_default();
        assert!(cause.contains("disk on fire"), "{cause}");
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert!(!temporary_path(&path).exists());
        let missing = dir.join("no/such/dir/out.txt");
        assert!(write_atomically(&missing, |w| w.write_all(b"x")).is_err());
        std::fs::remove_dir_all(dir).unwrap();
    }
}
