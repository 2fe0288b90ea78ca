//! Cancellation of a compilation from outside: a flag another thread sets (the REPL's Ctrl-C), read where
//! the grounder and the compilers already check their budgets.
//!
//! The compiler has no threads and does no IO, so it cannot be stopped from outside; instead its loops look
//! at this flag at the places where they look at their budgets anyway (each ground atom, table, rule and
//! round of the grounder, each batch of working states, each new decision-diagram node in a batch of a few
//! thousand, each branching of the knowledge compiler). A set flag makes those checks fail the way a budget
//! does, so the phase unwinds along its usual error path within milliseconds and frees what it built; the
//! compilation then ends with one E0413 ("cancelled") instead of a budget error. The flag is only read
//! (a relaxed load), which costs nothing next to the hashing around each check.

use coco_grammar::{Code, Diagnostic, Span};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A flag a compilation polls; the default is never set.
#[derive(Clone, Debug, Default)]
pub struct Cancel(Option<Arc<AtomicBool>>);

impl Cancel {
    /// A compilation cancelled once `flag` is set (by anyone holding it).
    pub fn when_set(flag: Arc<AtomicBool>) -> Cancel {
        Cancel(Some(flag))
    }

    /// True once the flag was set.
    pub fn is_set(&self) -> bool {
        self.0
            .as_ref()
            .is_some_and(|flag| flag.load(Ordering::Relaxed))
    }
}

/// The one diagnostic of a cancelled compilation, at the query it was compiling; `phase` says where it
/// stopped (`grounding`, `compilation`).
pub(crate) fn cancelled(query: Span, phase: &str) -> Diagnostic {
    Diagnostic::new(Code::Cancelled, query, format!("cancelled during {phase}"))
        .with_label("this query was not answered")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cancel_is_set_when_its_flag_is() {
        assert!(!Cancel::default().is_set());
        let flag = Arc::new(AtomicBool::new(false));
        let cancel = Cancel::when_set(Arc::clone(&flag));
        assert!(!cancel.is_set());
        flag.store(true, Ordering::SeqCst);
        assert!(cancel.is_set());
        assert!(cancel.clone().is_set());
    }
}
