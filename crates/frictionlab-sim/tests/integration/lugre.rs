//! The LuGre model as a plant: the generic integrator runs it; the 1995 benchmark's presliding
//! experiment (Canudas de Wit et al., IEEE TAC 40(3), 1995, Fig. 3): a force ramped to 0.95 F_S
//! moves the body a few tens of micrometres and it never slides.
use frictionlab_core::friction::LuGre;
use frictionlab_core::stribeck::ExponentialStribeck;
use frictionlab_sim::{run_function, Plant, RunOptions, SwitchHandling};

fn benchmark() -> Plant<LuGre<ExponentialStribeck>> {
    let curve = ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap();
    Plant::new(1.0, LuGre::new(1e5, 1e5f64.sqrt(), 0.4, curve).unwrap()).unwrap()
}

fn ramp_up_and_hold(t: f64) -> f64 {
    (0.1425 * t).min(1.425)
}

fn presliding(dt: f64) -> (f64, f64, f64) {
    let plant = benchmark();
    let opts = RunOptions {
        dt_s: dt,
        record_every: 1,
        handling: SwitchHandling::Locate,
        ..RunOptions::default()
    };
    let out = run_function(&plant, plant.rest_state(), 12.0, &mut ramp_up_and_hold, &opts).unwrap();
    let r = &out.recording;
    let x_max = r.x.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let v_max = r.v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (x_max, v_max, *r.x.last().unwrap())
}

#[test]
fn a_force_below_breakaway_gives_presliding_only() {
    let (x_max, v_max, x_end) = presliding(1e-4);
    // the bristles alone: z = F/σ₀ would be 14 µm at 1.425 N; the nonlinear bristle law gives more
    assert!(x_max > 1e-5 && x_max < 1e-4, "displacement {x_max} m");
    assert!(v_max < 1e-4, "it never slides: |v| <= {v_max} m/s");
    // and the step converges: dt = 1e-4 against 1e-5
    let (_, _, x_fine) = presliding(1e-5);
    // measured: 45.31186 µm at both, 1.7e-8 apart relatively (RK4 at h ω = 0.03, ω = √(σ₀/m) = 316 rad/s)
    assert!((x_end - x_fine).abs() < 1e-7 * x_fine.abs(), "{x_end} vs {x_fine}");
    println!("presliding at 0.95 F_S: x {x_end:.4e} m (max {x_max:.4e}), |v| <= {v_max:.2e} m/s");
}

#[test]
fn a_force_above_breakaway_slides_at_the_stribeck_friction() {
    // 1.6 N > F_S = 1.5 N: the body breaks away and accelerates; friction tends to F_C + σ₂ v
    let plant = benchmark();
    let opts = RunOptions {
        dt_s: 1e-5,
        record_every: 100,
        ..RunOptions::default()
    };
    let out = run_function(&plant, plant.rest_state(), 2.0, &mut |_| 1.6, &opts).unwrap();
    let r = &out.recording;
    let (v, f) = (*r.v.last().unwrap(), *r.friction.last().unwrap());
    assert!(v > 0.5, "it slides: v = {v}");
    assert!((f - (1.0 + 0.4 * v)).abs() < 1e-3, "friction {f} at v = {v}");
}
