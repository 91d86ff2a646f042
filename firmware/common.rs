// The replay both sides run (the firmware and its host twin include this file): a controller of the
// C ABI built with the harness's defaults at the stream's sample period, stepped once a row.
// A row: t_s, x_m, v_m_per_s, x_ref_m, v_ref_m_per_s, a_ref_m_per_s2 (f64).

use frictionlab_ffi::*;

/// The controllers the harness knows, in the order `budget` lists them; the last, the f32 law behind
/// the double interface (where this work started: it converts seven values a call in software on
/// an M4F), only for `replay` and `profile`.
pub const NAMES: [&str; 12] = [
    "pid",
    "pid-f32",
    "dob",
    "dob-f32",
    "feedforward",
    "feedforward-f32",
    "adaptive",
    "adaptive-f32",
    "model-based",
    "adaptive-model",
    "adaptive-model-f32",
    "adaptive-f32-double",
];

/// Room for the largest instance (the adaptive compensator's), 16-byte aligned.
#[repr(C, align(16))]
pub struct Memory(pub [u8; 8192]);

/// The instance's bytes (what the controller keeps between samples).
#[allow(dead_code)] // the firmware reports it; the host does not
pub fn instance_size(k: usize) -> usize {
    match k {
        0 => fl_pid_size(),
        1 => fl_pid_sp_size(),
        2 => fl_dob_size(),
        3 => fl_dob_sp_size(),
        4 => fl_feedforward_size(),
        5 => fl_feedforward_sp_size(),
        6 => fl_adaptive_gms_size(),
        7 => fl_adaptive_gms_sp_size(),
        9 => fl_adaptive_model_size(),
        10 => fl_adaptive_model_sp_size(),
        11 => fl_adaptive_gms_f32_size(),
        _ => fl_model_based_size(),
    }
}

/// Whether controller `k` is single precision (its force a `float`).
pub fn single(k: usize) -> bool {
    (k % 2 == 1 && k < 8) || k == 10
}

/// The paper's GMS plant's friction, for the model-based compensator (driven by the desired motion).
fn paper_model_based() -> FlModelBasedParams {
    let mut stiffness_n_per_m = [0.0; 8];
    stiffness_n_per_m[..4].copy_from_slice(&[1e4, 7e3, 5e3, 3e3]);
    let mut alpha = [0.0; 8];
    alpha[..4].copy_from_slice(&[0.25; 4]);
    FlModelBasedParams {
        mass_kg: 1.0,
        kappa: 200.0,
        ki_n_per_m_s: 0.0,
        drive: 0,
        blocks: 4,
        stiffness_n_per_m,
        alpha,
        c_n_per_s: 24.0,
        viscous_n_s_per_m: 0.0,
        coulomb_n: 0.2,
        static_n: 1.05,
        stribeck_velocity_m_per_s: 98e-5,
        shape: 0.78,
    }
}

/// The adaptive model-based compensator on the paper's GMS, by its rule for a 10 kHz loop without
/// delay and ideal sensing (`fl.adaptive_model_rule`: ω_f 1000, σ = F_C/4, λ = 1 − T/1 s, W 7500).
fn paper_adaptive_model(ts: f64) -> FlAdaptiveModelParams {
    let p = paper_model_based();
    let mut values = [f64::NAN; FL_MODEL_VALUES];
    values[..4].copy_from_slice(&p.stiffness_n_per_m[..4]);
    values[4..8].copy_from_slice(&p.alpha[..4]);
    values[8..15].copy_from_slice(&[24.0, 0.0, 0.0, 0.2, 1.05, 98e-5, 0.78]);
    FlAdaptiveModelParams {
        mass_kg: 1.0,
        kappa: 200.0,
        delay_samples: 0,
        filter_rad_per_s: 0.1 / ts,
        forgetting: 1.0 - ts,
        gain: 0.5,
        residual_n: 0.05,
        mass_lo_kg: 0.5,
        mass_hi_kg: 3.0,
        level_lo: 0.25,
        level_hi: 4.0,
        offset_max_n: 0.2,
        excitation_m_per_s: 1e-6,
        error_gate_m: 1e-6,
        mass_gate_m_per_s2: 0.0,
        observer_rad_per_s: 0.75 / ts,
        u_max_n: f64::INFINITY,
        map_period_m: 0.0,
        map_harmonics: 0,
        map_max_n: 0.0,
        model: FlModel {
            kind: 0,
            elements: 4,
            values,
        },
    }
}

/// Controller `k` in `mem` at the sample period `ts`: the paper's PID gains (PD's and the mass
/// feed-forward for the observer and the feed-forward), the DOB at 3000 rad/s, the paper's adaptive
/// design, the model-based compensator on the paper's GMS. The C ABI's status.
///
/// # Safety
/// `mem` must hold [`Memory`].
pub unsafe fn init(k: usize, mem: *mut Memory, ts: f64) -> i32 {
    let (m, len) = (mem as *mut core::ffi::c_void, core::mem::size_of::<Memory>());
    let tf = ts as f32;
    match k {
        0 => fl_pid_init(m, len, 4e4, 4e5, 200.0, ts),
        1 => fl_pid_sp_init(m, len, 4e4, 4e5, 200.0, tf),
        2 => fl_dob_init(m, len, 4e4, 200.0, 1.0, 3000.0, 1, ts),
        3 => fl_dob_sp_init(m, len, 4e4, 200.0, 1.0, 3000.0, 1, tf),
        4 => fl_feedforward_init(m, len, 4e4, 200.0, 1.0, 0.2, 1.05, 98e-5, 0.78, 0.0, 1e-5, ts),
        5 => fl_feedforward_sp_init(m, len, 4e4, 200.0, 1.0, 0.2, 1.05, 98e-5, 0.78, 0.0, 1e-5, tf),
        6 => fl_adaptive_gms_init_paper(m, len, ts),
        7 => fl_adaptive_gms_sp_init_paper(m, len, tf),
        9 => fl_adaptive_model_init(
            m,
            len,
            &paper_adaptive_model(ts),
            core::ptr::null(),
            core::ptr::null(),
            0,
            ts,
        ),
        10 => fl_adaptive_model_sp_init(m, len, &paper_adaptive_model(ts), tf),
        11 => {
            let mut design = core::mem::MaybeUninit::<FlAdaptiveGmsDesign>::uninit();
            fl_adaptive_gms_design_paper(design.as_mut_ptr());
            fl_adaptive_gms_f32_init(m, len, design.as_ptr(), ts)
        }
        _ => fl_model_based_init(m, len, &paper_model_based(), ts),
    }
}

/// The inputs of one step, converted for the controller's interface before the step is timed.
pub enum Input {
    Double(FlMeasurement, FlSetpoint),
    Single(FlMeasurementF32, FlSetpointF32),
}

/// Row `n` of the stream as controller `k` takes it.
pub fn input(k: usize, n: u32, row: &[f64]) -> Input {
    if single(k) {
        Input::Single(
            FlMeasurementF32 {
                sample: n,
                x_m: row[1] as f32,
                v_m_per_s: row[2] as f32,
            },
            FlSetpointF32 {
                x_m: row[3] as f32,
                v_m_per_s: row[4] as f32,
                a_m_per_s2: row[5] as f32,
            },
        )
    } else {
        Input::Double(
            FlMeasurement {
                t_s: row[0],
                x_m: row[1],
                v_m_per_s: row[2],
            },
            FlSetpoint {
                x_m: row[3],
                v_m_per_s: row[4],
                a_m_per_s2: row[5],
            },
        )
    }
}

/// One step through a controller's C entry point (`fl_X_step`, the unchecked one that returns the
/// force): the force's bits (a float's in the low 32 for a single-precision controller).
pub type Step = unsafe fn(*mut Memory, &Input) -> u64;

macro_rules! steps {
    ($($name:ident: $variant:ident => $entry:ident),* $(,)?) => {
        $(
            /// # Safety
            /// `mem` must hold an instance [`init`] made for this controller.
            #[inline(never)]
            unsafe fn $name(mem: *mut Memory, i: &Input) -> u64 {
                match i {
                    Input::$variant(a, b) => $entry(mem as *mut core::ffi::c_void, a, b).to_bits() as u64,
                    _ => 0,
                }
            }
        )*
    };
}

steps! {
    pid: Double => fl_pid_step,
    pid_f32: Single => fl_pid_sp_step,
    dob: Double => fl_dob_step,
    dob_f32: Single => fl_dob_sp_step,
    feedforward: Double => fl_feedforward_step,
    feedforward_f32: Single => fl_feedforward_sp_step,
    adaptive: Double => fl_adaptive_gms_step,
    adaptive_f32: Single => fl_adaptive_gms_sp_step,
    model_based: Double => fl_model_based_step,
    adaptive_model: Double => fl_adaptive_model_step,
    adaptive_model_f32: Single => fl_adaptive_model_sp_step,
    adaptive_f32_double: Double => fl_adaptive_gms_f32_step,
}

/// The harness's own share of a timed step: the same call and dispatch with no controller behind it
/// (what the budget subtracts).
#[inline(never)]
#[allow(dead_code)] // the firmware times it; the host does not
pub unsafe fn empty(mem: *mut Memory, i: &Input) -> u64 {
    let _ = mem;
    match i {
        Input::Double(a, _) => a.x_m.to_bits(),
        Input::Single(a, _) => a.x_m.to_bits() as u64,
    }
}

/// Controller `k`'s step, chosen before the steps are timed.
pub fn stepper(k: usize) -> Step {
    [
        pid,
        pid_f32,
        dob,
        dob_f32,
        feedforward,
        feedforward_f32,
        adaptive,
        adaptive_f32,
        model_based,
        adaptive_model,
        adaptive_model_f32,
        adaptive_f32_double,
    ][k.min(11)]
}

/// `bits` as the output's hex: 16 digits for a double, 8 for a float.
pub fn hex(bits: u64, single: bool, out: &mut [u8]) -> usize {
    let digits = if single { 8 } else { 16 };
    for d in 0..digits {
        let nibble = ((bits >> (4 * (digits - 1 - d))) & 0xf) as u8;
        out[d] = if nibble < 10 { b'0' + nibble } else { b'a' + nibble - 10 };
    }
    digits
}
