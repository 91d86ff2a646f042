//! Many independent runs at once, in parallel (rayon).
//!
//! Every scenario owns its state, so runs share nothing but the immutable inputs; memory is what
//! each run records (use decimation for long runs). The work runs on the rayon pool from a scoped
//! thread while the calling thread reports progress, so there are no barriers between scenarios.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use rayon::prelude::*;

use crate::error::SimError;

/// Runs `job(i)` for `i in 0..n` in parallel and returns the results in order.
///
/// `progress(done, n)` is called on the calling thread (at most every 50 ms) and once at the end; if
/// it returns `false`, scenarios not yet started are skipped (their entries are `None`).
pub fn run_batch<T: Send>(
    n: usize,
    job: impl Fn(usize) -> Result<T, SimError> + Sync,
    mut progress: impl FnMut(usize, usize) -> bool,
) -> Vec<Option<Result<T, SimError>>> {
    let done = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    std::thread::scope(|s| {
        // The worker hands its results back through a channel, so the calling thread wakes the moment
        // they are ready. (Polling `is_finished` between sleeps, as before, returned only at the next
        // poll: up to 50 ms late, a quarter of a 0.2 s batch.)
        // (`tx` moves into the worker, so a panic there drops it and the wait below ends.)
        let (tx, rx) = mpsc::sync_channel(1);
        let (done, cancel, job) = (&done, &cancel, &job);
        let worker = s.spawn(move || {
            let out = (0..n)
                .into_par_iter()
                .map(|i| {
                    if cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let r = job(i);
                    done.fetch_add(1, Ordering::Relaxed);
                    Some(r)
                })
                .collect::<Vec<_>>();
            // the receiver outlives the worker; if it were gone there would be no one to tell
            let _ = tx.send(out);
        });
        // progress with a growing interval: short batches are not disturbed, long ones are reported
        // every 50 ms
        let mut wait = Duration::from_micros(20);
        let out = loop {
            match rx.recv_timeout(wait) {
                Ok(out) => break out,
                Err(RecvTimeoutError::Timeout) => {
                    wait = (wait * 2).min(Duration::from_millis(50));
                    if !cancel.load(Ordering::Relaxed) && !progress(done.load(Ordering::Relaxed), n) {
                        cancel.store(true, Ordering::Relaxed);
                    }
                }
                // the worker panicked before sending (a job panicked): no results
                Err(RecvTimeoutError::Disconnected) => {
                    let _ = worker.join();
                    break (0..n).map(|_| None).collect();
                }
            }
        };
        if !cancel.load(Ordering::Relaxed) {
            progress(done.load(Ordering::Relaxed), n);
        }
        out
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_order_and_cancellation_stops_new_work() {
        let r = run_batch(100, |i| Ok(i * 2), |_, _| true);
        assert!(r
            .iter()
            .enumerate()
            .all(|(i, x)| matches!(x, Some(Ok(v)) if *v == 2 * i)));
        let r = run_batch(
            64,
            |i| {
                std::thread::sleep(Duration::from_millis(20));
                Ok(i)
            },
            |_, _| false,
        );
        assert!(
            r.iter().any(|x| x.is_none()),
            "a cancelled batch skips scenarios not yet started"
        );
    }

    #[test]
    fn a_panicking_job_gives_no_results_and_no_panic() {
        let mut last = None;
        let r = run_batch(
            8,
            |i| {
                assert!(i != 5, "job 5 fails");
                Ok(i)
            },
            |done, n| {
                last = Some((done, n));
                true
            },
        );
        assert_eq!(r.len(), 8);
        assert!(r.iter().all(|x| x.is_none()));
        assert!(last.is_some_and(|(_, n)| n == 8));
    }

    #[test]
    fn the_last_progress_report_counts_every_scenario() {
        let mut reports = Vec::new();
        let r = run_batch(
            16,
            |i| {
                std::thread::sleep(Duration::from_millis(2));
                Ok(i)
            },
            |done, n| {
                reports.push((done, n));
                true
            },
        );
        assert!(r.iter().all(|x| x.is_some()));
        assert_eq!(reports.last(), Some(&(16, 16)));
        assert!(reports.windows(2).all(|w| w[0].0 <= w[1].0), "progress never goes back");
    }
}
