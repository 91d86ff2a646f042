//! A workload to profile: ten simulated seconds of the PD step (1 mm) at dt = Ts = 1e-4.
//! `valgrind --tool=callgrind target/release/examples/profile_pd` (docs/benchmarks.md).
use frictionlab_core::control::{Controller, Pid};
use frictionlab_sim::{run_closed_loop, LoopOptions, Plant, PlantState, Reference};

fn main() {
    let plant = Plant::paper();
    let pd = Pid::paper_pd();
    let r = Reference::Step {
        amplitude_m: 1e-3,
        at_s: 0.0,
    };
    let opts = LoopOptions {
        sample_s: 1e-4,
        dt_s: 1e-4,
        t_end_s: 10.0,
        record_every: 1000,
        max_steps: u64::MAX,
    };
    let out = run_closed_loop(
        &plant,
        PlantState::at_rest(4),
        &pd,
        pd.initial_state(),
        &r,
        &opts,
        |_, _, _, _| {},
        |_| true,
    )
    .expect("the PD step runs");
    println!("steps {} final x {:e}", out.steps, out.final_plant.x());
}
