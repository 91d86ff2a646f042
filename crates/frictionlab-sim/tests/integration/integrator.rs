//! The GMS integrator's modes of working against each other (reduced steps, composed runs, block
//! by block), and what it says on bad input and at a blow-up.
use crate::common;

use frictionlab_core::friction::{BlockMode, Direction, Gms, InverseS, SlipLaw};
use frictionlab_core::stribeck::{ExponentialStribeck, Stribeck, StribeckCurve};
use frictionlab_sim::motion::run_motion;
use frictionlab_sim::*;
use proptest::prelude::*;

/// Unequal α_i, so that Al-Bender's slipping blocks have different time constants.
const UNEQUAL: [f64; 4] = [0.4, 0.3, 0.2, 0.1];

/// A 1 kg mass on four blocks (k = 1e4, 7e3, 5e3, 3e3 N/m, C = 24 N/s) with the given α, slip law
/// and curve, and a viscous term of 0.5 N s/m.
fn four_blocks(alpha: [f64; 4], law: SlipLaw, curve: ExponentialStribeck) -> Plant {
    let g: GmsModel = Gms::new(
        vec![1.0e4, 0.7e4, 0.5e4, 0.3e4],
        alpha.to_vec(),
        24.0,
        Stribeck::Exponential(curve),
    )
    .unwrap()
    .with_slip_law(law);
    Plant::new(1.0, g.with_viscous(0.5).unwrap()).unwrap()
}

/// A step on the four sums (x, v, Σ_slip F_i, Σ_stick F_i) is the same RK4 as a step block by block:
/// under PD tracking of a sine with reversals (stick-slip at each), both must take the same steps
/// and switches and agree to round-off on x, v and every F_i. With Al-Bender's law and unequal α,
/// slipping blocks have different time constants: only steps with at most one block slipping can be
/// reduced, fewer than half of them here.
#[test]
fn reduced_steps_agree_with_block_by_block() {
    let paper = ExponentialStribeck::paper();
    let cases = [
        ("paper", four_blocks([0.25; 4], SlipLaw::Paper, paper), true),
        (
            "paper, unequal alpha",
            four_blocks(UNEQUAL, SlipLaw::Paper, paper),
            true,
        ),
        (
            "Al-Bender, equal alpha",
            four_blocks([0.25; 4], SlipLaw::AlBender2005, paper),
            true,
        ),
        (
            "Al-Bender, unequal alpha",
            four_blocks(UNEQUAL, SlipLaw::AlBender2005, paper),
            false,
        ),
    ];
    for (name, plant, reducible) in cases {
        let mut law = common::pd_along_sine;
        let mut runs = [true, false].map(|on| {
            let mut integ = Integrator::new(4, 1e-4, SwitchHandling::Locate).unwrap();
            integ.set_reduced_steps(on);
            (integ, PlantState::at_rest(4))
        });
        let (mut dx, mut dv, mut df) = (0.0f64, 0.0f64, 0.0f64);
        for j in 0..6000 {
            let (t0, t1) = (j as f64 * 1e-4, (j + 1) as f64 * 1e-4);
            for (integ, state) in runs.iter_mut() {
                integ.advance(&plant, state, t0, t1, &mut law).unwrap();
            }
            let (a, b) = (&runs[0].1, &runs[1].1);
            dx = dx.max((a.x() - b.x()).abs());
            dv = dv.max((a.v() - b.v()).abs());
            for (fa, fb) in a.forces().iter().zip(b.forces()) {
                df = df.max((fa - fb).abs());
            }
            assert_eq!(a.modes, b.modes, "{name}: modes differ at t = {t1}");
        }
        let (on, off) = (&runs[0].0, &runs[1].0);
        println!(
            "{name}: {} steps, {} reduced, {} switches; max |dx| {dx:e} m, |dv| {dv:e} m/s, |dF_i| {df:e} N",
            on.steps(),
            on.reduced_steps(),
            on.counts().total()
        );
        assert_eq!(on.counts(), off.counts(), "{name}");
        assert_eq!(on.steps(), off.steps(), "{name}");
        assert!(on.counts().total() >= 8, "{name}: {:?}", on.counts());
        assert_eq!(off.reduced_steps(), 0);
        if reducible {
            assert!(
                on.reduced_steps() == on.steps(),
                "{name}: {} of {}",
                on.reduced_steps(),
                on.steps()
            );
        } else {
            assert!(
                on.reduced_steps() < on.steps() / 2,
                "{name}: {} of {}",
                on.reduced_steps(),
                on.steps()
            );
        }
        // x reaches 2e-4 m, v 4e-3 m/s and F_i 0.4 N: round-off accumulated over ~7000 steps (the
        // paper's case measures 1.1e-19 m, 1.7e-17 m/s, 4.4e-15 N; Al-Bender's stiffer blocks
        // 6.0e-19 m, 9.2e-17 m/s, 5.8e-14 N),
        // far below the truncation error of either
        assert!(
            dx <= 1e-18 && dv <= 1e-16 && df <= 1e-13,
            "{name}: {dx:e} {dv:e} {df:e}"
        );
    }
}

/// Runs of reduced steps composed over the sub-steps of one `advance` (10 and 200 here) agree with
/// the same steps taken one at a time, block by block and reduced: the same steps and switches, and
/// x, v and every F_i to round-off. (With 200, blocks stick and break away inside a call, so a run
/// that missed a breakaway would show.)
#[test]
fn composed_runs_agree_with_steps_one_at_a_time() {
    let paper = ExponentialStribeck::paper();
    // σ_S = 2: no onset singularity, so no graded steps stop a run before a velocity zero
    let smooth = ExponentialStribeck::new(0.2, 1.05, 98e-5, 2.0).unwrap();
    let cases = [
        ("paper", four_blocks([0.25; 4], SlipLaw::Paper, paper)),
        ("paper, unequal alpha", four_blocks(UNEQUAL, SlipLaw::Paper, paper)),
        (
            "Al-Bender, equal alpha",
            four_blocks([0.25; 4], SlipLaw::AlBender2005, paper),
        ),
        ("paper, sigma_S = 2", four_blocks(UNEQUAL, SlipLaw::Paper, smooth)),
    ];
    for ((name, plant), call_s) in cases.iter().flat_map(|c| [(c.clone(), 1e-3f64), (c.clone(), 2e-2)]) {
        let mut law = common::pd_along_sine;
        // composed; reduced one at a time; block by block
        let mut runs = [(true, true), (true, false), (false, false)].map(|(reduce, compose)| {
            let mut integ = Integrator::new(4, 1e-4, SwitchHandling::Locate).unwrap();
            integ.set_reduced_steps(reduce);
            integ.set_composed_runs(compose);
            (integ, PlantState::at_rest(4))
        });
        let (mut dx, mut dv, mut df) = ([0.0f64; 2], [0.0f64; 2], [0.0f64; 2]);
        for j in 0..(0.6 / call_s).round() as usize {
            let (t0, t1) = (j as f64 * call_s, (j + 1) as f64 * call_s);
            for (integ, state) in runs.iter_mut() {
                integ.advance(&plant, state, t0, t1, &mut law).unwrap();
            }
            let a = &runs[0].1;
            for (c, (_, b)) in runs[1..].iter().enumerate() {
                dx[c] = dx[c].max((a.x() - b.x()).abs());
                dv[c] = dv[c].max((a.v() - b.v()).abs());
                for (fa, fb) in a.forces().iter().zip(b.forces()) {
                    df[c] = df[c].max((fa - fb).abs());
                }
                assert_eq!(a.modes, b.modes, "{name}: modes differ at t = {t1}");
            }
        }
        let on = &runs[0].0;
        println!(
            "{name}, {call_s} s a call: {} steps, {} composed, {} switches; against one at a time: max |dx| {:e} m, |dv| {:e} m/s, \
             |dF_i| {:e} N; against block by block: {:e} m, {:e} m/s, {:e} N",
            on.steps(),
            on.composed_steps(),
            on.counts().total(),
            dx[0],
            dv[0],
            df[0],
            dx[1],
            dv[1],
            df[1]
        );
        for (other, _) in &runs[1..] {
            assert_eq!(on.counts(), other.counts(), "{name}");
            assert_eq!(on.steps(), other.steps(), "{name}");
            assert_eq!(other.composed_steps(), 0);
        }
        assert!(on.counts().total() >= 8, "{name}: {:?}", on.counts());
        assert!(
            on.composed_steps() > on.steps() / 2,
            "{name}: {} of {}",
            on.composed_steps(),
            on.steps()
        );
        // round-off, far below the truncation error: x reaches 2e-4 m, v 4e-3 m/s, F_i 0.4 N, so these
        // are 1e-14, 1.2e-13 and 1.2e-12 relative after ~7000 steps (the runs carry G and Q from step
        // to step where the steps one at a time add up the blocks; Al-Bender's stiff blocks measure
        // 9.5e-19 m, 1.8e-16 m/s, 1.0e-13 N). A wrong composition errs by 1e-6 or more.
        for c in 0..2 {
            assert!(
                dx[c] <= 2e-18 && dv[c] <= 5e-16 && df[c] <= 5e-13,
                "{name}: {} {} {}",
                dx[c],
                dv[c],
                df[c]
            );
        }
    }
}

#[test]
fn bad_inputs_are_named() {
    let plant = Plant::paper();
    let e = run_zoh(
        &plant,
        PlantState::at_rest(4),
        &[0.0, 0.1, 0.1],
        &[0.0; 3],
        &RunOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("t[2]"), "{e}");
    let e = run_zoh(
        &plant,
        PlantState::at_rest(4),
        &[0.0, 0.1],
        &[0.0, f64::NAN],
        &RunOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("u[1]"), "{e}");
    let e = run_zoh(
        &plant,
        PlantState::at_rest(4),
        &[0.0, 0.1],
        &[0.0],
        &RunOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("u"), "{e}");
    for dt in [0.0, -1e-4, f64::NAN, f64::INFINITY] {
        let o = RunOptions {
            dt_s: dt,
            ..RunOptions::default()
        };
        let e = run_zoh(&plant, PlantState::at_rest(4), &[0.0, 0.1], &[0.0, 0.0], &o).unwrap_err();
        assert!(e.to_string().starts_with("invalid dt"), "{e}");
    }
    let o = RunOptions {
        record_every: 0,
        ..RunOptions::default()
    };
    assert!(run_zoh(&plant, PlantState::at_rest(4), &[0.0, 0.1], &[0.0, 0.0], &o).is_err());
    assert!(run_zoh(
        &plant,
        PlantState::at_rest(3),
        &[0.0, 0.1],
        &[0.0, 0.0],
        &RunOptions::default()
    )
    .is_err());
    let e = PlantState::sticking(&plant, 0.0, 0.0, &[1.0, 0.0, 0.0, 0.0]).unwrap_err();
    assert!(e.to_string().contains("initial forces[0]"), "{e}");
    assert_eq!(Plant::new(-1.0, paper_friction()).unwrap_err().field, "mass_kg");
    assert_eq!(Plant::new(f64::NAN, paper_friction()).unwrap_err().field, "mass_kg");
    let e = run_motion(&paper_friction(), &[0.0, 1.0], &[0.0, f64::INFINITY], None).unwrap_err();
    assert!(e.to_string().contains("x[1]"), "{e}");
}

#[test]
fn a_blow_up_says_when() {
    // s*(v) = 1 − 1000|v| reaches zero at 1 mm/s: the slip law divides by zero there
    use frictionlab_core::stribeck::PolynomialStribeck;
    let g: GmsModel = Gms::new(
        vec![1e4],
        vec![1.0],
        24.0,
        Stribeck::Polynomial(PolynomialStribeck::new(vec![1.0, -1000.0], None).unwrap()),
    )
    .unwrap();
    let plant = Plant::new(1.0, g).unwrap();
    let e = run_zoh(
        &plant,
        PlantState::at_rest(1),
        &[0.0, 1.0],
        &[3.0, 3.0],
        &RunOptions::default(),
    )
    .unwrap_err();
    match &e {
        SimError::StribeckNotPositive { t_s, speed_m_per_s, .. } => {
            assert!(*t_s > 0.0 && *t_s < 1.0);
            assert!(*speed_m_per_s >= 1e-3 * (1.0 - 1e-9));
        }
        other => panic!("expected a non-positive curve error, got {other}"),
    }
    assert!(e.to_string().contains("t = "), "{e}");
    // an unstable plant blows up, and says when: negative damping from a huge viscous... instead
    // a force input that grows without bound overflows the state
    let plant = Plant::paper();
    let e = run_function(
        &plant,
        PlantState::at_rest(4),
        1.0,
        &mut |t: f64| (800.0 * t).exp(),
        &RunOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, SimError::NonFinite { .. }), "{e}");
    assert!(e.to_string().contains("became non-finite at t ="), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
    /// The integrator's frozen-mode rates are the rate law as written: bit for bit with the paper's
    /// law, within an ulp with Al-Bender's; and, with 1/s from a series centred up to 1e-3 away,
    /// within the few ulp that evaluating s itself rounds to.
    #[test]
    fn frozen_rates_are_the_force_rates(
        v in -1e-2f64..1e-2,
        forces in proptest::collection::vec(-0.3f64..0.3, 4),
        modes in proptest::collection::vec(0u8..3, 4),
        al_bender in any::<bool>(),
        offset in -1e-3f64..1e-3,
    ) {
        let law = if al_bender { frictionlab_core::friction::SlipLaw::AlBender2005 } else { frictionlab_core::friction::SlipLaw::Paper };
        let g = paper_friction().with_slip_law(law);
        let modes: Vec<BlockMode> = modes
            .iter()
            .map(|&m| match m {
                0 => BlockMode::Stick,
                1 => BlockMode::Slip(Direction::Positive),
                _ => BlockMode::Slip(Direction::Negative),
            })
            .collect();
        let mut want = [0.0; 4];
        g.force_rates(v, &forces, &modes, &mut want);
        let mut coef = [[0.0; 4]; 4];
        let any_slip = g.freeze(&modes, &mut coef);
        let inv_s = if any_slip { InverseS::Evaluate } else { InverseS::Unused };
        let mut got = [0.0; 4];
        g.frozen_rates(v, &forces, &coef, inv_s, &mut got);
        // d C (1 − F/(α s)): one rounding of F/(α s) ≤ 6 apart, scaled by C = 24
        let al_bender_tol = 4.0 * f64::EPSILON * 24.0 * 7.0;
        for (w, x) in want.iter().zip(&got) {
            if al_bender {
                prop_assert!((w - x).abs() <= al_bender_tol, "{} vs {}", w, x);
            } else {
                prop_assert!(w == x, "{} vs {}", w, x);
            }
        }
        if let Some(series) = g.curve().reciprocal_series(v.abs() * (1.0 + offset)) {
            g.frozen_rates(v, &forces, &coef, InverseS::Series(&series), &mut got);
            // C (1/α) |F| (1/F_C) times 16 ulp of 1/s
            let series_tol = 24.0 * 4.0 * 0.3 / 0.2 * 16.0 * f64::EPSILON + al_bender_tol;
            for (w, x) in want.iter().zip(&got) {
                prop_assert!((w - x).abs() <= series_tol, "{} vs {}", w, x);
            }
        }
    }
}

#[test]
fn a_velocity_zero_just_beyond_the_jump_floor_is_reached() {
    // Caught in an hour-long closed loop (adaptive compensator, random steps, seed 3, t = 727 s):
    // three blocks slipping, the mass reaching a velocity zero 1.6e-10 s ahead, just beyond the
    // 1000-ulp(t) floor on how close a step may jump to a zero. (t + τ) − t rounded below τ, so the
    // step refined towards the zero while the grading judged it close enough to jump: no progress,
    // then "more than 256 switches". The state and force are the run's, to the last digit.
    let plant = Plant::paper();
    let pos = BlockMode::Slip(Direction::Positive);
    let mut state = PlantState {
        y: vec![
            -3.482108615801315e-5,
            4.358887562555281e-13,
            0.12103209414818752,
            0.11987100470181285,
            0.11909720701903999,
            0.09930645234450083,
        ],
        modes: vec![pos, pos, pos, BlockMode::Stick],
    };
    let mut integ = Integrator::for_plant(&plant, 1e-4, SwitchHandling::Locate).unwrap();
    let (t0, t1) = (727.054489942957, 727.0545);
    integ
        .advance(&plant, &mut state, t0, t1, &mut |_, _, _| 4.566059645363374e-1)
        .unwrap();
    // the slipping blocks stick at the zero, and the net force (−2.7e-3 N) turns the mass back
    assert!(state.modes.iter().all(|m| m.is_stick()), "{:?}", state.modes);
    assert!(state.y[1] < 0.0 && state.y[1] > -1e-7, "v = {}", state.y[1]);
}
