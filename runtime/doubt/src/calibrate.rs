//! Doubt-calibrated landscapes: `P_θ(C | x) = E_d[P(C | x + d)]`, the compliance landscape averaged over
//! where the agent really ends up when it aims at x.
//!
//! Direction: the logs record e = target - estimate, so an agent aiming at x is at `x - e`; the
//! displacement is `d = -e` and its density is `δ(-d | θ)`. For a fixed θ the calibrated landscape is the
//! correlation of the landscape with that density, and two methods compute it:
//!
//! - `fft` (default, deterministic): the density is evaluated on the grid's own offsets (integer multiples of
//!   the cell size) over a box found from samples of the model, widened by half its size on each side.
//!   When the box has more than 64 offsets along an axis, the density is evaluated on a 64-node lattice
//!   and interpolated bilinearly onto the offsets (the density varies on the scale of the error, far above
//!   a cell). Outer rows and columns are then cut while the mass they hold stays below `tolerance` in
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

const MAX_LATTICE: usize = 64;
const EXTENT_SAMPLES: usize = 4096;

/// The displacement density on the grid's offsets, cut and renormalised.
pub fn build_kernel(
    model: &dyn DoubtModel,
    context: &[f64],
    cell_width: f64,
    cell_height: f64,
    tolerance: f64,
    seed: u64,
) -> Result<Kernel, DoubtError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6b65_726e);
    let samples = model.sample(EXTENT_SAMPLES, context, &mut rng);
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for sample in &samples {
        let displacement = [-sample[0], -sample[1]];
        for axis in 0..2 {
            if !displacement[axis].is_finite() {
                return Err(DoubtError::Training(
                    "the doubt model produced a non-finite sample".to_string(),
                ));
            }
            lo[axis] = lo[axis].min(displacement[axis]);
            hi[axis] = hi[axis].max(displacement[axis]);
        }
    }
    let cell = [cell_width, cell_height];
    let mut offset_lo = [0i64; 2];
    let mut offset_hi = [0i64; 2];
    for axis in 0..2 {
        let margin = 0.5 * (hi[axis] - lo[axis]);
        // Always include the zero offset, and at least one cell either side.
        offset_lo[axis] = (((lo[axis] - margin) / cell[axis]).floor() as i64).min(-1);
        offset_hi[axis] = (((hi[axis] + margin) / cell[axis]).ceil() as i64).max(1);
        // Never wider than a 4096-cell kernel side (a density far wider than any grid).
        offset_lo[axis] = offset_lo[axis].max(-2048);
        offset_hi[axis] = offset_hi[axis].min(2048);
    }
    let width = (offset_hi[0] - offset_lo[0] + 1) as usize;
    let height = (offset_hi[1] - offset_lo[1] + 1) as usize;
    // Lattice nodes: every offset, or MAX_LATTICE nodes spanning the box.
    let nodes = |count: usize| count.min(MAX_LATTICE);
    let (nodes_x, nodes_y) = (nodes(width), nodes(height));
    let node_position =
        |node: usize, n_nodes: usize, count: usize, lo_offset: i64, axis: usize| -> f64 {
            let step = if n_nodes > 1 {
                (count - 1) as f64 / (n_nodes - 1) as f64
            } else {
                0.0
            };
            (lo_offset as f64 + node as f64 * step) * cell[axis]
        };
    let mut points = Vec::with_capacity(nodes_x * nodes_y);
    for node_y in 0..nodes_y {
        for node_x in 0..nodes_x {
            let displacement = [
                node_position(node_x, nodes_x, width, offset_lo[0], 0),
                node_position(node_y, nodes_y, height, offset_lo[1], 1),
            ];
            points.push([-displacement[0], -displacement[1]]);
        }
    }
    let densities: Vec<f64> = points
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
    let mut weights = vec![0.0; width * height];
    let coordinate = |offset_idx: usize, count: usize, n_nodes: usize| -> (usize, usize, f64) {
        if n_nodes == count {
            return (offset_idx, offset_idx, 0.0);
        }
        let position = offset_idx as f64 * (n_nodes - 1) as f64 / (count - 1) as f64;
        let lower = (position.floor() as usize).min(n_nodes - 2);
        (lower, lower + 1, position - lower as f64)
    };
    for offset_y in 0..height {
        let (y0, y1, fy) = coordinate(offset_y, height, nodes_y);
        for offset_x in 0..width {
            let (x0, x1, fx) = coordinate(offset_x, width, nodes_x);
            let value = (1.0 - fy)
                * ((1.0 - fx) * densities[y0 * nodes_x + x0] + fx * densities[y0 * nodes_x + x1])
                + fy * ((1.0 - fx) * densities[y1 * nodes_x + x0]
                    + fx * densities[y1 * nodes_x + x1]);
            weights[offset_y * width + offset_x] = value * cell_width * cell_height;
        }
    }
    let mass: f64 = weights.iter().sum();
    if !(mass.is_finite() && mass > 0.0) {
        return Err(DoubtError::Training(
            "the doubt density has no mass on the grid's offsets (cells far larger than the error?)".to_string(),
        ));
    }
    let mut kernel = Kernel {
        dx_min: offset_lo[0],
        dy_min: offset_lo[1],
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

/// Removes outer rows and columns, the lightest edge first, while the removed mass stays within `budget`.
fn cut_kernel(kernel: &mut Kernel, budget: f64) {
    let mut removed = 0.0;
    loop {
        let (w, h) = (kernel.width, kernel.height);
        if w <= 3 && h <= 3 {
            return;
        }
        let column_mass = |col: usize| (0..h).map(|row| kernel.weights[row * w + col]).sum::<f64>();
        let row_mass = |row: usize| kernel.weights[row * w..(row + 1) * w].iter().sum::<f64>();
        // Candidate edges that keep the zero offset inside: (mass, edge id).
        let mut candidates = Vec::new();
        if w > 3 && kernel.dx_min < -1 {
            candidates.push((column_mass(0), 0));
        }
        if w > 3 && kernel.dx_min + (w as i64 - 1) > 1 {
            candidates.push((column_mass(w - 1), 1));
        }
        if h > 3 && kernel.dy_min < -1 {
            candidates.push((row_mass(0), 2));
        }
        if h > 3 && kernel.dy_min + (h as i64 - 1) > 1 {
            candidates.push((row_mass(h - 1), 3));
        }
        let Some(&(mass, edge)) = candidates.iter().min_by(|a, b| a.0.total_cmp(&b.0)) else {
            return;
        };
        if removed + mass > budget {
            return;
        }
        removed += mass;
        match edge {
            0 | 1 => {
                let skip = if edge == 0 { 0 } else { w - 1 };
                kernel.weights = kernel
                    .weights
                    .chunks(w)
                    .flat_map(|row| {
                        row.iter()
                            .enumerate()
                            .filter(move |(col, _)| *col != skip)
                            .map(|(_, weight)| *weight)
                    })
                    .collect();
                kernel.width -= 1;
                if edge == 0 {
                    kernel.dx_min += 1;
                }
            }
            _ => {
                if edge == 2 {
                    kernel.weights.drain(0..w);
                    kernel.dy_min += 1;
                } else {
                    kernel.weights.truncate((h - 1) * w);
                }
                kernel.height -= 1;
            }
        }
    }
}

/// The calibrated landscape.
pub fn calibrate(
    landscape: Raster<'_>,
    model: &dyn DoubtModel,
    context: &[f64],
    config: &CalibrationConfig,
) -> Result<Calibrated, DoubtError> {
    if landscape.values.len() != landscape.n_x * landscape.n_y || landscape.values.is_empty() {
        return Err(DoubtError::Usage(format!(
            "the landscape has {} values for a {}x{} grid",
            landscape.values.len(),
            landscape.n_x,
            landscape.n_y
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
    match config.method {
        Method::Fft => {
            let kernel = build_kernel(
                model,
                context,
                landscape.cell_width,
                landscape.cell_height,
                config.tolerance,
                config.seed,
            )?;
            Ok(Calibrated {
                values: correlate_fft(landscape, &kernel, config.outside),
                standard_error: None,
                kernel_size: (kernel.width, kernel.height),
                kernel_mass: kernel.mass,
            })
        }
        Method::MonteCarlo { samples } => {
            if samples == 0 {
                return Err(DoubtError::Usage(
                    "--doubt-samples must be at least 1".to_string(),
                ));
            }
            let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
            let errors = model.sample(samples, context, &mut rng);
            let (values, standard_error) = monte_carlo(landscape, &errors, config.outside);
            Ok(Calibrated {
                values,
                standard_error: Some(standard_error),
                kernel_size: (0, 0),
                kernel_mass: f64::NAN,
            })
        }
    }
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
    let cols = fft_size(ext_x);
    let rows = fft_size(ext_y);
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
