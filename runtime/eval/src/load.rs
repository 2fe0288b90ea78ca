//! Reads the files a program's `:- consult(File).` and `:- csv_load(File, Predicate).` directives name
//! and adds them to its source map (the IO half of `coco_compiler::load`, which checks them and turns
//! CSV rows into facts).
//!
//! Every front end that reads a program from a file calls [`load_files`] after putting the file into the
//! map. A consulted program is read in turn for its own directives; each file is added once (a program
//! consulting itself, or two consulting each other, ends). A file that cannot be read is not added, and
//! the driver reports it (E0105) at the directive that names it.

use coco_compiler::load::{candidates, LoadKind};
use coco_grammar::{FileId, SourceKind, SourceMap};
use std::path::{Path, PathBuf};

/// Adds the files named by the directives of the program file `main` (source `FileId(0)` of
/// `sources`, read from `path`) and of every file it consults.
pub fn load_files(sources: &mut SourceMap, path: &Path) {
    load_files_with(sources, path, &mut |path| {
        std::fs::read_to_string(path).ok()
    });
}

/// [`load_files`], reading each file through `read` (`None`: it cannot be read); the language server
/// passes a cache that reads a file again only when it changed on disk.
pub fn load_files_with(
    sources: &mut SourceMap,
    path: &Path,
    read: &mut dyn FnMut(&Path) -> Option<String>,
) {
    // Each program source with its path on disk; the source names stay those the driver computes.
    let mut pending: Vec<(FileId, PathBuf)> = vec![(FileId::default(), path.to_path_buf())];
    while let Some((file, disk)) = pending.pop() {
        let Some(source) = sources.get(file) else {
            continue;
        };
        let from = source.name.clone();
        for request in coco_compiler::driver::load_requests(sources, file) {
            let names = candidates(&from, request.kind, &request.name);
            let paths = candidates(&disk.display().to_string(), request.kind, &request.name);
            let kind = match request.kind {
                LoadKind::Consult => SourceKind::Consulted,
                LoadKind::Csv => SourceKind::Csv,
            };
            // Read once: a file already in the map (the program itself, or consulted before) is not
            // read again.
            if sources
                .iter()
                .any(|(_, source)| names.contains(&source.name))
            {
                continue;
            }
            let read = names.iter().zip(&paths).find_map(|(name, candidate)| {
                let candidate = Path::new(candidate);
                if !candidate.is_file() {
                    return None;
                }
                let text = read(candidate)?;
                Some((name.clone(), candidate.to_path_buf(), text))
            });
            let Some((name, candidate, text)) = read else {
                continue;
            };
            let added = sources.add(name, text, kind);
            if kind == SourceKind::Consulted {
                pending.push((added, candidate));
            }
        }
    }
}
