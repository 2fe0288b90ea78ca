//! Writing an output file so that it never exists half-written: the one atomic writer of the toolchain.
//!
//! The contents go into a hidden temporary file beside the target (`.NAME.PID.tmp`), are flushed and
//! synced to disk, and the temporary file is then renamed over the target, which the operating system does
//! in one step. On any failure the temporary file is removed and the target is left as it was. Landscapes,
//! StaR Maps, circuit files and every later output (models, paths) go through here.

use std::fmt;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why an output file could not be written.
#[derive(Debug)]
pub enum AtomicError {
    /// The folder the file should go into does not exist.
    MissingFolder { folder: PathBuf },
    /// The path names a folder, not a file.
    NoFileName { path: PathBuf },
    /// Creating, writing, syncing or renaming failed.
    Io { path: PathBuf, source: io::Error },
}

impl fmt::Display for AtomicError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AtomicError::MissingFolder { folder } => {
                write!(f, "the folder '{}' does not exist", folder.display())
            }
            AtomicError::NoFileName { path } => {
                write!(f, "the output path '{}' names no file", path.display())
            }
            AtomicError::Io { path, source } => write!(f, "'{}': {source}", path.display()),
        }
    }
}

impl std::error::Error for AtomicError {}

/// The folder a file path lives in (`.` for a bare file name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Runs `write` on a buffered temporary file beside `path` and renames it to `path` when everything
/// succeeded; on any failure the temporary file is removed and `path` is left as it was.
pub fn write_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), AtomicError> {
    let folder = folder_of(path);
    if !folder.is_dir() {
        return Err(AtomicError::MissingFolder { folder });
    }
    let file_name = path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    if file_name.is_empty() {
        return Err(AtomicError::NoFileName {
            path: path.to_path_buf(),
        });
    }
    let io_error = |source: io::Error| AtomicError::Io {
        path: path.to_path_buf(),
        source,
    };
    let temporary_path = folder.join(format!(".{file_name}.{}.tmp", std::process::id()));
    let file = fs::File::create(&temporary_path).map_err(io_error)?;
    let mut writer = BufWriter::new(file);
    let written = write(&mut writer)
        .and_then(|()| writer.flush())
        .and_then(|()| writer.get_ref().sync_all());
    drop(writer);
    let renamed = written.and_then(|()| fs::rename(&temporary_path, path));
    if let Err(source) = renamed {
        // The write already failed; a leftover temporary file is the lesser problem, so its removal
        // error is not reported over the original one.
        let _ = fs::remove_file(&temporary_path);
        return Err(io_error(source));
    }
    Ok(())
}

/// Writes `contents` to `path` atomically (see [`write_with`]); the error as one line.
pub fn write_file_atomically(path: &Path, contents: &[u8]) -> Result<(), String> {
    write_with(path, |writer| writer.write_all(contents)).map_err(|error| match error {
        AtomicError::Io { source, .. } => source.to_string(),
        other => other.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_neither_target_nor_temporary_file() {
        let dir = std::env::temp_dir().join(format!("coco-atomic-{}", std::process::id()));
        let _ = fs::create_dir_all(&dir);
        let target = dir.join("out.bin");
        let result = write_with(&target, |_| Err(io::Error::other("disk full")));
        assert!(matches!(result, Err(AtomicError::Io { .. })));
        assert!(!target.exists());
        let leftovers = fs::read_dir(&dir)
            .map(|entries| entries.count())
            .unwrap_or(1);
        assert_eq!(leftovers, 0);
        assert_eq!(write_file_atomically(&target, b"ok"), Ok(()));
        assert_eq!(fs::read(&target).ok(), Some(b"ok".to_vec()));
        assert!(matches!(
            write_with(&dir.join("missing").join("x"), |_| Ok(())),
            Err(AtomicError::MissingFolder { .. })
        ));
        let _ = fs::remove_dir_all(&dir);
    }
}
