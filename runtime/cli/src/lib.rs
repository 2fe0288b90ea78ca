//! coco-cli: the `coco` command (src/main.rs, one module per subcommand) and the REPL session it drives.
//!
//! The library half holds only what the data tests drive without a terminal: the REPL session
//! ([`session::Session`]), which `coco repl` wraps in rustyline and `tests/repl/*.session` drives line by
//! line, and the machine-fitted budgets ([`limits`]) that the session and the subcommands share.

pub mod limits;
pub mod session;
