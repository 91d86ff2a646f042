//! A payload change in closed loop: the run across the change is the two runs joined there (the
//! second from the first's final state), exactly; an open-loop run refuses it by name.
use frictionlab_core::control::{Controller, Measurement, Setpoint};
use frictionlab_core::friction::LuGre;
use frictionlab_core::stribeck::{ExponentialStribeck, Stribeck};
use frictionlab_sim::*;

/// A constant force, whatever it measures: the plant alone decides the motion.
#[derive(Debug, Clone, Copy)]
struct Push(f64);

impl Controller for Push {
    type State = ();
    fn initial_state(&self) {}
    fn term_names(&self) -> &'static [&'static str] {
        &[]
    }
    fn step(&self, _: &mut (), _: &Measurement, _: &Setpoint, _: f64, _: &mut [f64]) -> f64 {
        self.0
    }
}

fn run<F: Simulate>(plant: &Plant<F>, from: PlantState<F::Mode>, t_end: f64) -> LoopOutput<(), F::Mode> {
    let r = Reference::Step {
        amplitude_m: 0.0,
        at_s: 0.0,
    };
    run_closed_loop(
        plant,
        from,
        &Push(2.0),
        (),
        &r,
        &LoopOptions::new(t_end),
        |_, _, _, _, _| {},
        |_| true,
    )
    .unwrap()
}

fn joined_equals_whole<F: Simulate>(light: Plant<F>, heavy: Plant<F>) {
    let (tp, t_end) = (0.25, 0.5);
    let loaded = light
        .clone()
        .with_payload(tp, heavy.mass_kg() - light.mass_kg())
        .unwrap();
    let whole = run(&loaded, loaded.rest_state(), t_end);
    let first = run(&light, light.rest_state(), tp);
    let second = run(&heavy, first.final_plant.clone(), t_end - tp);
    let (w, a, b) = (&whole.recording.plant, &first.recording.plant, &second.recording.plant);
    let k = a.x.len() - 1;
    assert_eq!(&w.x[..=k], &a.x[..], "before the change the runs are the same");
    for j in 0..b.x.len() {
        assert!(
            (w.x[k + j] - b.x[j]).abs() <= 1e-12 * b.x[j].abs().max(1e-9),
            "x at sample {}",
            k + j
        );
        assert!(
            (w.v[k + j] - b.v[j]).abs() <= 1e-12 * b.v[j].abs().max(1e-9),
            "v at sample {}",
            k + j
        );
    }
    // the velocity is continuous and the acceleration steps by about the mass ratio
    let dt = 1e-4;
    let (a0, a1) = ((w.v[k] - w.v[k - 1]) / dt, (w.v[k + 1] - w.v[k]) / dt);
    let ratio = a1 / a0;
    assert!(ratio > 0.6 && ratio < 0.72, "{ratio}");
}

#[test]
fn a_closed_loop_across_the_change_is_the_two_runs_joined_there() {
    joined_equals_whole(Plant::paper(), Plant::new(1.5, paper_friction()).unwrap());
    let lugre = LuGre::new(
        1e5,
        316.2,
        0.4,
        Stribeck::<Vec<f64>>::Exponential(ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap()),
    )
    .unwrap();
    joined_equals_whole(Plant::new(1.0, lugre.clone()).unwrap(), Plant::new(1.5, lugre).unwrap());
}

#[test]
fn a_payload_the_run_cannot_hold_is_named() {
    let p = Plant::paper().with_payload(1.0, 0.5).unwrap();
    let r = Reference::Step {
        amplitude_m: 0.0,
        at_s: 0.0,
    };
    let e = run_closed_loop(
        &p,
        p.rest_state(),
        &Push(1.0),
        (),
        &r,
        &LoopOptions::new(0.5),
        |_, _, _, _, _| {},
        |_| true,
    )
    .unwrap_err();
    assert!(e.to_string().contains("payload time_s"), "{e}");
    let e = run_function(&p, p.rest_state(), 2.0, &mut |_| 1.0, &RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("open-loop run holds the mass fixed"), "{e}");
    assert_eq!(
        Plant::paper().with_payload(1.0, -1.0).unwrap_err().field,
        "payload added_mass_kg"
    );
}
