//! An index of a tag's polygons by height, so that the scanline fill of one row visits only the polygons
//! whose y extent can contain it instead of every polygon of the map.
//!
//! The y range covered by the polygons is cut into equal horizontal bands and each polygon is listed in
//! every band its extent `[y_min, y_max]` touches, in polygon order. A row at height `y` takes the list of
//! the band containing `y`; the fill still tests each listed polygon's extent, so it fills exactly the
//! polygons it filled before, in the same order (which matters for `depth` where polygons overlap), and
//! the row's result is the same bit for bit. The band of `y` and the bands of an extent come from the same
//! monotone expression `floor((y - lo) * scale)`, so a polygon whose extent contains `y` is always in
//! `y`'s band. A polygon with a non-finite extent (no such map is read, but a transform could make one)
//! compares false with every `y` and was never skipped; it is listed in every band and for rows outside
//! the range as well.
//!
//! How many bands: as many as polygons (so a band holds about one polygon's worth of rows), but no more
//! than keeps the entries within about four per polygon when the polygons are tall, so a map of large
//! overlapping polygons does not grow the index quadratically.

/// Polygon indices per horizontal band (`entries[starts[b]..starts[b + 1]]`).
#[derive(Debug, Default)]
pub struct RowBands {
    lo: f64,
    scale: f64,
    n_bands: usize,
    starts: Vec<u32>,
    entries: Vec<u32>,
    /// Polygons with a non-finite extent: the candidates of a row outside every band.
    unbounded: Vec<u32>,
}

impl RowBands {
    /// The index of polygons with extents `extents[i] = (y_min, y_max)`.
    pub fn new(extents: &[(f64, f64)]) -> RowBands {
        let finite = |&(y_min, y_max): &(f64, f64)| y_min.is_finite() && y_max.is_finite();
        let unbounded: Vec<u32> = (0..extents.len())
            .filter(|&idx| !finite(&extents[idx]))
            .map(to_u32)
            .collect();
        let (lo, hi) = extents.iter().filter(|extent| finite(extent)).fold(
            (f64::INFINITY, f64::NEG_INFINITY),
            |(lo, hi), (y_min, y_max)| (lo.min(*y_min), hi.max(*y_max)),
        );
        if lo > hi {
            return RowBands {
                unbounded,
                ..RowBands::default()
            };
        }
        let range = hi - lo;
        let tall: f64 = extents
            .iter()
            .filter(|extent| finite(extent))
            .map(|(y_min, y_max)| (y_max - y_min).max(0.0))
            .sum();
        let by_count = extents.len().max(1) as f64;
        let by_height = if tall > 0.0 {
            3.0 * by_count * range / tall
        } else {
            by_count
        };
        let n_bands = by_count.min(by_height).clamp(1.0, 65_536.0) as usize;
        let scale = if range > 0.0 {
            n_bands as f64 / range
        } else {
            0.0
        };
        let mut bands = RowBands {
            lo,
            scale,
            n_bands,
            starts: Vec::new(),
            entries: Vec::new(),
            unbounded,
        };
        // Count, then place, so that every band's list is in polygon order without sorting.
        let mut counts = vec![0u32; n_bands + 1];
        let span = |bands: &RowBands, extent: &(f64, f64)| {
            if finite(extent) {
                bands.band(extent.0)..=bands.band(extent.1)
            } else {
                0..=n_bands - 1
            }
        };
        for extent in extents {
            for band in span(&bands, extent) {
                counts[band + 1] += 1;
            }
        }
        for band in 0..n_bands {
            counts[band + 1] += counts[band];
        }
        let mut next = counts.clone();
        bands.entries = vec![0; counts[n_bands] as usize];
        for (idx, extent) in extents.iter().enumerate() {
            for band in span(&bands, extent) {
                let slot = &mut next[band];
                if let Some(entry) = bands.entries.get_mut(*slot as usize) {
                    *entry = to_u32(idx);
                }
                *slot += 1;
            }
        }
        bands.starts = counts;
        bands
    }

    /// The band of height `y` (clamped into the range).
    fn band(&self, y: f64) -> usize {
        let position = ((y - self.lo) * self.scale).floor();
        if position >= 0.0 {
            (position as usize).min(self.n_bands.saturating_sub(1))
        } else {
            0
        }
    }

    /// The polygons a row at height `y` may cross, in polygon order.
    pub fn candidates(&self, y: f64) -> &[u32] {
        let in_range =
            self.n_bands > 0 && y >= self.lo && (y - self.lo) * self.scale <= self.n_bands as f64;
        if !in_range {
            return &self.unbounded;
        }
        let band = self.band(y);
        match (self.starts.get(band), self.starts.get(band + 1)) {
            (Some(&start), Some(&end)) => self
                .entries
                .get(start as usize..end as usize)
                .unwrap_or(&[]),
            _ => &self.unbounded,
        }
    }
}

fn to_u32(value: usize) -> u32 {
    u32::try_from(value).unwrap_or(u32::MAX)
}
