//! A workload to profile the adaptive controller step alone (N = n = 4) on a sine sample stream.
//! `perf record target/release/examples/profile_controller`.
use std::hint::black_box;

use frictionlab_core::control::{AdaptiveGms, AdaptiveGmsParams, Controller, Measurement, Setpoint};

fn main() {
    let ad = AdaptiveGms::new(AdaptiveGmsParams::paper_diagonal()).expect("valid parameters");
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
