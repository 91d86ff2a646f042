//! `fl_model_based_init_model_terms`: the terms around any model, the position map read from the
//! caller's storage (a series or a table of any length), and each misuse a named status.
use core::ffi::c_void;

use frictionlab_ffi::*;

fn memory(size: usize) -> Vec<u128> {
    vec![0; size / 16 + 1]
}

/// A static model (registry index of "static") with the paper's curve and some viscous friction.
fn static_model() -> FlModelBasedModelParams {
    let kind = (0..)
        .find(|&k| {
            let p = fl_model_kind_name(k);
            assert!(!p.is_null());
            unsafe { core::ffi::CStr::from_ptr(p) }.to_bytes() == b"static"
        })
        .unwrap();
    let mut values = [f64::NAN; FL_MODEL_VALUES];
    // the viscous level, then the exponential curve's F_C, F_S, V_S, shape
    values[..5].copy_from_slice(&[0.4, 1.0, 1.5, 1e-3, 2.0]);
    FlModelBasedModelParams {
        mass_kg: 1.0,
        kappa: 200.0,
        ki_n_per_m_s: 0.0,
        follow: 2,
        model: FlModel {
            kind,
            elements: 1,
            values,
        },
    }
}

fn terms(kind: u32) -> FlTerms {
    FlTerms {
        offset_n: 0.1,
        viscous_asymmetry_n_s_per_m: 0.0,
        map_period_m: 1e-3,
        map_kind: kind,
        drift_amplitude: 0.0,
        drift_time_constant_s: 0.0,
        drift_rate_per_s: 0.0,
    }
}

static TABLE: [f64; 5] = [0.2, -0.1, 0.0, 0.3, -0.4];
static SERIES: [f64; 4] = [0.2, 0.0, 0.0, -0.1];

#[test]
fn the_map_in_the_callers_storage_changes_the_command_and_misuse_is_named() {
    let n = fl_model_based_size();
    // the firmware's instance memory is 8 KiB: the terms' variants must fit it
    assert!(n <= 8192, "{n} bytes");
    let p = static_model();
    let step = |mem: *mut c_void| unsafe {
        let m = FlMeasurement {
            t_s: 0.0,
            x_m: 2.5e-4,
            v_m_per_s: 1e-3,
        };
        let r = FlSetpoint {
            x_m: 2.5e-4,
            v_m_per_s: 1e-3,
            a_m_per_s2: 0.0,
        };
        let mut u = 0.0;
        assert_eq!(fl_model_based_step_checked(mem, &m, &r, &mut u), 0);
        u
    };
    let mut plain = memory(n);
    let mut with = memory(n);
    let (a, b) = (plain.as_mut_ptr() as *mut c_void, with.as_mut_ptr() as *mut c_void);
    unsafe {
        assert_eq!(fl_model_based_init_model(a, n, &p, 1e-4), 0);
        assert_eq!(
            fl_model_based_init_model_terms(b, n, &p, &terms(1), TABLE.as_ptr(), TABLE.len(), 1e-4),
            0
        );
    }
    let (u0, u1) = (step(a), step(b));
    // the map is read where the loop starts (2.5e-4 m, a quarter period), not at 0: s = 0.25 of the way from the table's 2nd point to its 3rd: the offset plus
    // the periodic Catmull-Rom cubic there
    let s = 0.25f64;
    let w = [
        0.5 * (-s + 2.0 * s * s - s * s * s),
        0.5 * (2.0 - 5.0 * s * s + 3.0 * s * s * s),
        0.5 * (s + 4.0 * s * s - 3.0 * s * s * s),
        0.5 * (s * s * s - s * s),
    ];
    let map = w[0] * TABLE[0] + w[1] * TABLE[1] + w[2] * TABLE[2] + w[3] * TABLE[3];
    // (the model is read half a sample along the desired motion: 50 nm on, a slope of ~500 N/m)
    assert!((u1 - u0 - (0.1 + map)).abs() < 1e-4, "{u0} {u1} {map}");
    // null terms: the model alone
    let mut none = memory(n);
    let c = none.as_mut_ptr() as *mut c_void;
    unsafe {
        assert_eq!(
            fl_model_based_init_model_terms(c, n, &p, core::ptr::null(), core::ptr::null(), 0, 1e-4),
            0
        );
    }
    assert_eq!(step(c).to_bits(), u0.to_bits());
    let bad = |t: FlTerms, values: *const f64, len: usize| unsafe {
        let mut m = memory(n);
        fl_model_based_init_model_terms(m.as_mut_ptr() as *mut c_void, n, &p, &t, values, len, 1e-4)
    };
    let invalid = FlStatus::InvalidParameter as i32;
    assert_eq!(bad(terms(0), SERIES.as_ptr(), 4), 0);
    assert_eq!(bad(terms(0), SERIES.as_ptr(), 3), invalid, "a series' odd count");
    assert_eq!(bad(terms(1), TABLE.as_ptr(), 2), invalid, "a table of 2 points");
    assert_eq!(bad(terms(2), TABLE.as_ptr(), 5), invalid, "an unknown map kind");
    assert_eq!(
        bad(terms(1), core::ptr::null(), 5),
        FlStatus::NullPointer as i32,
        "values missing"
    );
    let mut t = terms(1);
    t.map_period_m = 0.0;
    assert_eq!(bad(t, TABLE.as_ptr(), 5), invalid, "a period of 0");
    t.map_period_m = f64::INFINITY;
    assert_eq!(bad(t, TABLE.as_ptr(), 5), invalid, "an infinite period");
    let nan = [f64::NAN; 3];
    assert_eq!(bad(terms(1), nan.as_ptr(), 3), invalid, "a NaN in the table");
}
