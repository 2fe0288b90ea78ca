//! An interrupted run leaves nothing behind: `coco eval` is stopped with SIGTERM (and SIGINT) while it
//! writes a large landscape, and must exit with the shell's code for the signal (143, 130) and leave
//! neither the output nor its hidden temporary file.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn temporary_files(folder: &Path) -> Vec<String> {
    std::fs::read_dir(folder)
        .map(|entries| {
            entries
                .flatten()
                .map(|entry| entry.file_name().to_string_lossy().to_string())
                .filter(|name| name.ends_with(".tmp"))
                .collect()
        })
        .unwrap_or_default()
}

fn interrupt_while_writing(signal: &str, expected_code: i32) {
    let folder = std::env::temp_dir().join(format!("coco-signals-{signal}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    let program = folder.join("trivial.coco");
    std::fs::write(&program, "constitution(X, z) :- ok(z).\nok(z).\n").unwrap();
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/starmap/squares.geojson");
    let output = folder.join("big.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_coco"))
        .args([
            "eval",
            program.to_str().unwrap(),
            "--map",
            map.to_str().unwrap(),
        ])
        .args(["--grid", "2000x2000", "-o", output.to_str().unwrap()])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the landscape is being written, then interrupt.
    let started = Instant::now();
    while temporary_files(&folder).is_empty() {
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("coco eval never started writing {}", output.display());
        }
        if child.try_wait().unwrap().is_some() {
            panic!("coco eval finished before it could be interrupted");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let pid = child.id().to_string();
    let killed = Command::new("kill").args([signal, &pid]).status().unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(expected_code), "{status:?}");
    assert_eq!(temporary_files(&folder), Vec::<String>::new());
    assert!(!output.exists(), "a half-written output was left");
    let _ = std::fs::remove_dir_all(&folder);
}

#[test]
fn sigterm_while_writing_removes_the_temporary_file_and_exits_143() {
    interrupt_while_writing("-TERM", 143);
}

#[test]
fn sigint_while_writing_removes_the_temporary_file_and_exits_130() {
    interrupt_while_writing("-INT", 130);
}
