use super::rk4::{compose_blocks, reduced_rk4};
use super::*;
use frictionlab_core::stribeck::OnsetSingularity;

impl Integrator {
    /// A run of reduced steps from the start of sub-step `j`, whose first step `self.start` holds:
    /// the steps run on the four sums `[x, v, G, Q]` and the blocks are composed once at the end.
    /// It is set up in `self.composed.run`; false if a sticking block is already outside the band below.
    ///
    /// Over steps with the same frozen modes every sticking block's force gains `k_i Δ` per step and
    /// every slipping block's goes to `F + (φ−1) F + ψ β_i`, with Δ, φ, ψ the same for every block
    /// ([`StepStart`]). So after n steps a sticking block holds `F⁰_i + k_i D` with `D = ΣΔ`, and a
    /// slipping one `Φ F⁰_i + Ψ β_i`, with Φ and Ψ composed step by step: the blocks need not be
    /// touched until the run ends. A run stops before a step that could switch a mode, which it
    /// tells from the four sums and D alone ([`Integrator::run_steps`]):
    /// * a slipping direction's velocity would reach zero;
    /// * a sticking block's force would leave the band where the curve holds it at every speed up
    ///   to `w_max` (`|F_i| ≤ α_i s_min (1 + tol)` with `s_min` ≤ s below `w_max`, shrunk by 1e-9
    ///   of its width), or the speed would exceed `w_max`: D leaves an interval fixed here;
    /// * or the step would be graded, the series does not cover the speed, or a value is not finite.
    ///
    /// That step is then taken by the ordinary path, from the state the run leaves, which checks it
    /// exactly. The run's G and Q are carried from step to step (what the blocks would add up to,
    /// to round-off).
    #[inline(always)]
    pub(super) fn open_run(&mut self, plant: &Plant, state: &PlantState, grid: &SubSteps, j: u64) -> bool {
        let g = plant.friction();
        let forces = &state.y[2..];
        let (mut slip_pos, mut slip_neg) = (false, false);
        let (mut d_lo, mut d_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let any_stick = state.modes.iter().any(|m| m.is_stick());
        let (w_max, s_min) = if any_stick {
            let (ta, tb) = grid.bounds(j);
            let w = 2.0 * state.y[1].abs() + 8.0 * (self.start.accel * (tb - ta)).abs();
            (w, g.curve().lower_bound_up_to(w))
        } else {
            (f64::INFINITY, f64::NAN)
        };
        for (i, (&m, &[k, ..])) in state.modes.iter().zip(&self.coef).enumerate() {
            match m {
                BlockMode::Slip(d) if d.sign() > 0.0 => slip_pos = true,
                BlockMode::Slip(_) => slip_neg = true,
                BlockMode::Stick => {
                    let w = g.breakaway_margin(i, s_min, 0.0);
                    let shrink = 1e-9 * w;
                    d_lo = d_lo.max((-(w - shrink) - forces[i]) / k);
                    d_hi = d_hi.min(((w - shrink) - forces[i]) / k);
                }
            }
        }
        self.composed.f0.copy_from_slice(forces);
        self.composed.run = Run {
            start: self.start,
            phi_m1: 0.0,
            psi: 0.0,
            d: 0.0,
            d_lo,
            d_hi,
            w_max,
            slip_pos,
            slip_neg,
        };
        d_lo < 0.0 && d_hi > 0.0
    }

    /// Takes the run's steps from sub-step `j` on while none could switch a mode
    /// ([`Integrator::open_run`]); returns how many. With `first_ready` the run's `start` already
    /// holds sub-step j's first stage (a run just opened); else it is made here, with this call's u
    /// (a run carried over from the previous call).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn run_steps(
        &mut self,
        plant: &Plant,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        grid: &SubSteps,
        j: u64,
        sing: Option<OnsetSingularity>,
        first_ready: bool,
    ) -> u64 {
        let inv_s = inverse_s(&self.cache.series, self.any_slip);
        let Run {
            mut start,
            mut phi_m1,
            mut psi,
            mut d,
            d_lo,
            d_hi,
            w_max,
            slip_pos,
            slip_neg,
        } = self.composed.run;
        let mut done = 0u64;
        let (mut ta, mut tb) = grid.bounds(j);
        let mut t_done = ta;
        loop {
            if done > 0 || !first_ready {
                let (x, v) = (start.r0[0], start.r0[1]);
                let q1 = match inv_s {
                    InverseS::Unused => 0.0,
                    InverseS::Series(series) => match series.eval(v.abs()) {
                        Some(q) => q,
                        None => break,
                    },
                    InverseS::Evaluate => 1.0 / plant.friction().stribeck(v),
                };
                let k1 = start.rate(plant, u(ta, x, v), q1, &start.r0);
                if self.graded_step(sing, v, k1[1], ta, None).is_some() {
                    break;
                }
                // without a series, the ordinary path would try to build one here: let it
                if matches!(inv_s, InverseS::Evaluate) && self.would_renew_series(v, k1[1]) {
                    break;
                }
                start.k1 = k1;
                start.q1 = q1;
                start.accel = k1[1];
            }
            let step = reduced_rk4(plant, inv_s, &start, u, ta, tb - ta);
            let d_next = d + step.delta;
            let v_end = step.end[1];
            let ok = step.end.iter().all(|x| x.is_finite())
                && (!slip_pos || v_end > 0.0)
                && (!slip_neg || v_end < 0.0)
                && d_next > d_lo
                && d_next < d_hi
                && v_end.abs() <= w_max;
            if !ok {
                break;
            }
            // commit: the blocks' maps compose, (1 + φ−1)(1 + Φ−1) and (1 + φ−1) Ψ + ψ
            psi += step.phi_m1 * psi + step.psi;
            phi_m1 += step.phi_m1 * phi_m1 + step.phi_m1;
            d = d_next;
            start.r0 = step.end;
            t_done = tb;
            done += 1;
            if j + done == grid.n {
                break;
            }
            ta = tb;
            tb = grid.end_of(j + done);
        }
        if done > 0 {
            // a run just opened had its first step counted as reduced (and as a series step) by the
            // caller
            let counted = first_ready as u64;
            self.stats.steps += done;
            self.stats.reduced_steps += done - counted;
            self.stats.series_steps += (done - counted) * matches!(inv_s, InverseS::Series(_)) as u64;
            self.stats.composed_steps += done;
            self.t_now = t_done;
        }
        self.composed.run.start = start;
        self.composed.run.phi_m1 = phi_m1;
        self.composed.run.psi = psi;
        self.composed.run.d = d;
        done
    }

    /// Writes the run's state into `state`: x, v and every block.
    /// From the forces the run opened with (`self.composed.f0`), so that writing them midway
    /// ([`Stepper::sync`]) leaves the run, and so the results, as they were.
    pub(super) fn close_run(&self, state: &mut PlantState) {
        self.write_run_xv(state);
        let run = &self.composed.run;
        compose_blocks(
            &mut state.y[2..],
            &self.composed.f0,
            &self.coef,
            run.d,
            run.phi_m1,
            run.psi,
        );
    }

    /// Writes the run's x and v into `state` (what a call leaves while the run stays open).
    #[inline(always)]
    pub(super) fn write_run_xv(&self, state: &mut PlantState) {
        state.y[0] = self.composed.run.start.r0[0];
        state.y[1] = self.composed.run.start.r0[1];
    }
}

/// A run of reduced steps ([`Integrator::open_run`]): the current step's start (its `r0` the four
/// sums now), the blocks' maps since the run opened, and the bounds that keep every mode.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Run {
    pub(super) start: StepStart,
    /// Φ − 1, Ψ and D: a slipping block holds `F⁰ + (Φ−1) F⁰ + Ψ β_i`, a sticking one `F⁰ + k_i D`
    pub(super) phi_m1: f64,
    pub(super) psi: f64,
    pub(super) d: f64,
    pub(super) d_lo: f64,
    pub(super) d_hi: f64,
    pub(super) w_max: f64,
    pub(super) slip_pos: bool,
    pub(super) slip_neg: bool,
}
