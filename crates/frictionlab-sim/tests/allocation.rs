//! The controllers' `step` allocates nothing, and a run's memory is what it records: a counting
//! global allocator.
//!
//! The counts are per thread: the test harness's own threads allocate while a test runs (a global
//! count once failed this test in a full `cargo test` run, with one allocation nobody here made).
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use frictionlab_core::control::{
    AdaptiveModel, AdaptiveModelParams, Controller, DisturbanceObserver, Dob, FrictionDrive, FrictionFeedforward,
    FriedlandPark, Measurement, ModelBased, ModelBasedParams, Pid,
};
use frictionlab_sim::sensing::{Actuator, Sensor};
use frictionlab_sim::{
    run_closed_loop_into, run_function, Actuation, LoopColumns, LoopOptions, Plant, PlantState, Reference, RunOptions,
    Sensing, VelocityEstimate,
};

struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    // bytes live on this thread, and the most they have been since `reset_peak`
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(|a| a.get())
}

/// Starts a new peak from what is live now; returns that.
fn reset_peak() -> isize {
    let live = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(live));
    live
}

fn peak() -> isize {
    PEAK.with(|p| p.get())
}

fn track(bytes: isize) {
    // try_with: the thread's counters may already be gone while it shuts down
    let _ = LIVE.try_with(|l| {
        let live = l.get() + bytes;
        l.set(live);
        let _ = PEAK.try_with(|p| p.set(p.get().max(live)));
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
        track(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        track(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
        // old and new block are both live while the data moves
        track(new_size as isize);
        let out = unsafe { System.realloc(ptr, layout, new_size) };
        track(-(layout.size() as isize));
        out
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
    // the model-based compensator with the simulation's own GMS (its Vecs allocated here, once)
    let mb = ModelBased::new(
        frictionlab_sim::plant::paper_friction(),
        ModelBasedParams {
            drive: FrictionDrive::Both,
            ..ModelBasedParams::paper()
        },
    )
    .unwrap();
    let (mut sa, mut sp, mut sm) = (ad.initial_state(), pid.initial_state(), mb.initial_state());
    let dobs = [
        Dob::new(4e4, 200.0, 1.0, 3000.0, 1).unwrap(),
        Dob::new(4e4, 200.0, 1.0, 3000.0, 2).unwrap(),
    ];
    let mut sd = [dobs[0].initial_state(), dobs[1].initial_state()];
    let ff = FrictionFeedforward::new(
        4e4,
        200.0,
        1.0,
        frictionlab_core::stribeck::ExponentialStribeck::paper(),
        0.1,
        1e-5,
    )
    .unwrap();
    let fp = FriedlandPark::new(4e4, 200.0, 1.0, 1000.0, 1e-5, 0.0).unwrap();
    let mut sf = fp.initial_state();
    // the model-based compensator with an observer of what its model misses
    let mbd = ModelBased::new(
        frictionlab_sim::plant::paper_friction(),
        ModelBasedParams {
            observer: Some(DisturbanceObserver::new(1.0, 2500.0, 2).unwrap()),
            ..ModelBasedParams::paper()
        },
    )
    .unwrap();
    let mut smd = mbd.initial_state();
    // the adaptive model-based compensator, learning, with its observer and a sample of delay
    let am = AdaptiveModel::new(
        frictionlab_sim::plant::paper_friction(),
        AdaptiveModelParams {
            delay_samples: 1,
            observer_rad_per_s: 3750.0,
            ..AdaptiveModelParams::paper()
        },
    )
    .unwrap();
    let mut sam = am.initial_state();
    let mut terms8 = [0.0; 8];
    let mut terms = [0.0; 4];
    let samples = workloads::sine_samples(20_000);
    let before = allocations();
    let mut acc = 0.0;
    for (m, r) in &samples {
        acc += ad.step(&mut sa, m, r, 1e-4, &mut terms);
        acc += pid.step(&mut sp, m, r, 1e-4, &mut terms);
        acc += mb.step(&mut sm, m, r, 1e-4, &mut terms);
        for (d, s) in dobs.iter().zip(sd.iter_mut()) {
            acc += d.step(s, m, r, 1e-4, &mut terms);
        }
        acc += ff.step(&mut (), m, r, 1e-4, &mut terms);
        acc += fp.step(&mut sf, m, r, 1e-4, &mut terms);
        acc += mbd.step(&mut smd, m, r, 1e-4, &mut terms);
        acc += am.step(&mut sam, m, r, 1e-4, &mut terms8);
    }
    let after = allocations();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}

/// A drive's sensing and actuation: a 10 nm encoder with 2 nm of noise, a filtered difference, one
/// sample of delay, a saturating and quantising output.
fn realistic() -> (Sensing, Actuation) {
    (
        Sensing {
            encoder_resolution_m: 1e-8,
            position_noise_m: 2e-9,
            velocity: VelocityEstimate::Filtered { cutoff_hz: 1000.0 },
            seed: 3,
        },
        Actuation {
            delay_samples: 1,
            u_max_n: 5.0,
            force_resolution_n: 1e-4,
        },
    )
}

#[test]
fn sensing_and_actuation_do_not_allocate() {
    let (s, a) = realistic();
    let mut sensor = Sensor::new(s, 1e-4).unwrap();
    let mut actuator = Actuator::new(a).unwrap();
    let before = allocations();
    let mut acc = 0.0;
    for k in 0..20_000 {
        let t = k as f64 * 1e-4;
        let m = sensor.measure(t, 1e-3 * (3.0 * t).sin(), 3e-3 * (3.0 * t).cos());
        acc += actuator.apply(m.x_m * 1e3 + m.v_m_per_s);
    }
    let after = allocations();
    assert!(acc.is_finite());
    assert_eq!(
        after - before,
        0,
        "sensing or actuation allocated {} times",
        after - before
    );
}

/// The most heap a run holds at once, above what was live before it, and the run's plant steps.
fn peak_heap_of(run: impl FnOnce() -> u64) -> (isize, u64) {
    let base = reset_peak();
    let steps = run();
    (peak() - base, steps)
}

/// A run's memory is what it records (the "a 1e9-step run fits in a few MB"): runs 1 and
/// 30 simulated seconds long, recording the same number of rows, hold the same heap at their peak,
/// whatever the number of steps in between (`examples/long_run.rs` takes 1e9 steps).
#[test]
fn a_runs_memory_is_what_it_records_not_how_long_it_runs() {
    let plant = Plant::paper();
    let ad = workloads::adaptive();
    let sine = Reference::Multisine {
        amplitude_m: vec![1e-3],
        frequency_hz: vec![0.5],
        phase_rad: vec![0.0],
        fade_s: 0.1,
    };
    let rows = 50;
    let closed_with = |t_end: f64, (sensing, actuation): (Sensing, Actuation)| {
        let samples = (t_end / 1e-4).round() as usize;
        let opts = LoopOptions {
            dt_s: 1e-5,
            record_every: samples / rows,
            sensing,
            actuation,
            ..LoopOptions::new(t_end)
        };
        let run = || {
            let out = workloads::from_rest(&plant, &ad, &sine, &opts).unwrap();
            assert_eq!(out.recording.plant.t.len(), rows + 1);
            out.steps
        };
        peak_heap_of(run)
    };
    let open = |t_end: f64| {
        let opts = RunOptions {
            record_every: (t_end / 1e-4).round() as usize / rows,
            ..RunOptions::default()
        };
        let run = || {
            let force = &mut |t: f64| 1.5 * (std::f64::consts::PI * t).sin();
            let out = run_function(&plant, PlantState::at_rest(4), t_end, force, &opts).unwrap();
            assert_eq!(out.recording.t.len(), rows + 1);
            out.steps
        };
        peak_heap_of(run)
    };
    let closed = |t_end: f64| closed_with(t_end, (Sensing::ideal(), Actuation::ideal()));
    // the one buffer the Python front receives: exactly the record (and a scratch row), at any length
    let columns = |t_end: f64| {
        let samples = (t_end / 1e-4).round() as usize;
        let opts = LoopOptions {
            dt_s: 1e-5,
            record_every: samples / rows,
            ..LoopOptions::new(t_end)
        };
        let run = || {
            let mut sink = LoopColumns::new(2, |_: &_, m: &Measurement, _: &_, _: &_, out: &mut [f64]| {
                out.copy_from_slice(&[m.x_m, m.v_m_per_s])
            });
            let rest = PlantState::at_rest(plant.blocks());
            let r = run_closed_loop_into(&plant, rest, &ad, ad.initial_state(), &sine, &opts, &mut sink, |_| true);
            let cols = sink.finish().expect("every sample recorded");
            assert_eq!(cols.layout.rows, rows + 1);
            // 11 signals, 4 block forces, 4 terms, 2 extra values; 4 flags
            assert_eq!(
                (cols.data.len(), cols.flags.len()),
                ((11 + 4 + 4 + 2) * (rows + 1), 4 * (rows + 1))
            );
            r.unwrap().steps
        };
        peak_heap_of(run)
    };
    for (what, (short, short_steps), (long, long_steps)) in [
        ("closed loop", closed(1.0), closed(30.0)),
        (
            "closed loop with sensing and actuation",
            closed_with(1.0, realistic()),
            closed_with(30.0, realistic()),
        ),
        ("closed loop into one buffer", columns(1.0), columns(30.0)),
        ("open loop", open(1.0), open(30.0)),
    ] {
        assert!(
            long_steps > 25 * short_steps,
            "{what}: {short_steps} and {long_steps} steps"
        );
        assert_eq!(
            long, short,
            "{what}: peak heap {short} B over {short_steps} steps, {long} B over {long_steps}"
        );
        // the recording and the integrator's buffers, for 51 rows: a few kB, not a few MB
        assert!(long < 64 << 10, "{what}: peak heap {long} B");
    }
}
