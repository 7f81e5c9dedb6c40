//! Atomic file output: write to `<path>.tmp-<pid>` in the same directory, flush, fsync, then
//! rename over `path` (rename is atomic on POSIX within one file system). On any error the
//! temporary file is removed, so a failed or interrupted write never leaves a partial output.
//!
//! A symbolic link is followed: the file it names is replaced and the link kept. A path that
//! names something other than a regular file — `/dev/null`, `/dev/stdout`, a FIFO — is written
//! through directly (a rename would replace the device node or the pipe with a file).
//!
//! A [`FileSet`] extends this to outputs that only make sense together (a Mitsuba export's XML
//! and its meshes, a comparison's renders and its report): each file is written complete under a
//! staging name, and only once all are written are they renamed into place. A run that fails part
//! way leaves the directory as it found it — neither some new files beside old ones, nor an
//! incomplete set.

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
        io_error(source)
    })
}

/// Output files that are put in place together or not at all.
///
/// [`FileSet::stage`] gives the name to write each file at (beside it, hidden, with the same
/// extension, so writers that go by the extension still can); [`FileSet::commit`] renames them
/// all into place. Dropped without a commit — an error part way — it removes what was staged.
#[derive(Debug, Default)]
pub struct FileSet {
    /// (staging name, final name), in the order staged.
    staged: Vec<(PathBuf, PathBuf)>,
}

impl FileSet {
    /// An empty set.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers `path` as part of the set and returns the name to write it at:
    /// `.<stem>.staged-<pid>.<extension>` in the same directory (the same name again for a path
    /// staged before).
    pub fn stage(&mut self, path: &Path) -> PathBuf {
        let stem = path.file_stem().unwrap_or_default().to_string_lossy();
        let mut name = format!(".{stem}.staged-{}", std::process::id());
        if let Some(ext) = path.extension() {
            name.push('.');
            name.push_str(&ext.to_string_lossy());
        }
        let staging = path.with_file_name(name);
        // Staged twice (the same spectrum copied for two uses): written twice, renamed once.
        if !self.staged.iter().any(|(_, p)| p == path) {
            self.staged.push((staging.clone(), path.to_path_buf()));
        }
        staging
    }

    /// [`write_atomically`] of `path`'s staging name.
    ///
    /// # Errors
    /// As [`write_atomically`], naming `path`.
    pub fn write(
        &mut self,
        path: &Path,
        write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
    ) -> Result<(), IoError> {
        self.write_with(path, |staging| write_atomically(staging, write))
    }

    /// Writes `path` as part of the set with a writer of its own (`write_exr`, `write_png`),
    /// which is given the staging name; its errors name `path`.
    ///
    /// # Errors
    /// What `write` returns, naming `path`.
    pub fn write_with(
        &mut self,
        path: &Path,
        write: impl FnOnce(&Path) -> Result<(), IoError>,
    ) -> Result<(), IoError> {
        let staging = self.stage(path);
        write(&staging).map_err(|e| e.about(path))
    }

    /// Renames every staged file into place, in the order staged.
    ///
    /// # Errors
    /// [`IoError::Io`] naming the file whose rename failed (a staged file that was never
    /// written, or a file system that refuses the rename); what was not yet renamed is removed.
    pub fn commit(mut self) -> Result<(), IoError> {
        let staged = std::mem::take(&mut self.staged);
        let mut dirs: Vec<PathBuf> = Vec::new();
        for (k, (staging, path)) in staged.iter().enumerate() {
            if let Err(source) = std::fs::rename(staging, path) {
                for (rest, _) in &staged[k..] {
                    let _ = std::fs::remove_file(rest);
                }
                return Err(IoError::Io {
                    path: path.clone(),
                    source,
                });
            }
            if let Some(dir) = path.parent().filter(|d| !dirs.iter().any(|x| x == d)) {
                dirs.push(dir.to_path_buf());
            }
        }
        // Best effort: make the renames durable.
        for dir in dirs.iter().filter(|d| !d.as_os_str().is_empty()) {
            if let Ok(dir) = File::open(dir) {
                let _ = dir.sync_all();
            }
        }
        Ok(())
    }
}

impl Drop for FileSet {
    fn drop(&mut self) {
        for (staging, _) in &self.staged {
            let _ = std::fs::remove_file(staging);
        }
    }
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
    fn a_file_set_appears_whole_or_not_at_all() {
        let dir = scratch_dir("set");
        let (a, b) = (dir.join("scene.xml"), dir.join("mesh.ply"));
        std::fs::write(&a, b"old scene").unwrap();
        // Fails on its second file: the old first file stays, no new file appears.
        {
            let mut set = FileSet::new();
            set.write(&b, |w| w.write_all(b"new mesh")).unwrap();
            let err = set
                .write(&a, |_| Err(std::io::Error::other("disk full")))
                .unwrap_err();
            assert!(err.to_string().contains("scene.xml"), "{err}");
        }
        assert_eq!(std::fs::read(&a).unwrap(), b"old scene");
        assert!(!b.exists());
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "staged files were removed: {left:?}");
        // Succeeds: both in place, and nothing else.
        let mut set = FileSet::new();
        set.write(&b, |w| w.write_all(b"new mesh")).unwrap();
        let staged = set.stage(&a);
        assert_eq!(staged.extension().unwrap(), "xml");
        std::fs::write(&staged, b"new scene").unwrap();
        assert_eq!(
            std::fs::read(&a).unwrap(),
            b"old scene",
            "not before the commit"
        );
        set.commit().unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new scene");
        assert_eq!(std::fs::read(&b).unwrap(), b"new mesh");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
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
