//! A workload to profile recording: five simulated seconds of a closed loop on the ±2 mm/s triangle
//! at Ts = dt = 1e-4, run `REPEAT` times (default 5; the least time is printed, so the allocator's
//! reuse of the record from run to run shows), every `RECORD_EVERY`-th sample (default 1) recorded
//! into `SINK`: `columns` (the one buffer the Python front receives, the default), `vec` (a `Vec`
//! per signal, [`run_closed_loop`]'s own) or `none` (the samples handed to a sink that drops them:
//! the cost of bringing the states up to date for a record). `CONTROLLER=pd` runs the paper's PD;
//! the adaptive compensator's run records, with `columns`, what the Python front records of it
//! (its estimates, V₀ and the model error, [`AdaptiveRecord`], against a stand-in truth: the cost
//! does not depend on its values) unless `EXTRA=0`; `TRUTH=0` records the estimates without V₀ and
//! the model error.
//! `taskset -c 1 target/release/examples/profile_record` (docs/benchmarks.md).
use frictionlab_core::control::{AdaptiveGms, MAX_BLOCKS, MAX_ORDER};
use frictionlab_core::control::{Controller, Measurement, Pid, Setpoint};
use frictionlab_core::friction::FrictionModel;
use frictionlab_sim::{
    run_closed_loop, run_closed_loop_into, AdaptiveRecord, AdaptiveTruth, LoopColumns, LoopOptions, LoopSample,
    LoopSink, Plant, PlantState, Truth,
};

#[path = "../tests/common/workloads.rs"]
mod workloads;

/// Drops every sample.
struct Discard;
impl<F: FrictionModel, S> LoopSink<F, S> for Discard {
    fn begin(&mut self, _: &Plant<F>, _: usize, _: usize) {}
    fn record(&mut self, _: &Plant<F>, s: &LoopSample<'_, F::Mode, S>) {
        std::hint::black_box(s.plant.x());
    }
}

fn run<C: Controller>(plant: &Plant, c: &C, opts: &LoopOptions, sink: &str) -> f64 {
    let r = workloads::triangle(opts.t_end_s);
    let rest = || PlantState::at_rest(plant.blocks());
    let none = |_: &C::State, _: &Measurement, _: &Truth, _: &Setpoint, _: &mut [f64]| {};
    let x = match sink {
        "columns" => {
            let mut k = LoopColumns::new(0, none);
            let run = run_closed_loop_into(plant, rest(), c, c.initial_state(), &r, opts, &mut k, |_| true);
            let cols = k.finish().expect("every sample recorded");
            std::hint::black_box(cols.column(1)[0]);
            run.expect("the workload runs").final_plant.x()
        }
        "vec" => {
            let out = run_closed_loop(
                plant,
                rest(),
                c,
                c.initial_state(),
                &r,
                opts,
                |_, _, _, _, _| {},
                |_| true,
            );
            out.expect("the workload runs").final_plant.x()
        }
        "none" => {
            let run = run_closed_loop_into(plant, rest(), c, c.initial_state(), &r, opts, &mut Discard, |_| true);
            run.expect("the workload runs").final_plant.x()
        }
        other => panic!("SINK: columns, vec or none, not {other:?}"),
    };
    x
}

/// The adaptive compensator's run with its record as the Python front takes it.
fn run_adaptive_recorded(plant: &Plant, c: &AdaptiveGms, opts: &LoopOptions, with_truth: bool) -> f64 {
    let truth = AdaptiveTruth {
        mass_kg: 1.0,
        stiffness_n_per_m: [1e4; MAX_BLOCKS],
        theta_slip: [[0.1; MAX_ORDER]; MAX_BLOCKS],
    };
    let record = AdaptiveRecord::new(c, with_truth.then_some(truth));
    let mut k = LoopColumns::new(record.width(), |s: &_, m: &_, tr: &_, sp: &_, out: &mut [f64]| {
        record.record(s, m, tr, sp, out)
    });
    let r = workloads::triangle(opts.t_end_s);
    let run = run_closed_loop_into(
        plant,
        PlantState::at_rest(plant.blocks()),
        c,
        c.initial_state(),
        &r,
        opts,
        &mut k,
        |_| true,
    );
    std::hint::black_box(k.finish().expect("every sample recorded").column(1)[0]);
    run.expect("the workload runs").final_plant.x()
}

fn main() {
    let extra = std::env::var("EXTRA").map_or(true, |s| s != "0");
    let with_truth = std::env::var("TRUTH").map_or(true, |s| s != "0");
    let every: usize = std::env::var("RECORD_EVERY").map_or(1, |s| s.parse().expect("RECORD_EVERY: a count"));
    let repeat: usize = std::env::var("REPEAT").map_or(5, |s| s.parse().expect("REPEAT: a count"));
    let sink = std::env::var("SINK").unwrap_or_else(|_| "columns".to_string());
    let pd = match std::env::var("CONTROLLER").as_deref() {
        Err(_) | Ok("adaptive") => false,
        Ok("pd") => true,
        Ok(other) => panic!("CONTROLLER: adaptive or pd, not {other:?}"),
    };
    let plant = Plant::paper();
    let t_end: f64 = std::env::var("T_END").map_or(5.0, |s| s.parse().expect("T_END: seconds"));
    let opts = LoopOptions {
        sample_s: 1e-4,
        dt_s: 1e-4,
        record_every: every,
        max_steps: u64::MAX,
        ..LoopOptions::new(t_end)
    };
    let mut best = f64::INFINITY;
    let mut x_end = 0.0;
    for _ in 0..repeat {
        let t0 = std::time::Instant::now();
        x_end = if pd {
            run(&plant, &Pid::paper_pd(), &opts, &sink)
        } else if extra && sink == "columns" {
            run_adaptive_recorded(&plant, &workloads::adaptive(), &opts, with_truth)
        } else {
            run(&plant, &workloads::adaptive(), &opts, &sink)
        };
        best = best.min(t0.elapsed().as_secs_f64());
    }
    println!(
        "{}{} sink {sink} record_every {every}: {:.1} ns/sample (least of {repeat}), final x {x_end:e}",
        if pd { "PD" } else { "adaptive" },
        match (!pd && extra && sink == "columns", with_truth) {
            (true, true) => " with its estimates, V0, model error",
            (true, false) => " with its estimates",
            _ => "",
        },
        best * 1e9 / (t_end / 1e-4),
    );
}
