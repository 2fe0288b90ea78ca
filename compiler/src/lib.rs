//! coco-compiler: resolve, typecheck, ground, and compile constitutions into arithmetic circuits.
//!
//! Architecture invariant: no IO and no threads. Every function here is a pure transformation of the
//! previous phase's output (AST -> checked program -> ground program -> formulas -> circuit); problems are
//! returned as `Diagnostic`s with spans into the source.

mod cancel;
mod check;
mod circuit;
mod compile;
pub mod driver;
mod ground;
mod knowledge;
pub mod library;
pub mod load;
mod logic;
pub mod stdlib;

// The compiler's surface: the driver, the checked program's symbols (for the language server), the
// compiled program and its circuit, and the stdlib's builtin declarations. Everything else is internal.
pub use cancel::Cancel;
pub use check::{
    BuiltinSymbol, CheckConfig, DoubtFeatureSymbol, PredicateKey, PredicateKind, PredicateSymbol,
    SymbolAt, Symbols, Use, UseSite,
};
pub use circuit::{Circuit, Node, NodeId, Scaled, Tape};
// The vocabulary of a circuit's leaves, so that evaluators outside the compiler can read its weights.
pub use compile::{
    CompileConfig, CompiledProgram, CompiledQuery, DrawTerm, SampleSpec, SampleTable,
    SampledComparison, SampledDist, SampledVar,
};
pub use driver::{
    add_flag_sources, analyse, compile, flag_sources, sort_diagnostics, Analysis, Checked, Flags,
    FrontConfig,
};
pub use ground::worlds::{most_probable_explanation, sample_worlds, Explanation};
pub use ground::{
    bytes_text, InputSpec, InputStat, Limits, DEFAULT_GROUNDING_BYTES, MAX_TERM_DEPTH,
};
pub use logic::{Distribution, InputId, RandomVar, Scalar, VarId, Weight};
pub use stdlib::MapRelation;

/// Internals for the differential tests and the benchmarks only (the knowledge compiler on hand-built
/// formulas, the formula arena, grounding a program without the checker). Not part of the surface: no
/// front end uses it, and an architecture test keeps it out of every crate's non-test code.
#[doc(hidden)]
pub mod testing {
    pub use crate::compile::compile as compile_program;
    pub use crate::compile::CompileConfig;
    pub use crate::ground::worlds::most_probable_explanation_of;
    pub use crate::knowledge::{to_ddnnf, to_ddnnf_within};
    pub use crate::logic::*;

    /// Parses `text` and compiles it with the default configuration and no stdlib declarations: the
    /// pipeline of the differential tests. `Err` holds the parse diagnostics (`parse: ...`) or, when
    /// compilation gave no program, its diagnostics (`compile: ...`).
    pub fn compile_source(text: &str) -> Result<crate::CompiledProgram, String> {
        let (file, diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), text);
        if !diagnostics.is_empty() {
            return Err(format!("parse: {diagnostics:?}"));
        }
        let (compiled, diagnostics) = compile_program(
            &file,
            &std::collections::BTreeMap::new(),
            &CompileConfig::default(),
        );
        compiled.ok_or_else(|| format!("compile: {diagnostics:?}"))
    }
}
