//! The budget flags of the commands that ground, compile or sample: `--node-budget N` (circuit and
//! decision-diagram nodes, E0411 past it; by default what the memory budget holds) and `--memory-budget SIZE` (the estimated bytes grounding may
//! hold, E0406 past it, and the bytes a StaR Map may take before it is built).
//!
//! Without `--memory-budget` the budget is fitted to the machine ([`machine_limits`], in the library's
//! `coco_cli::limits`: an eighth of its memory, between 256 MiB and 1.5 GiB, at most a quarter of
//! `ulimit -v`; the REPL uses the same), so a runaway program
//! stops with a diagnostic long before the machine runs out of memory. Sizes are bytes with an optional
//! binary suffix: `512M`, `2G`, `1.5GiB`.

use crate::common::Failure;
use coco_compiler::Limits;
use coco_eval::query::QueryRequest;

/// The machine-fitted defaults live in the library, where the REPL session uses them too.
pub use coco_cli::limits::{bytes_over_budget_text, machine_limits};

#[derive(Debug, Default, clap::Args)]
pub struct BudgetArgs {
    /// Most decision-diagram nodes exact compilation may build before giving up with E0411; a circuit
    /// node counts as ten, as it takes about ten times the memory (default: what the memory budget
    /// holds at about 110 bytes a node, at most 25,000,000).
    #[arg(long, value_name = "N")]
    pub node_budget: Option<usize>,
    /// Most memory grounding may hold, and a StaR Map may take, e.g. `512M` or `2G` (default: an eighth
    /// of the machine's memory, at most 1.5G); past it grounding stops with E0406.
    #[arg(long, value_name = "SIZE")]
    pub memory_budget: Option<String>,
}

impl BudgetArgs {
    /// The grounding limits these flags ask for.
    pub fn limits(&self) -> Result<Limits, Failure> {
        let mut limits = machine_limits();
        if let Some(text) = &self.memory_budget {
            limits.max_bytes = parse_size(text)
                .map_err(|reason| Failure::usage(format!("--memory-budget '{text}': {reason}")))?;
        }
        Ok(limits)
    }

    /// A query request with these budgets (and the default draws and seed).
    pub fn request(&self) -> Result<QueryRequest, Failure> {
        if self.node_budget == Some(0) {
            return Err(Failure::usage("--node-budget must be at least 1"));
        }
        let limits = self.limits()?;
        // Without --node-budget the nodes follow the memory budget too, so a compilation that blows up
        // stops with E0411 before it holds more than that (at most the compiler's own default).
        Ok(coco_cli::limits::request_within(limits, self.node_budget))
    }
}

/// `SIZE` as bytes: digits (a decimal point allowed) and an optional `K`, `M`, `G` or `T` (powers of
/// 1024, with or without `iB`/`B`).
pub fn parse_size(text: &str) -> Result<usize, String> {
    let trimmed = text.trim();
    let split = trimmed
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(trimmed.len());
    let (number, unit) = trimmed.split_at(split);
    let value: f64 = number
        .parse()
        .map_err(|_| "expected a size such as 512M or 2G".to_string())?;
    let shift = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 0,
        "K" | "KB" | "KIB" => 10,
        "M" | "MB" | "MIB" => 20,
        "G" | "GB" | "GIB" => 30,
        "T" | "TB" | "TIB" => 40,
        other => return Err(format!("unknown unit `{other}` (use K, M, G or T)")),
    };
    let bytes =
        value * f64::from(1u32 << shift.min(30)) * f64::from(1u32 << (shift - shift.min(30)));
    if !bytes.is_finite() || bytes < 1.0 {
        return Err("the size must be at least one byte".to_string());
    }
    if bytes >= usize::MAX as f64 {
        return Err("the size is too large".to_string());
    }
    Ok(bytes as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("512"), Ok(512));
        assert_eq!(parse_size("4K"), Ok(4096));
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("1.5GiB"), Ok(3 << 29));
        assert_eq!(parse_size("2 gb"), Ok(2 << 30));
        assert_eq!(parse_size("1T"), Ok(1 << 40));
        assert!(parse_size("").is_err());
        assert!(parse_size("0").is_err());
        assert!(parse_size("12X").is_err());
        assert!(parse_size("1e400").is_err());
        assert!(parse_size("99999999999999999999999T").is_err());
    }
}
