//! The friction-model abstraction: the generic integrator against GMS's own, and a model defined
//! in one place run through the generic runs.
#![allow(clippy::needless_range_loop)]
use crate::common;

use frictionlab_core::friction::{FrictionModel, Gms, Label};
use frictionlab_core::stribeck::{ExponentialStribeck, Stribeck};
use frictionlab_sim::*;

/// Drives `S` through the ZOH force profile of [`common::reversal_profile`] on `plant` with steps
/// of `dt`: the state at every profile time, and the integrator.
fn through_profile<S: Stepper<GmsModel>>(plant: &Plant, dt: f64) -> (Vec<PlantState>, S) {
    let (t, u) = common::reversal_profile();
    let mut integ = S::for_plant(plant, dt, SwitchHandling::Locate).unwrap();
    let mut state = plant.rest_state();
    integ.settle_modes(plant, &mut state);
    let mut out = vec![state.clone()];
    for k in 0..t.len() - 1 {
        let uk = u[k];
        integ
            .advance(plant, &mut state, t[k], t[k + 1], &mut |_, _, _| uk)
            .unwrap();
        integ.sync(&mut state);
        out.push(state.clone());
    }
    (out, integ)
}

/// The generic integrator, written over the trait's rates and switching functions alone, gives GMS's
/// solution: the same switches, and states that agree to the accuracy of RK4 at that step. (The
/// curve has no onset singularity, shape 2, so neither integrator grades its steps.)
#[test]
fn the_generic_integrator_reproduces_gms_own() {
    let g: GmsModel = Gms::new(
        vec![1e4, 7e3, 5e3, 3e3],
        vec![0.25; 4],
        24.0,
        Stribeck::Exponential(ExponentialStribeck::new(0.2, 1.05, 1e-3, 2.0).unwrap()),
    )
    .unwrap();
    let plant = Plant::new(1.0, g).unwrap();
    let (own, own_integ) = through_profile::<Integrator>(&plant, 1e-5);
    let (gen, gen_integ) = through_profile::<HybridRk4>(&plant, 1e-5);
    assert!(Stepper::counts(&own_integ).total() > 20, "the profile sticks and slips");
    assert_eq!(Stepper::counts(&own_integ), Stepper::<GmsModel>::counts(&gen_integ));
    let mut worst = [0.0f64; 2];
    for (a, b) in own.iter().zip(&gen) {
        assert_eq!(a.modes, b.modes);
        worst[0] = worst[0].max((a.x() - b.x()).abs());
        worst[1] = worst[1].max(common::max_abs_diff(a.z(), b.z()));
    }
    println!(
        "generic vs GMS integrator, dt = 1e-5: |Δx| ≤ {:.2e} m, |ΔF_i| ≤ {:.2e} N",
        worst[0], worst[1]
    );
    assert!(worst[0] < 1e-12 && worst[1] < 1e-9, "{worst:?}");
}

/// The least model: viscous friction `F = c v`, no internal state, no modes.
#[derive(Debug, Clone, PartialEq)]
struct Viscous {
    c_n_s_per_m: f64,
}

impl FrictionModel for Viscous {
    modeless_model_items!();
    fn states(&self) -> usize {
        0
    }
    fn friction(&self, v: f64, _: &[f64]) -> f64 {
        self.c_n_s_per_m * v
    }
    fn rates(&self, _: f64, _: &[f64], _: &[()], _: &mut [f64]) {}
    fn state_label(&self, _: usize) -> Label {
        Label { stem: "", index: None }
    }
}

impl Simulate for Viscous {
    type Stepper = HybridRk4;
}

/// A new model is one `impl`: the open-loop run, the recorder and the closed loop take it as they
/// take GMS. Under a held force the mass-damper has `v = (u/c)(1 − e^{−ct/m})`.
#[test]
fn a_model_defined_elsewhere_runs_through_the_generic_runs() {
    let (m, c, u) = (2.0, 5.0, 1.5);
    let plant = Plant::new(m, Viscous { c_n_s_per_m: c }).unwrap();
    let t: Vec<f64> = (0..=100).map(|k| 0.01 * k as f64).collect();
    let us = vec![u; t.len()];
    let out = run_zoh(&plant, plant.rest_state(), &t, &us, &RunOptions::default()).unwrap();
    let exact_v = |t: f64| u / c * (1.0 - (-c * t / m).exp());
    let exact_x = |t: f64| u / c * (t - m / c * (1.0 - (-c * t / m).exp()));
    let r = &out.recording;
    assert_eq!((r.n_states, r.n_modes, r.states.len(), r.flags.len()), (0, 0, 0, 0));
    for k in 0..t.len() {
        assert!((r.v[k] - exact_v(t[k])).abs() < 1e-13, "v at {}", t[k]);
        assert!((r.x[k] - exact_x(t[k])).abs() < 1e-13, "x at {}", t[k]);
        assert!((r.friction[k] - c * r.v[k]).abs() < 1e-15);
    }
    // and in closed loop, under PD
    let pd = frictionlab_core::control::Pid::new(400.0, 0.0, 40.0, None).unwrap();
    let reference = Reference::Step {
        amplitude_m: 1e-3,
        at_s: 0.0,
    };
    let lo = run_closed_loop(
        &plant,
        plant.rest_state(),
        &pd,
        frictionlab_core::control::Controller::initial_state(&pd),
        &reference,
        &LoopOptions::new(2.0),
        |_, _, _, _, _| {},
        |_| true,
    )
    .unwrap();
    // PD on a viscous mass settles on the step with no steady-state error
    assert!((lo.final_plant.x() - 1e-3).abs() < 1e-9, "{}", lo.final_plant.x());
}

/// Terms around a model: no terms on GMS (through the generic integrator, as every model with terms
/// runs) is GMS bit for bit, and the wrapper's position state is the plant's own position.
#[test]
fn no_terms_around_gms_is_gms_and_the_terms_position_is_the_plants() {
    use frictionlab_core::friction::{Terms, WithTerms};
    let plant = Plant::paper();
    let wrapped = Plant::new(1.0, WithTerms::new(paper_friction(), Terms::none()).unwrap()).unwrap();
    let (t, u) = common::reversal_profile();
    let opts = RunOptions {
        dt_s: 1e-5,
        ..RunOptions::default()
    };
    let mut generic = HybridRk4::for_plant(&plant, 1e-5, SwitchHandling::Locate).unwrap();
    let mut a = plant.rest_state();
    generic.settle_modes(&plant, &mut a);
    let b = run_zoh(&wrapped, wrapped.rest_state(), &t, &u, &opts).unwrap();
    for k in 0..t.len() - 1 {
        let uk = u[k];
        generic
            .advance(&plant, &mut a, t[k], t[k + 1], &mut |_, _, _| uk)
            .unwrap();
    }
    let fin = &b.final_state;
    assert_eq!(a.x().to_bits(), fin.x().to_bits());
    assert_eq!(a.z(), &fin.z()[..4]);
    assert_eq!(
        fin.z()[4].to_bits(),
        fin.x().to_bits(),
        "the terms' position is the plant's"
    );
    assert!(
        (fin.z()[5] - t[t.len() - 1]).abs() < 1e-12,
        "the terms' time is the run's"
    );
}

/// Under prescribed motion the force is the scaled model plus the terms at each sample's position and
/// time, from wherever and whenever the motion starts.
#[test]
fn terms_under_prescribed_motion_are_exact_at_the_samples() {
    use frictionlab_core::friction::{Dahl, Terms, WithTerms};
    let d = Dahl::new(2e4, 0.8, 0.1).unwrap();
    let mut terms = Terms::none();
    terms.offset_n = -0.3;
    terms.viscous_asymmetry_n_s_per_m = 5.0;
    terms.map_period_m = 2e-3;
    terms.map_values = &[0.0, 0.05]; // a_1, b_1
    terms.drift_amplitude = -0.25;
    terms.drift_time_constant_s = 0.5;
    let w = WithTerms::new(d, terms).unwrap();
    let t: Vec<f64> = (0..=2000).map(|k| 3.0 + k as f64 * 1e-3).collect();
    let x: Vec<f64> = t.iter().map(|&s| 0.01 + 1e-3 * (6.0 * s).sin()).collect();
    let plain = motion::run_motion(&d, &t, &x, None).unwrap();
    let with = motion::run_motion(&w, &t, &x, None).unwrap();
    for k in 1..t.len() {
        let want = terms.level(t[k]) * plain.friction[k] + terms.added(with.v[k], x[k]);
        assert!(
            (with.friction[k] - want).abs() < 1e-12,
            "sample {k}: {} vs {want}",
            with.friction[k]
        );
        assert!((with.states[3 * k + 1] - x[k]).abs() < 1e-15 && (with.states[3 * k + 2] - t[k]).abs() < 1e-12);
    }
}

/// An offset on a body with true stiction: held while it is below the static level, sliding once it
/// exceeds it.
#[test]
fn an_offset_the_static_model_can_hold_is_held_and_one_it_cannot_is_not() {
    use frictionlab_core::friction::{Static, Terms, WithTerms};
    let curve: Stribeck<Vec<f64>> = Stribeck::Exponential(ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap());
    for (offset, moves) in [(1.0, false), (2.0, true)] {
        let mut terms = Terms::none();
        terms.offset_n = offset;
        let plant = Plant::new(
            1.0,
            WithTerms::new(Static::new(curve.clone(), 0.0).unwrap(), terms).unwrap(),
        )
        .unwrap();
        let out = run_zoh(
            &plant,
            plant.rest_state(),
            &[0.0, 0.5],
            &[0.0, 0.0],
            &RunOptions::default(),
        )
        .unwrap();
        let x = out.final_state.x();
        assert_eq!(x != 0.0, moves, "offset {offset}: x = {x}");
        if moves {
            assert!(x < 0.0, "the offset pushes it backward: x = {x}");
        } else {
            assert_eq!(
                *out.recording.friction.last().unwrap(),
                0.0,
                "held: friction and offset balance u = 0"
            );
        }
    }
}
