//! The controllers' `step` allocates nothing: a counting global allocator over many samples.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use frictionlab_core::control::{Controller, Pid};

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

#[path = "common/workloads.rs"]
mod workloads;

#[test]
fn controller_steps_do_not_allocate() {
    let ad = workloads::adaptive();
    let pid = Pid::paper_pid();
    let (mut sa, mut sp) = (ad.initial_state(), pid.initial_state());
    let mut terms = [0.0; 4];
    let samples = workloads::sine_samples(20_000);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut acc = 0.0;
    for (m, r) in &samples {
        acc += ad.step(&mut sa, m, r, 1e-4, &mut terms);
        acc += pid.step(&mut sp, m, r, 1e-4, &mut terms);
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}
