//! The integrator keeps its order across friction-mode switches.
mod common;
use common::*;
use frictionlab_sim::{SwitchHandling, DEFAULT_DT_S};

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
