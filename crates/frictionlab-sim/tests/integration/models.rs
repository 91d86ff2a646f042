//! Properties every friction model of the family must have (issue "model family"): rest stays rest
//! under zero force, the response is odd under u → −u, passive models dissipate (and the 1995
//! LuGre benchmark does not), Maxwell-slip and GMS have return-point memory; and each model's
//! force-driven integration converges at the order the method promises.
use frictionlab_core::friction::{
    BlockMode, Dahl, Direction, ElastoPlastic, FrictionModel, LuGre, MaxwellSlip, Static,
};
use frictionlab_core::stribeck::ExponentialStribeck;
use frictionlab_sim::motion::run_motion;
use frictionlab_sim::{paper_friction, run_function, run_state_feedback, Plant, RunOptions, Simulate};

fn benchmark_curve() -> ExponentialStribeck {
    ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap()
}
fn lugre() -> LuGre<ExponentialStribeck> {
    LuGre::new(1e5, 1e5f64.sqrt(), 0.4, benchmark_curve()).unwrap()
}
fn dahl() -> Dahl {
    Dahl::new(1e5, 1.0, 0.4).unwrap()
}
fn elasto_plastic() -> ElastoPlastic<ExponentialStribeck> {
    ElastoPlastic::new(1e5, 1e5f64.sqrt(), 0.4, 0.5e-5, benchmark_curve()).unwrap()
}
fn maxwell_slip() -> MaxwellSlip<Vec<f64>> {
    MaxwellSlip::new(vec![1e4, 7e3, 5e3, 3e3], vec![0.3, 0.25, 0.2, 0.15], 0.0).unwrap()
}

fn stiction() -> Static<ExponentialStribeck> {
    Static::new(benchmark_curve(), 0.4).unwrap()
}

fn opts(dt: f64) -> RunOptions {
    RunOptions {
        dt_s: dt,
        record_every: 1,
        ..RunOptions::default()
    }
}

/// A force that loads, breaks away both ways and comes back to rest.
fn pushes(t: f64) -> f64 {
    1.8 * (2.0 * core::f64::consts::PI * 0.5 * t).sin() * (-0.3 * t).exp()
}

/// A force-driven run to `t_end` under `u(t)`: the positions and the model's states, as recorded.
type Run<'a> = dyn Fn(f64, &mut dyn FnMut(f64) -> f64) -> (Vec<f64>, Vec<f64>) + 'a;

fn each_model(mut f: impl FnMut(&str, &Run<'_>)) {
    fn runner<F: Simulate + 'static>(plant: Plant<F>) -> Box<Run<'static>> {
        Box::new(move |t_end, u: &mut dyn FnMut(f64) -> f64| {
            let out = run_function(&plant, plant.rest_state(), t_end, &mut |t| u(t), &opts(1e-4)).unwrap();
            (out.recording.x, out.recording.states)
        })
    }
    f("lugre", &runner(Plant::new(1.0, lugre()).unwrap()));
    f("dahl", &runner(Plant::new(1.0, dahl()).unwrap()));
    f("elasto-plastic", &runner(Plant::new(1.0, elasto_plastic()).unwrap()));
    f("maxwell-slip", &runner(Plant::new(1.0, maxwell_slip()).unwrap()));
    f("gms", &runner(Plant::new(1.0, paper_friction()).unwrap()));
    f("static", &runner(Plant::new(1.0, stiction()).unwrap()));
}

#[test]
fn rest_stays_rest_under_zero_force() {
    each_model(|name, run| {
        let (x, z) = run(1.0, &mut |_| 0.0);
        assert!(x.iter().chain(&z).all(|&v| v == 0.0), "{name} moved at rest");
    });
}

#[test]
fn the_response_is_odd_under_a_reversed_force() {
    each_model(|name, run| {
        let (x, z) = run(6.0, &mut pushes);
        let (xm, zm) = run(6.0, &mut |t| -pushes(t));
        let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak > 1e-3, "{name}: the push must slide the body ({peak} m)");
        // bit for bit for GMS and Maxwell-slip; the bristle models start in the positive direction
        // of motion, so under −u their first step is split where v leaves zero: equal to round-off
        let zpeak = z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in x.iter().zip(&xm) {
            assert!((a + b).abs() <= 1e-12 * peak, "{name}: x {a} vs {b}");
        }
        for (a, b) in z.iter().zip(&zm) {
            assert!((a + b).abs() <= 1e-12 * zpeak, "{name}: z {a} vs {b}");
        }
    });
}

/// The dissipation rate `F v − d/dt(storage)` at (v, z), with each model's natural storage:
/// `½σ₀z²` for a bristle, `Σ F_i²/(2k_i)` for elasto-slide elements.
fn dissipation<F: FrictionModel>(m: &F, modes: &[F::Mode], v: f64, z: &[f64], storage_gradient: &[f64]) -> f64 {
    let mut rates = vec![0.0; z.len()];
    m.rates(v, z, modes, &mut rates);
    m.friction(v, z) * v - storage_gradient.iter().zip(&rates).map(|(g, r)| g * r).sum::<f64>()
}

/// The dissipation of a one-state bristle model in the modes its rules give at (v, z).
fn bristle_dissipation<F: FrictionModel>(m: &F, sigma0: f64, v: f64, z: f64) -> f64 {
    let mut modes = [m.rest_mode()];
    m.update_modes(v, &[z], &mut modes, |_, _| {});
    dissipation(m, &modes, v, &[z], &[sigma0 * z])
}

/// Speeds from 1e-7 to 1 m/s both ways, and bristle deflections over the invariant set |z| ≤ F_S/σ₀.
fn grid() -> impl Iterator<Item = (f64, f64)> {
    (0..=70).flat_map(|i| {
        let v = 1e-7 * 10f64.powf(i as f64 / 10.0);
        (-40..=40).flat_map(move |j| {
            let z = 1.5e-5 * j as f64 / 40.0;
            [(v, z), (-v, z)]
        })
    })
}

#[test]
fn passive_models_dissipate_and_the_1995_lugre_does_not() {
    let lugre_no_damping = LuGre::new(1e5, 0.0, 0.4, benchmark_curve()).unwrap();
    // Åström & Canudas de Wit (2008): σ₁(v) = σ₁ exp(−(v/v_d)²) with v_d small enough
    let lugre_micro = lugre().with_micro_damping_velocity(1e-4).unwrap();
    let ep_no_damping = ElastoPlastic::new(1e5, 0.0, 0.4, 0.5e-5, benchmark_curve()).unwrap();
    let mut worst_1995 = f64::INFINITY;
    for (v, z) in grid() {
        assert!(bristle_dissipation(&dahl(), 1e5, v, z) >= 0.0, "Dahl at v {v}, z {z}");
        assert!(
            bristle_dissipation(&lugre_no_damping, 1e5, v, z) >= 0.0,
            "LuGre σ₁ = 0 at v {v}, z {z}"
        );
        assert!(
            bristle_dissipation(&ep_no_damping, 1e5, v, z) >= 0.0,
            "elasto-plastic σ₁ = 0 at v {v}, z {z}"
        );
        let d = bristle_dissipation(&lugre_micro, 1e5, v, z);
        assert!(d >= -1e-12 * v * v, "LuGre with micro-damping at v {v}, z {z}: {d}");
        worst_1995 = worst_1995.min(bristle_dissipation(&lugre(), 1e5, v, z));
    }
    // the benchmark (σ₁ = 316, σ₂ = 0.4) violates σ₂ > σ₁ (F_S − F_C)/F_C: at v = 0.1 m/s with the
    // bristles at F_S/σ₀ it returns energy, D = |v|F_C ζ² + σ₁v²(1 − ζ) + σ₂v² with ζ = 1.5
    let d = bristle_dissipation(&lugre(), 1e5, 0.1, 1.5e-5);
    let want = 0.1 * 2.25 + 1e5f64.sqrt() * 0.01 * (1.0 - 1.5) + 0.4 * 0.01;
    assert!((d - want).abs() < 1e-9, "{d} vs {want}");
    assert!(
        d < 0.0 && worst_1995 < 0.0,
        "the 1995 LuGre is not passive: {d}, {worst_1995}"
    );

    // the static model: sliding, F v = s(|v|)|v| + σ₂v² > 0; stuck, v = 0 and nothing is exchanged
    for (v, _) in grid() {
        let d = dissipation(&stiction(), &[BlockMode::Slip(Direction::of(v))], v, &[], &[]);
        assert!(d > 0.0, "static at v {v}: {d}");
    }
    // Maxwell-slip: a sliding element dissipates W_i|v|, a sticking one stores
    let ms = maxwell_slip();
    for v in [-1e-3f64, -1e-6, 1e-6, 1e-3] {
        let f = [0.1, -0.25 * v.signum(), 0.2 * v.signum(), 0.0];
        let modes = [
            BlockMode::Stick,
            BlockMode::Stick,
            BlockMode::Slip(Direction::of(v)),
            BlockMode::Stick,
        ];
        let grad: Vec<f64> = f.iter().zip(ms.stiffness_n_per_m()).map(|(f, k)| f / k).collect();
        let d = dissipation(&ms, &modes, v, &f, &grad);
        assert!((d - 0.2 * v.abs()).abs() < 1e-15, "Maxwell-slip at v {v}: {d}");
    }
}

/// Return-point memory: after a minor loop x: A → B → A the force is what it was at A, and the
/// path on from A is the one it would have taken without the loop.
fn return_point<F: FrictionModel>(model: &F, speed: f64) -> (f64, f64, f64, f64) {
    let (a, b, c) = (60e-6, 20e-6, 120e-6);
    let path = |xs: &[f64]| {
        let mut t = vec![0.0];
        let mut x = vec![0.0];
        for w in xs {
            let last = *x.last().unwrap();
            let n = 400;
            for k in 1..=n {
                x.push(last + (w - last) * k as f64 / n as f64);
                t.push(t.last().unwrap() + (w - last).abs() / speed / n as f64);
            }
        }
        run_motion(model, &t, &x, None).unwrap().friction
    };
    let direct = path(&[a, c]);
    let looped = path(&[a, b, a, c]);
    (
        direct[400],
        looped[1200],
        *direct.last().unwrap(),
        *looped.last().unwrap(),
    )
}

#[test]
fn maxwell_slip_and_gms_remember_their_return_points() {
    let (at_a, back_at_a, at_c, looped_c) = return_point(&maxwell_slip(), 1e-4);
    assert!((at_a - back_at_a).abs() < 1e-12 && (at_c - looped_c).abs() < 1e-12);
    // GMS slides with lag (time constant s/C ≈ 40 ms here): the memory holds as the motion slows
    for (speed, within) in [(1e-3, 1e-2), (1e-4, 1e-3), (1e-6, 1e-9)] {
        let (at_a, back_at_a, at_c, looped_c) = return_point(&paper_friction(), speed);
        let miss = (at_a - back_at_a).abs().max((at_c - looped_c).abs());
        println!("GMS at {speed:e} m/s: back at A {back_at_a:.6} N (was {at_a:.6}), at C {looped_c:.6} N (direct {at_c:.6}): {miss:.2e} N");
        assert!(miss < within, "GMS at {speed} m/s misses by {miss} N");
    }
}

/// The 1995 stick-slip experiment (a spring k = 2 N/m pulled at 0.1 m/s), written out here as its
/// own RK4 at a tiny step: the library's integrator (bounded-step RK4 through `HybridRk4`) agrees.
#[test]
fn lugre_stick_slip_agrees_with_an_independent_fine_solution() {
    let plant = Plant::new(1.0, lugre()).unwrap();
    let t_end = 12.0;
    let pull = |t: f64, x: f64| 2.0 * (0.1 * t - x);
    let out = run_state_feedback(
        &plant,
        plant.rest_state(),
        t_end,
        &mut |t, x, _| pull(t, x),
        &opts(1e-4),
    )
    .unwrap();
    let x_lib = *out.recording.x.last().unwrap();
    let m = lugre();
    let rhs = |t: f64, y: [f64; 3]| -> [f64; 3] {
        let (x, v, z) = (y[0], y[1], y[2]);
        let zdot = m.bristle_rate(v, z);
        let f = 1e5 * z + 1e5f64.sqrt() * zdot + 0.4 * v;
        [v, pull(t, x) - f, zdot]
    };
    let n = 6_000_000u64;
    let h = t_end / n as f64;
    let mut y = [0.0; 3];
    let mut v_max = 0.0f64;
    let add = |y: [f64; 3], k: [f64; 3], s: f64| [y[0] + s * k[0], y[1] + s * k[1], y[2] + s * k[2]];
    for i in 0..n {
        let t = i as f64 * h;
        let k1 = rhs(t, y);
        let k2 = rhs(t + 0.5 * h, add(y, k1, 0.5 * h));
        let k3 = rhs(t + 0.5 * h, add(y, k2, 0.5 * h));
        let k4 = rhs(t + h, add(y, k3, h));
        for j in 0..3 {
            y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        }
        v_max = v_max.max(y[1].abs());
    }
    assert!(v_max > 0.3, "it slips: peak {v_max} m/s");
    assert!(
        (x_lib - y[0]).abs() <= 1e-9,
        "x(12 s): {x_lib} vs {} ({:e} m)",
        y[0],
        x_lib - y[0]
    );
    println!(
        "stick-slip x(12 s) {x_lib:.12} m, independent {:.12}, {:e} m apart",
        y[0],
        x_lib - y[0]
    );
}

/// Each model's force-driven integration: the error at dt against dt/64 falls as dt^p; prints p
/// (docs/models.md) and checks p ≥ 3.5: RK4's 4 for the smooth models, and for the hybrid ones too
/// (their switches are located, so the order survives). The bristle models run on a 100 kg body,
/// slow enough (|v| ≲ 2 mm/s) that the stiffness bound on the step (`MAX_RATE_TIMES_STEP`) never
/// engages, so what is measured is the order in dt; where it engages the error is set by the bound
/// and no longer by dt (docs/models.md).
#[test]
fn every_model_converges_at_fourth_order() {
    fn order<F: Simulate>(name: &str, plant: Plant<F>, t_end: f64) -> f64 {
        let x_at = |dt: f64| {
            let out = run_function(&plant, plant.rest_state(), t_end, &mut pushes, &opts(dt)).unwrap();
            *out.recording.x.last().unwrap()
        };
        let reference = x_at(1e-3 / 64.0);
        let peak = run_function(&plant, plant.rest_state(), t_end, &mut pushes, &opts(1e-4))
            .unwrap()
            .recording
            .v
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        println!("{name}: peak speed {peak:.3e} m/s");
        let errors: Vec<f64> = [2e-3, 1e-3, 5e-4, 2.5e-4]
            .iter()
            .map(|&dt| (x_at(dt) - reference).abs())
            .collect();
        // the order from the coarsest step to the finest whose error is still above round-off
        let k = errors
            .iter()
            .rposition(|&e| e > 1e-13)
            .expect("an error above round-off");
        assert!(k >= 1, "{name}: only the coarsest step is above round-off: {errors:?}");
        let p = (errors[0] / errors[k]).log2() / k as f64;
        println!("{name}: errors at dt 2e-3, 1e-3, 5e-4, 2.5e-4: {errors:?}: order {p:.2}");
        p
    }
    for (name, p) in [
        ("lugre", order("lugre", Plant::new(100.0, lugre()).unwrap(), 3.0)),
        ("dahl", order("dahl", Plant::new(100.0, dahl()).unwrap(), 3.0)),
        (
            "elasto-plastic",
            order("elasto-plastic", Plant::new(30.0, elasto_plastic()).unwrap(), 3.0),
        ),
        (
            "maxwell-slip",
            order("maxwell-slip", Plant::new(1.0, maxwell_slip()).unwrap(), 3.0),
        ),
        ("static", order("static", Plant::new(1.0, stiction()).unwrap(), 3.0)),
    ] {
        assert!(p > 3.5, "{name}: order {p}");
    }
}

/// The static model's stick set is exact: a force within F_S does not move the body at all; the
/// breakaway under a ramp is located where |u| = F_S; with Coulomb friction alone the motion is the
/// closed form (a parabola, which RK4 integrates exactly), stopping where v reaches zero and staying
/// stopped, or reversing without a stop when the force exceeds F_S there.
#[test]
fn the_static_model_sticks_breaks_away_and_stops_where_it_should() {
    use frictionlab_sim::run_zoh;
    let plant = Plant::new(1.0, stiction()).unwrap();
    let held = run_function(&plant, plant.rest_state(), 2.0, &mut |_| 1.49, &opts(1e-3)).unwrap();
    assert!(held.recording.x.iter().all(|&x| x == 0.0), "moved under 1.49 N < F_S");
    assert!(
        (held.recording.friction.last().unwrap() - 1.49).abs() < 1e-15,
        "the friction holds it"
    );
    // a ramp of 1 N/s from rest breaks away at t = F_S = 1.5 s, located
    let o = RunOptions {
        log_switches: 8,
        ..opts(1e-3)
    };
    let ramp = run_function(&plant, plant.rest_state(), 2.0, &mut |t| t, &o).unwrap();
    let first = ramp.switches[0];
    assert_eq!(first.transition, frictionlab_core::friction::Transition::Breakaway);
    // at F_S (1 + 1e-12), the breakaway tolerance: 1.5 s + 1.5e-12 s
    assert!((first.t_s - 1.5).abs() < 2e-12, "breakaway at {}", first.t_s);
    // Coulomb alone (F_S = F_C = 1 N, no viscous term): 2 N for 1 s, then nothing: the body
    // accelerates at 1 m/s², decelerates at 1 m/s² and stops at t = 2 s, x = 1 m, for good
    let coulomb = Plant::new(
        1.0,
        Static::new(ExponentialStribeck::new(1.0, 1.0, 1e-3, 2.0).unwrap(), 0.0).unwrap(),
    )
    .unwrap();
    let stop = run_zoh(&coulomb, coulomb.rest_state(), &[0.0, 1.0, 3.0], &[2.0, 0.0, 0.0], &o).unwrap();
    let r = &stop.recording;
    assert!(
        (r.x[1] - 0.5).abs() < 1e-14 && (r.v[1] - 1.0).abs() < 1e-14,
        "{} {}",
        r.x[1],
        r.v[1]
    );
    assert!(
        (r.x[2] - 1.0).abs() < 1e-12 && r.v[2].abs() < 1e-12,
        "x {} v {}",
        r.x[2],
        r.v[2]
    );
    let stopped = stop
        .switches
        .iter()
        .find(|e| e.transition == frictionlab_core::friction::Transition::Stick);
    assert!((stopped.unwrap().t_s - 2.0).abs() < 1e-12);
    assert_eq!(stop.final_state.modes, vec![BlockMode::Stick]);
    // pushed back with 3 N > F_S while moving forward: it reverses through v = 0 without stopping
    let back = run_zoh(&coulomb, coulomb.rest_state(), &[0.0, 1.0, 3.0], &[2.0, -3.0, -3.0], &o).unwrap();
    // forward at 1 m/s, decelerating at 4 m/s² until v = 0 (t = 1.25 s, x = 0.625 m), then back at
    // -2 m/s²: at t = 3 s, x = 0.625 − (1.75)² = −2.4375 m
    let xb = *back.recording.x.last().unwrap();
    assert!((xb + 2.4375).abs() < 1e-12, "{xb}");
    assert_eq!(back.final_state.modes, vec![BlockMode::Slip(Direction::Negative)]);
}

/// A run whose bristle state leaves its invariant set reports when: a model that integrates the
/// deflection without its saturation (what a failing integration of a bristle would produce), with
/// LuGre's bound on it.
#[test]
fn a_bristle_state_that_leaves_its_bound_is_reported_with_the_time() {
    use frictionlab_core::friction::Label;
    use frictionlab_sim::SimError;
    #[derive(Debug, Clone)]
    struct Unsaturated;
    impl FrictionModel for Unsaturated {
        modeless_model_items!();
        fn states(&self) -> usize {
            1
        }
        fn friction(&self, _: f64, z: &[f64]) -> f64 {
            1e4 * z[0]
        }
        fn rates(&self, v: f64, _: &[f64], _: &[()], out: &mut [f64]) {
            out[0] = v; // no −σ₀|v|z/g: the deflection never saturates
        }
        fn state_out_of_bounds(&self, v: f64, z: &[f64]) -> Option<(usize, f64, f64)> {
            lugre().state_out_of_bounds(v, z)
        }
        fn state_label(&self, _: usize) -> Label {
            Label { stem: "z", index: None }
        }
    }
    impl Simulate for Unsaturated {
        type Stepper = frictionlab_sim::HybridRk4;
    }
    let plant = Plant::new(1.0, Unsaturated).unwrap();
    // a 0.2 N push against a 1e4 N/m spring: z = x passes F_S/σ₀ = 15 µm before x settles at 20 µm
    let err = run_function(&plant, plant.rest_state(), 1.0, &mut |_| 0.2, &opts(1e-4)).unwrap_err();
    let SimError::StateOutOfBounds {
        t_s,
        state,
        value,
        bound,
    } = &err
    else {
        panic!("{err}")
    };
    assert!(
        state == "z" && value.abs() > *bound && (*bound - 1.5e-5).abs() < 1e-18,
        "{err}"
    );
    assert!(*t_s > 0.0 && *t_s < 0.05, "{err}");
    assert!(err.to_string().contains("at t = "), "{err}");
    // the real models stay inside theirs on the benchmark's stick-slip
    let (o, _) = frictionlab_sim::run_feedback(
        &Plant::new(1.0, lugre()).unwrap(),
        frictionlab_sim::ContinuousPid::new(2.0, 0.0, 0.0, 0.0, 0.1).unwrap(),
        20.0,
        &opts(1e-4),
    )
    .unwrap();
    assert!(o.recording.states.iter().all(|z| z.abs() <= 1.5e-5 * (1.0 + 1e-9)));
}

/// `|∂ż/∂z|` of a one-state bristle model in the modes its rules give at (v, z), by a central
/// difference that stays inside those modes.
fn bristle_jacobian<F: FrictionModel>(m: &F, v: f64, z: f64) -> f64 {
    let mut modes = [m.rest_mode()];
    m.update_modes(v, &[z], &mut modes, |_, _| {});
    let h = 1e-12; // the deflections are ~1e-5 m, the narrowest blend 1e-8 m
    let rate = |z: f64| {
        let mut out = [0.0];
        m.rates(v, &[z], &modes, &mut out);
        out[0]
    };
    ((rate(z + h) - rate(z - h)) / (2.0 * h)).abs()
}

/// The step bound of `HybridRk4` is `|λ| h ≤ 0.5` with λ = `fastest_rate`: a model that reports less
/// than its state's actual rate gets steps past RK4's accuracy, or its stability (the elasto-plastic
/// defect: its blend's slope was left out of the rate, 80× the reported one at z_ba = 0.99 F_C/σ₀).
/// So for every bristle model, at speeds from 1e-6 to 1 m/s both ways and deflections across the
/// invariant set, `fastest_rate` is at least the Jacobian.
#[test]
fn every_bristle_models_fastest_rate_bounds_its_jacobian() {
    let eps = |frac: f64| ElastoPlastic::new(1e5, 1e5f64.sqrt(), 0.4, frac * 1e-5, benchmark_curve()).unwrap();
    let check = |name: &str, m: &dyn Fn(f64, f64) -> (f64, f64)| {
        for i in 0..=60 {
            let v = 1e-6 * 10f64.powf(i as f64 / 10.0);
            for j in -400..=400 {
                let z = 1.5e-5 * j as f64 / 400.0;
                for v in [v, -v] {
                    let (rate, jac) = m(v, z);
                    assert!(
                        rate >= jac * (1.0 - 1e-5),
                        "{name} at v {v}, z {z}: fastest_rate {rate} < {jac}"
                    );
                }
            }
        }
    };
    fn both<F: FrictionModel>(m: &F) -> impl Fn(f64, f64) -> (f64, f64) + '_ {
        move |v, z| (m.fastest_rate(v, &[z]), bristle_jacobian(m, v, z))
    }
    check("lugre", &both(&lugre()));
    check(
        "lugre, micro-damping",
        &both(&lugre().with_micro_damping_velocity(1e-4).unwrap()),
    );
    check("dahl", &both(&dahl()));
    for frac in [0.0, 0.5, 0.9, 0.99, 0.999] {
        check(&format!("elasto-plastic, z_ba = {frac} F_C/σ₀"), &both(&eps(frac)));
    }
}
