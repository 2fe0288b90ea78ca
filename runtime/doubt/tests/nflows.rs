//! The plugin point: a conditional MAF built and evaluated by nflows (the Python reference's library),
//! exported with `safetensors.torch.save_file` and the `coco_doubt` header, loads into the Rust flow and
//! gives the same log densities. Runs only where python3 imports torch, nflows and safetensors; elsewhere it
//! prints why and returns.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use coco_doubt::model::{load_model, ModelHeader, ModelKind, Standardisation, MODEL_FORMAT};
use coco_doubt::schema::DoubtSchema;
use std::process::Command;

const SCRIPT: &str = r#"
import json, sys, torch
from nflows.flows.base import Flow
from nflows.distributions.normal import StandardNormal
from nflows.transforms.base import CompositeTransform
from nflows.transforms.autoregressive import MaskedAffineAutoregressiveTransform
from nflows.transforms.permutations import ReversePermutation
from safetensors.torch import save_file

out_model, out_json, header, width = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
torch.manual_seed(0)
layers = []
for _ in range(5):
    layers += [ReversePermutation(features=2),
               MaskedAffineAutoregressiveTransform(features=2, hidden_features=100, context_features=width)]
flow = Flow(CompositeTransform(layers), StandardNormal(shape=[2]))
with torch.no_grad():
    for name, p in flow.named_parameters():
        p.add_(0.05 * torch.randn_like(p))
points = torch.randn(64, 2) * 0.3
contexts = torch.rand(64, width) * 2 - 1
with torch.no_grad():
    log_prob = flow.log_prob(points, context=contexts)
state = {k: v.contiguous() for k, v in flow.state_dict().items()}
save_file(state, out_model, metadata={"coco_doubt": header})
json.dump({"points": points.tolist(), "contexts": contexts.tolist(), "log_prob": log_prob.tolist()}, open(out_json, "w"))
"#;

#[test]
fn an_nflows_maf_exported_to_safetensors_gives_the_same_log_densities() {
    let probe = Command::new("python3")
        .args(["-c", "import torch, nflows, safetensors"])
        .output();
    match probe {
        Err(error) => {
            println!("skipped: python3 cannot run ({error})");
            return;
        }
        Ok(output) if !output.status.success() => {
            let reason = String::from_utf8_lossy(&output.stderr);
            println!(
                "skipped: python3 cannot import torch, nflows and safetensors ({})",
                reason.lines().last().unwrap_or("").trim()
            );
            return;
        }
        Ok(_) => {}
    }
    let schema = DoubtSchema::from_program_text(
        "doubt_feature(controller, {tuning_0, tuning_1, tuning_2}).\ndoubt_feature(velocity, [0, 1]).\n\
         doubt_feature(heading, [-3.14, 3.14]).\n",
    )
    .unwrap();
    let header = ModelHeader {
        format: MODEL_FORMAT.to_string(),
        kind: ModelKind::Flow,
        schema: schema.clone(),
        standardisation: Standardisation::IDENTITY,
        frame: coco_doubt::frame::ErrorFrame::World,
        training: None,
    };
    let folder = std::env::temp_dir().join(format!("coco-doubt-nflows-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let model_path = folder.join("nflows.safetensors");
    let json_path = folder.join("reference.json");
    let status = Command::new("python3")
        .args(["-c", SCRIPT])
        .arg(&model_path)
        .arg(&json_path)
        .arg(serde_json::to_string(&header).unwrap())
        .arg(schema.context_width().to_string())
        .status()
        .unwrap();
    assert!(status.success(), "the nflows export script failed");
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let rows = |key: &str| -> Vec<Vec<f64>> {
        reference[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|row| {
                row.as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect()
            })
            .collect()
    };
    let points: Vec<[f64; 2]> = rows("points").iter().map(|p| [p[0], p[1]]).collect();
    let contexts: Vec<f64> = rows("contexts").concat();
    let expected: Vec<f64> = reference["log_prob"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let model = load_model(&model_path).unwrap();
    let got = model.log_prob_each(&points, &contexts);
    for (idx, (got, expected)) in got.iter().zip(&expected).enumerate() {
        assert!(
            (got - expected).abs() < 1e-3 * (1.0 + expected.abs()),
            "point {idx}: rust {got}, nflows {expected}"
        );
    }
    std::fs::remove_dir_all(&folder).unwrap();
}
