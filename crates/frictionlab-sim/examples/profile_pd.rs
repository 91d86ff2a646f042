//! A workload to profile: ten simulated seconds of the PD step (1 mm) at dt = Ts = 1e-4.
//! `valgrind --tool=callgrind target/release/examples/profile_pd` (docs/benchmarks.md).
use frictionlab_core::control::Pid;
use frictionlab_sim::Plant;

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn main() {
    let out = workloads::closed_loop(&Plant::paper(), &Pid::paper_pd(), &workloads::step_1mm(), 1e-4, 10.0);
    println!("steps {} final x {:e}", out.steps, out.final_plant.x());
}
