//! coco-runtime: batch evaluation of compiled circuits, StaR Maps, doubt models and the planner, and the
//! pieces the `coco` binary (src/bin/coco) is built from: the front-end pipeline and diagnostic rendering.

pub mod pipeline;
pub mod render;
