//! Atomic file output for everything the planner writes that is not a picture (CSV, GeoJSON, tables):
//! the bytes go to a hidden temporary file in the target folder and are renamed over the target only
//! when complete, so a failed run never leaves a half-written file. The folder must exist.

use crate::error::PlanError;
use std::path::{Path, PathBuf};

/// The folder a path lives in (`.` for a bare file name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `contents` to `path` via a temporary file and a rename.
pub fn write_atomically(path: &Path, contents: &[u8]) -> Result<(), PlanError> {
    let folder = folder_of(path);
    if !folder.is_dir() {
        return Err(PlanError::Io(format!(
            "cannot write '{}': the folder '{}' does not exist",
            path.display(),
            folder.display()
        )));
    }
    let file_name = path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    if file_name.is_empty() {
        return Err(PlanError::Io(format!(
            "cannot write '{}': the path names no file",
            path.display()
        )));
    }
    let temporary = folder.join(format!(".{file_name}.{}.tmp", std::process::id()));
    let result =
        std::fs::write(&temporary, contents).and_then(|()| std::fs::rename(&temporary, path));
    if let Err(error) = result {
        // The write already failed; a leftover temporary file would be the lesser problem.
        let _ = std::fs::remove_file(&temporary);
        return Err(PlanError::Io(format!(
            "cannot write '{}': {error}",
            path.display()
        )));
    }
    Ok(())
}
