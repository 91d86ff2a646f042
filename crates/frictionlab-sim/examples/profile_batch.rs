//! A workload to profile: the batch of `benchmarks/compare.py`, 64 held-force scenarios of 3 s
//! (the reversal levels of the tests, 30 ms each, scaled by 0.9–1.1), dt = 1e-4, every 1000th sample
//! recorded. Prints the least of `REPS` (default 5) timings of the scenarios one after another and
//! of `run_batch`, and their ratio; `SERIAL=1` times the serial loop only.
//! `cargo run --release -p frictionlab-sim --example profile_batch` (docs/benchmarks.md).
use frictionlab_sim::{run_batch, run_zoh, Plant, PlantState, RunOptions};

#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let reps: usize = std::env::var("REPS").map_or(5, |s| s.parse().expect("REPS: a count"));
    let serial_only = std::env::var("SERIAL").is_ok();
    let plant = Plant::paper();
    let levels = common::REVERSAL_LEVELS;
    let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.03).collect();
    let u: Vec<f64> = (0..=100).map(|k| if k < 100 { levels[k % 10] } else { 0.0 }).collect();
    let profiles: Vec<Vec<f64>> = (0..64)
        .map(|k| u.iter().map(|u| u * (0.9 + 0.2 * k as f64 / 63.0)).collect())
        .collect();
    let opts = RunOptions {
        record_every: 1000,
        ..RunOptions::default()
    };
    let run = |p: &[f64]| run_zoh(&plant, PlantState::at_rest(4), &t, p, &opts).expect("the workload runs");
    let timed = |f: &dyn Fn()| {
        let t0 = std::time::Instant::now();
        f();
        t0.elapsed().as_secs_f64() * 1e3
    };
    let (mut serial, mut batch) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..reps.max(1) {
        serial = serial.min(timed(&|| profiles.iter().for_each(|p| drop(run(p)))));
        if !serial_only {
            batch = batch.min(timed(&|| {
                let r = run_batch(profiles.len(), |i| Ok(run(&profiles[i])), |_, _| true);
                assert!(r.iter().all(|x| matches!(x, Some(Ok(_)))));
            }));
        }
    }
    let steps: u64 = profiles.iter().map(|p| run(p).steps).sum();
    if serial_only {
        println!("serial {serial:.1} ms ({steps} steps)");
    } else {
        println!(
            "serial {serial:.1} ms, batch {batch:.1} ms, ratio {:.2} ({steps} steps)",
            serial / batch
        );
    }
}
