//! Packages the VS Code extension as a user would (`npx @vscode/vsce package`), checks the files in the
//! `.vsix`, unpacks it and loads its `extension.js` in node with a stub `vscode` module
//! (`editors/vscode/test/load-vsix.js`): once with `coco.server.path` pointing at the `coco` binary cargo
//! just built, where the language client must reach the running state after the LSP handshake with
//! `coco lsp`, and once at a path that does not exist, where the extension's own error message must appear.
//!
//! It lives in the CLI crate because only the CLI's own tests get `CARGO_BIN_EXE_coco`. It needs node and
//! the extension's npm packages (esbuild, vsce, vscode-languageclient), which `.ci/run` installs through
//! `editors/vscode/test/install.sh`; without them it prints why it is skipped and passes. The `.vsix` and
//! the unpacked files go to a temporary folder; vsce's `dist/extension.js` bundle is gitignored.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn extension_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../editors/vscode")
}

/// Why the check cannot run here, or `None` when node and the packages are installed.
fn skip_reason(extension: &Path) -> Option<String> {
    if Command::new("node").arg("--version").output().is_err() {
        return Some("node is not installed".to_string());
    }
    for package in ["@vscode/vsce", "esbuild", "vscode-languageclient"] {
        if !extension.join("node_modules").join(package).is_dir() {
            return Some(format!(
                "{package} is not installed; run editors/vscode/test/install.sh first"
            ));
        }
    }
    None
}

fn run(command: &mut Command) -> String {
    let output = command.output().expect("the command starts");
    assert!(
        output.status.success(),
        "{command:?} failed with {}:\n{}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn load_packaged_extension(unpacked: &Path, server: &Path) -> serde_json::Value {
    let script = extension_dir().join("test/load-vsix.js");
    let stdout = run(Command::new("node").arg(script).arg(unpacked).arg(server));
    serde_json::from_str(stdout.trim()).expect("load-vsix.js prints one JSON object")
}

#[test]
fn the_packaged_extension_starts_the_language_server() {
    let extension = extension_dir();
    if let Some(reason) = skip_reason(&extension) {
        println!("skipped: {reason} (the packaged VS Code extension check needs it)");
        return;
    }
    let scratch = std::env::temp_dir().join(format!("coco-vsix-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch).unwrap();
    let vsix = scratch.join("coco-language.vsix");

    // `vsce package` runs the `vscode:prepublish` script, which bundles src/ into dist/ with esbuild.
    run(Command::new("npx")
        .args(["--no-install", "vsce", "package", "--out"])
        .arg(&vsix)
        .current_dir(&extension));

    // A .vsix is a zip; `vsce ls` is the tool's own list of what goes in, checked against the archive.
    let listed = run(Command::new("npx")
        .args(["--no-install", "vsce", "ls"])
        .current_dir(&extension));
    let mut listed: Vec<&str> = listed
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    listed.sort_unstable();
    assert_eq!(
        listed,
        [
            "LICENSE",
            "README.md",
            "dist/extension.js",
            "language-configuration.json",
            "package.json",
            "snippets/coco.json",
            "syntaxes/coco.tmLanguage.json",
        ],
        "the files vsce puts into the package"
    );
    let unpacked = scratch.join("unpacked");
    run(Command::new("unzip")
        .arg("-q")
        .arg(&vsix)
        .arg("-d")
        .arg(&unpacked));
    for file in ["package.json", "dist/extension.js", "LICENSE.txt"] {
        assert!(
            unpacked.join("extension").join(file).is_file(),
            "extension/{file} is in the .vsix"
        );
    }
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(unpacked.join("extension/package.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        manifest["repository"]["url"], "https://github.com/coco-toolchain/coco",
        "the packaged manifest names the repository"
    );

    let started = load_packaged_extension(&unpacked, Path::new(env!("CARGO_BIN_EXE_coco")));
    assert_eq!(
        started["exports"],
        serde_json::json!(["activate", "deactivate"])
    );
    assert_eq!(started["shownErrors"], serde_json::json!([]), "{started}");
    assert_eq!(started["running"], true, "{started}");
    assert_eq!(started["serverName"], "coco", "{started}");

    let missing = load_packaged_extension(&unpacked, &scratch.join("no-such-coco"));
    assert_eq!(missing["running"], false, "{missing}");
    let errors = missing["shownErrors"].as_array().unwrap();
    assert!(
        errors.iter().any(|message| message
            .as_str()
            .is_some_and(|m| m.starts_with("CoCo: cannot start the language server"))),
        "the extension says why the server did not start: {missing}"
    );
    let _ = std::fs::remove_dir_all(&scratch);
}
