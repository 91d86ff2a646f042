//! A workload to profile: ten simulated seconds of the adaptive compensator on the ±2 mm/s triangle,
//! controller sample period `TS` (default 1e-4), plant step `DT` (default `TS`); `SERIES=0` evaluates
//! s at every RK4 stage instead of taking it from the local series; `CONTROLLER=pd` runs the paper's
//! PD instead (a 2.5 ns controller step, so what remains is the plant's and the loop's cost).
//! `perf record target/release/examples/profile_adaptive` (docs/benchmarks.md).
use frictionlab_core::control::Pid;
use frictionlab_sim::Plant;

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn main() {
    let ts: f64 = std::env::var("TS").map_or(1e-4, |s| s.parse().expect("TS: a sample period in seconds"));
    let dt: f64 = std::env::var("DT").map_or(ts, |s| s.parse().expect("DT: a step in seconds"));
    let series = std::env::var("SERIES").map_or(true, |s| s != "0");
    let pd = match std::env::var("CONTROLLER").as_deref() {
        Err(_) | Ok("adaptive") => false,
        Ok("pd") => true,
        Ok(other) => panic!("CONTROLLER: adaptive or pd, not {other:?}"),
    };
    let (plant, reference) = (Plant::paper(), workloads::triangle(10.0));
    let t0 = std::time::Instant::now();
    let (steps, x_end) = if pd {
        let out = workloads::closed_loop_with(&plant, &Pid::paper_pd(), &reference, ts, dt, 10.0, series);
        (out.steps, out.final_plant.x())
    } else {
        let out = workloads::closed_loop_with(&plant, &workloads::adaptive(), &reference, ts, dt, 10.0, series);
        (out.steps, out.final_plant.x())
    };
    let el = t0.elapsed().as_secs_f64();
    let samples = (10.0 / ts).round();
    println!(
        "{} Ts {ts:e} dt {dt:e} series {series}: plant steps {steps} samples {samples} wall {:.3} ms, {:.1} ns/plant step, {:.1} ns/sample, final x {x_end:e}",
        if pd { "PD" } else { "adaptive" },
        el * 1e3,
        el * 1e9 / steps as f64,
        el * 1e9 / samples,
    );
}
