//! `coco completions` and `coco man` as a user meets them: the bash script is loaded into a real bash and
//! asked what `coco ev<Tab>`, `coco eval --gr<Tab>`, `coco completions <Tab>` and `coco eval --colormap
//! <Tab>` complete to (bash runs the completion function exactly as it would at a prompt, through
//! `COMP_WORDS`/`COMP_CWORD`); the man page is rendered by `man` when it is installed. Neither needs a
//! terminal. Without bash or man on the machine, the test that needs it says it is skipped.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Write;
use std::process::{Command, Stdio};

fn coco(args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_coco"))
        .args(args)
        .output()
        .expect("the coco binary runs");
    assert!(
        output.status.success(),
        "coco {args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("the output is UTF-8")
}

/// Whether `tool` runs; when it does not, the test says it is skipped.
fn have(tool: &str, test: &str) -> bool {
    let runs = Command::new(tool)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|status| status.success());
    if !runs {
        eprintln!("{test}: skipped, `{tool}` is not installed");
    }
    runs
}

/// The words bash's completion of `coco` offers for `line` (the words typed so far, the last one being
/// completed, possibly empty).
fn bash_completes(script: &str, line: &[&str]) -> Vec<String> {
    let words: Vec<String> = line.iter().map(|word| format!("'{word}'")).collect();
    let program = format!(
        "{script}\nCOMP_WORDS=(coco {words})\nCOMP_CWORD={cword}\nCOMP_LINE='coco {typed}'\n\
         COMP_POINT=${{#COMP_LINE}}\n_coco coco '{current}' '{previous}'\nprintf '%s\\n' \"${{COMPREPLY[@]}}\"\n",
        words = words.join(" "),
        cword = line.len(),
        typed = line.join(" "),
        current = line.last().copied().unwrap_or(""),
        previous = if line.len() >= 2 {
            line[line.len() - 2]
        } else {
            "coco"
        },
    );
    let mut child = Command::new("bash")
        .arg("--norc")
        .arg("-s")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("bash starts");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(program.as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    assert!(
        output.status.success(),
        "bash failed on the completion script: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .map(str::to_string)
        .filter(|word| !word.is_empty())
        .collect()
}

#[test]
fn bash_completes_subcommands_flags_and_values() {
    if !have("bash", "bash_completes_subcommands_flags_and_values") {
        return;
    }
    let script = coco(&["completions", "bash"]);
    assert!(
        script.contains("complete -F _coco"),
        "not a bash completion script"
    );

    let subcommands = bash_completes(&script, &["ev"]);
    assert_eq!(subcommands, ["eval"], "coco ev<Tab>");
    let all = bash_completes(&script, &[""]);
    for expected in [
        "check",
        "query",
        "eval",
        "plan",
        "validate",
        "lsp",
        "completions",
        "man",
    ] {
        assert!(
            all.iter().any(|word| word == expected),
            "coco <Tab> lacks {expected}: {all:?}"
        );
    }
    let flags = bash_completes(&script, &["eval", "--gr"]);
    assert_eq!(flags, ["--grid"], "coco eval --gr<Tab>");
    let shells = bash_completes(&script, &["completions", ""]);
    for shell in ["bash", "zsh", "fish", "powershell"] {
        assert!(
            shells.iter().any(|word| word == shell),
            "coco completions <Tab> lacks {shell}: {shells:?}"
        );
    }
    // A flag's possible values: the colour maps of `--colormap`.
    let colour_maps = bash_completes(&script, &["eval", "--colormap", ""]);
    assert!(
        colour_maps.iter().any(|word| word == "greys"),
        "coco eval --colormap <Tab>: {colour_maps:?}"
    );
    let frames = bash_completes(&script, &["eval", "--frame", ""]);
    assert_eq!(frames, ["metric", "lonlat"], "coco eval --frame <Tab>");
    // The global flag `--quiet` is offered after a subcommand too.
    let quiet = bash_completes(&script, &["plan", "--qui"]);
    assert_eq!(quiet, ["--quiet"], "coco plan --qui<Tab>");
}

#[test]
fn the_man_page_renders_with_every_subcommand() {
    let page = coco(&["man"]);
    assert!(
        page.starts_with(".ie") || page.contains(".TH coco"),
        "{page:.200}"
    );
    if !have("man", "the_man_page_renders_with_every_subcommand") {
        return;
    }
    let folder = std::env::temp_dir().join(format!("coco-man-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let file = folder.join("coco.1");
    std::fs::write(&file, &page).unwrap();
    let output = Command::new("man")
        .arg("-l")
        .arg(&file)
        .env("MANWIDTH", "100")
        .env("MAN_KEEP_FORMATTING", "")
        .env("PAGER", "cat")
        .output()
        .expect("man runs");
    let _ = std::fs::remove_dir_all(&folder);
    assert!(
        output.status.success(),
        "man failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let rendered = String::from_utf8_lossy(&output.stdout);
    // groff writes bold as overstrikes when the output is not a terminal: keep the letters.
    let plain: String = {
        let mut kept = String::new();
        for character in rendered.chars() {
            if character == '\u{8}' {
                kept.pop();
            } else {
                kept.push(character);
            }
        }
        kept
    };
    for section in ["NAME", "SYNOPSIS", "SUBCOMMANDS"] {
        assert!(plain.contains(section), "no {section} in:\n{plain}");
    }
    for subcommand in ["coco-eval(1)", "coco-plan(1)", "coco-completions(1)"] {
        assert!(
            plain.contains(subcommand),
            "the man page does not list {subcommand}:\n{plain}"
        );
    }
}
