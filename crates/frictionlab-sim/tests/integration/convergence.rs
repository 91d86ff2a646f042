//! The integrator keeps its order across friction-mode switches.
use crate::common::*;
use frictionlab_sim::{Stepper, SwitchHandling, DEFAULT_DT_S};

const STEPS: [f64; 4] = [4e-4, 2e-4, 1e-4, 5e-5];

/// Least-squares slope of log(error) against log(dt).
fn observed_order(dts: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = dts.iter().map(|d| d.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

#[test]
fn order_is_kept_across_switches_on_a_force_profile() {
    let reference = run_profile(2.5e-7, SwitchHandling::Locate);
    assert!(
        reference.counts.total() >= 40,
        "the profile must switch often: {}",
        reference.counts.total()
    );
    let located: Vec<f64> = STEPS
        .iter()
        .map(|&dt| max_err(&run_profile(dt, SwitchHandling::Locate), &reference))
        .collect();
    let naive: Vec<f64> = STEPS
        .iter()
        .map(|&dt| max_err(&run_profile(dt, SwitchHandling::StepEnd), &reference))
        .collect();
    let p = observed_order(&STEPS, &located);
    let q = observed_order(&STEPS, &naive);
    eprintln!("located: {located:?} order {p:.2}; step-end: {naive:?} order {q:.2}");
    assert!(p >= 3.5, "located switching must keep RK4's order: {p:.2}");
    assert!(q < 2.0, "end-of-step switching is low order: {q:.2}");
    assert!(
        naive[2] > 1e4 * located[2],
        "at dt = 1e-4 locating switches wins by orders of magnitude"
    );
}

#[test]
fn order_is_kept_across_switches_under_a_smooth_force() {
    let reference = run_sine(2.5e-7, SwitchHandling::Locate);
    assert!(reference.counts.total() >= 40);
    let errs: Vec<f64> = STEPS
        .iter()
        .map(|&dt| final_err(&run_sine(dt, SwitchHandling::Locate), &reference))
        .collect();
    let p = observed_order(&STEPS, &errs);
    eprintln!("sine: {errs:?} order {p:.2}");
    assert!(p >= 3.5, "order {p:.2}");
}

#[test]
fn default_step_is_accurate_to_far_below_a_nanometre() {
    let reference = run_profile(2.5e-7, SwitchHandling::Locate);
    let e = max_err(&run_profile(DEFAULT_DT_S, SwitchHandling::Locate), &reference);
    eprintln!("default dt = {DEFAULT_DT_S:e} s: max |x - x_ref| = {e:.3e} m");
    assert!(e < 1e-11, "{e:e}");
    let e = final_err(
        &run_sine(DEFAULT_DT_S, SwitchHandling::Locate),
        &run_sine(2.5e-7, SwitchHandling::Locate),
    );
    assert!(e < 1e-10, "{e:e}");
}

use crate::workloads;

/// The adaptive compensator on the paper's plant along the 3 s triangle from rest, Ts = 1e-4, the
/// plant stepped at `dt`, every sample recorded, with the options `set` changes.
fn adaptive_triangle(
    dt: f64,
    set: impl Fn(&mut frictionlab_sim::LoopOptions),
) -> frictionlab_sim::LoopOutput<frictionlab_core::control::AdaptiveGmsState> {
    use frictionlab_sim::{LoopOptions, Plant};
    let ad = workloads::adaptive();
    let mut opts = LoopOptions {
        record_every: 1,
        dt_s: dt,
        ..LoopOptions::new(3.0)
    };
    set(&mut opts);
    workloads::from_rest(&Plant::paper(), &ad, &workloads::triangle(3.0), &opts).unwrap()
}

/// Taking 1/s from the local series changes the trajectory by round-off only. Two slow slips
/// where the series serves most steps (continuous PD along a 2 mm/s ramp, and 3 s of the adaptive
/// compensator on the triangle, whose six reversals break every block away and re-stick it),
/// each run both ways and compared at every step: the same switches, and x within 1e-15 m.
#[test]
fn stribeck_series_changes_only_round_off() {
    use frictionlab_sim::{Integrator, Plant, PlantState};
    let plant = Plant::paper();
    // continuous PD (k_P = 4e4, k_D = 200) along a 2 mm/s ramp from rest: breakaway, then 2 s of
    // slip inside the Stribeck region (V_S ≈ 1 mm/s)
    let push = |series: bool| {
        let mut integ = Integrator::new(4, DEFAULT_DT_S, SwitchHandling::Locate).unwrap();
        integ.set_stribeck_series(series);
        let mut state = PlantState::at_rest(4);
        integ.settle_modes(&plant, &mut state);
        let mut law = |t: f64, x: f64, v: f64| 4e4 * (2e-3 * t - x) + 200.0 * (2e-3 - v);
        let mut x = Vec::new();
        for k in 0..20_000 {
            let t = k as f64 * DEFAULT_DT_S;
            integ
                .advance(&plant, &mut state, t, t + DEFAULT_DT_S, &mut law)
                .unwrap();
            x.push(state.x());
        }
        (x, integ.counts().clone(), integ.series_steps(), integ.steps())
    };
    let ((xa, ca, used, steps), (xb, cb, none, _)) = (push(true), push(false));
    assert_eq!(ca, cb);
    assert_eq!(none, 0);
    assert!(used > steps / 2, "the series served {used} of {steps} steps");
    let d = max_abs_diff(&xa, &xb);
    println!(
        "PD ramp: series in {used} of {steps} steps, max |dx| = {d:e} m (x up to {:e} m)",
        xa[xa.len() - 1]
    );
    assert!(d < 1e-15, "{d:e}");

    // at dt = Ts and at dt = Ts/10, where the reversals get series centred ahead of the motion
    for dt in [1e-4, 1e-5] {
        let closed = |series: bool| adaptive_triangle(dt, |o| o.gms.stribeck_series = series);
        let (a, b) = (closed(true), closed(false));
        assert_eq!(a.counts, b.counts);
        assert!(a.counts.total() > 20, "{:?}", a.counts);
        let d = max_abs_diff(&a.recording.plant.x, &b.recording.plant.x);
        println!(
            "adaptive triangle, dt = {dt:e}: max |dx| = {d:e} m over {} samples",
            a.recording.plant.x.len()
        );
        assert!(d < 1e-15, "{d:e}");
    }
}

/// The closed loop's runs of reduced steps, which go on from sample to sample with the blocks
/// brought up to date only when a run ends, change round-off only: the same plant steps and switches,
/// x, v, u and the friction at every sample, and the final block forces, against steps taken one at
/// a time (the adaptive compensator on the triangle, at dt = Ts and dt = Ts/10).
#[test]
fn composed_runs_in_the_closed_loop_change_only_round_off() {
    for dt in [1e-4, 1e-5] {
        let closed = |composed: bool| adaptive_triangle(dt, |o| o.gms.composed_runs = composed);
        let (a, b) = (closed(true), closed(false));
        assert_eq!(a.counts, b.counts);
        assert_eq!(a.steps, b.steps);
        assert!(a.counts.total() > 20, "{:?}", a.counts);
        assert_eq!(a.recording.plant.flags, b.recording.plant.flags);
        let (ra, rb) = (&a.recording.plant, &b.recording.plant);
        let (dx, dv, du, df) = (
            max_abs_diff(&ra.x, &rb.x),
            max_abs_diff(&ra.v, &rb.v),
            max_abs_diff(&ra.u, &rb.u),
            max_abs_diff(&ra.friction, &rb.friction),
        );
        let dfi = max_abs_diff(a.final_plant.forces(), b.final_plant.forces());
        println!(
            "adaptive triangle, dt = {dt:e}: {} plant steps; max |dx| {dx:e} m, |dv| {dv:e} m/s, |du| {du:e} N, \
             |dF| {df:e} N over {} samples; final |dF_i| {dfi:e} N",
            a.steps,
            ra.x.len()
        );
        // x ~ 1e-3 m, v ~ 2e-3 m/s, u and F ~ 1 N
        assert!(dx < 1e-15 && dv < 1e-14 && du < 1e-9 && df < 1e-12 && dfi < 1e-12);
    }
}

/// The open-loop runs' composed steps, which go on from one input sample (or grid step) to the next
/// with the blocks brought up to date before every recorded sample, change round-off only: a held
/// force profile (one call per 30 ms segment) and continuous PD along a 3 Hz sine on a grid (one
/// call per step), recording every sample and every 7th, against steps taken one at a time. How
/// often a run is synced for the recorder changes nothing: every 7th row is bit for bit the row
/// recorded every time.
#[test]
fn composed_runs_in_open_loop_runs_change_only_round_off() {
    use frictionlab_sim::{run_state_feedback, run_zoh, Plant, PlantState, RunOptions};
    let plant = Plant::paper();
    let (t, u) = reversal_profile();
    let mut kept = Vec::new();
    for every in [1, 7] {
        let opts = |composed: bool| RunOptions {
            record_every: every,
            gms: frictionlab_sim::GmsOptions {
                composed_runs: composed,
                ..Default::default()
            },
            ..RunOptions::default()
        };
        let zoh = |composed| run_zoh(&plant, PlantState::at_rest(4), &t, &u, &opts(composed)).unwrap();
        let pd = |composed| {
            let mut law = pd_along_sine;
            run_state_feedback(&plant, PlantState::at_rest(4), 0.6, &mut law, &opts(composed)).unwrap()
        };
        for (name, a, b) in [("held force", zoh(true), zoh(false)), ("PD", pd(true), pd(false))] {
            assert_eq!(a.counts, b.counts, "{name}");
            assert_eq!(a.steps, b.steps, "{name}");
            assert!(a.counts.total() > 8, "{name}: {:?}", a.counts);
            let (ra, rb) = (&a.recording, &b.recording);
            assert_eq!(ra.t, rb.t);
            assert_eq!(ra.flags, rb.flags, "{name}");
            let (dx, dv, df) = (
                max_abs_diff(&ra.x, &rb.x),
                max_abs_diff(&ra.v, &rb.v),
                max_abs_diff(&ra.states, &rb.states),
            );
            let dfinal = max_abs_diff(a.final_state.forces(), b.final_state.forces());
            println!(
                "{name}, every {every}: {} steps, {} rows; max |dx| {dx:e} m, |dv| {dv:e} m/s, |dF_i| {df:e} N, \
                 final |dF_i| {dfinal:e} N",
                a.steps,
                ra.t.len()
            );
            assert!(dx < 1e-15 && dv < 1e-14 && df < 1e-12 && dfinal < 1e-12, "{name}");
            kept.push(a);
        }
    }
    // [zoh 1, pd 1, zoh 7, pd 7]: the rows of every 7th are those of every row
    for (full, dec) in [(&kept[0], &kept[2]), (&kept[1], &kept[3])] {
        let n = dec.recording.t.len();
        for (row, k) in (0..n - 1).map(|r| (r, 7 * r)) {
            assert_eq!(
                dec.recording.x[row].to_bits(),
                full.recording.x[k].to_bits(),
                "row {row}"
            );
            let f = |r: &frictionlab_sim::RunOutput, i: usize| r.recording.states[4 * i..4 * i + 4].to_vec();
            assert_eq!(f(dec, row), f(full, k), "row {row}");
        }
        assert_eq!(dec.final_state.y, full.final_state.y);
    }
}
