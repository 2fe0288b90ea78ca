//! The standard library: the `stdlib/*.coco` files, embedded at build time, and the builtin table parsed from
//! their `:- builtin(name(type, ...), kind).` declarations.
//!
//! The stdlib declares and the runtime implements: a builtin is a name, typed parameters, a kind saying what
//! the runtime provides (`deterministic` logic, a `probability` per argument tuple, or a `normal` random
//! variable) and the `%!` doc comment the language server shows on hover. The files are parsed with the
//! ordinary parser; a problem in them is the toolchain's fault, so it becomes a `Code::Internal` diagnostic
//! instead of a panic, and the declarations that did parse are still usable.

use crate::check::PredicateKey;
use coco_grammar::{ast, Code, Diagnostic, LineIndex, Span};
use serde::Serialize;
use std::collections::BTreeMap;

/// Deterministic builtins: `true`, `between/3`, `member/2`, ...
pub const PRELUDE: &str = include_str!("../../stdlib/prelude.coco");
/// Spatial relations from a StaR Map: `over/2`, `distance/2`, `depth/2`.
pub const SPATIAL: &str = include_str!("../../stdlib/spatial.coco");

/// The clause library (ProbLog's `library(lists)` and `library(apply)`, `crate::library`): Prolog
/// clauses, not declarations, so it is not one of [`FILES`].
pub const LISTS: &str = include_str!("../../stdlib/lists.pl");

/// The clause libraries a program gets only by loading them (`:- use_module(library(scope)).`), with
/// ProbLog's names: they add clauses to predicates a program may define itself (`':'/2`), or names
/// ProbLog has only with the library (`cut/1`).
pub const MODULES: &[(&str, &str)] = &[
    ("scope", include_str!("../../stdlib/scope.pl")),
    ("cut", include_str!("../../stdlib/cut.pl")),
];

/// A clause library parsed (`LISTS` or one of `MODULES`), its spans in `file`.
pub(crate) fn parse_library(
    file: coco_grammar::FileId,
    text: &str,
) -> (ast::SourceFile, Vec<Diagnostic>) {
    coco_grammar::parse(file, text)
}

/// Every stdlib file as (path relative to the repository root, text).
pub const FILES: &[(&str, &str)] = &[
    ("stdlib/prelude.coco", PRELUDE),
    ("stdlib/spatial.coco", SPATIAL),
];

/// What the runtime provides for a builtin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BuiltinKind {
    /// A logical predicate without probability (`member/2`).
    Deterministic,
    /// A probabilistic fact per ground argument tuple (`over/2`).
    Probability,
    /// A normal random variable per ground argument tuple (`distance/2`); a valid operand of a comparison.
    Normal,
}

impl BuiltinKind {
    pub fn as_str(self) -> &'static str {
        match self {
            BuiltinKind::Deterministic => "deterministic",
            BuiltinKind::Probability => "probability",
            BuiltinKind::Normal => "normal",
        }
    }

    pub fn parse(text: &str) -> Option<BuiltinKind> {
        Some(match text {
            "deterministic" => BuiltinKind::Deterministic,
            "probability" => BuiltinKind::Probability,
            "normal" => BuiltinKind::Normal,
            _ => return None,
        })
    }

    /// True for the kinds whose atoms denote numbers (random variables) rather than truth values.
    pub fn is_random_variable(self) -> bool {
        self == BuiltinKind::Normal
    }
}

/// The declared type of a builtin parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ParamType {
    /// A grid cell or position, bound by the evaluator (`x` in `over(x, red)`).
    Location,
    /// A map feature tag (`red`, `yellow`).
    Tag,
    Number,
    Integer,
    Atom,
    List,
    /// Anything.
    Term,
}

impl ParamType {
    pub const ALL: &'static [ParamType] = &[
        ParamType::Location,
        ParamType::Tag,
        ParamType::Number,
        ParamType::Integer,
        ParamType::Atom,
        ParamType::List,
        ParamType::Term,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            ParamType::Location => "location",
            ParamType::Tag => "tag",
            ParamType::Number => "number",
            ParamType::Integer => "integer",
            ParamType::Atom => "atom",
            ParamType::List => "list",
            ParamType::Term => "term",
        }
    }

    pub fn parse(text: &str) -> Option<ParamType> {
        ParamType::ALL
            .iter()
            .copied()
            .find(|param_type| param_type.as_str() == text)
    }
}

/// One declared builtin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Builtin {
    pub key: PredicateKey,
    pub params: Vec<ParamType>,
    pub kind: BuiltinKind,
    /// The `%!` doc comment, without the markers.
    pub doc: Option<String>,
    /// The file that declares it (`stdlib/spatial.coco`), or empty for the file being checked.
    pub file: String,
    /// The whole declaration, in `file`.
    pub span: Span,
    /// The name token, in `file`.
    pub name_span: Span,
}

impl Builtin {
    /// `distance(location, tag)`: the signature as declared, for hover text.
    pub fn signature(&self) -> String {
        if self.params.is_empty() {
            return self.key.name.clone();
        }
        let params: Vec<&str> = self.params.iter().map(|param| param.as_str()).collect();
        format!("{}({})", self.key.name, params.join(", "))
    }
}

/// The builtin table, and the problems found while building it (empty for a healthy toolchain).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Builtins {
    pub decls: BTreeMap<PredicateKey, Builtin>,
    pub diagnostics: Vec<Diagnostic>,
}

impl Builtins {
    pub fn get(&self, key: &PredicateKey) -> Option<&Builtin> {
        self.decls.get(key)
    }

    pub fn contains(&self, key: &PredicateKey) -> bool {
        self.decls.contains_key(key)
    }
}

/// Name/arity to kind of every stdlib builtin: what grounding needs to know of them.
pub fn builtin_kinds() -> std::collections::BTreeMap<(String, usize), BuiltinKind> {
    builtins()
        .decls
        .values()
        .map(|decl| ((decl.key.name.clone(), decl.key.arity), decl.kind))
        .collect()
}

/// The map relations: the stdlib builtins of kind `probability` or `normal`, whose value at a location a
/// StaR Map provides per cell. This is the typed seam between the compiler and the runtime: a circuit input
/// names one of these, and the runtime's StaR Map computes each (an exhaustive match, so a new variant
/// without an implementation does not build). A test checks that the stdlib declares exactly these.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MapRelation {
    /// `over(X, Tag)`: the probability that X lies inside a feature of the tag.
    Over,
    /// `distance(X, Tag)`: a normal random variable, the distance from X to the nearest such feature.
    Distance,
    /// `depth(X, Tag)`: a normal random variable, the `depth` property of the feature under X.
    Depth,
}

impl MapRelation {
    pub const ALL: [MapRelation; 3] =
        [MapRelation::Over, MapRelation::Distance, MapRelation::Depth];

    /// The builtin's name in the stdlib.
    pub fn name(self) -> &'static str {
        match self {
            MapRelation::Over => "over",
            MapRelation::Distance => "distance",
            MapRelation::Depth => "depth",
        }
    }

    pub fn from_name(name: &str) -> Option<MapRelation> {
        MapRelation::ALL
            .into_iter()
            .find(|relation| relation.name() == name)
    }
}

/// The builtin table of the embedded stdlib files, parsed once per process: every check, compilation,
/// REPL line and editor keystroke asks for it.
pub fn builtins() -> Builtins {
    static TABLE: std::sync::OnceLock<Builtins> = std::sync::OnceLock::new();
    TABLE.get_or_init(parse_builtins).clone()
}

/// Parses every stdlib file into the builtin table.
fn parse_builtins() -> Builtins {
    let mut table = Builtins::default();
    for (path, text) in FILES {
        let (file, diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), text);
        let line_index = LineIndex::new(text);
        for diagnostic in diagnostics {
            let (line, column) = line_index.line_col(diagnostic.span.start);
            table.diagnostics.push(internal(format!(
                "{path}:{line}:{column}: {}: {}",
                diagnostic.code, diagnostic.message
            )));
        }
        for item in &file.items {
            let ast::Item::Builtin(decl) = item else {
                let (line, column) = line_index.line_col(item.span().start);
                table.diagnostics.push(internal(format!(
                    "{path}:{line}:{column}: a stdlib file may only hold builtin declarations"
                )));
                continue;
            };
            match builtin_from_decl(decl, path) {
                Ok(builtin) => {
                    table.decls.insert(builtin.key.clone(), builtin);
                }
                Err(problem) => {
                    let (line, column) = line_index.line_col(problem.span.start);
                    table.diagnostics.push(internal(format!(
                        "{path}:{line}:{column}: {}",
                        problem.message
                    )));
                }
            }
        }
    }
    table
}

/// A declaration that does not make sense: an unknown kind or parameter type.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DeclProblem {
    pub span: Span,
    pub message: String,
}

/// Turns one parsed declaration into a table entry, or says which part is unknown.
pub(crate) fn builtin_from_decl(
    decl: &ast::BuiltinDecl,
    file: &str,
) -> Result<Builtin, DeclProblem> {
    let Some(kind) = BuiltinKind::parse(&decl.kind) else {
        return Err(DeclProblem {
            span: decl.kind_span,
            message: format!(
                "unknown builtin kind `{}` (expected `deterministic`, `probability` or `normal`)",
                decl.kind
            ),
        });
    };
    let mut params = Vec::with_capacity(decl.params.len());
    for (name, span) in &decl.params {
        let Some(param_type) = ParamType::parse(name) else {
            let known: Vec<&str> = ParamType::ALL.iter().map(|param| param.as_str()).collect();
            return Err(DeclProblem {
                span: *span,
                message: format!(
                    "unknown parameter type `{name}` (expected one of {})",
                    known.join(", ")
                ),
            });
        };
        params.push(param_type);
    }
    Ok(Builtin {
        key: PredicateKey::new(decl.name.clone(), params.len()),
        params,
        kind,
        doc: decl.doc.clone(),
        file: file.to_string(),
        span: decl.span,
        name_span: decl.name_span,
    })
}

fn internal(message: String) -> Diagnostic {
    Diagnostic::new(
        Code::Internal,
        Span::default(),
        format!("internal error in the stdlib: {message}"),
    )
    .with_help("this is a bug of the toolchain, please report it")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_and_types_round_trip() {
        for kind in [
            BuiltinKind::Deterministic,
            BuiltinKind::Probability,
            BuiltinKind::Normal,
        ] {
            assert_eq!(BuiltinKind::parse(kind.as_str()), Some(kind));
        }
        for param_type in ParamType::ALL {
            assert_eq!(ParamType::parse(param_type.as_str()), Some(*param_type));
        }
        assert_eq!(BuiltinKind::parse("gaussian"), None);
        assert_eq!(ParamType::parse("float"), None);
    }

    #[test]
    fn unknown_kind_is_a_problem_not_a_panic() {
        let decl = ast::BuiltinDecl {
            name: "over".into(),
            name_span: Span::new(11, 15),
            params: vec![("location".into(), Span::new(16, 24))],
            kind: "gaussian".into(),
            kind_span: Span::new(27, 35),
            doc: None,
            span: Span::new(0, 37),
        };
        let problem = builtin_from_decl(&decl, "x.coco").err();
        assert_eq!(problem.map(|problem| problem.span), Some(Span::new(27, 35)));
    }

    #[test]
    fn signature_lists_parameter_types() {
        let decl = ast::BuiltinDecl {
            name: "distance".into(),
            name_span: Span::new(0, 8),
            params: vec![
                ("location".into(), Span::new(9, 17)),
                ("tag".into(), Span::new(19, 22)),
            ],
            kind: "normal".into(),
            kind_span: Span::new(25, 31),
            doc: Some("distance".into()),
            span: Span::new(0, 33),
        };
        let builtin = builtin_from_decl(&decl, "stdlib/spatial.coco");
        assert_eq!(
            builtin.map(|builtin| builtin.signature()),
            Ok("distance(location, tag)".to_string())
        );
    }

    #[test]
    fn the_stdlib_declares_exactly_the_map_relations() {
        let table = builtins();
        let declared: std::collections::BTreeSet<&str> = table
            .decls
            .values()
            .filter(|builtin| builtin.kind != BuiltinKind::Deterministic)
            .map(|builtin| builtin.key.name.as_str())
            .collect();
        let relations: std::collections::BTreeSet<&str> = MapRelation::ALL
            .iter()
            .map(|relation| relation.name())
            .collect();
        assert_eq!(declared, relations);
    }
}
