//! A workload to profile: ten simulated seconds of the adaptive compensator on the ±2 mm/s triangle,
//! Ts = dt = 1e-4. `perf record target/release/examples/profile_adaptive` (docs/benchmarks.md).
use frictionlab_core::control::{AdaptiveGms, AdaptiveGmsParams, Controller};
use frictionlab_sim::{run_closed_loop, LoopOptions, Plant, PlantState, Reference};

fn main() {
    let ad = AdaptiveGms::new(AdaptiveGmsParams::paper_diagonal()).expect("valid parameters");
    let plant = Plant::paper();
    let r = Reference::triangle(2e-3, 0.5, 0.1, 1.0).expect("valid triangle");
    let opts = LoopOptions {
        sample_s: 1e-4,
        dt_s: 1e-4,
        t_end_s: 10.0,
        record_every: 1000,
        max_steps: u64::MAX,
    };
    let t0 = std::time::Instant::now();
    let out = run_closed_loop(
        &plant,
        PlantState::at_rest(4),
        &ad,
        ad.initial_state(),
        &r,
        &opts,
        |_, _, _, _| {},
        |_| true,
    )
    .expect("the triangle runs");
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
