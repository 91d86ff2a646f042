//! A workload to profile: the PD step (1 mm) at dt = Ts = 1e-4 for `T_END` simulated seconds
//! (default 10), run `REPS` times (default 1); `SERIES=0` evaluates s at every RK4 stage instead of
//! taking it from the local series.
//! `valgrind --tool=callgrind target/release/examples/profile_pd` (docs/benchmarks.md).
use frictionlab_core::control::Pid;
use frictionlab_sim::Plant;

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn main() {
    let series = std::env::var("SERIES").map_or(true, |s| s != "0");
    let reps: usize = std::env::var("REPS").map_or(1, |s| s.parse().expect("REPS: a count"));
    let t_end: f64 = std::env::var("T_END").map_or(10.0, |s| s.parse().expect("T_END: seconds"));
    let (plant, pd, step) = (Plant::paper(), Pid::paper_pd(), workloads::step_1mm());
    let run = || workloads::closed_loop_with(&plant, &pd, &step, 1e-4, 1e-4, t_end, series);
    let t0 = std::time::Instant::now();
    for _ in 1..reps {
        run();
    }
    let out = run();
    let ms = t0.elapsed().as_secs_f64() * 1e3 / reps.max(1) as f64;
    println!(
        "series {series}: steps {} final x {:e}, {ms:.3} ms per run",
        out.steps,
        out.final_plant.x()
    );
}
