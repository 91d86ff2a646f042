//! Properties that follow from the GMS model itself, checked against the simulator.
use crate::common;

use frictionlab_core::friction::{BlockMode, Direction, Gms};
use frictionlab_core::stribeck::{ExponentialStribeck, Stribeck, StribeckCurve};
use frictionlab_sim::motion::run_motion;
use frictionlab_sim::*;
use proptest::prelude::*;

const SUM_K: f64 = 1.0e4 + 0.7e4 + 0.5e4 + 0.3e4;

#[test]
fn pure_sticking_is_a_spring_with_the_analytic_period() {
    let plant = Plant::paper();
    // amplitude v0/ω ≈ 6.3 µm keeps every block far below its threshold (≥ 26 µm for block 1)
    let v0 = 1e-3;
    let state = PlantState::sticking(&plant, 0.0, v0, &[0.0; 4]).unwrap();
    let opts = RunOptions {
        dt_s: 1e-5,
        record_every: 1,
        handling: SwitchHandling::Locate,
        ..RunOptions::default()
    };
    let out = run_function(&plant, state, 0.2, &mut |_| 0.0, &opts).unwrap();
    assert_eq!(out.counts.total(), 0, "nothing may switch");
    let r = &out.recording;
    // upward zero crossings of x, linearly interpolated
    let mut ups = vec![];
    for k in 1..r.len() {
        if r.x[k - 1] < 0.0 && r.x[k] >= 0.0 {
            ups.push(r.t[k - 1] + (r.t[k] - r.t[k - 1]) * (-r.x[k - 1]) / (r.x[k] - r.x[k - 1]));
        }
    }
    let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    let analytic = 2.0 * std::f64::consts::PI * (plant.mass_kg() / SUM_K).sqrt();
    assert!(ups.len() >= 4);
    // linear interpolation of a sine over 1e-5 s limits this comparison to ~1e-7 relative
    assert!(
        ((period - analytic) / analytic).abs() < 1e-6,
        "period {period} vs {analytic}"
    );
    let amp = r.x.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(((amp - v0 / (SUM_K).sqrt()) / amp).abs() < 1e-4, "amplitude {amp}");
    // each sticking block is a spring: F_i = k_i x throughout
    for k in 0..r.len() {
        assert!((r.states[4 * k] - 1e4 * r.x[k]).abs() < 1e-12);
    }
}

/// RK4 on eq. (4) alone, written here independently of the crate.
fn integrate_slip_law(alpha: f64, c: f64, s: f64, dir: f64, f0: f64, t: f64) -> f64 {
    let n = 100_000;
    let h = t / n as f64;
    let rate = |f: f64| c * (alpha * dir - f / s);
    let mut f = f0;
    for _ in 0..n {
        let k1 = rate(f);
        let k2 = rate(f + 0.5 * h * k1);
        let k3 = rate(f + 0.5 * h * k2);
        let k4 = rate(f + h * k3);
        f += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    f
}

#[test]
fn slipping_block_relaxes_to_alpha_s_with_time_constant_s_over_c() {
    let model = paper_friction();
    let curve = ExponentialStribeck::paper();
    // 4 ms at 5 mm/s (20 µm) breaks every block away (block 4 needs 18.7 µm); then 2 mm/s for 0.3 s
    let (v1, v2, t1) = (5e-3, 2e-3, 4e-3);
    let mut ts = vec![0.0, t1];
    let mut xs = vec![0.0, v1 * t1];
    for k in 1..=300 {
        ts.push(t1 + k as f64 * 1e-3);
        xs.push(v1 * t1 + v2 * k as f64 * 1e-3);
    }
    let out = run_motion(&model, &ts, &xs, None).unwrap();
    let s2 = curve.eval(v2);
    let tau = s2 / 24.0;
    for i in 0..4 {
        let f_start = out.states[4 + i];
        assert!(!out.flags[4 + i], "block {i} slips after 20 µm at 5 mm/s");
        let target = 0.25 * s2;
        // at t = τ after the speed change, 1/e of the gap is left
        let k_tau = (tau / 1e-3).round() as usize;
        let elapsed = k_tau as f64 * 1e-3;
        let want = target + (f_start - target) * (-elapsed / tau).exp();
        let got = out.states[4 * (1 + k_tau) + i];
        assert!((got - want).abs() < 1e-12, "block {i}: {got} vs {want}");
        // and an independent integration of eq. (4) agrees
        let ode = integrate_slip_law(0.25, 24.0, s2, 1.0, f_start, elapsed);
        assert!((got - ode).abs() < 1e-12, "block {i}: exact {got} vs RK4 {ode}");
        // after 300 ms ≫ τ ≈ 28 ms the block holds α s(v) sgn(v)
        assert!((out.states[4 * 301 + i] - target).abs() < 1e-6);
    }
}

#[test]
fn the_integrator_and_the_exact_solution_agree_on_the_slip_law() {
    // The plant's RHS (force_rates) against the closed form (advance_at_constant_velocity).
    let g = paper_friction();
    let v = 3e-3;
    let mut f = [0.0; 4];
    let mut modes = [BlockMode::Stick; 4];
    g.advance_at_constant_velocity(v, 0.05, &mut f, &mut modes, |_, _| {});
    let f0 = f;
    let mut exact = f;
    let mut m2 = modes;
    g.advance_at_constant_velocity(v, 0.02, &mut exact, &mut m2, |_, _| {});
    let mut num = f0;
    let (n, h) = (20_000, 0.02 / 20_000.0);
    let mut rate = [0.0; 4];
    for _ in 0..n {
        // explicit midpoint suffices at this step size
        g.force_rates(v, &num, &modes, &mut rate);
        let mid: Vec<f64> = num.iter().zip(&rate).map(|(f, r)| f + 0.5 * h * r).collect();
        g.force_rates(v, &mid, &modes, &mut rate);
        for i in 0..4 {
            num[i] += h * rate[i];
        }
    }
    for i in 0..4 {
        assert!((num[i] - exact[i]).abs() < 1e-9, "{i}: {} vs {}", num[i], exact[i]);
    }
    assert!(modes.iter().all(|m| *m == BlockMode::Slip(Direction::Positive)));
}

fn slipping_bound_holds(levels: &[f64], durations_ms: &[u32]) -> Result<(), TestCaseError> {
    let plant = Plant::paper();
    let mut t = vec![0.0];
    for d in durations_ms {
        t.push(t[t.len() - 1] + *d as f64 * 1e-3);
    }
    let mut u = levels.to_vec();
    u.push(0.0);
    // record at every 1e-4 s so slipping phases are well sampled
    let mut tf = vec![];
    let mut uf = vec![];
    for k in 0..t.len() - 1 {
        let n = ((t[k + 1] - t[k]) / 1e-4).round() as usize;
        for j in 0..n {
            tf.push(t[k] + j as f64 * 1e-4);
            uf.push(u[k]);
        }
    }
    tf.push(t[t.len() - 1]);
    uf.push(0.0);
    let out = run_zoh(&plant, PlantState::at_rest(4), &tf, &uf, &RunOptions::default()).unwrap();
    let r = &out.recording;
    let bound = 0.25 * 1.05 * (1.0 + 1e-12);
    for k in 0..r.len() {
        for i in 0..4 {
            let f = r.states[4 * k + i];
            // Lemma 1 in slipping; in sticking |F_i| ≤ α_i s(v) ≤ α_i F_S by the switching rule
            prop_assert!(f.abs() <= bound, "t = {}, block {i}: |F| = {} > α F_S", r.t[k], f.abs());
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    /// Lemma 1, eq. (10): |F_i| ≤ α_i F_S in slipping, for any force input.
    #[test]
    fn lemma_1_bound_on_slipping_forces(
        levels in proptest::collection::vec(-3.0f64..3.0, 8),
        durations_ms in proptest::collection::vec(1u32..40, 8),
    ) {
        slipping_bound_holds(&levels, &durations_ms)?;
    }
}

/// A triangle in x through the given turning points at constant speed, sampled every `dx`.
fn triangle(points: &[f64], speed: f64, dx: f64) -> (Vec<f64>, Vec<f64>) {
    let mut t = vec![0.0];
    let mut x = vec![points[0]];
    for w in points.windows(2) {
        let n = ((w[1] - w[0]).abs() / dx).ceil() as usize;
        for j in 1..=n {
            let xi = w[0] + (w[1] - w[0]) * j as f64 / n as f64;
            t.push(t[t.len() - 1] + (xi - x[x.len() - 1]).abs() / speed);
            x.push(xi);
        }
    }
    (t, x)
}

#[test]
fn hysteresis_has_nonlocal_memory_and_inner_loops_close() {
    let g = paper_friction();
    // at 0.1 mm/s the thresholds α_i s(v) are 0.23 N: blocks break away after 23, 33, 46 and
    // 77 µm of travel from F = 0, so with A = 60 µm the ±A sweeps (120 µm) break every block
    let a = 60e-6;
    // outer path: 0 → +A → −A → +A; inner path adds a reversal −A/3 → +A/3 → −A/3 on the way down
    let speed = 1e-4;
    let (t_outer, x_outer) = triangle(&[0.0, a, -a, a], speed, 1e-8);
    let (t_inner, x_inner) = triangle(&[0.0, a, -a / 3.0, a / 3.0, -a / 3.0, -a, a], speed, 1e-8);
    let outer = run_motion(&g, &t_outer, &x_outer, None).unwrap();
    let inner = run_motion(&g, &t_inner, &x_inner, None).unwrap();
    // after the inner loop has closed (back at −A/3, heading down), friction is on the outer
    // curve again: compare at the same x on the descending branch below −A/3
    let probe = -2.0 * a / 3.0;
    let on_descending = |x: &[f64], f: &[f64], skip_to: f64| -> f64 {
        let start = x.iter().position(|&xi| (xi - skip_to).abs() < 1e-12).unwrap();
        let k = (start..x.len()).find(|&k| x[k] <= probe).unwrap();
        f[k]
    };
    let f_outer = on_descending(&x_outer, &outer.friction, -a / 3.0);
    // in the inner path, the second visit of −A/3 ends the inner loop
    let visits: Vec<usize> = (0..x_inner.len())
        .filter(|&k| (x_inner[k] + a / 3.0).abs() < 1e-12)
        .collect();
    assert!(visits.len() >= 2);
    let k2 = (visits[1]..x_inner.len()).find(|&k| x_inner[k] <= probe).unwrap();
    let f_inner = inner.friction[k2];
    assert!(
        (f_outer - f_inner).abs() < 1e-9,
        "return-point memory: {f_outer} vs {f_inner}"
    );
    // memory is non-local: descending through x = 0 from +A (first descent) and from +A/3 (inside
    // the inner loop), same x, same direction, the friction differs by the reversal point
    let first_zero_down = (1..x_inner.len())
        .find(|&k| x_inner[k - 1] > 0.0 && x_inner[k] <= 0.0)
        .unwrap();
    let top_inner = (visits[0]..x_inner.len())
        .find(|&k| (x_inner[k] - a / 3.0).abs() < 1e-12)
        .unwrap();
    let second_zero_down = (top_inner + 1..x_inner.len())
        .find(|&k| x_inner[k - 1] > 0.0 && x_inner[k] <= 0.0)
        .unwrap();
    let gap = (inner.friction[first_zero_down] - inner.friction[second_zero_down]).abs();
    assert!(
        gap > 0.05,
        "friction at x = 0 going down must depend on the last reversal: gap {gap}"
    );
    // friction does non-negative work over the closed outer cycle −A → +A → −A
    for out in [&outer, &inner] {
        let x = if std::ptr::eq(out, &outer) { &x_outer } else { &x_inner };
        let w: f64 = (1..x.len())
            .map(|k| 0.5 * (out.friction[k] + out.friction[k - 1]) * (x[k] - x[k - 1]))
            .sum();
        assert!(w > 0.0, "dissipated energy {w}");
    }
}

#[test]
fn dissipation_is_non_negative_over_sinusoidal_cycles() {
    let g: GmsModel = Gms::new(
        vec![2e4, 1e4, 5e3],
        vec![0.5, 0.3, 0.2],
        40.0,
        Stribeck::Exponential(ExponentialStribeck::new(0.3, 0.8, 2e-3, 1.3).unwrap()),
    )
    .unwrap();
    for (amp, freq) in [(2e-6, 1.0), (5e-5, 2.0), (1e-3, 5.0)] {
        let n = 20_000;
        let t: Vec<f64> = (0..=n).map(|k| 2.0 / freq * k as f64 / n as f64).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| amp * (2.0 * std::f64::consts::PI * freq * t).sin())
            .collect();
        let out = run_motion(&g, &t, &x, None).unwrap();
        // work over the second full cycle
        let w: f64 = (n / 2 + 1..=n)
            .map(|k| 0.5 * (out.friction[k] + out.friction[k - 1]) * (x[k] - x[k - 1]))
            .sum();
        assert!(w >= -1e-15, "amp {amp}: W = {w}");
    }
}

/// Splitting every block into two with half its stiffness and half its fraction gives each half
/// exactly half the force, so the same friction: N and 2N blocks must trace the same trajectory
/// (1 against 2, 2 against 4, 3 against 6 and 4 against 8 blocks, under a sine with reversals).
#[test]
fn split_blocks_trace_the_same_trajectory() {
    let k_all = [1.0e4, 0.7e4, 0.5e4];
    let run = |k: &[f64], alpha: &[f64]| {
        let g: GmsModel = Gms::new(
            k.to_vec(),
            alpha.to_vec(),
            24.0,
            Stribeck::Exponential(ExponentialStribeck::paper()),
        )
        .unwrap();
        let plant = Plant::new(1.0, g).unwrap();
        let opts = RunOptions::default();
        let mut u = |t: f64| 1.3 * (2.0 * std::f64::consts::PI * 6.0 * t).sin();
        run_function(&plant, PlantState::at_rest(k.len()), 0.4, &mut u, &opts).unwrap()
    };
    for n in 1..=4usize {
        let k: Vec<f64> = (0..n).map(|i| if i < 3 { k_all[i] } else { 0.3e4 }).collect();
        let alpha = vec![1.0 / n as f64; n];
        let k2: Vec<f64> = k.iter().flat_map(|&ki| [0.5 * ki, 0.5 * ki]).collect();
        let alpha2: Vec<f64> = alpha.iter().flat_map(|&a| [0.5 * a, 0.5 * a]).collect();
        let (a, b) = (run(&k, &alpha), run(&k2, &alpha2));
        assert!(a.counts.total() > 4, "N = {n}: {:?}", a.counts);
        assert_eq!(a.counts.total() * 2, b.counts.total(), "N = {n}");
        let d = common::max_err(&a, &b);
        let scale = a.recording.x.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        println!("N = {n} against {}: max |dx| = {d:e} m (|x| up to {scale:e} m)", 2 * n);
        assert!(d <= 1e-12 * scale, "N = {n}: {d:e}");
    }
    // an integrator made for another N says so instead of panicking
    let mut integ = Integrator::new(3, 1e-4, SwitchHandling::Locate).unwrap();
    let e = integ
        .advance(
            &Plant::paper(),
            &mut PlantState::at_rest(4),
            0.0,
            1e-3,
            &mut |_, _, _| 0.0,
        )
        .unwrap_err();
    assert!(e.to_string().contains("the integrator for 3; the plant has 4"), "{e}");
}
