//! The heat map's colours: a perceptual, colour-blind-friendly map from dark blue-violet (0) through
//! teal to yellow (1) in the manner of viridis, given as eleven anchor colours at 0, 0.1, ..., 1 and
//! interpolated linearly in sRGB between them. Lightness rises monotonically with the value, so the map
//! also reads in grey-scale print. Values outside `[0, 1]` are clamped; NaN (no data) is a neutral grey
//! that is not on the map, and the overlay colours for map features are chosen to stand out against it.

use image::Rgb;

/// Anchor colours at `k / 10` for `k = 0..=10`.
const ANCHORS: [[u8; 3]; 11] = [
    [68, 1, 84],
    [72, 36, 117],
    [65, 68, 135],
    [53, 95, 141],
    [42, 120, 142],
    [33, 145, 140],
    [34, 168, 132],
    [68, 191, 112],
    [122, 209, 81],
    [189, 223, 38],
    [253, 231, 37],
];

/// The colour of cells without a value.
pub(super) const NO_DATA: Rgb<u8> = Rgb([150, 150, 150]);

/// Outline colours of map features, given to the tags in sorted order; chosen to differ from every
/// colour of the map and from each other.
pub(super) const TAG_COLOURS: [Rgb<u8>; 8] = [
    Rgb([228, 26, 28]),
    Rgb([0, 255, 255]),
    Rgb([255, 127, 0]),
    Rgb([0, 0, 0]),
    Rgb([247, 104, 161]),
    Rgb([166, 86, 40]),
    Rgb([128, 177, 255]),
    Rgb([255, 0, 255]),
];

/// A tag that names a colour (the testbed's `red`, `green`, `blue`, `yellow` blocks) is drawn in it, so
/// the legend reads as the map does; other tags take the palette.
pub(super) fn named(tag: &str) -> Option<Rgb<u8>> {
    Some(Rgb(match tag.to_ascii_lowercase().as_str() {
        "red" => [228, 26, 28],
        "green" => [0, 160, 60],
        "blue" => [30, 100, 255],
        "yellow" => [255, 221, 0],
        "orange" => [255, 127, 0],
        "purple" | "violet" => [152, 78, 163],
        "pink" => [247, 104, 161],
        "brown" => [166, 86, 40],
        "black" => [0, 0, 0],
        "white" => [255, 255, 255],
        "grey" | "gray" => [110, 110, 110],
        "cyan" => [0, 255, 255],
        "magenta" => [255, 0, 255],
        _ => return None,
    }))
}

/// The colour of `value` (a probability); NaN is `NO_DATA`.
pub(crate) fn colour(value: f64) -> Rgb<u8> {
    if value.is_nan() {
        return NO_DATA;
    }
    let position = value.clamp(0.0, 1.0) * 10.0;
    let lower = (position.floor() as usize).min(9);
    let fraction = position - lower as f64;
    let (Some(from), Some(to)) = (ANCHORS.get(lower), ANCHORS.get(lower + 1)) else {
        return NO_DATA;
    };
    let mix = |channel: usize| {
        let a = f64::from(from[channel]);
        let b = f64::from(to[channel]);
        (a + (b - a) * fraction).round().clamp(0.0, 255.0) as u8
    };
    Rgb([mix(0), mix(1), mix(2)])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative luminance of an sRGB colour (Rec. 709 weights on linearised channels).
    fn luminance(colour: Rgb<u8>) -> f64 {
        let linear = |channel: u8| {
            let c = f64::from(channel) / 255.0;
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        0.2126 * linear(colour[0]) + 0.7152 * linear(colour[1]) + 0.0722 * linear(colour[2])
    }

    #[test]
    fn ends_anchors_and_clamping() {
        assert_eq!(colour(0.0), Rgb(ANCHORS[0]));
        assert_eq!(colour(1.0), Rgb(ANCHORS[10]));
        assert_eq!(colour(0.5), Rgb(ANCHORS[5]));
        assert_eq!(colour(-3.0), colour(0.0));
        assert_eq!(colour(7.0), colour(1.0));
        assert_eq!(colour(f64::INFINITY), colour(1.0));
        assert_eq!(colour(f64::NAN), NO_DATA);
    }

    #[test]
    fn lightness_rises_monotonically() {
        let mut previous = -1.0;
        for step in 0..=200 {
            let current = luminance(colour(f64::from(step) / 200.0));
            assert!(current >= previous, "luminance falls at {step}/200");
            previous = current;
        }
    }

    #[test]
    fn no_data_and_tag_colours_are_off_the_map() {
        let distance = |a: Rgb<u8>, b: Rgb<u8>| {
            (0..3)
                .map(|channel| (i32::from(a[channel]) - i32::from(b[channel])).abs())
                .sum::<i32>()
        };
        for special in TAG_COLOURS.iter().chain([&NO_DATA]) {
            for step in 0..=100 {
                let on_map = colour(f64::from(step) / 100.0);
                assert!(
                    distance(*special, on_map) > 60,
                    "{special:?} is close to {on_map:?}"
                );
            }
        }
    }
}
