//! A workload to profile: ten simulated seconds of the adaptive compensator on the ±2 mm/s triangle,
//! Ts = dt = 1e-4. `perf record target/release/examples/profile_adaptive` (docs/benchmarks.md).
use frictionlab_sim::Plant;

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn main() {
    let ad = workloads::adaptive();
    let t0 = std::time::Instant::now();
    let out = workloads::closed_loop(&Plant::paper(), &ad, &workloads::triangle(), 1e-4, 10.0);
    let el = t0.elapsed().as_secs_f64();
    println!(
        "plant steps {} samples {} wall {:.3} ms, {:.1} ns/plant step, {:.1} ns/sample",
        out.steps,
        100_000,
        el * 1e3,
        el * 1e9 / out.steps as f64,
        el * 1e9 / 1e5
    );
}
