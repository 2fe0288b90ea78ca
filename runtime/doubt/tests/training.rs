//! Training does what it claims: the Gaussian recovers the parameters it was simulated with, training
//! raises the held-out likelihood, and the flow beats the Gaussian on a banana-shaped error.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cloned_ref_to_slice_refs,
    clippy::approx_constant,
    clippy::needless_range_loop
)]

use coco_doubt::commands::score_model;
use coco_doubt::flow::FlowShape;
use coco_doubt::logs::{read_logs, LogMapping, LogOptions};
use coco_doubt::model::ModelKind;
use coco_doubt::schema::{DoubtSchema, OutOfDomain, Theta};
use coco_doubt::simulate::{simulated_dataset, write_flight_folders, ErrorShape};
use coco_doubt::train::{train, TrainConfig};

fn temp_folder(name: &str) -> std::path::PathBuf {
    let folder = std::env::temp_dir().join(format!("coco-doubt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

#[test]
fn gaussian_recovers_known_parameters_from_simulated_logs() {
    // Mean 0.05 + 0.2 v along x, sigma_x = exp(-3 + 1.5 v), sigma_y = exp(-2.5 + 0.5 v): all affine in v
    // in the baseline's parameterisation, so maximum likelihood must find them.
    let shape = ErrorShape::Gaussian {
        mean: [0.05, 0.2],
        log_sigma_x: [-3.0, 1.5],
        log_sigma_y: [-2.5, 0.5],
    };
    let folder = temp_folder("gaussian");
    write_flight_folders(&folder, "sim", &[0.2, 0.6, 1.0], 2, 120.0, shape, 11).unwrap();
    let schema = DoubtSchema::from_program_text("doubt_feature(velocity, [0, 1]).\n").unwrap();
    let dataset = read_logs(
        &[folder.clone()],
        &schema,
        &LogMapping::default(),
        LogOptions::default(),
    )
    .unwrap();
    assert_eq!(dataset.len(), 3 * 2 * 1200);
    let config = TrainConfig {
        kind: ModelKind::Gaussian,
        max_epochs: 150,
        learning_rate: 0.03,
        patience: 150,
        validation_fraction: 0.0,
        ..TrainConfig::default()
    };
    let trained = train(&dataset, &config, &mut |_| {}).unwrap();
    let model = coco_doubt::gaussian::ConditionalGaussian::from_tensors(
        std::path::Path::new("<test>"),
        &trained.header,
        &trained.tensors,
    )
    .unwrap();
    for speed in [0.2_f64, 0.6, 1.0] {
        let (context, _) = schema
            .context(
                &Theta::parse(&format!("velocity={speed}")).unwrap(),
                OutOfDomain::Error,
            )
            .unwrap();
        let gaussian = model.at(&context);
        let covariance = gaussian.covariance();
        let (sigma_x, sigma_y) = (covariance[(0, 0)].sqrt(), covariance[(1, 1)].sqrt());
        let want_sigma_x = (-3.0 + 1.5 * speed).exp();
        let want_sigma_y = (-2.5 + 0.5 * speed).exp();
        let want_mean = 0.05 + 0.2 * speed;
        assert!(
            (gaussian.mean[0] - want_mean).abs() < 0.15 * want_sigma_x + 0.003,
            "speed {speed}: mean x {} vs {want_mean}",
            gaussian.mean[0]
        );
        assert!(
            gaussian.mean[1].abs() < 0.15 * want_sigma_y,
            "speed {speed}: mean y {}",
            gaussian.mean[1]
        );
        assert!(
            (sigma_x / want_sigma_x - 1.0).abs() < 0.08,
            "speed {speed}: sigma x {sigma_x} vs {want_sigma_x}"
        );
        assert!(
            (sigma_y / want_sigma_y - 1.0).abs() < 0.08,
            "speed {speed}: sigma y {sigma_y} vs {want_sigma_y}"
        );
        let correlation = covariance[(0, 1)] / (sigma_x * sigma_y);
        assert!(
            correlation.abs() < 0.1,
            "speed {speed}: correlation {correlation}"
        );
    }
    std::fs::remove_dir_all(&folder).unwrap();
}

fn banana(rows: usize, seed: u64) -> coco_doubt::logs::LogDataset {
    let schema = DoubtSchema::from_program_text(
        "doubt_feature(velocity, [0, 1]).\ndoubt_feature(heading, [-3.14, 3.14]).\n",
    )
    .unwrap();
    let conditions: Vec<Theta> = [0.3, 0.6, 1.0]
        .iter()
        .map(|speed| Theta::parse(&format!("velocity={speed},heading=0.5")).unwrap())
        .collect();
    simulated_dataset(&schema, &conditions, rows, ErrorShape::TESTBED_LIKE, seed).unwrap()
}

fn flow_config(max_epochs: usize) -> TrainConfig {
    TrainConfig {
        kind: ModelKind::Flow,
        shape: FlowShape {
            n_layers: 3,
            hidden: 32,
            n_blocks: 2,
        },
        max_epochs,
        batch_size: 128,
        learning_rate: 3e-3,
        patience: 100,
        seed: 5,
        ..TrainConfig::default()
    }
}

#[test]
fn training_raises_held_out_likelihood_and_the_flow_beats_the_gaussian_on_a_banana() {
    let training_data = banana(800, 21);
    let held_out = banana(800, 22);
    let flow = train(&training_data, &flow_config(25), &mut |_| {}).unwrap();
    let summary = flow.header.training.clone().unwrap();
    let first = summary.validation_log_likelihood[0];
    let best = summary.validation_log_likelihood[summary.best_epoch - 1];
    assert!(
        best > first + 0.1,
        "validation log-likelihood went from {first} to only {best}"
    );
    let gaussian_config = TrainConfig {
        kind: ModelKind::Gaussian,
        max_epochs: 100,
        learning_rate: 0.03,
        patience: 100,
        ..TrainConfig::default()
    };
    let gaussian = train(&training_data, &gaussian_config, &mut |_| {}).unwrap();
    let flow_score = score_model(flow.to_model().unwrap().as_ref(), &held_out).overall;
    let gaussian_score = score_model(gaussian.to_model().unwrap().as_ref(), &held_out).overall;
    assert!(
        flow_score > gaussian_score + 0.1,
        "held-out log-likelihood: flow {flow_score:.4}, gaussian {gaussian_score:.4}"
    );
}

#[test]
fn training_is_deterministic_for_a_seed() {
    let data = banana(200, 3);
    let a = train(&data, &flow_config(2), &mut |_| {}).unwrap();
    let b = train(&data, &flow_config(2), &mut |_| {}).unwrap();
    assert_eq!(a.tensors, b.tensors);
    let other_seed = TrainConfig {
        seed: 6,
        ..flow_config(2)
    };
    let c = train(&data, &other_seed, &mut |_| {}).unwrap();
    assert_ne!(a.tensors, c.tensors);
}

#[test]
fn a_heading_frame_model_turns_with_headings_it_never_saw() {
    // A lag of 0.3 m along the heading with 3 cm spread, simulated only at headings 0 and pi/2. In the
    // heading frame that is one density; asked at 3 pi/4 the model must put the lag along 3 pi/4, where
    // a world-axes model has seen nothing.
    let shape = ErrorShape::Gaussian {
        mean: [0.3, 0.0],
        log_sigma_x: [(0.03f64).ln(), 0.0],
        log_sigma_y: [(0.03f64).ln(), 0.0],
    };
    let schema = DoubtSchema::from_program_text(
        "doubt_feature(velocity, [0, 1]).\ndoubt_feature(heading, [-3.14, 3.14]).\n",
    )
    .unwrap();
    let conditions: Vec<Theta> = [0.0, std::f64::consts::FRAC_PI_2]
        .iter()
        .map(|heading| Theta::parse(&format!("velocity=0.5,heading={heading}")).unwrap())
        .collect();
    // The shape draws in world axes; turn each condition's rows to its heading.
    let mut dataset = simulated_dataset(&schema, &conditions, 1500, shape, 3).unwrap();
    for (row, error) in dataset.errors.iter_mut().enumerate() {
        let heading = if row < 1500 {
            0.0
        } else {
            std::f64::consts::FRAC_PI_2
        };
        *error = coco_doubt::frame::from_heading_frame(*error, heading);
    }
    let config = TrainConfig {
        kind: ModelKind::Gaussian,
        max_epochs: 150,
        learning_rate: 0.03,
        patience: 150,
        validation_fraction: 0.0,
        frame: coco_doubt::frame::ErrorFrame::Heading,
        ..TrainConfig::default()
    };
    let trained = train(&dataset, &config, &mut |_| {}).unwrap();
    assert_eq!(trained.header.frame, coco_doubt::frame::ErrorFrame::Heading);
    let model = trained.to_model().unwrap();
    let heading = 3.0 * std::f64::consts::FRAC_PI_4;
    let theta = Theta::parse(&format!("velocity=0.5,heading={heading}")).unwrap();
    let (context, _) = schema.context(&theta, OutOfDomain::Error).unwrap();
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(9);
    let samples = model.sample(4000, &context, &mut rng);
    let mean = samples.iter().fold([0.0, 0.0], |sum, e| {
        [sum[0] + e[0] / 4000.0, sum[1] + e[1] / 4000.0]
    });
    let expected = [0.3 * heading.cos(), 0.3 * heading.sin()];
    assert!(
        (mean[0] - expected[0]).abs() < 0.02 && (mean[1] - expected[1]).abs() < 0.02,
        "mean error {mean:?}, expected {expected:?}"
    );
    // The density agrees: highest at the lag along 3 pi/4, far lower at the lag along the axes.
    let log_prob = model.log_prob(&[expected, [0.3, 0.0], [0.0, 0.3]], &context);
    assert!(
        log_prob[0] > log_prob[1] + 10.0 && log_prob[0] > log_prob[2] + 10.0,
        "{log_prob:?}"
    );
}
