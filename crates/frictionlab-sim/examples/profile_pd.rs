//! A workload to profile: ten simulated seconds of the PD step (1 mm) at dt = Ts = 1e-4; `SERIES=0`
//! evaluates s at every RK4 stage instead of taking it from the local series.
//! `valgrind --tool=callgrind target/release/examples/profile_pd` (docs/benchmarks.md).
use frictionlab_core::control::Pid;
use frictionlab_sim::Plant;

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn main() {
    let series = std::env::var("SERIES").map_or(true, |s| s != "0");
    let out = workloads::closed_loop_with(
        &Plant::paper(),
        &Pid::paper_pd(),
        &workloads::step_1mm(),
        1e-4,
        1e-4,
        10.0,
        series,
    );
    println!("series {series}: steps {} final x {:e}", out.steps, out.final_plant.x());
}
