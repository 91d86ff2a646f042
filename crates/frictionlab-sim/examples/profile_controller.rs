//! A workload to profile the adaptive controller step alone (N = n = 4) on a sine sample stream.
//! `perf record target/release/examples/profile_controller`.
use std::hint::black_box;

use frictionlab_core::control::Controller;

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn main() {
    let ad = workloads::adaptive();
    let samples = workloads::sine_samples(20_000);
    let mut terms = [0.0; 4];
    let t0 = std::time::Instant::now();
    let mut acc = 0.0;
    let reps: usize = std::env::var("REPS").ok().and_then(|s| s.parse().ok()).unwrap_or(1000);
    for _ in 0..reps {
        let mut st = ad.initial_state();
        for (m, r) in &samples {
            acc += ad.step(&mut st, black_box(m), black_box(r), 1e-4, &mut terms);
        }
    }
    let el = t0.elapsed().as_secs_f64();
    println!("{:.1} ns per step ({acc:e})", el * 1e9 / (reps * samples.len()) as f64);
}
