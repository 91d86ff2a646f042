//! A run of about 10⁹ plant steps, to see that its memory is what it records (issue "performance":
//! "a 1e9-step run fits in a few MB"): the adaptive compensator on the ±2 mm/s triangle for `T_END`
//! simulated seconds (default 9 500), Ts = 1e-4, plant step 1e-5, `ROWS` rows recorded (default
//! 1 000). Prints the steps, the wall time and the process's peak resident memory (Linux) before
//! and after the run; the triangle's knots, laid out to `T_END`, are made before the first.
//! `cargo run --release -p frictionlab-sim --example long_run` (docs/benchmarks.md).
use frictionlab_sim::{LoopOptions, Plant};

#[path = "../tests/common/workloads.rs"]
mod workloads;

/// A field of /proc/self/status, e.g. `VmHWM` (peak resident set), as written there.
fn proc_status(field: &str) -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(field))
                .map(|l| l[field.len() + 1..].trim().to_string())
        })
        .unwrap_or_else(|| "unavailable".to_string())
}

fn main() {
    let t_end: f64 = std::env::var("T_END").map_or(9_500.0, |s| s.parse().expect("T_END: seconds"));
    let rows: usize = std::env::var("ROWS").map_or(1_000, |s| s.parse().expect("ROWS: a count"));
    let (plant, ad) = (Plant::paper(), workloads::adaptive());
    let triangle = workloads::triangle(t_end);
    let samples = (t_end / 1e-4).round() as usize;
    let opts = LoopOptions {
        dt_s: 1e-5,
        record_every: (samples / rows).max(1),
        max_steps: u64::MAX,
        ..LoopOptions::new(t_end)
    };
    println!("before the run: peak resident {}", proc_status("VmHWM"));
    let t0 = std::time::Instant::now();
    let out = workloads::from_rest(&plant, &ad, &triangle, &opts).expect("the run");
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "{} plant steps over {t_end} simulated s, {} rows recorded, wall {wall:.1} s ({:.1} ns per plant step); \
         peak resident {}; final |x − x_d| {:.2e} m",
        out.steps,
        out.recording.plant.t.len(),
        wall * 1e9 / out.steps as f64,
        proc_status("VmHWM"),
        (out.recording.x_ref.last().unwrap() - out.final_plant.x()).abs(),
    );
}
