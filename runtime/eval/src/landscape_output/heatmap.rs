//! The PNG heat map: a picture of a landscape that a person can read without the manual.
//!
//! Layout (north up), from the top: the title (from `LandscapeMeta::title`, triple size) and the query;
//! below them the map with axis ticks in metres on its western and southern edges (`axes.rs`), and to
//! its right a legend column with the label "P(compliant)", a vertical colour bar with five ticks over the
//! style's range (0, 0.25, 0.5, 0.75 and 1 by default), a "no data" swatch when some cell has no value,
//! one line per overlay tag in its outline colour, and a north arrow; under the map's x labels a scale
//! bar, then (below the legend column too) a caption with the cell count, the cell size (three
//! significant digits) and the extent in metres. Text is the 5x7 font at double size, readable on a screen and in print. The colours come
//! from a [`PictureStyle`]: the colour map and the value range it spans.
//!
//! The map keeps the metric aspect ratio of the grid's rectangle; its longer side has as many pixels as
//! the grid has cells along it, clamped to 512..=1024, so small grids are enlarged and huge grids
//! sampled. Each map pixel shows the cell under its centre (nearest sampling, no smoothing, so a cell
//! boundary stays sharp). Map features are drawn on top as 2-pixel outlines clipped to the map, each tag
//! in its own colour (tags get the colours in sorted order, so the same map draws the same way every
//! time); a ring of a single point becomes a square marker.

use super::axes;
use super::canvas::{self, Rect};
use super::colour_map::{self, PictureStyle, TAG_COLOURS};
use super::font;
use super::legend;
use super::{LandscapeMeta, Overlay};
use crate::grid::Grid;
use image::{Rgb, RgbImage};
use std::collections::BTreeMap;

const BACKGROUND: Rgb<u8> = Rgb([255, 255, 255]);
pub(super) const INK: Rgb<u8> = Rgb([25, 25, 25]);
pub(super) const FRAME: Rgb<u8> = Rgb([90, 90, 90]);

pub(super) const MARGIN: u32 = 16;
const MAP_MIN_LONG_SIDE: u32 = 512;
const MAP_MAX_LONG_SIDE: u32 = 1024;
const LEGEND_GAP: u32 = 32;
const LEGEND_MIN_WIDTH: u32 = 190;
const LEGEND_MAX_WIDTH: u32 = 360;
pub(super) const BAR_WIDTH: u32 = 24;
const BAR_HEIGHT: u32 = 240;
/// The scale of all text but the title (font pixels to image pixels), and of the title.
pub(super) const TEXT_SCALE: u32 = 2;
const TITLE_SCALE: u32 = 3;
pub(super) const LINE_HEIGHT: u32 = font::GLYPH_HEIGHT * TEXT_SCALE + 8;
const CAPTION_GAP: u32 = 10;
const OUTLINE_THICKNESS: i64 = 2;
const MARKER_SIZE: i64 = 5;

/// The label above the colour bar.
pub(super) const LEGEND_LABEL: &str = "P(compliant)";

/// Where everything goes, in image pixels.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Layout {
    pub width: u32,
    pub height: u32,
    pub map: Rect,
    pub bar: Rect,
    /// Top-left corner of the "P(compliant)" label.
    pub label: (u32, u32),
    /// Top-left corners of the scale bar and of the caption line.
    pub scale_bar: (u32, u32),
    pub caption: (u32, u32),
    /// Tags in legend order with their colours.
    pub tags: Vec<(String, Rgb<u8>)>,
}

/// Each distinct tag with its colour, in sorted order (colours repeat after `TAG_COLOURS.len()` tags).
fn tag_colours(overlay: &Overlay) -> BTreeMap<String, Rgb<u8>> {
    let mut tags: BTreeMap<String, Rgb<u8>> = overlay
        .shapes
        .iter()
        .map(|shape| (shape.tag.clone(), BACKGROUND))
        .collect();
    for (index, (tag, colour)) in tags.iter_mut().enumerate() {
        *colour = colour_map::named(tag).unwrap_or(TAG_COLOURS[index % TAG_COLOURS.len()]);
    }
    tags
}

/// The map's pixel size: the metric aspect ratio, with the longer side sized by the cell count.
fn map_size(grid: &Grid) -> (u32, u32) {
    let metric_width = grid.x_max - grid.x_min;
    let metric_height = grid.y_max - grid.y_min;
    let cells_along_long_side = if metric_width >= metric_height {
        grid.n_x
    } else {
        grid.n_y
    };
    let long_side = u32::try_from(cells_along_long_side)
        .unwrap_or(MAP_MAX_LONG_SIDE)
        .clamp(MAP_MIN_LONG_SIDE, MAP_MAX_LONG_SIDE);
    let short = |ratio: f64| ((f64::from(long_side) * ratio).round() as u32).max(1);
    if metric_width >= metric_height {
        (long_side, short(metric_height / metric_width))
    } else {
        (short(metric_width / metric_height), long_side)
    }
}

pub(super) fn layout(grid: &Grid, overlay: &Overlay, any_no_data: bool) -> Layout {
    let (map_width, map_height) = map_size(grid);
    let tags: Vec<(String, Rgb<u8>)> = tag_colours(overlay).into_iter().collect();
    let longest_tag = tags
        .iter()
        .map(|(tag, _)| font::text_width(tag, TEXT_SCALE) + BAR_WIDTH + 8)
        .max()
        .unwrap_or(0);
    let legend_width = LEGEND_MIN_WIDTH.max(longest_tag).min(LEGEND_MAX_WIDTH);
    // Title, gap, query line, gap.
    let content_top =
        MARGIN + font::GLYPH_HEIGHT * TITLE_SCALE + 8 + font::GLYPH_HEIGHT * TEXT_SCALE + 16;
    // The y tick labels and ticks go left of the map.
    let axis_width =
        axes::y_label_width(grid.y_min, grid.y_max) + axes::TICK_GAP + axes::TICK_LENGTH;
    let map = Rect {
        x: MARGIN + axis_width,
        y: content_top,
        width: map_width,
        height: map_height,
    };
    let legend_x = map.right() + LEGEND_GAP;
    let label = (legend_x, content_top);
    let bar = Rect {
        x: legend_x,
        y: content_top + LINE_HEIGHT,
        width: BAR_WIDTH,
        height: BAR_HEIGHT,
    };
    let n_legend_lines = u32::from(any_no_data) + tags.len() as u32;
    // Bar, gap, swatch and tag lines, north arrow.
    let legend_height = LINE_HEIGHT + BAR_HEIGHT + 16 + n_legend_lines * LINE_HEIGHT + 60;
    // Under the map: the x tick labels, the scale bar, the caption.
    let scale_bar = (map.x, map.bottom() + axes::x_axis_height() + CAPTION_GAP);
    // The caption spans the image's width, so it goes below the legend column too.
    let caption_y = (scale_bar.1 + axes::scale_bar_height()).max(content_top + legend_height);
    let caption = (MARGIN, caption_y + CAPTION_GAP);
    let content_height = caption.1 + font::GLYPH_HEIGHT * TEXT_SCALE - content_top;
    Layout {
        width: legend_x + legend_width + MARGIN,
        height: content_top + content_height + MARGIN,
        map,
        bar,
        label,
        scale_bar,
        caption,
        tags,
    }
}

/// Renders the heat map. `values` has one entry per grid cell in the grid's order.
pub(super) fn render_heatmap(
    grid: &Grid,
    values: &[f64],
    overlay: &Overlay,
    meta: &LandscapeMeta,
    style: &PictureStyle,
) -> RgbImage {
    let any_no_data = values.iter().any(|value| value.is_nan());
    let layout = layout(grid, overlay, any_no_data);
    let mut image = RgbImage::from_pixel(layout.width, layout.height, BACKGROUND);
    draw_header(&mut image, &layout, meta);
    draw_cells(&mut image, &layout.map, grid, values, style);
    draw_overlay(&mut image, &layout, grid, overlay);
    canvas::frame_rect(&mut image, &layout.map, FRAME);
    axes::draw_axes(&mut image, &layout.map, grid.bbox());
    let (bar_x, bar_y) = layout.scale_bar;
    axes::draw_scale_bar(
        &mut image,
        bar_x,
        bar_y,
        grid.x_max - grid.x_min,
        layout.map.width,
    );
    legend::draw_legend(&mut image, &layout, any_no_data, style);
    draw_caption(&mut image, &layout, grid);
    image
}

/// Encodes a rendered heat map as PNG bytes.
pub(super) fn encode_png(image: &RgbImage) -> Result<Vec<u8>, image::ImageError> {
    let mut encoded = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut encoded);
    image::ImageEncoder::write_image(
        encoder,
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(encoded)
}

fn draw_header(image: &mut RgbImage, layout: &Layout, meta: &LandscapeMeta) {
    let text_width = layout.width.saturating_sub(2 * MARGIN);
    let title = if meta.title.is_empty() {
        "landscape"
    } else {
        meta.title.as_str()
    };
    let title = canvas::fit_text(title, TITLE_SCALE, text_width);
    canvas::text(image, MARGIN, MARGIN, &title, TITLE_SCALE, INK);
    if !meta.query.is_empty() {
        let query = canvas::fit_text(&format!("query: {}", meta.query), TEXT_SCALE, text_width);
        let y = MARGIN + font::GLYPH_HEIGHT * TITLE_SCALE + 8;
        canvas::text(image, MARGIN, y, &query, TEXT_SCALE, INK);
    }
}

/// Fills the map: each pixel takes the colour of the cell under its centre; image row 0 is north.
fn draw_cells(image: &mut RgbImage, map: &Rect, grid: &Grid, values: &[f64], style: &PictureStyle) {
    let clip = canvas::full(image);
    let columns: Vec<usize> = (0..map.width)
        .map(|px| sample_index(px, map.width, grid.n_x))
        .collect();
    for py in 0..map.height {
        let row_from_top = sample_index(py, map.height, grid.n_y);
        let iy = grid.n_y.saturating_sub(1) - row_from_top.min(grid.n_y.saturating_sub(1));
        for (px, ix) in columns.iter().enumerate() {
            let value = values.get(iy * grid.n_x + ix).copied().unwrap_or(f64::NAN);
            canvas::put(
                image,
                &clip,
                i64::from(map.x) + px as i64,
                i64::from(map.y + py),
                style.colour(value),
            );
        }
    }
}

/// The cell (0..n) under the centre of pixel `pixel` of `n_pixels` spanning `n` cells.
fn sample_index(pixel: u32, n_pixels: u32, n: usize) -> usize {
    let position = (f64::from(pixel) + 0.5) / f64::from(n_pixels.max(1)) * n as f64;
    (position as usize).min(n.saturating_sub(1))
}

fn draw_overlay(image: &mut RgbImage, layout: &Layout, grid: &Grid, overlay: &Overlay) {
    let map = &layout.map;
    let scale_x = f64::from(map.width) / (grid.x_max - grid.x_min);
    let scale_y = f64::from(map.height) / (grid.y_max - grid.y_min);
    // Continuous pixel coordinates shifted by half a pixel, so rounding picks the containing pixel.
    let to_pixel = |point: &[f64; 2]| {
        [
            f64::from(map.x) + (point[0] - grid.x_min) * scale_x - 0.5,
            f64::from(map.y) + (grid.y_max - point[1]) * scale_y - 0.5,
        ]
    };
    let colours: BTreeMap<&str, Rgb<u8>> = layout
        .tags
        .iter()
        .map(|(tag, colour)| (tag.as_str(), *colour))
        .collect();
    for shape in &overlay.shapes {
        let colour = colours
            .get(shape.tag.as_str())
            .copied()
            .unwrap_or(TAG_COLOURS[0]);
        for ring in &shape.rings {
            let pixels: Vec<[f64; 2]> = ring.iter().map(to_pixel).collect();
            if let [single] = pixels.as_slice() {
                // The containment test also keeps huge coordinates from overflowing the marker's maths.
                let [x, y] = [single[0].round() as i64, single[1].round() as i64];
                if single.iter().all(|value| value.is_finite()) && map.contains(x, y) {
                    canvas::stamp(image, map, x, y, MARKER_SIZE, colour);
                }
                continue;
            }
            for pair in pixels.windows(2) {
                canvas::line(image, map, pair[0], pair[1], OUTLINE_THICKNESS, colour);
            }
            if shape.closed && pixels.len() > 2 {
                if let (Some(last), Some(first)) = (pixels.last(), pixels.first()) {
                    canvas::line(image, map, *last, *first, OUTLINE_THICKNESS, colour);
                }
            }
        }
    }
}

fn draw_caption(image: &mut RgbImage, layout: &Layout, grid: &Grid) {
    let caption = caption_line(grid);
    let caption = canvas::fit_text(
        &caption,
        TEXT_SCALE,
        layout.width.saturating_sub(2 * MARGIN),
    );
    let (x, y) = layout.caption;
    canvas::text(image, x, y, &caption, TEXT_SCALE, INK);
}

/// The caption: the cells first (when the line is too long for the image, the extent, also on the axes,
/// is cut), the cell size to three significant digits and the extent to a hundredth of a cell at least
/// two decimals, so a fine grid reads neither "0 x 0 m" nor "x 0 to 0 m".
fn caption_line(grid: &Grid) -> String {
    let cell = grid.cell_width().min(grid.cell_height());
    let decimals = if cell.is_finite() && cell > 0.0 {
        (2.0 - cell.log10().floor()).clamp(2.0, 12.0) as usize
    } else {
        2
    };
    format!(
        "{}, x {} to {} m, y {} to {} m",
        caption_text(grid),
        short_number(grid.x_min, decimals),
        short_number(grid.x_max, decimals),
        short_number(grid.y_min, decimals),
        short_number(grid.y_max, decimals),
    )
}

/// The caption's cells part: count and size.
fn caption_text(grid: &Grid) -> String {
    format!(
        "{}x{} cells of {} x {} m",
        grid.n_x,
        grid.n_y,
        axes::significant(grid.cell_width(), 3),
        axes::significant(grid.cell_height(), 3)
    )
}

/// A number with at most `decimals` decimals and no trailing zeros ("12.5", "3", "-0.25").
fn short_number(value: f64, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    let trimmed = text.trim_end_matches('0').trim_end_matches('.');
    if trimmed == "-0" {
        "0".to_string()
    } else {
        trimmed.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::landscape_output::OverlayShape;

    type TestResult = Result<(), Box<dyn std::error::Error>>;

    fn meta() -> LandscapeMeta {
        LandscapeMeta {
            title: "warehouse.coco".to_string(),
            query: "compliant(X)".to_string(),
        }
    }

    /// Renders, encodes and decodes again, as a reader of the file would see it.
    fn render_decoded(
        grid: &Grid,
        values: &[f64],
        overlay: &Overlay,
    ) -> Result<RgbImage, Box<dyn std::error::Error>> {
        let bytes = encode_png(&render_heatmap(
            grid,
            values,
            overlay,
            &meta(),
            &PictureStyle::default(),
        ))?;
        let decoded = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)?;
        Ok(decoded.to_rgb8())
    }

    fn has_ink(image: &RgbImage, area: &Rect) -> bool {
        (area.y..area.bottom())
            .any(|y| (area.x..area.right()).any(|x| image.get_pixel_checked(x, y) == Some(&INK)))
    }

    #[test]
    fn p_one_and_p_zero_cells_get_their_colours_where_expected() -> TestResult {
        // Two cells side by side: west p = 0, east p = 1.
        let grid = Grid::new([0.0, 0.0, 20.0, 10.0], 2, 1)?;
        let image = render_decoded(&grid, &[0.0, 1.0], &Overlay::default())?;
        let layout = layout(&grid, &Overlay::default(), false);
        assert_eq!(image.dimensions(), (layout.width, layout.height));
        assert_eq!((layout.map.width, layout.map.height), (512, 256));
        let map = layout.map;
        let middle_y = map.y + map.height / 2;
        let west = *image.get_pixel(map.x + map.width / 4, middle_y);
        let east = *image.get_pixel(map.x + 3 * map.width / 4, middle_y);
        assert_eq!(west, colour_map::colour(0.0));
        assert_eq!(east, colour_map::colour(1.0));
        assert_ne!(west, east);
        // The boundary between the cells is sharp and in the middle.
        assert_eq!(*image.get_pixel(map.x + map.width / 2 - 1, middle_y), west);
        assert_eq!(*image.get_pixel(map.x + map.width / 2, middle_y), east);
        Ok(())
    }

    #[test]
    fn north_is_up() -> TestResult {
        // One column of two cells: row 0 (south) p = 0, row 1 (north) p = 1.
        let grid = Grid::new([0.0, 0.0, 10.0, 20.0], 1, 2)?;
        let image = render_decoded(&grid, &[0.0, 1.0], &Overlay::default())?;
        let map = layout(&grid, &Overlay::default(), false).map;
        let centre_x = map.x + map.width / 2;
        assert_eq!(
            *image.get_pixel(centre_x, map.y + 2),
            colour_map::colour(1.0)
        );
        assert_eq!(
            *image.get_pixel(centre_x, map.bottom() - 3),
            colour_map::colour(0.0)
        );
        Ok(())
    }

    #[test]
    fn legend_has_the_colour_bar_its_ticks_and_the_label() -> TestResult {
        let grid = Grid::new([0.0, 0.0, 30.0, 30.0], 3, 3)?;
        let image = render_decoded(&grid, &[0.5; 9], &Overlay::default())?;
        let layout = layout(&grid, &Overlay::default(), false);
        let bar = layout.bar;
        // The legend lies to the right of the map, inside the image.
        assert!(bar.x > layout.map.right() && bar.right() < layout.width);
        let bar_x = bar.x + bar.width / 2;
        assert_eq!(*image.get_pixel(bar_x, bar.y), colour_map::colour(1.0));
        assert_eq!(
            *image.get_pixel(bar_x, bar.bottom() - 1),
            colour_map::colour(0.0)
        );
        let middle_row = bar.height / 2;
        let middle_value = 1.0 - f64::from(middle_row) / f64::from(bar.height - 1);
        assert_eq!(
            *image.get_pixel(bar_x, bar.y + middle_row),
            colour_map::colour(middle_value)
        );
        let (label_x, label_y) = layout.label;
        let label_area = Rect {
            x: label_x,
            y: label_y,
            width: font::text_width(LEGEND_LABEL, TEXT_SCALE),
            height: font::GLYPH_HEIGHT * TEXT_SCALE,
        };
        assert!(has_ink(&image, &label_area), "no label text");
        // Tick labels sit right of the bar at the top (1) and bottom (0).
        for tick_y in [bar.y, bar.bottom() - 1] {
            let area = Rect {
                x: bar.right() + 8,
                y: tick_y.saturating_sub(8),
                width: 60,
                height: 18,
            };
            assert!(has_ink(&image, &area), "no tick label near y = {tick_y}");
        }
        // The caption under the map.
        let caption_area = Rect {
            x: layout.caption.0,
            y: layout.caption.1,
            width: 100,
            height: font::GLYPH_HEIGHT * TEXT_SCALE,
        };
        assert!(has_ink(&image, &caption_area), "no caption");
        assert!(caption_area.bottom() <= layout.height);
        // Title text at the top left.
        let title_area = Rect {
            x: MARGIN,
            y: MARGIN,
            width: 100,
            height: 14,
        };
        assert!(has_ink(&image, &title_area), "no title");
        Ok(())
    }

    #[test]
    fn no_data_is_grey_and_explained() -> TestResult {
        let grid = Grid::new([0.0, 0.0, 20.0, 10.0], 2, 1)?;
        let image = render_decoded(&grid, &[f64::NAN, 1.0], &Overlay::default())?;
        let layout = layout(&grid, &Overlay::default(), true);
        let map = layout.map;
        assert_eq!(
            *image.get_pixel(map.x + 10, map.y + 10),
            colour_map::NO_DATA
        );
        let swatch_y = layout.bar.bottom() + 16 + 4;
        assert_eq!(
            *image.get_pixel(layout.bar.x + 5, swatch_y),
            colour_map::NO_DATA
        );
        Ok(())
    }

    #[test]
    fn overlay_outlines_use_their_tag_colour_and_stay_on_the_map() -> TestResult {
        let grid = Grid::new([0.0, 0.0, 100.0, 100.0], 10, 10)?;
        let square = vec![[20.0, 20.0], [60.0, 20.0], [60.0, 60.0], [20.0, 60.0]];
        let overlay = Overlay {
            shapes: vec![
                OverlayShape {
                    tag: "wall".into(),
                    rings: vec![square],
                    closed: true,
                },
                // A road running far off the map on both sides.
                OverlayShape {
                    tag: "road".into(),
                    rings: vec![vec![[-500.0, 90.0], [600.0, 90.0]]],
                    closed: false,
                },
                OverlayShape {
                    tag: "hydrant".into(),
                    rings: vec![vec![[80.0, 30.0]]],
                    closed: false,
                },
            ],
        };
        let image = render_decoded(&grid, &[0.5; 100], &overlay)?;
        let layout = layout(&grid, &overlay, false);
        let colour_of = |tag: &str| {
            layout
                .tags
                .iter()
                .find(|(name, _)| name == tag)
                .map(|(_, colour)| *colour)
        };
        // Sorted tags: hydrant, road, wall.
        assert_eq!(
            layout
                .tags
                .iter()
                .map(|(tag, _)| tag.as_str())
                .collect::<Vec<_>>(),
            ["hydrant", "road", "wall"]
        );
        let map = layout.map;
        let pixel_of = |x: f64, y: f64| {
            (
                map.x + (x / 100.0 * f64::from(map.width)) as u32,
                map.y + ((100.0 - y) / 100.0 * f64::from(map.height)) as u32,
            )
        };
        let (x, y) = pixel_of(40.0, 20.0);
        assert_eq!(
            Some(*image.get_pixel(x, y)),
            colour_of("wall"),
            "bottom edge of the square"
        );
        let (x, y) = pixel_of(20.0, 40.0);
        assert_eq!(
            Some(*image.get_pixel(x, y)),
            colour_of("wall"),
            "closing edge of the square"
        );
        let (x, y) = pixel_of(40.0, 40.0);
        assert_eq!(
            *image.get_pixel(x, y),
            colour_map::colour(0.5),
            "inside the square"
        );
        let (x, y) = pixel_of(50.0, 90.0);
        assert_eq!(Some(*image.get_pixel(x, y)), colour_of("road"));
        let (x, y) = pixel_of(80.0, 30.0);
        assert_eq!(Some(*image.get_pixel(x, y)), colour_of("hydrant"));
        // The road is clipped at the map's frame: the margin left of the map stays background.
        assert_eq!(*image.get_pixel(map.x - 4, y), BACKGROUND);
        Ok(())
    }

    #[test]
    fn rendering_is_deterministic_and_sizes_follow_the_grid() -> TestResult {
        let grid = Grid::new([0.0, 0.0, 3000.0, 1000.0], 2000, 3)?;
        let values: Vec<f64> = (0..6000).map(|idx| f64::from(idx % 7) / 6.0).collect();
        let style = PictureStyle::default();
        let first = encode_png(&render_heatmap(
            &grid,
            &values,
            &Overlay::default(),
            &meta(),
            &style,
        ))?;
        let second = encode_png(&render_heatmap(
            &grid,
            &values,
            &Overlay::default(),
            &meta(),
            &style,
        ))?;
        assert_eq!(first, second);
        let map = layout(&grid, &Overlay::default(), false).map;
        assert_eq!((map.width, map.height), (1024, 341));
        Ok(())
    }

    /// A fine grid's caption gives its cell size with significant digits, and the map has metre
    /// ticks on both axes and a scale bar under it.
    #[test]
    fn fine_grids_read_their_cell_size_and_the_axes_are_drawn() -> TestResult {
        let grid = Grid::new([0.0, 0.0, 3.67, 2.94], 300, 240)?;
        assert_eq!(caption_text(&grid), "300x240 cells of 0.0122 x 0.0123 m");
        assert_eq!(
            caption_line(&grid),
            "300x240 cells of 0.0122 x 0.0123 m, x 0 to 3.67 m, y 0 to 2.94 m"
        );
        // A map of millimetres: the extent keeps the digits the cells need.
        let tiny = Grid::new([0.0, 0.0, 0.004, 0.003], 40, 30)?;
        assert_eq!(
            caption_line(&tiny),
            "40x30 cells of 0.0001 x 0.0001 m, x 0 to 0.004 m, y 0 to 0.003 m"
        );
        // Ordinary cells keep two decimals.
        let city = Grid::new([-12.3456, 0.0, 987.654, 500.0], 100, 50)?;
        assert_eq!(
            caption_line(&city),
            "100x50 cells of 10 x 10 m, x -12.35 to 987.65 m, y 0 to 500 m"
        );
        let values = vec![0.5; grid.n_cells()];
        let image = render_decoded(&grid, &values, &Overlay::default())?;
        let layout = layout(&grid, &Overlay::default(), false);
        let map = layout.map;
        // A tick mark under the western edge (x = 0) and left of the southern edge (y = 0).
        assert_eq!(*image.get_pixel(map.x, map.bottom() + 2), INK);
        assert_eq!(*image.get_pixel(map.x - 3, map.bottom() - 1), INK);
        // Tick labels under the map and left of it.
        let x_labels = Rect {
            x: map.x,
            y: map.bottom() + axes::TICK_LENGTH,
            width: map.width,
            height: axes::x_axis_height() - axes::TICK_LENGTH,
        };
        assert!(has_ink(&image, &x_labels), "no x tick labels");
        let y_labels = Rect {
            x: MARGIN,
            y: map.y,
            width: map.x - MARGIN - axes::TICK_LENGTH,
            height: map.height,
        };
        assert!(has_ink(&image, &y_labels), "no y tick labels");
        // The scale bar: 0.5 m of a 3.67 m wide map.
        let (metres, pixels) = axes::scale_bar(3.67, map.width).ok_or("no scale bar")?;
        assert_eq!(metres, 0.5);
        let (bar_x, bar_y) = layout.scale_bar;
        let middle = bar_y + font::GLYPH_HEIGHT * TEXT_SCALE / 2;
        assert_eq!(*image.get_pixel(bar_x + pixels / 2, middle), INK);
        assert_eq!(*image.get_pixel(bar_x + pixels + 4, middle), BACKGROUND);
        Ok(())
    }

    #[test]
    fn a_style_changes_the_colours_and_the_legend_follows() -> TestResult {
        let grid = Grid::new([0.0, 0.0, 20.0, 10.0], 2, 1)?;
        let style = PictureStyle::new(colour_map::ColourMap::Greys, [0.5, 1.0])?;
        let image = render_heatmap(&grid, &[0.75, 1.0], &Overlay::default(), &meta(), &style);
        let layout = layout(&grid, &Overlay::default(), false);
        let map = layout.map;
        let middle_y = map.y + map.height / 2;
        assert_eq!(
            *image.get_pixel(map.x + map.width / 4, middle_y),
            style.colour(0.75)
        );
        assert_eq!(
            *image.get_pixel(map.x + map.width / 4, middle_y),
            image::Rgb([128, 128, 128])
        );
        assert_eq!(
            *image.get_pixel(map.x + 3 * map.width / 4, middle_y),
            image::Rgb([255, 255, 255])
        );
        // The bar's top is the range's high end and its bottom the low end.
        let bar = layout.bar;
        assert_eq!(
            *image.get_pixel(bar.x + 5, bar.y),
            image::Rgb([255, 255, 255])
        );
        assert_eq!(
            *image.get_pixel(bar.x + 5, bar.bottom() - 1),
            image::Rgb([0, 0, 0])
        );
        Ok(())
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short_number(12.5, 2), "12.5");
        assert_eq!(short_number(3.0, 2), "3");
        assert_eq!(short_number(-0.001, 2), "0");
        assert_eq!(short_number(1.0 / 3.0, 2), "0.33");
        assert_eq!(short_number(100.0, 2), "100");
        assert_eq!(short_number(0.004, 6), "0.004");
    }
}
