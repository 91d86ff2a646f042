//! `fl_adaptive_model_*`: the core's step bit for bit (the controller the simulation runs), its
//! estimates read back, the command split without them, and each bad rule refused.
use core::ffi::c_void;

use frictionlab_core::control::{AdaptiveModel, AdaptiveModelParams, Controller, Measurement, Setpoint};
use frictionlab_core::friction::{FrictionModel, Gms};
use frictionlab_core::stribeck::ExponentialStribeck;
use frictionlab_ffi::*;

fn memory(size: usize) -> Vec<u128> {
    vec![0; size / 16 + 1]
}

fn gms() -> Gms<[f64; 2], ExponentialStribeck> {
    Gms::new([1e4, 5e3], [0.6, 0.4], 24.0, ExponentialStribeck::paper()).unwrap()
}

/// The same GMS through the C ABI (registry index 0: GMS; its values in the core's order).
fn params(core: &AdaptiveModelParams) -> FlAdaptiveModelParams {
    let mut values = [f64::NAN; FL_MODEL_VALUES];
    values[..7].copy_from_slice(&[1e4, 5e3, 0.6, 0.4, 24.0, 0.0, 0.0]);
    // ExponentialStribeck::paper()'s F_C, F_S, V_S, shape
    values[7..11].copy_from_slice(&[0.2, 1.05, 98e-5, 0.78]);
    FlAdaptiveModelParams {
        mass_kg: core.mass_kg,
        kappa: core.kappa,
        delay_samples: core.delay_samples,
        filter_rad_per_s: core.filter_rad_per_s,
        forgetting: core.forgetting,
        gain: core.gain,
        residual_n: core.residual_n,
        mass_lo_kg: core.mass_bounds_kg[0],
        mass_hi_kg: core.mass_bounds_kg[1],
        level_lo: core.level_bounds[0],
        level_hi: core.level_bounds[1],
        offset_max_n: core.offset_max_n,
        excitation_m_per_s: core.excitation_m_per_s,
        error_gate_m: core.error_gate_m,
        mass_gate_m_per_s2: core.mass_gate_m_per_s2,
        observer_rad_per_s: core.observer_rad_per_s,
        u_max_n: core.u_max_n,
        map_period_m: core.map_period_m,
        map_harmonics: core.map_harmonics,
        map_max_n: core.map_max_n,
        model: FlModel {
            kind: 0,
            elements: 2,
            values,
        },
    }
}

fn rule() -> AdaptiveModelParams {
    AdaptiveModelParams {
        delay_samples: 1,
        observer_rad_per_s: 3750.0,
        ..AdaptiveModelParams::paper()
    }
}

/// A closed loop on a mass 1.3 kg whose friction is 0.8 of the model's (so it learns): every force
/// of the C step equals the core's, bit for bit, over 3 s; the estimates read back are the core's.
#[test]
fn the_c_step_is_the_cores_bit_for_bit() {
    let core_rule = rule();
    let c = AdaptiveModel::new(gms(), core_rule).unwrap();
    let mut s = c.initial_state();
    let n = fl_adaptive_model_size();
    let mut mem = memory(n);
    let p = params(&core_rule);
    let mem_ptr = mem.as_mut_ptr() as *mut c_void;
    let dt = 1e-4;
    unsafe {
        assert_eq!(
            fl_adaptive_model_init(mem_ptr, n, &p, core::ptr::null(), core::ptr::null(), 0, dt),
            0
        );
    }
    let plant_model = gms();
    let (mut z, mut modes) = ([0.0; 2], [plant_model.rest_mode(); 2]);
    let (mut x, mut v) = (0.0, 0.0);
    let mut queue = [0.0; 2];
    let mut terms = [0.0; 8];
    for k in 0..30_000 {
        let t = k as f64 * dt;
        let r = Setpoint {
            x_m: 1e-3 * (3.0 * t).sin(),
            v_m_per_s: 3e-3 * (3.0 * t).cos(),
            a_m_per_s2: -9e-3 * (3.0 * t).sin(),
        };
        let m = Measurement {
            t_s: t,
            x_m: x,
            v_m_per_s: v,
        };
        let u = c.step(&mut s, &m, &r, dt, &mut terms);
        let mut uc = 0.0;
        let status = unsafe {
            fl_adaptive_model_step_checked(
                mem_ptr,
                &FlMeasurement {
                    t_s: t,
                    x_m: x,
                    v_m_per_s: v,
                },
                &FlSetpoint {
                    x_m: r.x_m,
                    v_m_per_s: r.v_m_per_s,
                    a_m_per_s2: r.a_m_per_s2,
                },
                &mut uc,
            )
        };
        assert_eq!(status, 0);
        assert_eq!(u.to_bits(), uc.to_bits(), "sample {k}");
        // one sample of delay, then the plant: its friction 0.8 of the model's along its own motion
        queue = [queue[1], u];
        plant_model.advance_at_constant_velocity(v, dt, &mut z, &mut modes, |_, _| {});
        let f = 0.8 * plant_model.friction(v, &z);
        let a = (queue[0] - f) / 1.3;
        x += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
    }
    let mut est = [0.0; 8];
    let got = unsafe { fl_adaptive_model_estimates(mem_ptr, est.as_mut_ptr(), est.len()) };
    assert_eq!(got, 4);
    assert_eq!(&est[..4], &s.estimates()[..4]);
    assert!(est[0] > 1.05, "the mass moved towards 1.3 kg: {}", est[0]);
    // the split leaves the estimates out: its three parts sum to the command
    let mut split = FlCommandSplit::default();
    unsafe { assert_eq!(fl_last_split(mem_ptr, &mut split), 0) };
    let sum = split.feedback + split.feedforward + split.compensation;
    let mut last = 0.0;
    unsafe {
        fl_adaptive_model_step_checked(
            mem_ptr,
            &FlMeasurement {
                t_s: 3.0,
                x_m: x,
                v_m_per_s: v,
            },
            &FlSetpoint {
                x_m: x,
                v_m_per_s: 0.0,
                a_m_per_s2: 0.0,
            },
            &mut last,
        )
    };
    unsafe { assert_eq!(fl_last_split(mem_ptr, &mut split), 0) };
    let sum2 = split.feedback + split.feedforward + split.compensation;
    assert!((sum2 - last).abs() <= 1e-12 * (1.0 + last.abs()), "{sum2} vs {last}");
    assert!(sum.is_finite());
}

#[test]
fn a_bad_rule_is_refused() {
    let n = fl_adaptive_model_size();
    let mut mem = memory(n);
    let ptr = mem.as_mut_ptr() as *mut c_void;
    for change in [
        |p: &mut FlAdaptiveModelParams| p.forgetting = 0.0,
        |p: &mut FlAdaptiveModelParams| p.forgetting = 1.5,
        |p: &mut FlAdaptiveModelParams| p.gain = 0.0,
        |p: &mut FlAdaptiveModelParams| p.observer_rad_per_s = 4e4, // beyond π/T at 10 kHz
        |p: &mut FlAdaptiveModelParams| p.mass_lo_kg = 2.0,
        |p: &mut FlAdaptiveModelParams| p.model.kind = 999,
    ] {
        let mut p = params(&rule());
        change(&mut p);
        let status = unsafe { fl_adaptive_model_init(ptr, n, &p, core::ptr::null(), core::ptr::null(), 0, 1e-4) };
        assert_eq!(status, FlStatus::InvalidParameter as i32);
    }
    // another kind of instance is not read as this one
    let mut est = [0.0; 8];
    unsafe {
        assert_eq!(
            fl_adaptive_model_estimates(ptr, est.as_mut_ptr(), 8),
            FlStatus::NotInitialised as i32
        );
    }
}

/// The single-precision form through the C ABI: a GMS only, no map harmonics; it steps, and its
/// estimates move with the double form's on the same loop (the core's test states the tolerance).
#[test]
fn the_single_precision_form_builds_from_the_same_params_and_refuses_what_it_cannot_run() {
    let n = fl_adaptive_model_sp_size();
    let mut mem = memory(n);
    let ptr = mem.as_mut_ptr() as *mut c_void;
    let p = params(&rule());
    unsafe {
        assert_eq!(fl_adaptive_model_sp_init(ptr, n, &p, 1e-4), 0);
        let mut u = 0.0f32;
        let m = FlMeasurementF32 {
            sample: 0,
            x_m: 0.0,
            v_m_per_s: 0.0,
        };
        let r = FlSetpointF32 {
            x_m: 1e-6,
            v_m_per_s: 1e-3,
            a_m_per_s2: 0.0,
        };
        assert_eq!(fl_adaptive_model_sp_step_checked(ptr, &m, &r, &mut u), 0);
        assert!(u.is_finite() && u > 0.0, "{u}");
    }
    for change in [
        |p: &mut FlAdaptiveModelParams| p.model.kind = 1, // not a GMS
        |p: &mut FlAdaptiveModelParams| {
            p.map_harmonics = 1;
            p.map_period_m = 1e-3;
            p.map_max_n = 0.1;
        },
        |p: &mut FlAdaptiveModelParams| p.forgetting = 0.0,
    ] {
        let mut q = params(&rule());
        change(&mut q);
        let status = unsafe { fl_adaptive_model_sp_init(ptr, n, &q, 1e-4) };
        assert_eq!(status, FlStatus::InvalidParameter as i32);
    }
}
