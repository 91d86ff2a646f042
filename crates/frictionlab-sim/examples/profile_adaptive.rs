//! A workload to profile: ten simulated seconds of the adaptive compensator on the ±2 mm/s triangle,
//! Ts = dt = 1e-4. `perf record target/release/examples/profile_adaptive` (docs/benchmarks.md).
use frictionlab_core::control::{AdaptiveGms, AdaptiveGmsParams, Controller, StickRegressor, MAX_BLOCKS, MAX_ORDER};
use frictionlab_sim::{run_closed_loop, LoopOptions, Plant, PlantState, Reference};

fn main() {
    let mut gamma_slip = [[0.0; MAX_ORDER]; MAX_ORDER];
    for (j, row) in gamma_slip.iter_mut().enumerate().take(4) {
        row[j] = 1e3 / 5.3e-3f64.powi(2 * j as i32);
    }
    let mut k0 = [0.0; MAX_BLOCKS];
    k0[..4].copy_from_slice(&[1.5e4, 1.05e4, 0.75e4, 0.45e4]);
    let mut b0 = [0.0; MAX_ORDER];
    b0[0] = 0.3;
    let ad = AdaptiveGms::new(AdaptiveGmsParams {
        blocks: 4,
        order: 4,
        kappa: 200.0,
        eta_delta: 2000.0,
        robust_a: 1000.0,
        robust_b: 100.0,
        robust_gain_max: 1e4,
        gamma_m: 1e3,
        sigma_m: 1e-7,
        gamma_delta: 1e3,
        sigma_delta: 1e-2,
        sigma_theta: 1e-20,
        gamma_stick: 1e11,
        gamma_slip,
        speed_interval_m_per_s: (1.7e-5, 5.3e-3),
        stick_regressor: StickRegressor::DisplacementSinceStick,
        initial_mass_kg: 1.0,
        initial_delta_n: 0.0,
        initial_stiffness_n_per_m: k0,
        initial_beta: b0,
    })
    .expect("valid parameters");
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
