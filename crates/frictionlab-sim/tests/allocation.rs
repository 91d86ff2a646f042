//! The controllers' `step` allocates nothing: a counting global allocator over many samples.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use frictionlab_core::control::{
    AdaptiveGms, AdaptiveGmsParams, Controller, Measurement, Pid, Setpoint, StickRegressor, MAX_BLOCKS, MAX_ORDER,
};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn adaptive() -> AdaptiveGms {
    let mut gamma_slip = [[0.0; MAX_ORDER]; MAX_ORDER];
    for (j, row) in gamma_slip.iter_mut().enumerate().take(4) {
        row[j] = 1e3 / 5.3e-3f64.powi(2 * j as i32);
    }
    let mut k0 = [0.0; MAX_BLOCKS];
    k0[..4].copy_from_slice(&[1.5e4, 1.05e4, 0.75e4, 0.45e4]);
    let mut b0 = [0.0; MAX_ORDER];
    b0[0] = 0.3;
    AdaptiveGms::new(AdaptiveGmsParams {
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
    .expect("valid parameters")
}

#[test]
fn controller_steps_do_not_allocate() {
    let ad = adaptive();
    let pid = Pid::paper_pid();
    let (mut sa, mut sp) = (ad.initial_state(), pid.initial_state());
    let mut terms = [0.0; 4];
    let w = std::f64::consts::PI;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut acc = 0.0;
    for k in 0..20_000 {
        let t = k as f64 * 1e-4;
        let m = Measurement {
            t_s: t,
            x_m: 1e-3 * (w * t).sin(),
            v_m_per_s: 1e-3 * w * (w * t).cos(),
            true_friction_n: f64::NAN,
        };
        let r = Setpoint {
            x_m: m.x_m + 1e-6,
            v_m_per_s: m.v_m_per_s,
            a_m_per_s2: 0.0,
        };
        acc += ad.step(&mut sa, &m, &r, 1e-4, &mut terms);
        acc += pid.step(&mut sp, &m, &r, 1e-4, &mut terms);
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}
