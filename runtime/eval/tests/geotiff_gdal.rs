//! The GeoTIFF of a lon/lat map, checked with GDAL: a feature's longitude and latitude, as written in
//! the GeoJSON, land in the cell the map reader put the feature in.
//!
//! The urban example (a district of Darmstadt in WGS84 longitude/latitude) is read as `coco eval` reads
//! it, a landscape whose value in every cell is that cell's index is written as a GeoTIFF in the map's
//! frame, and then GDAL, which knows nothing of CoCo's projection code, does the rest: `gdalinfo` must
//! see a transverse Mercator CRS, `gdaltransform -i -t_srs EPSG:4326` turns each feature's first
//! lon/lat into a pixel and line, which must be that feature's grid cell (rows flipped: image row 0 is
//! north), and `gdallocationinfo -wgs84` must read that cell's index at the lon/lat. GDAL's PROJ does
//! the transverse Mercator, so this is a differential test of `map/projection.rs` as well as of the
//! GeoKeys. Without GDAL's tools (package gdal-bin) the test prints why it is skipped.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use coco_eval::grid::Grid;
use coco_eval::landscape_output::{self, Frame, LandscapeMeta, OutputOptions, Overlay};
use coco_eval::map::{self, MapConfig, Part};
use std::path::Path;
use std::process::{Command, Stdio};

fn gdal_tool(name: &str) -> bool {
    Command::new(name)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|status| status.success())
}

/// The first position of every feature in the GeoJSON, as written (longitude, latitude).
fn first_positions(geojson: &serde_json::Value) -> Vec<[f64; 2]> {
    fn first(value: &serde_json::Value) -> Option<[f64; 2]> {
        match value.as_array()?.as_slice() {
            [lon, lat, ..] if lon.is_number() => Some([lon.as_f64()?, lat.as_f64()?]),
            [nested, ..] => first(nested),
            [] => None,
        }
    }
    geojson["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|feature| first(&feature["geometry"]["coordinates"]).unwrap())
        .collect()
}

fn run(command: &mut Command, input: &str) -> String {
    use std::io::Write;
    let mut child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    assert!(
        output.status.success(),
        "{command:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn a_features_lonlat_lands_in_its_cell_according_to_gdal() {
    let missing: Vec<&str> = ["gdalinfo", "gdaltransform", "gdallocationinfo"]
        .into_iter()
        .filter(|tool| !gdal_tool(tool))
        .collect();
    if !missing.is_empty() {
        println!(
            "skipped: {} not installed (GDAL's tools, Debian/Ubuntu package gdal-bin)",
            missing.join(", ")
        );
        return;
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/urban/urban.geojson");
    let (map, config) = map::load(&path, &MapConfig::default()).unwrap();
    let frame = Frame::from_origin(config.origin).unwrap();
    assert!(matches!(frame, Frame::LonLat(_)), "{frame:?}");
    let grid = Grid::new(map.bbox().unwrap(), 61, 43).unwrap();
    let values: Vec<f64> = (0..grid.n_cells()).map(|idx| idx as f64).collect();

    let folder = std::env::temp_dir().join(format!("coco-geotiff-gdal-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let tif = folder.join("urban.tif");
    landscape_output::write_landscape_in(
        &tif,
        &grid,
        &values,
        &Overlay::default(),
        &LandscapeMeta::default(),
        &OutputOptions {
            frame,
            ..OutputOptions::default()
        },
    )
    .unwrap();

    let info = run(Command::new("gdalinfo").arg(&tif), "");
    assert!(info.contains("METHOD[\"Transverse Mercator\""), "{info}");
    assert!(info.contains("WGS 84"), "{info}");

    let geojson: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let lonlats = first_positions(&geojson);
    assert_eq!(lonlats.len(), map.features.len());
    let input: String = lonlats
        .iter()
        .map(|[lon, lat]| format!("{lon} {lat}\n"))
        .collect();
    let pixels = run(
        Command::new("gdaltransform")
            .args(["-i", "-t_srs", "EPSG:4326"])
            .arg(&tif),
        &input,
    );
    let pixels: Vec<Vec<f64>> = pixels
        .lines()
        .map(|line| {
            line.split_whitespace()
                .map(|n| n.parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(pixels.len(), lonlats.len());
    for (feature_idx, feature) in map.features.iter().enumerate() {
        let projected = *feature.parts[0].points().next().unwrap();
        let cell = grid.cell_of(projected).unwrap();
        let (ix, iy) = grid.column_row(cell);
        let (pixel, line) = (pixels[feature_idx][0], pixels[feature_idx][1]);
        // The same point through PROJ: within a millimetre of where CoCo put it, in pixel units.
        let expected_pixel = (projected[0] - grid.x_min) / grid.cell_width();
        let expected_line = (grid.y_max - projected[1]) / grid.cell_height();
        assert!(
            (pixel - expected_pixel).abs() * grid.cell_width() < 1e-3
                && (line - expected_line).abs() * grid.cell_height() < 1e-3,
            "feature {feature_idx} ({}): GDAL pixel {pixel}, line {line}; CoCo {expected_pixel}, {expected_line}",
            feature.tag
        );
        // A point exactly on the grid's eastern or northern edge belongs to the last column or row.
        let gdal_column = (pixel.floor() as usize).min(grid.n_x - 1);
        let gdal_row = (line.floor() as usize).min(grid.n_y - 1);
        assert_eq!(
            (gdal_column, grid.n_y - 1 - gdal_row),
            (ix, iy),
            "feature {feature_idx} ({})",
            feature.tag
        );
        if matches!(feature.parts[0], Part::Point(_))
            || (pixel.fract() > 0.01 && line.fract() > 0.01)
        {
            let [lon, lat] = lonlats[feature_idx];
            let value = run(
                Command::new("gdallocationinfo")
                    .args(["-valonly", "-wgs84"])
                    .arg(&tif)
                    .arg(lon.to_string())
                    .arg(lat.to_string()),
                "",
            );
            assert_eq!(value.trim().parse::<f64>().unwrap(), cell as f64);
        }
    }
    std::fs::remove_dir_all(&folder).unwrap();
}
