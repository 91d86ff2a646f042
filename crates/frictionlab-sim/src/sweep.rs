//! Many closed-loop runs at once, each reduced to its metrics: what a Monte Carlo sweep needs of a
//! run (the RMS and largest tracking error after a start time, the final error, and when it blew up,
//! if it did), computed here so that a batch hands back a few numbers per run, not recordings.
//!
//! Runs go through rayon on a pool of the requested size; a run's failure is one of its metrics,
//! never the batch's.

use rayon::prelude::*;

use crate::closed_loop::{run_closed_loop, LoopController, LoopOptions};
use crate::error::SimError;
use crate::integrate::Simulate;
use crate::plant::Plant;
use crate::reference::Reference;
use crate::sensing::{Actuation, Sensing};

/// One run: a plant (under any friction model), a controller (any [`LoopController`]) with the
/// state it starts from (its initial state, or a previous adaptation's estimates), a reference and
/// the loop between them.
#[derive(Debug, Clone)]
pub struct SweepJob<F, C: LoopController> {
    pub plant: Plant<F>,
    pub controller: C,
    pub start: C::State,
    pub reference: Reference,
    pub sensing: Sensing,
    pub actuation: Actuation,
}

impl<F, C: LoopController> SweepJob<F, C> {
    /// A job whose controller starts from its initial state, in the ideal loop (exact sensing,
    /// ideal actuation).
    pub fn new(plant: Plant<F>, controller: C, reference: Reference) -> Self {
        let start = controller.initial_state();
        Self {
            plant,
            controller,
            start,
            reference,
            sensing: Sensing::ideal(),
            actuation: Actuation::ideal(),
        }
    }
}

/// What a sweep keeps of a run. A run that failed has NaN errors, the time it failed at (NaN when
/// the failure has no time, an invalid input) and the message.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMetrics {
    pub rms_error_m: f64,
    pub max_error_m: f64,
    pub final_error_m: f64,
    pub blew_up_at_s: f64,
    pub message: Option<String>,
}

/// The loop's timing, shared by every run of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    pub sample_s: f64,
    pub t_end_s: f64,
    /// The metrics are over the recorded samples at `t >= metrics_from_s`.
    pub metrics_from_s: f64,
    /// Record (for the metrics) every k-th sample.
    pub record_every: usize,
    /// Worker threads; 0 = one per core.
    pub threads: usize,
}

fn metrics<S, M>(out: Result<crate::closed_loop::LoopOutput<S, M>, SimError>, from: f64) -> RunMetrics {
    match out {
        Ok(o) => {
            let r = &o.recording;
            let (mut sum, mut n, mut max) = (0.0, 0usize, 0.0f64);
            for k in 0..r.plant.t.len() {
                if r.plant.t[k] >= from {
                    let e = r.x_ref[k] - r.plant.x[k];
                    sum += e * e;
                    n += 1;
                    max = max.max(e.abs());
                }
            }
            let last = r.plant.t.len() - 1;
            RunMetrics {
                rms_error_m: if n > 0 { (sum / n as f64).sqrt() } else { f64::NAN },
                max_error_m: if n > 0 { max } else { f64::NAN },
                final_error_m: (r.x_ref[last] - r.plant.x[last]).abs(),
                blew_up_at_s: f64::NAN,
                message: None,
            }
        }
        Err(e) => {
            let at = match &e {
                SimError::NonFinite { t_s, .. }
                | SimError::Diverged { t_s, .. }
                | SimError::TooManySwitches { t_s, .. }
                | SimError::TooStiff { t_s, .. }
                | SimError::StateOutOfBounds { t_s, .. }
                | SimError::StribeckNotPositive { t_s, .. } => *t_s,
                _ => f64::NAN,
            };
            RunMetrics {
                rms_error_m: f64::NAN,
                max_error_m: f64::NAN,
                final_error_m: f64::NAN,
                blew_up_at_s: at,
                message: Some(e.to_string()),
            }
        }
    }
}

/// One job's metrics (what [`run_sweep`] computes for each).
pub fn run_job<F: Simulate, C: LoopController>(job: &SweepJob<F, C>, opts: &SweepOptions) -> RunMetrics {
    run_metrics(
        &job.plant,
        &job.controller,
        job.start.clone(),
        &job.reference,
        job.sensing,
        job.actuation,
        opts,
    )
}

/// The metrics of one closed loop of `controller` from `start` on `plant`, from rest.
pub fn run_metrics<F: Simulate, C: LoopController>(
    plant: &Plant<F>,
    controller: &C,
    start: C::State,
    reference: &Reference,
    sensing: Sensing,
    actuation: Actuation,
    opts: &SweepOptions,
) -> RunMetrics {
    let lo = LoopOptions {
        sample_s: opts.sample_s,
        record_every: opts.record_every.max(1),
        sensing,
        actuation,
        ..LoopOptions::new(opts.t_end_s)
    };
    let out = run_closed_loop(
        plant,
        plant.rest_state(),
        controller,
        start,
        reference,
        &lo,
        |_, _, _, _, _| {},
        |_| true,
    );
    metrics(out, opts.metrics_from_s)
}

/// Every job's metrics, in order, computed in parallel on `opts.threads` threads.
pub fn run_sweep<F: Simulate, C: LoopController + Sync>(
    jobs: &[SweepJob<F, C>],
    opts: &SweepOptions,
) -> Result<Vec<RunMetrics>, SimError>
where
    C::State: Sync,
{
    run_indexed(jobs.len(), opts.threads, |i| run_job(&jobs[i], opts))
}

/// `run(i)` for `i` in `0..n`, in order, computed in parallel on `threads` threads (0 = one per
/// core): for batches whose jobs are not all of one type (plants under different friction models).
pub fn run_indexed(
    n: usize,
    threads: usize,
    run: impl Fn(usize) -> RunMetrics + Sync + Send,
) -> Result<Vec<RunMetrics>, SimError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SimError::input("threads", e.to_string()))?;
    Ok(pool.install(|| (0..n).into_par_iter().map(run).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use frictionlab_core::control::Pid;

    #[test]
    fn a_blow_up_is_a_runs_metric_not_the_batchs_failure() {
        let plant = Plant::paper();
        let reference = Reference::triangle(2e-3, 0.5, 0.1, 1.0).unwrap();
        let good = SweepJob::new(plant.clone(), Pid::paper_pid(), reference.clone());
        // kp = 4e8 at 10 kHz: the sampled loop is unstable
        let bad = SweepJob::new(plant, Pid::new(4e8, 0.0, 200.0, None).unwrap(), reference);
        let opts = SweepOptions {
            sample_s: 1e-4,
            t_end_s: 1.0,
            metrics_from_s: 0.5,
            record_every: 10,
            threads: 2,
        };
        let m = run_sweep(&[good.clone(), bad, good], &opts).unwrap();
        assert!(m[0].rms_error_m > 1e-6 && m[0].rms_error_m < 1e-5 && m[0].message.is_none());
        assert!(m[1].rms_error_m.is_nan() && m[1].blew_up_at_s < 0.1, "{:?}", m[1]);
        assert!(m[1].message.as_deref().unwrap().contains("blew up"));
        // the same run gives the same metrics on any thread (NaN != NaN, so compared by bits)
        let bits = |r: &RunMetrics| [r.rms_error_m, r.max_error_m, r.final_error_m, r.blew_up_at_s].map(f64::to_bits);
        assert_eq!(bits(&m[0]), bits(&m[2]));
    }
}
