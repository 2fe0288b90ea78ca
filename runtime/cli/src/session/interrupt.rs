//! A line evaluated so that Ctrl-C cancels it and the session survives: `coco repl` runs each line through
//! [`Session::eval_line_cancellable`].
//!
//! The line runs on a worker thread, on a copy of the session (cheap: the map, the StaR Map and the last
//! landscape are shared, the program is a few strings). The caller's thread waits for it and watches the
//! interrupt flag (set by the SIGINT handler). When the line finishes, its session replaces the caller's:
//! clauses added, evidence set, StaR Map built. When the flag is set first, the caller keeps the session
//! as it was before the line and gets [`Evaluated::Cancelled`], so the prompt comes back with the
//! program and the evidence as they were.
//!
//! The cancelled worker is told through its copy's `cancelled` flag. Grounding and compilation look at
//! that flag where they check their budgets (`coco_compiler::Cancel`, passed in the query request), so a
//! query stops within milliseconds (E0413, dropped with the rest of its result) and frees what it built;
//! the caller waits up to [`CANCEL_GRACE`] for that, so the prompt comes back with the memory given back.
//! The phases outside the compiler (sampling a StaR Map, evaluating a landscape) stop at the next phase
//! boundary instead, bounded by the session's memory budget; a worker still running after the grace
//! period is left to wind down, and at most [`MAX_CANCELLED_RUNNING`] such workers run at once (a line
//! started when that many are still running waits for the oldest), so the memory all of them hold stays a
//! small multiple of the budget.

use super::{Flow, Session};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// How often the waiting thread looks at the interrupt flag.
const POLL_INTERVAL: Duration = Duration::from_millis(20);

/// How long a cancelled line is waited for before the prompt comes back without it (grounding and
/// compilation stop well within it).
pub const CANCEL_GRACE: Duration = Duration::from_millis(500);

/// Cancelled workers that may still be running when a new line starts.
pub const MAX_CANCELLED_RUNNING: usize = 2;

/// The worker's stack: the same as a main thread's (the compiler runs on its own larger stack).
const WORKER_STACK_BYTES: usize = 8 << 20;

/// What became of a line.
#[derive(Debug, PartialEq, Eq)]
pub enum Evaluated {
    /// The line ran: what to print, and whether to go on.
    Done(String, Flow),
    /// Ctrl-C cancelled it; the session is as it was before the line. `still_running`: the line had not
    /// stopped within [`CANCEL_GRACE`] (a phase outside the compiler), and winds down in the background.
    Cancelled { still_running: bool },
}

type Worker = JoinHandle<(Session, (String, Flow))>;

/// The workers of cancelled lines that may not have finished yet.
#[derive(Debug, Default)]
pub struct Cancelled {
    workers: Vec<Worker>,
}

impl Cancelled {
    /// How many cancelled lines are still winding down.
    pub fn n_running(&mut self) -> usize {
        self.workers.retain(|worker| !worker.is_finished());
        self.workers.len()
    }

    /// Waits until fewer than `most` cancelled workers run (their results are dropped).
    fn wait_below(&mut self, most: usize) {
        while self.n_running() >= most.max(1) {
            let oldest = self.workers.remove(0);
            let _ = oldest.join();
        }
    }
}

impl Session {
    /// Evaluates `line` on a worker thread; returns [`Evaluated::Cancelled`] once `interrupt` is
    /// set, with the session unchanged. `behind` holds the workers of earlier cancelled lines, and
    /// receives this one's when it is cancelled.
    pub fn eval_line_cancellable(
        &mut self,
        line: &str,
        interrupt: &AtomicBool,
        behind: &mut Cancelled,
    ) -> Evaluated {
        behind.wait_below(MAX_CANCELLED_RUNNING);
        let cancelled = Arc::new(AtomicBool::new(false));
        let mut copy = self.clone();
        copy.cancelled = Some(Arc::clone(&cancelled));
        let owned_line = line.to_string();
        let spawned = std::thread::Builder::new()
            .name("coco-repl-line".to_string())
            .stack_size(WORKER_STACK_BYTES)
            .spawn(move || {
                let result = copy.eval_line(&owned_line);
                (copy, result)
            });
        let worker: Worker = match spawned {
            Ok(worker) => worker,
            // No thread to be had: run the line here, without cancellation.
            Err(_) => {
                let (out, flow) = self.eval_line(line);
                return Evaluated::Done(out, flow);
            }
        };
        loop {
            if interrupt.swap(false, Ordering::SeqCst) {
                cancelled.store(true, Ordering::SeqCst);
                // The line was read: the next one is numbered after it, as if it had run.
                self.n_read += 1;
                let stopping = std::time::Instant::now();
                while !worker.is_finished() && stopping.elapsed() < CANCEL_GRACE {
                    std::thread::sleep(POLL_INTERVAL / 4);
                }
                let still_running = !worker.is_finished();
                if still_running {
                    behind.workers.push(worker);
                } else {
                    // Its copy of the session and what it built are dropped here.
                    let _ = worker.join();
                }
                return Evaluated::Cancelled { still_running };
            }
            if worker.is_finished() {
                return match worker.join() {
                    Ok((session, (out, flow))) => {
                        *self = Session {
                            cancelled: None,
                            ..session
                        };
                        Evaluated::Done(out, flow)
                    }
                    // A panic in the worker (a bug): the session keeps what it had.
                    Err(_) => {
                        self.n_read += 1;
                        Evaluated::Done(
                            "error: internal error while evaluating the line, please report it\n"
                                .to_string(),
                            Flow::Continue,
                        )
                    }
                };
            }
            std::thread::sleep(POLL_INTERVAL);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A count without an end: grounding runs for seconds until the memory budget stops it with E0406.
    const COUNTING: [&str; 2] = ["count(0).", "count(N) :- count(M), N is M + 1."];

    /// 40 probabilistic edges on 10 nodes: grounding `path(X, Y)` is instant, its compilation (the least
    /// fixpoint of the cycles, on decision diagrams) runs for many seconds before the node budget stops it.
    fn reachability() -> Vec<String> {
        let mut lines: Vec<String> = (0..10)
            .flat_map(|from| {
                [1, 2, 3, 7].map(|step| format!("0.5::edge(n{from}, n{}).", (from + step) % 10))
            })
            .collect();
        lines.push("path(X, Y) :- edge(X, Y).".to_string());
        lines.push("path(X, Y) :- edge(X, Z), path(Z, Y).".to_string());
        lines
    }

    /// Cancels `query` 300 ms in, in a session with a program, `slow` and evidence: the line must stop
    /// (its worker finished, not left behind) and the session be the one before it.
    fn cancel_while_running(slow: &[String], query: &str) {
        let mut session = Session::new();
        let mut behind = Cancelled::default();
        let never = AtomicBool::new(false);
        let run = |session: &mut Session, line: &str, behind: &mut Cancelled| match session
            .eval_line_cancellable(line, &never, behind)
        {
            Evaluated::Done(out, _) => out,
            Evaluated::Cancelled { .. } => "cancelled".to_string(),
        };
        assert_eq!(run(&mut session, "0.3::rain.", &mut behind), "ok\n");
        assert_eq!(run(&mut session, "wet :- rain.", &mut behind), "ok\n");
        for clause in slow {
            assert_eq!(run(&mut session, clause, &mut behind), "ok\n");
        }
        assert_eq!(
            run(&mut session, ":evidence rain=true", &mut behind),
            "evidence rain=true\n"
        );
        let interrupt = Arc::new(AtomicBool::new(false));
        let setter = {
            let interrupt = Arc::clone(&interrupt);
            std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(300));
                interrupt.store(true, Ordering::SeqCst);
            })
        };
        let outcome = session.eval_line_cancellable(query, &interrupt, &mut behind);
        let _ = setter.join();
        // Stopped by the compiler's cancellation check within the grace period (the query alone runs
        // for seconds, past the machine-fitted budgets), not left running in the background.
        assert_eq!(
            outcome,
            Evaluated::Cancelled {
                still_running: false
            },
            "{query}"
        );
        assert_eq!(behind.n_running(), 0, "the cancelled {query} went on");
        // The session is the one before the query: the program and the evidence are there.
        let answer = run(&mut session, "wet", &mut behind);
        assert!(answer.starts_with("wet: 1.000000000000"), "{answer}");
        assert_eq!(run(&mut session, ":evidence", &mut behind), "rain=true\n");
    }

    #[test]
    fn a_query_cancelled_while_grounding_stops_and_keeps_the_session() {
        let counting: Vec<String> = COUNTING.iter().map(|line| line.to_string()).collect();
        cancel_while_running(&counting, "count(5)");
    }

    #[test]
    fn a_query_cancelled_while_compiling_stops_and_keeps_the_session() {
        cancel_while_running(&reachability(), "path(X, Y)");
    }
}
