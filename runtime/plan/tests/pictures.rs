//! Paths and tracks stand out on every colour map: drawn over a landscape that is the map's own white
//! (1 everywhere on `greys` and `heat`) or black (0), the pixels on the line differ from the landscape
//! by at least the contrast the colour maps promise, and on viridis the documented defaults (a white
//! path, a white compliant track) still hold.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use coco_eval::grid::Grid;
use coco_eval::landscape_output::{
    colour_distance, ColourMap, LandscapeMeta, Overlay, PictureStyle, MIN_CONTRAST,
};
use coco_plan::path::{Path, Waypoint};
use coco_plan::picture::{path_picture, validation_picture, Backdrop, TrackPoint};
use image::{Rgb, RgbImage};

const N: usize = 40;

fn grid() -> Grid {
    Grid::new([0.0, 0.0, 10.0, 10.0], N, N).unwrap()
}

/// A straight path across the middle of the map, west to east, at 0.5 m/s.
fn straight_path() -> Path {
    let waypoints = (0..=8)
        .map(|k| Waypoint {
            x: 1.0 + f64::from(k),
            y: 5.0,
            speed: 0.5,
            heading: 0.0,
            compliance: 1.0,
            cumulative_cost: f64::from(k),
            time: 2.0 * f64::from(k),
        })
        .collect();
    Path {
        waypoints,
        cost: 8.0,
    }
}

/// The colour of the picture at the map point (x, 5) (the path's row), found as the pixel whose colour
/// is farthest from the landscape's along the picture's middle band.
fn line_colour(image: &RgbImage, landscape_colour: Rgb<u8>) -> (Rgb<u8>, u32) {
    let (width, height) = image.dimensions();
    let mut best = (landscape_colour, 0);
    for y in height / 8..height * 3 / 4 {
        for x in width / 3..width * 2 / 3 {
            let pixel = *image.get_pixel(x, y);
            let distance = colour_distance(pixel, landscape_colour);
            if distance > best.1 {
                best = (pixel, distance);
            }
        }
    }
    best
}

fn backdrop_image(
    colour_map: ColourMap,
    value: f64,
    draw: impl Fn(&Backdrop) -> RgbImage,
) -> (RgbImage, Rgb<u8>) {
    let grid = grid();
    let landscape = vec![value; N * N];
    let overlay = Overlay::default();
    let meta = LandscapeMeta::default();
    let style = PictureStyle::new(colour_map, [0.0, 1.0]).unwrap();
    let backdrop = Backdrop {
        grid: &grid,
        landscape: &landscape,
        overlay: &overlay,
        meta: &meta,
        style: &style,
    };
    let image = draw(&backdrop);
    // The landscape's colour: a pixel of the map far from the line (its south-west part).
    let (width, height) = image.dimensions();
    let landscape_colour = *image.get_pixel(width / 2, height / 2 + height / 8);
    (image, landscape_colour)
}

#[test]
fn a_path_stands_out_on_every_colour_map_and_value() {
    // The path is the slowest of two speeds, the colour that is white on viridis.
    let path = straight_path();
    for (colour_map, name) in ColourMap::ALL {
        for value in [0.0, 1.0] {
            let (image, landscape_colour) = backdrop_image(colour_map, value, |backdrop| {
                path_picture(backdrop, &[&path], &[0.5, 1.0], &[])
            });
            let (line, distance) = line_colour(&image, landscape_colour);
            assert!(
                distance >= MIN_CONTRAST,
                "{name} at {value}: the path {line:?} is only {distance} from the landscape {landscape_colour:?}"
            );
        }
    }
}

#[test]
fn a_compliant_track_stands_out_on_every_colour_map_and_value() {
    let track: Vec<TrackPoint> = straight_path()
        .waypoints
        .iter()
        .map(|waypoint| TrackPoint {
            time: waypoint.time,
            x: waypoint.x,
            y: waypoint.y,
            compliance: 0.9,
        })
        .collect();
    for (colour_map, name) in ColourMap::ALL {
        for value in [0.0, 1.0] {
            let (image, landscape_colour) = backdrop_image(colour_map, value, |backdrop| {
                validation_picture(backdrop, &track, 0.5)
            });
            let (line, distance) = line_colour(&image, landscape_colour);
            assert!(
                distance >= MIN_CONTRAST,
                "{name} at {value}: the track {line:?} is only {distance} from the landscape {landscape_colour:?}"
            );
        }
    }
}

/// Pixels of exactly `colour` in the picture's middle band (where the path runs).
fn count(image: &RgbImage, colour: Rgb<u8>) -> usize {
    let (width, height) = image.dimensions();
    (height / 8..height * 3 / 4)
        .flat_map(|y| (width / 3..width * 2 / 3).map(move |x| (x, y)))
        .filter(|(x, y)| *image.get_pixel(*x, *y) == colour)
        .count()
}

#[test]
fn on_viridis_the_documented_colours_hold() {
    let path = straight_path();
    let (white, cyan) = (Rgb([255, 255, 255]), Rgb([0, 255, 255]));
    // The slower of 0.5 and 1.0 m/s is drawn white on viridis; on greys white gives way to cyan.
    let (image, _) = backdrop_image(ColourMap::Viridis, 0.0, |backdrop| {
        path_picture(backdrop, &[&path], &[0.5, 1.0], &[])
    });
    assert!(count(&image, white) > 50);
    assert_eq!(count(&image, cyan), 0);
    let (image, _) = backdrop_image(ColourMap::Greys, 0.0, |backdrop| {
        path_picture(backdrop, &[&path], &[0.5, 1.0], &[])
    });
    assert!(count(&image, cyan) > 50);
}
