//! The REPL at a real terminal: `coco repl` in a pseudo-terminal (rexpect), typed at as a user types.
//!
//! One session checks what only a terminal shows: a clause spread over two lines is read until its `.`,
//! Tab completes a command, two lines typed ahead are answered in order, Ctrl-C cancels the line being
//! typed and the session goes on, Ctrl-C during a long grounding and during a long compilation stops it
//! and keeps the program and the evidence, Ctrl-D leaves with exit code 0, and the history lands in the user's data
//! directory. Each expectation waits at most a few seconds, so a hang fails the test instead of the CI.

#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use rexpect::session::{spawn_command, PtySession};
use std::process::Command;

const TIMEOUT_MS: u64 = 20_000;

/// A count without an end: its query grounds until the limit of 100,000 rounds stops it (E0406), so that
/// a Ctrl-C half a second in lands while it runs, and the cancelled worker ends soon. Each round tries 20
/// solutions of `between/3` for the one new answer: the plain `count(N) :- count(M), N is M + 1.` reached
/// the limit after 1.5 s of CPU in a debug build (`coco query`, load 11 on 2 cores), too close to the half
/// second on a faster machine; this one takes 7.5 s of CPU there, in less memory than the budget.
const SLOW_CLAUSE: &str = "count(0). count(N) :- count(M), between(1, 20, K), K > 0, N is M + 1.";

/// 40 probabilistic edges on 10 nodes and the rules of `path/2`, as one line: grounding `path(X, Y)` is
/// instant and compiling it takes many seconds (until the node budget stops it with E0411).
fn reachability() -> String {
    let mut line = String::new();
    for from in 0..10 {
        for step in [1, 2, 3, 7] {
            line.push_str(&format!("0.5::edge(n{from}, n{}). ", (from + step) % 10));
        }
    }
    line + "path(X, Y) :- edge(X, Y). path(X, Y) :- edge(X, Z), path(Z, Y)."
}

fn expect(session: &mut PtySession, text: &str) {
    if let Err(error) = session.exp_string(text) {
        panic!("the REPL did not print `{text}`: {error}");
    }
}

/// Types keys (sent at once, as a fast typist or a paste would).
fn keys(session: &mut PtySession, text: &str) {
    session.send(text).expect("write to the pty");
    session.flush().expect("flush the pty");
}

/// Waits for the prompt, and a moment for the editor to switch the terminal to raw mode: keys sent
/// before that would go through the terminal's line discipline instead of the editor.
fn prompt(session: &mut PtySession) {
    expect(session, "coco> ");
    std::thread::sleep(std::time::Duration::from_millis(200));
}

#[test]
fn a_terminal_session_as_a_user_types_it() {
    let data_home = std::env::temp_dir().join(format!("coco-pty-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&data_home);
    let mut command = Command::new(env!("CARGO_BIN_EXE_coco"));
    command
        .args(["repl", "--memory-budget", "128M"])
        .env("XDG_DATA_HOME", &data_home)
        .env("NO_COLOR", "1")
        .env("TERM", "xterm");
    let mut session = spawn_command(command, Some(TIMEOUT_MS)).expect("spawn coco repl in a pty");
    prompt(&mut session);
    keys(&mut session, "0.3::rain.\r");
    expect(&mut session, "ok");

    // A clause over two lines: the first is not finished, so the editor goes on reading.
    prompt(&mut session);
    keys(&mut session, "wet :-\r");
    keys(&mut session, "  rain.\r");
    expect(&mut session, "ok");

    // Tab completes the command.
    prompt(&mut session);
    keys(&mut session, ":evid\t");
    keys(&mut session, " rain=true\r");
    expect(&mut session, "evidence rain=true");

    // Two lines typed ahead are answered in order.
    prompt(&mut session);
    keys(&mut session, "wet\r?- rain.\r");
    expect(&mut session, "wet: 1.000000000000");
    expect(&mut session, "rain: 1.000000000000");

    // Ctrl-C cancels the line being typed; the session (program and evidence) goes on.
    prompt(&mut session);
    keys(&mut session, "some unfinished input");
    session.send_control('c').unwrap();
    prompt(&mut session);
    keys(&mut session, "wet\r");
    expect(&mut session, "wet: 1.000000000000");

    // Ctrl-C while a long query grounds, then while one compiles, stops it (the compiler's cancellation:
    // no note that it goes on in the background); the program and the evidence are kept.
    prompt(&mut session);
    keys(&mut session, &format!("{SLOW_CLAUSE}\r"));
    expect(&mut session, "ok");
    prompt(&mut session);
    keys(&mut session, &format!("{}\r", reachability()));
    expect(&mut session, "ok");
    for slow_query in ["count(5)", "path(X, Y)"] {
        prompt(&mut session);
        keys(&mut session, &format!("{slow_query}\r"));
        std::thread::sleep(std::time::Duration::from_millis(500));
        session.send_control('c').unwrap();
        expect(
            &mut session,
            "interrupted: the program and the evidence are as before the line",
        );
        let before_prompt = session
            .exp_string("coco> ")
            .expect("the prompt after Ctrl-C");
        assert!(
            !before_prompt.contains("in the background"),
            "{slow_query} went on after Ctrl-C: {before_prompt}"
        );
        std::thread::sleep(std::time::Duration::from_millis(200));
        keys(&mut session, "wet\r");
        expect(&mut session, "wet: 1.000000000000");
        prompt(&mut session);
        keys(&mut session, ":evidence\r");
        expect(&mut session, "rain=true");
    }

    // Ctrl-D leaves.
    prompt(&mut session);
    session.send_control('d').unwrap();
    session.exp_eof().expect("the REPL ends on Ctrl-D");
    let status = format!("{:?}", session.process_mut().wait().expect("exit status"));
    assert!(
        status.starts_with("Exited(") && status.ends_with(", 0)"),
        "{status}"
    );

    let history = std::fs::read_to_string(data_home.join("coco/history")).unwrap_or_default();
    assert!(history.contains("0.3::rain."), "history: {history:?}");
    let _ = std::fs::remove_dir_all(&data_home);
}
