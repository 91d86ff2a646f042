use super::*;
use frictionlab_core::friction::FrictionModel;

impl Integrator {
    /// The earliest switch in the trial step `[t, t+h]` (state in `self.buf.trial`): its offset τ,
    /// with the state there left in `self.buf.best`. `None` if no switching function fired.
    pub(super) fn earliest_switch(
        &mut self,
        plant: &Plant,
        state: &PlantState,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
    ) -> Option<(f64, bool)> {
        let g = plant.friction();
        let v_end = self.buf.trial[1];
        // s at the step end, evaluated only for a sticking block that s's lower bound cannot clear
        // (the margin grows with s, so clearing it at the bound clears it at s)
        let s_floor = g.curve().lower_bound();
        let mut s_end = f64::NAN;
        let mut best_tau = f64::INFINITY;
        let mut found = false;
        let mut best_is_slip_end = false;
        // Blocks slipping in the same direction share one switching function: locate it once.
        let mut v_done = [false; 2];
        // s at the step start is only needed once a breakaway has fired
        let mut s0 = f64::NAN;
        for i in 0..plant.blocks() {
            let mode = state.modes[i];
            let fired = match mode {
                BlockMode::Slip(d) => {
                    let slot = (d.sign() > 0.0) as usize;
                    if v_done[slot] {
                        false
                    } else {
                        v_done[slot] = true;
                        d.sign() * v_end <= 0.0
                    }
                }
                BlockMode::Stick => {
                    let f = self.buf.trial[2 + i];
                    g.breakaway_margin(i, s_floor, f) < 0.0 && {
                        if s_end.is_nan() {
                            s_end = g.stribeck(v_end);
                        }
                        g.breakaway_margin(i, s_end, f) < 0.0
                    }
                }
            };
            if !fired {
                continue;
            }
            let g0 = match mode {
                BlockMode::Slip(d) => d.sign() * state.y[1],
                BlockMode::Stick => {
                    if s0.is_nan() {
                        s0 = g.stribeck(state.y[1]);
                    }
                    g.breakaway_margin(i, s0, state.y[2 + i])
                }
            };
            let g1 = plant
                .friction()
                .switching_value(i, mode, self.buf.trial[1], &self.buf.trial[2..]);
            let tau = self.locate(plant, state, u, t, h, mode, i, g0, g1, best_tau);
            if tau < best_tau {
                best_tau = tau;
                found = true;
                best_is_slip_end = !mode.is_stick();
            }
        }
        found.then_some((best_tau, best_is_slip_end))
    }

    /// Illinois regula falsi on `τ ↦ g(RK4_τ(y0))` over `[0, h]`; returns the first τ at which the
    /// switching condition holds and leaves the state there in `self.buf.best` if τ < `best_so_far`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn locate(
        &mut self,
        plant: &Plant,
        state: &PlantState,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
        mode: BlockMode,
        i: usize,
        ga: f64,
        gb: f64,
        best_so_far: f64,
    ) -> f64 {
        let (b, b_is_trial) = super::super::first_firing(t, h, ga, gb, |c| {
            // from the step's own first stage, so that a probe at c = h reproduces the trial step
            self.step_from_start(plant, u, t, c, &state.y, super::step::StepBuffer::Probe);
            let g = plant.friction();
            let gc = g.switching_value(i, mode, self.buf.probe[1], &self.buf.probe[2..]);
            let fired = g.fires(mode, gc);
            if fired && c < best_so_far {
                self.buf.best.copy_from_slice(&self.buf.probe);
            }
            (gc, fired)
        });
        if b_is_trial && b < best_so_far {
            self.buf.best.copy_from_slice(&self.buf.trial);
        }
        b
    }
}
