//! Criterion benchmarks: the pieces a simulation spends its time in, and whole simulated seconds.
//! `cargo bench -p frictionlab-sim` (numbers in docs/benchmarks.md).
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use frictionlab_core::control::{
    AdaptiveModel, AdaptiveModelParams, Controller, Dob, FrictionFeedforward, FriedlandPark, Measurement, ModelBased,
    ModelBasedParams, Pid, Setpoint,
};
use frictionlab_core::friction::{BlockMode, Direction};
use frictionlab_core::stribeck::{ExponentialStribeck, StribeckCurve};
use frictionlab_sim::sensing::{Actuator, Sensor};
use frictionlab_sim::{
    paper_friction, Actuation, Integrator, LoopOptions, Plant, PlantState, Sensing, Stepper, SwitchHandling,
    VelocityEstimate,
};

#[path = "../tests/common/workloads.rs"]
mod workloads;

fn pieces(c: &mut Criterion) {
    let s = ExponentialStribeck::paper();
    c.bench_function("stribeck_exponential_eval", |b| b.iter(|| s.eval(black_box(1.3e-3))));
    let g = paper_friction();
    let forces = [0.05, 0.04, -0.02, 0.01];
    let modes = [
        BlockMode::Stick,
        BlockMode::Slip(Direction::Positive),
        BlockMode::Stick,
        BlockMode::Slip(Direction::Positive),
    ];
    let mut out = [0.0; 4];
    c.bench_function("gms4_force_rates_mixed", |b| {
        b.iter(|| g.force_rates(black_box(1.3e-3), black_box(&forces), &modes, &mut out))
    });
    let pid = Pid::paper_pid();
    let mut ps = pid.initial_state();
    let m = Measurement {
        t_s: 0.1,
        x_m: 1e-6,
        v_m_per_s: 1e-3,
    };
    let r = Setpoint {
        x_m: 2e-6,
        v_m_per_s: 1.1e-3,
        a_m_per_s2: 0.01,
    };
    let mut terms = [0.0; 4];
    c.bench_function("controller_step_pid", |b| {
        b.iter(|| pid.step(&mut ps, black_box(&m), black_box(&r), 1e-4, &mut terms))
    });
    // the disturbance observer on the same sample stream as the adaptive step (below), both orders
    for order in [1u8, 2] {
        let dob = Dob::new(4e4, 200.0, 1.0, 3000.0, order).unwrap();
        let samples = workloads::sine_samples(20_000);
        let mut ds = dob.initial_state();
        let mut k = 0usize;
        c.bench_function(&format!("controller_step_dob_order{order}"), |b| {
            b.iter(|| {
                if k == samples.len() {
                    k = 0;
                }
                let (m, r) = &samples[k];
                k += 1;
                dob.step(&mut ds, black_box(m), black_box(r), 1e-4, &mut terms)
            })
        });
    }
    // the friction feed-forward (the paper's curve: an exp and a powf per step) on the same stream
    let ff = FrictionFeedforward::new(4e4, 200.0, 1.0, ExponentialStribeck::paper(), 0.0, 1e-5).unwrap();
    let ff_samples = workloads::sine_samples(20_000);
    let mut k = 0usize;
    c.bench_function("controller_step_feedforward", |b| {
        b.iter(|| {
            if k == ff_samples.len() {
                k = 0;
            }
            let (m, r) = &ff_samples[k];
            k += 1;
            ff.step(&mut (), black_box(m), black_box(r), 1e-4, &mut terms)
        })
    });
    // the Friedland-Park observer on the same stream
    let fp = FriedlandPark::new(4e4, 200.0, 1.0, 1000.0, 1e-5, 0.0).unwrap();
    let mut fs = fp.initial_state();
    let mut k = 0usize;
    c.bench_function("controller_step_friedland_park", |b| {
        b.iter(|| {
            if k == ff_samples.len() {
                k = 0;
            }
            let (m, r) = &ff_samples[k];
            k += 1;
            fp.step(&mut fs, black_box(m), black_box(r), 1e-4, &mut terms)
        })
    });
    // The adaptive step on a realistic sample stream: a 0.5 Hz, 1 mm sine with reversals (so blocks
    // stick, break away and re-stick), the setpoint 1 µm ahead; the estimates restart every 2 s so they
    // stay in the range a run sees.
    let ad = workloads::adaptive();
    let samples = workloads::sine_samples(20_000);
    let mut st = ad.initial_state();
    let mut k = 0usize;
    c.bench_function("controller_step_adaptive_n4_N4", |b| {
        b.iter(|| {
            if k == samples.len() {
                k = 0;
                st = ad.initial_state();
            }
            let (m, r) = &samples[k];
            k += 1;
            ad.step(&mut st, black_box(m), black_box(r), 1e-4, &mut terms)
        })
    });
    // the model-based compensator and the adaptive model-based one (learning, its observer, a sample
    // of delay) over the paper's GMS-4, on the same stream (the latter restarted every 2 s)
    let mb = ModelBased::new(paper_friction(), ModelBasedParams::paper()).unwrap();
    let mut sm = mb.initial_state();
    let mut k = 0usize;
    c.bench_function("controller_step_model_based_gms4", |b| {
        b.iter(|| {
            if k == samples.len() {
                k = 0;
            }
            let (m, r) = &samples[k];
            k += 1;
            mb.step(&mut sm, black_box(m), black_box(r), 1e-4, &mut terms)
        })
    });
    let am = AdaptiveModel::new(
        paper_friction(),
        AdaptiveModelParams {
            delay_samples: 1,
            observer_rad_per_s: 3750.0,
            ..AdaptiveModelParams::paper()
        },
    )
    .unwrap();
    let mut sa = am.initial_state();
    let mut terms8 = [0.0; 8];
    let mut k = 0usize;
    c.bench_function("controller_step_adaptive_model_gms4", |b| {
        b.iter(|| {
            if k == samples.len() {
                k = 0;
                sa = am.initial_state();
            }
            let (m, r) = &samples[k];
            k += 1;
            am.step(&mut sa, black_box(m), black_box(r), 1e-4, &mut terms8)
        })
    });
}

/// One simulated second of the PD step of issue "performance": 1 mm step, PD (49), GMS-4 plant.
fn pd_second(c: &mut Criterion) {
    let plant = Plant::paper();
    let mut group = c.benchmark_group("pd_step_1mm_one_simulated_second");
    group.sample_size(20);
    for &dt in &[1e-5, 5e-5, 1e-4] {
        group.throughput(Throughput::Elements((1.0 / dt) as u64));
        group.bench_with_input(BenchmarkId::from_parameter(dt), &dt, |b, &dt| {
            let (pd, r) = (Pid::paper_pd(), workloads::step_1mm());
            b.iter(|| workloads::closed_loop(&plant, &pd, &r, dt, 1.0))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("adaptive_triangle_one_simulated_second");
    group.sample_size(20);
    let ad = workloads::adaptive();
    let r = workloads::triangle(1.0);
    group.throughput(Throughput::Elements(10_000));
    group.bench_function("ts_1e-4", |b| {
        b.iter(|| workloads::closed_loop(&plant, &ad, &r, 1e-4, 1.0))
    });
    group.bench_function("ts_1e-4_evaluating_s", |b| {
        b.iter(|| workloads::closed_loop_with(&plant, &ad, &r, 1e-4, 1e-4, 1.0, false))
    });
    group.throughput(Throughput::Elements(100_000));
    group.bench_function("ts_1e-4_dt_1e-5", |b| {
        b.iter(|| workloads::closed_loop_with(&plant, &ad, &r, 1e-4, 1e-5, 1.0, true))
    });
    group.finish();
    // the loop's cost with a drive's sensing and actuation on: PID on the triangle, 10 kHz, one plant
    // step per sample, ideal against a 10 nm encoder with 2 nm noise, a filtered difference, one sample
    // of delay, a quantised and saturated output
    let mut group = c.benchmark_group("pid_triangle_one_simulated_second");
    group.sample_size(20);
    group.throughput(Throughput::Elements(10_000));
    let pid = Pid::paper_pid();
    for (name, sensing, actuation) in [
        ("ideal", Sensing::ideal(), Actuation::ideal()),
        (
            "encoder_noise_filtered_delay_saturation",
            Sensing {
                encoder_resolution_m: 1e-8,
                position_noise_m: 2e-9,
                velocity: VelocityEstimate::Filtered { cutoff_hz: 1000.0 },
                seed: 1,
            },
            Actuation {
                delay_samples: 1,
                u_max_n: 5.0,
                force_resolution_n: 1e-4,
            },
        ),
    ] {
        let opts = LoopOptions {
            dt_s: 1e-4,
            record_every: 1000,
            sensing,
            actuation,
            ..LoopOptions::new(1.0)
        };
        group.bench_function(name, |b| {
            b.iter(|| workloads::from_rest(&plant, &pid, &r, &opts).unwrap())
        });
    }
    group.finish();
    // the chain alone, per sample
    let sensing = Sensing {
        encoder_resolution_m: 1e-8,
        position_noise_m: 2e-9,
        velocity: VelocityEstimate::Filtered { cutoff_hz: 1000.0 },
        seed: 1,
    };
    let mut sensor = Sensor::new(sensing, 1e-4).unwrap();
    let mut actuator = Actuator::new(Actuation {
        delay_samples: 1,
        u_max_n: 5.0,
        force_resolution_n: 1e-4,
    })
    .unwrap();
    let mut t = 0.0;
    c.bench_function("sensing_and_actuation_per_sample", |b| {
        b.iter(|| {
            t += 1e-4;
            let m = sensor.measure(t, black_box(1.234e-4), black_box(2e-3));
            actuator.apply(black_box(m.x_m + m.v_m_per_s))
        })
    });
    let mut integ = Integrator::new(4, 1e-4, SwitchHandling::Locate).unwrap();
    c.bench_function("plant_step_sticking_1e-4", |b| {
        let mut st = PlantState::at_rest(4);
        let mut t = 0.0;
        b.iter(|| {
            integ.advance(&plant, &mut st, t, t + 1e-4, &mut |_, _, _| 0.1).unwrap();
            t += 1e-4;
        })
    });
}

/// The elasto-plastic model at breakaway deflections up to 0.99 F_C/σ₀, where its blend is narrow
/// and steep: prescribed motion (the 30-reversal motion of `tests/test_elasto_plastic.py`, per sample
/// of 1e-4 s) and a 1 kg body under a held force profile (per 1e-4 s grid step).
fn elasto_plastic_breakaway(c: &mut Criterion) {
    use frictionlab_core::friction::ElastoPlastic;
    use frictionlab_sim::{motion::run_motion, run_zoh, RunOptions};
    let curve = ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap();
    let n = 5001;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-4).collect();
    let x: Vec<f64> = t
        .iter()
        .map(|&t| {
            let tau = if t < 0.4 {
                t
            } else if t < 0.43 {
                0.4
            } else {
                t - 0.03
            };
            let w = 2.0 * std::f64::consts::PI;
            2e-3 * (w * 3.0 * tau).sin() + 3e-6 * (w * 30.0 * tau).sin() + 1e-5 * tau
        })
        .collect();
    let tk: Vec<f64> = (0..501).map(|k| k as f64 * 1e-3).collect();
    let uk: Vec<f64> = tk
        .iter()
        .map(|&t| {
            let w = 2.0 * std::f64::consts::PI;
            2.5 * (w * 6.0 * (t + 0.01)).sin() + 1.2 * (w * 45.0 * t).sin()
        })
        .collect();
    let mut motion = c.benchmark_group("elasto_plastic_motion_per_sample");
    motion.throughput(Throughput::Elements(n as u64 - 1));
    for frac in [0.5, 0.9, 0.99] {
        let m = ElastoPlastic::new(1e5, 1e5f64.sqrt(), 0.4, frac * 1e-5, curve).unwrap();
        motion.bench_with_input(BenchmarkId::new("z_ba_over_zmax", frac), &m, |b, m| {
            b.iter(|| run_motion(m, &t, &x, None).unwrap())
        });
    }
    motion.finish();
    let mut pushes = c.benchmark_group("elasto_plastic_simulate_per_grid_step");
    pushes.throughput(Throughput::Elements(5000));
    for frac in [0.5, 0.9, 0.99] {
        let plant = Plant::new(
            1.0,
            ElastoPlastic::new(1e5, 1e5f64.sqrt(), 0.4, frac * 1e-5, curve).unwrap(),
        )
        .unwrap();
        pushes.bench_with_input(BenchmarkId::new("z_ba_over_zmax", frac), &plant, |b, p| {
            b.iter(|| run_zoh(p, p.rest_state(), &tk, &uk, &RunOptions::default()).unwrap())
        });
    }
    pushes.finish();
}

/// One evaluation of a position map: a periodic table (any K: four values a point) against a harmonic
/// series (one sine and one cosine, then the recurrence, n steps).
fn position_maps(c: &mut Criterion) {
    use frictionlab_core::friction::{MapKind, Terms};
    let table: Vec<f64> = (0..8192).map(|j| (j as f64 * 0.37).sin()).collect();
    let series: Vec<f64> = (0..88).map(|k| 1.0 / (k + 1) as f64).collect();
    for (name, kind, values) in [
        ("position_map_table_k8192", MapKind::Table, &table[..]),
        ("position_map_series_n44", MapKind::Harmonics, &series[..]),
        ("position_map_series_n3", MapKind::Harmonics, &series[..6]),
    ] {
        let t = Terms::none().with_map_values(kind, values);
        let mut x = 0.0f64;
        c.bench_function(name, |b| {
            b.iter(|| {
                x += 1.3e-4;
                t.map(black_box(x))
            })
        });
    }
}

/// A servo's replay of a 6 s log at BAM's 5 ms (1,201 entries), the firmware's loop closed on the simulated
/// angle: BAM's M6 (every friction term) under a goal that swings the pendulum and stops it.
fn servo_replay(c: &mut Criterion) {
    use frictionlab_core::servo::{Firmware, Integration, Load, Servo};
    use frictionlab_sim::servo::{replay_servo_into, ReplayOptions, ServoLogInputs};
    let servo = Servo::from_values([
        0.366, 2.81, 0.00181, 0.0271, 0.00477, 0.00468, 2.89, 8.68, 0.00536, 0.267, 8.5e-6, 1.07e-5, 0.0808, 0.00997,
        0.0049,
    ])
    .unwrap();
    let fw = Firmware::new(4096.0 / (2.0 * std::f64::consts::PI) / (256.0 * 885.0), 1.0, 1.75).unwrap();
    let load = Load::pendulum(0.49, 0.1, 0.0).unwrap();
    let n = 1201;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.005).collect();
    let goal: Vec<f64> = t.iter().map(|t| 1.5 * (1.3 * t).sin() * (0.4 * t).sin()).collect();
    let enable: Vec<bool> = t.iter().map(|t| *t < 4.0).collect();
    let vin = vec![7.4; n];
    let log = ServoLogInputs {
        t_s: &t,
        goal_rad: &goal,
        torque_enable: &enable,
        vin_v: &vin,
        external_nm: &[],
        kp: 400.0,
        q0_rad: 0.0,
        omega0_rad_s: 0.0,
    };
    let opts = ReplayOptions {
        integration: Integration::SemiImplicit,
        substeps: 1,
    };
    let (mut q, mut w) = (vec![0.0; n], vec![0.0; n]);
    c.bench_function("servo_replay_6s_log", |b| {
        b.iter(|| replay_servo_into(&servo, &fw, &load, opts, black_box(&log), &mut q, &mut w).unwrap())
    });
    // a LuGre model beside the budget (its levels the budget's), at the three substeps its coupling needs
    use frictionlab_core::friction::LuGre;
    use frictionlab_sim::servo::{replay_servo_with_model_into, ModelFriction};
    let mut v = *servo.values();
    let curve = ExponentialStribeck::new(v[4], v[4] + v[5], v[6], v[7]).unwrap();
    let lugre = LuGre::new(300.0, 0.001, v[8], curve).unwrap();
    (v[4], v[5], v[8]) = (0.0, 0.0, 0.0);
    let beside = Servo::from_values(v).unwrap();
    let friction = ModelFriction {
        model: &lugre,
        initial_states: None,
        max_rate_times_step: 0.1,
    };
    let opts = ReplayOptions { substeps: 3, ..opts };
    c.bench_function("servo_replay_6s_log_lugre_beside", |b| {
        b.iter(|| {
            replay_servo_with_model_into(&beside, &fw, &load, opts, &friction, black_box(&log), &mut q, &mut w).unwrap()
        })
    });
}

criterion_group!(
    benches,
    pieces,
    pd_second,
    elasto_plastic_breakaway,
    position_maps,
    servo_replay
);
criterion_main!(benches);
