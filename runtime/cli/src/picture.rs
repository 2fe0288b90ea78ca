//! The picture flags shared by the subcommands that draw a landscape as PNG (`eval`, `plan`,
//! `validate`): the colour map and the values at its two ends, so pictures can be compared on one
//! scale.

use crate::common::Failure;
use coco_eval::landscape_output::{ColourMap, PictureStyle};

#[derive(Debug, Clone, clap::Args)]
pub struct PictureArgs {
    /// Colour map of a `.png`: viridis (default), greys or heat.
    #[arg(long, value_name = "NAME", default_value = "viridis", value_parser = colour_map_names())]
    colormap: String,
    /// The values at the two ends of a `.png`'s colour map, `LO,HI` (default 0,1), to compare
    /// landscapes on one scale.
    #[arg(long, value_name = "LO,HI", allow_hyphen_values = true)]
    range: Option<String>,
}

/// The colour maps' names as clap's possible values, so `--help`, the errors and the shell completion
/// scripts (`coco completions`) list them.
fn colour_map_names() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(ColourMap::ALL.map(|(_, name)| name))
}

impl PictureArgs {
    /// `--colormap` and `--range` as a picture style (a usage error naming the flag otherwise).
    pub fn style(&self) -> Result<PictureStyle, Failure> {
        let colour_map = ColourMap::from_name(&self.colormap).ok_or_else(|| {
            let names: Vec<&str> = ColourMap::ALL.iter().map(|(_, name)| *name).collect();
            Failure::usage(format!(
                "--colormap `{}` is not one of {}",
                self.colormap,
                names.join(", ")
            ))
        })?;
        let range = match &self.range {
            None => [0.0, 1.0],
            Some(text) => {
                let numbers: Vec<f64> = text
                    .split(',')
                    .map(|number| number.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| Failure::usage(format!("--range `{text}` is not LO,HI")))?;
                match numbers.as_slice() {
                    [low, high] => [*low, *high],
                    _ => return Err(Failure::usage(format!("--range `{text}` is not LO,HI"))),
                }
            }
        };
        PictureStyle::new(colour_map, range)
            .map_err(|reason| Failure::usage(format!("--range: {reason}")))
    }
}
