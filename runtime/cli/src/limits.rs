//! The budgets every command that grounds, compiles or samples runs within by default, fitted to the
//! machine: the command line (`--memory-budget`, `--node-budget` in the `coco` binary's budget.rs), the
//! REPL session and `coco explain` share them, so a program that blows up stops the same way everywhere.
//!
//! The byte budget is an eighth of the machine's memory, between 256 MiB and 1.5 GiB, and at most a
//! quarter of the process's address-space limit (`ulimit -v`), so a runaway program stops with E0406 well
//! before the machine (or the limit) is exhausted. The node budget of exact compilation follows it at about
//! 110 bytes a node (E0411 past it), at most the compiler's own default.

pub use coco_compiler::bytes_text;
use coco_compiler::Limits;
use coco_eval::query::QueryRequest;

/// Bytes one decision-diagram node holds with its unique and computed tables (measured: the grid 6 x 6
/// reliability builds 19 million nodes in 2.1 GB).
const BYTES_PER_NODE: usize = 110;

/// The fewest nodes a machine-fitted default allows (a few hundred MB of memory).
const MIN_DEFAULT_NODES: usize = 2_000_000;

/// The most: the compiler's own default (`DEFAULT_NODE_BUDGET` of coco-compiler's compile.rs).
const MAX_DEFAULT_NODES: usize = 25_000_000;

/// The compiler's default limits with a byte budget fitted to this machine (see the module doc).
pub fn machine_limits() -> Limits {
    let mut bytes = physical_memory().map_or(coco_compiler::DEFAULT_GROUNDING_BYTES, |total| {
        (total / 8).clamp(256 << 20, 3 << 29)
    });
    if let Some(limit) = address_space_limit() {
        bytes = bytes.min(limit / 4);
    }
    Limits {
        max_bytes: bytes.max(16 << 20),
        ..Limits::default()
    }
}

/// The node budget that goes with a byte budget.
pub fn node_budget_for(limits: &Limits) -> usize {
    (limits.max_bytes / BYTES_PER_NODE).clamp(MIN_DEFAULT_NODES, MAX_DEFAULT_NODES)
}

/// A query request with the machine-fitted budgets (and the default draws and seed).
pub fn machine_request() -> QueryRequest {
    request_within(machine_limits(), None)
}

/// A query request with these limits and node budget (by default the one that goes with the limits).
pub fn request_within(limits: Limits, node_budget: Option<usize>) -> QueryRequest {
    QueryRequest {
        node_budget: Some(node_budget.unwrap_or_else(|| node_budget_for(&limits))),
        limits: Some(limits),
        ..QueryRequest::default()
    }
}

/// `MemTotal` of /proc/meminfo, in bytes (Linux); `None` elsewhere.
fn physical_memory() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|line| line.starts_with("MemTotal:"))?;
    let kib: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The soft `Max address space` of /proc/self/limits, in bytes; `None` when unlimited or unknown.
fn address_space_limit() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text
        .lines()
        .find(|line| line.starts_with("Max address space"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_node_budget_follows_the_memory_budget_within_its_bounds() {
        let limits = |max_bytes| Limits {
            max_bytes,
            ..Limits::default()
        };
        assert_eq!(
            node_budget_for(&limits(1 << 30)),
            (1 << 30) / BYTES_PER_NODE
        );
        assert_eq!(node_budget_for(&limits(16 << 20)), MIN_DEFAULT_NODES);
        assert_eq!(node_budget_for(&limits(1 << 40)), MAX_DEFAULT_NODES);
        let request = machine_request();
        let fitted = request.limits.map(|limits| limits.max_bytes);
        assert!(fitted.is_some_and(|bytes| (16 << 20..=3 << 29).contains(&bytes)));
        assert_eq!(bytes_text(3 << 29), "1.5 GiB");
        assert_eq!(bytes_text(1000), "1 KiB");
    }
}
