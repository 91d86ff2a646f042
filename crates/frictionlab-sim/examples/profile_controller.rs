//! A workload to profile the adaptive controller step alone (N = n = 4) on a sine sample stream.
//! `perf record target/release/examples/profile_controller`.
use std::hint::black_box;

use frictionlab_core::control::{
    AdaptiveGms, AdaptiveGmsParams, Controller, Measurement, Setpoint, StickRegressor, MAX_BLOCKS, MAX_ORDER,
};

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
    let samples: Vec<(Measurement, Setpoint)> = (0..20_000)
        .map(|k| {
            let t = k as f64 * 1e-4;
            let w = std::f64::consts::PI;
            let m = Measurement {
                t_s: t,
                x_m: 1e-3 * (w * t).sin(),
                v_m_per_s: 1e-3 * w * (w * t).cos(),
                true_friction_n: f64::NAN,
            };
            let r = Setpoint {
                x_m: m.x_m + 1e-6,
                v_m_per_s: m.v_m_per_s,
                a_m_per_s2: -1e-3 * w * w * (w * t).sin(),
            };
            (m, r)
        })
        .collect();
    let mut terms = [0.0; 4];
    let t0 = std::time::Instant::now();
    let mut acc = 0.0;
    let reps: usize = std::env::var("REPS").ok().and_then(|s| s.parse().ok()).unwrap_or(1000);
    for _ in 0..reps {
        let mut st = ad.initial_state();
        for (m, r) in &samples {
            acc += ad.step(&mut st, black_box(m), black_box(r), 1e-4, &mut terms);
        }
    }
    let el = t0.elapsed().as_secs_f64();
    println!("{:.1} ns per step ({acc:e})", el * 1e9 / (reps * samples.len()) as f64);
}
