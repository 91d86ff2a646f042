//! `fl_last_split` and `fl_sp_last_split`: the command of the last step split into the feedback, the
//! reference's inertia and the compensation, in both precisions; the misuse named.
use core::ffi::c_void;

use frictionlab_ffi::*;

fn memory(size: usize) -> Vec<u128> {
    vec![0; size / 16 + 1]
}

#[test]
fn a_pid_splits_into_feedback_and_feedforward_alone_in_both_precisions() {
    let mut m64 = memory(fl_pid_size());
    let mut m32 = memory(fl_pid_sp_size());
    let (p64, p32) = (m64.as_mut_ptr() as *mut c_void, m32.as_mut_ptr() as *mut c_void);
    unsafe {
        assert_eq!(fl_pid_init(p64, fl_pid_size(), 4e4, 1e5, 300.0, 1e-4), 0);
        assert_eq!(fl_pid_sp_init(p32, fl_pid_sp_size(), 4e4, 1e5, 300.0, 1e-4), 0);
        let mut split = FlCommandSplit::default();
        assert_eq!(fl_last_split(p64, &mut split), 0);
        assert_eq!(split, FlCommandSplit::default()); // before the first step
        let (m, r) = (
            FlMeasurement {
                t_s: 0.0,
                x_m: 1e-5,
                v_m_per_s: 0.0,
            },
            FlSetpoint {
                x_m: 2e-5,
                v_m_per_s: 1e-3,
                a_m_per_s2: 0.0,
            },
        );
        let u = fl_pid_step(p64, &m, &r);
        assert_eq!(fl_last_split(p64, &mut split), 0);
        assert_eq!(split.compensation, 0.0);
        assert_eq!(split.feedforward, 0.0);
        assert!((split.feedback - u).abs() <= 1e-12 * u.abs() && u != 0.0);
        let (ms, rs) = (
            FlMeasurementF32 {
                sample: 0,
                x_m: 1e-5,
                v_m_per_s: 0.0,
            },
            FlSetpointF32 {
                x_m: 2e-5,
                v_m_per_s: 1e-3,
                a_m_per_s2: 0.0,
            },
        );
        let us = fl_pid_sp_step(p32, &ms, &rs);
        let mut s32 = FlCommandSplitF32::default();
        assert_eq!(fl_sp_last_split(p32, &mut s32), 0);
        assert!((s32.feedback - us).abs() <= 1e-6 * us.abs() && s32.compensation == 0.0);
        // the wrong precision's getter, a null pointer, memory that holds no instance: named statuses
        assert_eq!(fl_last_split(p32, &mut split), FlStatus::NotInitialised as i32);
        assert_eq!(fl_sp_last_split(p64, &mut s32), FlStatus::NotInitialised as i32);
        assert_eq!(fl_last_split(p64, core::ptr::null_mut()), FlStatus::NullPointer as i32);
        let mut blank = memory(fl_pid_size());
        assert_eq!(
            fl_last_split(blank.as_mut_ptr() as *mut c_void, &mut split),
            FlStatus::NotInitialised as i32
        );
    }
}

#[test]
fn a_dob_reports_its_disturbance_estimate_as_compensation() {
    let mut mem = memory(fl_dob_size());
    let p = mem.as_mut_ptr() as *mut c_void;
    unsafe {
        assert_eq!(fl_dob_init(p, fl_dob_size(), 4e4, 300.0, 1.0, 2000.0, 1, 1e-4), 0);
        let mut split = FlCommandSplit::default();
        let mut last = 0.0;
        for k in 0..200 {
            let t = k as f64 * 1e-4;
            let m = FlMeasurement {
                t_s: t,
                x_m: 0.0,
                v_m_per_s: 0.0,
            };
            let r = FlSetpoint {
                x_m: 1e-4 * t,
                v_m_per_s: 1e-4,
                a_m_per_s2: 0.5,
            };
            last = fl_dob_step(p, &m, &r);
        }
        assert_eq!(fl_last_split(p, &mut split), 0);
        assert!(split.compensation != 0.0 && split.feedforward == 0.5);
        let sum = split.feedback + split.feedforward + split.compensation;
        assert!((sum - last).abs() <= 1e-12 * last.abs().max(1.0));
    }
}
