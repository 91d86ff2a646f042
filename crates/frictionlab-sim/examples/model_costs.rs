//! What each friction model costs to simulate, force-driven: a 1 kg body under a decaying ±1.8 N
//! sine (it sticks, slides both ways and comes to rest; 10 simulated seconds) at dt = 1e-4 and
//! 1e-5, and the 1995 stick-slip benchmark (a spring pulled at 0.1 m/s, 20 s), where the bristle
//! models' step is bounded by their rate σ₀|v|/g(v). Prints the RK4 steps taken (located switches and
//! bounded sub-steps included), the wall time per step and per simulated second: the least of 5 runs.
//! `taskset -c 1 cargo run --release -p frictionlab-sim --example model_costs` (docs/models.md).
use std::time::Instant;

use frictionlab_core::friction::{Dahl, ElastoPlastic, LuGre, MaxwellSlip, Static};
use frictionlab_core::stribeck::ExponentialStribeck;
use frictionlab_sim::{paper_friction, run_feedback, run_function, ContinuousPid, Plant, RunOptions, Simulate};

fn push(t: f64) -> f64 {
    1.8 * (std::f64::consts::PI * t).sin() * (-0.3 * t).exp()
}

fn best_of<T>(mut f: impl FnMut() -> (u64, T)) -> (u64, f64) {
    let mut best = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..5 {
        let t0 = Instant::now();
        steps = f().0;
        best = best.min(t0.elapsed().as_secs_f64());
    }
    (steps, best)
}

fn report<F: Simulate + Clone>(name: &str, plant: Plant<F>)
where
    F::Mode: Send + Sync,
{
    for dt in [1e-4, 1e-5] {
        let opts = RunOptions {
            dt_s: dt,
            record_every: 1000,
            ..RunOptions::default()
        };
        let (steps, s) = best_of(|| {
            let o = run_function(&plant, plant.rest_state(), 10.0, &mut push, &opts).unwrap();
            (o.steps, ())
        });
        println!(
            "{name:15} push      dt {dt:.0e}: {steps:8} steps, {:6.1} ns/step, {:7.3} ms per simulated s",
            s * 1e9 / steps as f64,
            s * 1e3 / 10.0
        );
    }
    let opts = RunOptions {
        dt_s: 1e-4,
        record_every: 1000,
        ..RunOptions::default()
    };
    let pull = ContinuousPid::new(2.0, 0.0, 0.0, 0.0, 0.1).unwrap();
    let (steps, s) = best_of(|| {
        let (o, _) = run_feedback(&plant, pull, 20.0, &opts).unwrap();
        (o.steps, ())
    });
    println!(
        "{name:15} stickslip dt 1e-4: {steps:8} steps ({:.2} per grid step), {:6.1} ns/step, {:7.3} ms per simulated s",
        steps as f64 / 2e5,
        s * 1e9 / steps as f64,
        s * 1e3 / 20.0
    );
}

fn main() {
    let curve = ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap();
    report(
        "lugre",
        Plant::new(1.0, LuGre::new(1e5, 1e5f64.sqrt(), 0.4, curve).unwrap()).unwrap(),
    );
    report("dahl", Plant::new(1.0, Dahl::new(1e5, 1.0, 0.4).unwrap()).unwrap());
    report(
        "elasto-plastic",
        Plant::new(1.0, ElastoPlastic::new(1e5, 1e5f64.sqrt(), 0.4, 5e-6, curve).unwrap()).unwrap(),
    );
    report(
        "maxwell-slip-4",
        Plant::new(
            1.0,
            MaxwellSlip::new(vec![1e4, 7e3, 5e3, 3e3], vec![0.45, 0.4, 0.35, 0.3], 0.0).unwrap(),
        )
        .unwrap(),
    );
    report("static", Plant::new(1.0, Static::new(curve, 0.4).unwrap()).unwrap());
    report("gms-4 (paper)", Plant::new(1.0, paper_friction()).unwrap());
}
