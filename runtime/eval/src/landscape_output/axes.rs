//! The heat map's metric furniture: axis ticks in metres along the map's western and southern edges, a
//! scale bar under the map, and the number formats they and the caption share.
//!
//! Ticks fall on "nice" values: the step is the smallest of 1, 2 or 5 times a power of ten that gives at
//! most [`MAX_TICKS`] intervals over the axis's extent, and the ticks are the multiples of the step
//! inside the extent, so a 0..100 m axis has ticks at 0, 20, ..., 100 and a 3.2..3.7 m one at 3.2, 3.3,
//! ..., 3.7. Labels have as many decimals as the step needs and no more. The scale bar is the largest nice
//! length no longer than a quarter of the map's width, labelled in metres. Numbers in the caption (cell
//! sizes) keep three significant digits, so a fine grid reads "0.0125 m", not "0 m". Other pictures
//! with a plot area (the doubt crate's loss curve) draw their axes with the same functions.

use super::canvas::{self, Rect};
use super::font;
use super::heatmap::{INK, TEXT_SCALE};
use image::RgbImage;

/// The height of a line of axis text, in pixels.
pub const TEXT_HEIGHT: u32 = font::GLYPH_HEIGHT * TEXT_SCALE;

/// The width of `text` in the axes' font, in pixels.
pub fn text_width(text: &str) -> u32 {
    font::text_width(text, TEXT_SCALE)
}

/// Writes `text` in the axes' font with its top left corner at (x, y).
pub fn write(image: &mut RgbImage, x: u32, y: u32, text: &str, colour: image::Rgb<u8>) {
    canvas::text(image, x, y, text, TEXT_SCALE, colour);
}

/// At most this many intervals between ticks on an axis.
pub(super) const MAX_TICKS: f64 = 6.0;
/// Length of a tick mark, and the gap between a tick and its label, in pixels.
pub(super) const TICK_LENGTH: u32 = 6;
pub(super) const TICK_GAP: u32 = 4;
/// Height of the scale bar, in pixels.
const SCALE_BAR_HEIGHT: u32 = 6;

/// The smallest 1, 2 or 5 times a power of ten that is at least `raw` (for `raw > 0`).
fn nice_step_at_least(raw: f64) -> f64 {
    let power = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|factor| factor * power)
        .find(|step| *step >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * power)
}

/// The largest 1, 2 or 5 times a power of ten that is at most `limit` (for `limit > 0`).
fn nice_length_at_most(limit: f64) -> f64 {
    let power = 10f64.powf(limit.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|factor| factor * power)
        .find(|length| *length <= limit * (1.0 + 1e-9))
        .unwrap_or(power)
}

/// The tick values on `[low, high]` and their step; none for an empty or non-finite extent.
pub(super) fn ticks(low: f64, high: f64) -> (Vec<f64>, f64) {
    let extent = high - low;
    if !(extent.is_finite() && extent > 0.0) {
        return (Vec::new(), 0.0);
    }
    let step = nice_step_at_least(extent / MAX_TICKS);
    let first = (low / step - 1e-9).ceil() as i64;
    let last = (high / step + 1e-9).floor() as i64;
    let values = (first..=last).map(|k| k as f64 * step).collect();
    (values, step)
}

/// A tick label: as many decimals as `step` needs, `-0` shown as `0`.
pub(super) fn tick_label(value: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let text = format!("{value:.decimals$}");
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".to_string()
    } else {
        text
    }
}

/// `value` with `digits` significant digits, trailing zeros dropped ("0.0125", "333", "1500").
pub(super) fn significant(value: f64, digits: i32) -> String {
    if value == 0.0 || !value.is_finite() {
        return if value.is_finite() {
            "0".to_string()
        } else {
            value.to_string()
        };
    }
    let magnitude = value.abs().log10().floor() as i32;
    let decimals = (digits - 1 - magnitude).max(0) as usize;
    let text = format!("{value:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The widest y tick label of a grid's y extent, in pixels (the space left of the map).
pub fn y_label_width(y_min: f64, y_max: f64) -> u32 {
    let (values, step) = ticks(y_min, y_max);
    values
        .iter()
        .map(|value| font::text_width(&tick_label(*value, step), TEXT_SCALE))
        .max()
        .unwrap_or(0)
}

/// Height of the x tick labels under the map, with their ticks.
pub fn x_axis_height() -> u32 {
    TICK_LENGTH + TICK_GAP + font::GLYPH_HEIGHT * TEXT_SCALE
}

/// Height of the scale bar row with its label.
pub(super) fn scale_bar_height() -> u32 {
    font::GLYPH_HEIGHT * TEXT_SCALE
}

/// Draws the ticks and labels of both axes around `map`, which shows `[x_min, x_max] x [y_min, y_max]`.
pub fn draw_axes(image: &mut RgbImage, map: &Rect, bbox: [f64; 4]) {
    let [x_min, y_min, x_max, y_max] = bbox;
    let clip = canvas::full(image);
    let (x_ticks, x_step) = ticks(x_min, x_max);
    for value in x_ticks {
        let px = f64::from(map.x) + (value - x_min) / (x_max - x_min) * f64::from(map.width);
        let px = (px.round() as u32).min(map.right().saturating_sub(1));
        let tick = Rect {
            x: px,
            y: map.bottom(),
            width: 1,
            height: TICK_LENGTH,
        };
        canvas::fill_rect(image, &tick, INK);
        let label = tick_label(value, x_step);
        let half = font::text_width(&label, TEXT_SCALE) / 2;
        let label_x = px.saturating_sub(half);
        canvas::text(
            image,
            label_x,
            map.bottom() + TICK_LENGTH + TICK_GAP,
            &label,
            TEXT_SCALE,
            INK,
        );
    }
    let (y_ticks, y_step) = ticks(y_min, y_max);
    for value in y_ticks {
        let py = f64::from(map.y) + (y_max - value) / (y_max - y_min) * f64::from(map.height);
        let py = (py.round() as u32).min(map.bottom().saturating_sub(1));
        for dx in 1..=TICK_LENGTH {
            canvas::put(
                image,
                &clip,
                i64::from(map.x) - i64::from(dx),
                i64::from(py),
                INK,
            );
        }
        let label = tick_label(value, y_step);
        let width = font::text_width(&label, TEXT_SCALE);
        let label_x = map.x.saturating_sub(TICK_LENGTH + TICK_GAP + width);
        let label_y = py.saturating_sub(font::GLYPH_HEIGHT * TEXT_SCALE / 2);
        canvas::text(image, label_x, label_y, &label, TEXT_SCALE, INK);
    }
}

/// The scale bar's length in metres and pixels for a map `map_width` pixels wide showing `extent` m.
pub(super) fn scale_bar(extent: f64, map_width: u32) -> Option<(f64, u32)> {
    if !(extent.is_finite() && extent > 0.0) || map_width == 0 {
        return None;
    }
    let metres = nice_length_at_most(extent / 4.0);
    let pixels = (metres / extent * f64::from(map_width)).round() as u32;
    Some((metres, pixels.max(1)))
}

/// Draws the scale bar with its left end at `(x, y)`: a bar with end ticks, then "L m".
pub(super) fn draw_scale_bar(image: &mut RgbImage, x: u32, y: u32, extent: f64, map_width: u32) {
    let Some((metres, pixels)) = scale_bar(extent, map_width) else {
        return;
    };
    let middle = y + font::GLYPH_HEIGHT * TEXT_SCALE / 2;
    let bar = Rect {
        x,
        y: middle.saturating_sub(SCALE_BAR_HEIGHT / 2),
        width: pixels,
        height: SCALE_BAR_HEIGHT,
    };
    canvas::fill_rect(image, &bar, INK);
    for end in [x, x + pixels.saturating_sub(2)] {
        let tick = Rect {
            x: end,
            y,
            width: 2,
            height: font::GLYPH_HEIGHT * TEXT_SCALE,
        };
        canvas::fill_rect(image, &tick, INK);
    }
    let label = format!("{} m", significant(metres, 3));
    canvas::text(image, x + pixels + 8, y, &label, TEXT_SCALE, INK);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_fall_on_nice_values_inside_the_extent() {
        assert_eq!(
            ticks(0.0, 100.0),
            (vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0], 20.0)
        );
        let (values, step) = ticks(3.2, 3.7);
        assert_eq!(step, 0.1);
        let labels: Vec<String> = values.iter().map(|v| tick_label(*v, step)).collect();
        assert_eq!(labels, ["3.2", "3.3", "3.4", "3.5", "3.6", "3.7"]);
        let (values, step) = ticks(-197.3, 201.9);
        assert_eq!(step, 100.0);
        assert_eq!(values, [-100.0, 0.0, 100.0, 200.0]);
        assert_eq!(ticks(1.0, 1.0).0, Vec::<f64>::new());
        assert_eq!(tick_label(-0.0, 0.5), "0");
    }

    #[test]
    fn significant_digits_keep_fine_cells_readable() {
        assert_eq!(significant(0.0125, 3), "0.0125");
        assert_eq!(significant(0.001, 3), "0.001");
        assert_eq!(significant(1.0 / 3.0, 3), "0.333");
        assert_eq!(significant(333.33, 3), "333");
        assert_eq!(significant(1500.0, 3), "1500");
        assert_eq!(significant(12.5, 3), "12.5");
        assert_eq!(significant(0.0, 3), "0");
    }

    #[test]
    fn the_scale_bar_is_a_nice_length_of_at_most_a_quarter_of_the_map() {
        assert_eq!(scale_bar(394.0, 512), Some((50.0, 65)));
        assert_eq!(scale_bar(3.67, 600), Some((0.5, 82)));
        assert_eq!(scale_bar(0.0, 600), None);
    }
}
