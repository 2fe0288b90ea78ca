//! The density picture of `coco doubt show` labels each panel with its own context: above every panel
//! the speed and heading it was drawn for, in the pictures' font, pixel for pixel where the layout puts
//! them (checked against the text drawn alone on a blank image), and the panels differ where their labels
//! do. The model is the shipped example (examples/testbed/doubt), a trained flow.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use coco_doubt::commands::{run_show, ShowOptions};
use coco_doubt::plot::{label_band_height, LABEL_PADDING};
use coco_doubt::{OutOfDomain, Theta};
use coco_eval::landscape_output::axes;
use image::{Rgb, RgbImage};
use std::path::Path;

#[test]
fn every_density_panel_is_labelled_with_its_speed_and_heading() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let output = std::env::temp_dir().join(format!("coco-doubt-panels-{}.png", std::process::id()));
    let (speeds, headings) = (vec![0.2, 1.0], vec![0.0, 1.5]);
    let panel = 40;
    run_show(&ShowOptions {
        model: root.join("examples/testbed/doubt/doubt.safetensors"),
        theta: Theta::parse("controller=tuning_0").unwrap(),
        speeds: speeds.clone(),
        headings: headings.clone(),
        extent: 1.0,
        panel_pixels: panel,
        output: output.clone(),
        out_of_domain: OutOfDomain::Error,
    })
    .unwrap();
    let image = image::open(&output).unwrap().to_rgb8();
    let _ = std::fs::remove_file(&output);

    // The layout of plot.rs: a 4-pixel gap, columns as wide as the widest label and its padding (wider
    // than 40 pixels here), each panel under a band of two label lines.
    let label = |speed: f64, heading: f64| {
        [
            format!("velocity {speed:.2}"),
            format!("heading {heading:.2}"),
        ]
    };
    let column_width = speeds
        .iter()
        .flat_map(|speed| {
            headings
                .iter()
                .flat_map(move |heading| label(*speed, *heading))
        })
        .map(|line| axes::text_width(&line) as usize + LABEL_PADDING)
        .max()
        .unwrap()
        .max(panel);
    let (gap, band) = (4, label_band_height(2));
    assert_eq!(image.width() as usize, 2 * column_width + 3 * gap);
    assert_eq!(image.height() as usize, 2 * (band + panel) + 3 * gap);
    let mut bands = Vec::new();
    for (row, speed) in speeds.iter().enumerate() {
        for (col, heading) in headings.iter().enumerate() {
            let (left, top) = (
                gap + col * (column_width + gap),
                gap + row * (band + panel + gap),
            );
            let mut expected =
                RgbImage::from_pixel(column_width as u32, band as u32, Rgb([255; 3]));
            for (line_idx, line) in label(*speed, *heading).iter().enumerate() {
                axes::write(
                    &mut expected,
                    0,
                    label_band_height(line_idx) as u32,
                    line,
                    Rgb([0; 3]),
                );
            }
            let drawn = image::imageops::crop_imm(
                &image,
                left as u32,
                top as u32,
                column_width as u32,
                band as u32,
            )
            .to_image();
            assert_eq!(
                drawn, expected,
                "the label of the panel at speed {speed}, heading {heading}"
            );
            assert!(drawn.pixels().any(|pixel| *pixel == Rgb([0; 3])));
            bands.push(drawn);
        }
    }
    // Four contexts, four different labels.
    for (a, first) in bands.iter().enumerate() {
        for second in &bands[a + 1..] {
            assert_ne!(first, second);
        }
    }
}
