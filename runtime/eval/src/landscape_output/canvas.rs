//! Drawing primitives on an RGB image for the heat map (public, so the planner draws its paths and plots
//! with them too): filled rectangles, frames, thick line segments (Bresenham's algorithm, stamping a
//! square brush at every step), and text in the embedded 5x7 font. Every primitive clips to a rectangle,
//! so nothing drawn for a map feature spills into the legend and nothing can index outside the image.

use super::font;
use image::{Rgb, RgbImage};

/// A rectangle in image pixels: `x..x + width`, `y..y + height`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl Rect {
    pub fn contains(&self, x: i64, y: i64) -> bool {
        x >= i64::from(self.x)
            && y >= i64::from(self.y)
            && x < i64::from(self.x) + i64::from(self.width)
            && y < i64::from(self.y) + i64::from(self.height)
    }

    pub fn right(&self) -> u32 {
        self.x + self.width
    }

    pub fn bottom(&self) -> u32 {
        self.y + self.height
    }
}

/// Sets one pixel if it lies in `clip` and in the image.
pub fn put(image: &mut RgbImage, clip: &Rect, x: i64, y: i64, colour: Rgb<u8>) {
    if !clip.contains(x, y) {
        return;
    }
    let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) else {
        return;
    };
    if let Some(pixel) = image.get_pixel_mut_checked(x, y) {
        *pixel = colour;
    }
}

/// The whole image as a clipping rectangle.
pub fn full(image: &RgbImage) -> Rect {
    Rect {
        x: 0,
        y: 0,
        width: image.width(),
        height: image.height(),
    }
}

pub fn fill_rect(image: &mut RgbImage, rect: &Rect, colour: Rgb<u8>) {
    let clip = full(image);
    for y in rect.y..rect.bottom() {
        for x in rect.x..rect.right() {
            put(image, &clip, i64::from(x), i64::from(y), colour);
        }
    }
}

/// A one-pixel frame just outside `rect`.
pub fn frame_rect(image: &mut RgbImage, rect: &Rect, colour: Rgb<u8>) {
    let clip = full(image);
    let left = i64::from(rect.x) - 1;
    let top = i64::from(rect.y) - 1;
    let right = i64::from(rect.right());
    let bottom = i64::from(rect.bottom());
    for x in left..=right {
        put(image, &clip, x, top, colour);
        put(image, &clip, x, bottom, colour);
    }
    for y in top..=bottom {
        put(image, &clip, left, y, colour);
        put(image, &clip, right, y, colour);
    }
}

/// A square of side `size` centred (to the pixel) on `(x, y)`, clipped.
pub fn stamp(image: &mut RgbImage, clip: &Rect, x: i64, y: i64, size: i64, colour: Rgb<u8>) {
    let start = -(size / 2);
    for dy in start..start + size {
        for dx in start..start + size {
            put(image, clip, x + dx, y + dy, colour);
        }
    }
}

/// A segment between two points in image pixels, `thickness` pixels wide, clipped to `clip`.
/// Endpoints far outside the image are first clamped so the walk stays short; a segment is at most a few
/// thousand steps for the image sizes the heat map uses.
pub fn line(
    image: &mut RgbImage,
    clip: &Rect,
    from: [f64; 2],
    to: [f64; 2],
    thickness: i64,
    colour: Rgb<u8>,
) {
    let Some(([x0, y0], [x1, y1])) = clip_segment(clip, from, to) else {
        return;
    };
    let (mut x, mut y) = (x0, y0);
    let dx = (x1 - x0).abs();
    let dy = -(y1 - y0).abs();
    let step_x = if x0 < x1 { 1 } else { -1 };
    let step_y = if y0 < y1 { 1 } else { -1 };
    let mut error = dx + dy;
    loop {
        stamp(image, clip, x, y, thickness, colour);
        if x == x1 && y == y1 {
            break;
        }
        let doubled = 2 * error;
        if doubled >= dy {
            error += dy;
            x += step_x;
        }
        if doubled <= dx {
            error += dx;
            y += step_y;
        }
    }
}

/// Cuts a segment to the clip rectangle grown by a small margin (Liang-Barsky), rounding the ends to
/// pixels; `None` when nothing of it is inside or a coordinate is not finite.
fn clip_segment(clip: &Rect, from: [f64; 2], to: [f64; 2]) -> Option<([i64; 2], [i64; 2])> {
    if !from.iter().chain(&to).all(|value| value.is_finite()) {
        return None;
    }
    let margin = 4.0;
    let x_low = f64::from(clip.x) - margin;
    let y_low = f64::from(clip.y) - margin;
    let x_high = f64::from(clip.right()) + margin;
    let y_high = f64::from(clip.bottom()) + margin;
    let delta = [to[0] - from[0], to[1] - from[1]];
    let (mut t_start, mut t_end) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-delta[0], from[0] - x_low),
        (delta[0], x_high - from[0]),
        (-delta[1], from[1] - y_low),
        (delta[1], y_high - from[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t_start = t_start.max(t);
            } else {
                t_end = t_end.min(t);
            }
        }
    }
    if t_start > t_end {
        return None;
    }
    let point = |t: f64| {
        [
            (from[0] + t * delta[0]).round() as i64,
            (from[1] + t * delta[1]).round() as i64,
        ]
    };
    Some((point(t_start), point(t_end)))
}

/// Draws `text` with its top-left corner at `(x, y)`, each font pixel `scale` x `scale` image pixels;
/// returns the width drawn.
pub fn text(image: &mut RgbImage, x: u32, y: u32, text: &str, scale: u32, colour: Rgb<u8>) -> u32 {
    let clip = full(image);
    for (index, character) in text.chars().enumerate() {
        let glyph = font::glyph(character);
        let left = i64::from(x) + index as i64 * i64::from(font::ADVANCE * scale);
        for row in 0..font::GLYPH_HEIGHT {
            for column in 0..font::GLYPH_WIDTH {
                if !font::glyph_pixel(&glyph, column, row) {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        put(
                            image,
                            &clip,
                            left + i64::from(column * scale + dx),
                            i64::from(y + row * scale + dy),
                            colour,
                        );
                    }
                }
            }
        }
    }
    font::text_width(text, scale)
}

/// `text` cut to at most `max_width` pixels at `scale`, ending in `...` when it was cut.
pub fn fit_text(text: &str, scale: u32, max_width: u32) -> String {
    if font::text_width(text, scale) <= max_width {
        return text.to_string();
    }
    let mut fitted: String = String::new();
    for character in text.chars() {
        let candidate = format!("{fitted}{character}...");
        if font::text_width(&candidate, scale) > max_width {
            break;
        }
        fitted.push(character);
    }
    format!("{fitted}...")
}

#[cfg(test)]
mod tests {
    use super::*;

    const RED: Rgb<u8> = Rgb([255, 0, 0]);
    const BLACK: Rgb<u8> = Rgb([0, 0, 0]);

    fn count(image: &RgbImage, colour: Rgb<u8>) -> usize {
        image.pixels().filter(|pixel| **pixel == colour).count()
    }

    #[test]
    fn lines_are_clipped_to_their_rectangle() {
        let mut image = RgbImage::new(40, 40);
        let clip = Rect {
            x: 10,
            y: 10,
            width: 20,
            height: 20,
        };
        line(&mut image, &clip, [-1e9, 20.0], [1e9, 20.0], 1, RED);
        assert_eq!(count(&image, RED), 20);
        assert_eq!(*image.get_pixel(10, 20), RED);
        assert_eq!(*image.get_pixel(29, 20), RED);
        assert_eq!(*image.get_pixel(9, 20), BLACK);
        line(&mut image, &clip, [0.0, 0.0], [5.0, 5.0], 3, RED);
        line(&mut image, &clip, [f64::NAN, 0.0], [5.0, 5.0], 3, RED);
        assert_eq!(count(&image, RED), 20);
    }

    #[test]
    fn diagonal_line_touches_both_ends() {
        let mut image = RgbImage::new(10, 10);
        let clip = full(&image);
        line(&mut image, &clip, [1.0, 1.0], [8.0, 8.0], 1, RED);
        assert_eq!(count(&image, RED), 8);
        assert_eq!(*image.get_pixel(1, 1), RED);
        assert_eq!(*image.get_pixel(8, 8), RED);
    }

    #[test]
    fn text_draws_inside_its_box() {
        let mut image = RgbImage::new(40, 20);
        let width = text(&mut image, 2, 3, "P(1)", 1, RED);
        assert_eq!(width, 23);
        let drawn: Vec<(u32, u32)> = image
            .enumerate_pixels()
            .filter(|(_, _, pixel)| **pixel == RED)
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(!drawn.is_empty());
        assert!(drawn
            .iter()
            .all(|(x, y)| (2..25).contains(x) && (3..10).contains(y)));
        // Text running off the image is clipped, not a crash.
        text(&mut image, 35, 15, "WWWW", 3, RED);
    }

    #[test]
    fn fitting_cuts_with_an_ellipsis() {
        assert_eq!(fit_text("short", 1, 100), "short");
        let fitted = fit_text("a rather long title line", 1, 60);
        assert!(fitted.ends_with("..."));
        assert!(font::text_width(&fitted, 1) <= 60);
        assert_eq!(fit_text("abc", 1, 0), "...");
    }
}
