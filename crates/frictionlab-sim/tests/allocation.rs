//! The controllers' `step` allocates nothing: a counting global allocator over many samples.
//!
//! The count is per thread: the test harness's own threads allocate while a test runs (a global
//! count once failed this test in a full `cargo test` run, with one allocation nobody here made).
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use frictionlab_core::control::{Controller, Pid};

struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(|a| a.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // try_with: the thread's counter may already be gone while it shuts down
        let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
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
    let before = allocations();
    let mut acc = 0.0;
    for (m, r) in &samples {
        acc += ad.step(&mut sa, m, r, 1e-4, &mut terms);
        acc += pid.step(&mut sp, m, r, 1e-4, &mut terms);
    }
    let after = allocations();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}
