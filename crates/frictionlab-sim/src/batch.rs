//! Many independent runs at once, in parallel (rayon).
//!
//! Every scenario owns its state, so runs share nothing but the immutable inputs; memory is what
//! each run records (use decimation for long runs). The work runs on the rayon pool from a scoped
//! thread while the calling thread reports progress, so there are no barriers between scenarios.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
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
        let worker = s.spawn(|| {
            (0..n)
                .into_par_iter()
                .map(|i| {
                    if cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let r = job(i);
                    done.fetch_add(1, Ordering::Relaxed);
                    Some(r)
                })
                .collect::<Vec<_>>()
        });
        // poll with a growing interval: short batches return at once, long ones are checked every 50 ms
        let mut wait = Duration::from_micros(20);
        while !worker.is_finished() {
            std::thread::sleep(wait);
            wait = (wait * 2).min(Duration::from_millis(50));
            if !cancel.load(Ordering::Relaxed) && !progress(done.load(Ordering::Relaxed), n) {
                cancel.store(true, Ordering::Relaxed);
            }
        }
        let out = worker.join().unwrap_or_else(|_| (0..n).map(|_| None).collect());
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
}
