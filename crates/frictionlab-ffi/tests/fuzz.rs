//! The C ABI under arbitrary input (issue 37, item 8): every entry point of `include/frictionlab.h`
//! called with generated parameters (near the documented values, and NaN, ±∞, ±0, the extremes, the
//! subnormals, any bit pattern), then streams of generated measurements and setpoints, plus the
//! misuse the header allows (null pointers, memory too small or misaligned, an instance of another
//! kind, memory never initialised). What must hold: no panic escapes (a caught one is
//! `FL_STATUS_INTERNAL`, which never appears), every call returns one of the header's statuses,
//! `fl_last_status` says what the call said, the force handed back is finite, and a faulted
//! instance stays faulted until it is initialised again.
//!
//! The size: `FUZZ_CASES` generated instances per controller (default 64, each with up to 64 steps),
//! from a fixed seed: what the test command runs, the same inputs every time. A longer run is a
//! benchmark: `FUZZ_CASES=2000 FUZZ_SEED=random cargo test -p frictionlab-ffi --release --test fuzz
//! -- --nocapture` (docs/embedded.md, "Fuzzed", which also says what such runs have found: a
//! model-based step that does not return in reasonable time on some generated models; `FUZZ_TRACE=1`
//! prints each model-based case before it runs, so the last line names the one that hangs).
use core::ffi::{c_int, c_void};
use std::ffi::CStr;
use std::sync::atomic::{AtomicU64, Ordering};

use frictionlab_ffi::*;
use proptest::prelude::*;

/// Calls made and, per status code 0..=-8, how often each came back.
static CALLS: AtomicU64 = AtomicU64::new(0);
static SEEN: [AtomicU64; 9] = [const { AtomicU64::new(0) }; 9];

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64)
}

/// A status as the header defines it, never the caught panic; counted.
fn status(s: c_int, what: &str) -> FlStatus {
    CALLS.fetch_add(1, Ordering::Relaxed);
    assert!((-8..=0).contains(&s), "{what}: {s} is not a status of the header");
    SEEN[(-s) as usize].fetch_add(1, Ordering::Relaxed);
    assert_ne!(
        s,
        FlStatus::Internal as c_int,
        "{what}: a panic was caught (FL_STATUS_INTERNAL)"
    );
    // every status has its message
    let m = unsafe { CStr::from_ptr(fl_status_message(s)) };
    assert!(!m.to_bytes().is_empty());
    [
        FlStatus::Ok,
        FlStatus::NullPointer,
        FlStatus::MemoryTooSmall,
        FlStatus::Misaligned,
        FlStatus::InvalidParameter,
        FlStatus::NotInitialised,
        FlStatus::NonFiniteInput,
        FlStatus::Faulted,
        FlStatus::Internal,
    ][(-s) as usize]
}

/// Caller memory of `size` bytes, 16-byte aligned, with room to misalign it by 8.
struct Memory(Vec<u128>);

impl Memory {
    fn new(size: usize) -> Self {
        Self(vec![0; size / 16 + 2])
    }
    fn ptr(&mut self) -> *mut c_void {
        self.0.as_mut_ptr() as *mut c_void
    }
    fn misaligned(&mut self) -> *mut c_void {
        unsafe { (self.0.as_mut_ptr() as *mut u8).add(8) as *mut c_void }
    }
}

fn special() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MAX),
        Just(f64::MIN),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(-1.0),
        Just(1e300),
        any::<f64>(),
    ]
}

/// A value near `nominal` (a factor of 0.01 to 100 either way, either sign now and then), or a special one.
fn near(nominal: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => (-2.0f64..2.0).prop_map(move |e| nominal * 10f64.powf(e)),
        1 => (-2.0f64..2.0).prop_map(move |e| -nominal * 10f64.powf(e)),
        2 => special(),
    ]
}

/// One sample's measurement and setpoint around a motion of millimetres at mm/s, now and then special.
fn sample() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    ([near(1.0), near(1e-3), near(1e-2)], [near(1e-3), near(1e-2), near(0.1)])
}

fn stream() -> impl Strategy<Value = Vec<([f64; 3], [f64; 3])>> {
    prop::collection::vec(sample(), 1..64)
}

/// What every f64 controller shares: its steps over a stream, the rules above checked at each.
struct Steps {
    step: unsafe extern "C" fn(*mut c_void, *const FlMeasurement, *const FlSetpoint) -> f64,
    checked: unsafe extern "C" fn(*mut c_void, *const FlMeasurement, *const FlSetpoint, *mut f64) -> c_int,
    /// The deferred step and its finish, for the adaptive compensators.
    deferred: Option<(
        unsafe extern "C" fn(*mut c_void, *const FlMeasurement, *const FlSetpoint, *mut f64) -> c_int,
        unsafe extern "C" fn(*mut c_void) -> c_int,
    )>,
}

/// A sample at rest at 0, for the calls whose point is the memory, not the sample.
fn at_rest() -> (FlMeasurement, FlSetpoint) {
    let m = FlMeasurement {
        t_s: 0.0,
        x_m: 0.0,
        v_m_per_s: 0.0,
    };
    (
        m,
        FlSetpoint {
            x_m: 0.0,
            v_m_per_s: 0.0,
            a_m_per_s2: 0.0,
        },
    )
}

unsafe fn run(name: &str, mem: &mut Memory, init: c_int, s: &Steps, stream: &[([f64; 3], [f64; 3])]) {
    let init = status(init, name);
    let p = mem.ptr();
    if init != FlStatus::Ok {
        // nothing was written: the memory holds no instance
        let (m, r) = at_rest();
        let mut u = f64::NAN;
        assert_eq!(status((s.checked)(p, &m, &r, &mut u), name), FlStatus::NotInitialised);
        return;
    }
    let mut faulted = false;
    for (k, (mv, rv)) in stream.iter().enumerate() {
        let was_faulted = faulted;
        let m = FlMeasurement {
            t_s: mv[0] * k as f64,
            x_m: mv[1],
            v_m_per_s: mv[2],
        };
        let r = FlSetpoint {
            x_m: rv[0],
            v_m_per_s: rv[1],
            a_m_per_s2: rv[2],
        };
        let mut u = f64::NAN;
        let st = match (k % 3, s.deferred) {
            (0, _) => {
                u = (s.step)(p, &m, &r);
                status(fl_last_status(p), name)
            }
            (1, Some((step, finish))) => {
                let st = status(step(p, &m, &r, &mut u), name);
                let f = status(finish(p), name);
                assert!(
                    matches!(f, FlStatus::Ok | FlStatus::Faulted),
                    "{name}: finish said {f:?}"
                );
                if f == FlStatus::Faulted {
                    faulted = true;
                }
                st
            }
            _ => status((s.checked)(p, &m, &r, &mut u), name),
        };
        assert_eq!(status(fl_last_status(p), name) as c_int, fl_last_status(p), "{name}");
        assert!(u.is_finite(), "{name}: step {k} handed back {u} ({st:?})");
        if was_faulted {
            assert_eq!(st, FlStatus::Faulted, "{name}: a faulted instance stepped again");
        }
        assert!(
            matches!(st, FlStatus::Ok | FlStatus::NonFiniteInput | FlStatus::Faulted),
            "{name}: {st:?}"
        );
        faulted |= st == FlStatus::Faulted;
        // null arguments: a status, the instance untouched but for its last status
        let mut v = 0.0;
        assert_eq!(
            status((s.checked)(p, core::ptr::null(), &r, &mut v), name),
            FlStatus::NullPointer
        );
        assert_eq!(
            status((s.checked)(p, &m, core::ptr::null(), &mut v), name),
            FlStatus::NullPointer
        );
    }
    // the memory of another kind and memory never initialised are refused
    let mut other = Memory::new(fl_pid_size().max(fl_model_based_size()));
    assert_eq!(
        status(fl_pid_init(other.ptr(), fl_pid_size(), 1.0, 0.0, 1.0, 1e-4), "pid"),
        FlStatus::Ok
    );
    let (m, r) = at_rest();
    let mut u = 0.0;
    if name != "pid" {
        assert_eq!(
            status((s.checked)(other.ptr(), &m, &r, &mut u), name),
            FlStatus::NotInitialised
        );
    }
    let mut blank = Memory::new(4096);
    assert_eq!(
        status((s.checked)(blank.ptr(), &m, &r, &mut u), name),
        FlStatus::NotInitialised
    );
    assert_eq!(
        status((s.checked)(core::ptr::null_mut(), &m, &r, &mut u), name),
        FlStatus::NullPointer
    );
    assert_eq!(
        status((s.checked)(p, &m, &r, core::ptr::null_mut()), name) as c_int,
        fl_last_status(p)
    );
}

/// The init-time misuse every controller refuses the same way.
unsafe fn refuses_bad_memory(name: &str, size: usize, init: impl Fn(*mut c_void, usize) -> c_int) {
    let mut mem = Memory::new(size);
    assert_eq!(status(init(core::ptr::null_mut(), size), name), FlStatus::NullPointer);
    assert_eq!(status(init(mem.ptr(), size - 1), name), FlStatus::MemoryTooSmall);
    assert_eq!(status(init(mem.misaligned(), size), name), FlStatus::Misaligned);
}

/// `FUZZ_CASES` cases from a fixed seed, so the test command runs the same inputs every time;
/// `FUZZ_SEED=N` another seed, `FUZZ_SEED=random` a new one each run (the long runs).
fn config() -> ProptestConfig {
    let seed = match std::env::var("FUZZ_SEED").as_deref() {
        Ok("random") => proptest::test_runner::RngSeed::Random,
        Ok(n) => proptest::test_runner::RngSeed::Fixed(n.parse().expect("FUZZ_SEED: a number or 'random'")),
        Err(_) => proptest::test_runner::RngSeed::Fixed(37),
    };
    ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        rng_seed: seed,
        ..ProptestConfig::default()
    }
}

/// The totals so far, printed once a property has run all its cases.
fn report(name: &str) {
    static DONE: std::sync::Mutex<Vec<(String, u32)>> = std::sync::Mutex::new(Vec::new());
    let mut done = DONE.lock().unwrap();
    let n = match done.iter_mut().find(|(k, _)| k == name) {
        Some((_, n)) => {
            *n += 1;
            *n
        }
        None => {
            done.push((name.to_string(), 1));
            1
        }
    };
    if n != cases() {
        return;
    }
    let seen: Vec<String> = SEEN
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{}: {}", -(i as i64), n.load(Ordering::Relaxed)))
        .collect();
    eprintln!(
        "{name}: {n} cases done; {} calls so far in all; statuses {}",
        CALLS.load(Ordering::Relaxed),
        seen.join(", ")
    );
}

const PID: Steps = Steps {
    step: fl_pid_step,
    checked: fl_pid_step_checked,
    deferred: None,
};
const DOB: Steps = Steps {
    step: fl_dob_step,
    checked: fl_dob_step_checked,
    deferred: None,
};
const FEEDFORWARD: Steps = Steps {
    step: fl_feedforward_step,
    checked: fl_feedforward_step_checked,
    deferred: None,
};
const ADAPTIVE: Steps = Steps {
    step: fl_adaptive_gms_step,
    checked: fl_adaptive_gms_step_checked,
    deferred: Some((fl_adaptive_gms_step_deferred_checked, fl_adaptive_gms_finish)),
};
const ADAPTIVE_F32: Steps = Steps {
    step: fl_adaptive_gms_f32_step,
    checked: fl_adaptive_gms_f32_step_checked,
    deferred: Some((fl_adaptive_gms_f32_step_deferred_checked, fl_adaptive_gms_f32_finish)),
};
const MODEL_BASED: Steps = Steps {
    step: fl_model_based_step,
    checked: fl_model_based_step_checked,
    deferred: None,
};

/// The paper's design with up to four of its fields replaced.
fn design() -> impl Strategy<Value = FlAdaptiveGmsDesign> {
    let edits = prop::collection::vec((0usize..41, near(1.0), any::<u32>()), 0..5);
    edits.prop_map(|edits| {
        let mut d = unsafe {
            let mut d = core::mem::MaybeUninit::<FlAdaptiveGmsDesign>::zeroed().assume_init();
            assert_eq!(fl_adaptive_gms_design_paper(&mut d), 0);
            d
        };
        for (field, factor, bits) in edits {
            let f = |x: &mut f64| *x = if factor.is_finite() { *x * factor } else { factor };
            match field {
                0 => d.blocks = bits % 12,
                1 => d.order = bits % 14,
                2 => d.gamma_slip_shape = bits % 3,
                3 => d.stick_regressor = bits % 3,
                4 => f(&mut d.kappa),
                5 => f(&mut d.eta_delta),
                6 => f(&mut d.robust_a),
                7 => f(&mut d.robust_b),
                8 => f(&mut d.robust_gain_max),
                9 => f(&mut d.robust_slope_ratio),
                10 => f(&mut d.gamma_m),
                11 => f(&mut d.sigma_m),
                12 => f(&mut d.gamma_delta),
                13 => f(&mut d.sigma_delta),
                14 => f(&mut d.gamma_slip),
                15 => f(&mut d.gamma_stick),
                16 => f(&mut d.deflection_ref_m),
                17 => f(&mut d.theta_leak_per_s),
                18 => f(&mut d.speed_lo_m_per_s),
                19 => f(&mut d.speed_hi_m_per_s),
                20 => f(&mut d.mass_lo_kg),
                21 => f(&mut d.mass_hi_kg),
                22 => f(&mut d.delta_max_n),
                23 => f(&mut d.stiffness_max_n_per_m),
                24 => f(&mut d.slip_force_max_n),
                25 => f(&mut d.u_max_n),
                26 => f(&mut d.initial_mass_kg),
                27 => f(&mut d.initial_delta_n),
                28..=35 => f(&mut d.initial_stiffness_n_per_m[field - 28]),
                40 => d.velocity_filter_rad_per_s = if factor.is_finite() { 3000.0 * factor } else { factor },
                _ => f(&mut d.initial_beta[(field - 36) % 10]),
            }
        }
        d
    })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn pid(kp in near(4e4), ki in near(4e5), kd in near(200.0), ts in near(1e-4), s in stream()) {
        unsafe {
            let n = fl_pid_size();
            refuses_bad_memory("pid", n, |p, len| fl_pid_init(p, len, 4e4, 4e5, 200.0, 1e-4));
            let mut mem = Memory::new(n);
            let init = fl_pid_init(mem.ptr(), n, kp, ki, kd, ts);
            run("pid", &mut mem, init, &PID, &s);
        }
        report("pid");
    }

    #[test]
    fn dob(kp in near(4e4), kd in near(200.0), mass in near(1.0), w in near(2000.0), order in -2i32..4, ts in near(1e-4),
           s in stream()) {
        unsafe {
            let n = fl_dob_size();
            refuses_bad_memory("dob", n, |p, len| fl_dob_init(p, len, 4e4, 200.0, 1.0, 2000.0, 1, 1e-4));
            let mut mem = Memory::new(n);
            let init = fl_dob_init(mem.ptr(), n, kp, kd, mass, w, order, ts);
            run("dob", &mut mem, init, &DOB, &s);
        }
        report("dob");
    }

    #[test]
    fn feedforward(g in [near(4e4), near(200.0), near(1.0), near(0.2), near(1.05), near(1e-3), near(0.78), near(1.0),
                         near(1e-4)], ts in near(1e-4), s in stream()) {
        unsafe {
            let n = fl_feedforward_size();
            refuses_bad_memory("feedforward", n, |p, len| {
                fl_feedforward_init(p, len, 4e4, 200.0, 1.0, 0.2, 1.05, 1e-3, 0.78, 0.0, 1e-4, 1e-4)
            });
            let mut mem = Memory::new(n);
            let init = fl_feedforward_init(mem.ptr(), n, g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8], ts);
            run("feedforward", &mut mem, init, &FEEDFORWARD, &s);
        }
        report("feedforward");
    }

    #[test]
    fn adaptive(d in design(), ts in near(1e-4), s in stream()) {
        unsafe {
            let n = fl_adaptive_gms_size();
            refuses_bad_memory("adaptive", n, |p, len| fl_adaptive_gms_init_paper(p, len, 1e-4));
            let mut paper = core::mem::MaybeUninit::<FlAdaptiveGmsDesign>::zeroed().assume_init();
            assert_eq!(fl_adaptive_gms_design_paper(&mut paper), 0);
            assert_eq!(fl_adaptive_gms_design_paper(core::ptr::null_mut()), FlStatus::NullPointer as c_int);
            assert_eq!(status(fl_adaptive_gms_init(core::ptr::null_mut(), n, &paper, 1e-4), "adaptive"), FlStatus::NullPointer);
            let mut mem = Memory::new(n);
            assert_eq!(status(fl_adaptive_gms_init(mem.ptr(), n, core::ptr::null(), ts), "adaptive"), FlStatus::NullPointer);
            let init = fl_adaptive_gms_init(mem.ptr(), n, &d, ts);
            run("adaptive", &mut mem, init, &ADAPTIVE, &s);
            let mut est = core::mem::MaybeUninit::<FlAdaptiveGmsEstimates>::zeroed().assume_init();
            let st = status(fl_adaptive_gms_estimates(mem.ptr(), &mut est), "adaptive estimates");
            assert!(matches!(st, FlStatus::Ok | FlStatus::NotInitialised | FlStatus::Faulted), "{st:?}");
            assert_eq!(status(fl_adaptive_gms_estimates(mem.ptr(), core::ptr::null_mut()), "estimates"), FlStatus::NullPointer);
            // the single-precision law behind the double interface, on the same design
            let n = fl_adaptive_gms_f32_size();
            let mut mem = Memory::new(n);
            let init = fl_adaptive_gms_f32_init(mem.ptr(), n, &d, ts);
            run("adaptive-f32", &mut mem, init, &ADAPTIVE_F32, &s);
        }
        report("adaptive");
    }

    #[test]
    fn model_based(kind in prop_oneof![4 => 0u32..6, 1 => any::<u32>()], elements in 0u32..10,
                   values in prop::collection::vec(prop_oneof![3 => (-6.0f64..6.0).prop_map(|e| 10f64.powf(e)),
                                                               1 => special()], 32),
                   gains in [near(1.0), near(200.0), near(0.0)], follow in prop_oneof![3 => 0u32..3, 1 => any::<u32>()],
                   ts in near(1e-4), s in stream()) {
        unsafe {
            let n = fl_model_based_size();
            if std::env::var_os("FUZZ_TRACE").is_some() {
                eprintln!("model-based case: kind {kind}, elements {elements}, gains {gains:?}, follow {follow}, ts {ts:e}, values {values:?}");
            }
            let mut model = FlModel { kind, elements, values: [0.0; 32] };
            model.values.copy_from_slice(&values);
            let p = FlModelBasedModelParams { mass_kg: gains[0], kappa: gains[1], ki_n_per_m_s: gains[2], follow, model };
            if fl_model_based_init_model(Memory::new(n).ptr(), n, &p, 1e-4) == 0 {
                // parameters it takes: then the memory is what it refuses (a bad parameter is named first)
                refuses_bad_memory("model-based", n, |m, len| fl_model_based_init_model(m, len, &p, 1e-4));
            }
            let mut mem = Memory::new(n);
            assert_eq!(status(fl_model_based_init_model(mem.ptr(), n, core::ptr::null(), ts), "model-based"), FlStatus::NullPointer);
            let init = fl_model_based_init_model(mem.ptr(), n, &p, ts);
            run("model-based", &mut mem, init, &MODEL_BASED, &s);
            // the registry's names and parameter lists answer any index
            let name = fl_model_kind_name(kind);
            assert!(name.is_null() || !CStr::from_ptr(name).to_bytes().is_empty());
            let mut info = core::mem::MaybeUninit::<FlParameterInfo>::zeroed().assume_init();
            let st = status(fl_model_parameter(kind, elements, &mut info), "fl_model_parameter");
            assert!(matches!(st, FlStatus::Ok | FlStatus::InvalidParameter), "{st:?}");
            assert_eq!(status(fl_model_parameter(kind, 0, core::ptr::null_mut()), "fl_model_parameter"), FlStatus::NullPointer);
        }
        report("model-based");
    }

    #[test]
    fn single_precision(kp in near(4e4), kd in near(200.0), mass in near(1.0), w in near(2000.0), ts in near(1e-4),
                        s in stream()) {
        // the f32 interfaces: each init, then a stream in single precision
        unsafe {
            let f = |x: f64| x as f32;
            let mut mems = [Memory::new(fl_pid_sp_size()), Memory::new(fl_dob_sp_size()),
                            Memory::new(fl_feedforward_sp_size()), Memory::new(fl_adaptive_gms_sp_size())];
            let inits = [
                fl_pid_sp_init(mems[0].ptr(), fl_pid_sp_size(), f(kp), f(kp * 10.0), f(kd), f(ts)),
                fl_dob_sp_init(mems[1].ptr(), fl_dob_sp_size(), f(kp), f(kd), f(mass), f(w), 1, f(ts)),
                fl_feedforward_sp_init(mems[2].ptr(), fl_feedforward_sp_size(), f(kp), f(kd), f(mass), 0.2, 1.05, 1e-3,
                                       0.78, 0.0, 1e-4, f(ts)),
                fl_adaptive_gms_sp_init_paper(mems[3].ptr(), fl_adaptive_gms_sp_size(), f(ts)),
            ];
            type Step32 = unsafe extern "C" fn(*mut c_void, *const FlMeasurementF32, *const FlSetpointF32) -> f32;
            type Checked32 = unsafe extern "C" fn(*mut c_void, *const FlMeasurementF32, *const FlSetpointF32, *mut f32) -> c_int;
            let steps: [(Step32, Checked32); 4] = [
                (fl_pid_sp_step, fl_pid_sp_step_checked),
                (fl_dob_sp_step, fl_dob_sp_step_checked),
                (fl_feedforward_sp_step, fl_feedforward_sp_step_checked),
                (fl_adaptive_gms_sp_step, fl_adaptive_gms_sp_step_checked),
            ];
            for ((mem, init), (step, checked)) in mems.iter_mut().zip(inits).zip(steps) {
                let init = status(init, "sp init");
                let p = mem.ptr();
                let mut faulted = false;
                for (k, (mv, rv)) in s.iter().enumerate() {
                    let m = FlMeasurementF32 { sample: k as u32, x_m: f(mv[1]), v_m_per_s: f(mv[2]) };
                    let r = FlSetpointF32 { x_m: f(rv[0]), v_m_per_s: f(rv[1]), a_m_per_s2: f(rv[2]) };
                    let mut u = f32::NAN;
                    let st = if k % 2 == 0 {
                        u = step(p, &m, &r);
                        status(fl_last_status(p), "sp step")
                    } else {
                        status(checked(p, &m, &r, &mut u), "sp step")
                    };
                    if init != FlStatus::Ok {
                        assert_eq!(st, FlStatus::NotInitialised);
                        continue;
                    }
                    assert!(u.is_finite(), "sp step {k}: {u} ({st:?})");
                    if faulted {
                        assert_eq!(st, FlStatus::Faulted);
                    }
                    faulted |= st == FlStatus::Faulted;
                    assert_eq!(status(checked(p, core::ptr::null(), &r, &mut u), "sp"), FlStatus::NullPointer);
                }
                assert_eq!(status(checked(core::ptr::null_mut(), core::ptr::null(), core::ptr::null(), &mut 0.0), "sp"),
                           FlStatus::NullPointer);
            }
        }
        report("single precision");
    }
}

#[test]
fn every_status_code_has_a_message() {
    for s in [-1000, -9, -8, -7, -6, -5, -4, -3, -2, -1, 0, 1, 7, i32::MIN, i32::MAX] {
        let m = unsafe { CStr::from_ptr(fl_status_message(s)) };
        assert!(!m.to_bytes().is_empty(), "{s}");
    }
}
