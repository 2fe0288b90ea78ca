//! Doubt-calibrated landscapes: `P_θ(C | x) = E_d[P(C | x + d)]`, the compliance landscape averaged over
//! where the agent really ends up when it aims at x.
//!
//! Direction: the logs record e = target - estimate, so an agent aiming at x is at `x - e`; the
//! displacement is `d = -e` and its density is `δ(-d | θ)`. For a fixed θ the calibrated landscape is the
//! correlation of the landscape with that density, and two methods compute it:
//!
//! - `fft` (default, deterministic): the density is evaluated on the grid's own offsets (integer multiples of
//!   the cell size) over a box found from 512 samples of the model (their 0.2 % to 99.8 % quantiles per axis),
//!   widened by half its size on each side, and never wider than the grid (a larger displacement reads
//!   the same outside value). The density is evaluated on three nested lattices of at most 40 x 40
//!   nodes (spanning the 0.2-99.8 %, 2-98 % and 20-80 % quantile boxes, each widened the same way) and
//!   interpolated bilinearly onto each offset from the finest lattice that covers it: the core of a
//!   real error density is sharp (hovering rows within 2 cm) while its tails reach metres (crashes), and
//!   this keeps the number of density evaluations fixed at any grid resolution. Outer rows and columns are then cut while the mass they hold stays below `tolerance` in
//!   total, and the kernel is renormalised to sum 1; the mass the box held before renormalising is
//!   reported (`kernel_mass`, ~1 when the box was wide enough). The landscape is padded by the outside rule
//!   and correlated with the kernel by a 2-D FFT (rustfft), so the cost is O(N log N) in the padded size
//!   instead of N times the kernel size.
//! - `mc`: the paper's Monte Carlo: K displacements drawn from the model (the same K for every cell, so the
//!   per-cell standard error is the sample standard deviation over sqrt K), the landscape read at `x + d`
//!   by bilinear interpolation between cell centres.
//!
//! Outside rule: a displacement that leaves the grid reads `Outside::Border` (default), the landscape's
//! value at the nearest border cell (the map is assumed to continue as it is at its edge), or
//! `Outside::Value(p)`, a user-given probability (0 says "off the map is never compliant"). In the FFT method
//! a cell offset outside the index range is outside; in Monte Carlo a point outside the grid's rectangle.

use crate::error::DoubtError;
use crate::model::DoubtModel;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// A landscape on a regular grid: row-major, index `iy * n_x + ix`, row 0 the southern row (the
/// convention of `coco_runtime::grid::Grid`, whose cell width and height are the cell sizes here).
#[derive(Clone, Copy, Debug)]
pub struct Raster<'a> {
    pub values: &'a [f64],
    pub n_x: usize,
    pub n_y: usize,
    pub cell_width: f64,
    pub cell_height: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outside {
    Border,
    Value(f64),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    Fft,
    MonteCarlo { samples: usize },
}

impl Method {
    pub fn parse(text: &str, samples: usize) -> Result<Method, DoubtError> {
        match text {
            "fft" => Ok(Method::Fft),
            "mc" => Ok(Method::MonteCarlo { samples }),
            other => Err(DoubtError::Usage(format!(
                "--doubt-method: unknown method `{other}` (expected fft or mc)"
            ))),
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct CalibrationConfig {
    pub method: Method,
    pub outside: Outside,
    /// Mass the FFT kernel may lose at its border.
    pub tolerance: f64,
    pub seed: u64,
}

impl Default for CalibrationConfig {
    fn default() -> CalibrationConfig {
        CalibrationConfig {
            method: Method::Fft,
            outside: Outside::Border,
            tolerance: 1e-3,
            seed: 0,
        }
    }
}

/// A calibrated landscape.
#[derive(Clone, Debug)]
pub struct Calibrated {
    pub values: Vec<f64>,
    /// Monte Carlo only: the standard error of each cell.
    pub standard_error: Option<Vec<f64>>,
    /// FFT only: the kernel's size in cells (x, y) after the cut.
    pub kernel_size: (usize, usize),
    /// FFT only: the density mass on the evaluated box before renormalising.
    pub kernel_mass: f64,
}

/// The FFT kernel: weights over offsets `dx in dx_min..=dx_max`, `dy in dy_min..=dy_max`, row-major in dy.
#[derive(Clone, Debug)]
pub struct Kernel {
    pub dx_min: i64,
    pub dy_min: i64,
    pub width: usize,
    pub height: usize,
    pub weights: Vec<f64>,
    pub mass: f64,
}

/// Nodes per axis of each evaluation lattice.
const MAX_LATTICE: usize = 40;
/// Samples that place the lattices (in two seeded halves drawn in parallel).
const EXTENT_SAMPLES: usize = 512;
/// Quantile ranges of the nested lattices, coarse to fine: the outer one spans (almost) all the mass, the
/// inner ones resolve the core, which for real flights is far sharper than the tails (hover rows within
/// 2 cm, crash rows metres away).
const LATTICE_QUANTILES: [(f64, f64); 3] = [(0.002, 0.998), (0.02, 0.98), (0.2, 0.8)];

/// One evaluation lattice: `nodes` x `nodes` density values over offsets `lo..=hi` (cells) per axis.
struct Lattice {
    lo: [i64; 2],
    hi: [i64; 2],
    nodes: [usize; 2],
    densities: Vec<f64>,
}

impl Lattice {
    fn contains(&self, offset: [i64; 2]) -> bool {
        (0..2).all(|axis| offset[axis] >= self.lo[axis] && offset[axis] <= self.hi[axis])
    }

    /// The node coordinate of an offset along one axis: (lower node, upper node, fraction).
    fn coordinate(&self, offset: i64, axis: usize) -> (usize, usize, f64) {
        let count = (self.hi[axis] - self.lo[axis]) as usize + 1;
        let nodes = self.nodes[axis];
        let idx = (offset - self.lo[axis]) as usize;
        if nodes == count {
            return (idx, idx, 0.0);
        }
        let position = idx as f64 * (nodes - 1) as f64 / (count - 1) as f64;
        let lower = (position.floor() as usize).min(nodes - 2);
        (lower, lower + 1, position - lower as f64)
    }

    fn interpolate(&self, offset: [i64; 2]) -> f64 {
        let (x0, x1, fx) = self.coordinate(offset[0], 0);
        let (y0, y1, fy) = self.coordinate(offset[1], 1);
        let n = self.nodes[0];
        let d = &self.densities;
        (1.0 - fy) * ((1.0 - fx) * d[y0 * n + x0] + fx * d[y0 * n + x1])
            + fy * ((1.0 - fx) * d[y1 * n + x0] + fx * d[y1 * n + x1])
    }
}

/// The displacement density on the grid's offsets, cut and renormalised. Offsets are limited to the
/// grid's own size (`max_offset`): a larger displacement reads the same outside value as the largest one.
pub fn build_kernel(
    model: &dyn DoubtModel,
    context: &[f64],
    cell_size: [f64; 2],
    max_offset: [i64; 2],
    tolerance: f64,
    seed: u64,
) -> Result<Kernel, DoubtError> {
    let samples: Vec<[f64; 2]> = (0..2u64)
        .into_par_iter()
        .flat_map_iter(|half| {
            let mut rng = ChaCha8Rng::seed_from_u64((seed ^ 0x6b65_726e).wrapping_add(half));
            model.sample(EXTENT_SAMPLES / 2, context, &mut rng)
        })
        .collect();
    // Displacements d = -e in cells, sorted per axis for the quantiles.
    let mut sorted: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    for (axis, values) in sorted.iter_mut().enumerate() {
        *values = samples
            .iter()
            .map(|sample| -sample[axis] / cell_size[axis])
            .collect();
        if values.iter().any(|value| !value.is_finite()) {
            return Err(DoubtError::Training(
                "the doubt model produced a non-finite sample".to_string(),
            ));
        }
        values.sort_by(f64::total_cmp);
    }
    let quantile = |axis: usize, q: f64| {
        let values = &sorted[axis];
        values[((values.len() - 1) as f64 * q).round() as usize]
    };
    // Each lattice spans its quantile range widened by half that range on each side (and at least one cell
    // around the zero offset), within the grid's size.
    let mut boxes: Vec<([i64; 2], [i64; 2])> = Vec::new();
    for (q_lo, q_hi) in LATTICE_QUANTILES {
        let mut lo = [0i64; 2];
        let mut hi = [0i64; 2];
        for axis in 0..2 {
            let (a, b) = (quantile(axis, q_lo), quantile(axis, q_hi));
            let margin = 0.5 * (b - a);
            lo[axis] = ((a - margin).floor() as i64).clamp(-max_offset[axis], -1);
            hi[axis] = ((b + margin).ceil() as i64).clamp(1, max_offset[axis]);
        }
        boxes.push((lo, hi));
    }
    let (outer_lo, outer_hi) = boxes[0];
    let mut lattices: Vec<Lattice> = Vec::new();
    for (lo, hi) in boxes {
        // A coarser lattice that already has a node at every offset makes the finer ones pointless.
        if lattices.last().is_some_and(|coarser| {
            (0..2).all(|axis| coarser.nodes[axis] as i64 == coarser.hi[axis] - coarser.lo[axis] + 1)
        }) {
            break;
        }
        let nodes = [
            ((hi[0] - lo[0]) as usize + 1).min(MAX_LATTICE),
            ((hi[1] - lo[1]) as usize + 1).min(MAX_LATTICE),
        ];
        let mut errors = Vec::with_capacity(nodes[0] * nodes[1]);
        for node_y in 0..nodes[1] {
            for node_x in 0..nodes[0] {
                let position = |node: usize, axis: usize| {
                    let count = (hi[axis] - lo[axis]) as f64;
                    let step = if nodes[axis] > 1 {
                        count / (nodes[axis] - 1) as f64
                    } else {
                        0.0
                    };
                    (lo[axis] as f64 + node as f64 * step) * cell_size[axis]
                };
                errors.push([-position(node_x, 0), -position(node_y, 1)]);
            }
        }
        let densities: Vec<f64> = errors
            .par_chunks(512)
            .flat_map_iter(|chunk| {
                model
                    .log_prob(chunk, context)
                    .into_iter()
                    .map(|log_density| {
                        if log_density.is_finite() {
                            log_density.exp()
                        } else {
                            0.0
                        }
                    })
            })
            .collect();
        lattices.push(Lattice {
            lo,
            hi,
            nodes,
            densities,
        });
    }
    let width = (outer_hi[0] - outer_lo[0]) as usize + 1;
    let height = (outer_hi[1] - outer_lo[1]) as usize + 1;
    let cell_area = cell_size[0] * cell_size[1];
    let mut weights = vec![0.0; width * height];
    weights
        .par_chunks_mut(width)
        .enumerate()
        .for_each(|(row, weights_row)| {
            let dy = outer_lo[1] + row as i64;
            for (col, weight) in weights_row.iter_mut().enumerate() {
                let offset = [outer_lo[0] + col as i64, dy];
                // The finest lattice that covers the offset.
                let lattice = lattices
                    .iter()
                    .rev()
                    .find(|lattice| lattice.contains(offset))
                    .unwrap_or(&lattices[0]);
                *weight = lattice.interpolate(offset) * cell_area;
            }
        });
    let mass: f64 = weights.iter().sum();
    if !(mass.is_finite() && mass > 0.0) {
        return Err(DoubtError::Training(
            "the doubt density has no mass on the grid's offsets (cells far larger than the error?)"
                .to_string(),
        ));
    }
    let mut kernel = Kernel {
        dx_min: outer_lo[0],
        dy_min: outer_lo[1],
        width,
        height,
        weights,
        mass,
    };
    cut_kernel(&mut kernel, tolerance * mass);
    let total: f64 = kernel.weights.iter().sum();
    kernel
        .weights
        .iter_mut()
        .for_each(|weight| *weight /= total);
    Ok(kernel)
}

/// Removes outer rows and columns, the lightest edge first, while the removed mass stays within `budget`
/// and the zero offset stays inside. Row and column sums are kept up to date, so this is linear in the
/// kernel size per removed edge.
fn cut_kernel(kernel: &mut Kernel, budget: f64) {
    let (w, h) = (kernel.width, kernel.height);
    let weight = |col: usize, row: usize| kernel.weights[row * w + col];
    let mut row_sums: Vec<f64> = (0..h)
        .map(|row| (0..w).map(|col| weight(col, row)).sum())
        .collect();
    let mut col_sums: Vec<f64> = (0..w)
        .map(|col| (0..h).map(|row| weight(col, row)).sum())
        .collect();
    // The window [x0, x1) x [y0, y1) of the original kernel that is kept.
    let (mut x0, mut x1, mut y0, mut y1) = (0usize, w, 0usize, h);
    let zero = [(-kernel.dx_min) as usize, (-kernel.dy_min) as usize];
    let mut removed = 0.0;
    loop {
        let mut candidates: Vec<(f64, u8)> = Vec::new();
        if x0 + 1 < zero[0] {
            candidates.push((col_sums[x0], 0));
        }
        if x1 > zero[0] + 2 {
            candidates.push((col_sums[x1 - 1], 1));
        }
        if y0 + 1 < zero[1] {
            candidates.push((row_sums[y0], 2));
        }
        if y1 > zero[1] + 2 {
            candidates.push((row_sums[y1 - 1], 3));
        }
        let Some(&(mass, edge)) = candidates.iter().min_by(|a, b| a.0.total_cmp(&b.0)) else {
            break;
        };
        if removed + mass > budget {
            break;
        }
        removed += mass;
        match edge {
            0 | 1 => {
                let col = if edge == 0 { x0 } else { x1 - 1 };
                for (row, sum) in row_sums.iter_mut().enumerate().take(y1).skip(y0) {
                    *sum -= weight(col, row);
                }
                if edge == 0 {
                    x0 += 1;
                } else {
                    x1 -= 1;
                }
            }
            _ => {
                let row = if edge == 2 { y0 } else { y1 - 1 };
                for (col, sum) in col_sums.iter_mut().enumerate().take(x1).skip(x0) {
                    *sum -= weight(col, row);
                }
                if edge == 2 {
                    y0 += 1;
                } else {
                    y1 -= 1;
                }
            }
        }
    }
    let mut kept = Vec::with_capacity((x1 - x0) * (y1 - y0));
    for row in y0..y1 {
        kept.extend_from_slice(&kernel.weights[row * w + x0..row * w + x1]);
    }
    kernel.weights = kept;
    kernel.dx_min += x0 as i64;
    kernel.dy_min += y0 as i64;
    kernel.width = x1 - x0;
    kernel.height = y1 - y0;
}

/// A calibration made ready before its landscape exists: the model's context and, for the FFT method,
/// its kernel, which fixes the size of the FFT's buffers. `coco eval --doubt` counts
/// [`Prepared::estimated_bytes`] against its memory budget before it samples the StaR Map.
pub struct Prepared<'m> {
    model: &'m dyn DoubtModel,
    context: Vec<f64>,
    config: CalibrationConfig,
    n_x: usize,
    n_y: usize,
    kernel: Option<Kernel>,
}

/// Prepares the calibration of a landscape on an `n_x` x `n_y` grid of cells `cell_size` (metres): the FFT
/// kernel is built here (it depends on the model, the context and the grid, not on the values).
pub fn prepare<'m>(
    model: &'m dyn DoubtModel,
    context: Vec<f64>,
    [n_x, n_y]: [usize; 2],
    cell_size: [f64; 2],
    config: &CalibrationConfig,
) -> Result<Prepared<'m>, DoubtError> {
    if n_x == 0 || n_y == 0 {
        return Err(DoubtError::Usage(format!(
            "a {n_x}x{n_y} grid has no cell to calibrate"
        )));
    }
    if context.len() != model.schema().context_width() {
        return Err(DoubtError::Schema(format!(
            "the context has {} entries, the model's schema ({}) needs {}",
            context.len(),
            model.schema().describe(),
            model.schema().context_width()
        )));
    }
    let kernel = match config.method {
        Method::Fft => Some(build_kernel(
            model,
            &context,
            cell_size,
            [n_x as i64, n_y as i64],
            config.tolerance,
            config.seed,
        )?),
        Method::MonteCarlo { samples: 0 } => {
            return Err(DoubtError::Usage(
                "--doubt-samples must be at least 1".to_string(),
            ))
        }
        Method::MonteCarlo { .. } => None,
    };
    Ok(Prepared {
        model,
        context,
        config: *config,
        n_x,
        n_y,
        kernel,
    })
}

impl Prepared<'_> {
    /// The bytes the calibration allocates beside the landscape it reads, at their peak: for the FFT the
    /// padded signal and filter and the transposed copy of one 2-D pass (16-byte complex numbers each) and
    /// the calibrated values; for Monte Carlo the displacements and the values with their standard errors.
    pub fn estimated_bytes(&self) -> usize {
        let cells = self.n_x.saturating_mul(self.n_y);
        match (&self.kernel, self.config.method) {
            (Some(kernel), _) => {
                let (rows, cols) = fft_shape(self.n_x, self.n_y, kernel);
                let complex = std::mem::size_of::<Complex<f64>>();
                rows.saturating_mul(cols)
                    .saturating_mul(3 * complex)
                    .saturating_add(cells.saturating_mul(8))
            }
            (None, Method::MonteCarlo { samples }) => samples
                .saturating_mul(2 * 16)
                .saturating_add(cells.saturating_mul(3 * 16)),
            (None, Method::Fft) => 0,
        }
    }

    /// The calibrated landscape (its grid must be the one the calibration was prepared for).
    pub fn apply(&self, landscape: Raster<'_>) -> Result<Calibrated, DoubtError> {
        if (landscape.n_x, landscape.n_y) != (self.n_x, self.n_y) {
            return Err(DoubtError::Usage(format!(
                "a calibration prepared for a {}x{} grid was given a {}x{} landscape",
                self.n_x, self.n_y, landscape.n_x, landscape.n_y
            )));
        }
        check_landscape(&landscape)?;
        match (&self.kernel, self.config.method) {
            (Some(kernel), _) => Ok(Calibrated {
                values: correlate_fft(landscape, kernel, self.config.outside),
                standard_error: None,
                kernel_size: (kernel.width, kernel.height),
                kernel_mass: kernel.mass,
            }),
            (None, Method::MonteCarlo { samples }) => {
                let mut rng = ChaCha8Rng::seed_from_u64(self.config.seed);
                let errors = self.model.sample(samples, &self.context, &mut rng);
                let (values, standard_error) = monte_carlo(landscape, &errors, self.config.outside);
                Ok(Calibrated {
                    values,
                    standard_error: Some(standard_error),
                    kernel_size: (0, 0),
                    kernel_mass: f64::NAN,
                })
            }
            (None, Method::Fft) => Err(DoubtError::Usage(
                "internal error: an FFT calibration without its kernel, please report".to_string(),
            )),
        }
    }
}

/// The landscape's values fit its grid and every cell has one.
fn check_landscape(landscape: &Raster<'_>) -> Result<(), DoubtError> {
    if landscape.values.len() != landscape.n_x * landscape.n_y || landscape.values.is_empty() {
        return Err(DoubtError::Usage(format!(
            "the landscape has {} values for a {}x{} grid",
            landscape.values.len(),
            landscape.n_x,
            landscape.n_y
        )));
    }
    if landscape.values.iter().any(|value| !value.is_finite()) {
        return Err(DoubtError::Usage(
            "the landscape has cells without a value (impossible evidence): it cannot be calibrated".to_string(),
        ));
    }
    Ok(())
}

/// The calibrated landscape.
pub fn calibrate(
    landscape: Raster<'_>,
    model: &dyn DoubtModel,
    context: &[f64],
    config: &CalibrationConfig,
) -> Result<Calibrated, DoubtError> {
    check_landscape(&landscape)?;
    prepare(
        model,
        context.to_vec(),
        [landscape.n_x, landscape.n_y],
        [landscape.cell_width, landscape.cell_height],
        config,
    )?
    .apply(landscape)
}

/// The landscape value at cell (ix, iy), possibly outside the grid.
fn cell_value(landscape: &Raster<'_>, ix: i64, iy: i64, outside: Outside) -> f64 {
    let inside =
        ix >= 0 && iy >= 0 && (ix as usize) < landscape.n_x && (iy as usize) < landscape.n_y;
    match (inside, outside) {
        (true, _) => landscape.values[iy as usize * landscape.n_x + ix as usize],
        (false, Outside::Value(value)) => value,
        (false, Outside::Border) => {
            let ix = ix.clamp(0, landscape.n_x as i64 - 1) as usize;
            let iy = iy.clamp(0, landscape.n_y as i64 - 1) as usize;
            landscape.values[iy * landscape.n_x + ix]
        }
    }
}

/// The smallest size >= n whose only prime factors are 2, 3 and 5 (fast FFT sizes).
fn fft_size(n: usize) -> usize {
    let mut size = n.max(1);
    loop {
        let mut rest = size;
        for factor in [2, 3, 5] {
            while rest.is_multiple_of(factor) {
                rest /= factor;
            }
        }
        if rest == 1 {
            return size;
        }
        size += 1;
    }
}

/// The padded size (rows, columns) of the FFT that correlates an `n_x` x `n_y` landscape with `kernel`:
/// the landscape extended by the kernel, rounded up to fast FFT sizes.
fn fft_shape(n_x: usize, n_y: usize, kernel: &Kernel) -> (usize, usize) {
    (
        fft_size(n_y + kernel.height - 1),
        fft_size(n_x + kernel.width - 1),
    )
}

/// In-place 2-D FFT of a row-major `rows x cols` array.
fn fft_2d(
    data: &mut [Complex<f64>],
    rows: usize,
    cols: usize,
    inverse: bool,
    planner: &mut FftPlanner<f64>,
) {
    let row_fft = if inverse {
        planner.plan_fft_inverse(cols)
    } else {
        planner.plan_fft_forward(cols)
    };
    data.par_chunks_mut(cols)
        .for_each(|row| row_fft.process(row));
    let column_fft = if inverse {
        planner.plan_fft_inverse(rows)
    } else {
        planner.plan_fft_forward(rows)
    };
    let mut transposed = vec![Complex::new(0.0, 0.0); rows * cols];
    for row in 0..rows {
        for col in 0..cols {
            transposed[col * rows + row] = data[row * cols + col];
        }
    }
    transposed
        .par_chunks_mut(rows)
        .for_each(|column| column_fft.process(column));
    for col in 0..cols {
        for row in 0..rows {
            data[row * cols + col] = transposed[col * rows + row];
        }
    }
}

/// `out(ix, iy) = Σ K(dx, dy) P(ix + dx, iy + dy)` by FFT over the padded landscape.
fn correlate_fft(landscape: Raster<'_>, kernel: &Kernel, outside: Outside) -> Vec<f64> {
    let (n_x, n_y) = (landscape.n_x, landscape.n_y);
    // The extended landscape E(jx, jy) = P(jx + dx_min, jy + dy_min) covers every cell the kernel reads.
    let ext_x = n_x + kernel.width - 1;
    let ext_y = n_y + kernel.height - 1;
    let (rows, cols) = fft_shape(n_x, n_y, kernel);
    let mut signal = vec![Complex::new(0.0, 0.0); rows * cols];
    for jy in 0..ext_y {
        for jx in 0..ext_x {
            let value = cell_value(
                &landscape,
                jx as i64 + kernel.dx_min,
                jy as i64 + kernel.dy_min,
                outside,
            );
            signal[jy * cols + jx] = Complex::new(value, 0.0);
        }
    }
    // Correlation is convolution with the flipped kernel F(a, b) = K(width-1-a, height-1-b); the output at
    // (ix, iy) is then the convolution at (ix + width - 1, iy + height - 1), which no wrap-around reaches.
    let mut filter = vec![Complex::new(0.0, 0.0); rows * cols];
    for b in 0..kernel.height {
        for a in 0..kernel.width {
            let weight =
                kernel.weights[(kernel.height - 1 - b) * kernel.width + (kernel.width - 1 - a)];
            filter[b * cols + a] = Complex::new(weight, 0.0);
        }
    }
    let mut planner = FftPlanner::new();
    fft_2d(&mut signal, rows, cols, false, &mut planner);
    fft_2d(&mut filter, rows, cols, false, &mut planner);
    signal
        .iter_mut()
        .zip(&filter)
        .for_each(|(value, weight)| *value *= weight);
    fft_2d(&mut signal, rows, cols, true, &mut planner);
    let scale = 1.0 / (rows * cols) as f64;
    let mut out = vec![0.0; n_x * n_y];
    for iy in 0..n_y {
        for ix in 0..n_x {
            let value = signal[(iy + kernel.height - 1) * cols + ix + kernel.width - 1].re * scale;
            out[iy * n_x + ix] = value.clamp(0.0, 1.0);
        }
    }
    out
}

/// Bilinear read at a continuous cell coordinate (cell centres at integers).
fn bilinear(landscape: &Raster<'_>, u: f64, v: f64, outside: Outside) -> f64 {
    let (n_x, n_y) = (landscape.n_x as f64, landscape.n_y as f64);
    if let Outside::Value(value) = outside {
        if u < -0.5 || v < -0.5 || u > n_x - 0.5 || v > n_y - 0.5 {
            return value;
        }
    }
    let u = u.clamp(0.0, n_x - 1.0);
    let v = v.clamp(0.0, n_y - 1.0);
    let (x0, y0) = (u.floor() as i64, v.floor() as i64);
    let (fx, fy) = (u - x0 as f64, v - y0 as f64);
    let read = |ix: i64, iy: i64| cell_value(landscape, ix, iy, Outside::Border);
    (1.0 - fy) * ((1.0 - fx) * read(x0, y0) + fx * read(x0 + 1, y0))
        + fy * ((1.0 - fx) * read(x0, y0 + 1) + fx * read(x0 + 1, y0 + 1))
}

/// Monte Carlo with common samples: the mean and its standard error per cell.
fn monte_carlo(
    landscape: Raster<'_>,
    errors: &[[f64; 2]],
    outside: Outside,
) -> (Vec<f64>, Vec<f64>) {
    let k = errors.len() as f64;
    // Displacements in cell units (d = -e).
    let shifts: Vec<[f64; 2]> = errors
        .iter()
        .map(|error| {
            [
                -error[0] / landscape.cell_width,
                -error[1] / landscape.cell_height,
            ]
        })
        .collect();
    let per_cell: Vec<(f64, f64)> = (0..landscape.n_x * landscape.n_y)
        .into_par_iter()
        .map(|idx| {
            let (ix, iy) = ((idx % landscape.n_x) as f64, (idx / landscape.n_x) as f64);
            let (mut sum, mut sum_sq) = (0.0, 0.0);
            for shift in &shifts {
                let value = bilinear(&landscape, ix + shift[0], iy + shift[1], outside);
                sum += value;
                sum_sq += value * value;
            }
            let mean = sum / k;
            let variance = if k > 1.0 {
                ((sum_sq - k * mean * mean) / (k - 1.0)).max(0.0)
            } else {
                0.0
            };
            (mean, (variance / k).sqrt())
        })
        .collect();
    per_cell.into_iter().unzip()
}
