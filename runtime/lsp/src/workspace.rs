//! What the server reads from outside the open documents: where it writes the stdlib for go to
//! definition, and the map a workspace configures in its `coco.toml`, for completing map tags.
//!
//! **The stdlib.** The builtins are declared in `stdlib/*.coco`, which the binary embeds; the path where
//! the binary was built means nothing on the user's machine. So go to definition of a builtin writes the
//! embedded file to the user's cache directory (`$XDG_CACHE_HOME/coco/stdlib-VERSION/`, else
//! `~/.cache/coco/stdlib-VERSION/`) the first time it is asked, and points there; the file is rewritten
//! when its text differs from the embedded one (another build of the same version), through a temporary
//! file and a rename so that an editor never opens half a file.
//!
//! **The map.** A `coco.toml` in the document's folder or any folder above it may name the map the
//! constitutions of that workspace are evaluated on:
//!
//! ```toml
//! [map]
//! path = "maps/testbed.geojson"   # relative to the coco.toml
//! config = "maps/boxes.toml"       # optional: the map config (`--map-config`), e.g. for a CSV of boxes
//! ```
//!
//! The map is read as `coco eval` reads it (its embedded uncertainty config included), and its tags are
//! offered by completion. A config or map that cannot be read is logged once and gives no tags. The tags
//! are cached per `coco.toml` (with its modification time), so typing costs no file reads.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The cache directory of the stdlib copy of this version, from the environment.
pub fn default_stdlib_dir() -> Option<PathBuf> {
    let base = match std::env::var_os("XDG_CACHE_HOME").filter(|value| !value.is_empty()) {
        Some(cache) => PathBuf::from(cache),
        None => PathBuf::from(std::env::var_os("HOME")?).join(".cache"),
    };
    Some(
        base.join("coco")
            .join(format!("stdlib-{}", env!("CARGO_PKG_VERSION"))),
    )
}

/// The path of the embedded stdlib file `file` (`stdlib/spatial.coco`) under `dir`, written there when
/// missing or different; `None` when it cannot be written.
pub fn stdlib_file(dir: &Path, file: &str, embedded: &str) -> Option<PathBuf> {
    let name = Path::new(file).file_name()?;
    let path = dir.join(name);
    if std::fs::read_to_string(&path).is_ok_and(|on_disk| on_disk == embedded) {
        return Some(path);
    }
    std::fs::create_dir_all(dir).ok()?;
    let temporary = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let written = std::fs::write(&temporary, embedded)
        .and_then(|()| std::fs::rename(&temporary, &path))
        .is_ok();
    if !written {
        let _ = std::fs::remove_file(&temporary);
        return None;
    }
    Some(path)
}

#[derive(Debug, Deserialize)]
struct WorkspaceConfig {
    map: Option<MapSection>,
}

#[derive(Debug, Deserialize)]
struct MapSection {
    path: PathBuf,
    config: Option<PathBuf>,
}

/// The nearest `coco.toml` at or above `folder`.
fn find_config(folder: &Path) -> Option<PathBuf> {
    folder
        .ancestors()
        .map(|ancestor| ancestor.join("coco.toml"))
        .find(|candidate| candidate.is_file())
}

/// The tags of the map a `coco.toml` names, or why they cannot be had.
fn read_tags(config_path: &Path) -> Result<Vec<String>, String> {
    let text = std::fs::read_to_string(config_path)
        .map_err(|error| format!("{}: {error}", config_path.display()))?;
    let config: WorkspaceConfig =
        toml::from_str(&text).map_err(|error| format!("{}: {error}", config_path.display()))?;
    let Some(map) = config.map else {
        return Ok(Vec::new());
    };
    let folder = config_path.parent().unwrap_or(Path::new("."));
    let map_config = match &map.config {
        Some(path) => coco_eval::map::MapConfig::from_file(&folder.join(path))
            .map_err(|error| format!("{}: {}", config_path.display(), error.message))?,
        None => coco_eval::map::MapConfig::default(),
    };
    let map_path = folder.join(&map.path);
    let (map, _) = coco_eval::map::load(&map_path, &map_config)
        .map_err(|error| format!("{}: {}", map_path.display(), error.message))?;
    Ok(map.tags().into_iter().collect())
}

/// The map tags of the workspaces seen so far, by `coco.toml`.
#[derive(Debug, Default)]
pub struct MapTags {
    by_config: BTreeMap<PathBuf, (Option<SystemTime>, Vec<String>)>,
}

impl MapTags {
    /// The tags for a document in `folder` (empty without a `coco.toml` that names a readable map).
    /// `log` receives a problem the first time it is met.
    pub fn for_folder(&mut self, folder: &Path, log: &dyn Fn(&str)) -> Vec<String> {
        let Some(config_path) = find_config(folder) else {
            return Vec::new();
        };
        let modified = std::fs::metadata(&config_path)
            .and_then(|metadata| metadata.modified())
            .ok();
        if let Some((seen, tags)) = self.by_config.get(&config_path) {
            if *seen == modified {
                return tags.clone();
            }
        }
        let tags = read_tags(&config_path).unwrap_or_else(|problem| {
            log(&problem);
            Vec::new()
        });
        self.by_config.insert(config_path, (modified, tags.clone()));
        tags
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temporary_folder(name: &str) -> Result<PathBuf, String> {
        let folder = std::env::temp_dir().join(format!("coco-lsp-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&folder);
        std::fs::create_dir_all(&folder).map_err(|error| error.to_string())?;
        Ok(folder)
    }

    #[test]
    fn the_stdlib_is_written_once_and_repaired() -> Result<(), String> {
        let folder = temporary_folder("stdlib")?;
        let path = stdlib_file(&folder, "stdlib/spatial.coco", "a.\n").ok_or("not written")?;
        assert_eq!(path, folder.join("spatial.coco"));
        std::fs::write(&path, "edited").map_err(|error| error.to_string())?;
        stdlib_file(&folder, "stdlib/spatial.coco", "a.\n").ok_or("not rewritten")?;
        assert_eq!(
            std::fs::read_to_string(&path).map_err(|error| error.to_string())?,
            "a.\n"
        );
        let _ = std::fs::remove_dir_all(&folder);
        Ok(())
    }

    #[test]
    fn a_coco_toml_above_the_document_gives_the_map_tags() -> Result<(), String> {
        let folder = temporary_folder("tags")?;
        let nested = folder.join("constitutions");
        std::fs::create_dir_all(&nested).map_err(|error| error.to_string())?;
        let map = r#"{"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {"tag": "school"},
             "geometry": {"type": "Point", "coordinates": [1.0, 2.0]}},
            {"type": "Feature", "properties": {"tag": "park"},
             "geometry": {"type": "Polygon", "coordinates": [[[0,0],[1,0],[1,1],[0,0]]]}}]}"#;
        std::fs::write(folder.join("city.geojson"), map).map_err(|error| error.to_string())?;
        let mut tags = MapTags::default();
        let problems = std::cell::RefCell::new(Vec::new());
        let log = |problem: &str| problems.borrow_mut().push(problem.to_string());
        assert!(tags.for_folder(&nested, &log).is_empty());
        std::fs::write(folder.join("coco.toml"), "[map]\npath = \"city.geojson\"\n")
            .map_err(|error| error.to_string())?;
        assert_eq!(tags.for_folder(&nested, &log), ["park", "school"]);
        std::fs::write(
            folder.join("coco.toml"),
            "[map]\npath = \"missing.geojson\"\n",
        )
        .map_err(|error| error.to_string())?;
        // A new modification time is not guaranteed within the same second: drop the cache.
        let mut fresh = MapTags::default();
        assert!(fresh.for_folder(&nested, &log).is_empty());
        assert!(
            problems
                .borrow()
                .iter()
                .any(|p| p.contains("missing.geojson")),
            "{problems:?}"
        );
        let _ = std::fs::remove_dir_all(&folder);
        Ok(())
    }
}
