//! A workload to profile: ten simulated seconds of the adaptive compensator on the ±2 mm/s triangle,
//! Ts = 1e-4, plant step `DT` (default 1e-4); `SERIES=0` evaluates s at every RK4 stage instead of
//! taking it from the local series. `perf record target/release/examples/profile_adaptive`
//! (docs/benchmarks.md).
use frictionlab_sim::Plant;

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn main() {
    let dt: f64 = std::env::var("DT").map_or(1e-4, |s| s.parse().expect("DT: a step in seconds"));
    let series = std::env::var("SERIES").map_or(true, |s| s != "0");
    let ad = workloads::adaptive();
    let t0 = std::time::Instant::now();
    let out = workloads::closed_loop_with(&Plant::paper(), &ad, &workloads::triangle(10.0), 1e-4, dt, 10.0, series);
    let el = t0.elapsed().as_secs_f64();
    println!(
        "dt {dt:e} series {series}: plant steps {} samples {} wall {:.3} ms, {:.1} ns/plant step, {:.1} ns/sample, final x {:e}",
        out.steps,
        100_000,
        el * 1e3,
        el * 1e9 / out.steps as f64,
        el * 1e9 / 1e5,
        out.final_plant.x()
    );
}
