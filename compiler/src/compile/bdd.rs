//! A small reduced ordered binary decision diagram (ROBDD) manager, used to compute the least fixpoint of
//! a cyclic component (`fixpoint.rs`) and to compile long connected junctions (`knowledge/diagram.rs`).
//!
//! Nodes are `(level, low, high)` triples, hash-consed in a unique table, so two equal Boolean functions
//! over the same order are the same node: that is what lets the fixpoint iteration stop by comparing node
//! ids, and what shares work across contexts (the function of `path(z, t)` is built once and reused by every
//! rule that calls it). Node 0 is false, node 1 is true; a node's children always have larger levels, and
//! were always created before it, so increasing node ids are a topological order (children first).
//! `and`/`or` are the textbook recursive apply with a computed table; the recursion is as deep as the
//! number of levels, not the number of nodes. A node budget turns a blow-up into an error instead of an
//! out-of-memory kill. `collect_garbage` keeps only what given roots reach (one downward marking pass
//! over the ids, then a renumbering that keeps their order), so a long fixpoint iteration holds its live
//! diagrams, not every intermediate result.

use rustc_hash::FxHashMap as HashMap;

pub(crate) type BddNode = u32;

pub(crate) const BDD_FALSE: BddNode = 0;
pub(crate) const BDD_TRUE: BddNode = 1;

/// What [`BddManager::collect_garbage`] renumbers a collected node to.
pub(crate) const BDD_DEAD: BddNode = u32::MAX;

/// The level terminals sit at: below every variable.
const TERMINAL_LEVEL: u32 = u32::MAX;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct BddTriple {
    pub level: u32,
    pub low: BddNode,
    pub high: BddNode,
}

/// The diagram grew past its node budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BddBudgetExceeded;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Operation {
    And,
    Or,
    /// Negation (the second operand is unused, always false).
    Not,
}

pub(crate) struct BddManager {
    nodes: Vec<BddTriple>,
    unique: HashMap<BddTriple, BddNode>,
    computed: HashMap<(Operation, BddNode, BddNode), BddNode>,
    node_budget: usize,
    /// Nodes made since the start, collected ones included: the work done, bounded by
    /// [`WORK_PER_BUDGET_NODE`] times the node budget, so garbage collection cannot turn a blow-up into
    /// an endless run that stays under the budget.
    made: usize,
    /// Looked at every [`MADE_PER_CANCEL_CHECK`] nodes made: once set, making a node fails as over budget.
    pub cancel: crate::Cancel,
}

/// Nodes made between two looks at the cancellation flag (a few hundred microseconds of work).
const MADE_PER_CANCEL_CHECK: usize = 4096;

/// Nodes a manager may make in all, per node of its budget (the grid 6 x 6 makes 19 M nodes, of which
/// under a million are live at a time; its budget on the command line is 14.6 M).
pub(crate) const WORK_PER_BUDGET_NODE: usize = 3;

impl BddManager {
    pub fn new(node_budget: usize) -> BddManager {
        let terminal = |node| BddTriple {
            level: TERMINAL_LEVEL,
            low: node,
            high: node,
        };
        BddManager {
            nodes: vec![terminal(BDD_FALSE), terminal(BDD_TRUE)],
            unique: HashMap::default(),
            computed: HashMap::default(),
            node_budget,
            made: 0,
            cancel: crate::Cancel::default(),
        }
    }

    /// The triple of a node (terminals have level `u32::MAX`).
    pub fn triple(&self, node: BddNode) -> BddTriple {
        self.nodes.get(node as usize).copied().unwrap_or(BddTriple {
            level: TERMINAL_LEVEL,
            low: BDD_FALSE,
            high: BDD_FALSE,
        })
    }

    /// The function "the variable at `level` is true" (`positive`) or "... is false".
    pub fn literal(&mut self, level: u32, positive: bool) -> Result<BddNode, BddBudgetExceeded> {
        if positive {
            self.make(level, BDD_FALSE, BDD_TRUE)
        } else {
            self.make(level, BDD_TRUE, BDD_FALSE)
        }
    }

    /// Keeps only the nodes reachable from `roots`, renumbered in their old order (so ids stay a
    /// topological order), and forgets the computed table. Returns the new id of every old node
    /// ([`BDD_DEAD`] for a collected one), for the caller to renumber what it holds. One pass from the
    /// largest id down marks the children of every live node: no stack, linear in the number of nodes.
    pub fn collect_garbage(&mut self, roots: &[BddNode]) -> Vec<BddNode> {
        let mut live = vec![false; self.nodes.len()];
        for root in roots {
            if let Some(slot) = live.get_mut(*root as usize) {
                *slot = true;
            }
        }
        for idx in (2..self.nodes.len()).rev() {
            if live.get(idx).copied().unwrap_or(false) {
                let triple = self.triple(idx as BddNode);
                for child in [triple.low, triple.high] {
                    if let Some(slot) = live.get_mut(child as usize) {
                        *slot = true;
                    }
                }
            }
        }
        let mut renumbered = vec![BDD_DEAD; self.nodes.len()];
        let mut kept: Vec<BddTriple> = Vec::with_capacity(live.iter().filter(|l| **l).count() + 2);
        for (idx, triple) in self.nodes.iter().enumerate() {
            if idx > 1 && !live.get(idx).copied().unwrap_or(false) {
                continue;
            }
            let new_id = kept.len() as BddNode;
            if let Some(slot) = renumbered.get_mut(idx) {
                *slot = new_id;
            }
            let mut triple = *triple;
            if idx > 1 {
                // Children precede their parent, so they are renumbered already.
                triple.low = renumbered
                    .get(triple.low as usize)
                    .copied()
                    .unwrap_or(BDD_DEAD);
                triple.high = renumbered
                    .get(triple.high as usize)
                    .copied()
                    .unwrap_or(BDD_DEAD);
            }
            kept.push(triple);
        }
        self.unique = HashMap::default();
        self.unique.reserve(kept.len());
        for (idx, triple) in kept.iter().enumerate().skip(2) {
            self.unique.insert(*triple, idx as BddNode);
        }
        self.nodes = kept;
        self.computed = HashMap::default();
        renumbered
    }

    /// Forgets the computed table (its entries are never asked again).
    pub fn clear_computed(&mut self) {
        self.computed = HashMap::default();
    }

    /// After a fixpoint: keeps only what `roots` reach and drops both tables (the diagrams are only read
    /// from now on, node by node). A solved component then holds its answers' diagrams, not the garbage
    /// of its iteration nor the hash tables (which take more bytes than the nodes themselves); returns
    /// the new ids, as [`Self::collect_garbage`].
    pub fn freeze(&mut self, roots: &[BddNode]) -> Vec<BddNode> {
        let renumbered = self.collect_garbage(roots);
        self.unique = HashMap::default();
        self.computed = HashMap::default();
        self.nodes.shrink_to_fit();
        renumbered
    }

    fn make(
        &mut self,
        level: u32,
        low: BddNode,
        high: BddNode,
    ) -> Result<BddNode, BddBudgetExceeded> {
        if low == high {
            return Ok(low);
        }
        let triple = BddTriple { level, low, high };
        if let Some(&node) = self.unique.get(&triple) {
            return Ok(node);
        }
        if self.nodes.len() >= self.node_budget
            || self.made >= self.node_budget.saturating_mul(WORK_PER_BUDGET_NODE)
            || (self.made.is_multiple_of(MADE_PER_CANCEL_CHECK) && self.cancel.is_set())
        {
            return Err(BddBudgetExceeded);
        }
        self.made += 1;
        let node = BddNode::try_from(self.nodes.len()).map_err(|_| BddBudgetExceeded)?;
        self.nodes.push(triple);
        self.unique.insert(triple, node);
        Ok(node)
    }

    /// The number of nodes made so far (terminals included).
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// The complement; recursive like `apply`, as deep as the number of levels.
    pub fn not(&mut self, a: BddNode) -> Result<BddNode, BddBudgetExceeded> {
        match a {
            BDD_FALSE => return Ok(BDD_TRUE),
            BDD_TRUE => return Ok(BDD_FALSE),
            _ => {}
        }
        let key = (Operation::Not, a, BDD_FALSE);
        if let Some(&done) = self.computed.get(&key) {
            return Ok(done);
        }
        let triple = self.triple(a);
        let low = self.not(triple.low)?;
        let high = self.not(triple.high)?;
        let result = self.make(triple.level, low, high)?;
        self.computed.insert(key, result);
        Ok(result)
    }

    pub fn and(&mut self, a: BddNode, b: BddNode) -> Result<BddNode, BddBudgetExceeded> {
        self.apply(Operation::And, a, b)
    }

    pub fn or(&mut self, a: BddNode, b: BddNode) -> Result<BddNode, BddBudgetExceeded> {
        self.apply(Operation::Or, a, b)
    }

    fn apply(
        &mut self,
        operation: Operation,
        a: BddNode,
        b: BddNode,
    ) -> Result<BddNode, BddBudgetExceeded> {
        // Terminal cases: the absorbing element, the neutral element, idempotence.
        let (absorbing, neutral) = match operation {
            Operation::And => (BDD_FALSE, BDD_TRUE),
            Operation::Or => (BDD_TRUE, BDD_FALSE),
            Operation::Not => return self.not(a),
        };
        if a == absorbing || b == absorbing {
            return Ok(absorbing);
        }
        if a == neutral || a == b {
            return Ok(b);
        }
        if b == neutral {
            return Ok(a);
        }
        // Both operations are commutative: one cache entry per unordered pair.
        let key = (operation, a.min(b), a.max(b));
        if let Some(&done) = self.computed.get(&key) {
            return Ok(done);
        }
        let (ta, tb) = (self.triple(a), self.triple(b));
        let level = ta.level.min(tb.level);
        let (a_low, a_high) = if ta.level == level {
            (ta.low, ta.high)
        } else {
            (a, a)
        };
        let (b_low, b_high) = if tb.level == level {
            (tb.low, tb.high)
        } else {
            (b, b)
        };
        let low = self.apply(operation, a_low, b_low)?;
        let high = self.apply(operation, a_high, b_high)?;
        let result = self.make(level, low, high)?;
        self.computed.insert(key, result);
        Ok(result)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Evaluates a node under an assignment of the levels.
    fn eval(manager: &BddManager, mut node: BddNode, assignment: &[bool]) -> bool {
        while node > BDD_TRUE {
            let triple = manager.triple(node);
            node = if assignment[triple.level as usize] {
                triple.high
            } else {
                triple.low
            };
        }
        node == BDD_TRUE
    }

    #[test]
    fn apply_matches_truth_tables_and_is_canonical() {
        let mut manager = BddManager::new(1000);
        let x: Vec<BddNode> = (0..3).map(|l| manager.literal(l, true).unwrap()).collect();
        // (x0 & x1) | (x1 & x2) | (x0 & x2): the majority of three.
        let a = manager.and(x[0], x[1]).unwrap();
        let b = manager.and(x[1], x[2]).unwrap();
        let c = manager.and(x[0], x[2]).unwrap();
        let ab = manager.or(a, b).unwrap();
        let majority = manager.or(ab, c).unwrap();
        for bits in 0..8u32 {
            let assignment: Vec<bool> = (0..3).map(|l| bits >> l & 1 == 1).collect();
            let expected = assignment.iter().filter(|v| **v).count() >= 2;
            assert_eq!(eval(&manager, majority, &assignment), expected);
        }
        // The same function built in another order is the same node.
        let ca = manager.or(c, a).unwrap();
        let again = manager.or(b, ca).unwrap();
        assert_eq!(again, majority);
    }

    #[test]
    fn garbage_collection_keeps_the_live_functions() {
        let mut manager = BddManager::new(1000);
        let x: Vec<BddNode> = (0..4).map(|l| manager.literal(l, true).unwrap()).collect();
        let a = manager.and(x[0], x[1]).unwrap();
        let b = manager.and(x[2], x[3]).unwrap();
        let kept = manager.or(a, b).unwrap();
        let _garbage = manager.or(x[0], x[3]).unwrap();
        let before: Vec<bool> = (0..16u32)
            .map(|bits| {
                let assignment: Vec<bool> = (0..4).map(|l| bits >> l & 1 == 1).collect();
                eval(&manager, kept, &assignment)
            })
            .collect();
        let n_before = manager.n_nodes();
        let renumbered = manager.collect_garbage(&[kept]);
        let kept = renumbered[kept as usize];
        assert!(manager.n_nodes() < n_before);
        for (bits, expected) in before.iter().enumerate() {
            let assignment: Vec<bool> = (0..4).map(|l| bits >> l & 1 == 1).collect();
            assert_eq!(eval(&manager, kept, &assignment), *expected);
        }
        // Canonicity survives: building the same function again gives the kept node.
        let x: Vec<BddNode> = (0..4).map(|l| manager.literal(l, true).unwrap()).collect();
        let a = manager.and(x[0], x[1]).unwrap();
        let b = manager.and(x[2], x[3]).unwrap();
        assert_eq!(manager.or(b, a).unwrap(), kept);
        let negated = manager.not(kept).unwrap();
        assert_eq!(manager.not(negated).unwrap(), kept);
    }

    #[test]
    fn collected_nodes_still_count_as_work() {
        let mut manager = BddManager::new(10);
        let mut result = Ok(BDD_TRUE);
        // Each round makes two nodes and collects them: live stays tiny, the work grows to 3 x 10.
        for round in 0..20u32 {
            result = manager
                .literal(round, true)
                .and_then(|a| manager.literal(round + 1, false).map(|b| (a, b)))
                .and_then(|(a, b)| manager.and(a, b));
            if result.is_err() {
                break;
            }
            manager.collect_garbage(&[]);
        }
        assert_eq!(result, Err(BddBudgetExceeded));
        assert!(manager.n_nodes() <= 10);
    }

    #[test]
    fn budget_is_an_error_not_a_crash() {
        let mut manager = BddManager::new(4);
        let x0 = manager.literal(0, true).unwrap();
        let x1 = manager.literal(1, false).unwrap();
        assert_eq!(manager.and(x0, x1), Err(BddBudgetExceeded));
    }
}
