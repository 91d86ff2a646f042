//! Workloads shared by the criterion benches, the profiling examples and the allocation test.
//! Each includes this file with `#[path]`, so none of it becomes part of the crate's API.
#![allow(dead_code)]
use frictionlab_core::control::{AdaptiveGms, AdaptiveGmsParams, Controller, Measurement, Setpoint};
use frictionlab_sim::{run_closed_loop, GmsOptions, LoopOptions, LoopOutput, Plant, PlantState, Reference};

/// `n` samples at 10 kHz of a 0.5 Hz, 1 mm sine (reversals, so blocks stick, break away and re-stick),
/// with the setpoint 1 µm ahead.
pub fn sine_samples(n: usize) -> Vec<(Measurement, Setpoint)> {
    let w = std::f64::consts::PI;
    (0..n)
        .map(|k| {
            let t = k as f64 * 1e-4;
            let m = Measurement {
                t_s: t,
                x_m: 1e-3 * (w * t).sin(),
                v_m_per_s: 1e-3 * w * (w * t).cos(),
            };
            let r = Setpoint {
                x_m: m.x_m + 1e-6,
                v_m_per_s: m.v_m_per_s,
                a_m_per_s2: -1e-3 * w * w * (w * t).sin(),
            };
            (m, r)
        })
        .collect()
}

/// The adaptive compensator of [`AdaptiveGmsParams::paper`] (the Python front's default).
pub fn adaptive() -> AdaptiveGms {
    AdaptiveGms::new(AdaptiveGmsParams::paper()).expect("valid parameters")
}

/// The 1 mm step of issue "performance".
pub fn step_1mm() -> Reference {
    Reference::Step {
        amplitude_m: 1e-3,
        at_s: 0.0,
    }
}

/// The ±2 mm/s triangle with reversals every 0.5 s, laid out to `t_end_s`.
pub fn triangle(t_end_s: f64) -> Reference {
    Reference::triangle(2e-3, 0.5, 0.1, t_end_s).expect("valid triangle")
}

/// `controller` on `plant` from rest for `t_end_s`, Ts = dt = `dt_s`, every 1000th sample recorded.
pub fn closed_loop<C: Controller>(
    plant: &Plant,
    controller: &C,
    reference: &Reference,
    dt_s: f64,
    t_end_s: f64,
) -> LoopOutput<C::State> {
    closed_loop_with(plant, controller, reference, dt_s, dt_s, t_end_s, true)
}

/// [`closed_loop`] with the sample period `sample_s` and plant step `dt_s` apart, and the Stribeck
/// series on or off.
pub fn closed_loop_with<C: Controller>(
    plant: &Plant,
    controller: &C,
    reference: &Reference,
    sample_s: f64,
    dt_s: f64,
    t_end_s: f64,
    stribeck_series: bool,
) -> LoopOutput<C::State> {
    let opts = LoopOptions {
        sample_s,
        dt_s,
        t_end_s,
        record_every: 1000,
        max_steps: u64::MAX,
        gms: GmsOptions {
            stribeck_series,
            ..GmsOptions::default()
        },
        ..LoopOptions::new(t_end_s)
    };
    from_rest(plant, controller, reference, &opts).expect("the workload runs")
}

/// `controller` on `plant` from rest with `opts`, recording nothing beyond the loop's own signals.
pub fn from_rest<C: Controller>(
    plant: &Plant,
    controller: &C,
    reference: &Reference,
    opts: &LoopOptions,
) -> Result<LoopOutput<C::State>, frictionlab_sim::SimError> {
    run_closed_loop(
        plant,
        PlantState::at_rest(plant.blocks()),
        controller,
        controller.initial_state(),
        reference,
        opts,
        |_, _, _, _, _| {},
        |_| true,
    )
}
