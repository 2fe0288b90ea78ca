//! Finding the data files of the test suite: the workspace root, and the `.coco` files under a folder in a
//! stable (sorted) order, so that trial names and their order do not depend on the file system.

use std::path::{Path, PathBuf};

/// The workspace root: the parent of this crate's folder.
pub fn workspace_root() -> PathBuf {
    let manifest_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest_dir.parent().unwrap_or(manifest_dir).to_path_buf()
}

/// The `.coco` files directly in `dir` (or, with `recursive`, anywhere below it), sorted. A missing
/// folder has no files: folders other parts of the project fill in join the suite when they appear.
pub fn coco_files(dir: &Path, recursive: bool) -> Vec<PathBuf> {
    let mut found = Vec::new();
    collect(dir, recursive, &mut found);
    found.sort();
    found
}

fn collect(dir: &Path, recursive: bool, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if recursive {
                collect(&path, recursive, found);
            }
        } else if path
            .extension()
            .is_some_and(|extension| extension == "coco")
        {
            found.push(path);
        }
    }
}

/// The trial name of a data file: its path from the workspace root without the extension, with `/`.
pub fn trial_name(path: &Path) -> String {
    let root = workspace_root();
    let relative = path.strip_prefix(&root).unwrap_or(path).with_extension("");
    relative
        .components()
        .map(|component| component.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// The file's text, or a failure message naming it.
pub fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path)
        .map_err(|error| format!("cannot read {}: {error}", path.display()))
}

/// The files directly in `dir` with this extension, sorted; a missing folder has none.
pub fn files_with_extension(dir: &Path, extension: &str) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|entry| entry.path())
                .filter(|path| path.is_file() && path.extension().is_some_and(|e| e == extension))
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    found
}
