//! The output of grounding: the relevant ground program. Ground atoms by id, their ground rules (a body of
//! literals and the probabilistic choice the clause instance makes), the choices, the per-cell inputs of
//! the spatial builtins, the continuous random variables and the comparisons on them, and the queries'
//! ground instances. `dump` is the stable text of `coco emit --stage ground`.

use super::term::{self, Interner, T};
use coco_grammar::ast::CompareOp;
use coco_grammar::Span;
use std::collections::BTreeMap;

/// Index of a ground atom in [`GroundProgram::atoms`].
pub type AtomId = u32;

/// How a builtin is evaluated: for grounding, `Probability` (`over/2`) is one probabilistic fact per ground
/// call whose probability is a per-cell input, `Normal` (`distance/2`) one normal random variable whose
/// mean and sigma are per-cell inputs.
pub use crate::stdlib::BuiltinKind;

#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Lit {
    Pos(AtomId),
    /// The negation of "one of these proofs holds" (`\+ G` for a ground G: the proofs of G).
    Neg(Vec<Vec<Lit>>),
    /// A comparison involving random variables, by index into [`GroundProgram::comparisons`].
    Compare(u32),
}

/// A probabilistic choice: a Boolean fact (values false/true) or an annotated disjunction (one value per
/// head, then "none").
#[derive(Clone, Debug)]
pub struct Choice {
    pub probs: Vec<f64>,
    pub name: String,
    // The clause this came from: every IR keeps its origin so a late problem can point at a line (no
    // phase reads it yet).
    #[allow(dead_code)]
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Rule {
    pub body: Vec<Lit>,
    /// The choice variable and the value it must take for this rule to fire.
    pub choice: Option<(u32, u32)>,
    // The clause this came from: every IR keeps its origin so a late problem can point at a line (no
    // phase reads it yet).
    #[allow(dead_code)]
    pub span: Span,
}

/// A parameter of a distribution: a number, or a per-cell input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Param {
    Const(f64),
    Input(u32),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Dist {
    Normal(Param, Param),
    Uniform(Param, Param),
    Beta(Param, Param),
    Exponential(Param),
}

/// A random variable: a ground distributional atom with its distribution, defined when `condition` (a
/// disjunction of proofs; empty proof = always) holds.
#[derive(Clone, Debug)]
pub struct RandomVar {
    #[allow(dead_code)]
    pub atom: AtomId,
    pub dist: Dist,
    pub condition: Vec<Vec<Lit>>,
    // The clause this came from: every IR keeps its origin so a late problem can point at a line (no
    // phase reads it yet).
    #[allow(dead_code)]
    pub span: Span,
}

/// A comparison with random variables: `lhs op rhs`, both ground arithmetic terms.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Comparison {
    pub op: CompareOpKey,
    pub lhs: T,
    pub rhs: T,
}

/// `CompareOp` as an ordered key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CompareOpKey(pub u8);

impl CompareOpKey {
    pub fn new(op: CompareOp) -> CompareOpKey {
        CompareOpKey(match op {
            CompareOp::Lt => 0,
            CompareOp::Gt => 1,
            CompareOp::Le => 2,
            CompareOp::Ge => 3,
            CompareOp::Eq => 4,
            CompareOp::Ne => 5,
        })
    }

    pub fn op(self) -> CompareOp {
        match self.0 {
            0 => CompareOp::Lt,
            1 => CompareOp::Gt,
            2 => CompareOp::Le,
            3 => CompareOp::Ge,
            4 => CompareOp::Eq,
            _ => CompareOp::Ne,
        }
    }
}

/// A per-cell input that a spatial builtin needs: `relation(args)` and which statistic.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct InputSpec {
    pub relation: crate::stdlib::MapRelation,
    /// The ground arguments as text (`x`, `red`).
    pub args: Vec<String>,
    pub stat: InputStat,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum InputStat {
    Probability,
    Mean,
    Sigma,
}

#[derive(Clone, Debug)]
pub struct QueryResult {
    /// The query as written.
    pub span: Span,
    /// The ground instances found, in order of discovery.
    pub answers: Vec<AtomId>,
    /// `query(\+ a)`: each instance is answered with the probability that it is false.
    pub negated: bool,
    /// The query has variables: only its derivable instances are answered.
    pub open: bool,
}

impl QueryResult {
    /// How an instance is printed: the atom, or `\+atom` for a negated query (as ProbLog prints it).
    pub fn instance_text(&self, program: &GroundProgram, atom: AtomId) -> String {
        let text = program.atom_text(atom);
        if self.negated {
            format!("\\+{text}")
        } else {
            text
        }
    }
}

/// The relevant ground program.
#[derive(Debug, Default)]
pub struct GroundProgram {
    pub interner: Interner,
    pub atoms: Vec<T>,
    pub rules: BTreeMap<AtomId, Vec<Rule>>,
    pub choices: Vec<Choice>,
    /// Atoms that are a probabilistic builtin: the input holding their probability.
    pub input_facts: BTreeMap<AtomId, u32>,
    pub random_vars: BTreeMap<AtomId, RandomVar>,
    pub comparisons: Vec<(Comparison, Span)>,
    pub inputs: Vec<InputSpec>,
    pub queries: Vec<QueryResult>,
    pub evidence: Vec<(AtomId, bool, Span)>,
}

impl GroundProgram {
    pub fn atom_text(&self, atom: AtomId) -> String {
        self.atoms.get(atom as usize).map_or_else(
            || "?".to_string(),
            |term| term::term_text(&self.interner, term),
        )
    }
}

impl GroundProgram {
    /// A stable text dump of the relevant ground program: choices, input facts, random variables,
    /// comparisons and rules, in id order.
    pub fn dump(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        for (id, choice) in self.choices.iter().enumerate() {
            let probs: Vec<String> = choice.probs.iter().map(|p| format!("{p:.10}")).collect();
            let _ = writeln!(out, "choice c{id} [{}] {}", probs.join(", "), choice.name);
        }
        for (atom, input) in &self.input_facts {
            let _ = writeln!(out, "input-fact {} = input{input}", self.atom_text(*atom));
        }
        for (id, spec) in self.inputs.iter().enumerate() {
            let _ = writeln!(
                out,
                "input{id} {}({}) {:?}",
                spec.relation.name(),
                spec.args.join(","),
                spec.stat
            );
        }
        for (atom, rv) in &self.random_vars {
            let _ = writeln!(
                out,
                "random {} ~ {:?} when {}",
                self.atom_text(*atom),
                rv.dist,
                self.proofs_text(&rv.condition)
            );
        }
        for (id, (comparison, _)) in self.comparisons.iter().enumerate() {
            let _ = writeln!(
                out,
                "compare k{id} {} {} {}",
                term::term_text(&self.interner, &comparison.lhs),
                comparison.op.op().as_str(),
                term::term_text(&self.interner, &comparison.rhs)
            );
        }
        for (atom, rules) in &self.rules {
            for rule in rules {
                let mut parts: Vec<String> = Vec::new();
                if let Some((choice, value)) = rule.choice {
                    parts.push(format!("c{choice}={value}"));
                }
                parts.extend(rule.body.iter().map(|lit| self.lit_text(lit)));
                let body = if parts.is_empty() {
                    "true".to_string()
                } else {
                    parts.join(", ")
                };
                let _ = writeln!(out, "{} :- {body}.", self.atom_text(*atom));
            }
        }
        out
    }

    fn lit_text(&self, lit: &Lit) -> String {
        match lit {
            Lit::Pos(atom) => self.atom_text(*atom),
            Lit::Neg(proofs) => format!("\\+ {}", self.proofs_text(proofs)),
            Lit::Compare(id) => format!("k{id}"),
        }
    }

    fn proofs_text(&self, proofs: &[Vec<Lit>]) -> String {
        let alternatives: Vec<String> = proofs
            .iter()
            .map(|proof| {
                if proof.is_empty() {
                    "true".to_string()
                } else {
                    proof
                        .iter()
                        .map(|lit| self.lit_text(lit))
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            })
            .collect();
        match alternatives.len() {
            0 => "false".to_string(),
            1 => alternatives.join(""),
            _ => format!("({})", alternatives.join("; ")),
        }
    }
}
