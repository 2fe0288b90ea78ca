//! The grounder's budget: how large the relevant ground program may grow before grounding stops with
//! E0406 naming the predicate that grew, instead of running the machine out of memory.
//!
//! Counts alone (atoms, tables, passes) do not bound memory: an atom can be a term of any size, and a
//! body can multiply its working states (three nested `between(1, 1000, _)` are 10^9 states) without
//! making a single atom. So the budget also keeps an estimate of the bytes grounding holds, and a limit
//! on term depth:
//! - every atom and table it keeps is measured once, when it is made (nodes times the size of a term
//!   node, plus the index entries that point at it), and charged to its predicate;
//! - every ground rule of the current pass is charged by its number of literals (rules are rebuilt each
//!   pass, so their bytes are reset with them);
//! - the working states of a body (a substitution and literals each) are checked against what is left,
//!   before they are all built;
//! - a term deeper than [`MAX_TERM_DEPTH`] levels is refused, the nesting limit of the whole toolchain
//!   (E0018 in the front end). List tails do not count as depth: a long list is long, not deep, and is
//!   bounded by its bytes.
//!
//! Measuring is iterative and capped at what is left of the budget, so a term that doubles at every
//! step (`p(X) :- p(f(X, X))`) is refused after one look instead of being walked in exponential time.
//! The estimate is deterministic (it depends on the program, not on the allocator), so the same program
//! stops at the same place on every run; it is calibrated against the peak resident memory of the
//! reproducers in `tests/reliability.rs` (see docs/notes/budgets.md).

use super::term::{Interner, Sym, T};
use std::collections::BTreeMap;

/// The nesting limit of the toolchain (the front end's E0018), also for terms grounding builds.
pub const MAX_TERM_DEPTH: usize = 1_000;

/// Estimated bytes grounding may hold when the caller does not say (the command line fits its default
/// to the machine's memory: runtime/cli/src/budget.rs; the compiler itself reads nothing of the machine).
pub const DEFAULT_GROUNDING_BYTES: usize = 1 << 30;

/// Rounds of one table's local fixpoint when the caller does not say. A round costs a few microseconds,
/// so a recursion that counts without end (`count(N) :- count(M), N is M + 1`) stops in about a second
/// instead of filling the memory budget for a minute; a recursion through one table that really needs more
/// than 100,000 steps is rare (a chain of that length is usually many atoms of one table in few rounds).
pub const DEFAULT_MAX_ROUNDS: usize = 100_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    pub max_atoms: usize,
    pub max_tables: usize,
    pub max_passes: usize,
    /// Estimated bytes of the ground program and of the grounder's working states.
    pub max_bytes: usize,
    /// Deepest term grounding may build.
    pub max_term_depth: usize,
    /// Semi-naive rounds one table's local fixpoint may take (each round gained answers).
    pub max_rounds: usize,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            max_atoms: 5_000_000,
            max_tables: 2_000_000,
            max_passes: 10_000,
            max_bytes: DEFAULT_GROUNDING_BYTES,
            max_term_depth: MAX_TERM_DEPTH,
            max_rounds: DEFAULT_MAX_ROUNDS,
        }
    }
}

/// Bytes of one term node (the enum, and the shared slice header of a compound's arguments).
const NODE_BYTES: usize = std::mem::size_of::<T>() + 16;
/// Bytes of the bookkeeping around a kept atom: its id in the atom list, the index entry, the answer
/// set and list of its table.
const ATOM_OVERHEAD: usize = 96;
/// Bytes of a table besides its call term.
const TABLE_OVERHEAD: usize = 160;
/// Bytes of a ground rule besides its literals (its entry in its atom's rule set: the literal list, the
/// choice and the span, in a B-tree node).
const RULE_OVERHEAD: usize = std::mem::size_of::<super::RuleKey>() + 48;
/// Bytes of an atom's first rule on top of that: its rule set allocates a whole B-tree leaf (eleven
/// entries), and the map of rules an entry for it. Measured: `count(N) :- count(M), N is M + 1` holds
/// about 850 bytes per answer, most of it this leaf.
const FIRST_RULE_OVERHEAD: usize = 11 * std::mem::size_of::<super::RuleKey>() + 64;
/// Working states live in vectors that grow by doubling, and the states of the previous goal are still
/// held while the next goal's are built: charged at one and a half times their own bytes.
const STATES_SLACK_NUMERATOR: usize = 3;

/// What went over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reason {
    Atoms,
    Tables,
    Passes,
    Bytes,
    Depth,
    States(usize),
    /// A table's local fixpoint took more rounds than the limit.
    Rounds,
    /// A table's answers grew larger in every round, for more rounds than the depth limit.
    Growing,
    /// Cancelled from outside (`cancel.rs`): not a limit, reported as E0413.
    Cancelled,
}

/// What one table's local fixpoint has done so far (`Budget::admit_round`).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct RoundWatch {
    rounds: usize,
    /// Consecutive rounds whose largest new answer was larger than every answer before.
    growing_rounds: usize,
    largest: usize,
}

#[derive(Clone, Copy, Debug, Default)]
struct Growth {
    atoms: usize,
    tables: usize,
    bytes: usize,
}

pub(super) struct Budget {
    limits: Limits,
    /// Looked at beside the limits: once set, every check fails with [`Reason::Cancelled`].
    cancel: crate::Cancel,
    /// Bytes of the atoms and tables (kept for the whole grounding).
    kept_bytes: usize,
    /// Bytes of the current pass's rules.
    rule_bytes: usize,
    per_predicate: BTreeMap<(Sym, usize), Growth>,
    /// The predicate whose table is being evaluated (it owns the working states).
    pub(super) current: Option<(Sym, usize)>,
    /// Why grounding stopped, and the predicate it names.
    pub(super) exceeded: Option<(Reason, Option<(Sym, usize)>)>,
    /// The first term that was too deep, as text (for the diagnostic).
    deep_term: Option<String>,
}

impl Budget {
    pub(super) fn new(limits: Limits, cancel: crate::Cancel) -> Budget {
        Budget {
            limits,
            cancel,
            kept_bytes: 0,
            rule_bytes: 0,
            per_predicate: BTreeMap::new(),
            current: None,
            exceeded: None,
            deep_term: None,
        }
    }

    pub(super) fn limits(&self) -> &Limits {
        &self.limits
    }

    fn used(&self) -> usize {
        self.kept_bytes.saturating_add(self.rule_bytes)
    }

    fn left(&self) -> usize {
        self.limits.max_bytes.saturating_sub(self.used())
    }

    /// True (and the reason recorded) once grounding was cancelled.
    fn cancelled(&mut self) -> bool {
        if self.cancel.is_set() {
            self.exceed(Reason::Cancelled, self.current);
            return true;
        }
        false
    }

    /// Records a cancellation seen outside the budget's checks (a subquery's compilation).
    pub(super) fn note_cancelled(&mut self) {
        self.exceed(Reason::Cancelled, self.current);
    }

    /// True when grounding stopped because it was cancelled, not at a limit.
    pub(super) fn was_cancelled(&self) -> bool {
        matches!(self.exceeded, Some((Reason::Cancelled, _)))
    }

    fn exceed(&mut self, reason: Reason, predicate: Option<(Sym, usize)>) {
        if self.exceeded.is_none() {
            self.exceeded = Some((reason, predicate));
        }
    }

    /// Charges a term grounding keeps (an atom, or a table's call); false when it goes over a limit.
    fn admit_term(
        &mut self,
        term: &T,
        overhead: usize,
        interner: &Interner,
        is_table: bool,
    ) -> bool {
        if self.cancelled() {
            return false;
        }
        let predicate = term.functor();
        let cap = self.left() / NODE_BYTES + 1;
        let nodes = match measure(term, cap, self.limits.max_term_depth) {
            Ok(nodes) => nodes,
            Err(Over::Deep) => {
                self.deep_term = Some(abbreviated(term, interner));
                self.exceed(Reason::Depth, predicate);
                return false;
            }
            Err(Over::Large) => {
                self.exceed(Reason::Bytes, predicate);
                return false;
            }
        };
        let bytes = nodes * NODE_BYTES + overhead;
        self.kept_bytes = self.kept_bytes.saturating_add(bytes);
        if let Some(key) = predicate {
            let entry = self.per_predicate.entry(key).or_default();
            entry.bytes += bytes;
            if is_table {
                entry.tables += 1;
            } else {
                entry.atoms += 1;
            }
        }
        if self.used() > self.limits.max_bytes {
            let largest = self.largest();
            self.exceed(Reason::Bytes, largest);
            return false;
        }
        true
    }

    /// Charges a new ground atom; false when it goes over a limit.
    pub(super) fn admit_atom(&mut self, term: &T, n_atoms: usize, interner: &Interner) -> bool {
        if n_atoms >= self.limits.max_atoms {
            let largest = self.largest();
            self.exceed(Reason::Atoms, largest);
            return false;
        }
        self.admit_term(term, ATOM_OVERHEAD, interner, false)
    }

    /// Charges a new table; false when it goes over a limit.
    pub(super) fn admit_table(&mut self, call: &T, n_tables: usize, interner: &Interner) -> bool {
        if n_tables >= self.limits.max_tables {
            let largest = self.largest();
            self.exceed(Reason::Tables, largest);
            return false;
        }
        self.admit_term(call, TABLE_OVERHEAD, interner, true)
    }

    /// Charges a new ground rule of `n_lits` literals (`first`: the first rule of its atom); false when
    /// it goes over the bytes.
    pub(super) fn admit_rule(
        &mut self,
        predicate: Option<(Sym, usize)>,
        n_lits: usize,
        first: bool,
    ) -> bool {
        if self.cancelled() {
            return false;
        }
        let bytes = RULE_OVERHEAD
            + if first { FIRST_RULE_OVERHEAD } else { 0 }
            + n_lits * std::mem::size_of::<super::Lit>();
        self.rule_bytes = self.rule_bytes.saturating_add(bytes);
        if let Some(key) = predicate {
            self.per_predicate.entry(key).or_default().bytes += bytes;
        }
        if self.used() > self.limits.max_bytes {
            let largest = self.largest();
            self.exceed(Reason::Bytes, largest);
            return false;
        }
        true
    }

    /// A new pass rebuilds the rules: their bytes start again from zero.
    pub(super) fn clear_rules(&mut self) {
        self.rule_bytes = 0;
    }

    /// Whether `n_states` working states of `state_bytes` each fit in what is left.
    pub(super) fn admit_states(&mut self, n_states: usize, state_bytes: usize) -> bool {
        let bytes = n_states.saturating_mul(state_bytes) / 2 * STATES_SLACK_NUMERATOR;
        if self.cancelled() {
            return false;
        }
        if bytes <= self.left() {
            return true;
        }
        let current = self.current;
        self.exceed(Reason::States(n_states), current);
        false
    }

    /// After a round of a table's local fixpoint that gained `new_answers`; false when the recursion looks
    /// endless: more than `max_rounds` rounds, or a largest answer that grew in each of more than
    /// `max_term_depth` rounds in a row (a list one cell longer every round: the bytes grow quadratically,
    /// and this is the term-depth limit for terms that grow in length instead of depth).
    pub(super) fn admit_round<'t>(
        &mut self,
        watch: &mut RoundWatch,
        new_answers: impl Iterator<Item = &'t T>,
    ) -> bool {
        watch.rounds += 1;
        if self.cancelled() {
            return false;
        }
        if watch.rounds > self.limits.max_rounds {
            let current = self.current;
            self.exceed(Reason::Rounds, current);
            return false;
        }
        let cap = self.left() / NODE_BYTES + 1;
        let largest = new_answers
            .map(|term| measure(term, cap, usize::MAX).unwrap_or(cap))
            .max()
            .unwrap_or(0);
        if largest > watch.largest {
            watch.largest = largest;
            watch.growing_rounds += 1;
        } else {
            watch.growing_rounds = 0;
        }
        if watch.growing_rounds > self.limits.max_term_depth {
            let current = self.current;
            self.exceed(Reason::Growing, current);
            return false;
        }
        true
    }

    /// A pass over the limit of passes.
    pub(super) fn exceed_passes(&mut self) {
        let largest = self.largest();
        self.exceed(Reason::Passes, largest);
    }

    /// The predicate holding the most bytes.
    fn largest(&self) -> Option<(Sym, usize)> {
        self.per_predicate
            .iter()
            .max_by(|a, b| a.1.bytes.cmp(&b.1.bytes).then_with(|| b.0.cmp(a.0)))
            .map(|(key, _)| *key)
    }

    /// The label, the note and the help of the E0406 diagnostic: what grew, how large it was, and what
    /// to do, which depends on the cause: only the byte limits have a flag (`--memory-budget`); the
    /// round, growth, depth and count limits stop recursions that do not terminate.
    pub(super) fn explain(&self, interner: &Interner) -> (String, String, String) {
        let (reason, predicate) = self.exceeded.unwrap_or((Reason::Passes, self.largest()));
        let name = predicate.map_or("the program".to_string(), |(sym, arity)| {
            format!("`{}/{arity}`", interner.name(sym))
        });
        let growth = predicate
            .and_then(|key| self.per_predicate.get(&key))
            .copied()
            .unwrap_or_default();
        let held = format!(
            "{} ground atoms and {} tables of {name}, about {} of {} in all",
            growth.atoms,
            growth.tables,
            bytes_text(growth.bytes),
            bytes_text(self.used())
        );
        let label = match reason {
            Reason::Atoms => format!(
                "{name} grew past {} ground atoms",
                self.limits.max_atoms
            ),
            Reason::Tables => format!(
                "{name} grew past {} tables (call patterns)",
                self.limits.max_tables
            ),
            Reason::Passes => format!(
                "{name} still grew after {} passes",
                self.limits.max_passes
            ),
            Reason::Bytes => format!(
                "{name} grew past the grounding memory budget of {}",
                bytes_text(self.limits.max_bytes)
            ),
            Reason::Depth => format!(
                "{name} builds a term nested deeper than {} levels: `{}`",
                self.limits.max_term_depth,
                self.deep_term.as_deref().unwrap_or("?")
            ),
            Reason::Rounds => format!(
                "{name} still gained answers after {} rounds of its recursion",
                self.limits.max_rounds
            ),
            Reason::Cancelled => format!("cancelled while grounding {name}"),
            Reason::Growing => format!(
                "{name} gained a larger answer in each of {} rounds in a row (a term that grows without end)",
                self.limits.max_term_depth
            ),
            Reason::States(n) => format!(
                "a clause of {name} has more than {n} partial solutions, past the grounding memory budget of {}",
                bytes_text(self.limits.max_bytes)
            ),
        };
        let endless = "a recursion without a base case that is reached (`count(N) :- count(M), N is M + 1` with no bound, \
             `p(X) :- p(s(X))`) does not terminate: bound it (e.g. `N < 100`, a depth argument)";
        let help = match reason {
            Reason::Bytes => format!(
                "raise `--memory-budget` (now {}) for a program that is just large; {endless}",
                bytes_text(self.limits.max_bytes)
            ),
            Reason::States(_) => format!(
                "the goals of one body multiply their solutions (nested `between/3`, a join of large relations): \
                 bind variables earlier or split the clause, or raise `--memory-budget` (now {})",
                bytes_text(self.limits.max_bytes)
            ),
            Reason::Rounds => format!(
                "{name} does not reach a fixpoint: each round derives new answers, as a count without an upper \
                 bound does (`N is M + 1` and no `N < 100`); bound the recursion (no flag raises the limit of \
                 {} rounds)",
                self.limits.max_rounds
            ),
            Reason::Growing => format!(
                "{name} does not terminate: each round derives a larger term (a list one cell longer, a deeper \
                 `s(...)`); bound its size, e.g. with a length or depth argument (no flag raises this limit)"
            ),
            Reason::Depth => format!(
                "terms deeper than {} levels are refused throughout the toolchain (no flag raises it): a clause \
                 that wraps its argument in every call (`p(X) :- p(s(X))`) does not terminate",
                self.limits.max_term_depth
            ),
            Reason::Atoms | Reason::Tables | Reason::Passes => format!(
                "{endless}; a program that is just this large has to query a smaller part (the limits of atoms, \
                 tables and passes have no flag)"
            ),
            // Never shown: a cancelled grounding is reported as E0413 (`cancel.rs`), not E0406.
            Reason::Cancelled => "the compilation was cancelled".to_string(),
        };
        (label, held, help)
    }
}

enum Over {
    Deep,
    Large,
}

/// The nodes of a term, walked with an explicit stack; an error once there are more than `cap` nodes or
/// the depth passes `max_depth`. A list cell's tail has the depth of its cell, not one more.
fn measure(term: &T, cap: usize, max_depth: usize) -> Result<usize, Over> {
    let mut nodes = 0usize;
    let mut stack: Vec<(&T, usize)> = vec![(term, 1)];
    while let Some((node, depth)) = stack.pop() {
        nodes += 1;
        if depth > max_depth {
            return Err(Over::Deep);
        }
        if nodes > cap {
            return Err(Over::Large);
        }
        if let T::Compound(_, args) = node {
            for (idx, arg) in args.iter().enumerate() {
                // The interner is not at hand to tell `'.'/2` apart, so the right argument of any binary
                // compound that is itself binary counts as a tail: only binary trees deep on the right
                // get more room than the limit says.
                let tail = args.len() == 2
                    && idx == 1
                    && matches!(arg, T::Compound(_, inner) if inner.len() == 2);
                stack.push((arg, if tail { depth } else { depth + 1 }));
            }
        }
    }
    Ok(nodes)
}

/// The term's text cut to its first 60 characters.
fn abbreviated(term: &T, interner: &Interner) -> String {
    // Only the top few levels are printed: the term itself may be too deep to print.
    let mut text = String::new();
    shallow_text(term, interner, 4, &mut text);
    text
}

fn shallow_text(term: &T, interner: &Interner, levels: usize, out: &mut String) {
    match term {
        T::Compound(functor, args) => {
            if levels == 0 {
                out.push_str("...");
                return;
            }
            out.push_str(interner.name(*functor));
            out.push('(');
            for (idx, arg) in args.iter().enumerate() {
                if idx > 0 {
                    out.push_str(", ");
                }
                shallow_text(arg, interner, levels - 1, out);
            }
            out.push(')');
        }
        other => out.push_str(&super::term::term_text(interner, other)),
    }
}

/// Bytes as `12 KiB`, `3.4 MiB`, `1.0 GiB`: how every budget message of the toolchain prints a size.
pub fn bytes_text(bytes: usize) -> String {
    let value = bytes as f64;
    if bytes >= 1 << 30 {
        format!("{:.1} GiB", value / f64::from(1u32 << 30))
    } else if bytes >= 1 << 20 {
        format!("{:.1} MiB", value / f64::from(1u32 << 20))
    } else {
        format!("{} KiB", bytes.div_ceil(1024))
    }
}
