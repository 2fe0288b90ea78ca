//! The reproducers of issue 14 through the `coco` binary: every subcommand that reads a program, on every
//! nesting shape (tests/reliability/shapes.rs, shared with the data harness) at 10^5 levels, `check` and
//! `query` also at 10^6, the runaway groundings of item 2 within a small `--memory-budget`, and a 1 MB
//! line. Each must exit with its documented code and diagnostic (E0018, E0406, ...), never crash.
//!
//! Every run is a child under a 4 GiB address-space limit (`ulimit -v` in `sh`, as CI runs the data
//! harness), so a runaway fails this test (killed, or out of memory) instead of the machine; the budgets
//! the binary fits to that limit are a quarter of it. The inputs are generated into a temporary folder.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../../../tests/reliability/shapes.rs"]
mod shapes;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The address-space limit of every child, in KiB (4 GiB).
const CHILD_ADDRESS_SPACE_KIB: u64 = 4 << 20;

fn folder(name: &str) -> PathBuf {
    let folder =
        std::env::temp_dir().join(format!("coco-reliability-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

fn workspace_file(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
        .display()
        .to_string()
}

/// Runs `coco ARGS` under the memory limit: the exit code (`None` when killed) and stderr.
fn coco(args: &[&str], cwd: &Path) -> (Option<i32>, String) {
    let output = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {CHILD_ADDRESS_SPACE_KIB} && exec \"$0\" \"$@\""
        ))
        .arg(env!("CARGO_BIN_EXE_coco"))
        .args(args)
        .current_dir(cwd)
        .env("NO_COLOR", "1")
        .output()
        .expect("run coco under sh");
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).to_string(),
    )
}

/// The subcommands that read a program, as arguments around the program's path.
fn subcommands(program: &str) -> Vec<Vec<String>> {
    let squares = workspace_file("tests/starmap/squares.geojson");
    let owned = |args: &[&str]| args.iter().map(|arg| arg.to_string()).collect::<Vec<_>>();
    vec![
        owned(&["check", program]),
        owned(&["query", program]),
        owned(&["emit", "--stage", "ground", program]),
        owned(&["compile", program, "-o", "deep.circuit"]),
        owned(&["mpe", program]),
        owned(&["sample", program, "-N", "2"]),
        owned(&["explain", program]),
        owned(&[
            "eval", program, "--map", &squares, "--grid", "4x4", "-o", "deep.csv",
        ]),
    ]
}

/// A nesting shape ends with E0018 (exit 1) in every subcommand; the long conjunction (a long body, not
/// nesting) is answered (exit 0), except by `eval`, which wants a `constitution/2` it does not have.
fn expect_depth_outcome(args: &[String], shape: &shapes::Shape, cwd: &Path) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stderr) = coco(&args, cwd);
    let subcommand = args.first().copied().unwrap_or("");
    let what = format!("coco {subcommand} on {}", shape.name);
    assert!(!stderr.contains("panicked"), "{what}: {}", cut(&stderr));
    if shape.too_deep {
        assert_eq!(code, Some(1), "{what}: exit {code:?}\n{}", cut(&stderr));
        assert!(
            stderr.contains("E0018"),
            "{what}: no E0018\n{}",
            cut(&stderr)
        );
    } else {
        let expected = if subcommand == "eval" { 1 } else { 0 };
        assert_eq!(
            code,
            Some(expected),
            "{what}: exit {code:?}\n{}",
            cut(&stderr)
        );
        assert!(!stderr.contains("E0018"), "{what}: E0018\n{}", cut(&stderr));
    }
}

fn cut(text: &str) -> String {
    text.chars().take(600).collect()
}

#[test]
fn every_subcommand_reports_deep_nesting_at_a_hundred_thousand_levels() {
    let cwd = folder("deep5");
    for shape in shapes::shapes(100_000) {
        let program = cwd.join(format!("{}.pl", shape.name));
        std::fs::write(&program, &shape.text).unwrap();
        let program = program.display().to_string();
        for args in subcommands(&program) {
            expect_depth_outcome(&args, &shape, &cwd);
        }
    }
    let _ = std::fs::remove_dir_all(&cwd);
}

#[test]
fn check_and_query_report_deep_nesting_at_a_million_levels() {
    let cwd = folder("deep6");
    for shape in shapes::shapes(1_000_000) {
        let program = cwd.join(format!("{}.pl", shape.name));
        std::fs::write(&program, &shape.text).unwrap();
        let program = program.display().to_string();
        for args in subcommands(&program).into_iter().take(2) {
            expect_depth_outcome(&args, &shape, &cwd);
        }
    }
    let _ = std::fs::remove_dir_all(&cwd);
}

#[test]
fn runaway_groundings_end_with_e0406_within_the_memory_budget() {
    let cwd = folder("ground");
    let programs = [
        ("successor", "p(X) :- p(s(X)).\nquery(p(a)).\n"),
        ("peano", "nat(0).\nnat(s(X)) :- nat(X).\nquery(nat(X)).\n"),
        ("lists", "l([]).\nl([a|T]) :- l(T).\nquery(l(X)).\n"),
        (
            "count",
            "count(0).\ncount(N) :- count(M), N is M+1.\nquery(count(X)).\n",
        ),
        // 10^9 answers that are all kept (the head keeps every variable); `a :- between(..X), ...` with
        // nothing kept is answered instead, its solutions projected away (tests/reliability.rs).
        (
            "between",
            "a(X,Y,Z) :- between(1,1000,X), between(1,1000,Y), between(1,1000,Z).\nquery(a(X,Y,Z)).\n",
        ),
    ];
    for (name, text) in programs {
        let program = cwd.join(format!("{name}.pl"));
        std::fs::write(&program, text).unwrap();
        let program = program.display().to_string();
        for subcommand in ["query", "emit"] {
            let mut args = vec![subcommand];
            if subcommand == "emit" {
                args.extend(["--stage", "ground"]);
            }
            args.extend([program.as_str(), "--memory-budget", "64M"]);
            let (code, stderr) = coco(&args, &cwd);
            assert_eq!(code, Some(1), "{subcommand} {name}: {}", cut(&stderr));
            assert!(
                stderr.contains("E0406"),
                "{subcommand} {name}: {}",
                cut(&stderr)
            );
        }
    }
    let _ = std::fs::remove_dir_all(&cwd);
}

#[test]
fn a_one_megabyte_line_is_reported_not_hung_on() {
    let cwd = folder("line");
    // 120,000 goals of undefined predicates on one line: errors capped at 200 and a summary.
    let goals: Vec<String> = (0..120_000).map(|i| format!("b{i}")).collect();
    let program = cwd.join("line.pl");
    std::fs::write(&program, format!("a :- {}.\nquery(a).\n", goals.join(", "))).unwrap();
    let program = program.display().to_string();
    for args in subcommands(&program).into_iter().take(4) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, stderr) = coco(&args, &cwd);
        assert_eq!(code, Some(1), "{args:?}: {}", cut(&stderr));
        assert!(stderr.contains("E0101"), "{args:?}: {}", cut(&stderr));
        assert!(
            stderr.contains("E0019"),
            "{args:?}: no summary {}",
            cut(&stderr)
        );
        assert!(
            stderr.len() < 200_000,
            "{args:?}: {} bytes of stderr",
            stderr.len()
        );
    }
    let _ = std::fs::remove_dir_all(&cwd);
}
