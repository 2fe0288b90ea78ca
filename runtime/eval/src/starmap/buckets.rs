//! A uniform bucket grid over the primitives of one tag, for nearest-primitive distance queries.
//!
//! The primitives' bounding box is cut into square buckets about one primitive's spacing wide
//! (`side = sqrt(area / n)`, at most 1024 buckets a side); every primitive is listed in each bucket its
//! bounding box touches. A query at `p` starts from the bucket of `p` (the nearest bucket when `p` lies
//! outside the box) and visits rings of buckets at Chebyshev distance `r = 0, 1, 2, ...`, keeping the
//! smallest squared distance; it stops once `(r - 1) * side` (a lower bound on the distance from `p` to
//! any bucket of ring `r`: true inside the box, and outside it too since the projection onto a convex
//! box only brings points closer) is at least the best distance found, or the rings cover the grid;
//! within a ring, a bucket whose box is farther than the best distance is skipped. An upper bound known
//! in advance (the previous cell's nearest primitive) prunes from the first ring on, so a typical query
//! reads the few buckets that the disc around the previous answer touches.
//!
//! The answer is the minimum of `Primitive::distance_2` over all primitives, the same number an exhaustive
//! search (or the R-tree this replaces) gives; only the order of the work differs. Compared with walking
//! an R-tree it touches a few contiguous buckets per cell instead of descending nodes, which is what made
//! 2,500 features cost half a second at 300 x 300.

use super::raster::Primitive;

/// Most buckets along one side.
const MAX_SIDE: usize = 1024;

#[derive(Debug, Clone)]
pub struct BucketGrid {
    x0: f64,
    y0: f64,
    side: f64,
    n_x: usize,
    n_y: usize,
    /// Bucket `b` lists `items[starts[b]..starts[b + 1]]`.
    starts: Vec<u32>,
    items: Vec<u32>,
}

fn envelope(primitive: &Primitive) -> [f64; 4] {
    match *primitive {
        Primitive::Point([x, y]) => [x, y, x, y],
        Primitive::Segment([ax, ay], [bx, by]) => [ax.min(bx), ay.min(by), ax.max(bx), ay.max(by)],
    }
}

impl BucketGrid {
    pub fn new(primitives: &[Primitive]) -> BucketGrid {
        let [mut x0, mut y0, mut x1, mut y1] = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for primitive in primitives {
            let [a, b, c, d] = envelope(primitive);
            (x0, y0, x1, y1) = (x0.min(a), y0.min(b), x1.max(c), y1.max(d));
        }
        if !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite()) {
            (x0, y0, x1, y1) = (0.0, 0.0, 0.0, 0.0);
        }
        let (width, height) = ((x1 - x0).max(0.0), (y1 - y0).max(0.0));
        let n = primitives.len().max(1) as f64;
        let extent = width.max(height);
        let mut side = (width.max(extent * 1e-3) * height.max(extent * 1e-3) / n).sqrt();
        if !(side.is_finite() && side > 0.0) {
            side = 1.0;
        }
        // At most MAX_SIDE buckets a side, every point of the box inside its nominal bucket.
        side = side.max(extent / (MAX_SIDE - 1) as f64);
        let n_x = ((width / side).floor() as usize + 1).min(MAX_SIDE);
        let n_y = ((height / side).floor() as usize + 1).min(MAX_SIDE);
        let bucket_range = |lo: f64, hi: f64, origin: f64, count: usize| {
            let first = ((lo - origin) / side).floor().max(0.0) as usize;
            let last = ((hi - origin) / side).floor().max(0.0) as usize;
            first.min(count - 1)..=last.min(count - 1)
        };
        let mut counts = vec![0u32; n_x * n_y + 1];
        let each_bucket = |primitive: &Primitive, f: &mut dyn FnMut(usize)| {
            let [a, b, c, d] = envelope(primitive);
            for iy in bucket_range(b, d, y0, n_y) {
                for ix in bucket_range(a, c, x0, n_x) {
                    f(iy * n_x + ix);
                }
            }
        };
        for primitive in primitives {
            each_bucket(primitive, &mut |bucket| counts[bucket + 1] += 1);
        }
        for idx in 1..counts.len() {
            counts[idx] += counts[idx - 1];
        }
        let starts = counts.clone();
        let mut items = vec![0u32; counts.last().copied().unwrap_or(0) as usize];
        for (idx, primitive) in primitives.iter().enumerate() {
            each_bucket(primitive, &mut |bucket| {
                let slot = &mut counts[bucket];
                if let Some(item) = items.get_mut(*slot as usize) {
                    *item = u32::try_from(idx).unwrap_or(u32::MAX);
                }
                *slot += 1;
            });
        }
        BucketGrid {
            x0,
            y0,
            side,
            n_x,
            n_y,
            starts,
            items,
        }
    }

    /// The smallest squared distance from `point` to a primitive, and that primitive's index, starting
    /// from the known squared distance `bound` of primitive `bound_idx` (`f64::INFINITY` if none).
    pub fn nearest_2(
        &self,
        primitives: &[Primitive],
        point: [f64; 2],
        bound: (f64, usize),
    ) -> (f64, usize) {
        let (mut best, mut best_idx) = bound;
        let clamp = |value: f64, count: usize| (value.floor().max(0.0) as usize).min(count - 1);
        let bx = clamp((point[0] - self.x0) / self.side, self.n_x);
        let by = clamp((point[1] - self.y0) / self.side, self.n_y);
        let max_ring = self.n_x.max(self.n_y);
        for ring in 0..=max_ring {
            if ring >= 1 {
                let lower = (ring - 1) as f64 * self.side;
                if lower * lower >= best {
                    break;
                }
            }
            let (x_lo, x_hi) = (bx.saturating_sub(ring), (bx + ring).min(self.n_x - 1));
            let (y_lo, y_hi) = (by.saturating_sub(ring), (by + ring).min(self.n_y - 1));
            for iy in y_lo..=y_hi {
                let on_edge_row = iy + ring == by || iy == by + ring;
                let xs: &mut dyn Iterator<Item = usize> = if on_edge_row {
                    &mut (x_lo..=x_hi)
                } else {
                    // Only the two ends of the row belong to the ring (if they exist).
                    &mut [
                        bx.checked_sub(ring),
                        Some(bx + ring).filter(|x| *x < self.n_x),
                    ]
                    .into_iter()
                    .flatten()
                };
                for ix in xs {
                    // Skip a bucket whose box is no closer than the best distance so far.
                    let box_x = self.x0 + ix as f64 * self.side;
                    let box_y = self.y0 + iy as f64 * self.side;
                    let dx = (box_x - point[0])
                        .max(point[0] - (box_x + self.side))
                        .max(0.0);
                    let dy = (box_y - point[1])
                        .max(point[1] - (box_y + self.side))
                        .max(0.0);
                    if dx * dx + dy * dy > best {
                        continue;
                    }
                    let bucket = iy * self.n_x + ix;
                    let (Some(start), Some(end)) =
                        (self.starts.get(bucket), self.starts.get(bucket + 1))
                    else {
                        continue;
                    };
                    for &item in self
                        .items
                        .get(*start as usize..*end as usize)
                        .unwrap_or(&[])
                    {
                        if let Some(primitive) = primitives.get(item as usize) {
                            let distance_2 = primitive.distance_2(point);
                            if distance_2 < best {
                                best = distance_2;
                                best_idx = item as usize;
                            }
                        }
                    }
                }
            }
        }
        (best, best_idx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn brute_force(primitives: &[Primitive], point: [f64; 2]) -> f64 {
        primitives
            .iter()
            .map(|primitive| primitive.distance_2(point))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn nearest_equals_the_exhaustive_minimum_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for round in 0..32 {
            let n = [1, 2, 70, 500, 3000][round % 5];
            let spread = [0.0, 1.0, 10.0][round % 3];
            // The last two rounds: a long thin strip, which hits the limit of buckets a side.
            let (n, x_spread, y_spread) = if round >= 30 {
                (3000, 3000.0, 0.01)
            } else {
                (n, spread, spread * 0.3)
            };
            let primitives: Vec<Primitive> = (0..n)
                .map(|_| {
                    let a = [
                        rng.random_range(0.0..=x_spread),
                        rng.random_range(0.0..=y_spread),
                    ];
                    if rng.random_bool(0.2) {
                        Primitive::Point(a)
                    } else {
                        let b = [
                            a[0] + rng.random_range(-0.5..0.5),
                            a[1] + rng.random_range(-0.5..0.5),
                        ];
                        Primitive::Segment(a, b)
                    }
                })
                .collect();
            let grid = BucketGrid::new(&primitives);
            let mut previous = (f64::INFINITY, usize::MAX);
            for _ in 0..300 {
                // Points inside and far outside the primitives' box.
                let point = [
                    rng.random_range(-5.0..15.0 + x_spread),
                    rng.random_range(-5.0..8.0),
                ];
                let expected = brute_force(&primitives, point);
                let bound = primitives
                    .get(previous.1)
                    .map_or((f64::INFINITY, usize::MAX), |p| {
                        (p.distance_2(point), previous.1)
                    });
                let (found, idx) = grid.nearest_2(&primitives, point, bound);
                assert_eq!(
                    found.to_bits(),
                    expected.to_bits(),
                    "round {round} {point:?}"
                );
                assert_eq!(primitives[idx].distance_2(point).to_bits(), found.to_bits());
                previous = (found, idx);
            }
        }
    }
}
