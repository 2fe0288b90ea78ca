//! The Zed extension's code: it tells Zed how to start the CoCo language server for a worktree.
//!
//! Zed runs an extension as WebAssembly and asks it for the command of each language server it declares
//! (`extension.toml`, `[language_servers.coco]`). The command is, in this order: the binary the user
//! set in Zed's settings (`"lsp": { "coco": { "binary": { "path": "...", "arguments": [...] } } }`), else
//! `coco` found on the worktree's `PATH` (as `cargo install --path runtime/cli` puts it there). Its
//! arguments are the user's, else `lsp`, the subcommand that serves the protocol on stdin/stdout. When
//! neither gives a binary, the error says how to install one, and Zed shows it on the server's status.

use zed_extension_api::{self as zed, settings::LspSettings, LanguageServerId, Result, Worktree};

/// The server's name in `extension.toml` and in the user's `lsp` settings.
const SERVER_NAME: &str = "coco";

struct CocoExtension;

impl CocoExtension {
    /// The user's `binary` settings for the server, when there are any.
    fn configured_binary(worktree: &Worktree) -> (Option<String>, Option<Vec<String>>) {
        match LspSettings::for_worktree(SERVER_NAME, worktree) {
            Ok(settings) => match settings.binary {
                Some(binary) => (binary.path, binary.arguments),
                None => (None, None),
            },
            Err(_) => (None, None),
        }
    }
}

impl zed::Extension for CocoExtension {
    fn new() -> Self {
        CocoExtension
    }

    fn language_server_command(
        &mut self,
        _language_server_id: &LanguageServerId,
        worktree: &Worktree,
    ) -> Result<zed::Command> {
        let (configured_path, configured_arguments) = Self::configured_binary(worktree);
        let Some(command) = configured_path.or_else(|| worktree.which("coco")) else {
            return Err(
                "the CoCo language server needs the `coco` binary on the PATH: install it with \
                 `cargo install --path runtime/cli` from a CoCo checkout, or set \
                 lsp.coco.binary.path in Zed's settings"
                    .to_string(),
            );
        };
        Ok(zed::Command {
            command,
            args: configured_arguments.unwrap_or_else(|| vec!["lsp".to_string()]),
            env: worktree.shell_env(),
        })
    }
}

zed::register_extension!(CocoExtension);
