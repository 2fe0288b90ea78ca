//! Output files through the built binary, where a data case cannot look inside a file:
//!
//! - a landscape evaluated from a saved `.star` StaR Map is the same picture (byte for byte: outlines,
//!   legend, axes) and the same GeoTIFF (values and CRS) as one evaluated from the map itself, for the
//!   lon/lat urban example, because the `.star` file keeps the map's outlines and projection origin;
//!   and `--colormap greys` changes the picture, so the equality is not that of two blank images;
//! - `coco query -o FILE` writes exactly what it would print, and `--format json` is full precision;
//! - `coco eval --tile I/N` and `coco merge` against the single run: the testbed evaluated whole into
//!   `.npy`, then as three tiles merged into `.npy`, gives the same file byte for byte; merging tiles with
//!   one missing, or of two different runs, fails with exit 1 and writes nothing;
//! - on a lon/lat map (the OpenStreetMap district), `coco validate` reads the lon,lat of the path CSV
//!   `coco plan` wrote and puts every row where the plan had it: the same metres, the same lon/lat, and
//!   at the plan's speed the same compliance.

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

/// `coco eval` of the testbed on a 31x23 grid with `extra` flags.
fn eval_testbed(extra: &[&str], output: &Path) -> Output {
    let program = repo("examples/testbed/testbed.coco");
    let map = repo("examples/testbed/testbed.geojson");
    let output = output.display().to_string();
    let mut args = vec![
        "eval",
        &program,
        "--map",
        &map,
        "--grid",
        "31x23",
        "--samples",
        "5",
        "--seed",
        "3",
    ];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["-o", &output]);
    coco(&args)
}

#[test]
fn merged_tiles_equal_the_single_run() {
    let folder = scratch("tiles-equal");
    let whole = folder.join("whole.npy");
    ok(&eval_testbed(&[], &whole));
    let mut tiles = Vec::new();
    for tile in ["3/3", "1/3", "2/3"] {
        let path = folder.join(format!("t{}.npy", &tile[..1]));
        ok(&eval_testbed(&["--tile", tile], &path));
        assert!(path.with_extension("tile.json").is_file());
        tiles.push(path.display().to_string());
    }
    let merged = folder.join("merged.npy");
    let merged_name = merged.display().to_string();
    let mut args = vec!["merge"];
    args.extend(tiles.iter().map(String::as_str));
    args.extend(["-o", &merged_name]);
    ok(&coco(&args));
    let whole_bytes = std::fs::read(&whole).unwrap();
    assert_eq!(std::fs::read(&merged).unwrap(), whole_bytes);

    // A GeoTIFF of the merged tiles is the GeoTIFF of the single run.
    let merged_tif = folder.join("merged.tif").display().to_string();
    let mut args = vec!["merge"];
    args.extend(tiles.iter().map(String::as_str));
    args.extend(["-o", &merged_tif]);
    ok(&coco(&args));
    let whole_tif = folder.join("whole.tif");
    ok(&eval_testbed(&[], &whole_tif));
    assert_eq!(
        std::fs::read(&merged_tif).unwrap(),
        std::fs::read(&whole_tif).unwrap()
    );
    let _ = std::fs::remove_dir_all(&folder);
}

#[test]
fn merge_refuses_missing_and_foreign_tiles() {
    let folder = scratch("tiles-refuse");
    let one = folder.join("one.npy");
    let two = folder.join("two.npy");
    ok(&eval_testbed(&["--tile", "1/2"], &one));
    ok(&eval_testbed(&["--tile", "2/3"], &two));
    let merged = folder.join("merged.npy");
    let (one, two, merged_name) = (
        one.display().to_string(),
        two.display().to_string(),
        merged.display().to_string(),
    );

    let missing = coco(&["merge", &one, "-o", &merged_name]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("tiles 2/2 are missing"));

    let foreign = coco(&["merge", &one, &two, "-o", &merged_name]);
    assert_eq!(foreign.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&foreign.stderr).contains("different runs"));
    assert!(!merged.exists());

    let bad_tile = eval_testbed(&["--tile", "3/2"], &folder.join("x.npy"));
    assert_eq!(bad_tile.status.code(), Some(2));
    let too_many = eval_testbed(&["--tile", "1/24"], &folder.join("x.npy"));
    assert_eq!(too_many.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&too_many.stderr).contains("23 rows"));
    let not_npy = eval_testbed(&["--tile", "1/2"], &folder.join("x.png"));
    assert_eq!(not_npy.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&folder);
}

/// The CSV `text` as a header -> column map of numbers.
fn csv_columns(text: &str) -> std::collections::BTreeMap<String, Vec<f64>> {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut columns: std::collections::BTreeMap<String, Vec<f64>> = header
        .iter()
        .map(|name| (name.clone(), Vec::new()))
        .collect();
    for line in lines {
        for (name, field) in header.iter().zip(line.split(',')) {
            columns.get_mut(name).unwrap().push(field.parse().unwrap());
        }
    }
    columns
}

#[test]
fn validate_reads_a_lon_lat_plan_where_the_plan_put_it() {
    let folder = scratch("lonlat");
    let program = repo("examples/urban/district.coco");
    let map = repo("examples/urban/district.osm");
    let config = repo("examples/urban/district.toml");
    let (planned, validated) = (path(&folder, "plan.csv"), path(&folder, "validated.csv"));
    let common = [
        "--map",
        &map,
        "--map-config",
        &config,
        "--grid",
        "20x14",
        "--samples",
        "3",
    ];
    let mut args = vec!["plan", &program];
    args.extend_from_slice(&common);
    args.extend_from_slice(&[
        "--from",
        "8.6505,49.8702",
        "--to",
        "8.6550,49.8722",
        "--fixed-speed",
        "1.0",
        "-o",
        &planned,
    ]);
    ok(&coco(&args));
    let mut args = vec!["validate", &program];
    args.extend_from_slice(&common);
    args.extend_from_slice(&[
        "--track",
        &planned,
        "--interpolate",
        "1.0",
        "-o",
        &validated,
    ]);
    ok(&coco(&args));
    let plan = csv_columns(&std::fs::read_to_string(&planned).unwrap());
    let rows = csv_columns(&std::fs::read_to_string(&validated).unwrap());
    assert!(plan["x"].len() >= 2, "a path of one waypoint proves little");
    assert_eq!(rows["x"].len(), plan["x"].len());
    for idx in 0..plan["x"].len() {
        // lon/lat are written to 9 decimals (0.1 mm): the projection round trip stays well within 1 mm.
        for (metres, degrees) in [("x", "lon"), ("y", "lat")] {
            assert!(
                (rows[metres][idx] - plan[metres][idx]).abs() < 1e-3,
                "{metres} of row {idx}"
            );
            assert!(
                (rows[degrees][idx] - plan[degrees][idx]).abs() < 1e-8,
                "{degrees} of row {idx}"
            );
        }
        // At a cell centre and the plan's speed the interpolated landscape is the plan's own value.
        assert!(
            (rows["p"][idx] - plan["p"][idx]).abs() < 1e-4,
            "p of row {idx}"
        );
    }
    // A track in local metres has no place on a lon/lat map: an error naming the missing column.
    let metric_track = path(&folder, "metric.csv");
    std::fs::write(&metric_track, "time,x,y,v\n0,10,10,1\n").unwrap();
    let mut args = vec!["validate", &program];
    args.extend_from_slice(&common);
    args.extend_from_slice(&["--track", &metric_track, "-o", &validated]);
    let refused = coco(&args);
    assert_eq!(refused.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("no `lon` column"));
    let _ = std::fs::remove_dir_all(&folder);
}
