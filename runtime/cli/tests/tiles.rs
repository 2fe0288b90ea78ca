//! `coco eval --tile I/N` and `coco merge` against the single run, through the built binary: the testbed
//! evaluated whole into `.npy`, then as three tiles merged into `.npy`, must give the same file byte for
//! byte; merging tiles with one missing, or of two different runs, must fail with exit 1 and write nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn coco(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_coco"))
        .args(args)
        .output()
        .expect("the coco binary runs")
}

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/testbed")
        .join(name)
        .display()
        .to_string()
}

fn scratch(name: &str) -> PathBuf {
    let folder = std::env::temp_dir().join(format!("coco-tiles-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

fn eval(extra: &[&str], output: &Path) -> Output {
    let program = example("testbed.coco");
    let map = example("testbed.geojson");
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

fn ok(output: &Output) {
    assert!(
        output.status.success(),
        "coco failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn merged_tiles_equal_the_single_run() {
    let folder = scratch("equal");
    let whole = folder.join("whole.npy");
    ok(&eval(&[], &whole));
    let mut tiles = Vec::new();
    for tile in ["3/3", "1/3", "2/3"] {
        let path = folder.join(format!("t{}.npy", &tile[..1]));
        ok(&eval(&["--tile", tile], &path));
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
    ok(&eval(&[], &whole_tif));
    assert_eq!(
        std::fs::read(&merged_tif).unwrap(),
        std::fs::read(&whole_tif).unwrap()
    );
    let _ = std::fs::remove_dir_all(&folder);
}

#[test]
fn merge_refuses_missing_and_foreign_tiles() {
    let folder = scratch("refuse");
    let one = folder.join("one.npy");
    let two = folder.join("two.npy");
    ok(&eval(&["--tile", "1/2"], &one));
    ok(&eval(&["--tile", "2/3"], &two));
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

    let bad_tile = eval(&["--tile", "3/2"], &folder.join("x.npy"));
    assert_eq!(bad_tile.status.code(), Some(2));
    let too_many = eval(&["--tile", "1/24"], &folder.join("x.npy"));
    assert_eq!(too_many.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&too_many.stderr).contains("23 rows"));
    let not_npy = eval(&["--tile", "1/2"], &folder.join("x.png"));
    assert_eq!(not_npy.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&folder);
}
