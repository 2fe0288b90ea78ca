//! Writing a landscape (one value per grid cell, usually P(compliant)) to a file whose extension picks
//! the format: `.npy` and `.tif` for programs, `.csv` for spreadsheets, `.png` for people.
//!
//! Every format keeps the grid's metric frame: npy stores the array in the grid's own order (shape
//! `(n_y, n_x)`, row 0 = south) so `values[iy * n_x + ix]` is `array[iy, ix]`; the GeoTIFF is north-up
//! (image row 0 is the northern row) with its transform in the map's [`Frame`] (a transverse Mercator
//! on WGS84 for a lon/lat map, else a local engineering frame); the CSV lists cell centres (and their
//! longitude and latitude for a lon/lat map); the PNG draws north up with the map's features on top. Cells without a value are NaN: NaN in
//! npy and GeoTIFF (the GeoTIFF also declares `nan` as its no-data value), an empty `p` field in CSV (the
//! usual spelling of a missing value, read as NaN by pandas and numpy), and a grey "no data" colour in the
//! PNG.
//!
//! Writing is atomic: the bytes go to a hidden temporary file in the target folder, which is renamed over
//! the target only once it is complete, so a reader never sees half a landscape and a failed write leaves
//! the previous file (if any) untouched. The folder must exist; the writer does not create folders, so a
//! typo in a path is an error naming the folder rather than a new directory tree.

pub mod axes;
pub mod canvas;
mod colour_map;
mod csv;
mod font;
mod geotiff;
mod heatmap;
mod legend;
mod npy;
mod terminal;

pub use colour_map::{colour_distance, ColourMap, PictureStyle, MIN_CONTRAST};
pub use terminal::{render_terminal, TerminalStyle};

use crate::atomic::AtomicError;
use crate::grid::Grid;
use crate::map::projection::LocalTransverseMercator;
use crate::map::MapError;
use std::fmt;

use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Map features to draw on top of the PNG heat map, in the grid's metric frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    pub shapes: Vec<OverlayShape>,
}

impl Overlay {
    /// Every feature of a map as an outline (polygons closed, lines open, points as markers).
    pub fn from_map(map: &crate::map::Map) -> Overlay {
        let mut shapes = Vec::new();
        for feature in &map.features {
            for part in &feature.parts {
                let (rings, closed) = match part {
                    crate::map::Part::Polygon(rings) => (rings.clone(), true),
                    crate::map::Part::Line(line) => (vec![line.clone()], false),
                    crate::map::Part::Point(point) => (vec![vec![*point]], false),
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
}

/// One map feature: its tag (which picks its colour) and its outline rings. A ring of one point is
/// drawn as a marker; `closed` joins the last point of each ring back to the first (polygons).
#[derive(Clone, Debug, PartialEq)]
pub struct OverlayShape {
    pub tag: String,
    pub rings: Vec<Vec<[f64; 2]>>,
    pub closed: bool,
}

/// Where the grid's metric frame sits on Earth.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Frame {
    /// Metres in a local frame with no known place on Earth (a metric GeoJSON, a box CSV).
    #[default]
    LocalMetric,
    /// A longitude/latitude map, projected with this transverse Mercator.
    LonLat(LocalTransverseMercator),
}

impl Frame {
    /// The frame of a map whose effective config has this projection origin (`None`: a metric map).
    pub fn from_origin(origin: Option<[f64; 2]>) -> Result<Frame, MapError> {
        match origin {
            None => Ok(Frame::LocalMetric),
            Some([lon0, lat0]) => Ok(Frame::LonLat(LocalTransverseMercator::new(lon0, lat0)?)),
        }
    }

    /// The projection origin, for files that store the frame.
    pub fn origin(&self) -> Option<[f64; 2]> {
        match self {
            Frame::LocalMetric => None,
            Frame::LonLat(projection) => Some([projection.lon0, projection.lat0]),
        }
    }
}

/// How `write_landscape_in` writes: the map's frame (GeoTIFF CRS, CSV lon/lat) and the PNG's colours.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OutputOptions {
    pub frame: Frame,
    pub picture: PictureStyle,
}

/// Text that describes the landscape: `title` (e.g. the program name) heads the PNG and goes into the
/// GeoTIFF's ImageDescription, `query` is printed under it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LandscapeMeta {
    pub title: String,
    pub query: String,
}

/// The file formats `write_landscape` knows, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LandscapeFormat {
    Npy,
    GeoTiff,
    Csv,
    Png,
}

/// The extensions `write_landscape` accepts (lowercase, without the dot), in the order they are listed
/// to users.
pub const SUPPORTED_EXTENSIONS: [&str; 5] = ["npy", "tif", "tiff", "csv", "png"];

impl LandscapeFormat {
    /// The format for a path's extension (case-insensitive), or `None` for anything else.
    pub fn from_path(path: &Path) -> Option<LandscapeFormat> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "npy" => Some(LandscapeFormat::Npy),
            "tif" | "tiff" => Some(LandscapeFormat::GeoTiff),
            "csv" => Some(LandscapeFormat::Csv),
            "png" => Some(LandscapeFormat::Png),
            _ => None,
        }
    }
}

/// Why a landscape could not be written.
#[derive(Debug)]
pub enum OutputError {
    /// The extension of `path` is not one of `SUPPORTED_EXTENSIONS`.
    UnknownExtension { path: PathBuf },
    /// The folder the file should go into does not exist (or is not a folder).
    MissingFolder { folder: PathBuf },
    /// The number of values is not the number of grid cells.
    ValueCount { n_values: usize, n_cells: usize },
    /// The landscape does not fit the format (a plain TIFF is limited to 4 GiB).
    TooLarge { path: PathBuf, what: String },
    /// Reading or writing the file system failed.
    Io { path: PathBuf, source: io::Error },
    /// The PNG encoder refused the image.
    Encode { path: PathBuf, message: String },
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutputError::UnknownExtension { path } => write!(
                f,
                "cannot tell the format of `{}` from its extension; supported: {}",
                path.display(),
                SUPPORTED_EXTENSIONS
                    .iter()
                    .map(|extension| format!(".{extension}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            OutputError::MissingFolder { folder } => write!(
                f,
                "the folder `{}` does not exist; create it first",
                folder.display()
            ),
            OutputError::ValueCount { n_values, n_cells } => write!(
                f,
                "internal error, please report: {n_values} landscape values for a grid of {n_cells} cells"
            ),
            OutputError::TooLarge { path, what } => {
                write!(f, "cannot write `{}`: {what}", path.display())
            }
            OutputError::Io { path, source } => {
                write!(f, "cannot write `{}`: {source}", path.display())
            }
            OutputError::Encode { path, message } => {
                write!(f, "cannot encode `{}`: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for OutputError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            OutputError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Writes `values` (one per cell of `grid`, in the grid's order) to `path` in the format its extension
/// names, in a local metric frame. `overlay` and `meta` are drawn in the PNG; `meta.title` also labels
/// the GeoTIFF.
pub fn write_landscape(
    path: &Path,
    grid: &Grid,
    values: &[f64],
    overlay: &Overlay,
    meta: &LandscapeMeta,
) -> Result<(), OutputError> {
    write_landscape_in(path, grid, values, overlay, meta, &OutputOptions::default())
}

/// [`write_landscape`] with options: the GeoTIFF gets the frame's CRS and the CSV the longitude and
/// latitude of every cell centre when the frame is a lon/lat map's; the PNG uses the picture style.
pub fn write_landscape_in(
    path: &Path,
    grid: &Grid,
    values: &[f64],
    overlay: &Overlay,
    meta: &LandscapeMeta,
    options: &OutputOptions,
) -> Result<(), OutputError> {
    let frame = &options.frame;
    let Some(format) = LandscapeFormat::from_path(path) else {
        return Err(OutputError::UnknownExtension {
            path: path.to_path_buf(),
        });
    };
    // Checked before rendering too, so a typo in the folder fails fast on a large PNG.
    let folder = folder_of(path);
    if !folder.is_dir() {
        return Err(OutputError::MissingFolder { folder });
    }
    if values.len() != grid.n_cells() {
        return Err(OutputError::ValueCount {
            n_values: values.len(),
            n_cells: grid.n_cells(),
        });
    }
    match format {
        LandscapeFormat::Npy => write_atomically(path, |out| npy::write_npy(out, grid, values)),
        LandscapeFormat::Csv => {
            write_atomically(path, |out| csv::write_csv(out, grid, values, frame))
        }
        LandscapeFormat::GeoTiff => {
            let layout = geotiff::TiffLayout::new(grid, &meta.title, frame).ok_or_else(|| {
                OutputError::TooLarge {
                    path: path.to_path_buf(),
                    what: format!(
                        "a {}x{} grid of float64 does not fit in a classic TIFF (4 GiB); \
                         write .npy instead",
                        grid.n_x, grid.n_y
                    ),
                }
            })?;
            write_atomically(path, |out| {
                geotiff::write_geotiff(out, &layout, grid, values)
            })
        }
        LandscapeFormat::Png => {
            let image = heatmap::render_heatmap(grid, values, overlay, meta, &options.picture);
            let encoded = heatmap::encode_png(&image).map_err(|error| OutputError::Encode {
                path: path.to_path_buf(),
                message: error.to_string(),
            })?;
            write_atomically(path, |out| out.write_all(&encoded))
        }
    }
}

/// A heat map rendered in memory with the place of its map in the image, for callers that draw on it
/// (a planned path, a flown track) before writing it with [`write_png`].
pub struct HeatmapPicture {
    pub image: image::RgbImage,
    /// The map area in image pixels; a point (x, y) of the grid's frame is at
    /// `map.x + (x - x_min) / (x_max - x_min) * map.width`, `map.y + (y_max - y) / (y_max - y_min) * map.height`.
    pub map: canvas::Rect,
}

/// Renders the PNG heat map of `write_landscape` without writing it, in `style` (colour map and range).
pub fn render_heatmap_picture(
    grid: &Grid,
    values: &[f64],
    overlay: &Overlay,
    meta: &LandscapeMeta,
    style: &PictureStyle,
) -> HeatmapPicture {
    let any_no_data = values.iter().any(|value| value.is_nan());
    HeatmapPicture {
        image: heatmap::render_heatmap(grid, values, overlay, meta, style),
        map: heatmap::layout(grid, overlay, any_no_data).map,
    }
}

/// Encodes an image as PNG and writes it atomically, as `write_landscape` does.
pub fn write_png(path: &Path, image: &image::RgbImage) -> Result<(), OutputError> {
    let folder = folder_of(path);
    if !folder.is_dir() {
        return Err(OutputError::MissingFolder { folder });
    }
    let encoded = heatmap::encode_png(image).map_err(|error| OutputError::Encode {
        path: path.to_path_buf(),
        message: error.to_string(),
    })?;
    write_atomically(path, |out| out.write_all(&encoded))
}

/// The folder a file path lives in (`.` for a bare file name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The toolchain's one atomic writer ([`crate::atomic`]), with its errors as output errors.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), OutputError> {
    crate::atomic::write_with(path, write).map_err(|error| match error {
        AtomicError::MissingFolder { folder } => OutputError::MissingFolder { folder },
        AtomicError::NoFileName { path } => OutputError::Io {
            path,
            source: io::Error::other("the output path names no file"),
        },
        AtomicError::Io { path, source } => OutputError::Io { path, source },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    fn grid() -> Result<Grid, crate::grid::GridError> {
        Grid::new([0.0, 0.0, 30.0, 20.0], 3, 2)
    }

    fn temporary_folder(name: &str) -> io::Result<PathBuf> {
        let folder = std::env::temp_dir().join(format!(
            "coco-landscape-output-{name}-{}",
            std::process::id()
        ));
        if folder.exists() {
            fs::remove_dir_all(&folder)?;
        }
        fs::create_dir_all(&folder)?;
        Ok(folder)
    }

    #[test]
    fn formats_by_extension() {
        let format = |name: &str| LandscapeFormat::from_path(Path::new(name));
        assert_eq!(format("a/b.npy"), Some(LandscapeFormat::Npy));
        assert_eq!(format("b.TIF"), Some(LandscapeFormat::GeoTiff));
        assert_eq!(format("b.tiff"), Some(LandscapeFormat::GeoTiff));
        assert_eq!(format("b.csv"), Some(LandscapeFormat::Csv));
        assert_eq!(format("b.png"), Some(LandscapeFormat::Png));
        assert_eq!(format("b.jpg"), None);
        assert_eq!(format("png"), None);
    }

    #[test]
    fn unknown_extension_lists_the_supported_ones() -> Result<(), Box<dyn std::error::Error>> {
        let grid = grid()?;
        let result = write_landscape(
            Path::new("out.jpg"),
            &grid,
            &[0.5; 6],
            &Overlay::default(),
            &LandscapeMeta::default(),
        );
        let message = result.err().map(|error| error.to_string());
        assert_eq!(
            message.as_deref(),
            Some(
                "cannot tell the format of `out.jpg` from its extension; supported: .npy, .tif, \
                 .tiff, .csv, .png"
            )
        );
        Ok(())
    }

    #[test]
    fn missing_folder_is_named_and_leaves_no_file() -> Result<(), Box<dyn std::error::Error>> {
        let grid = grid()?;
        let base = temporary_folder("missing")?;
        let missing = base.join("no-such-folder");
        for extension in ["npy", "tif", "csv", "png"] {
            let path = missing.join(format!("landscape.{extension}"));
            let result = write_landscape(
                &path,
                &grid,
                &[0.5; 6],
                &Overlay::default(),
                &LandscapeMeta::default(),
            );
            match result {
                Err(OutputError::MissingFolder { folder }) => assert_eq!(folder, missing),
                other => return Err(format!("expected a missing folder, got {other:?}").into()),
            }
        }
        assert!(!missing.exists());
        assert_eq!(fs::read_dir(&base)?.count(), 0);
        fs::remove_dir_all(&base)?;
        Ok(())
    }

    #[test]
    fn writes_every_format_and_leaves_no_temporary_file() -> Result<(), Box<dyn std::error::Error>>
    {
        let grid = grid()?;
        let folder = temporary_folder("all")?;
        let values = [0.0, 0.2, 0.4, 0.6, f64::NAN, 1.0];
        let mut names = Vec::new();
        for extension in ["npy", "tif", "csv", "png"] {
            let name = format!("landscape.{extension}");
            write_landscape(
                &folder.join(&name),
                &grid,
                &values,
                &Overlay::default(),
                &LandscapeMeta::default(),
            )?;
            names.push(name);
        }
        // Writing again replaces the file in place.
        write_landscape(
            &folder.join("landscape.csv"),
            &grid,
            &values,
            &Overlay::default(),
            &LandscapeMeta::default(),
        )?;
        let mut listed: Vec<String> = fs::read_dir(&folder)?
            .map(|entry| entry.map(|entry| entry.file_name().to_string_lossy().into_owned()))
            .collect::<Result<_, _>>()?;
        listed.sort();
        names.sort();
        assert_eq!(listed, names);
        fs::remove_dir_all(&folder)?;
        Ok(())
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_leaves_no_temporary_file(
    ) -> Result<(), Box<dyn std::error::Error>> {
        let folder = temporary_folder("failed")?;
        let path = folder.join("landscape.csv");
        fs::write(&path, "old")?;
        let result = write_atomically(&path, |out| {
            out.write_all(b"half a landscape")?;
            Err(io::Error::other("disk full"))
        });
        assert!(matches!(result, Err(OutputError::Io { .. })));
        assert_eq!(fs::read_to_string(&path)?, "old");
        assert_eq!(fs::read_dir(&folder)?.count(), 1);
        fs::remove_dir_all(&folder)?;
        Ok(())
    }

    #[test]
    fn refuses_a_value_count_that_is_not_the_cell_count() -> Result<(), Box<dyn std::error::Error>>
    {
        let grid = grid()?;
        let result = write_landscape(
            Path::new("out.npy"),
            &grid,
            &[0.5; 5],
            &Overlay::default(),
            &LandscapeMeta::default(),
        );
        assert!(matches!(
            result,
            Err(OutputError::ValueCount {
                n_values: 5,
                n_cells: 6
            })
        ));
        Ok(())
    }
}
