//! Why an answer is what it is: a query broken down through the rules that derive it (`:explain` in the
//! REPL, `coco explain` on the command line).
//!
//! How it works. The goal is unified with the head of every clause of its predicate; each applicable
//! clause's body, and each of its top-level literals (the conjuncts of a conjunction, the branches of a
//! disjunction), gets a probability of its own. Each such probability is exact: the literal (after the
//! head's substitution) becomes the body of a temporary clause `coco_explain_N(Loc) :- literal.`, and that
//! clause is answered by the same compiled inference as the query itself, at the same point. A literal
//! that calls a user predicate is broken down the same way, up to a depth limit. Each temporary clause is
//! an extra source beside the program for its own query, so the program itself is never changed.
//!
//! Without a location, every temporary clause and query goes into one run: the program is analysed and
//! compiled once for all the probabilities, and the temporary clauses may add at most the program's own
//! size (and a megabyte) of text, so a clause of 10^6 goals costs about two queries of it. At a location
//! (a point of a map) each probability is a run of its own, so their number is capped by
//! [`TEXT_PER_EXPLANATION`] bytes of program text analysed in all. Either way at most `max_nodes`
//! probabilities are computed, and a clause of 10^5 goals gets those of its first literals and a count
//! of the rest.
//!
//! From the tree come the two things a rule author asks: the most probable proof (at each predicate the
//! clause whose body is most probable; in a disjunction the most probable branch) and the literal that
//! costs most compliance (the least probable literal of the most probable clause at the top).

use coco_grammar::ast::{self, Body, BodyKind, Head, Item, Term, TermKind};
use coco_grammar::print;
use coco_grammar::{Diagnostic, SourceKind, SourceMap, Span};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The variable that carries the location (the goal's first argument) through the temporary clauses.
const LOCATION_VAR: &str = "CocoExplainLocation";
const TEMP_PREFIX: &str = "coco_explain_";

/// Bytes of program text the runs of one explanation at a location may analyse together (a second or
/// two of the front end, which reads a few megabytes a second): a larger program gets fewer
/// probabilities, at least [`MIN_NODES`].
pub const TEXT_PER_EXPLANATION: usize = 4 << 20;

/// Bytes of temporary clauses one run without a location may add beyond the program's own size.
const TEMP_TEXT_SLACK: usize = 1 << 20;

/// Probabilities an explanation computes however large the program (the goal, a clause, a literal).
const MIN_NODES: usize = 3;

/// How deep the breakdown goes below the goal, and how many probabilities it computes at most.
#[derive(Clone, Copy, Debug)]
pub struct ExplainConfig {
    pub max_depth: usize,
    pub max_nodes: usize,
}

impl Default for ExplainConfig {
    fn default() -> ExplainConfig {
        ExplainConfig {
            max_depth: 3,
            max_nodes: 200,
        }
    }
}

/// A goal with its probability and the clauses that derive it.
#[derive(Clone, Debug)]
pub struct Explanation {
    pub goal: String,
    pub probability: f64,
    pub clauses: Vec<ClauseExplanation>,
}

/// One clause of the goal's predicate, its body's probability, and its literals.
#[derive(Clone, Debug)]
pub struct ClauseExplanation {
    /// The clause as written.
    pub text: String,
    pub span: Span,
    /// The probability of the body (of the fact, for a clause without one).
    pub probability: f64,
    /// True when the literals are the branches of a disjunction rather than conjuncts.
    pub alternatives: bool,
    pub literals: Vec<LiteralExplanation>,
    /// Literals after these that got no probability of their own (past the explanation's budget).
    pub literals_left_out: usize,
}

/// One literal of a clause body after the head's substitution.
#[derive(Clone, Debug)]
pub struct LiteralExplanation {
    pub text: String,
    pub span: Span,
    pub probability: f64,
    /// The breakdown of a call to a user predicate.
    pub sub: Option<Explanation>,
}

/// Answers the temporary queries of a run (the sources are the program's, the temporary clauses and
/// the queries): each ground query answered, as printed (`coco_explain_3`), with its probability. A run
/// at a location has one query, and its first answer is taken.
pub type Evaluate<'a> = dyn FnMut(&SourceMap) -> Result<Vec<(String, f64)>, Vec<Diagnostic>> + 'a;

/// The tree before evaluation: every node names the temporary predicate whose probability it needs.
struct Plan<'a> {
    program: &'a ast::SourceFile,
    /// The temporary clauses, indexed by their number.
    clauses: Vec<String>,
    n_temps: usize,
    /// The bytes of the temporary clauses, and how many a run may add to the program.
    temp_bytes: usize,
    max_temp_bytes: usize,
    config: ExplainConfig,
    /// The location's text in the goal (`(1.8, 1.4)`), when the goal has one.
    location: Option<String>,
}

struct PlannedGoal {
    goal: String,
    temp: usize,
    clauses: Vec<PlannedClause>,
}

struct PlannedClause {
    text: String,
    span: Span,
    temp: usize,
    alternatives: bool,
    literals: Vec<PlannedLiteral>,
    literals_left_out: usize,
}

struct PlannedLiteral {
    text: String,
    span: Span,
    temp: usize,
    sub: Option<PlannedGoal>,
}

/// Why an explanation failed: the diagnostics, and the sources they point into (the program, the
/// temporary clauses and the query that failed).
#[derive(Debug)]
pub struct ExplainError {
    pub sources: SourceMap,
    pub diagnostics: Vec<Diagnostic>,
}

/// Explains `goal` in the program of `sources`. With `has_location`, the goal's first argument is the
/// location (a point), kept as one argument of every temporary predicate; `evaluate` answers each
/// temporary query at that location.
pub fn explain(
    sources: &SourceMap,
    program: &ast::SourceFile,
    goal: &Term,
    has_location: bool,
    config: ExplainConfig,
    evaluate: &mut Evaluate<'_>,
) -> Result<Explanation, ExplainError> {
    let mut args: Vec<Term> = goal.args().to_vec();
    let location = if has_location && !args.is_empty() {
        let text = location_text(&args[0]);
        args[0] = var(LOCATION_VAR);
        Some(text)
    } else {
        None
    };
    let name = goal.functor().map_or("", |(name, _)| name).to_string();
    let program_bytes: usize = sources.iter().map(|(_, source)| source.text.len()).sum();
    let (config, max_temp_bytes) = if location.is_some() {
        let affordable = TEXT_PER_EXPLANATION / program_bytes.max(1);
        let max_nodes = config.max_nodes.min(affordable.max(MIN_NODES));
        (
            ExplainConfig {
                max_nodes,
                ..config
            },
            usize::MAX,
        )
    } else {
        (config, program_bytes.saturating_add(TEMP_TEXT_SLACK))
    };
    let mut plan = Plan {
        program,
        clauses: Vec::new(),
        n_temps: 0,
        temp_bytes: 0,
        max_temp_bytes,
        config,
        location,
    };
    let planned = plan.goal(&name, &args, 0);
    let mut probabilities = BTreeMap::new();
    let failed = |run: SourceMap, diagnostics| ExplainError {
        sources: run,
        diagnostics,
    };
    match &plan.location {
        Some(location) => {
            for (temp, clause) in plan.clauses.iter().enumerate() {
                let mut run = sources.clone();
                run.add("(explain)", clause.clone(), SourceKind::ReplLine);
                let query = format!("{TEMP_PREFIX}{temp}({location})");
                run.add("(explain query)", query, SourceKind::Query);
                let answers = evaluate(&run).map_err(|diagnostics| failed(run, diagnostics))?;
                let probability = answers.first().map_or(0.0, |(_, probability)| *probability);
                probabilities.insert(temp, probability);
            }
        }
        None => {
            let mut run = sources.clone();
            run.add("(explain)", plan.clauses.join("\n"), SourceKind::ReplLine);
            for temp in 0..plan.clauses.len() {
                run.add(
                    "(explain query)",
                    format!("{TEMP_PREFIX}{temp}"),
                    SourceKind::Query,
                );
            }
            let answers: BTreeMap<String, f64> = evaluate(&run)
                .map_err(|diagnostics| failed(run, diagnostics))?
                .into_iter()
                .collect();
            for temp in 0..plan.clauses.len() {
                // A query without an answer has no proof: probability 0.
                let probability = answers.get(&format!("{TEMP_PREFIX}{temp}")).copied();
                probabilities.insert(temp, probability.unwrap_or(0.0));
            }
        }
    }
    Ok(resolve(planned, &probabilities))
}

impl Plan<'_> {
    /// A temporary clause whose body is `body` (with the location variable substituted back).
    fn temp(&mut self, body: &str) -> usize {
        let id = self.n_temps;
        self.n_temps += 1;
        let head = match self.location {
            Some(_) => format!("{TEMP_PREFIX}{id}({LOCATION_VAR})"),
            None => format!("{TEMP_PREFIX}{id}"),
        };
        let clause = format!("{head} :- {body}.");
        self.temp_bytes = self.temp_bytes.saturating_add(clause.len());
        self.clauses.push(clause);
        id
    }

    /// True once no further probability may be planned (the node count or the text is spent).
    fn is_full(&self) -> bool {
        self.n_temps >= self.config.max_nodes || self.temp_bytes >= self.max_temp_bytes
    }

    /// Text for people: the location variable shown as the location itself.
    fn show(&self, text: &str) -> String {
        match &self.location {
            Some(location) => text.replace(LOCATION_VAR, location),
            None => text.to_string(),
        }
    }

    fn goal(&mut self, name: &str, args: &[Term], depth: usize) -> PlannedGoal {
        let goal_term = compound(name, args);
        let goal_text = print::term(&goal_term);
        let temp = self.temp(&goal_text);
        let mut clauses = Vec::new();
        let program = self.program;
        for item in &program.items {
            let Item::Clause(clause) = item else {
                continue;
            };
            let heads: Vec<&Term> = match &clause.head {
                Head::Atom { atom, .. } | Head::Distribution { atom, .. } => vec![atom],
                Head::Disjunction(choices) => choices.iter().map(|choice| &choice.atom).collect(),
            };
            let Some(head) = heads
                .into_iter()
                .find(|head| head.functor() == Some((name, args.len())))
            else {
                continue;
            };
            if self.is_full() {
                break;
            }
            // Rename the clause's variables apart from the goal's (a recursive call `path(Z, 5)` against
            // `path(X, Y) :- edge(X, Z), path(Z, Y)` must not capture the clause's own Z).
            let mut taken = Vec::new();
            args.iter()
                .for_each(|arg| arg.collect_variables(&mut taken));
            let renaming = renaming_apart(clause, &taken);
            let head = substitute(head, &renaming);
            let Some(substitution) = unify_head(head.args(), args) else {
                continue;
            };
            let substitution = compose(&renaming, &substitution);
            let text = print::clause_as_written(clause);
            match &clause.body {
                None => {
                    let fact = print::term(&substitute(&head, &substitution));
                    let temp = self.temp(&fact);
                    clauses.push(PlannedClause {
                        text,
                        span: clause.span,
                        temp,
                        alternatives: false,
                        literals: Vec::new(),
                        literals_left_out: 0,
                    });
                }
                Some(body) => {
                    let body = substitute_body(body, &substitution);
                    let temp = self.temp(&print::body_text(&body));
                    let (alternatives, parts) = match &body.kind {
                        BodyKind::And(parts) => (false, parts.clone()),
                        BodyKind::Or(parts) => (true, parts.clone()),
                        _ => (false, vec![body.clone()]),
                    };
                    let mut literals = Vec::new();
                    for literal in &parts {
                        if self.is_full() {
                            break;
                        }
                        literals.push(self.literal(literal, depth));
                    }
                    clauses.push(PlannedClause {
                        text,
                        span: clause.span,
                        temp,
                        alternatives,
                        literals_left_out: parts.len() - literals.len(),
                        literals,
                    });
                }
            }
        }
        PlannedGoal {
            goal: self.show(&goal_text),
            temp,
            clauses,
        }
    }

    fn literal(&mut self, literal: &Body, depth: usize) -> PlannedLiteral {
        let text = print::body_text(literal);
        let temp = self.temp(&text);
        let sub = match &literal.kind {
            BodyKind::Goal(term) if depth + 1 < self.config.max_depth => match term.functor() {
                Some((name, arity)) if self.defines(name, arity) => {
                    Some(self.goal(name, term.args(), depth + 1))
                }
                _ => None,
            },
            _ => None,
        };
        PlannedLiteral {
            text: self.show(&text),
            span: literal.span,
            temp,
            sub,
        }
    }

    /// True when a clause of the program (not a temporary one) defines `name/arity`.
    fn defines(&self, name: &str, arity: usize) -> bool {
        self.program.items.iter().any(|item| {
            item.head_keys()
                .iter()
                .any(|(head, head_arity)| head == name && *head_arity == arity)
        })
    }
}

fn resolve(goal: PlannedGoal, probabilities: &BTreeMap<usize, f64>) -> Explanation {
    let p = |temp: usize| probabilities.get(&temp).copied().unwrap_or(f64::NAN);
    Explanation {
        goal: goal.goal,
        probability: p(goal.temp),
        clauses: goal
            .clauses
            .into_iter()
            .map(|clause| ClauseExplanation {
                text: clause.text,
                span: clause.span,
                probability: p(clause.temp),
                alternatives: clause.alternatives,
                literals_left_out: clause.literals_left_out,
                literals: clause
                    .literals
                    .into_iter()
                    .map(|literal| LiteralExplanation {
                        text: literal.text,
                        span: literal.span,
                        probability: p(literal.temp),
                        sub: literal.sub.map(|sub| resolve(sub, probabilities)),
                    })
                    .collect(),
            })
            .collect(),
    }
}

impl Explanation {
    /// The clause whose body is most probable (the first of equals).
    pub fn best_clause(&self) -> Option<&ClauseExplanation> {
        self.clauses.iter().fold(
            None,
            |best: Option<&ClauseExplanation>, clause| match best {
                Some(best) if best.probability >= clause.probability => Some(best),
                _ => Some(clause),
            },
        )
    }

    /// The least probable literal of the most probable clause: the one that costs most compliance.
    pub fn costliest_literal(&self) -> Option<&LiteralExplanation> {
        let clause = self.best_clause()?;
        if clause.alternatives {
            // In a disjunction the best branch decides; the one that costs most is the best one.
            return clause.literals.iter().fold(
                None,
                |best: Option<&LiteralExplanation>, literal| match best {
                    Some(best) if best.probability >= literal.probability => Some(best),
                    _ => Some(literal),
                },
            );
        }
        clause.literals.iter().fold(
            None,
            |worst: Option<&LiteralExplanation>, literal| match worst {
                Some(worst) if worst.probability <= literal.probability => Some(worst),
                _ => Some(literal),
            },
        )
    }

    /// The breakdown as indented text; `place` turns a span into `file:line` for the clause lines.
    pub fn render(&self, place: &dyn Fn(Span) -> String) -> String {
        let mut out = format!("{}: {}\n", self.goal, probability_text(self.probability));
        render_clauses(self, 1, place, &mut out);
        out.push_str("most probable proof:\n");
        render_proof(self, 1, &mut out);
        if let Some(literal) = self.costliest_literal() {
            // Point at the rule that defines the costly literal when there is one, else at the literal.
            let span = literal
                .sub
                .as_ref()
                .and_then(|sub| sub.best_clause())
                .map_or(literal.span, |clause| clause.span);
            let _ = writeln!(
                out,
                "costs most compliance: {} ({}), {}",
                literal.text,
                probability_text(literal.probability),
                place(span)
            );
        }
        out
    }
}

fn render_clauses(
    explanation: &Explanation,
    depth: usize,
    place: &dyn Fn(Span) -> String,
    out: &mut String,
) {
    let indent = "  ".repeat(depth);
    if explanation.clauses.is_empty() {
        let _ = writeln!(out, "{indent}(no clause applies)");
    }
    for clause in &explanation.clauses {
        let _ = writeln!(
            out,
            "{indent}{}: {}   [{}]",
            probability_text(clause.probability),
            clause.text,
            place(clause.span)
        );
        let joiner = if clause.alternatives { "or " } else { "" };
        for literal in &clause.literals {
            let _ = writeln!(
                out,
                "{indent}  {joiner}{}: {}",
                literal.text,
                probability_text(literal.probability)
            );
            if let Some(sub) = &literal.sub {
                render_clauses(sub, depth + 2, place, out);
            }
        }
        if clause.literals_left_out > 0 {
            let _ = writeln!(
                out,
                "{indent}  ... {} more literals, not broken down (each would compile the whole program again)",
                clause.literals_left_out
            );
        }
    }
}

fn render_proof(explanation: &Explanation, depth: usize, out: &mut String) {
    let indent = "  ".repeat(depth);
    let _ = writeln!(
        out,
        "{indent}{}: {}",
        explanation.goal,
        probability_text(explanation.probability)
    );
    let Some(clause) = explanation.best_clause() else {
        return;
    };
    let chosen: Vec<&LiteralExplanation> = if clause.alternatives {
        clause
            .literals
            .iter()
            .fold(
                None,
                |best: Option<&LiteralExplanation>, literal| match best {
                    Some(best) if best.probability >= literal.probability => Some(best),
                    _ => Some(literal),
                },
            )
            .into_iter()
            .collect()
    } else {
        clause.literals.iter().collect()
    };
    for literal in chosen {
        match &literal.sub {
            Some(sub) => render_proof(sub, depth + 1, out),
            None => {
                let _ = writeln!(
                    out,
                    "{indent}  {}: {}",
                    literal.text,
                    probability_text(literal.probability)
                );
            }
        }
    }
}

/// A location as written for people and in the temporary queries: a point as `(X, Y)`.
fn location_text(term: &Term) -> String {
    match &term.kind {
        TermKind::Compound(functor, args) if functor == "," && args.len() == 2 => {
            format!("({}, {})", print::term(&args[0]), print::term(&args[1]))
        }
        _ => print::term(term),
    }
}

/// Probabilities in explanations: 6 decimals (a breakdown is read, not diffed against ProbLog).
fn probability_text(value: f64) -> String {
    format!("{value:.6}")
}

fn var(name: &str) -> Term {
    Term::new(TermKind::Var(name.to_string()), Span::default())
}

fn compound(name: &str, args: &[Term]) -> Term {
    let kind = if args.is_empty() {
        TermKind::Atom(name.to_string())
    } else {
        TermKind::Compound(name.to_string(), args.to_vec())
    };
    Term::new(kind, Span::default())
}

/// Binds the head's variables to the goal's arguments; `None` when a head constant differs from the
/// goal's (the clause does not apply). A goal variable against a head constant applies (the clause may
/// bind it).
fn unify_head(head_args: &[Term], goal_args: &[Term]) -> Option<BTreeMap<String, Term>> {
    let mut substitution: BTreeMap<String, Term> = BTreeMap::new();
    for (head_arg, goal_arg) in head_args.iter().zip(goal_args) {
        match (&head_arg.kind, &goal_arg.kind) {
            (TermKind::Var(name), _) if name == "_" => {}
            // An anonymous goal argument binds nothing: the head's variable stays one variable in the
            // body (`p(X) :- q(X), r(X)` asked as `p(_)` is `q(X), r(X)`, not `q(_), r(_)`).
            (TermKind::Var(_), TermKind::Var(goal)) if goal == "_" => {}
            (TermKind::Var(name), _) => match substitution.get(name) {
                Some(bound) if print::term(bound) != print::term(goal_arg) => return None,
                _ => {
                    substitution.insert(name.clone(), goal_arg.clone());
                }
            },
            (_, TermKind::Var(_)) => {}
            _ if print::term(head_arg) == print::term(goal_arg) => {}
            _ => return None,
        }
    }
    Some(substitution)
}

fn collect_body_vars(body: &Body, names: &mut Vec<String>) {
    match &body.kind {
        BodyKind::Goal(term) => term.collect_variables(names),
        BodyKind::Not(inner) => collect_body_vars(inner, names),
        BodyKind::And(parts) | BodyKind::Or(parts) => {
            parts.iter().for_each(|part| collect_body_vars(part, names))
        }
        BodyKind::Compare(_, lhs, rhs)
        | BodyKind::Is(lhs, rhs)
        | BodyKind::Unify(lhs, rhs)
        | BodyKind::NotUnify(lhs, rhs) => {
            lhs.collect_variables(names);
            rhs.collect_variables(names);
        }
    }
}

/// New names for the clause's variables that the goal also uses (`Z` -> `Z1`), fresh in both.
fn renaming_apart(clause: &ast::Clause, taken: &[String]) -> BTreeMap<String, Term> {
    let mut clause_vars = Vec::new();
    match &clause.head {
        Head::Atom { atom, .. } | Head::Distribution { atom, .. } => {
            atom.collect_variables(&mut clause_vars)
        }
        Head::Disjunction(choices) => choices
            .iter()
            .for_each(|choice| choice.atom.collect_variables(&mut clause_vars)),
    }
    if let Some(body) = &clause.body {
        collect_body_vars(body, &mut clause_vars);
    }
    let mut renaming = BTreeMap::new();
    for name in clause_vars
        .iter()
        .filter(|name| taken.contains(name) && *name != "_")
    {
        let fresh = (1..)
            .map(|k| format!("{name}{k}"))
            .find(|candidate| !taken.contains(candidate) && !clause_vars.contains(candidate))
            .unwrap_or_else(|| format!("{name}_"));
        renaming.insert(name.clone(), var(&fresh));
    }
    renaming
}

/// The renaming followed by the head's substitution, as one substitution on the clause's variables.
fn compose(
    renaming: &BTreeMap<String, Term>,
    substitution: &BTreeMap<String, Term>,
) -> BTreeMap<String, Term> {
    let mut composed: BTreeMap<String, Term> = renaming
        .iter()
        .map(|(name, renamed)| (name.clone(), substitute(renamed, substitution)))
        .collect();
    for (name, term) in substitution {
        composed.entry(name.clone()).or_insert_with(|| term.clone());
    }
    composed
}

fn substitute(term: &Term, substitution: &BTreeMap<String, Term>) -> Term {
    let kind = match &term.kind {
        TermKind::Var(name) => match substitution.get(name) {
            Some(bound) => return bound.clone(),
            None => TermKind::Var(name.clone()),
        },
        TermKind::Compound(name, args) => TermKind::Compound(
            name.clone(),
            args.iter()
                .map(|arg| substitute(arg, substitution))
                .collect(),
        ),
        TermKind::List(items, tail) => TermKind::List(
            items
                .iter()
                .map(|item| substitute(item, substitution))
                .collect(),
            tail.as_ref()
                .map(|tail| Box::new(substitute(tail, substitution))),
        ),
        TermKind::Set(items) => TermKind::Set(
            items
                .iter()
                .map(|item| substitute(item, substitution))
                .collect(),
        ),
        TermKind::BinOp(op, lhs, rhs) => TermKind::BinOp(
            *op,
            Box::new(substitute(lhs, substitution)),
            Box::new(substitute(rhs, substitution)),
        ),
        TermKind::Neg(inner) => TermKind::Neg(Box::new(substitute(inner, substitution))),
        other => other.clone(),
    };
    Term::new(kind, term.span)
}

fn substitute_body(body: &Body, substitution: &BTreeMap<String, Term>) -> Body {
    let s = |term: &Term| substitute(term, substitution);
    let kind = match &body.kind {
        BodyKind::Goal(term) => BodyKind::Goal(s(term)),
        BodyKind::Not(inner) => BodyKind::Not(Box::new(substitute_body(inner, substitution))),
        BodyKind::And(parts) => BodyKind::And(
            parts
                .iter()
                .map(|part| substitute_body(part, substitution))
                .collect(),
        ),
        BodyKind::Or(parts) => BodyKind::Or(
            parts
                .iter()
                .map(|part| substitute_body(part, substitution))
                .collect(),
        ),
        BodyKind::Compare(op, lhs, rhs) => BodyKind::Compare(*op, s(lhs), s(rhs)),
        BodyKind::Is(lhs, rhs) => BodyKind::Is(s(lhs), s(rhs)),
        BodyKind::Unify(lhs, rhs) => BodyKind::Unify(s(lhs), s(rhs)),
        BodyKind::NotUnify(lhs, rhs) => BodyKind::NotUnify(s(lhs), s(rhs)),
    };
    Body {
        kind,
        span: body.span,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::query::{self, QueryRequest};
    use coco_compiler::FrontConfig;

    const GRAPH: &str = "0.6::edge(1, 2).\n0.1::edge(1, 3).\n0.4::edge(2, 5).\n0.8::edge(3, 5).\n\
                         path(X, Y) :- edge(X, Y).\npath(X, Y) :- edge(X, Z), path(Z, Y).\n";

    fn exact(run: &SourceMap) -> Result<Vec<(String, f64)>, Vec<Diagnostic>> {
        let (compiled, diagnostics) = query::compile(run, &QueryRequest::default());
        let compiled = compiled.ok_or(diagnostics)?;
        let answers = query::answer(&compiled).map_err(|diagnostic| vec![*diagnostic])?;
        Ok(answers
            .into_iter()
            .map(|answer| (answer.atom, answer.probability))
            .collect())
    }

    /// The explanation of `goal` in the program `text`, with exact answers.
    fn explain_text(text: &str, goal: &str) -> Result<Explanation, String> {
        let sources = SourceMap::single("program.pl", text);
        let analysis = coco_compiler::analyse(&sources, &FrontConfig::default());
        let (goal, _) = coco_grammar::parse_atom(coco_grammar::FileId(7), goal);
        let goal = goal.ok_or("no goal")?;
        explain(
            &sources,
            analysis.program(),
            &goal,
            false,
            ExplainConfig::default(),
            &mut exact,
        )
        .map_err(|error| format!("{:?}", error.diagnostics))
    }

    #[test]
    fn a_recursive_query_breaks_down_into_exact_clause_and_literal_probabilities(
    ) -> Result<(), String> {
        let explanation = explain_text(GRAPH, "path(1, 5)")?;
        // P(path(1,5)) = 1 - (1 - 0.6*0.4)(1 - 0.1*0.8) = 0.3008.
        assert!(
            (explanation.probability - 0.3008).abs() < 1e-12,
            "{}",
            explanation.probability
        );
        let [direct, via] = explanation.clauses.as_slice() else {
            return Err(format!("{} clauses", explanation.clauses.len()));
        };
        assert_eq!(direct.probability, 0.0);
        assert!((via.probability - 0.3008).abs() < 1e-12);
        // edge(1, Z): 1 - 0.4 * 0.9; path(Z, 5) with Z existential: edge(2,5) or edge(3,5).
        assert!((via.literals[0].probability - 0.64).abs() < 1e-12);
        assert!((via.literals[1].probability - (1.0 - 0.6 * 0.2)).abs() < 1e-12);
        // The recursive call is renamed apart: its own clause does not read edge(Z, Z).
        let sub = via.literals[1]
            .sub
            .as_ref()
            .ok_or("no breakdown of path(Z, 5)")?;
        let recursive = sub.clauses.get(1).ok_or("no recursive clause")?;
        assert_eq!(recursive.literals[0].text, "edge(Z, Z1)");
        assert_eq!(
            explanation
                .costliest_literal()
                .map(|literal| literal.text.as_str()),
            Some("edge(1, Z)")
        );
        Ok(())
    }

    #[test]
    fn an_anonymous_goal_argument_keeps_the_clause_variable_shared_by_its_literals(
    ) -> Result<(), String> {
        let explanation = explain_text(
            "0.5::q(1).\n0.5::q(2).\n0.5::r(1).\n0.6::r(2).\np(X) :- q(X), r(X).\n",
            "p(_)",
        )?;
        // Some X with q(X) and r(X): 1 - (1 - 0.25)(1 - 0.3) = 0.475; the clause's body is that same
        // event (read as q(_), r(_) it was 0.75 * 0.8 = 0.6).
        let [clause] = explanation.clauses.as_slice() else {
            return Err(format!("{} clauses", explanation.clauses.len()));
        };
        assert!((explanation.probability - 0.475).abs() < 1e-12);
        assert!(
            (clause.probability - 0.475).abs() < 1e-12,
            "{}",
            clause.probability
        );
        assert_eq!(clause.literals[0].text, "q(X)");
        Ok(())
    }
}
