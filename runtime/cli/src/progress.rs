//! Progress bars on stderr, one look for every long job of the CLI (StaR Map rows, training epochs): a
//! label, the bar, the percentage, the elapsed time, the estimated time left, and the count. A job with
//! no count to go by (grounding and knowledge compilation) gets a spinner with its label and the elapsed
//! time instead ([`while_running`]).
//!
//! A bar is drawn only when stderr is a terminal, the user did not pass `--quiet` (the global flag in
//! `output.rs`) and the caller did not hide it (a job too short for a bar); otherwise it is
//! indicatif's hidden bar, which costs nothing and prints nothing, so the callers never branch. Pipes,
//! CI logs and the test harness therefore see no escape codes and no partial lines.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// `LABEL [=====>    ]  42% 00:00:12 ETA 00:00:16 (420/1000 rows)`.
const TEMPLATE: &str =
    "{msg} [{bar:32.cyan/blue}] {percent:>3}% {elapsed_precise} ETA {eta_precise} ({pos}/{len} {prefix})";

/// Whether a bar should be drawn: stderr is a terminal, and neither `--quiet` nor the caller hides it.
pub fn visible(hidden: bool) -> bool {
    !hidden && !crate::output::quiet() && std::io::stderr().is_terminal()
}

/// A bar of `len` steps called `unit` (e.g. "rows"), labelled `label`; hidden unless [`visible`].
pub fn bar(len: u64, label: &str, unit: &str, hidden: bool) -> ProgressBar {
    if !visible(hidden) {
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

/// `⠋ compiling alarm.pl 00:00:03`: a job whose length is not known in advance.
const SPINNER_TEMPLATE: &str = "{spinner} {msg} {elapsed_precise}";

/// Runs `job` with a spinner labelled `label` ticking on stderr (when [`visible`]), cleared when it ends.
pub fn while_running<T>(label: &str, job: impl FnOnce() -> T) -> T {
    if !visible(false) {
        return job();
    }
    let spinner = ProgressBar::new_spinner();
    if let Ok(style) = ProgressStyle::with_template(SPINNER_TEMPLATE) {
        spinner.set_style(style);
    }
    spinner.set_message(label.to_string());
    spinner.enable_steady_tick(std::time::Duration::from_millis(120));
    let result = job();
    spinner.finish_and_clear();
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_parses_and_a_hidden_bar_is_hidden() {
        assert!(ProgressStyle::with_template(TEMPLATE).is_ok());
        assert!(ProgressStyle::with_template(SPINNER_TEMPLATE).is_ok());
        // Without a terminal (the test harness's stderr) the job runs and nothing is drawn.
        assert_eq!(while_running("compiling", || 6 * 7), 42);
        assert!(bar(10, "sampling", "rows", true).is_hidden());
        assert!(!visible(true));
    }
}
