//! The legend column of the heat map: the label "P(compliant)", a vertical colour bar from the style's
//! high end (top) to its low end (bottom) with five ticks (0, 0.25, 0.5, 0.75 and 1 for the default
//! range, labelled with three significant digits), a "no data" swatch when some cell has no value,
//! one sample line per overlay tag in its outline colour with the tag's name, and a north arrow. The
//! positions come from `heatmap::Layout`, so the tests can find every part.

use super::axes;
use super::canvas::{self, Rect};
use super::colour_map::PictureStyle;
use super::font;
use super::heatmap::{
    Layout, BAR_WIDTH, FRAME, INK, LEGEND_LABEL, LINE_HEIGHT, MARGIN, TEXT_SCALE,
};
use image::RgbImage;

/// Draws the legend column described by `layout`.
pub(super) fn draw_legend(
    image: &mut RgbImage,
    layout: &Layout,
    any_no_data: bool,
    style: &PictureStyle,
) {
    let (label_x, label_y) = layout.label;
    canvas::text(image, label_x, label_y, LEGEND_LABEL, TEXT_SCALE, INK);
    let [low, high] = style.range;
    let bar = &layout.bar;
    let last_row = bar.height.saturating_sub(1).max(1);
    for row in 0..bar.height {
        let value = high - (high - low) * f64::from(row) / f64::from(last_row);
        let line = Rect {
            x: bar.x,
            y: bar.y + row,
            width: bar.width,
            height: 1,
        };
        canvas::fill_rect(image, &line, style.colour(value));
    }
    canvas::frame_rect(image, bar, FRAME);
    for fraction in [0.0, 0.25, 0.5, 0.75, 1.0] {
        let label = axes::significant(low + (high - low) * fraction, 3);
        let y = bar.y + ((1.0 - fraction) * f64::from(last_row)).round() as u32;
        let tick = Rect {
            x: bar.right() + 1,
            y,
            width: 4,
            height: 1,
        };
        canvas::fill_rect(image, &tick, INK);
        let text_y = y.saturating_sub(font::GLYPH_HEIGHT * TEXT_SCALE / 2);
        canvas::text(image, bar.right() + 8, text_y, &label, TEXT_SCALE, INK);
    }

    let mut y = bar.bottom() + 16;
    if any_no_data {
        let swatch = Rect {
            x: bar.x,
            y,
            width: BAR_WIDTH,
            height: font::GLYPH_HEIGHT * TEXT_SCALE,
        };
        canvas::fill_rect(image, &swatch, style.colour_map.no_data());
        canvas::frame_rect(image, &swatch, FRAME);
        canvas::text(image, bar.right() + 8, y, "no data", TEXT_SCALE, INK);
        y += LINE_HEIGHT;
    }
    let clip = canvas::full(image);
    for (tag, colour) in &layout.tags {
        let middle = f64::from(y + font::GLYPH_HEIGHT * TEXT_SCALE / 2);
        let from = [f64::from(bar.x), middle];
        let to = [f64::from(bar.right() - 1), middle];
        canvas::line(image, &clip, from, to, 3, *colour);
        let text = canvas::fit_text(
            tag,
            TEXT_SCALE,
            layout.width.saturating_sub(bar.right() + 8 + MARGIN),
        );
        canvas::text(image, bar.right() + 8, y, &text, TEXT_SCALE, INK);
        y += LINE_HEIGHT;
    }
    draw_north_arrow(image, bar.x + BAR_WIDTH / 2, y + 8);
}

/// An "N" above an upward arrow whose shaft starts at `top`.
fn draw_north_arrow(image: &mut RgbImage, centre_x: u32, top: u32) {
    let clip = canvas::full(image);
    let x = f64::from(centre_x);
    let shaft_top = f64::from(top + font::GLYPH_HEIGHT * TEXT_SCALE + 4);
    let shaft_bottom = shaft_top + 20.0;
    canvas::text(image, centre_x.saturating_sub(5), top, "N", TEXT_SCALE, INK);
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
