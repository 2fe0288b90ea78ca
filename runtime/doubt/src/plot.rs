//! PNG pictures of doubt models: the density for a grid of speeds (rows) and headings (columns), as the
//! paper's figure draws it, and the loss curve of a training run.
//!
//! Each density panel shows δ(e | θ) over errors e in `[-extent, extent]²` (x east to the right, y north
//! up, e = target - estimate), normalised to its own maximum so the shape shows at every speed, with a
//! perceptually ordered dark-blue-to-yellow colour ramp and a grey cross at e = 0. The loss curve plots the
//! mean log-likelihood per epoch, training in blue and validation in orange, on a light grid (no text: the
//! command prints the numbers). Both are encoded in memory and written atomically.

use crate::error::{write_atomically, DoubtError};
use crate::model::DoubtModel;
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

/// Draws one panel per context (`contexts[row][col]`), each `panel` pixels square, and writes the PNG.
pub fn density_grid_png(
    path: &Path,
    model: &dyn DoubtModel,
    contexts: &[Vec<Vec<f64>>],
    extent: f64,
    panel: usize,
) -> Result<(), DoubtError> {
    let n_rows = contexts.len();
    let n_cols = contexts.iter().map(Vec::len).max().unwrap_or(0);
    if n_rows == 0 || n_cols == 0 || panel < 8 || extent.is_nan() || extent <= 0.0 {
        return Err(DoubtError::Usage(
            "nothing to draw: give speeds, headings and a positive extent".to_string(),
        ));
    }
    let gap = 4;
    let width = n_cols * panel + (n_cols + 1) * gap;
    let height = n_rows * panel + (n_rows + 1) * gap;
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
    for (row, row_contexts) in contexts.iter().enumerate() {
        for (col, context) in row_contexts.iter().enumerate() {
            let densities: Vec<f64> = model
                .log_prob(&errors, context)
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
            let left = gap + col * (panel + gap);
            let top = gap + row * (panel + gap);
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

/// The loss curve: mean log-likelihood per epoch, training blue, validation orange.
pub fn loss_curve_png(path: &Path, train: &[f64], validation: &[f64]) -> Result<(), DoubtError> {
    let (width, height, margin) = (640usize, 400usize, 30usize);
    let mut image = RgbImage::from_pixel(width as u32, height as u32, Rgb([255, 255, 255]));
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
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let to_pixel = |epoch: usize, value: f64| -> (f64, f64) {
        let x = margin as f64 + epoch as f64 / (epochs - 1) as f64 * (width - 2 * margin) as f64;
        let y = (height - margin) as f64 - (value - lo) / (hi - lo) * (height - 2 * margin) as f64;
        (x, y)
    };
    for line in 0..=4 {
        let y = margin + line * (height - 2 * margin) / 4;
        for x in margin..width - margin {
            image.put_pixel(x as u32, y as u32, Rgb([225, 225, 225]));
        }
    }
    for y in margin..=height - margin {
        image.put_pixel(margin as u32, y as u32, Rgb([120, 120, 120]));
    }
    for x in margin..=width - margin {
        image.put_pixel(x as u32, (height - margin) as u32, Rgb([120, 120, 120]));
    }
    let mut draw = |values: &[f64], colour: Rgb<u8>| {
        for epoch in 1..values.len() {
            let (a, b) = (values[epoch - 1], values[epoch]);
            if !(a.is_finite() && b.is_finite()) {
                continue;
            }
            let (x0, y0) = to_pixel(epoch - 1, a);
            let (x1, y1) = to_pixel(epoch, b);
            let steps = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
            for step in 0..=steps {
                let t = step as f64 / steps as f64;
                let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
                for (dx, dy) in [(0, 0), (1, 0), (0, 1)] {
                    let (px, py) = (x.round() as i64 + dx, y.round() as i64 + dy);
                    if px >= 0 && py >= 0 && (px as usize) < width && (py as usize) < height {
                        image.put_pixel(px as u32, py as u32, colour);
                    }
                }
            }
        }
    };
    draw(train, Rgb([31, 119, 180]));
    draw(validation, Rgb([255, 127, 14]));
    save_png(path, &image)
}
