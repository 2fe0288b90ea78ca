//! The nesting shapes of issue 14 (item 1) as program texts, generated at any depth: the one list that
//! both the data harness (tests/reliability/depth.rs: the compiler, the REPL session and the language
//! server in process) and the `coco` binary's test (runtime/cli/tests/reliability.rs, which includes this
//! file by path: every subcommand) run, so the two cannot drift apart. Plain std, no dependencies.

/// One shape: its name and the program (a clause nested `depth` levels, and a query of it).
pub struct Shape {
    pub name: &'static str,
    pub text: String,
    /// False for `(a, (b, ...))`: a long body written with parentheses, not nesting. It is read as the
    /// conjunction it is and answered (`a` is true); every other shape is one E0018 at its clause.
    pub too_deep: bool,
}

/// The longest conjunction generated: past it a long body is a size test (a body of 10^6 goals takes
/// seconds in a release build and about 1 GB, bench/scale.sh), not a depth test.
const MAX_CONJUNCTION: usize = 100_000;

/// Every shape at `depth` levels (the conjunction at most [`MAX_CONJUNCTION`] goals long).
pub fn shapes(depth: usize) -> Vec<Shape> {
    let nested = |open: &str, leaf: &str, close: &str| {
        let mut text = open.repeat(depth);
        text.push_str(leaf);
        text.push_str(&close.repeat(depth));
        text
    };
    let conjunction = {
        let length = depth.min(MAX_CONJUNCTION);
        let goals: Vec<String> = (0..length).map(|i| format!("b{}", i % 10)).collect();
        format!("({}", goals.join(",(")) + &")".repeat(length)
    };
    let facts: String = (0..10).map(|i| format!("b{i}.\n")).collect();
    let shape = |name, text| Shape {
        too_deep: name != "conjunction",
        name,
        text,
    };
    vec![
        shape(
            "not",
            format!("a :- {}.\nb.\nquery(a).\n", nested("not(", "b", ")")),
        ),
        shape(
            "negation",
            format!("a :- {}b.\nb.\nquery(a).\n", "\\+ ".repeat(depth)),
        ),
        shape(
            "compound",
            format!("a :- p({}).\np(_).\nquery(a).\n", nested("f(", "x", ")")),
        ),
        shape(
            "list",
            format!("a :- p({}).\np(_).\nquery(a).\n", nested("[", "", "]")),
        ),
        shape(
            "conjunction",
            format!("{facts}a :- {conjunction}.\nquery(a).\n"),
        ),
        shape(
            "unification",
            format!(
                "a :- X = {}, p(X).\np(_).\nquery(a).\n",
                nested("f(", "x", ")")
            ),
        ),
        shape(
            "sum",
            format!(
                "a :- X is {}, X > 0.\nquery(a).\n",
                vec!["1"; depth].join("+")
            ),
        ),
    ]
}
