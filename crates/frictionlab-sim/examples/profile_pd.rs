//! A workload to profile: ten simulated seconds of the PD step (1 mm) at dt = Ts = 1e-4; `SERIES=0`
//! evaluates s at every RK4 stage instead of taking it from the local series.
//! `valgrind --tool=callgrind target/release/examples/profile_pd` (docs/benchmarks.md).
use frictionlab_core::control::Pid;
use frictionlab_sim::Plant;

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn main() {
    let series = std::env::var("SERIES").map_or(true, |s| s != "0");
    let reps: usize = std::env::var("REPS").map_or(1, |s| s.parse().expect("REPS: a count"));
    let t_end: f64 = std::env::var("T_END").map_or(10.0, |s| s.parse().expect("T_END: seconds"));
    for _ in 1..reps {
        workloads::closed_loop_with(
            &Plant::paper(),
            &Pid::paper_pd(),
            &workloads::step_1mm(),
            1e-4,
            1e-4,
            t_end,
            series,
        );
    }
    let out = workloads::closed_loop_with(
        &Plant::paper(),
        &Pid::paper_pd(),
        &workloads::step_1mm(),
        1e-4,
        1e-4,
        t_end,
        series,
    );
    println!("series {series}: steps {} final x {:e}", out.steps, out.final_plant.x());
}
