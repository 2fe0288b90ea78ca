//! The doubt schema: the typed interface between a constitution and a doubt model.
//!
//! A program declares its doubt features (`doubt_feature(controller, {tuning_0, tuning_1}).`,
//! `doubt_feature(velocity, [0, 1]).`); the schema is that list, in declaration order. A model is trained on
//! a context vector built from it: a categorical feature becomes a one-hot block (one entry per category, in
//! declared order), a continuous feature on `[lo, hi]` becomes one entry scaled affinely to `[-1, 1]`, so
//! that every input of the network has the same order of magnitude. The model file stores its schema, and
//! [`DoubtSchema::check_same`] compares it with the program's: any missing or extra feature, other category
//! list or other range is an error that names both sides.
//!
//! A `Theta` is the user's choice of feature values (`controller=tuning_0,velocity=1.0,heading=0`). Turning
//! it into a context checks it fully: every feature given exactly once, categories from the declared set,
//! numbers inside the declared range. A number outside the range is an error unless the caller asks for
//! [`OutOfDomain::Clamp`], which clamps it and reports a warning.

use crate::error::DoubtError;
use coco_grammar::ast;
use serde::{Deserialize, Serialize};

/// The domain of one doubt feature.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeatureDomain {
    /// `{c1, c2, ...}`: one-hot encoded in this order.
    Categorical(Vec<String>),
    /// `[lo, hi]` with `lo < hi`: scaled to `[-1, 1]`.
    Continuous { lo: f64, hi: f64 },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureSpec {
    pub name: String,
    pub domain: FeatureDomain,
}

impl FeatureSpec {
    /// How many context entries this feature takes.
    pub fn width(&self) -> usize {
        match &self.domain {
            FeatureDomain::Categorical(categories) => categories.len(),
            FeatureDomain::Continuous { .. } => 1,
        }
    }

    /// The domain as a constitution writes it: `{a, b}` or `[0, 1]`.
    pub fn domain_text(&self) -> String {
        match &self.domain {
            FeatureDomain::Categorical(categories) => format!("{{{}}}", categories.join(", ")),
            FeatureDomain::Continuous { lo, hi } => format!("[{lo}, {hi}]"),
        }
    }
}

/// The ordered doubt features of a program or of a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DoubtSchema {
    pub features: Vec<FeatureSpec>,
}

/// What to do with a continuous value outside its declared range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OutOfDomain {
    #[default]
    Error,
    Clamp,
}

/// One feature value before it is checked against a schema.
#[derive(Clone, Debug, PartialEq)]
pub enum FeatureValue {
    Category(String),
    Number(f64),
}

impl std::fmt::Display for FeatureValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FeatureValue::Category(category) => write!(f, "{category}"),
            FeatureValue::Number(number) => write!(f, "{number}"),
        }
    }
}

/// Feature values by name, in the order the user gave them.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Theta {
    pub values: Vec<(String, FeatureValue)>,
}

impl Theta {
    /// Parses `name=value,name=value`; a value that parses as a number is a number, otherwise a category.
    pub fn parse(text: &str) -> Result<Theta, DoubtError> {
        let mut values: Vec<(String, FeatureValue)> = Vec::new();
        for part in text
            .split(',')
            .map(str::trim)
            .filter(|part| !part.is_empty())
        {
            let Some((name, value)) = part.split_once('=') else {
                return Err(DoubtError::Usage(format!(
                    "--theta: `{part}` is not `feature=value` (e.g. controller=tuning_0,velocity=1.0)"
                )));
            };
            let (name, value) = (name.trim(), value.trim());
            if name.is_empty() || value.is_empty() {
                return Err(DoubtError::Usage(format!(
                    "--theta: `{part}` needs a feature name and a value"
                )));
            }
            if values.iter().any(|(seen, _)| seen == name) {
                return Err(DoubtError::Usage(format!(
                    "--theta: feature `{name}` is given twice"
                )));
            }
            let value = match value.parse::<f64>() {
                Ok(number) => FeatureValue::Number(number),
                Err(_) => FeatureValue::Category(value.to_string()),
            };
            values.push((name.to_string(), value));
        }
        Ok(Theta { values })
    }

    pub fn get(&self, name: &str) -> Option<&FeatureValue> {
        self.values
            .iter()
            .find(|(seen, _)| seen == name)
            .map(|(_, value)| value)
    }

    /// A copy with one feature set (added or replaced), for grids of thetas (`coco doubt show`).
    pub fn with(&self, name: &str, value: FeatureValue) -> Theta {
        let mut theta = self.clone();
        match theta.values.iter_mut().find(|(seen, _)| seen == name) {
            Some(slot) => slot.1 = value,
            None => theta.values.push((name.to_string(), value)),
        }
        theta
    }
}

impl DoubtSchema {
    /// The doubt schema of a constitution's text, through the compiler's one front end. A program with
    /// errors has no schema: the error says to run `coco check`, which shows them.
    pub fn from_program_text(text: &str) -> Result<DoubtSchema, DoubtError> {
        let sources =
            coco_compiler::flag_sources("program", text, &coco_compiler::Flags::default());
        let analysis = coco_compiler::analyse(&sources, &coco_compiler::FrontConfig::default());
        if analysis.has_errors() {
            return Err(DoubtError::Schema(
                "the program has errors (run `coco check` on it to see them)".to_string(),
            ));
        }
        let declarations: Vec<&ast::DoubtFeature> = analysis
            .program()
            .items
            .iter()
            .filter_map(|item| match item {
                ast::Item::DoubtFeature(feature) => Some(feature),
                _ => None,
            })
            .collect();
        DoubtSchema::from_declarations(&declarations)
    }

    /// Reads a program file and returns its doubt schema.
    pub fn from_program_file(path: &std::path::Path) -> Result<DoubtSchema, DoubtError> {
        let text = std::fs::read_to_string(path).map_err(|source| DoubtError::io(path, source))?;
        DoubtSchema::from_program_text(&text).map_err(|error| match error {
            DoubtError::Schema(message) => {
                DoubtError::Schema(format!("{}: {message}", path.display()))
            }
            other => other,
        })
    }

    /// The one place that reads the AST (its spans and term shapes may change; this function absorbs it).
    pub fn from_declarations(
        declarations: &[&ast::DoubtFeature],
    ) -> Result<DoubtSchema, DoubtError> {
        let mut features: Vec<FeatureSpec> = Vec::new();
        for declaration in declarations {
            if features.iter().any(|seen| seen.name == declaration.name) {
                return Err(DoubtError::Schema(format!(
                    "doubt feature `{}` is declared twice",
                    declaration.name
                )));
            }
            let domain = match &declaration.domain {
                ast::DoubtDomain::Categorical(terms) => {
                    let mut categories = Vec::new();
                    for term in terms {
                        match &term.kind {
                            ast::TermKind::Atom(name) => categories.push(name.clone()),
                            _ => {
                                return Err(DoubtError::Schema(format!(
                                    "doubt feature `{}`: categories must be atoms",
                                    declaration.name
                                )))
                            }
                        }
                    }
                    if categories.is_empty() {
                        return Err(DoubtError::Schema(format!(
                            "doubt feature `{}` has no categories",
                            declaration.name
                        )));
                    }
                    FeatureDomain::Categorical(categories)
                }
                ast::DoubtDomain::Continuous(lo, hi) => {
                    match (constant_number(lo), constant_number(hi)) {
                        (Some(lo), Some(hi)) if lo < hi => FeatureDomain::Continuous { lo, hi },
                        _ => {
                            return Err(DoubtError::Schema(format!(
                                "doubt feature `{}`: the range needs two numbers lo < hi",
                                declaration.name
                            )))
                        }
                    }
                }
            };
            features.push(FeatureSpec {
                name: declaration.name.clone(),
                domain,
            });
        }
        Ok(DoubtSchema { features })
    }

    /// The length of the context vector.
    pub fn context_width(&self) -> usize {
        self.features.iter().map(FeatureSpec::width).sum()
    }

    pub fn feature(&self, name: &str) -> Option<&FeatureSpec> {
        self.features.iter().find(|feature| feature.name == name)
    }

    /// The schema as the program would declare it, for messages.
    pub fn describe(&self) -> String {
        if self.features.is_empty() {
            return "no doubt features".to_string();
        }
        self.features
            .iter()
            .map(|feature| format!("{} {}", feature.name, feature.domain_text()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Checks that a model's schema (`self`) is the program's; the error names both sides.
    pub fn check_same(&self, program: &DoubtSchema) -> Result<(), DoubtError> {
        let mut problems = Vec::new();
        for feature in &program.features {
            match self.feature(&feature.name) {
                None => problems.push(format!(
                    "the program declares `{}` {} but the model has no such feature",
                    feature.name,
                    feature.domain_text()
                )),
                Some(model_feature) if model_feature.domain != feature.domain => {
                    problems.push(format!(
                        "feature `{}`: the program declares {} but the model was trained on {}",
                        feature.name,
                        feature.domain_text(),
                        model_feature.domain_text()
                    ))
                }
                Some(_) => {}
            }
        }
        for feature in &self.features {
            if program.feature(&feature.name).is_none() {
                problems.push(format!(
                    "the model has feature `{}` {} but the program does not declare it",
                    feature.name,
                    feature.domain_text()
                ));
            }
        }
        if problems.is_empty() && self.features != program.features {
            problems.push(format!(
                "the features are declared in another order: program ({}), model ({})",
                program.describe(),
                self.describe()
            ));
        }
        if problems.is_empty() {
            return Ok(());
        }
        Err(DoubtError::Schema(format!(
            "the doubt model does not fit the program: {}",
            problems.join("; ")
        )))
    }

    /// The context vector of a theta; warnings (clamped values) are returned beside it.
    pub fn context(
        &self,
        theta: &Theta,
        out_of_domain: OutOfDomain,
    ) -> Result<(Vec<f64>, Vec<String>), DoubtError> {
        for (name, _) in &theta.values {
            if self.feature(name).is_none() {
                return Err(DoubtError::Schema(format!(
                    "--theta: `{name}` is not a doubt feature of the program (it declares {})",
                    self.describe()
                )));
            }
        }
        let mut context = Vec::with_capacity(self.context_width());
        let mut warnings = Vec::new();
        for feature in &self.features {
            let Some(value) = theta.get(&feature.name) else {
                return Err(DoubtError::Schema(format!(
                    "--theta: doubt feature `{}` {} has no value",
                    feature.name,
                    feature.domain_text()
                )));
            };
            if let Some(warning) = encode_feature(feature, value, out_of_domain, &mut context)? {
                warnings.push(warning);
            }
        }
        Ok((context, warnings))
    }
}

/// Appends the encoding of one value to `context`; returns a warning when the value was clamped.
pub fn encode_feature(
    feature: &FeatureSpec,
    value: &FeatureValue,
    out_of_domain: OutOfDomain,
    context: &mut Vec<f64>,
) -> Result<Option<String>, DoubtError> {
    match (&feature.domain, value) {
        (FeatureDomain::Categorical(categories), FeatureValue::Category(category)) => {
            let Some(position) = categories.iter().position(|known| known == category) else {
                return Err(DoubtError::Schema(format!(
                    "doubt feature `{}`: `{category}` is not one of {}",
                    feature.name,
                    feature.domain_text()
                )));
            };
            context
                .extend((0..categories.len()).map(|idx| if idx == position { 1.0 } else { 0.0 }));
            Ok(None)
        }
        (FeatureDomain::Categorical(_), FeatureValue::Number(number)) => {
            Err(DoubtError::Schema(format!(
                "doubt feature `{}` is categorical {}, got the number {number}",
                feature.name,
                feature.domain_text()
            )))
        }
        (FeatureDomain::Continuous { .. }, FeatureValue::Category(category)) => {
            Err(DoubtError::Schema(format!(
                "doubt feature `{}` is a number in {}, got `{category}`",
                feature.name,
                feature.domain_text()
            )))
        }
        (FeatureDomain::Continuous { lo, hi }, FeatureValue::Number(number)) => {
            let number = *number;
            if !number.is_finite() {
                return Err(DoubtError::Schema(format!(
                    "doubt feature `{}`: {number} is not a finite number",
                    feature.name
                )));
            }
            let mut warning = None;
            let mut value = number;
            if number < *lo || number > *hi {
                match out_of_domain {
                    OutOfDomain::Error => {
                        return Err(DoubtError::Schema(format!(
                            "doubt feature `{}`: {number} is outside its declared range {} (use the clamp option to clamp it)",
                            feature.name,
                            feature.domain_text()
                        )))
                    }
                    OutOfDomain::Clamp => {
                        value = number.clamp(*lo, *hi);
                        warning = Some(format!(
                            "doubt feature `{}`: {number} is outside {}, clamped to {value}",
                            feature.name,
                            feature.domain_text()
                        ));
                    }
                }
            }
            context.push(scale_to_unit(value, *lo, *hi));
            Ok(warning)
        }
    }
}

/// `[lo, hi]` onto `[-1, 1]`.
pub fn scale_to_unit(value: f64, lo: f64, hi: f64) -> f64 {
    2.0 * (value - lo) / (hi - lo) - 1.0
}

/// A number written as a constant: `1`, `0.5`, `-3.14`, `-(1)`.
fn constant_number(term: &ast::Term) -> Option<f64> {
    match &term.kind {
        ast::TermKind::Int(value) => Some(*value as f64),
        ast::TermKind::Float(value) => Some(*value),
        ast::TermKind::Neg(inner) => constant_number(inner).map(|value| -value),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const PROGRAM: &str = "doubt_feature(controller, {tuning_0, tuning_1, tuning_2}).\n\
        doubt_feature(velocity, [0, 1]).\ndoubt_feature(heading, [-3.14, 3.14]).\n";

    #[test]
    fn testbed_schema_and_context() {
        let schema = DoubtSchema::from_program_text(PROGRAM).unwrap();
        assert_eq!(schema.context_width(), 5);
        let theta = Theta::parse("controller=tuning_1,velocity=0.25,heading=0").unwrap();
        let (context, warnings) = schema.context(&theta, OutOfDomain::Error).unwrap();
        assert_eq!(context, vec![0.0, 1.0, 0.0, -0.5, 0.0]);
        assert!(warnings.is_empty());
    }

    #[test]
    fn theta_errors_name_the_feature() {
        let schema = DoubtSchema::from_program_text(PROGRAM).unwrap();
        let missing = Theta::parse("controller=tuning_1,velocity=0.25").unwrap();
        let error = schema.context(&missing, OutOfDomain::Error).unwrap_err();
        assert!(error.to_string().contains("`heading`"), "{error}");
        let extra = Theta::parse("controller=tuning_1,velocity=0.2,heading=0,wind=3").unwrap();
        let error = schema.context(&extra, OutOfDomain::Error).unwrap_err();
        assert!(error.to_string().contains("`wind`"), "{error}");
        let unknown = Theta::parse("controller=tuning_9,velocity=0.2,heading=0").unwrap();
        let error = schema.context(&unknown, OutOfDomain::Error).unwrap_err();
        assert!(error.to_string().contains("tuning_9"), "{error}");
        let outside = Theta::parse("controller=tuning_0,velocity=1.5,heading=0").unwrap();
        let error = schema.context(&outside, OutOfDomain::Error).unwrap_err();
        assert!(error.to_string().contains("outside"), "{error}");
        let (context, warnings) = schema.context(&outside, OutOfDomain::Clamp).unwrap();
        assert_eq!(context[3], 1.0);
        assert_eq!(warnings.len(), 1);
        assert!(Theta::parse("controller").is_err());
        assert!(Theta::parse("velocity=1,velocity=2").is_err());
    }

    #[test]
    fn mismatch_names_both_sides() {
        let program = DoubtSchema::from_program_text(PROGRAM).unwrap();
        let model = DoubtSchema::from_program_text(
            "doubt_feature(controller, {tuning_0, tuning_1}).\ndoubt_feature(velocity, [0, 2]).\n\
             doubt_feature(wind, [0, 10]).\n",
        )
        .unwrap();
        let message = model.check_same(&program).unwrap_err().to_string();
        assert!(
            message.contains("{tuning_0, tuning_1, tuning_2}"),
            "{message}"
        );
        assert!(message.contains("{tuning_0, tuning_1}"), "{message}");
        assert!(message.contains("[0, 2]"), "{message}");
        assert!(message.contains("`heading`"), "{message}");
        assert!(message.contains("`wind`"), "{message}");
        assert!(program.check_same(&program).is_ok());
    }
}
