//! Shared helpers of the integration tests.
#![allow(dead_code)]

/// The trait items of a test's model without modes (a smooth model defined in a test): expands
/// inside `impl FrictionModel`, which then gives `states`, `friction`, `rates` and `state_label`.
#[macro_export]
macro_rules! modeless_model_items {
    () => {
        type Mode = ();
        fn modes(&self) -> usize {
            0
        }
        fn rest_mode(&self) {}
        fn switching_value(&self, _: usize, _: (), _: f64, _: &[f64]) -> f64 {
            1.0
        }
        fn update_modes(
            &self,
            _: f64,
            _: &[f64],
            _: &mut [()],
            _: impl FnMut(usize, frictionlab_core::friction::Transition),
        ) -> usize {
            0
        }
        fn check_initial(&self, _: f64, _: &[f64]) -> Result<(), frictionlab_core::error::ParamError> {
            Ok(())
        }
        fn advance_at_constant_velocity(
            &self,
            _: f64,
            _: f64,
            _: &mut [f64],
            _: &mut [()],
            _: impl FnMut(usize, frictionlab_core::friction::Transition),
        ) {
        }
        fn mode_label(&self, _: usize) -> frictionlab_core::friction::Label {
            frictionlab_core::friction::Label {
                stem: "",
                index: None,
            }
        }
        fn mode_flag(&self, _: ()) -> bool {
            false
        }
    };
}
use frictionlab_sim::{run_function, run_zoh, Plant, PlantState, RunOptions, RunOutput, SwitchHandling};

/// The held forces of [`reversal_profile`] \[N\], 30 ms each.
pub const REVERSAL_LEVELS: [f64; 10] = [1.2, -1.1, 0.9, 1.2, -1.2, 0.3, -0.8, 1.15, -1.05, 0.0];

/// A force profile with reversals and breakaways: ZOH steps of ±1.2 N-ish, 300 ms.
pub fn reversal_profile() -> (Vec<f64>, Vec<f64>) {
    let levels = REVERSAL_LEVELS;
    let t: Vec<f64> = (0..=levels.len()).map(|k| 0.03 * k as f64).collect();
    let mut u: Vec<f64> = levels.to_vec();
    u.push(0.0);
    (t, u)
}

pub fn run_profile(dt: f64, handling: SwitchHandling) -> RunOutput {
    let plant = Plant::paper();
    let (t, u) = reversal_profile();
    let opts = RunOptions {
        dt_s: dt,
        record_every: 1,
        handling,
        ..RunOptions::default()
    };
    run_zoh(&plant, PlantState::at_rest(4), &t, &u, &opts).unwrap()
}

/// A smooth sinusoidal force with several reversals (6 Hz, 1.3 N), 0.5 s.
pub fn run_sine(dt: f64, handling: SwitchHandling) -> RunOutput {
    let plant = Plant::paper();
    let opts = RunOptions {
        dt_s: dt,
        record_every: 1,
        handling,
        ..RunOptions::default()
    };
    let mut u = |t: f64| 1.3 * (2.0 * std::f64::consts::PI * 6.0 * t).sin();
    run_function(&plant, PlantState::at_rest(4), 0.5, &mut u, &opts).unwrap()
}

/// Max |x − x_ref| over the common samples of two ZOH runs (same row times).
pub fn max_err(a: &RunOutput, b: &RunOutput) -> f64 {
    max_abs_diff(&a.recording.x, &b.recording.x)
}

/// `max |a_k − b_k|` over the common length.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max)
}

/// Error at the final time only (for runs with different output grids).
pub fn final_err(a: &RunOutput, b: &RunOutput) -> f64 {
    (a.final_state.x() - b.final_state.x()).abs()
}

/// Continuous PD (k_P = 4e4, k_D = 200) tracking a 0.2 mm, 3 Hz sine: reversals with stick-slip at
/// each, as a state-feedback law `u(t, x, v)`.
pub fn pd_along_sine(t: f64, x: f64, v: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * 3.0;
    4e4 * (2e-4 * (w * t).sin() - x) + 200.0 * (2e-4 * w * (w * t).cos() - v)
}
