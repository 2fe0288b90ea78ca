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

/// `needed` and `budget` as `bytes_text` writes them, with more decimals while the two would read the
/// same (1.5 GiB against 1.5 GiB), so a message that says one is more than the other shows it: both in
/// the unit of the larger, with up to three decimals, else both in bytes.
pub fn bytes_over_budget_text(needed: usize, budget: usize) -> (String, String) {
    let larger = needed.max(budget);
    let (unit, name) = if larger >= 1 << 30 {
        (f64::from(1u32 << 30), "GiB")
    } else if larger >= 1 << 20 {
        (f64::from(1u32 << 20), "MiB")
    } else {
        return (bytes_text(needed), bytes_text(budget));
    };
    let text = |bytes: usize, decimals: usize| format!("{:.decimals$} {name}", bytes as f64 / unit);
    let mut decimals = 1;
    while decimals <= 3 {
        if text(needed, decimals) != text(budget, decimals) {
            return (text(needed, decimals), text(budget, decimals));
        }
        decimals += 1;
    }
    (format!("{needed} bytes"), format!("{budget} bytes"))
}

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

    #[test]
    fn an_amount_over_the_budget_reads_larger_than_it() {
        let over = |needed, budget| bytes_over_budget_text(needed, budget);
        assert_eq!(
            over(1_610_612_736 + 30_000_000, 3 << 29),
            ("1.53 GiB".to_string(), "1.50 GiB".to_string())
        );
        assert_eq!(
            over(5 << 30, 3 << 29),
            ("5.0 GiB".to_string(), "1.5 GiB".to_string())
        );
        assert_eq!(
            over(300 << 20, 256 << 20),
            ("300.0 MiB".to_string(), "256.0 MiB".to_string())
        );
        assert_eq!(
            over(2 << 30, (2 << 30) - 4096),
            (
                "2147483648 bytes".to_string(),
                "2147479552 bytes".to_string()
            )
        );
        assert_eq!(over(2000, 1000), ("2 KiB".to_string(), "1 KiB".to_string()));
    }
}
