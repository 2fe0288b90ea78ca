//! The deterministic relations on one sampled copy of a map, one grid row at a time.
//!
//! `over`: a scanline fill. For the row's centre line `y`, every edge `(a, b)` of a polygon's rings with
//! `(a.y > y) != (b.y > y)` crosses it at one `x`; sorted, the crossings pair up into the spans inside the
//! polygon (even-odd rule, so holes are outside), and the cells whose centres lie in `[x_start, x_end)`
//! are inside. This is the crossing-number point-in-polygon test for every centre of the row at once, in
//! time proportional to the edges that cross the row plus the cells covered. Polygons of one tag are
//! filled one by one into the same row (their union), so overlapping features do not cancel; only the
//! polygons whose y extent can reach the row are visited, through an index of the polygons by height
//! (`row_bands.rs`), so a row's work grows with the polygons near it, not with the whole map.
//!
//! `distance`: 0 inside a polygon of the tag, else the Euclidean distance from the cell centre to the
//! nearest primitive of the tag (polygon edges, line segments, points). A tag with few primitives is
//! searched by brute force; from [`INDEX_THRESHOLD`] on, a bucket grid over the primitives
//! (`buckets.rs`) answers the nearest-neighbour query. `depth`: the depth property of the polygon under
//! the cell centre (the largest where polygons overlap), 0 outside.

use super::buckets::BucketGrid;
use super::row_bands::RowBands;
use super::sample::SampledFeature;
use crate::grid::Grid;
use crate::map::Part;

/// From this many primitives on, the nearest primitive is found through a bucket grid.
pub const INDEX_THRESHOLD: usize = 64;

/// A piece whose distance to a point is measured: a segment or a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Primitive {
    Segment([f64; 2], [f64; 2]),
    Point([f64; 2]),
}

impl Primitive {
    pub fn distance_2(&self, [px, py]: [f64; 2]) -> f64 {
        match *self {
            Primitive::Point([x, y]) => (px - x) * (px - x) + (py - y) * (py - y),
            Primitive::Segment([ax, ay], [bx, by]) => {
                let (dx, dy) = (bx - ax, by - ay);
                let length_2 = dx * dx + dy * dy;
                let t = if length_2 > 0.0 {
                    (((px - ax) * dx + (py - ay) * dy) / length_2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (px - (ax + t * dx), py - (ay + t * dy));
                ex * ex + ey * ey
            }
        }
    }
}

/// One polygon of a sampled copy, with its y extent for skipping rows and its depth property.
#[derive(Clone, Debug)]
struct Polygon {
    rings: Vec<Vec<[f64; 2]>>,
    y_min: f64,
    y_max: f64,
    depth: f64,
}

/// Everything of one tag in one sampled copy that the row kernels read.
#[derive(Debug)]
pub struct TagGeometry {
    polygons: Vec<Polygon>,
    /// The polygons by height, for the scanline fill (`row_bands.rs`).
    row_bands: RowBands,
    primitives: Vec<Primitive>,
    index: Option<BucketGrid>,
    segments: Segments,
}

/// The primitives as segments `a + t d`, `t` in `[0, 1]` (a point has `d = 0`), structure of arrays with
/// `1 / |d|^2` precomputed, so the brute-force loop has no division and no branch per primitive.
#[derive(Debug, Default)]
struct Segments {
    ax: Vec<f64>,
    ay: Vec<f64>,
    dx: Vec<f64>,
    dy: Vec<f64>,
    inverse_length_2: Vec<f64>,
}

impl Segments {
    fn new(primitives: &[Primitive]) -> Segments {
        let mut segments = Segments::default();
        for primitive in primitives {
            let (a, b) = match *primitive {
                Primitive::Segment(a, b) => (a, b),
                Primitive::Point(p) => (p, p),
            };
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let length_2 = dx * dx + dy * dy;
            segments.ax.push(a[0]);
            segments.ay.push(a[1]);
            segments.dx.push(dx);
            segments.dy.push(dy);
            segments
                .inverse_length_2
                .push(if length_2 > 0.0 { 1.0 / length_2 } else { 0.0 });
        }
        segments
    }

    /// The squared distance from `(px, py)` to the nearest segment; `ry[i] = py - ay[i]`.
    fn nearest_2(&self, px: f64, ry: &[f64]) -> f64 {
        let mut best = f64::INFINITY;
        let columns = self
            .ax
            .iter()
            .zip(ry)
            .zip(self.dx.iter().zip(&self.dy))
            .zip(&self.inverse_length_2);
        for (((ax, ry), (dx, dy)), inverse) in columns {
            let rx = px - ax;
            let t = ((rx * dx + ry * dy) * inverse).clamp(0.0, 1.0);
            let (ex, ey) = (rx - t * dx, ry - t * dy);
            let distance_2 = ex * ex + ey * ey;
            if distance_2 < best {
                best = distance_2;
            }
        }
        best
    }
}

impl TagGeometry {
    /// The geometry of the features with tag index `tag`; the primitives and their index for distances
    /// only when `distances` are asked for (a tag read only through `over` or `depth` needs neither).
    pub fn new(features: &[SampledFeature], tag: usize, distances: bool) -> TagGeometry {
        let mut polygons = Vec::new();
        let mut primitives = Vec::new();
        for feature in features.iter().filter(|feature| feature.tag == tag) {
            for part in &feature.parts {
                match part {
                    Part::Polygon(rings) => {
                        let (y_min, y_max) = rings
                            .iter()
                            .flatten()
                            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                                (lo.min(p[1]), hi.max(p[1]))
                            });
                        for ring in rings.iter().filter(|_| distances) {
                            let next = ring.iter().cycle().skip(1);
                            for (a, b) in ring.iter().zip(next) {
                                primitives.push(Primitive::Segment(*a, *b));
                            }
                        }
                        polygons.push(Polygon {
                            rings: rings.clone(),
                            y_min,
                            y_max,
                            depth: feature.depth.unwrap_or(0.0),
                        });
                    }
                    Part::Line(_) | Part::Point(_) if !distances => {}
                    Part::Line(line) => {
                        for pair in line.windows(2) {
                            if let [a, b] = pair {
                                primitives.push(Primitive::Segment(*a, *b));
                            }
                        }
                    }
                    Part::Point(p) => primitives.push(Primitive::Point(*p)),
                }
            }
        }
        let index = (primitives.len() >= INDEX_THRESHOLD).then(|| BucketGrid::new(&primitives));
        let segments = if index.is_none() {
            Segments::new(&primitives)
        } else {
            Segments::default()
        };
        let extents: Vec<(f64, f64)> = polygons.iter().map(|p| (p.y_min, p.y_max)).collect();
        TagGeometry {
            row_bands: RowBands::new(&extents),
            polygons,
            primitives,
            index,
            segments,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.primitives.is_empty()
    }

    /// Marks the cells of row `iy` whose centres lie inside a polygon (`inside`), and, when asked, writes
    /// the depth property of the covering polygon (`depth`, the largest where polygons overlap; 0 outside).
    pub fn fill_row(
        &self,
        grid: &Grid,
        iy: usize,
        inside: &mut [bool],
        mut depth: Option<&mut [f64]>,
        crossings: &mut Vec<f64>,
    ) {
        inside.fill(false);
        if let Some(depth) = depth.as_deref_mut() {
            depth.fill(0.0);
        }
        let y = grid.y_min + (iy as f64 + 0.5) * grid.cell_height();
        for &polygon in self.row_bands.candidates(y) {
            if let Some(polygon) = self.polygons.get(polygon as usize) {
                fill_polygon(polygon, grid, y, inside, depth.as_deref_mut(), crossings);
            }
        }
    }

    /// [`TagGeometry::fill_row`] through every polygon, without the row index (what the index must equal).
    #[cfg(test)]
    fn fill_row_every_polygon(
        &self,
        grid: &Grid,
        iy: usize,
        inside: &mut [bool],
        mut depth: Option<&mut [f64]>,
        crossings: &mut Vec<f64>,
    ) {
        inside.fill(false);
        if let Some(depth) = depth.as_deref_mut() {
            depth.fill(0.0);
        }
        let y = grid.y_min + (iy as f64 + 0.5) * grid.cell_height();
        for polygon in &self.polygons {
            fill_polygon(polygon, grid, y, inside, depth.as_deref_mut(), crossings);
        }
    }

    /// Distances of row `iy`'s cell centres to the tag (0 where `inside`); `f64::INFINITY` for a tag
    /// without features.
    pub fn distance_row(&self, grid: &Grid, iy: usize, inside: &[bool], out: &mut [f64]) {
        let width = grid.cell_width();
        let y = grid.y_min + (iy as f64 + 0.5) * grid.cell_height();
        // The nearest primitive of the previous cell bounds the distance of the next one from above
        // (neighbouring centres are close), so the bucket search stops after the first rings.
        let mut previous: Option<usize> = None;
        let ry: Vec<f64> = self.segments.ay.iter().map(|ay| y - ay).collect();
        for (ix, (value, &is_inside)) in out.iter_mut().zip(inside).enumerate() {
            if is_inside {
                *value = 0.0;
                continue;
            }
            let point = [grid.x_min + (ix as f64 + 0.5) * width, y];
            let distance_2 = match &self.index {
                Some(index) => {
                    let bound = previous
                        .and_then(|idx| Some((self.primitives.get(idx)?.distance_2(point), idx)))
                        .unwrap_or((f64::INFINITY, usize::MAX));
                    let (distance_2, nearest) = index.nearest_2(&self.primitives, point, bound);
                    previous = (nearest != usize::MAX).then_some(nearest);
                    distance_2
                }
                None => self.segments.nearest_2(point[0], &ry),
            };
            *value = distance_2.sqrt();
        }
    }
}

/// One polygon's spans on the row at height `y` into `inside` (and `depth`), unless `y` is outside its
/// extent.
fn fill_polygon(
    polygon: &Polygon,
    grid: &Grid,
    y: f64,
    inside: &mut [bool],
    mut depth: Option<&mut [f64]>,
    crossings: &mut Vec<f64>,
) {
    if y < polygon.y_min || y > polygon.y_max {
        return;
    }
    let width = grid.cell_width();
    crossings.clear();
    for ring in &polygon.rings {
        let next = ring.iter().cycle().skip(1);
        for (a, b) in ring.iter().zip(next) {
            if (a[1] > y) != (b[1] > y) {
                crossings.push(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
            }
        }
    }
    crossings.sort_by(f64::total_cmp);
    for span in crossings.chunks_exact(2) {
        let [x_start, x_end] = [span[0], span[1]];
        let first = first_centre_at_or_after(x_start, grid.x_min, width, grid.n_x);
        let end = first_centre_at_or_after(x_end, grid.x_min, width, grid.n_x);
        if let Some(cells) = inside.get_mut(first..end) {
            cells.fill(true);
        }
        if let Some(cells) = depth.as_deref_mut().and_then(|d| d.get_mut(first..end)) {
            for cell in cells {
                *cell = if *cell == 0.0 {
                    polygon.depth
                } else {
                    cell.max(polygon.depth)
                };
            }
        }
    }
}

/// The first column whose centre `x_min + (ix + 0.5) * width` is at or after `x`, clamped to `[0, n_x]`.
fn first_centre_at_or_after(x: f64, x_min: f64, width: f64, n_x: usize) -> usize {
    let position = ((x - x_min) / width - 0.5).ceil();
    if position <= 0.0 {
        0
    } else if position >= n_x as f64 {
        n_x
    } else {
        position as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridError;

    fn feature(parts: Vec<Part>, depth: Option<f64>) -> SampledFeature {
        SampledFeature {
            tag: 0,
            parts,
            depth,
        }
    }

    /// A 10 x 10 grid of unit cells over [0, 10]^2: centres at 0.5, 1.5, ..., 9.5.
    fn grid() -> Result<Grid, GridError> {
        Grid::new([0.0, 0.0, 10.0, 10.0], 10, 10)
    }

    #[test]
    fn square_with_a_hole_and_distances() -> Result<(), GridError> {
        let grid = grid()?;
        let outer = vec![[2.0, 2.0], [8.0, 2.0], [8.0, 8.0], [2.0, 8.0]];
        let hole = vec![[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]];
        let geometry = TagGeometry::new(
            &[feature(vec![Part::Polygon(vec![outer, hole])], Some(3.0))],
            0,
            true,
        );
        let (mut inside, mut depth, mut distance) = (vec![false; 10], vec![0.0; 10], vec![0.0; 10]);
        let mut scratch = Vec::new();
        // Row 4 (y = 4.5) crosses the hole: inside for x in (2, 4) and (6, 8).
        geometry.fill_row(&grid, 4, &mut inside, Some(&mut depth), &mut scratch);
        let expected = [
            false, false, true, true, false, false, true, true, false, false,
        ];
        assert_eq!(inside, expected);
        assert_eq!(depth, [0.0, 0.0, 3.0, 3.0, 0.0, 0.0, 3.0, 3.0, 0.0, 0.0]);
        geometry.distance_row(&grid, 4, &inside, &mut distance);
        // Centre (0.5, 4.5) is 1.5 from the left edge; (4.5, 4.5) is 0.5 from the hole's left edge.
        assert_eq!(distance, [1.5, 0.5, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.5, 1.5]);
        // Row 0 (y = 0.5): the corner (2, 2) is nearest to (0.5, 0.5): sqrt(1.5^2 + 1.5^2).
        geometry.fill_row(&grid, 0, &mut inside, None, &mut scratch);
        assert!(inside.iter().all(|cell| !cell));
        geometry.distance_row(&grid, 0, &inside, &mut distance);
        assert!((distance[0] - 4.5_f64.sqrt()).abs() < 1e-12);
        assert!((distance[4] - 1.5).abs() < 1e-12);
        Ok(())
    }

    #[test]
    fn lines_points_and_the_index_agree_with_brute_force() -> Result<(), GridError> {
        let grid = grid()?;
        let line = Part::Line(vec![[0.0, 5.0], [10.0, 5.0]]);
        let geometry = TagGeometry::new(
            &[feature(vec![line, Part::Point([1.0, 1.0])], None)],
            0,
            true,
        );
        let inside = vec![false; 10];
        let mut distance = vec![0.0; 10];
        geometry.distance_row(&grid, 0, &inside, &mut distance);
        assert!((distance[0] - 0.5_f64.sqrt()).abs() < 1e-12);
        assert_eq!(distance[5], 4.5);
        // Many small squares: the bucket grid answers, and must agree with the brute-force minimum.
        let squares: Vec<SampledFeature> = (0..30)
            .map(|k| {
                let (x, y) = ((k % 6) as f64 * 1.7 + 0.1, (k / 6) as f64 * 1.9 + 0.2);
                let ring = vec![[x, y], [x + 0.3, y], [x + 0.3, y + 0.4], [x, y + 0.4]];
                feature(vec![Part::Polygon(vec![ring])], None)
            })
            .collect();
        let indexed = TagGeometry::new(&squares, 0, true);
        assert!(indexed.index.is_some());
        for iy in 0..10 {
            indexed.distance_row(&grid, iy, &inside, &mut distance);
            for (ix, value) in distance.iter().enumerate() {
                let point = grid.centre(iy * 10 + ix);
                let brute = indexed
                    .primitives
                    .iter()
                    .map(|primitive| primitive.distance_2(point))
                    .fold(f64::INFINITY, f64::min)
                    .sqrt();
                assert!((value - brute).abs() < 1e-12);
            }
        }
        let empty = TagGeometry::new(&[], 0, true);
        let mut empty_inside = vec![true; 10];
        empty.fill_row(&grid, 3, &mut empty_inside, None, &mut Vec::new());
        assert!(empty_inside.iter().all(|cell| !cell));
        empty.distance_row(&grid, 0, &inside, &mut distance);
        assert!(distance.iter().all(|d| d.is_infinite()));
        Ok(())
    }

    #[test]
    fn the_row_index_fills_what_every_polygon_fills() -> Result<(), GridError> {
        // Small and tall polygons, overlapping, with negative and positive depths (their order matters
        // where they overlap), one with a hole, one degenerate (a horizontal sliver), off-grid ones.
        let grid = Grid::new([0.0, 0.0, 10.0, 10.0], 37, 41)?;
        let mut features: Vec<SampledFeature> = (0..200)
            .map(|k| {
                let x = (k * 37 % 101) as f64 / 10.0 - 0.3;
                let y = (k * 53 % 97) as f64 / 9.0 - 0.5;
                let (w, h) = (0.2 + (k % 7) as f64 * 0.3, 0.1 + (k % 11) as f64 * 0.45);
                let ring = vec![
                    [x, y],
                    [x + w, y + 0.1 * h],
                    [x + 0.8 * w, y + h],
                    [x, y + 0.9 * h],
                ];
                let depth = [1.0, -2.0, 3.5, 0.0, -0.5][k % 5];
                feature(vec![Part::Polygon(vec![ring])], Some(depth))
            })
            .collect();
        let outer = vec![[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]];
        let hole = vec![[3.0, 3.0], [7.0, 3.0], [7.0, 7.0], [3.0, 7.0]];
        features.push(feature(vec![Part::Polygon(vec![outer, hole])], Some(-1.0)));
        features.push(feature(
            vec![Part::Polygon(vec![vec![
                [0.0, 5.0],
                [10.0, 5.0],
                [5.0, 5.0],
            ]])],
            Some(2.0),
        ));
        features.push(feature(
            vec![Part::Polygon(vec![vec![
                [2.0, 20.0],
                [3.0, 20.0],
                [3.0, 21.0],
            ]])],
            None,
        ));
        let geometry = TagGeometry::new(&features, 0, true);
        let over_only = TagGeometry::new(&features, 0, false);
        assert!(over_only.primitives.is_empty() && over_only.index.is_none());
        let n_x = grid.n_x;
        let (mut inside, mut depth) = (vec![false; n_x], vec![0.0; n_x]);
        let (mut inside_all, mut depth_all) = (vec![false; n_x], vec![0.0; n_x]);
        let (mut crossings, mut filled) = (Vec::new(), 0);
        for iy in 0..grid.n_y {
            geometry.fill_row(&grid, iy, &mut inside, Some(&mut depth), &mut crossings);
            geometry.fill_row_every_polygon(
                &grid,
                iy,
                &mut inside_all,
                Some(&mut depth_all),
                &mut crossings,
            );
            assert_eq!(inside, inside_all, "row {iy}");
            over_only.fill_row(&grid, iy, &mut inside_all, None, &mut crossings);
            assert_eq!(inside, inside_all, "row {iy} without distances");
            let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&depth), bits(&depth_all), "row {iy}");
            filled += inside.iter().filter(|cell| **cell).count();
            // Fewer polygons are visited than there are.
            let y = grid.y_min + (iy as f64 + 0.5) * grid.cell_height();
            assert!(geometry.row_bands.candidates(y).len() < geometry.polygons.len());
        }
        assert!(filled > 100);
        Ok(())
    }
}
