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
                // `:load` paths are relative to the session file.
                let input = match input.strip_prefix(":load ") {
                    Some(file) => format!(":load {}", folder.join(file.trim()).display()),
                    None => input.to_string(),
                };
                let (out, flow) = session.eval_line(&input);
                actual.push_str(&out.replace(&format!("{}/", folder.display()), ""));
                quit = flow == Flow::Quit;
            }
            None => {
                expected.push_str(line);
                expected.push('\n');
            }
        }
    }
    if expected == actual {
        Ok(())
    } else {
        Err(format!("--- expected\n{expected}--- actual\n{actual}"))
    }
}
