//! Progress bars on stderr, one look for every long job of the CLI (StaR Map rows, training epochs): a
//! label, the bar, the percentage, the elapsed time, the estimated time left, and the count.
//!
//! A bar is drawn only when stderr is a terminal and the user did not pass `--quiet`; otherwise it is
//! indicatif's hidden bar, which costs nothing and prints nothing, so the callers never branch. Pipes,
//! CI logs and the test harness therefore see no escape codes and no partial lines.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// `LABEL [=====>    ]  42% 00:00:12 ETA 00:00:16 (420/1000 rows)`.
const TEMPLATE: &str =
    "{msg} [{bar:32.cyan/blue}] {percent:>3}% {elapsed_precise} ETA {eta_precise} ({pos}/{len} {prefix})";

/// Whether a bar should be drawn: stderr is a terminal and `--quiet` was not given.
pub fn visible(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// A bar of `len` steps called `unit` (e.g. "rows"), labelled `label`; hidden unless [`visible`].
pub fn bar(len: u64, label: &str, unit: &str, quiet: bool) -> ProgressBar {
    if !visible(quiet) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    // The template is a constant; should indicatif ever refuse it, the default style still shows progress.
    if let Ok(style) = ProgressStyle::with_template(TEMPLATE) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(label.to_string());
    bar.set_prefix(unit.to_string());
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_parses_and_quiet_hides_the_bar() {
        assert!(ProgressStyle::with_template(TEMPLATE).is_ok());
        assert!(bar(10, "sampling", "rows", true).is_hidden());
        assert!(!visible(true));
    }
}
