//! The densities are densities: they integrate to one, their samples follow them, the candle training
//! graph and the f64 inference code compute the same numbers, and a model file round-trips.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cloned_ref_to_slice_refs,
    clippy::approx_constant,
    clippy::needless_range_loop
)]

use coco_doubt::flow::FlowShape;
use coco_doubt::model::{load_model, DoubtModel, ModelKind};
use coco_doubt::schema::{DoubtSchema, Theta};
use coco_doubt::simulate::{simulated_dataset, ErrorShape};
use coco_doubt::train::{candle_log_prob_for_test, train, TrainConfig, TrainedModel};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const PROGRAM: &str = "doubt_feature(controller, {tuning_0, tuning_1}).\n\
    doubt_feature(velocity, [0, 1]).\ndoubt_feature(heading, [-3.14, 3.14]).\n";

fn small_flow_config() -> TrainConfig {
    TrainConfig {
        kind: ModelKind::Flow,
        shape: FlowShape {
            n_layers: 3,
            hidden: 24,
            n_blocks: 2,
        },
        max_epochs: 8,
        batch_size: 128,
        learning_rate: 3e-3,
        patience: 100,
        seed: 7,
        ..TrainConfig::default()
    }
}

fn banana_data(rows: usize, seed: u64) -> coco_doubt::logs::LogDataset {
    let schema = DoubtSchema::from_program_text(PROGRAM).unwrap();
    let conditions: Vec<Theta> = [(0.2, 0.0), (0.5, 1.0), (1.0, -2.0), (0.8, 2.5)]
        .iter()
        .map(|(speed, heading)| {
            Theta::parse(&format!(
                "controller=tuning_0,velocity={speed},heading={heading}"
            ))
            .unwrap()
        })
        .collect();
    simulated_dataset(&schema, &conditions, rows, ErrorShape::TESTBED_LIKE, seed).unwrap()
}

fn trained(kind: ModelKind) -> (coco_doubt::logs::LogDataset, TrainConfig, TrainedModel) {
    let dataset = banana_data(300, 1);
    let config = TrainConfig {
        kind,
        ..small_flow_config()
    };
    let model = train(&dataset, &config, &mut |_| {}).unwrap();
    (dataset, config, model)
}

/// Σ density * cell area over a fine grid wide enough for the error.
fn integral(model: &dyn DoubtModel, context: &[f64], half_width: f64, n: usize) -> f64 {
    let step = 2.0 * half_width / n as f64;
    let points: Vec<[f64; 2]> = (0..n * n)
        .map(|idx| {
            [
                -half_width + (idx % n) as f64 * step + 0.5 * step,
                -half_width + (idx / n) as f64 * step + 0.5 * step,
            ]
        })
        .collect();
    model
        .log_prob(&points, context)
        .iter()
        .map(|log_density| log_density.exp() * step * step)
        .sum()
}

#[test]
fn densities_integrate_to_one() {
    for kind in [ModelKind::Flow, ModelKind::Gaussian] {
        let (_, _, trained) = trained(kind);
        let model = trained.to_model().unwrap();
        for theta in [
            "controller=tuning_0,velocity=0.3,heading=1",
            "controller=tuning_1,velocity=1,heading=-3",
        ] {
            let (context, _) = model
                .schema()
                .context(&Theta::parse(theta).unwrap(), Default::default())
                .unwrap();
            let mass = integral(model.as_ref(), &context, 2.5, 400);
            assert!(
                (mass - 1.0).abs() < 0.01,
                "{kind:?} at {theta}: mass {mass}"
            );
        }
    }
}

#[test]
fn log_prob_agrees_with_a_histogram_of_samples() {
    let (_, _, trained) = trained(ModelKind::Flow);
    let model = trained.to_model().unwrap();
    let theta = Theta::parse("controller=tuning_0,velocity=0.8,heading=0.5").unwrap();
    let (context, _) = model.schema().context(&theta, Default::default()).unwrap();
    let n_samples = 100_000;
    let samples = model.sample(n_samples, &context, &mut ChaCha8Rng::seed_from_u64(3));
    // 24 x 24 bins over [-0.9, 0.9]^2; the expected count of a bin is n times the density integrated over
    // it (midpoint rule on 4 x 4 sub-cells).
    let (bins, half_width) = (24usize, 0.9);
    let bin = 2.0 * half_width / bins as f64;
    let mut counts = vec![0usize; bins * bins];
    for sample in &samples {
        let bx = ((sample[0] + half_width) / bin).floor();
        let by = ((sample[1] + half_width) / bin).floor();
        if bx >= 0.0 && by >= 0.0 && (bx as usize) < bins && (by as usize) < bins {
            counts[by as usize * bins + bx as usize] += 1;
        }
    }
    let mut checked = 0;
    for by in 0..bins {
        for bx in 0..bins {
            let sub = bin / 4.0;
            let points: Vec<[f64; 2]> = (0..16)
                .map(|k| {
                    [
                        -half_width + bx as f64 * bin + (k % 4) as f64 * sub + 0.5 * sub,
                        -half_width + by as f64 * bin + (k / 4) as f64 * sub + 0.5 * sub,
                    ]
                })
                .collect();
            let probability: f64 = model
                .log_prob(&points, &context)
                .iter()
                .map(|lp| lp.exp() * sub * sub)
                .sum();
            let expected = probability * n_samples as f64;
            if expected < 50.0 {
                continue;
            }
            let observed = counts[by * bins + bx] as f64;
            checked += 1;
            assert!(
                (observed - expected).abs() < 5.0 * expected.sqrt() + 0.03 * expected,
                "bin ({bx}, {by}): observed {observed}, expected {expected:.1}"
            );
        }
    }
    assert!(checked > 40, "only {checked} bins had enough mass");
}

#[test]
fn candle_graph_and_inference_code_agree() {
    for kind in [ModelKind::Flow, ModelKind::Gaussian] {
        let (dataset, config, trained) = trained(kind);
        let candle = candle_log_prob_for_test(&dataset, &config, &trained).unwrap();
        let model = trained.to_model().unwrap();
        let inference = model.log_prob_each(&dataset.errors, &dataset.contexts);
        let worst = candle
            .iter()
            .zip(&inference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-3, "{kind:?}: candle and f64 differ by {worst}");
    }
}

#[test]
fn model_file_round_trips_and_names_a_schema_mismatch() {
    let (dataset, _, trained) = trained(ModelKind::Flow);
    let folder = std::env::temp_dir().join(format!("coco-doubt-roundtrip-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let path = folder.join("model.safetensors");
    trained.save(&path).unwrap();
    let loaded = load_model(&path).unwrap();
    let in_memory = trained.to_model().unwrap();
    let a = loaded.log_prob_each(&dataset.errors, &dataset.contexts);
    let b = in_memory.log_prob_each(&dataset.errors, &dataset.contexts);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "file and memory differ by {worst}");
    // A program with other categories does not fit the model; the message names both sides.
    let other = DoubtSchema::from_program_text(
        "doubt_feature(controller, {tuning_0, tuning_1, tuning_2}).\ndoubt_feature(velocity, [0, 1]).\n\
         doubt_feature(heading, [-3.14, 3.14]).\n",
    )
    .unwrap();
    let message = loaded.schema().check_same(&other).unwrap_err().to_string();
    assert!(
        message.contains("{tuning_0, tuning_1, tuning_2}")
            && message.contains("{tuning_0, tuning_1}"),
        "{message}"
    );
    // A file that is not a model is an error naming it, not a panic.
    let junk = folder.join("junk.safetensors");
    std::fs::write(&junk, b"not a model").unwrap();
    let message = load_model(&junk).err().unwrap().to_string();
    assert!(message.contains("junk.safetensors"), "{message}");
    std::fs::remove_dir_all(&folder).unwrap();
}
