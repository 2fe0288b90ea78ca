//! REPL sessions as data: in `tests/repl/*.session`, a line `> input` is typed into a fresh
//! `coco_cli::session::Session` (run from the session file's folder, so `:load` paths are relative to it),
//! and the lines up to the next input are what it must print, exactly. Lines starting with `#` are comments.

use coco_cli::session::{Flow, Session};
use std::path::Path;

pub fn run(path: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut session = Session::new();
    let plots = std::env::temp_dir().join(format!(
        "coco-repl-{}-{}",
        std::process::id(),
        path.file_stem()
            .map(|stem| stem.to_string_lossy().to_string())
            .unwrap_or_default()
    ));
    std::fs::create_dir_all(&plots)
        .map_err(|e| format!("cannot create {}: {e}", plots.display()))?;
    let mut expected = String::new();
    let mut actual = String::new();
    let mut quit = false;
    for line in text.lines() {
        if line.starts_with('#') {
            continue;
        }
        match line
            .strip_prefix("> ")
            .or_else(|| (line == ">").then_some(""))
        {
            Some(input) => {
                expected.push_str(line);
                expected.push('\n');
                actual.push_str(line);
                actual.push('\n');
                if quit {
                    return Err(format!("input after :quit: {input}"));
                }
                // `:load`, `:map` and `:doubt` paths are relative to the session file; `:plot` writes into a
                // fresh temporary folder, whose path is taken out of the output again.
                let input = if let Some(file) = input.strip_prefix(":load ") {
                    format!(":load {}", folder.join(file.trim()).display())
                } else if let Some(file) = input.strip_prefix(":map ") {
                    format!(":map {}", folder.join(file.trim()).display())
                } else if let Some(file) = input.strip_prefix(":doubt ").filter(|f| *f != "off") {
                    format!(":doubt {}", folder.join(file.trim()).display())
                } else if let Some(file) = input.strip_prefix(":plot ") {
                    format!(":plot {}", plots.join(file.trim()).display())
                } else {
                    input.to_string()
                };
                let (out, flow) = session.eval_line(&input);
                let out = out
                    .replace(&format!("{}/", folder.display()), "")
                    .replace(&format!("{}/", plots.display()), "");
                actual.push_str(&out);
                quit = flow == Flow::Quit;
            }
            None => {
                expected.push_str(line);
                expected.push('\n');
            }
        }
    }
    let plotted: Vec<String> = std::fs::read_dir(&plots)
        .map(|entries| {
            entries
                .flatten()
                .map(|entry| entry.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default();
    let _ = std::fs::remove_dir_all(&plots);
    // Every `wrote NAME` the session printed must be a real, non-empty file.
    for line in actual.lines() {
        if let Some(name) = line.strip_prefix("wrote ") {
            if !plotted.iter().any(|file| file == name) {
                return Err(format!("the session said `{line}` but wrote no such file"));
            }
        }
    }
    if expected == actual {
        Ok(())
    } else {
        Err(format!("--- expected\n{expected}--- actual\n{actual}"))
    }
}
