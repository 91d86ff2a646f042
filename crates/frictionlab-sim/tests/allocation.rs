//! The controllers' `step` allocates nothing: a counting global allocator over many samples.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use frictionlab_core::control::{AdaptiveGms, AdaptiveGmsParams, Controller, Measurement, Pid, Setpoint};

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
    AdaptiveGms::new(AdaptiveGmsParams::paper_diagonal()).expect("valid parameters")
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
