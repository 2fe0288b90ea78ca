//! Top-down knowledge compilation of propositional formulas into a smooth decision-DNNF circuit.
//!
//! `compile` turns every root formula into one node of a shared [`Circuit`]. The workhorse compiles a
//! formula `f` *in a context* `(T, F)`: two circuit nodes over the same variables (disjoint from `f`'s),
//! and the result stands for "if `f` then `T` else `F`". A root is compiled in the context `(1, 0)`, i.e.
//! as itself. Results are memoised on the hash-consed formula id and the context, so a subformula reached
//! twice in one context is compiled once. For a formula `f`:
//! - `True` is `T` and `False` is `F`;
//! - an `and`/`or` whose children fall into variable-disjoint groups `g_1 .. g_n` (union-find over the
//!   variables, `knowledge/components.rs`) is a chain, compiled from the last group to the first:
//!   `g_1 | rest` is "if `g_1` then `T` (padded for `rest`) else `rest`", and `g_1 & rest` is "if `g_1` then
//!   `rest` else `F` (padded for `rest`)", where `rest` is `g_2 .. g_n` already compiled in the context.
//!   Each step touches one group only, so a noisy-or of k causes takes O(k) time and nodes, with recursion
//!   as deep as one group, not as long as the chain. A conjunction whose `F` is zero (a root) is simply the
//!   product of its groups: decomposable by construction;
//! - a negated `and`/`or` is rewritten by De Morgan one level down;
//! - anything else (atoms, connected junctions) branches on the smallest variable `v` of a top-level atom,
//!   else the smallest variable mentioned (the global order the cyclic components' BDDs are built in):
//!   `sum_k [v = k] * compile(f | v = k)`, deterministic by construction since the children carry distinct
//!   values of one variable.
//!
//! Smoothness without per-node variable sets: every compiled node (unless it is the constant zero) mentions
//! exactly the variables of its formula plus those of its context, so the padding a branch child needs is
//! known from the formulas alone: the variables of `f` minus `v` minus those of `f | v = k`. Each compiled
//! formula also carries a `pad`, a node equal to one over exactly the formula's variables, built with the
//! same shape (one factor per chain group, one per branching); a child's missing variables are covered by
//! the pads of siblings whose variables are all missing, and single leftover variables by "sum over all
//! values" nodes. Chain tails share their padding: `pad(g_i .. g_n) = pad(g_i) * pad(g_i+1 .. g_n)`.
//!
//! Conditioning (`knowledge/condition.rs`) rebuilds only the part of `f` that mentions the variable, through
//! the arena's simplifying constructors, so residual formulas shrink and hit the memo. Nothing enumerates
//! worlds or models. Branching re-flattens a connected formula's top node, which would make a long connected
//! disjunction cost O(k^2); a connected junction of many children over Boolean variables is therefore
//! compiled through its ordered decision diagram (`knowledge/diagram.rs`), in time linear in the diagram.
//!
//! Recursion depth grows with the nesting depth of the formula and with the number of nested branchings
//! inside one connected group, not with the length of a chain of disjoint groups; formulas nested tens of
//! thousands of levels deep need `compile` on a thread with a generous stack.

mod components;
mod condition;
mod diagram;
mod solved;

pub(crate) use solved::{SolvedDiagram, SolvedDiagrams};

use std::rc::Rc;

use crate::circuit::{Circuit, CircuitBuilder, NodeId};
use crate::logic::{Formula, FormulaArena, FormulaId, RandomVar, VarId};
use crate::Cancel;
use condition::VarSets;

/// Compiles all roots into one circuit (roots in the given order). The arena is cloned, so the caller's
/// arena is left as it was.
pub fn to_ddnnf(arena: &FormulaArena, roots: &[FormulaId]) -> Circuit {
    to_ddnnf_within(arena, roots, usize::MAX).unwrap_or_else(|| empty_circuit(arena.vars()))
}

/// [`to_ddnnf`] that gives up (`None`) once the circuit has more than `node_budget` nodes. The budget is
/// checked between roots and at every branching, so it is overshot by at most one branching's nodes.
pub fn to_ddnnf_within(
    arena: &FormulaArena,
    roots: &[FormulaId],
    node_budget: usize,
) -> Option<Circuit> {
    to_ddnnf_until(arena, roots, node_budget, &Cancel::default())
}

/// [`to_ddnnf_within`] that also gives up once `cancel` is set (looked at with the budget).
pub(crate) fn to_ddnnf_until(
    arena: &FormulaArena,
    roots: &[FormulaId],
    node_budget: usize,
    cancel: &Cancel,
) -> Option<Circuit> {
    to_ddnnf_solved(arena, roots, node_budget, cancel, SolvedDiagrams::default())
}

/// [`to_ddnnf_until`] that writes the formulas of solved cyclic components straight from their decision
/// diagrams (`knowledge/solved.rs`).
pub(crate) fn to_ddnnf_solved(
    arena: &FormulaArena,
    roots: &[FormulaId],
    node_budget: usize,
    cancel: &Cancel,
    solved: SolvedDiagrams,
) -> Option<Circuit> {
    // A guess, only to spare the first rehashings: two nodes per formula node. Eight (what a noisy-or
    // takes) reserved 9 M entries for the 1.1 M formulas of a 40-edge all-pairs reachability, whose
    // scattered inserts then touched most of those pages (its circuit has 1.3 M nodes).
    let mut builder = CircuitBuilder::with_capacity(arena.vars().to_vec(), 2 * arena.n_formulas());
    let one = builder.constant(1.0);
    let root_context = Context {
        on_true: one,
        on_false: builder.constant(0.0),
    };
    let mut compiler = Compiler {
        arena: arena.clone(),
        builder,
        memo: rustc_hash::FxHashMap::with_capacity_and_hasher(
            2 * arena.n_formulas(),
            Default::default(),
        ),
        var_sets: VarSets::default(),
        one,
        root_context,
        node_budget,
        over_budget: false,
        cancel: cancel.clone(),
        solved,
        supports: Vec::new(),
        solved_memo: rustc_hash::FxHashMap::default(),
    };
    let mut root_nodes: Vec<NodeId> = Vec::with_capacity(roots.len());
    for root in roots {
        root_nodes.push(compiler.compile(*root, root_context).node);
        if compiler.over_budget {
            return None;
        }
    }
    Some(
        compiler
            .builder
            .finish(root_nodes)
            .unwrap_or_else(|_| empty_circuit(arena.vars())),
    )
}

/// The fallback for a builder bug (children always precede parents, so `finish` cannot fail).
fn empty_circuit(vars: &[RandomVar]) -> Circuit {
    Circuit::new(vars.to_vec(), Vec::new(), Vec::new()).unwrap_or_else(|_| empty_circuit(&[]))
}

/// "If the formula then `on_true` else `on_false`". Both nodes are zero or mention the same variables,
/// none of which the formula compiled in this context mentions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Context {
    on_true: NodeId,
    on_false: NodeId,
}

/// A formula compiled in a context: `node` mentions the formula's variables and the context's (or is
/// zero); `pad` is one over exactly the formula's variables.
#[derive(Clone, Copy, Debug)]
struct Compiled {
    node: NodeId,
    pad: NodeId,
}

struct Compiler {
    arena: FormulaArena,
    builder: CircuitBuilder,
    memo: rustc_hash::FxHashMap<(FormulaId, Context), Compiled>,
    var_sets: VarSets,
    one: NodeId,
    root_context: Context,
    node_budget: usize,
    /// Set once the circuit went over the budget; from then on every branching is the zero node, so the
    /// compilation unwinds quickly and its result is thrown away.
    over_budget: bool,
    /// Looked at with the budget: once set, the compilation unwinds as if over budget.
    cancel: Cancel,
    /// The cyclic components' diagrams, their nodes' supports (made on first use) and the circuit of
    /// each node written out per context.
    solved: SolvedDiagrams,
    supports: Vec<Option<solved::Supports>>,
    solved_memo: rustc_hash::FxHashMap<(u32, crate::compile::bdd::BddNode, Context), NodeId>,
}

impl Compiler {
    fn compile(&mut self, formula: FormulaId, context: Context) -> Compiled {
        match self.arena.formula(formula) {
            Formula::True => Compiled {
                node: context.on_true,
                pad: self.one,
            },
            Formula::False => Compiled {
                node: context.on_false,
                pad: self.one,
            },
            _ => {
                if let Some(done) = self.memo.get(&(formula, context)) {
                    return *done;
                }
                let compiled = match self.solved.node_of_formula.get(&formula) {
                    Some(&(component, node)) => self.solved_node(component, node, context),
                    None => self.compile_uncached(formula, context),
                };
                self.memo.insert((formula, context), compiled);
                compiled
            }
        }
    }

    fn compile_uncached(&mut self, formula: FormulaId, context: Context) -> Compiled {
        match self.arena.formula(formula).clone() {
            Formula::And(children) => {
                match components::components(&self.arena, &mut self.var_sets, &children) {
                    Some(groups) => self.junction(groups, true, context),
                    None => self.connected(formula, children.len(), context),
                }
            }
            Formula::Or(children) => {
                if let Some(decision) = self.if_then_else(&children) {
                    return self.branch_on(formula, Some(decision), context);
                }
                match components::components(&self.arena, &mut self.var_sets, &children) {
                    Some(groups) => self.junction(groups, false, context),
                    None => self.connected(formula, children.len(), context),
                }
            }
            Formula::Not(inner) => match self.arena.formula(inner).clone() {
                Formula::And(children) => self.de_morgan(formula, &children, true, context),
                Formula::Or(children) => self.de_morgan(formula, &children, false, context),
                Formula::Value(var, value) => self.atom(var, value, false, context),
                Formula::True | Formula::False | Formula::Not(_) => self.branch(formula, context),
            },
            Formula::Value(var, value) => self.atom(var, value, true, context),
            Formula::True | Formula::False => self.branch(formula, context),
        }
    }

    /// A connected junction: through its decision diagram when it is long (`knowledge/diagram.rs`: linear
    /// where branching is quadratic), else by branching.
    fn connected(&mut self, formula: FormulaId, n_children: usize, context: Context) -> Compiled {
        if n_children >= diagram::DIAGRAM_MIN_CHILDREN && !self.over_budget {
            if let Some(compiled) = self.junction_by_diagram(formula, context) {
                if self.builder.n_nodes() > self.node_budget {
                    self.over_budget = true;
                }
                return compiled;
            }
        }
        self.branch(formula, context)
    }

    /// A conjunction (`is_and`) or disjunction of variable-disjoint groups.
    fn junction(
        &mut self,
        groups: Vec<Vec<FormulaId>>,
        is_and: bool,
        context: Context,
    ) -> Compiled {
        let parts: Vec<FormulaId> = groups
            .into_iter()
            .map(|group| {
                if is_and {
                    self.arena.and(group)
                } else {
                    self.arena.or(group)
                }
            })
            .collect();
        let Some((first, later)) = parts.split_first() else {
            // No groups: the empty conjunction is true, the empty disjunction false.
            let node = if is_and {
                context.on_true
            } else {
                context.on_false
            };
            return Compiled {
                node,
                pad: self.one,
            };
        };
        let mut pads: Vec<NodeId> = Vec::with_capacity(parts.len());
        if is_and && self.builder.is_zero(context.on_false) {
            // `g_1 & .. & g_n` then T else 0 is the product of `g_1 .. g_n-1` and `g_n` then T else 0.
            let mut nodes: Vec<NodeId> = Vec::with_capacity(parts.len());
            for (idx, part) in parts.iter().enumerate() {
                let part_context = if idx + 1 == parts.len() {
                    context
                } else {
                    self.root_context
                };
                let compiled = self.compile(*part, part_context);
                nodes.push(compiled.node);
                pads.push(compiled.pad);
            }
            return Compiled {
                node: self.builder.product(nodes),
                pad: self.builder.product(pads),
            };
        }
        // The chain, from the last group to the first: each group is compiled in the context made of the
        // groups after it, so no step re-flattens the rest and the recursion depth is that of one group.
        let mut context = context;
        for part in later.iter().rev() {
            let compiled = self.compile(*part, context);
            pads.push(compiled.pad);
            context = if is_and {
                Context {
                    on_true: compiled.node,
                    on_false: self.builder.product([context.on_false, compiled.pad]),
                }
            } else {
                Context {
                    on_true: self.builder.product([context.on_true, compiled.pad]),
                    on_false: compiled.node,
                }
            };
        }
        let compiled = self.compile(*first, context);
        pads.push(compiled.pad);
        Compiled {
            node: compiled.node,
            pad: self.builder.product(pads),
        }
    }

    /// `!(c_1 & ..)` as `!c_1 | ..` (`dual_is_or`), `!(c_1 | ..)` as `!c_1 & ..`. Simplification may drop
    /// variables from the dual; they are padded back so the result mentions the formula's variables.
    fn de_morgan(
        &mut self,
        formula: FormulaId,
        children: &[FormulaId],
        dual_is_or: bool,
        context: Context,
    ) -> Compiled {
        let negated: Vec<FormulaId> = children
            .iter()
            .map(|child| self.arena.not(*child))
            .collect();
        let dual = if dual_is_or {
            self.arena.or(negated)
        } else {
            self.arena.and(negated)
        };
        let compiled = self.compile(dual, context);
        let own = self.var_sets.of(&self.arena, formula);
        let kept = self.var_sets.of(&self.arena, dual);
        if own.len() == kept.len() {
            return compiled;
        }
        let missing: Vec<NodeId> = own
            .iter()
            .filter(|var| kept.binary_search(var).is_err())
            .map(|var| self.builder.all_values(VarId(*var)))
            .collect();
        let missing = self.builder.product(missing);
        Compiled {
            node: self.builder.product([compiled.node, missing]),
            pad: self.builder.product([compiled.pad, missing]),
        }
    }

    /// `var = value` (`positive`) or its negation: the branching on `var` with every residual a constant,
    /// built directly (the leaves of every chain, so they skip conditioning).
    fn atom(&mut self, var: VarId, value: u32, positive: bool, context: Context) -> Compiled {
        let n_values = self.arena.var(var).map_or(0, RandomVar::n_values);
        let children: Vec<NodeId> = (0..n_values)
            .map(|other| {
                let node = if (other == value) == positive {
                    context.on_true
                } else {
                    context.on_false
                };
                let indicator = self.builder.indicator(var, other);
                self.builder.product([indicator, node])
            })
            .collect();
        Compiled {
            node: self.builder.sum(children),
            pad: self.builder.all_values(var),
        }
    }

    /// `(v & H) | (!v & L)` over a Boolean `v` that neither `H` nor `L` mentions (a decision diagram's node,
    /// as `compile/fixpoint.rs` writes a cyclic component's least fixpoint): `v` and the residuals
    /// `[L, H]`, which are what conditioning on `v` gives, found without conditioning, taking components or
    /// rebuilding anything. `None` for any other shape.
    fn if_then_else(&mut self, children: &[FormulaId]) -> Option<(VarId, [FormulaId; 2])> {
        let [first, second] = children else {
            return None;
        };
        let (Formula::And(first), Formula::And(second)) =
            (self.arena.formula(*first), self.arena.formula(*second))
        else {
            return None;
        };
        let literal = |arena: &FormulaArena, id: FormulaId| match arena.formula(id) {
            Formula::Value(var, value)
                if *value < 2 && arena.var(*var).map(RandomVar::n_values) == Some(2) =>
            {
                Some((*var, *value))
            }
            _ => None,
        };
        let (var, value, position) = first.iter().enumerate().find_map(|(position, id)| {
            literal(&self.arena, *id).map(|(var, value)| (var, value, position))
        })?;
        let complement = second
            .iter()
            .position(|id| literal(&self.arena, *id) == Some((var, 1 - value)))?;
        let rest = |children: &[FormulaId], skip: usize| -> Vec<FormulaId> {
            children
                .iter()
                .enumerate()
                .filter(|(idx, _)| *idx != skip)
                .map(|(_, id)| *id)
                .collect()
        };
        let (on_value, on_other) = (rest(first, position), rest(second, complement));
        let on_value = self.arena.and(on_value);
        let on_other = self.arena.and(on_other);
        for residual in [on_value, on_other] {
            if self
                .var_sets
                .of(&self.arena, residual)
                .binary_search(&var.0)
                .is_ok()
            {
                return None;
            }
        }
        Some(if value == 1 {
            (var, [on_other, on_value])
        } else {
            (var, [on_value, on_other])
        })
    }

    /// The zero node once the circuit is over its budget or the compilation was cancelled (then the
    /// compilation unwinds quickly and its result is thrown away).
    fn stopped(&mut self) -> Option<Compiled> {
        if self.over_budget || self.builder.n_nodes() > self.node_budget || self.cancel.is_set() {
            self.over_budget = true;
            return Some(Compiled {
                node: self.root_context.on_false,
                pad: self.one,
            });
        }
        None
    }

    /// `sum_k [var = k] * compile(f | var = k)` on the branching variable, each child padded for the
    /// variables of `f` that its residual lost.
    fn branch(&mut self, formula: FormulaId, context: Context) -> Compiled {
        self.branch_on(formula, None, context)
    }

    /// [`Self::decide`] on `decision` (a variable and its residuals, found without conditioning), else on
    /// the branching variable with the residuals conditioning gives; the zero node instead once the
    /// circuit is over its budget or the compilation was cancelled (checked before any conditioning).
    fn branch_on(
        &mut self,
        formula: FormulaId,
        decision: Option<(VarId, [FormulaId; 2])>,
        context: Context,
    ) -> Compiled {
        if let Some(stopped) = self.stopped() {
            return stopped;
        }
        if let Some((var, residuals)) = decision {
            return self.decide(formula, var, &residuals, context);
        }
        let Some(var) = condition::most_frequent_var(&self.arena, &mut self.var_sets, formula)
        else {
            // No variable left: the formula is constant, but the constructors did not fold it.
            return Compiled {
                node: context.on_false,
                pad: self.one,
            };
        };
        let n_values = self.arena.var(var).map_or(0, RandomVar::n_values);
        let residuals: Vec<FormulaId> = (0..n_values)
            .map(|value| {
                condition::condition(&mut self.arena, &mut self.var_sets, formula, var, value)
            })
            .collect();
        self.decide(formula, var, &residuals, context)
    }

    /// The decision on `var` whose residual for each value is given (`formula | var = k`):
    /// `sum_k [var = k] * compile(residual_k)`, each child padded for the variables it lost.
    fn decide(
        &mut self,
        formula: FormulaId,
        var: VarId,
        residuals: &[FormulaId],
        context: Context,
    ) -> Compiled {
        let n_values = u32::try_from(residuals.len()).unwrap_or(u32::MAX);
        let mut residual_vars: Vec<Rc<[u32]>> = Vec::with_capacity(residuals.len());
        let mut compiled: Vec<Compiled> = Vec::with_capacity(residuals.len());
        for residual in residuals {
            compiled.push(self.compile(*residual, context));
            residual_vars.push(self.var_sets.of(&self.arena, *residual));
        }
        let own = self.var_sets.of(&self.arena, formula);
        let mut children: Vec<NodeId> = Vec::with_capacity(compiled.len());
        let mut pad = self.one;
        for (value, child) in (0..n_values).zip(&compiled) {
            let is_zero = self.builder.is_zero(child.node);
            if is_zero && value > 0 {
                continue;
            }
            let padding = self.padding(&own, var, value as usize, &residual_vars, &compiled);
            if value == 0 {
                let all_values = self.builder.all_values(var);
                pad = self.builder.product([all_values, child.pad, padding]);
            }
            if !is_zero {
                let indicator = self.builder.indicator(var, value);
                children.push(self.builder.product([indicator, child.node, padding]));
            }
        }
        Compiled {
            node: self.builder.sum(children),
            pad,
        }
    }

    /// One over the variables of `own` other than `var` that residual `idx` does not mention: the pads of
    /// sibling residuals whose variables are all missing, then one "sum over all values" per variable left.
    fn padding(
        &mut self,
        own: &[u32],
        var: VarId,
        idx: usize,
        residual_vars: &[Rc<[u32]>],
        compiled: &[Compiled],
    ) -> NodeId {
        let Some(kept) = residual_vars.get(idx) else {
            return self.one;
        };
        let mut need: Vec<u32> = own
            .iter()
            .copied()
            .filter(|other| *other != var.0 && kept.binary_search(other).is_err())
            .collect();
        if need.is_empty() {
            return self.one;
        }
        let mut factors: Vec<NodeId> = Vec::new();
        for (sibling_idx, (sibling_vars, sibling)) in residual_vars.iter().zip(compiled).enumerate()
        {
            if sibling_idx == idx || sibling_vars.is_empty() || need.len() < sibling_vars.len() {
                continue;
            }
            if sibling_vars
                .iter()
                .all(|other| need.binary_search(other).is_ok())
            {
                factors.push(sibling.pad);
                need.retain(|other| sibling_vars.binary_search(other).is_err());
            }
        }
        factors.extend(
            need.iter()
                .map(|other| self.builder.all_values(VarId(*other))),
        );
        self.builder.product(factors)
    }
}
