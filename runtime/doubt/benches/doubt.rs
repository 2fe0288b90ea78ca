//! Benchmarks of the doubt step: training steps per second of the paper's flow (5 layers, 100 hidden
//! units) at batch 256, and calibrating a 300 x 300 landscape (1.2 cm cells, as the testbed's 3.67 m field)
//! with that flow at the testbed's fastest speed, by FFT and by the paper's Monte Carlo with 100 samples.
//! The reference (Python, Monte Carlo, 100 samples per cell) needs 25-35 s per landscape; the issue's
//! target for the FFT method is under 0.3 s. Held-out log-likelihoods on the real flights are measured by
//! `bench/doubt.sh` (they are not timings).
#![allow(clippy::panic)] // A benchmark whose setup fails has nothing to measure.

use coco_doubt::calibrate::{calibrate, CalibrationConfig, Method, Raster};
use coco_doubt::flow::FlowShape;
use coco_doubt::model::ModelKind;
use coco_doubt::schema::{DoubtSchema, OutOfDomain, Theta};
use coco_doubt::simulate::{simulated_dataset, ErrorShape};
use coco_doubt::train::{train, TrainConfig};
use criterion::{criterion_group, criterion_main, Criterion};

const PROGRAM: &str = "doubt_feature(controller, {tuning_0, tuning_1, tuning_2}).\n\
    doubt_feature(velocity, [0, 1]).\ndoubt_feature(heading, [-3.14, 3.14]).\n";

fn dataset(rows_per_condition: usize) -> coco_doubt::logs::LogDataset {
    let schema = DoubtSchema::from_program_text(PROGRAM).unwrap_or_else(|error| panic!("{error}"));
    let conditions: Vec<Theta> = [(0.2, 0.0), (0.5, 1.5), (1.0, -1.5), (1.0, 3.0)]
        .iter()
        .filter_map(|(speed, heading)| {
            Theta::parse(&format!(
                "controller=tuning_0,velocity={speed},heading={heading}"
            ))
            .ok()
        })
        .collect();
    simulated_dataset(
        &schema,
        &conditions,
        rows_per_condition,
        ErrorShape::TESTBED_LIKE,
        1,
    )
    .unwrap_or_else(|error| panic!("{error}"))
}

fn paper_flow(
    epochs: usize,
    data: &coco_doubt::logs::LogDataset,
) -> coco_doubt::train::TrainedModel {
    let config = TrainConfig {
        kind: ModelKind::Flow,
        shape: FlowShape::PAPER,
        max_epochs: epochs,
        batch_size: 256,
        validation_fraction: 0.0,
        patience: 1000,
        ..TrainConfig::default()
    };
    train(data, &config, &mut |_| {}).unwrap_or_else(|error| panic!("{error}"))
}

fn training_steps(c: &mut Criterion) {
    // 4 conditions x 512 rows = 2048 rows = 8 steps of 256 per epoch.
    let data = dataset(512);
    let mut group = c.benchmark_group("doubt_train");
    group.sample_size(10);
    group.bench_function("flow_5x100_one_epoch_8_steps_batch_256", |b| {
        b.iter(|| paper_flow(1, &data))
    });
    group.finish();
}

fn calibration(c: &mut Criterion) {
    let data = dataset(512);
    let model = paper_flow(3, &data)
        .to_model()
        .unwrap_or_else(|error| panic!("{error}"));
    let (context, _) = model
        .schema()
        .context(
            &Theta::parse("controller=tuning_0,velocity=1.0,heading=0").unwrap_or_default(),
            OutOfDomain::Error,
        )
        .unwrap_or_else(|error| panic!("{error}"));
    let (n_x, n_y) = (300, 300);
    let values: Vec<f64> = (0..n_x * n_y)
        .map(|idx| {
            if (idx % n_x) / 30 % 2 == (idx / n_x) / 30 % 2 {
                0.9
            } else {
                0.1
            }
        })
        .collect();
    let raster = Raster {
        values: &values,
        n_x,
        n_y,
        cell_width: 3.67 / 300.0,
        cell_height: 2.94 / 300.0,
    };
    let mut group = c.benchmark_group("doubt_calibrate_300x300");
    group.sample_size(10);
    group.bench_function("fft", |b| {
        b.iter(|| {
            calibrate(
                raster,
                model.as_ref(),
                &context,
                &CalibrationConfig::default(),
            )
        })
    });
    group.bench_function("mc_100", |b| {
        b.iter(|| {
            calibrate(
                raster,
                model.as_ref(),
                &context,
                &CalibrationConfig {
                    method: Method::MonteCarlo { samples: 100 },
                    ..CalibrationConfig::default()
                },
            )
        })
    });
    group.finish();
}

criterion_group!(benches, training_steps, calibration);
criterion_main!(benches);
