//! Output files through the built binary, where a data case cannot look inside a file:
//!
//! - a landscape evaluated from a saved `.star` StaR Map is the same picture (byte for byte: outlines,
//!   legend, axes) and the same GeoTIFF (values and CRS) as one evaluated from the map itself, for the
//!   lon/lat urban example, because the `.star` file keeps the map's outlines and projection origin;
//!   and `--colormap greys` changes the picture, so the equality is not that of two blank images;
//! - `coco query -o FILE` writes exactly what it would print, and `--format json` is full precision.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn coco(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_coco"))
        .args(args)
        .output()
        .expect("the coco binary runs")
}

fn repo(relative: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
        .display()
        .to_string()
}

fn scratch(name: &str) -> PathBuf {
    let folder = std::env::temp_dir().join(format!("coco-outputs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

fn ok(output: &Output) -> String {
    assert!(
        output.status.success(),
        "coco failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn path(folder: &Path, name: &str) -> String {
    folder.join(name).display().to_string()
}

#[test]
fn a_landscape_from_a_star_file_has_the_maps_outlines_and_frame() {
    let folder = scratch("star");
    let program = repo("examples/urban/urban.coco");
    let map = repo("examples/urban/urban.geojson");
    let star = path(&folder, "urban.star");
    let common = ["--grid", "40x30", "--samples", "4", "--seed", "2"];
    let mut args = vec!["starmap", &map, "--program", &program];
    args.extend_from_slice(&common);
    args.extend_from_slice(&["-o", &star]);
    ok(&coco(&args));
    for extension in ["png", "tif"] {
        let from_map = path(&folder, &format!("from_map.{extension}"));
        let from_star = path(&folder, &format!("from_star.{extension}"));
        let mut args = vec!["eval", &program, "--map", &map];
        args.extend_from_slice(&common);
        args.extend_from_slice(&["-o", &from_map]);
        ok(&coco(&args));
        ok(&coco(&["eval", &program, "--map", &star, "-o", &from_star]));
        assert_eq!(
            std::fs::read(&from_map).unwrap(),
            std::fs::read(&from_star).unwrap(),
            "the .{extension} from the .star file differs from the one from the map"
        );
    }
    // The same landscape on another colour map is another picture: the files compared above hold content.
    let plain = path(&folder, "plain.png");
    let mut args = vec!["eval", &program, "--map", &map];
    args.extend_from_slice(&common);
    args.extend_from_slice(&["--colormap", "greys", "-o", &plain]);
    ok(&coco(&args));
    assert_ne!(
        std::fs::read(&plain).unwrap(),
        std::fs::read(path(&folder, "from_map.png")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&folder);
}

#[test]
fn query_writes_its_answers_to_a_file_and_json_is_full_precision() {
    let folder = scratch("query");
    let program = repo("examples/problog/alarm.pl");
    let printed = ok(&coco(&[
        "query", &program, "--query", "alarm", "--format", "json",
    ]));
    let written = path(&folder, "answers.json");
    let quiet = ok(&coco(&[
        "query", &program, "--query", "alarm", "--format", "json", "-o", &written,
    ]));
    assert_eq!(quiet, "");
    assert_eq!(std::fs::read_to_string(&written).unwrap(), printed);
    let answers: serde_json::Value = serde_json::from_str(&printed).unwrap();
    let probability = answers[0]["probability"].as_f64().unwrap();
    // The text format rounds to 12 decimals; the JSON value is the f64 itself.
    let text = ok(&coco(&["query", &program, "--query", "alarm"]));
    let rounded: f64 = text.trim().rsplit(' ').next().unwrap().parse().unwrap();
    assert!(
        (probability - rounded).abs() < 5e-13,
        "{probability} vs {rounded}"
    );
    assert_eq!(answers[0]["query"], "alarm");
    assert!(answers[0]["monte_carlo_draws"].is_null());
    let _ = std::fs::remove_dir_all(&folder);
}
