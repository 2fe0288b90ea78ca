//! Doubt-calibrated landscapes: the FFT convolution equals the Monte Carlo estimate within its standard
//! error, a constant landscape stays constant, the outside rule is applied, and the direction is right
//! (an agent that lags behind its target ends up behind the cell it aims at).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cloned_ref_to_slice_refs,
    clippy::approx_constant,
    clippy::needless_range_loop
)]

use coco_doubt::calibrate::{calibrate, prepare, CalibrationConfig, Method, Outside, Raster};
use coco_doubt::gaussian::ConditionalGaussian;
use coco_doubt::model::{DoubtModel, Standardisation};
use coco_doubt::schema::DoubtSchema;

/// A Gaussian with a fixed mean and standard deviations (no features).
fn gaussian(mean: [f64; 2], sigma: [f64; 2], correlation_term: f64) -> ConditionalGaussian {
    ConditionalGaussian {
        schema: DoubtSchema {
            features: Vec::new(),
        },
        standardisation: Standardisation::IDENTITY,
        mean_weight: Vec::new(),
        mean_bias: mean,
        cholesky_weight: Vec::new(),
        cholesky_bias: [sigma[0].ln(), correlation_term, sigma[1].ln()],
    }
}

/// A 60 x 50 landscape with a compliant disc and a sharp wall (cells of 2 cm).
fn landscape() -> (Vec<f64>, usize, usize) {
    let (n_x, n_y) = (60, 50);
    let values = (0..n_x * n_y)
        .map(|idx| {
            let (ix, iy) = ((idx % n_x) as f64, (idx / n_x) as f64);
            let disc = if (ix - 25.0).hypot(iy - 25.0) < 12.0 {
                1.0
            } else {
                0.2
            };
            if ix > 48.0 {
                0.0
            } else {
                disc
            }
        })
        .collect();
    (values, n_x, n_y)
}

#[test]
fn fft_convolution_equals_monte_carlo_within_its_standard_error() {
    let (values, n_x, n_y) = landscape();
    let raster = Raster {
        values: &values,
        n_x,
        n_y,
        cell_width: 0.02,
        cell_height: 0.02,
    };
    let model = gaussian([0.05, -0.03], [0.08, 0.05], 0.03);
    for outside in [Outside::Border, Outside::Value(0.0)] {
        let fft = calibrate(
            raster,
            &model,
            &[],
            &CalibrationConfig {
                outside,
                ..Default::default()
            },
        )
        .unwrap();
        let mc = calibrate(
            raster,
            &model,
            &[],
            &CalibrationConfig {
                method: Method::MonteCarlo { samples: 4000 },
                outside,
                seed: 9,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(fft.kernel_mass > 0.99, "kernel mass {}", fft.kernel_mass);
        let errors = mc.standard_error.unwrap();
        let mut outside_band = 0;
        for idx in 0..n_x * n_y {
            let difference = (fft.values[idx] - mc.values[idx]).abs();
            // Both estimate the same integral; the FFT's only error is the cell-offset quadrature, far
            // below the Monte Carlo error at 2 cm cells and 5-8 cm spread.
            if difference > 4.0 * errors[idx] + 0.005 {
                outside_band += 1;
            }
        }
        assert!(
            outside_band <= n_x * n_y / 500,
            "{outside:?}: {outside_band} cells differ by more than 4 standard errors"
        );
        // The calibration changed something: the sharp wall is smeared.
        let beyond_wall = 20 * n_x + 49;
        assert_eq!(values[beyond_wall], 0.0);
        assert!(
            fft.values[beyond_wall] > 0.03 && fft.values[beyond_wall] < 0.2,
            "{}",
            fft.values[beyond_wall]
        );
    }
}

#[test]
fn constant_landscape_stays_constant_and_the_outside_value_applies() {
    let values = vec![0.7; 40 * 30];
    let raster = Raster {
        values: &values,
        n_x: 40,
        n_y: 30,
        cell_width: 0.05,
        cell_height: 0.05,
    };
    let model = gaussian([0.0, 0.0], [0.2, 0.2], 0.0);
    let border = calibrate(raster, &model, &[], &CalibrationConfig::default()).unwrap();
    assert!(border.values.iter().all(|value| (value - 0.7).abs() < 1e-9));
    let zero_outside = calibrate(
        raster,
        &model,
        &[],
        &CalibrationConfig {
            outside: Outside::Value(0.0),
            ..Default::default()
        },
    )
    .unwrap();
    // A corner cell has about a quarter of the mass inside the grid; the centre almost all.
    let corner = zero_outside.values[0];
    let centre = zero_outside.values[15 * 40 + 20];
    assert!((corner - 0.7 * 0.25).abs() < 0.05, "corner {corner}");
    assert!((centre - 0.7).abs() < 0.01, "centre {centre}");
}

#[test]
fn an_agent_lagging_behind_its_target_ends_up_behind_it() {
    // Errors are target - estimate; a mean error of +0.2 m in x puts the agent 0.2 m west of its target.
    // With compliance 1 only in a column at x index 30, aiming 4 cells (0.2 m) east of it is what complies.
    let (n_x, n_y) = (60, 20);
    let values: Vec<f64> = (0..n_x * n_y)
        .map(|idx| if idx % n_x == 30 { 1.0 } else { 0.0 })
        .collect();
    let raster = Raster {
        values: &values,
        n_x,
        n_y,
        cell_width: 0.05,
        cell_height: 0.05,
    };
    let model = gaussian([0.2, 0.0], [0.02, 0.02], 0.0);
    let calibrated = calibrate(raster, &model, &[], &CalibrationConfig::default()).unwrap();
    let row = &calibrated.values[10 * n_x..11 * n_x];
    let best = row
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0;
    assert_eq!(best, 34, "row {row:?}");
    let mc = calibrate(
        raster,
        &model,
        &[],
        &CalibrationConfig {
            method: Method::MonteCarlo { samples: 500 },
            ..Default::default()
        },
    )
    .unwrap();
    let mc_row = &mc.values[10 * n_x..11 * n_x];
    let mc_best = mc_row
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0;
    assert_eq!(mc_best, 34);
    // Bad calls are errors, not panics.
    assert!(calibrate(
        Raster {
            values: &values[..10],
            ..raster
        },
        &model,
        &[],
        &CalibrationConfig::default()
    )
    .is_err());
    assert!(calibrate(raster, &model, &[1.0], &CalibrationConfig::default()).is_err());
    assert!(model.log_prob(&[[0.0, 0.0]], &[1.0])[0].is_nan());
}

/// `coco eval --doubt` counts a prepared calibration's buffers against its memory budget before the
/// landscape exists: the estimate covers the padded FFT of the kernel the calibration then uses (three
/// complex arrays of at least the landscape extended by the kernel) and grows with the model's spread,
/// and a prepared calibration gives what `calibrate` gives.
#[test]
fn a_prepared_calibration_estimates_its_fft_buffers() {
    let (values, n_x, n_y) = landscape();
    let raster = Raster {
        values: &values,
        n_x,
        n_y,
        cell_width: 0.02,
        cell_height: 0.02,
    };
    let config = CalibrationConfig::default();
    let mut estimates = Vec::new();
    for sigma in [0.02, 0.2] {
        let model = gaussian([0.0, 0.0], [sigma, sigma], 0.0);
        let prepared = prepare(&model, Vec::new(), [n_x, n_y], [0.02, 0.02], &config).unwrap();
        let calibrated = prepared.apply(raster).unwrap();
        let (width, height) = calibrated.kernel_size;
        let padded = (n_x + width - 1) * (n_y + height - 1);
        let estimate = prepared.estimated_bytes();
        assert!(
            estimate >= 3 * 16 * padded + 8 * n_x * n_y,
            "sigma {sigma}: estimate {estimate} for a {width}x{height} kernel"
        );
        // fast FFT sizes (2^a 3^b 5^c) are within a factor 1.25 per axis of any size
        assert!(estimate <= 3 * 16 * padded * 2 + 8 * n_x * n_y);
        assert_eq!(
            calibrated.values,
            calibrate(raster, &model, &[], &config).unwrap().values
        );
        estimates.push(estimate);
    }
    assert!(estimates[1] > estimates[0], "{estimates:?}");
    let model = gaussian([0.0, 0.0], [0.02, 0.02], 0.0);
    let monte_carlo = |samples| CalibrationConfig {
        method: Method::MonteCarlo { samples },
        ..config
    };
    let small = prepare(
        &model,
        Vec::new(),
        [n_x, n_y],
        [0.02, 0.02],
        &monte_carlo(10),
    )
    .unwrap();
    let large = prepare(
        &model,
        Vec::new(),
        [n_x, n_y],
        [0.02, 0.02],
        &monte_carlo(10_010),
    )
    .unwrap();
    assert_eq!(
        large.estimated_bytes() - small.estimated_bytes(),
        10_000 * 32
    );
}
