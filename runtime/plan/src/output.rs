//! Atomic file output for everything the planner writes that is not a picture (CSV, GeoJSON, tables):
//! the bytes go to a hidden temporary file in the target folder and are renamed over the target only
//! when complete, so a failed run never leaves a half-written file. The folder must exist.

use crate::error::PlanError;
use std::path::Path;

/// Writes `contents` to `path` via a temporary file and a rename (coco-eval's one atomic writer).
pub fn write_atomically(path: &Path, contents: &[u8]) -> Result<(), PlanError> {
    coco_eval::atomic::write_file_atomically(path, contents)
        .map_err(|reason| PlanError::Io(format!("cannot write '{}': {reason}", path.display())))
}
