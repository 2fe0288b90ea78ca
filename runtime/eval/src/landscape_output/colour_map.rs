//! The heat map's colours. The default map runs from dark blue-violet (0) through teal to yellow (1) in
//! the manner of viridis (perceptual and colour-blind-friendly); `greys` runs from black to white (for
//! print) and `heat` from black through red and orange to white. Each is eleven anchor colours at 0, 0.1,
//! ..., 1, interpolated linearly in sRGB between them, and in each the lightness rises monotonically with
//! the value, so every map also reads in grey-scale print. A [`PictureStyle`] maps values to `[0, 1]` by
//! its range (`--range LO,HI`, default 0 to 1, so landscapes drawn on one range compare by colour);
//! values outside are clamped. NaN (no data) gets a colour that is on none of the maps' ramps (neutral
//! grey, or light blue on the grey map), and the overlay colours for map features stand out on viridis.
//!
//! Lines drawn over a heat map (planned paths, validated tracks) take their colours from a palette
//! through [`ColourMap::contrasting`]: a colour within [`MIN_CONTRAST`] of some colour the map draws is
//! moved to the end (a white track vanishes on the white end of `greys` and `heat`, orange on `heat`), so
//! on every map the first colours of the palette are ones that stand out. The distance is the sum of the
//! three sRGB channel differences, the nearest colour the map's whole ramp (sampled at 101 points) or its
//! no-data colour.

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

/// The colour of cells without a value (on the grey map: [`NO_DATA_ON_GREYS`]).
pub(super) const NO_DATA: Rgb<u8> = Rgb([150, 150, 150]);
const NO_DATA_ON_GREYS: Rgb<u8> = Rgb([150, 190, 255]);

const GREYS: [[u8; 3]; 11] = [
    [0, 0, 0],
    [26, 26, 26],
    [51, 51, 51],
    [77, 77, 77],
    [102, 102, 102],
    [128, 128, 128],
    [153, 153, 153],
    [179, 179, 179],
    [204, 204, 204],
    [230, 230, 230],
    [255, 255, 255],
];

const HEAT: [[u8; 3]; 11] = [
    [0, 0, 0],
    [45, 0, 0],
    [95, 0, 0],
    [145, 10, 0],
    [190, 30, 0],
    [230, 60, 0],
    [250, 110, 0],
    [255, 160, 20],
    [255, 205, 60],
    [255, 235, 140],
    [255, 255, 255],
];

/// The least channel-difference sum (see [`colour_distance`]) from every colour of the map at which a
/// line's colour counts as standing out on it.
pub const MIN_CONTRAST: u32 = 120;

/// The sum of the three sRGB channel differences of two colours (0 to 765).
pub fn colour_distance(a: Rgb<u8>, b: Rgb<u8>) -> u32 {
    (0..3)
        .map(|channel| u32::from(a[channel].abs_diff(b[channel])))
        .sum()
}

/// The colour maps `--colormap` names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColourMap {
    #[default]
    Viridis,
    Greys,
    Heat,
}

impl ColourMap {
    /// Every map with its name, in the order they are listed to users.
    pub const ALL: [(ColourMap, &'static str); 3] = [
        (ColourMap::Viridis, "viridis"),
        (ColourMap::Greys, "greys"),
        (ColourMap::Heat, "heat"),
    ];

    pub fn from_name(name: &str) -> Option<ColourMap> {
        let name = name.trim().to_ascii_lowercase();
        Self::ALL
            .iter()
            .find(|(_, known)| *known == name)
            .map(|(map, _)| *map)
    }

    fn anchors(self) -> &'static [[u8; 3]; 11] {
        match self {
            ColourMap::Viridis => &ANCHORS,
            ColourMap::Greys => &GREYS,
            ColourMap::Heat => &HEAT,
        }
    }

    pub(super) fn no_data(self) -> Rgb<u8> {
        match self {
            ColourMap::Greys => NO_DATA_ON_GREYS,
            ColourMap::Viridis | ColourMap::Heat => NO_DATA,
        }
    }

    /// How far `colour` is from the nearest colour this map draws: its ramp (at 101 points) and its
    /// no-data colour.
    pub fn distance_to(self, colour: Rgb<u8>) -> u32 {
        (0..=100)
            .map(|step| self.at(f64::from(step) / 100.0))
            .chain([self.no_data()])
            .map(|on_map| colour_distance(colour, on_map))
            .min()
            .unwrap_or(0)
    }

    /// `palette` reordered for lines drawn on this map: the colours at least [`MIN_CONTRAST`] from every
    /// colour of the map first, in the palette's order, then the others, farthest first (so a caller
    /// that needs more colours than stand out still gets the best of the rest).
    pub fn contrasting(self, palette: &[Rgb<u8>]) -> Vec<Rgb<u8>> {
        let (mut standing_out, mut others): (Vec<_>, Vec<_>) = palette
            .iter()
            .map(|colour| (*colour, self.distance_to(*colour)))
            .partition(|(_, distance)| *distance >= MIN_CONTRAST);
        others.sort_by_key(|(_, distance)| std::cmp::Reverse(*distance));
        standing_out.append(&mut others);
        standing_out.into_iter().map(|(colour, _)| colour).collect()
    }

    /// The first colour of [`ColourMap::contrasting`], or black for an empty palette.
    pub fn first_contrasting(self, palette: &[Rgb<u8>]) -> Rgb<u8> {
        self.contrasting(palette)
            .first()
            .copied()
            .unwrap_or(Rgb([0, 0, 0]))
    }

    /// The colour at `position` in `[0, 1]` (clamped); NaN is the map's no-data colour.
    pub(super) fn at(self, position: f64) -> Rgb<u8> {
        if position.is_nan() {
            return self.no_data();
        }
        let anchors = self.anchors();
        let position = position.clamp(0.0, 1.0) * 10.0;
        let lower = (position.floor() as usize).min(9);
        let fraction = position - lower as f64;
        let (Some(from), Some(to)) = (anchors.get(lower), anchors.get(lower + 1)) else {
            return self.no_data();
        };
        let mix = |channel: usize| {
            let a = f64::from(from[channel]);
            let b = f64::from(to[channel]);
            (a + (b - a) * fraction).round().clamp(0.0, 255.0) as u8
        };
        Rgb([mix(0), mix(1), mix(2)])
    }
}

/// How values become colours in a picture: the colour map and the value range it spans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PictureStyle {
    pub colour_map: ColourMap,
    /// The values drawn at the two ends of the colour map; `low < high`, both finite.
    pub range: [f64; 2],
}

impl Default for PictureStyle {
    fn default() -> PictureStyle {
        PictureStyle {
            colour_map: ColourMap::Viridis,
            range: [0.0, 1.0],
        }
    }
}

impl PictureStyle {
    /// A style, or why the range is not one (`low < high`, both finite).
    pub fn new(colour_map: ColourMap, range: [f64; 2]) -> Result<PictureStyle, String> {
        let [low, high] = range;
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(format!(
                "the range {low},{high} needs two finite numbers LO,HI with LO < HI"
            ));
        }
        Ok(PictureStyle { colour_map, range })
    }

    /// The colour of a cell's value.
    pub(super) fn colour(&self, value: f64) -> Rgb<u8> {
        let [low, high] = self.range;
        self.colour_map.at((value - low) / (high - low))
    }
}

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

/// The default colour of `value` (a probability, on viridis from 0 to 1); NaN is `NO_DATA`.
pub(crate) fn colour(value: f64) -> Rgb<u8> {
    ColourMap::Viridis.at(value)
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
    fn lightness_rises_monotonically_on_every_map() {
        for (map, name) in ColourMap::ALL {
            let mut previous = -1.0;
            for step in 0..=200 {
                let current = luminance(map.at(f64::from(step) / 200.0));
                assert!(current >= previous, "{name}: luminance falls at {step}/200");
                previous = current;
            }
            assert_eq!(ColourMap::from_name(name), Some(map));
        }
        assert_eq!(ColourMap::from_name("jet"), None);
    }

    #[test]
    fn a_range_stretches_the_map() -> Result<(), String> {
        let style = PictureStyle::new(ColourMap::Viridis, [0.9, 1.0])?;
        assert_eq!(style.colour(0.9), colour(0.0));
        assert_eq!(style.colour(0.95), colour(0.5));
        assert_eq!(style.colour(0.5), colour(0.0));
        assert_eq!(style.colour(f64::NAN), NO_DATA);
        assert!(PictureStyle::new(ColourMap::Greys, [1.0, 1.0]).is_err());
        assert!(PictureStyle::new(ColourMap::Greys, [0.0, f64::NAN]).is_err());
        Ok(())
    }

    #[test]
    fn no_data_and_tag_colours_are_off_the_map() {
        let distance = colour_distance;
        for special in TAG_COLOURS.iter().chain([&NO_DATA]) {
            for step in 0..=100 {
                let on_map = colour(f64::from(step) / 100.0);
                assert!(
                    distance(*special, on_map) > 60,
                    "{special:?} is close to {on_map:?}"
                );
            }
        }
        // Every map's no-data colour is off its own ramp.
        for (map, name) in ColourMap::ALL {
            for step in 0..=100 {
                let on_map = map.at(f64::from(step) / 100.0);
                assert!(distance(map.no_data(), on_map) > 60, "{name}: {on_map:?}");
            }
        }
    }

    #[test]
    fn contrasting_moves_colours_on_the_ramp_to_the_end() {
        let white = Rgb([255, 255, 255]);
        let cyan = Rgb([0, 255, 255]);
        let orange = Rgb([255, 127, 0]);
        // White is the top of greys and heat, orange lies on heat; neither is near viridis.
        assert_eq!(ColourMap::Greys.distance_to(white), 0);
        assert_eq!(ColourMap::Heat.distance_to(white), 0);
        assert!(ColourMap::Heat.distance_to(orange) < MIN_CONTRAST);
        let palette = [white, cyan, orange];
        assert_eq!(ColourMap::Viridis.contrasting(&palette), palette.to_vec());
        assert_eq!(
            ColourMap::Greys.contrasting(&palette),
            vec![cyan, orange, white]
        );
        let on_heat = ColourMap::Heat.contrasting(&palette);
        assert_eq!(on_heat[0], cyan);
        assert_eq!(on_heat.len(), 3);
        assert_eq!(ColourMap::Greys.first_contrasting(&palette), cyan);
        assert_eq!(ColourMap::Greys.first_contrasting(&[]), Rgb([0, 0, 0]));
    }
}
