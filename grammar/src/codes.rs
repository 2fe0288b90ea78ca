//! Every diagnostic code of the toolchain, with a line of documentation each. This is the one list; the
//! docs (`docs/diagnostics.md`) are checked against it by a test.
//!
//! Codes are stable: a code, once released, keeps its meaning. `E` codes are errors by default and `W` codes
//! warnings; a phase may raise a warning to an error (a missing `constitution/2` is an error for `coco eval`).

use serde::{Serialize, Serializer};

macro_rules! codes {
    ($( $variant:ident = $text:literal, $severity:ident, $doc:literal; )*) => {
        /// A stable diagnostic code.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Code {
            $( #[doc = $doc] $variant, )*
        }

        impl Code {
            pub const ALL: &'static [Code] = &[$( Code::$variant, )*];

            /// The code as printed: `E0101`.
            pub fn as_str(self) -> &'static str {
                match self { $( Code::$variant => $text, )* }
            }

            /// One line saying what the code means.
            pub fn doc(self) -> &'static str {
                match self { $( Code::$variant => $doc, )* }
            }

            pub fn default_severity(self) -> crate::diagnostic::Severity {
                match self { $( Code::$variant => crate::diagnostic::Severity::$severity, )* }
            }

            pub fn parse(text: &str) -> Option<Code> {
                match text { $( $text => Some(Code::$variant), )* _ => None }
            }
        }
    };
}

codes! {
    // Lexing and parsing: E00xx.
    UnexpectedCharacter = "E0001", Error, "a character that starts no token of the language";
    UnterminatedComment = "E0002", Error, "a `/*` block comment without its closing `*/`";
    UnterminatedString = "E0003", Error, "a string or quoted atom without its closing quote";
    InvalidNumber = "E0004", Error, "a number literal that does not fit (integer overflow, malformed exponent)";
    UnknownEscape = "E0005", Error, "an escape sequence in a quoted atom or string that the language does not define (`\\q`), as in SWI-Prolog";
    SyntaxError = "E0010", Error, "a token where the grammar expects something else";
    UnexpectedEof = "E0011", Error, "the file ends inside a clause (often a missing `.`)";
    InvalidHead = "E0012", Error, "a clause head that is not an atom or compound term";
    InvalidGoal = "E0013", Error, "a body goal that is not an atom, compound, comparison, negation or unification";
    MalformedDirective = "E0014", Error, "a `query`, `evidence` or `doubt_feature` directive of the wrong shape";
    MalformedBuiltin = "E0015", Error, "a `builtin` declaration of the wrong shape (stdlib files)";
    NotOneClause = "E0016", Error, "a clause given with `--set` (or the REPL's `:set`) that is not exactly one clause";
    NotAnAtom = "E0017", Error, "a `--query` or `--evidence` value that is not exactly one atom";
    TooManyDiagnostics = "E0019", Error, "more problems in one source than are shown (the first 200 are; warning severity when only warnings were left out)";
    TermTooDeep = "E0018", Error, "a clause whose terms nest deeper than the toolchain reads (1,000 levels)";

    // Resolution: E01xx.
    UnknownPredicate = "E0101", Error, "a goal calls a predicate that no clause, builtin or declaration defines";
    ArityMismatch = "E0102", Error, "a predicate is used with a number of arguments that no definition has";
    Unsupported = "E0103", Error, "a Prolog construct outside the supported fragment (`bagof`, `assert`, cut, if-then-else, ...)";
    BuiltinRedefined = "E0104", Error, "a clause defines a predicate that is a builtin of the runtime";
    LoadFailed = "E0105", Error, "a file named by `consult/1` or `csv_load/2` that cannot be read, or a CSV row that gives no fact (the message names the file and row)";

    // Typing and safety: E02xx.
    UnsafeHeadVariable = "E0201", Error, "a head variable that no positive body goal binds (the clause is not range-restricted)";
    UnsafeNegatedVariable = "E0202", Error, "a variable under negation that no earlier positive goal binds";
    ProbabilityOutOfRange = "E0203", Error, "a probability annotation outside [0, 1]";
    DisjunctionMassAboveOne = "E0204", Error, "the probabilities of an annotated disjunction add up to more than 1";
    DistributionArity = "E0205", Error, "a distribution with the wrong number of parameters";
    InvalidDistributionParameter = "E0206", Error, "a constant distribution parameter outside its domain (sigma <= 0, a > b, ...)";
    UnknownDistribution = "E0207", Error, "a distribution name that is not `normal`, `uniform`, `beta` or `exponential`";
    NonNumericComparison = "E0208", Error, "an arithmetic comparison or `is` on a term that is not a number";
    NonNumericProbability = "E0209", Error, "a probability annotation that is not a number, a variable, or an arithmetic expression";

    // Doubt features: E03xx.
    DoubtFeatureRedeclared = "E0301", Error, "a doubt feature declared twice";
    DoubtDomainInvalid = "E0302", Error, "a doubt feature with an empty categorical domain or a reversed continuous range";
    DoubtDomainDuplicate = "E0303", Error, "a categorical doubt domain listing the same value twice";

    // Program structure and inference: E04xx / W04xx.
    MissingConstitution = "W0401", Warning, "no `constitution/2` entry clause (an error when evaluating a landscape)";
    NegativeCycle = "E0402", Error, "a cycle through negation: the program is not stratified";
    ImpossibleEvidence = "E0403", Error, "the evidence has probability 0, so no conditional probability exists";
    MonteCarloEstimate = "W0404", Warning, "a clause that exact inference cannot handle; its probability is a seeded Monte Carlo estimate";
    QueryMatchesNothing = "W0405", Warning, "a query whose atom has no derivation; its probability is 0";
    GroundingLimit = "E0406", Error, "grounding exceeded its limit (an infinite or very large ground program)";
    NonGroundQuery = "E0407", Error, "a goal that must be ground (arithmetic, a random variable) is not when it runs";
    CircuitTooLarge = "E0411", Error, "exact compilation needs more circuit nodes than the node budget (`--node-budget`)";
    ContradictoryEvidence = "E0408", Error, "the same atom given as evidence both true and false";
    MapInputMisplaced = "E0409", Error, "a map relation that a landscape cannot provide: read at another location than the cell, or with a tag that is not an atom";
    NegationCycleUndecided = "W0412", Warning, "predicates that depend on their own negation: the ground program decides (E0402 only when a ground atom depends on its own negation)";
    UnknownPredicateFails = "W0414", Warning, "a call of a predicate nothing defines, under `:- unknown(fail).`: it fails instead of being an error";
    LandscapeQuery = "E0410", Error, "a landscape query that is not one ground instance with the location as its first argument";
    Cancelled = "E0413", Error, "the compilation was cancelled before it finished (Ctrl-C at the REPL)";
    CallMode = "E0416", Error, "a builtin called with an argument of the wrong kind (`subquery/2` with its probability already bound, a goal that is not callable)";

    // Lints: W05xx.
    UnusedPredicate = "W0501", Warning, "a predicate that no query, entry clause or other clause uses";
    SingletonVariable = "W0502", Warning, "a variable that occurs once in its clause (write `_` or `_Name` if that is meant)";

    // Internal.
    Internal = "E9999", Error, "an internal error of the toolchain: please report it";
}

impl Serialize for Code {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
