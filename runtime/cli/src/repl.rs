//! `coco repl [FILE]`: an interactive session (rustyline: line editing and history) over
//! `coco_cli::session::Session`. When stdin is not a terminal the lines are read as they come, without a
//! prompt, so a session can be piped in. Every line's problems are printed and the session goes on.

use crate::output::{write, Outcome, Stream};
use coco_cli::session::{Flow, Session, HELP};
use std::io::{BufRead, IsTerminal};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ReplArgs {
    /// A program to load first.
    #[arg(value_name = "FILE")]
    file: Option<PathBuf>,
}

pub fn run(args: &ReplArgs) -> Outcome {
    let mut session = Session::new();
    if let Some(file) = &args.file {
        write(Stream::Stdout, &session.load(file.clone()));
    }
    if std::io::stdin().is_terminal() {
        interactive(&mut session)
    } else {
        for line in std::io::stdin().lock().lines() {
            let Ok(line) = line else {
                return Outcome::Trouble;
            };
            let (out, flow) = session.eval_line(&line);
            write(Stream::Stdout, &out);
            if flow == Flow::Quit {
                break;
            }
        }
        Outcome::Success
    }
}

fn interactive(session: &mut Session) -> Outcome {
    let Ok(mut editor) = rustyline::DefaultEditor::new() else {
        write(
            Stream::Stderr,
            "error: cannot open the terminal for line editing\n",
        );
        return Outcome::Trouble;
    };
    write(
        Stream::Stdout,
        &format!("CoCo REPL. {}\n", HELP.lines().next().unwrap_or("")),
    );
    write(
        Stream::Stdout,
        "Type :help for commands, :quit or Ctrl-D to leave.\n",
    );
    loop {
        match editor.readline("coco> ") {
            Ok(line) => {
                let _ = editor.add_history_entry(line.as_str());
                let (out, flow) = session.eval_line(&line);
                write(Stream::Stdout, &out);
                if flow == Flow::Quit {
                    return Outcome::Success;
                }
            }
            Err(rustyline::error::ReadlineError::Interrupted) => continue,
            Err(rustyline::error::ReadlineError::Eof) => return Outcome::Success,
            Err(error) => {
                write(Stream::Stderr, &format!("error: {error}\n"));
                return Outcome::Trouble;
            }
        }
    }
}
