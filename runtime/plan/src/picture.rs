//! Pictures of paths and tracks, drawn on the landscape heat map of `coco eval`
//! (`coco_eval::landscape_output::render_heatmap_picture`) with its public canvas primitives.
//!
//! A path picture is the heat map of one landscape with the map's features, each path drawn on top as a
//! 3-pixel line whose colour says the commanded speed of the segment (one colour per speed of the speed
//! set, slowest first: white, cyan, magenta, orange, ... on viridis), a square on the start and a
//! ring-like marker on the goal, and a strip under the picture with the speed legend. Simulated flights
//! of the path, when given, are drawn under it: grey tracks, orange for the flights that crashed, a red
//! dot at each crash. A validation picture is a track drawn the same way (white where compliant enough,
//! red below the threshold) with a chart under it: P(C_t) over time in a frame from 0 to 1, the threshold
//! as a red line, and time ticks in seconds.
//!
//! Every line colour comes from a palette reordered for the picture's colour map
//! (`ColourMap::contrasting`), so a colour the map itself draws (white on `greys`, white and orange on
//! `heat`) gives way to one that stands out: the defaults above hold on viridis, the others shift.

use crate::path::Path;
use crate::simulate::FlightOutcome;
use coco_eval::grid::Grid;
use coco_eval::landscape_output::canvas::{self, Rect};
use coco_eval::landscape_output::{
    render_heatmap_picture, LandscapeMeta, Overlay, OverlayShape, PictureStyle,
};
use coco_eval::map::{Map, Part};
use image::{Rgb, RgbImage};

const SPEED_COLOURS: [Rgb<u8>; 6] = [
    Rgb([255, 255, 255]),
    Rgb([0, 255, 255]),
    Rgb([255, 0, 255]),
    Rgb([255, 127, 0]),
    Rgb([128, 177, 255]),
    Rgb([166, 86, 40]),
];
const INK: Rgb<u8> = Rgb([25, 25, 25]);
/// Below the threshold: red, else magenta or blue.
const ALARM: [Rgb<u8>; 3] = [Rgb([228, 26, 28]), Rgb([255, 0, 255]), Rgb([30, 100, 255])];
/// A compliant track and the goal's centre: white, else cyan or light green.
const GOOD: [Rgb<u8>; 3] = [
    Rgb([255, 255, 255]),
    Rgb([0, 255, 255]),
    Rgb([140, 255, 140]),
];
/// A simulated flight: grey, else light blue.
const FLOWN: [Rgb<u8>; 2] = [Rgb([190, 190, 190]), Rgb([128, 177, 255])];
/// A crashed flight: orange, else pink.
const CRASHED: [Rgb<u8>; 2] = [Rgb([255, 150, 40]), Rgb([247, 104, 161])];
const BACKGROUND: Rgb<u8> = Rgb([255, 255, 255]);
const STRIP_LINE: u32 = 16;
const CHART_HEIGHT: u32 = 200;

/// The map's features as outlines for the heat map.
pub fn overlay_of(map: &Map) -> Overlay {
    let mut shapes = Vec::new();
    for feature in &map.features {
        for part in &feature.parts {
            let (rings, closed) = match part {
                Part::Polygon(rings) => (rings.clone(), true),
                Part::Line(line) => (vec![line.clone()], false),
                Part::Point(point) => (vec![vec![*point]], false),
            };
            shapes.push(OverlayShape {
                tag: feature.tag.clone(),
                rings,
                closed,
            });
        }
    }
    Overlay { shapes }
}

/// The pixel of a point of the grid's frame inside the picture's map area.
fn to_pixel(map: &Rect, grid: &Grid, point: [f64; 2]) -> [f64; 2] {
    [
        f64::from(map.x)
            + (point[0] - grid.x_min) / (grid.x_max - grid.x_min) * f64::from(map.width)
            - 0.5,
        f64::from(map.y)
            + (grid.y_max - point[1]) / (grid.y_max - grid.y_min) * f64::from(map.height)
            - 0.5,
    ]
}

/// The colour of a speed: its rank in `speeds` (sorted ascending) in `colours` (the speed palette
/// reordered for the colour map).
fn speed_colour(colours: &[Rgb<u8>], speeds: &[f64], speed: f64) -> Rgb<u8> {
    let rank = speeds
        .iter()
        .position(|candidate| (candidate - speed).abs() < 1e-9)
        .unwrap_or(0);
    colours
        .get(rank % colours.len().max(1))
        .copied()
        .unwrap_or(INK)
}

/// `image` with `extra` white rows added at the bottom.
fn extend_down(image: &RgbImage, extra: u32) -> RgbImage {
    let mut extended = RgbImage::from_pixel(image.width(), image.height() + extra, BACKGROUND);
    for (x, y, pixel) in image.enumerate_pixels() {
        extended.put_pixel(x, y, *pixel);
    }
    extended
}

/// What a path or track is drawn on: a landscape over its grid with the map's outlines, a caption and
/// the colour map.
pub struct Backdrop<'a> {
    pub grid: &'a Grid,
    pub landscape: &'a [f64],
    pub overlay: &'a Overlay,
    pub meta: &'a LandscapeMeta,
    pub style: &'a PictureStyle,
}

impl Backdrop<'_> {
    fn render(&self) -> coco_eval::landscape_output::HeatmapPicture {
        render_heatmap_picture(
            self.grid,
            self.landscape,
            self.overlay,
            self.meta,
            self.style,
        )
    }
}

/// The landscape with paths drawn on it, speed as colour, and a speed legend strip.
pub fn path_picture(
    backdrop: &Backdrop,
    paths: &[&Path],
    speeds: &[f64],
    flights: &[FlightOutcome],
) -> RgbImage {
    let grid = backdrop.grid;
    let picture = backdrop.render();
    let map = picture.map;
    let mut image = extend_down(&picture.image, STRIP_LINE * 2);
    let mut sorted_speeds = speeds.to_vec();
    sorted_speeds.sort_by(f64::total_cmp);
    let colour_map = backdrop.style.colour_map;
    let speed_colours = colour_map.contrasting(&SPEED_COLOURS);
    let good = colour_map.first_contrasting(&GOOD);
    let alarm = colour_map.first_contrasting(&ALARM);
    // The simulated flights under the plan: thin grey tracks, orange up to a crash, a red dot where the
    // footprint first touched.
    for flight in flights {
        let colour = if flight.crash.is_some() {
            colour_map.first_contrasting(&CRASHED)
        } else {
            colour_map.first_contrasting(&FLOWN)
        };
        for pair in flight.track.windows(2) {
            let from = to_pixel(&map, grid, pair[0]);
            let to = to_pixel(&map, grid, pair[1]);
            canvas::line(&mut image, &map, from, to, 1, colour);
        }
    }
    for (_, _, point) in flights.iter().filter_map(|flight| flight.crash.as_ref()) {
        let [cx, cy] = to_pixel(&map, grid, *point);
        canvas::stamp(
            &mut image,
            &map,
            cx.round() as i64,
            cy.round() as i64,
            5,
            alarm,
        );
    }
    for path in paths {
        for pair in path.waypoints.windows(2) {
            let from = to_pixel(&map, grid, [pair[0].x, pair[0].y]);
            let to = to_pixel(&map, grid, [pair[1].x, pair[1].y]);
            let colour = speed_colour(&speed_colours, &sorted_speeds, pair[1].speed);
            canvas::line(&mut image, &map, from, to, 3, colour);
        }
        if let (Some(first), Some(last)) = (path.waypoints.first(), path.waypoints.last()) {
            let [sx, sy] = to_pixel(&map, grid, [first.x, first.y]);
            canvas::stamp(
                &mut image,
                &map,
                sx.round() as i64,
                sy.round() as i64,
                9,
                INK,
            );
            let [gx, gy] = to_pixel(&map, grid, [last.x, last.y]);
            canvas::stamp(
                &mut image,
                &map,
                gx.round() as i64,
                gy.round() as i64,
                11,
                INK,
            );
            canvas::stamp(
                &mut image,
                &map,
                gx.round() as i64,
                gy.round() as i64,
                5,
                good,
            );
        }
    }
    let strip_y = picture.image.height() + 2;
    let mut x = map.x;
    x += canvas::text(&mut image, x, strip_y, "path speed:", 1, INK) + 8;
    for speed in &sorted_speeds {
        let swatch = Rect {
            x,
            y: strip_y,
            width: 18,
            height: 8,
        };
        canvas::fill_rect(
            &mut image,
            &swatch,
            speed_colour(&speed_colours, &sorted_speeds, *speed),
        );
        canvas::frame_rect(&mut image, &swatch, INK);
        x += 24;
        x += canvas::text(&mut image, x, strip_y, &format!("{speed} m/s"), 1, INK) + 12;
    }
    image
}

/// One point of a validated track for the picture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackPoint {
    pub time: f64,
    pub x: f64,
    pub y: f64,
    pub compliance: f64,
}

/// The track on the landscape (white where compliant enough, red below the threshold) and the chart of
/// P(C_t) over time under it.
pub fn validation_picture(backdrop: &Backdrop, track: &[TrackPoint], threshold: f64) -> RgbImage {
    let grid = backdrop.grid;
    let picture = backdrop.render();
    let map = picture.map;
    let mut image = extend_down(&picture.image, CHART_HEIGHT + 40);
    let colour_map = backdrop.style.colour_map;
    let (good, alarm) = (
        colour_map.first_contrasting(&GOOD),
        colour_map.first_contrasting(&ALARM),
    );
    for pair in track.windows(2) {
        let from = to_pixel(&map, grid, [pair[0].x, pair[0].y]);
        let to = to_pixel(&map, grid, [pair[1].x, pair[1].y]);
        let colour = if pair[1].compliance < threshold {
            alarm
        } else {
            good
        };
        canvas::line(&mut image, &map, from, to, 3, colour);
    }
    let chart = Rect {
        x: map.x + 40,
        y: picture.image.height() + 14,
        width: map.width.saturating_sub(40).max(10),
        height: CHART_HEIGHT,
    };
    draw_chart(&mut image, &chart, track, threshold);
    image
}

fn draw_chart(image: &mut RgbImage, chart: &Rect, track: &[TrackPoint], threshold: f64) {
    canvas::frame_rect(image, chart, INK);
    let (t0, t1) = match (track.first(), track.last()) {
        (Some(first), Some(last)) if last.time > first.time => (first.time, last.time),
        (Some(first), _) => (first.time, first.time + 1.0),
        _ => (0.0, 1.0),
    };
    let to_chart = |time: f64, p: f64| {
        [
            f64::from(chart.x) + (time - t0) / (t1 - t0) * f64::from(chart.width - 1),
            f64::from(chart.y) + (1.0 - p.clamp(0.0, 1.0)) * f64::from(chart.height - 1),
        ]
    };
    for tick in [0.0, 0.5, 1.0] {
        let [_, y] = to_chart(t0, tick);
        canvas::text(
            image,
            chart.x.saturating_sub(30),
            (y as u32).saturating_sub(3),
            &format!("{tick:.1}"),
            1,
            INK,
        );
    }
    if threshold > 0.0 {
        let from = to_chart(t0, threshold);
        let to = to_chart(t1, threshold);
        canvas::line(image, chart, from, to, 1, ALARM[0]);
    }
    for pair in track.windows(2) {
        let p0 = if pair[0].compliance.is_nan() {
            0.0
        } else {
            pair[0].compliance
        };
        let p1 = if pair[1].compliance.is_nan() {
            0.0
        } else {
            pair[1].compliance
        };
        canvas::line(
            image,
            chart,
            to_chart(pair[0].time, p0),
            to_chart(pair[1].time, p1),
            2,
            INK,
        );
    }
    let label_y = chart.y + chart.height + 6;
    canvas::text(image, chart.x, label_y, &format!("{:.1} s", t0), 1, INK);
    let end_label = format!("{:.1} s", t1);
    let end_x = (chart.x + chart.width).saturating_sub(end_label.len() as u32 * 6);
    canvas::text(image, end_x, label_y, &end_label, 1, INK);
    canvas::text(
        image,
        chart.x + chart.width / 2 - 60,
        label_y,
        "P(C_t) over time",
        1,
        INK,
    );
}
