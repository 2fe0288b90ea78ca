//! The reliability set for grounding and compilation budgets (`reliability/budget/...` trials): programs
//! that used to run the machine out of memory, generated here (not committed as files), each with the
//! diagnostic it must end with now. CI runs this suite under an address-space limit (`.ci/run`), so a
//! runaway fails the build instead of taking the machine with it.
//!
//! The programs go through the same path as `coco query` (the driver, then the compiler on its large-stack
//! thread), with a grounding budget of [`TEST_GROUNDING_BYTES`] and a node budget of [`TEST_NODE_BUDGET`]
//! instead of the machine-sized defaults, so each case stops within a few seconds in a debug build; the
//! defaults are measured on the same programs with the release binary in bench/README.md.

pub mod depth;
mod shapes;

use coco_compiler::Limits;
use coco_eval::query::{self, QueryRequest};
use coco_grammar::SourceMap;

/// The grounding memory budget of these trials (64 MiB: a hundredth of what they used to take).
const TEST_GROUNDING_BYTES: usize = 64 << 20;

/// The node budget of these trials.
const TEST_NODE_BUDGET: usize = 30_000;

/// Goals of the long body (one probabilistic fact each).
const LONG_BODY: usize = 20_000;

/// One generated program and the error code it must end with (`None`: it must compile without errors).
pub struct Case {
    pub name: &'static str,
    pub source: String,
    pub expected: Option<&'static str>,
    /// A text the error's label or note must contain (what grew).
    pub mentions: &'static str,
    /// Rounds of one table's recursion allowed (`None`: the library default).
    pub max_rounds: Option<usize>,
}

impl Case {
    /// The grounding budget of this case: the test budget for the runaways, the library default for a
    /// program that is only large (20,000 facts with a rule each hold about 20 MB).
    fn grounding_bytes(&self) -> usize {
        match self.expected {
            Some(_) => TEST_GROUNDING_BYTES,
            None => Limits::default().max_bytes,
        }
    }
}

/// The cases of issue 14 (items 2, 3 and the quadratic body of item 11).
pub fn cases() -> Vec<Case> {
    let mut edges = String::new();
    // 40 distinct probabilistic edges on 10 nodes, chosen by a fixed rule (i -> i+1, i+2, i+3, i+7 mod 10).
    for from in 0..10 {
        for step in [1, 2, 3, 7] {
            edges.push_str(&format!("0.5::edge(n{from}, n{}).\n", (from + step) % 10));
        }
    }
    // 20,000 goals keep the debug build quick; bench/scale.sh measures 100,000 in release.
    let long_body_facts: String = (0..LONG_BODY).map(|i| format!("0.5::b{i}.\n")).collect();
    let long_body_goals: Vec<String> = (0..LONG_BODY).map(|i| format!("b{i}")).collect();
    vec![
        Case {
            name: "successor_call",
            source: "p(X) :- p(s(X)).\nquery(p(a)).\n".to_string(),
            expected: Some("E0406"),
            mentions: "`p/1` builds a term nested deeper than 1000 levels",
            max_rounds: None,
        },
        Case {
            name: "peano_naturals",
            source: "nat(0).\nnat(s(X)) :- nat(X).\nquery(nat(X)).\n".to_string(),
            expected: Some("E0406"),
            mentions: "`nat/1` builds a term nested deeper",
            max_rounds: None,
        },
        Case {
            name: "growing_lists",
            source: "l([]).\nl([a|T]) :- l(T).\nquery(l(X)).\n".to_string(),
            expected: Some("E0406"),
            mentions: "`l/1` gained a larger answer in each of 1000 rounds in a row",
            max_rounds: None,
        },
        Case {
            name: "counting_without_end",
            source: "count(0).\ncount(N) :- count(M), N is M+1.\nquery(count(X)).\n".to_string(),
            expected: Some("E0406"),
            mentions: "`count/1` grew past the grounding memory budget",
            max_rounds: None,
        },
        Case {
            name: "counting_rounds",
            source: "count(0).\ncount(N) :- count(M), N is M+1.\nquery(count(X)).\n".to_string(),
            expected: Some("E0406"),
            mentions: "`count/1` still gained answers after 10000 rounds of its recursion",
            max_rounds: Some(10_000),
        },
        Case {
            // A bounded recursion through one table, as long as the rounds limit allows: it must finish.
            name: "bounded_counting",
            source: "count(0).\ncount(N) :- count(M), M < 9000, N is M+1.\nquery(count(9000)).\n"
                .to_string(),
            expected: None,
            mentions: "",
            max_rounds: Some(10_000),
        },
        // The variables are read by nothing after their goal, so grounding keeps one partial solution per
        // goal (ground/tables.rs) and answers at once.
        Case {
            name: "nested_between",
            source: "a :- between(1, 1000, X), between(1, 1000, Y), between(1, 1000, Z).\nquery(a).\n"
                .to_string(),
            expected: None,
            mentions: "",
            max_rounds: None,
        },
        // The same goals with every variable in the head: 10^9 answers, stopped while the working states
        // are built.
        Case {
            name: "nested_between_answers",
            source: "a(X, Y, Z) :- between(1, 1000, X), between(1, 1000, Y), between(1, 1000, Z).\nquery(a(X, Y, Z)).\n"
                .to_string(),
            expected: Some("E0406"),
            mentions: "a clause of `a/3` has more than",
            max_rounds: None,
        },
        Case {
            name: "all_pairs_reachability",
            source: format!(
                "{edges}path(X, Y) :- edge(X, Y).\npath(X, Y) :- edge(X, Z), path(Z, Y).\nquery(path(X, Y)).\n"
            ),
            expected: Some("E0411"),
            mentions: "path/2",
            max_rounds: None,
        },
        // The same compilation inside a subquery (issue 12) stops at the same node budget.
        Case {
            name: "subquery_reachability",
            source: format!(
                "{edges}path(X, Y) :- edge(X, Y).\npath(X, Y) :- edge(X, Z), path(Z, Y).\nreach(X, Y, P) :- subquery(path(X, Y), P).\nquery(reach(X, Y, P)).\n"
            ),
            expected: Some("E0411"),
            mentions: "path/2",
            max_rounds: None,
        },
        Case {
            name: "long_body",
            source: format!(
                "{long_body_facts}a :- {}.\nquery(a).\n",
                long_body_goals.join(", ")
            ),
            expected: None,
            mentions: "",
            max_rounds: None,
        },
    ]
}

/// Compiles one case within the test budgets and checks how it ends.
pub fn run(case: &Case) -> Result<(), String> {
    let sources = SourceMap::single(format!("{}.pl", case.name), case.source.as_str());
    let request = QueryRequest {
        node_budget: Some(TEST_NODE_BUDGET),
        limits: Some(Limits {
            max_bytes: case.grounding_bytes(),
            max_rounds: case.max_rounds.unwrap_or(Limits::default().max_rounds),
            ..Limits::default()
        }),
        ..QueryRequest::default()
    };
    let (compiled, diagnostics) = query::compile(&sources, &request);
    let errors: Vec<&coco_grammar::Diagnostic> =
        diagnostics.iter().filter(|d| d.is_error()).collect();
    let codes: Vec<&str> = errors.iter().map(|d| d.code.as_str()).collect();
    match case.expected {
        None if errors.is_empty() && compiled.is_some() => Ok(()),
        None => Err(format!("expected no errors, got {codes:?}")),
        Some(code) => {
            if codes != [code] {
                return Err(format!("expected exactly [{code}], got {codes:?}"));
            }
            let text = errors
                .iter()
                .map(|d| format!("{} {:?} {:?}", d.message, d.label, d.notes))
                .collect::<String>();
            if !text.contains(case.mentions) {
                return Err(format!(
                    "the {code} does not say `{}`: {text}",
                    case.mentions
                ));
            }
            Ok(())
        }
    }
}
