//! The adaptive compensator in single precision (a drive with an f32 FPU) against double precision,
//! in the same closed loop: 60 s of the triangle from Table I's initial estimates, learning as it goes; the
//! RMS error of the last 2 s within 1.1 times (measured: 1.00 ideal, 1.01 with a 10 nm encoder).
use frictionlab_core::control::{AdaptiveGms, AdaptiveGmsF32, AdaptiveGmsParams};
use frictionlab_sim::{run_closed_loop, LoopController, LoopOptions, Plant, Reference, Sensing, VelocityEstimate};

fn rms_last(c: &impl LoopController, t_end: f64, last: f64, sensing: Sensing) -> f64 {
    let plant = Plant::paper();
    let reference = Reference::triangle(2e-3, 0.5, 0.1, t_end).unwrap();
    let opts = LoopOptions {
        sensing,
        ..LoopOptions::new(t_end)
    };
    let out = run_closed_loop(
        &plant,
        plant.rest_state(),
        c,
        c.initial_state(),
        &reference,
        &opts,
        |_, _, _, _, _| {},
        |_| true,
    )
    .unwrap();
    let r = &out.recording;
    let (mut sum, mut n) = (0.0, 0usize);
    for k in 0..r.plant.t.len() {
        if r.plant.t[k] >= t_end - last {
            let e = r.x_ref[k] - r.plant.x[k];
            sum += e * e;
            n += 1;
        }
    }
    (sum / n as f64).sqrt()
}

#[test]
fn single_precision_tracks_the_triangle_within_a_factor_of_double() {
    let p = AdaptiveGmsParams::paper();
    let (c64, c32) = (AdaptiveGms::new(p).unwrap(), AdaptiveGmsF32::new(p).unwrap());
    for (name, sensing) in [
        ("ideal", Sensing::ideal()),
        (
            "10 nm encoder",
            Sensing {
                encoder_resolution_m: 1e-8,
                velocity: VelocityEstimate::Difference,
                ..Sensing::ideal()
            },
        ),
    ] {
        let e64 = rms_last(&c64, 60.0, 2.0, sensing);
        let e32 = rms_last(&c32, 60.0, 2.0, sensing);
        println!("{name}: f64 {e64:.3e} m, f32 {e32:.3e} m, ratio {:.2}", e32 / e64);
        assert!(e32 < 1.1 * e64, "{name}: f32 {e32:e} against f64 {e64:e}");
    }
}
