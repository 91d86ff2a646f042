use super::*;
use crate::control::{ModelBased, ModelBasedParams};
use crate::friction::Gms;
use crate::stribeck::ExponentialStribeck;

fn gms() -> Gms<[f64; 2], ExponentialStribeck> {
    Gms::new([1e4, 5e3], [0.6, 0.4], 24.0, ExponentialStribeck::paper()).unwrap()
}

fn ramp(t: f64) -> Setpoint {
    Setpoint {
        x_m: 1e-3 * t * t,
        v_m_per_s: 2e-3 * t,
        a_m_per_s2: 2e-3,
    }
}

/// Without delay, learning or observer, the compensator is the model-based one driven by the
/// desired motion, bit for bit.
#[test]
fn without_learning_it_is_the_model_based_compensator() {
    let p = AdaptiveModelParams {
        excitation_m_per_s: 1e9,
        ..AdaptiveModelParams::paper()
    };
    let c = AdaptiveModel::new(gms(), p).unwrap();
    let mb = ModelBased::new(gms(), ModelBasedParams::paper()).unwrap();
    let (mut s, mut sm) = (c.initial_state(), mb.initial_state());
    let (mut t1, mut t2) = ([0.0; 8], [0.0; 3]);
    let dt = 1e-4;
    for k in 0..5000 {
        let t = k as f64 * dt;
        let r = ramp(t);
        let m = Measurement {
            t_s: t,
            x_m: r.x_m + 1e-9 * (k as f64).sin(),
            v_m_per_s: r.v_m_per_s,
        };
        let u = c.step(&mut s, &m, &r, dt, &mut t1);
        let um = mb.step(&mut sm, &m, &r, dt, &mut t2);
        assert_eq!(u.to_bits(), um.to_bits(), "sample {k}");
    }
    assert_eq!(s.estimates()[..4], [1.0, 1.0, 1.0, 0.0]);
}

/// On a mass whose force is the regression's identity (a known plant stepped exactly under the
/// zero-order hold), the estimates converge to the plant's mass, levels and offset.
#[test]
fn the_estimates_converge_on_an_exact_plant() {
    let (mass, lp, lm, f0) = (1.3, 0.8, 1.1, 0.05);
    let p = AdaptiveModelParams {
        delay_samples: 2,
        ..AdaptiveModelParams::paper()
    };
    let c = AdaptiveModel::new(gms(), p).unwrap();
    let model = gms();
    let mut s = c.initial_state();
    let (mut z, mut modes) = ([0.0; 2], [model.rest_mode(); 2]);
    let dt = 1e-4;
    // the plant: friction F(v̄) of the same model along the *desired* motion, scaled and offset,
    // and a mass stepped exactly over each slot under its constant net force
    let (mut x, mut v) = (0.0, 0.0);
    let mut queue = [0.0; 3];
    let mut terms = [0.0; 8];
    for k in 0..200_000 {
        let t = k as f64 * dt;
        let r = Setpoint {
            x_m: 1e-3 * (3.0 * t).sin() + 2e-4 * (11.0 * t).sin(),
            v_m_per_s: 3e-3 * (3.0 * t).cos() + 2.2e-3 * (11.0 * t).cos(),
            a_m_per_s2: -9e-3 * (3.0 * t).sin() - 2.42e-2 * (11.0 * t).sin(),
        };
        let meas = Measurement {
            t_s: t,
            x_m: x,
            v_m_per_s: v,
        };
        let u = c.step(&mut s, &meas, &r, dt, &mut terms);
        // delay of two samples
        let applied = queue[0];
        queue = [queue[1], queue[2], u];
        let _ = applied;
        let ua = queue[0];
        // the friction of this slot: the model advanced along the desired motion of the slot
        let vb = r.v_m_per_s + 0.5 * r.a_m_per_s2 * dt;
        model.advance_at_constant_velocity(vb, 0.5 * dt, &mut z, &mut modes, |_, _| {});
        let f = model.friction(vb, &z);
        model.advance_at_constant_velocity(vb, 0.5 * dt, &mut z, &mut modes, |_, _| {});
        let fr = if f > 0.0 { lp * f } else { lm * f } + f0;
        let acc = (ua - fr) / mass;
        x += v * dt + 0.5 * acc * dt * dt;
        v += acc * dt;
    }
    let e = s.estimates();
    for (i, truth) in [mass, lp, lm, f0].into_iter().enumerate() {
        assert!(
            (e[i] - truth).abs() < 0.02 * truth.abs().max(0.1),
            "{}: {} vs {truth}",
            ESTIMATE_NAMES[i],
            e[i]
        );
    }
}

#[test]
fn rejects_bad_rules_by_name() {
    let base = AdaptiveModelParams::paper();
    for (field, p) in [
        (
            "forgetting",
            AdaptiveModelParams {
                forgetting: 0.0,
                ..base
            },
        ),
        (
            "forgetting",
            AdaptiveModelParams {
                forgetting: 1.5,
                ..base
            },
        ),
        ("gain", AdaptiveModelParams { gain: 0.0, ..base }),
        ("mass_kg", AdaptiveModelParams { mass_kg: -1.0, ..base }),
        (
            "delay_samples",
            AdaptiveModelParams {
                delay_samples: 9,
                ..base
            },
        ),
        (
            "mass_bounds_kg",
            AdaptiveModelParams {
                mass_bounds_kg: [2.0, 3.0],
                ..base
            },
        ),
        (
            "level_bounds",
            AdaptiveModelParams {
                level_bounds: [-0.1, 2.0],
                ..base
            },
        ),
        (
            "observer_rad_per_s",
            AdaptiveModelParams {
                observer_rad_per_s: f64::NAN,
                ..base
            },
        ),
        (
            "map_period_m",
            AdaptiveModelParams {
                map_harmonics: 1,
                map_max_n: 0.1,
                ..base
            },
        ),
        ("u_max_n", AdaptiveModelParams { u_max_n: 0.0, ..base }),
    ] {
        assert_eq!(AdaptiveModel::new(gms(), p).unwrap_err().field, field);
    }
    // a bandwidth beyond π/T: the step says so with NaN (the loop reports it)
    let c = AdaptiveModel::new(
        gms(),
        AdaptiveModelParams {
            observer_rad_per_s: 4e4,
            ..base
        },
    )
    .unwrap();
    let mut s = c.initial_state();
    let m = Measurement {
        t_s: 0.0,
        x_m: 0.0,
        v_m_per_s: 0.0,
    };
    assert!(c.step(&mut s, &m, &Setpoint::default(), 1e-4, &mut [0.0; 8]).is_nan());
    assert!(!c.discretisable(1e-4));
}

/// The single-precision law against the double one, each in its own closed loop (a 1.3 kg mass with
/// 0.8 of the model's friction, one sample of delay, the observer on, 3 s of a sine): the tracking
/// errors' RMS over the last second within 1.2e-10 m of each other (twice the `f32` position's
/// resolution near 1 mm; measured 9.6e-11 and 1.6e-10 m), and the estimates within 5 %. (Step for
/// step on the same measurements the forces differ by up to 0.035 N: an `f32` position near 1 mm
/// carries 6e-11 m of rounding, which the second difference turns into about 0.01 m/s², as much as a
/// slow motion's acceleration; the loop's error, what matters, does not feel it.)
#[test]
fn the_single_precision_law_follows_the_double_one() {
    use crate::control::single::{ControllerF32, MeasurementF32, SetpointF32};
    let model = Gms::new([1e4, 7e3, 5e3, 3e3], [0.25; 4], 24.0, ExponentialStribeck::paper()).unwrap();
    let p = AdaptiveModelParams {
        delay_samples: 1,
        observer_rad_per_s: 3750.0,
        ..AdaptiveModelParams::paper()
    };
    let dt = 1e-4;
    let c = AdaptiveModel::new(model.clone(), p).unwrap();
    let c32 = AdaptiveModelF32::new(&model, p, dt).unwrap();
    let mut results = [(0.0, [0.0; 4]); 2];
    for (which, out) in results.iter_mut().enumerate() {
        let (mut s, mut s32) = (c.initial_state(), c32.initial_state());
        let (mut z, mut modes) = ([0.0; 4], [model.rest_mode(); 4]);
        let (mut x, mut v) = (0.0, 0.0);
        let mut queue = [0.0; 2];
        let (mut t64, mut t32) = ([0.0; 8], [0.0f32; 8]);
        let mut sq = 0.0;
        for k in 0..30_000u32 {
            let t = k as f64 * dt;
            let r = Setpoint {
                x_m: 1e-3 * (3.0 * t).sin(),
                v_m_per_s: 3e-3 * (3.0 * t).cos(),
                a_m_per_s2: -9e-3 * (3.0 * t).sin(),
            };
            let u = if which == 0 {
                c.step(
                    &mut s,
                    &Measurement {
                        t_s: t,
                        x_m: x,
                        v_m_per_s: v,
                    },
                    &r,
                    dt,
                    &mut t64,
                )
            } else {
                let m32 = MeasurementF32 {
                    sample: k,
                    x_m: x as f32,
                    v_m_per_s: v as f32,
                };
                let r32 = SetpointF32 {
                    x_m: r.x_m as f32,
                    v_m_per_s: r.v_m_per_s as f32,
                    a_m_per_s2: r.a_m_per_s2 as f32,
                };
                c32.step_f32(&mut s32, &m32, &r32, dt as f32, &mut t32) as f64
            };
            if k >= 20_000 {
                sq += (r.x_m - x) * (r.x_m - x);
            }
            queue = [queue[1], u];
            model.advance_at_constant_velocity(v, dt, &mut z, &mut modes, |_, _| {});
            let f = 0.8 * model.friction(v, &z);
            let a = (queue[0] - f) / 1.3;
            x += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
        }
        let est = if which == 0 {
            [s.estimates()[0], s.estimates()[1], s.estimates()[2], s.estimates()[3]]
        } else {
            s32.theta.map(|v| v as f64)
        };
        *out = ((sq / 10_000.0f64).sqrt(), est);
    }
    let ((e64, th64), (e32, th32)) = (results[0], results[1]);
    // the f32 position's own resolution near 1 mm is 6e-11 m: the loops' errors agree to twice that
    assert!(
        e64 > 0.0 && (e32 - e64).abs() < 1.2e-10,
        "RMS error f64 {e64:e}, f32 {e32:e}"
    );
    for i in 0..3 {
        assert!(
            (th64[i] - th32[i]).abs() < 0.05 * th64[i].abs(),
            "{}: {} vs {}",
            ESTIMATE_NAMES[i],
            th64[i],
            th32[i]
        );
    }
    assert!((th64[3] - th32[3]).abs() < 0.01, "offset: {} vs {}", th64[3], th32[3]);
}
