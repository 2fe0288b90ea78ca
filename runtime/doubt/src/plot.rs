//! PNG pictures of doubt models: the density for a grid of speeds (rows) and headings (columns), as the
//! paper's figure draws it, and the loss curve of a training run.
//!
//! Each density panel shows δ(e | θ) over errors e in `[-extent, extent]²` (x east to the right, y north
//! up, e = target - estimate), normalised to its own maximum so the shape shows at every speed, with a
//! perceptually ordered dark-blue-to-yellow colour ramp and a grey cross at e = 0. Above each panel its
//! own label names the context it shows (e.g. `velocity 0.50` over `heading 0.79`), so a panel cut out
//! of the figure still says what it is. The loss curve plots the
//! mean log-likelihood per epoch, training in blue and validation in orange, with a title, a legend and
//! ticks on both axes (drawn with coco-eval's picture axes). Both are encoded in memory and written atomically.

use crate::error::{write_atomically, DoubtError};
use crate::model::DoubtModel;
use coco_eval::landscape_output::axes;
use coco_eval::landscape_output::canvas::{self, Rect};
use image::{Rgb, RgbImage};
use std::path::Path;

/// A dark-blue -> teal -> yellow ramp for t in [0, 1].
fn ramp(t: f64) -> Rgb<u8> {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let lower = (t.floor() as usize).min(STOPS.len() - 2);
    let fraction = t - lower as f64;
    let channel = |c: usize| {
        (STOPS[lower][c] * (1.0 - fraction) + STOPS[lower + 1][c] * fraction).round() as u8
    };
    Rgb([channel(0), channel(1), channel(2)])
}

fn save_png(path: &Path, image: &RgbImage) -> Result<(), DoubtError> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|error| DoubtError::Usage(format!("cannot encode {}: {error}", path.display())))?;
    write_atomically(path, &bytes)
}

/// One panel of the density figure: the model's context and the lines of its label (e.g.
/// `["velocity 0.50", "heading 0.79"]`), drawn above it.
#[derive(Clone, Debug, PartialEq)]
pub struct DensityPanel {
    pub context: Vec<f64>,
    pub label: Vec<String>,
}

/// The ink of panel labels.
const LABEL_INK: Rgb<u8> = Rgb([0, 0, 0]);

/// Pixels beside the widest label, so the labels of neighbouring panels never run together.
pub const LABEL_PADDING: usize = 12;

/// The height of a panel's label band for `n_lines` lines of text.
pub fn label_band_height(n_lines: usize) -> usize {
    n_lines * (axes::TEXT_HEIGHT as usize + 4)
}

/// Draws one panel per context (`panels[row][col]`), each `panel` pixels square under its label, and
/// writes the PNG.
pub fn density_grid_png(
    path: &Path,
    model: &dyn DoubtModel,
    panels: &[Vec<DensityPanel>],
    extent: f64,
    panel: usize,
) -> Result<(), DoubtError> {
    let n_rows = panels.len();
    let n_cols = panels.iter().map(Vec::len).max().unwrap_or(0);
    if n_rows == 0 || n_cols == 0 || panel < 8 || extent.is_nan() || extent <= 0.0 {
        return Err(DoubtError::Usage(
            "nothing to draw: give speeds, headings and a positive extent".to_string(),
        ));
    }
    let gap = 4;
    let n_label_lines = panels
        .iter()
        .flatten()
        .map(|cell| cell.label.len())
        .max()
        .unwrap_or(0);
    let band = label_band_height(n_label_lines);
    // A label wider than the panel widens every column (with padding), so no label is cut or touches
    // the next one.
    let column_width = panels
        .iter()
        .flatten()
        .flat_map(|cell| &cell.label)
        .map(|line| axes::text_width(line) as usize + LABEL_PADDING)
        .fold(panel, usize::max);
    let width = n_cols * column_width + (n_cols + 1) * gap;
    let height = n_rows * (band + panel) + (n_rows + 1) * gap;
    let mut image = RgbImage::from_pixel(width as u32, height as u32, Rgb([255, 255, 255]));
    let pixel_size = 2.0 * extent / panel as f64;
    let mut errors = Vec::with_capacity(panel * panel);
    for py in 0..panel {
        for px in 0..panel {
            // Image rows grow downwards; y north is up.
            errors.push([
                -extent + (px as f64 + 0.5) * pixel_size,
                extent - (py as f64 + 0.5) * pixel_size,
            ]);
        }
    }
    for (row, row_panels) in panels.iter().enumerate() {
        for (col, cell) in row_panels.iter().enumerate() {
            let column_left = gap + col * (column_width + gap);
            let band_top = gap + row * (band + panel + gap);
            for (line_idx, line) in cell.label.iter().enumerate() {
                axes::write(
                    &mut image,
                    column_left as u32,
                    (band_top + label_band_height(line_idx)) as u32,
                    line,
                    LABEL_INK,
                );
            }
            let densities: Vec<f64> = model
                .log_prob(&errors, &cell.context)
                .into_iter()
                .map(|log_density| {
                    if log_density.is_finite() {
                        log_density.exp()
                    } else {
                        0.0
                    }
                })
                .collect();
            let max = densities.iter().cloned().fold(0.0, f64::max).max(1e-300);
            let left = column_left + (column_width - panel) / 2;
            let top = band_top + band;
            for py in 0..panel {
                for px in 0..panel {
                    let colour = ramp(densities[py * panel + px] / max);
                    image.put_pixel((left + px) as u32, (top + py) as u32, colour);
                }
            }
            let centre = panel / 2;
            for t in 0..panel {
                if t % 4 < 2 {
                    image.put_pixel(
                        (left + t) as u32,
                        (top + centre) as u32,
                        Rgb([160, 160, 160]),
                    );
                    image.put_pixel(
                        (left + centre) as u32,
                        (top + t) as u32,
                        Rgb([160, 160, 160]),
                    );
                }
            }
        }
    }
    save_png(path, &image)
}

/// The loss curve: mean log-likelihood per epoch, training blue, validation orange, with a title, a
/// legend, and ticks on both axes (epochs along x, the log-likelihood up y; coco-eval's axes).
pub fn loss_curve_png(path: &Path, train: &[f64], validation: &[f64]) -> Result<(), DoubtError> {
    const INK: Rgb<u8> = Rgb([0, 0, 0]);
    const TRAIN: Rgb<u8> = Rgb([31, 119, 180]);
    const VALIDATION: Rgb<u8> = Rgb([255, 127, 14]);
    let (width, height) = (720u32, 440u32);
    let mut image = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    let finite: Vec<f64> = train
        .iter()
        .chain(validation)
        .copied()
        .filter(|value| value.is_finite())
        .collect();
    let lo = finite.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let epochs = train.len().max(validation.len()).max(2);
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 1.0, lo + 1.0)
    } else {
        (0.0, 1.0)
    };
    let line = axes::TEXT_HEIGHT + 6;
    let left = axes::y_label_width(lo, hi) + 16;
    let plot = Rect {
        x: left,
        y: 2 * line + 8,
        width: width - left - 16,
        height: height - 2 * line - 8 - axes::x_axis_height() - line - 8,
    };
    axes::write(&mut image, left, 4, "mean log-likelihood per epoch", INK);
    let mut legend_x = left;
    for (label, colour) in [("train", TRAIN), ("validation", VALIDATION)] {
        let swatch = Rect {
            x: legend_x,
            y: line + 4 + axes::TEXT_HEIGHT / 2 - 1,
            width: 18,
            height: 3,
        };
        canvas::fill_rect(&mut image, &swatch, colour);
        axes::write(&mut image, legend_x + 24, line + 4, label, INK);
        legend_x += 24 + axes::text_width(label) + 24;
    }
    let x_label = "epoch";
    axes::write(
        &mut image,
        plot.x + plot.width / 2 - axes::text_width(x_label) / 2,
        plot.bottom() + axes::x_axis_height() + 6,
        x_label,
        INK,
    );
    // Epochs are numbered from 1.
    let bbox = [1.0, lo, epochs as f64, hi];
    canvas::frame_rect(&mut image, &plot, Rgb([120, 120, 120]));
    axes::draw_axes(&mut image, &plot, bbox);
    let to_pixel = |epoch: usize, value: f64| -> (f64, f64) {
        let x = f64::from(plot.x) + epoch as f64 / (epochs - 1) as f64 * f64::from(plot.width - 1);
        let y =
            f64::from(plot.bottom() - 1) - (value - lo) / (hi - lo) * f64::from(plot.height - 1);
        (x, y)
    };
    let clip = plot;
    let mut draw = |values: &[f64], colour: Rgb<u8>| {
        for epoch in 1..values.len() {
            let (a, b) = (values[epoch - 1], values[epoch]);
            if !(a.is_finite() && b.is_finite()) {
                continue;
            }
            let (x0, y0) = to_pixel(epoch - 1, a);
            let (x1, y1) = to_pixel(epoch, b);
            canvas::line(&mut image, &clip, [x0, y0], [x1, y1], 2, colour);
        }
    };
    draw(train, TRAIN);
    draw(validation, VALIDATION);
    save_png(path, &image)
}
