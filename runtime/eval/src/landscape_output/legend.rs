//! The legend column of the heat map: the label "P(compliant)", a vertical colour bar from 1 (top) to
//! 0 (bottom) with ticks at 0, 0.25, 0.5, 0.75 and 1, a "no data" swatch when some cell has no value,
//! one sample line per overlay tag in its outline colour with the tag's name, and a north arrow. The
//! positions come from `heatmap::Layout`, so the tests can find every part.

use super::canvas::{self, Rect};
use super::colour_map;
use super::font;
use super::heatmap::{Layout, BAR_WIDTH, FRAME, INK, LEGEND_LABEL, LINE_HEIGHT, MARGIN};
use image::RgbImage;

/// Draws the legend column described by `layout`.
pub(super) fn draw_legend(image: &mut RgbImage, layout: &Layout, any_no_data: bool) {
    let (label_x, label_y) = layout.label;
    canvas::text(image, label_x, label_y, LEGEND_LABEL, 1, INK);
    let bar = &layout.bar;
    let last_row = bar.height.saturating_sub(1).max(1);
    for row in 0..bar.height {
        let value = 1.0 - f64::from(row) / f64::from(last_row);
        let line = Rect {
            x: bar.x,
            y: bar.y + row,
            width: bar.width,
            height: 1,
        };
        canvas::fill_rect(image, &line, colour_map::colour(value));
    }
    canvas::frame_rect(image, bar, FRAME);
    for (value, label) in [
        (0.0, "0"),
        (0.25, "0.25"),
        (0.5, "0.5"),
        (0.75, "0.75"),
        (1.0, "1"),
    ] {
        let y = bar.y + ((1.0 - value) * f64::from(last_row)).round() as u32;
        let tick = Rect {
            x: bar.right() + 1,
            y,
            width: 4,
            height: 1,
        };
        canvas::fill_rect(image, &tick, INK);
        let text_y = y.saturating_sub(font::GLYPH_HEIGHT / 2);
        canvas::text(image, bar.right() + 8, text_y, label, 1, INK);
    }

    let mut y = bar.bottom() + 16;
    if any_no_data {
        let swatch = Rect {
            x: bar.x,
            y,
            width: BAR_WIDTH,
            height: 8,
        };
        canvas::fill_rect(image, &swatch, colour_map::NO_DATA);
        canvas::frame_rect(image, &swatch, FRAME);
        canvas::text(image, bar.right() + 8, y, "no data", 1, INK);
        y += LINE_HEIGHT;
    }
    let clip = canvas::full(image);
    for (tag, colour) in &layout.tags {
        let middle = f64::from(y + 3);
        let from = [f64::from(bar.x), middle];
        let to = [f64::from(bar.right() - 1), middle];
        canvas::line(image, &clip, from, to, 3, *colour);
        let text = canvas::fit_text(
            tag,
            1,
            layout.width.saturating_sub(bar.right() + 8 + MARGIN),
        );
        canvas::text(image, bar.right() + 8, y, &text, 1, INK);
        y += LINE_HEIGHT;
    }
    draw_north_arrow(image, bar.x + BAR_WIDTH / 2, y + 8);
}

/// An "N" above an upward arrow whose shaft starts at `top`.
fn draw_north_arrow(image: &mut RgbImage, centre_x: u32, top: u32) {
    let clip = canvas::full(image);
    let x = f64::from(centre_x);
    let shaft_top = f64::from(top + font::GLYPH_HEIGHT + 4);
    let shaft_bottom = shaft_top + 20.0;
    canvas::text(image, centre_x.saturating_sub(2), top, "N", 1, INK);
    canvas::line(image, &clip, [x, shaft_top], [x, shaft_bottom], 2, INK);
    canvas::line(
        image,
        &clip,
        [x, shaft_top],
        [x - 5.0, shaft_top + 6.0],
        2,
        INK,
    );
    canvas::line(
        image,
        &clip,
        [x, shaft_top],
        [x + 5.0, shaft_top + 6.0],
        2,
        INK,
    );
}
