//! Fixed-step RK4 for the plant with located friction-mode switches.
//!
//! Within a step the modes (and each slipping block's direction) are frozen, so the
//! right-hand side is smooth and RK4 keeps its order. After each trial step the switching
//! functions are checked:
//! * a slipping block: `g = dir·v`, switches when `g ≤ 0` (velocity through zero);
//! * a sticking block: `g = α_i s(|v|)(1 + tol) − |F_i|`, switches when `g < 0` (breakaway).
//!
//! When one fires, the switch instant τ* is found by Illinois regula falsi on the map
//! `τ ↦ g(RK4_τ(y_0))`, the step is redone to τ*, the modes are updated and integration
//! restarts from there; the grid of step ends is kept. The located instant is the first
//! representable point *past* the crossing, so the new modes are consistent with the state.
//!
//! **State at a switch.** `x`, `v` and every `F_i` are continuous: the state just after a
//! switch (x⁺) equals the state just before (x⁻); only the modes change, and with them `Ḟ_i`
//! (and so the jerk). Nothing in the step loop allocates: buffers are sized once.

use frictionlab_core::friction::{BlockMode, InverseS, Transition};
use frictionlab_core::stribeck::{OnsetSingularity, ReciprocalSeries, StribeckCurve};

use crate::error::{check_step, SimError};
use crate::plant::{Plant, PlantState};

/// How mode switches inside a step are handled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SwitchHandling {
    /// Locate each switch inside the step and restart from it (order 4 is kept).
    #[default]
    Locate,
    /// Check modes only at step ends — what a naive fixed-step loop does; first order.
    /// Provided to show, and measure, the difference.
    StepEnd,
}

/// Per-block counts of regime changes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SwitchCounts {
    /// sticking → slipping, per block.
    pub breakaway: Vec<u64>,
    /// slipping → sticking, per block.
    pub stick: Vec<u64>,
}

impl SwitchCounts {
    pub fn new(blocks: usize) -> Self {
        Self {
            breakaway: vec![0; blocks],
            stick: vec![0; blocks],
        }
    }
    fn count(&mut self, i: usize, t: Transition) {
        match t {
            Transition::Breakaway => self.breakaway[i] += 1,
            Transition::Stick => self.stick[i] += 1,
        }
    }
    pub fn total(&self) -> u64 {
        self.breakaway.iter().sum::<u64>() + self.stick.iter().sum::<u64>()
    }
}

/// One located regime change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchEvent {
    pub t_s: f64,
    pub block: usize,
    pub transition: Transition,
    /// Velocity at the switch [m/s].
    pub v_m_per_s: f64,
    /// The block's force at the switch \[N\].
    pub force_n: f64,
}

/// How far (relative) the speed may change over a full step for a new Stribeck series to be built
/// at its start; the paper's curve's series reaches 1e-3 or more between 1 µm/s and 1 m/s.
const SERIES_STEP_SHARE: f64 = 5e-4;

/// The most switches allowed inside one step before the run is declared Zeno.
const MAX_SWITCHES_PER_STEP_PER_BLOCK: usize = 64;

/// Integrates a [`Plant`] over intervals with steps of at most `max_step_s`.
#[derive(Debug, Clone)]
pub struct Integrator {
    max_step_s: f64,
    handling: SwitchHandling,
    counts: SwitchCounts,
    steps: u64,
    log: Option<(usize, Vec<SwitchEvent>)>,
    t_now: f64,
    // work buffers, each 2 + N long
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
    trial: Vec<f64>,
    probe: Vec<f64>,
    best: Vec<f64>,
    // the current modes as rate coefficients (Gms::freeze), refreshed at every step start
    coef: Vec<[f64; 4]>,
    any_slip: bool,
    // the step's start: its first stage, and the modes reduced to four scalars where they can be
    start: StepStart,
    // a local series of 1/s, kept across steps while the step's start speed is inside its radius
    series: Option<ReciprocalSeries>,
    use_series: bool,
    series_steps: u64,
    // the radius of the last series built (relative), to centre the next one ahead of the motion
    last_radius: f64,
    // whether steps may be taken reduced (StepStart), and how many were
    use_reduction: bool,
    reduced_steps: u64,
    // whether reduced steps may run on with the blocks composed at the end (`open_run`), and how
    // many steps did
    use_composition: bool,
    composed_steps: u64,
    // a run could not start (its first step would switch, or a sticking block is past the lower
    // bound's band): not tried again until the modes change or the next call
    compose_blocked: bool,
    // a run left open at the end of a call, the blocks in the state not yet brought up to date
    // (only with `defer_blocks`, which the closed loop sets: see `Integrator::set_defer_blocks`)
    run: Run,
    run_open: bool,
    // the block forces the run opened with
    run_f0: Vec<f64>,
    defer_blocks: bool,
}

impl Integrator {
    /// `max_step_s` must be finite and > 0.
    pub fn new(blocks: usize, max_step_s: f64, handling: SwitchHandling) -> Result<Self, SimError> {
        check_step("dt", max_step_s)?;
        let n = 2 + blocks;
        Ok(Self {
            max_step_s,
            handling,
            counts: SwitchCounts::new(blocks),
            steps: 0,
            log: None,
            t_now: 0.0,
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            tmp: vec![0.0; n],
            trial: vec![0.0; n],
            probe: vec![0.0; n],
            best: vec![0.0; n],
            coef: vec![[0.0; 4]; blocks],
            any_slip: false,
            start: StepStart::default(),
            series: None,
            use_series: true,
            series_steps: 0,
            last_radius: 0.0,
            use_reduction: true,
            reduced_steps: 0,
            use_composition: true,
            composed_steps: 0,
            compose_blocked: false,
            run: Run::default(),
            run_open: false,
            run_f0: vec![0.0; blocks],
            defer_blocks: false,
        })
    }

    /// Whether slipping steps take 1/s from a local series ([`StribeckCurve::reciprocal_series`],
    /// the default) or evaluate the curve at every stage. The series is used only within the
    /// radius where it is as accurate as the evaluation, so the two agree to round-off; this
    /// switch is there to check that, and to measure what the series saves.
    pub fn set_stribeck_series(&mut self, on: bool) {
        self.use_series = on;
        self.series = None;
    }

    /// Whether steps whose slipping blocks share one time constant are taken on four sums instead of
    /// block by block (the default; see `StepStart` in the source). The two agree to round-off; this
    /// switch is there to check that, and to measure what the reduction saves.
    pub fn set_reduced_steps(&mut self, on: bool) {
        self.use_reduction = on;
    }

    /// Whether consecutive reduced steps run on the four sums alone, with the blocks brought up to
    /// date once at the end of each run (the default; see `open_run` in the source). The two agree
    /// to round-off; this switch is there to check that, and to measure what it saves. It has no
    /// effect when reduced steps are off.
    pub fn set_composed_runs(&mut self, on: bool) {
        self.use_composition = on;
    }

    /// Lets a run of reduced steps that reaches the end of a call stay open into the next call: the
    /// state's x and v are written at the end of every call, its block forces only when the run
    /// ends, [`Integrator::sync_blocks`] is called, or a call's first step could switch a mode. For
    /// a caller that steps one sample per call and needs only x, v and the total friction between
    /// calls ([`Integrator::friction_now`]), syncs before it reads the blocks, and passes the same
    /// plant and state every time.
    pub(crate) fn set_defer_blocks(&mut self, on: bool) {
        self.defer_blocks = on;
    }

    /// Brings the state's block forces up to date (a no-op unless a run was left open). The run
    /// stays open and goes on from the forces it opened with, so when and how often this is called
    /// changes no result.
    pub(crate) fn sync_blocks(&mut self, state: &mut PlantState) {
        if self.run_open {
            self.close_run(state);
        }
    }

    /// The total friction `Σ F_i + f_v v` of `state` (as the open run holds it, if one is).
    pub(crate) fn friction_now(&self, plant: &Plant, state: &PlantState) -> f64 {
        if self.run_open {
            let r = &self.run.start.r0;
            plant.friction().friction_of_sum(r[1], r[2] + r[3])
        } else {
            plant.friction().friction(state.v(), state.forces())
        }
    }

    /// Whether the series held covers the speed `v` (the step's start) and may be used for it.
    #[inline]
    fn series_covers(&self, plant: &Plant, v: f64) -> bool {
        match &self.series {
            Some(series) => series.covers(v.abs()) && plant.friction().curve().made_series(series),
            None => false,
        }
    }

    /// After `k1` of a step whose start speed `v` the series held did not cover: a new series if
    /// it will serve several steps (building one costs about three evaluations of s), else none,
    /// and the stages evaluate s. With `ρ = |a|·dt/|v|`, the relative change of speed in a step:
    /// * `ρ ≤` [`SERIES_STEP_SHARE`]: centred on |v|;
    /// * `ρ ≤ R/2`, with R the radius of the last series built: centred ahead of the motion, at
    ///   `|v| (1 ± 3R/4)`, so that it covers |v| and at least three more steps (kept only if it covers
    ///   |v|). A step without a series evaluates s four times; building one costs about three.
    /// * else none.
    #[inline]
    fn renew_series(&mut self, plant: &Plant, v: f64, accel: f64) {
        let w = v.abs();
        let change = (accel * self.max_step_s).abs();
        let curve = plant.friction().curve();
        self.series = if !self.would_renew_series(v, accel) {
            None
        } else if change <= SERIES_STEP_SHARE * w {
            curve.reciprocal_series(w)
        } else {
            // change ≤ R/2 · w: would_renew_series holds and the first case did not
            let ahead = if v * accel > 0.0 { 0.75 } else { -0.75 } * self.last_radius;
            curve.reciprocal_series(w * (1.0 + ahead)).filter(|s| s.covers(w))
        };
        if let Some(series) = &self.series {
            self.last_radius = series.radius();
        }
    }

    /// Whether [`Integrator::renew_series`] would try to build a series at speed `v` and
    /// acceleration `accel` (it may still find none that covers `v`).
    #[inline]
    fn would_renew_series(&self, v: f64, accel: f64) -> bool {
        let (w, change) = (v.abs(), (accel * self.max_step_s).abs());
        self.use_series && (change <= SERIES_STEP_SHARE * w || change <= 0.5 * self.last_radius * w)
    }

    pub fn max_step_s(&self) -> f64 {
        self.max_step_s
    }
    /// Switches counted so far.
    pub fn counts(&self) -> &SwitchCounts {
        &self.counts
    }
    /// RK4 steps taken so far (event-location probes not included).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Of those, the steps that had a local series of 1/s for their stages
    /// ([`Integrator::set_stribeck_series`]).
    pub fn series_steps(&self) -> u64 {
        self.series_steps
    }

    /// Of those, the steps taken on four sums ([`Integrator::set_reduced_steps`]).
    pub fn reduced_steps(&self) -> u64 {
        self.reduced_steps
    }

    /// Of those, the steps taken in composed runs ([`Integrator::set_composed_runs`]).
    pub fn composed_steps(&self) -> u64 {
        self.composed_steps
    }

    /// Keeps a log of the first `capacity` switches (time, block, kind, v, F_i).
    pub fn log_switches(&mut self, capacity: usize) {
        self.log = Some((capacity, Vec::with_capacity(capacity.min(1 << 16))));
    }
    /// The switches logged so far (empty unless [`Integrator::log_switches`] was called).
    pub fn switch_log(&self) -> &[SwitchEvent] {
        self.log.as_ref().map(|(_, l)| l.as_slice()).unwrap_or(&[])
    }

    /// Brings the modes in line with the state (used at the start of a run and after switches).
    pub fn settle_modes(&mut self, plant: &Plant, state: &mut PlantState) {
        self.compose_blocked = false;
        let counts = &mut self.counts;
        let log = &mut self.log;
        let (t, v) = (self.t_now, state.y[1]);
        let forces = &state.y[2..];
        plant.friction().update_modes(v, forces, &mut state.modes, |i, tr| {
            counts.count(i, tr);
            if let Some((cap, l)) = log {
                if l.len() < *cap {
                    l.push(SwitchEvent {
                        t_s: t,
                        block: i,
                        transition: tr,
                        v_m_per_s: v,
                        force_n: forces[i],
                    });
                }
            }
        });
    }

    /// Advances `state` from `t0_s` to `t1_s` under the force `u(t)`.
    ///
    /// The interval is split into equal steps no longer than `max_step_s`. `u(t, x, v)` is evaluated
    /// at every RK4 stage with the stage's position and velocity: return a held value for a
    /// zero-order hold, a function of t, or a continuous state-feedback law. (It sees no block force:
    /// a reduced step has no per-block stage values; see `StepStart` in the source.)
    pub fn advance(
        &mut self,
        plant: &Plant,
        state: &mut PlantState,
        t0_s: f64,
        t1_s: f64,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
    ) -> Result<(), SimError> {
        let blocks = plant.blocks();
        let made_for = self.coef.len();
        if state.y.len() != 2 + blocks || state.modes.len() != blocks || made_for != blocks {
            return Err(SimError::input(
                "state",
                format!(
                    "is for {} blocks and the integrator for {made_for}; the plant has {blocks}",
                    state.modes.len()
                ),
            ));
        }
        let span = t1_s - t0_s;
        self.t_now = t0_s;
        self.compose_blocked = false;
        if !(span > 0.0) {
            return Ok(());
        }
        // equal sub-steps; the 1e-9 slack keeps an interval of exactly k·dt from becoming k+1 steps
        let n_sub = ((span / self.max_step_s) * (1.0 - 1e-9)).ceil().max(1.0) as u64;
        let limit = MAX_SWITCHES_PER_STEP_PER_BLOCK * plant.blocks().max(1);
        let check_curve = !plant.friction().curve().is_positive_everywhere();
        // the curve's onset singularity, once per interval (it grades the steps towards v = 0)
        let sing = plant.friction().curve().onset_singularity();
        let grid = SubSteps { t0_s, t1_s, n: n_sub };
        let compose =
            self.use_composition && self.use_reduction && !check_curve && self.handling == SwitchHandling::Locate;
        let mut j = 0;
        if self.run_open {
            // the run left open by the last call goes on, with this call's u
            let done = self.run_steps(plant, u, &grid, 0, sing, false);
            if done == n_sub {
                self.write_run_xv(state);
                return Ok(());
            }
            self.run_open = false;
            self.close_run(state);
            j = done;
        }
        'sub: while j < n_sub {
            let (ta, tb) = grid.bounds(j);
            let mut t = ta;
            let mut switches = 0usize;
            let mut refinements = 0usize;
            // time to a located velocity zero that ends a slip phase, approached by graded steps
            let mut located_zero: Option<f64> = None;
            while t < tb {
                let mut h = tb - t;
                self.any_slip = plant.friction().freeze(&state.modes, &mut self.coef);
                let stale = self.any_slip && !self.series_covers(plant, state.y[1]);
                if stale {
                    self.series = None;
                }
                let inv_s = inverse_s(&self.series, self.any_slip);
                let u0 = u(t, state.y[0], state.y[1]);
                self.start = StepStart::new(plant, &self.coef, inv_s, u0, &state.y, &mut self.k1, self.use_reduction);
                self.reduced_steps += self.start.reduced as u64;
                if stale {
                    self.renew_series(plant, state.y[1], self.start.accel);
                }
                self.series_steps += (self.any_slip && self.series.is_some()) as u64;
                if self.handling == SwitchHandling::Locate {
                    if let Some(s) =
                        self.graded_step(sing, state.y[1], self.start.accel, t, located_zero.map(|tz| tz - t))
                    {
                        h = h.min(s);
                    }
                }
                // a run saves nothing on one sub-step, unless it may stay open into the next call
                if compose
                    && (j + 1 < n_sub || self.defer_blocks)
                    && !self.compose_blocked
                    && self.start.reduced
                    && t == ta
                    && h == tb - t
                    && located_zero.is_none()
                {
                    if self.open_run(plant, state, &grid, j) {
                        let done = self.run_steps(plant, u, &grid, j, sing, true);
                        if done > 0 {
                            if j + done == n_sub && self.defer_blocks {
                                self.write_run_xv(state);
                                self.run_open = true;
                                return Ok(());
                            }
                            self.close_run(state);
                            j += done;
                            continue 'sub;
                        }
                    }
                    self.compose_blocked = true;
                }
                rk4_from_start(
                    plant,
                    (&self.coef, inverse_s(&self.series, self.any_slip)),
                    &self.start,
                    u,
                    t,
                    h,
                    &state.y,
                    &mut self.trial,
                    [&mut self.k1, &mut self.k2, &mut self.k3, &mut self.k4, &mut self.tmp],
                );
                self.steps += 1;
                if let Some(bad) = self.trial.iter().position(|v| !v.is_finite()) {
                    return Err(non_finite(bad, t + h, t));
                }
                let t_next = if h == tb - t { tb } else { t + h };
                if check_curve && self.any_slip {
                    for v in [state.y[1], self.trial[1]] {
                        let s = plant.friction().stribeck(v);
                        if !(s > 0.0) {
                            return Err(SimError::StribeckNotPositive {
                                t_s: t_next,
                                speed_m_per_s: v.abs(),
                                s_n: s,
                            });
                        }
                    }
                }
                match self.handling {
                    SwitchHandling::StepEnd => {
                        state.y.copy_from_slice(&self.trial);
                        t = t_next;
                        self.t_now = t;
                        self.settle_modes(plant, state);
                    }
                    SwitchHandling::Locate => match self.earliest_switch(plant, state, u, t, h) {
                        None => {
                            state.y.copy_from_slice(&self.trial);
                            t = t_next;
                            located_zero = located_zero.filter(|&tz| tz > t);
                        }
                        Some((tau, slip_end)) => {
                            if slip_end && tau > self.jump_distance(sing, self.start.accel, t) {
                                // too far to jump to the zero in one step: approach it
                                located_zero = Some(t + tau);
                                refinements += 1;
                                if refinements > 64 * limit {
                                    return Err(SimError::TooManySwitches { t_s: tb, limit });
                                }
                                continue;
                            }
                            state.y.copy_from_slice(&self.best);
                            t = if tau >= h { t_next } else { t + tau };
                            located_zero = None;
                            self.t_now = t;
                            self.settle_modes(plant, state);
                            switches += 1;
                            if switches > limit {
                                return Err(SimError::TooManySwitches { t_s: tb, limit });
                            }
                        }
                    },
                }
            }
            j += 1;
        }
        Ok(())
    }

    /// A run of reduced steps from the start of sub-step `j`, whose first step `self.start` holds:
    /// the steps run on the four sums `[x, v, G, Q]` and the blocks are composed once at the end.
    /// It is set up in `self.run`; false if a sticking block is already outside the band below.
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
    fn open_run(&mut self, plant: &Plant, state: &PlantState, grid: &SubSteps, j: u64) -> bool {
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
        self.run_f0.copy_from_slice(forces);
        self.run = Run {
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
    fn run_steps(
        &mut self,
        plant: &Plant,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        grid: &SubSteps,
        j: u64,
        sing: Option<OnsetSingularity>,
        first_ready: bool,
    ) -> u64 {
        let inv_s = inverse_s(&self.series, self.any_slip);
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
        } = self.run;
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
            self.steps += done;
            self.reduced_steps += done - counted;
            self.series_steps += (done - counted) * matches!(inv_s, InverseS::Series(_)) as u64;
            self.composed_steps += done;
            self.t_now = t_done;
        }
        self.run.start = start;
        self.run.phi_m1 = phi_m1;
        self.run.psi = psi;
        self.run.d = d;
        done
    }

    /// Writes the run's state into `state`: x, v and every block.
    /// From the forces the run opened with (`self.run_f0`), so that writing them midway
    /// ([`Integrator::sync_blocks`]) leaves the run, and so the results, as they were.
    fn close_run(&self, state: &mut PlantState) {
        self.write_run_xv(state);
        let run = &self.run;
        compose_blocks(&mut state.y[2..], &self.run_f0, &self.coef, run.d, run.phi_m1, run.psi);
    }

    /// Writes the run's x and v into `state` (what a call leaves while the run stays open).
    #[inline(always)]
    fn write_run_xv(&self, state: &mut PlantState) {
        state.y[0] = self.run.start.r0[0];
        state.y[1] = self.run.start.r0[1];
    }

    /// The earliest switch in the trial step `[t, t+h]` (state in `self.trial`): its offset τ,
    /// with the state there left in `self.best`. `None` if no switching function fired.
    fn earliest_switch(
        &mut self,
        plant: &Plant,
        state: &PlantState,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
    ) -> Option<(f64, bool)> {
        let g = plant.friction();
        let v_end = self.trial[1];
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
                    let f = self.trial[2 + i];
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
            let g1 = switching_value(plant, mode, i, &self.trial);
            let tau = self.locate(plant, state, u, t, h, mode, i, g0, g1, best_tau);
            if tau < best_tau {
                best_tau = tau;
                found = true;
                best_is_slip_end = !mode.is_stick();
            }
        }
        found.then_some((best_tau, best_is_slip_end))
    }

    /// The largest step the curve's onset singularity allows, or `None` if it imposes no limit.
    ///
    /// With a Stribeck term `(|v|/V)^e` of non-integer `e`, the slip law is singular where v = 0:
    /// at the end of every slip phase, and just behind a breakaway at small speed. With
    /// `T = V/|v̇|` and δ the time to (or since) that zero, an RK4 step of size s that comes
    /// within δ errs by about `s⁵ δ^(e−4) T^(−e)`; keeping that at an ordinary step's
    /// `h⁵ T^(−4)` gives `s = h (δ/T)^((4−e)/5) = h (|v|/V)^((4−e)/5)`. Once δ is below
    /// `d_min = T (h/T)^(5/(1+e))` one step across it errs no more than that, so:
    /// * decelerating towards the zero (or towards one already located, `to_zero`): at most half
    ///   the remaining distance, and no limit once it is below `d_min` (the switch is then located);
    /// * accelerating away from it: never less than `d_min`.
    ///
    /// `v` and `a` are the speed and acceleration at the step's start.
    #[inline]
    fn graded_step(&self, sing: Option<OnsetSingularity>, v: f64, a: f64, t: f64, to_zero: Option<f64>) -> Option<f64> {
        let sing = sing?;
        let e = sing.exponent;
        if e >= 4.0 || !self.any_slip {
            return None;
        }
        let h = self.max_step_s;
        let decelerating = v * a < 0.0;
        // Fast path, the same step without the two powers: at |v| > V the rule allows > h, and a
        // zero further than h (with h ≤ T = V/|a|) is further than d_min = T (h/T)^(5/(1+e)) ≤ h.
        if v.abs() >= sing.speed_scale_m_per_s * (1.0 + 1e-6) {
            let far = 2.0 * h.max(self.jump_floor(t));
            let slow = h * a.abs() <= sing.speed_scale_m_per_s;
            match to_zero {
                // No zero located. Accelerating, there is no limit; decelerating towards a zero at
                // |v/a| beyond `far`, half the distance is more than a step: no limit either.
                // Decided without the division and with one branch, which a steady slip predicts
                // whatever the sign of its small acceleration (`h.min(s)` with s = |v/a|/2 would
                // put the division on the chain from one step to the next).
                None => {
                    if !decelerating | ((v.abs() > far * a.abs()) & slow) {
                        return None;
                    }
                }
                Some(d) if d > far && slow => return Some(0.5 * d),
                Some(_) => {}
            }
        }
        let to_zero = to_zero.or(decelerating.then(|| -v / a));
        let s_rule = h * (v.abs() / sing.speed_scale_m_per_s).powf((4.0 - e) / 5.0);
        let d_min = self.jump_distance(Some(sing), a, t);
        // 1e-4·h bounds the cost of sliding at a vanishing speed; halving always makes progress
        // because d > d_min ≥ 1000 ulp(t)
        let s = match to_zero {
            Some(d) if d <= d_min => return None,
            Some(d) => s_rule.max(1e-4 * h).min(0.5 * d),
            None => s_rule.max(d_min).max(1e-4 * h),
        };
        Some(s)
    }

    /// The least `d_min`: 1000 ulp of the time, so that halving towards a zero always makes progress.
    #[inline]
    fn jump_floor(&self, t: f64) -> f64 {
        1e3 * f64::EPSILON * t.abs().max(self.max_step_s)
    }

    /// `d_min` of [`Integrator::graded_step`]: how close to a velocity zero one step may jump, with
    /// the acceleration `a` at the step's start.
    fn jump_distance(&self, sing: Option<OnsetSingularity>, a: f64, t: f64) -> f64 {
        let h = self.max_step_s;
        let floor = self.jump_floor(t);
        let Some(sing) = sing else {
            return f64::INFINITY;
        };
        let e = sing.exponent;
        let accel = a.abs();
        if !(accel > 0.0) || e >= 4.0 {
            return f64::INFINITY;
        }
        let time_scale = sing.speed_scale_m_per_s / accel;
        (time_scale * (h / time_scale).powf(5.0 / (1.0 + e))).max(floor)
    }

    /// Illinois regula falsi on `τ ↦ g(RK4_τ(y0))` over `[0, h]`; returns the first τ at which the
    /// switching condition holds and leaves the state there in `self.best` if τ < `best_so_far`.
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &mut self,
        plant: &Plant,
        state: &PlantState,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
        mode: BlockMode,
        i: usize,
        mut ga: f64,
        mut gb: f64,
        best_so_far: f64,
    ) -> f64 {
        let (mut a, mut b) = (0.0f64, h);
        let mut side = 0i8;
        // resolve τ to well below the round-off of t itself
        let tol = (4.0 * f64::EPSILON * t.abs().max(h)).max(1e-3 * f64::EPSILON * h);
        let mut b_state_is_trial = true;
        for _ in 0..200 {
            if b - a <= tol {
                break;
            }
            let mut c = b - gb * (b - a) / (gb - ga);
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            // from the step's own first stage, so that a probe at c = h reproduces the trial step
            rk4_from_start(
                plant,
                (&self.coef, inverse_s(&self.series, self.any_slip)),
                &self.start,
                u,
                t,
                c,
                &state.y,
                &mut self.probe,
                [&mut self.k1, &mut self.k2, &mut self.k3, &mut self.k4, &mut self.tmp],
            );
            let gc = switching_value(plant, mode, i, &self.probe);
            if fires(mode, gc) {
                b = c;
                gb = gc;
                b_state_is_trial = false;
                if b < best_so_far {
                    self.best.copy_from_slice(&self.probe);
                }
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                ga = gc;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            }
        }
        if b_state_is_trial && b < best_so_far {
            self.best.copy_from_slice(&self.trial);
        }
        b
    }
}

/// A run of reduced steps ([`Integrator::open_run`]): the current step's start (its `r0` the four
/// sums now), the blocks' maps since the run opened, and the bounds that keep every mode.
#[derive(Debug, Clone, Copy, Default)]
struct Run {
    start: StepStart,
    /// Φ − 1, Ψ and D: a slipping block holds `F⁰ + (Φ−1) F⁰ + Ψ β_i`, a sticking one `F⁰ + k_i D`
    phi_m1: f64,
    psi: f64,
    d: f64,
    d_lo: f64,
    d_hi: f64,
    w_max: f64,
    slip_pos: bool,
    slip_neg: bool,
}

/// The equal sub-steps an interval of [`Integrator::advance`] is split into.
#[derive(Debug, Clone, Copy)]
struct SubSteps {
    t0_s: f64,
    t1_s: f64,
    n: u64,
}

impl SubSteps {
    /// Sub-step j's start and end (the interval's own ends exactly).
    #[inline]
    fn bounds(&self, j: u64) -> (f64, f64) {
        let start = if j == 0 { self.t0_s } else { self.end_of(j - 1) };
        (start, self.end_of(j))
    }

    /// Sub-step j's end.
    #[inline]
    fn end_of(&self, j: u64) -> f64 {
        if j + 1 == self.n {
            self.t1_s
        } else {
            self.t0_s + (self.t1_s - self.t0_s) * ((j + 1) as f64) / (self.n as f64)
        }
    }
}

/// How the stages of a step get 1/s: not at all when no block slips, else from the series if there
/// is one.
#[inline]
fn inverse_s(series: &Option<ReciprocalSeries>, any_slip: bool) -> InverseS<'_> {
    match (series, any_slip) {
        (_, false) => InverseS::Unused,
        (Some(series), true) => InverseS::Series(series),
        (None, true) => InverseS::Evaluate,
    }
}

/// The switching function of block `i` in `mode` at state `y`.
#[inline]
fn switching_value(plant: &Plant, mode: BlockMode, i: usize, y: &[f64]) -> f64 {
    match mode {
        BlockMode::Slip(d) => d.sign() * y[1],
        BlockMode::Stick => {
            let g = plant.friction();
            g.breakaway_margin(i, g.stribeck(y[1]), y[2 + i])
        }
    }
}

#[inline]
fn fires(mode: BlockMode, g: f64) -> bool {
    match mode {
        BlockMode::Slip(_) => g <= 0.0,
        BlockMode::Stick => g < 0.0,
    }
}

fn non_finite(index: usize, t_end: f64, t_start: f64) -> SimError {
    let what = match index {
        0 => "position x".to_string(),
        1 => "velocity v".to_string(),
        i => format!("block force F_{}", i - 1),
    };
    SimError::NonFinite {
        t_s: t_end,
        last_good_t_s: t_start,
        what,
    }
}

/// One classical RK4 step of size `h` from `(t, y0)` into `out`, modes frozen, with `k[0]` already
/// holding `ẏ(t, y0)`: block by block.
#[inline]
pub(crate) fn rk4_from_k1(
    plant: &Plant,
    (coef, inv_s): (&[[f64; 4]], InverseS<'_>),
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    t: f64,
    h: f64,
    y0: &[f64],
    out: &mut [f64],
    [k1, k2, k3, k4, tmp]: [&mut Vec<f64>; 5],
) {
    // zipped iterators: no bounds checks in the stage updates
    let stage = |tmp: &mut [f64], k: &[f64], c: f64| {
        for ((t, &y), &k) in tmp.iter_mut().zip(y0).zip(k) {
            *t = y + c * k;
        }
    };
    // u is evaluated at every stage, from the stage state: a held value, a function of time, or
    // continuous state feedback
    let th = t + 0.5 * h;
    stage(tmp, k1, 0.5 * h);
    plant.rhs_frozen(coef, inv_s, u(th, tmp[0], tmp[1]), tmp, k2);
    stage(tmp, k2, 0.5 * h);
    plant.rhs_frozen(coef, inv_s, u(th, tmp[0], tmp[1]), tmp, k3);
    stage(tmp, k3, h);
    plant.rhs_frozen(coef, inv_s, u(t + h, tmp[0], tmp[1]), tmp, k4);
    let h6 = h / 6.0;
    for ((((o, &y), &a), &b), (&c, &d)) in out
        .iter_mut()
        .zip(y0)
        .zip(k1.iter())
        .zip(k2.iter())
        .zip(k3.iter().zip(k4.iter()))
    {
        *o = y + h6 * (a + 2.0 * (b + c) + d);
    }
}

/// The start of a step with frozen modes: `ẏ` there, and the modes reduced where they can be.
///
/// **The reduction.** With the modes frozen, block i's rate is `Ḟ_i = A_i v + β_i − μ_i F_i/s(v)`
/// ([`Gms::freeze`](frictionlab_core::friction::Gms::freeze): sticking `A_i = k_i`, slipping
/// `β_i = C_i B_i`, `μ_i = C_i E_i`). When every slipping block has the same μ (always so with the
/// paper's law, whose μ is C; with Al-Bender's when the slipping α_i are equal), the sums
/// `G = Σ_slip F_i` and `Q = Σ_stick F_i` obey a closed system of their own,
/// `Ġ = Σβ_i − μ G/s(v)`, `Q̇ = (Σ_stick k_i) v`, `m v̇ = u − G − Q − f_v v`, `ẋ = v`,
/// and RK4 commutes with that linear map: stepping the four scalars gives the x, v and force sum
/// that stepping the N blocks gives, to round-off. The blocks then follow from the four stages:
/// a sticking block gains `k_i Δ` with `Δ = h/6 (v_1 + 2v_2 + 2v_3 + v_4)`, and a slipping one,
/// whose stages are linear in `(F_i, β_i)`, ends at `F_i + (φ−1) F_i + ψ β_i` with the same φ, ψ
/// for every block. The chain from one stage to the next no longer runs through N blocks.
#[derive(Debug, Clone, Copy, Default)]
struct StepStart {
    /// whether the step is taken reduced (else block by block, from `k1` in the integrator)
    reduced: bool,
    /// v̇ at the start
    accel: f64,
    mu: f64,
    beta: f64,
    stiffness: f64,
    /// the reduced state `[x, v, G, Q]` and its rate at the start
    r0: [f64; 4],
    k1: [f64; 4],
    /// 1/s at the start (0 if no block slips)
    q1: f64,
}

impl StepStart {
    /// `k1` receives `ẏ` block by block when the modes cannot be reduced (or `reduce` is false).
    #[inline]
    fn new(
        plant: &Plant,
        coef: &[[f64; 4]],
        inv_s: InverseS<'_>,
        u: f64,
        y: &[f64],
        k1: &mut [f64],
        reduce: bool,
    ) -> Self {
        let (mut mu, mut beta, mut stiffness, mut g, mut q) = (f64::NAN, 0.0, 0.0, 0.0, 0.0);
        let mut reduced = reduce;
        for (&f, &[a, b, c, e]) in y[2..].iter().zip(coef) {
            if a != 0.0 {
                stiffness += a;
                q += f;
            } else {
                let m = c * e;
                reduced &= mu.is_nan() || m == mu;
                mu = m;
                beta += c * b;
                g += f;
            }
        }
        if !reduced {
            plant.rhs_frozen(coef, inv_s, u, y, k1);
            return Self {
                accel: k1[1],
                ..Self::default()
            };
        }
        let mu = if mu.is_nan() { 0.0 } else { mu };
        let r0 = [y[0], y[1], g, q];
        let q1 = plant.friction().reciprocal_s(y[1], inv_s);
        let mut out = Self {
            reduced: true,
            accel: 0.0,
            mu,
            beta,
            stiffness,
            r0,
            k1: [0.0; 4],
            q1,
        };
        out.k1 = out.rate(plant, u, q1, &r0);
        out.accel = out.k1[1];
        out
    }

    /// The reduced right-hand side at `r = [x, v, G, Q]`, with 1/s(v) = `q`.
    #[inline(always)]
    fn rate(&self, plant: &Plant, u: f64, q: f64, r: &[f64; 4]) -> [f64; 4] {
        let friction = plant.friction().friction_of_sum(r[1], r[2] + r[3]);
        [
            r[1],
            plant.acceleration(u, friction),
            self.beta - self.mu * q * r[2],
            self.stiffness * r[1],
        ]
    }
}

/// What a reduced RK4 step gives: the four sums at its end, and what each block's force gains.
#[derive(Debug, Clone, Copy)]
struct ReducedStep {
    /// `[x, v, G, Q]` at the step's end
    end: [f64; 4],
    /// the step in x: a sticking block's force gains `k_i Δ`
    delta: f64,
    /// a slipping block's force goes from F to `F + (φ−1) F + ψ β_i`
    phi_m1: f64,
    psi: f64,
}

/// The reduced RK4 step of size `h` from `start` (which must be reduced) at time `t`.
///
/// The stages are written out, with one association chosen for speed: the stage velocity is
/// `(v₀ + cκ p) − cκ G`, where `p = u − Q − f_v v` is the force on the mass but the slipping blocks'
/// and κ = 1/m, rather than `v₀ + c κ (u − (G + Q + f_v v))`. G depends on the previous stage's
/// 1/s, which is the longest chain from one stage to the next (a series or an evaluation of s);
/// p does not, so its part is ready early and G meets one multiply and one subtraction instead of
/// three additions and two multiplies. (The same association for G itself gains nothing on the
/// clock and loses accuracy: `G₀ + cβ` and `c μ q G` nearly cancel in a steady slip.) It rounds
/// differently from the block-by-block step; `reduced_steps_agree_with_block_by_block` bounds that.
#[inline(always)]
fn reduced_rk4(
    plant: &Plant,
    inv_s: InverseS<'_>,
    start: &StepStart,
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    t: f64,
    h: f64,
) -> ReducedStep {
    let g = plant.friction();
    let (kap, fv) = (plant.inv_mass(), g.viscous_n_s_per_m());
    let (mu, beta, stiffness) = (start.mu, start.beta, start.stiffness);
    let [x0, v0, g0, q0] = start.r0;
    let (hh, th) = (0.5 * h, t + 0.5 * h);
    // stage 1 is the step's start: v̇ = a1, μ/s = m1
    let (a1, m1) = (start.k1[1], mu * start.q1);
    // stage 2 (c = h/2)
    let x2 = x0 + hh * v0;
    let v2 = v0 + hh * a1;
    let g2 = g0 + hh * (beta - m1 * g0);
    let p2 = u(th, x2, v2) - (q0 + (hh * stiffness) * v0) - fv * v2;
    let m2 = mu * g.reciprocal_s(v2, inv_s);
    // stage 3 (c = h/2)
    let x3 = x0 + hh * v2;
    let v3 = (v0 + (hh * kap) * p2) - (hh * kap) * g2;
    let g3 = g0 + hh * (beta - m2 * g2);
    let p3 = u(th, x3, v3) - (q0 + (hh * stiffness) * v2) - fv * v3;
    let m3 = mu * g.reciprocal_s(v3, inv_s);
    // stage 4 (c = h)
    let x4 = x0 + h * v3;
    let v4 = (v0 + (h * kap) * p3) - (h * kap) * g3;
    let g4 = g0 + h * (beta - m3 * g3);
    let p4 = u(t + h, x4, v4) - (q0 + (h * stiffness) * v3) - fv * v4;
    let m4 = mu * g.reciprocal_s(v4, inv_s);
    // the weights 1, 2, 2, 1: x from the stage velocities, v from the stage accelerations κ(p − G)
    let h6 = h / 6.0;
    // Δ, the step in x, is also what every sticking block's force gains per unit stiffness
    let delta = h6 * (v0 + 2.0 * (v2 + v3) + v4);
    let (a2, a3) = (kap * p2 - kap * g2, kap * p3 - kap * g3);
    let v_end = (v0 + h6 * (a1 + 2.0 * (a2 + a3) + kap * p4)) - (h6 * kap) * g4;
    // φ − 1 and ψ for the slipping blocks, from the stages of F' = β − m F started at (F, β) =
    // (1, 0) and (0, 1)
    let s1 = -m1;
    let s2 = -m2 * (1.0 + hh * s1);
    let s3 = -m3 * (1.0 + hh * s2);
    let s4 = -m4 * (1.0 + h * s3);
    let phi_m1 = h6 * (s1 + 2.0 * (s2 + s3) + s4);
    let b2 = 1.0 - m2 * hh;
    let b3 = 1.0 - m3 * (hh * b2);
    let b4 = 1.0 - m4 * (h * b3);
    let psi = h6 * (1.0 + 2.0 * (b2 + b3) + b4);
    // the sums as the blocks would add up: G + (φ−1) G + ψ Σβ_i, and Q + (Σk_i) Δ
    let end = [
        x0 + delta,
        v_end,
        g0 + (phi_m1 * g0 + psi * beta),
        q0 + stiffness * delta,
    ];
    ReducedStep {
        end,
        delta,
        phi_m1,
        psi,
    }
}

/// One RK4 step of size `h` from `(t, y0)` into `out`, modes frozen, from the step's start: reduced
/// when it could be ([`StepStart`]), else block by block from `k[0]` (which then holds `ẏ(t, y0)`).
#[inline]
#[allow(clippy::too_many_arguments)]
fn rk4_from_start(
    plant: &Plant,
    (coef, inv_s): (&[[f64; 4]], InverseS<'_>),
    start: &StepStart,
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    t: f64,
    h: f64,
    y0: &[f64],
    out: &mut [f64],
    k: [&mut Vec<f64>; 5],
) {
    if !start.reduced {
        return rk4_from_k1(plant, (coef, inv_s), u, t, h, y0, out, k);
    }
    let step = reduced_rk4(plant, inv_s, start, u, t, h);
    out[0] = step.end[0];
    out[1] = step.end[1];
    compose_blocks(&mut out[2..], &y0[2..], coef, step.delta, step.phi_m1, step.psi);
}

/// The block forces after reduced steps from `f0` (one step, or a run of them): a sticking block
/// (rate coefficients `[k_i, 0, 0, 0]`, [`Gms::freeze`](frictionlab_core::friction::Gms::freeze))
/// gains `k_i d`, a slipping one goes to `F⁰ + (φ−1) F⁰ + ψ β_i` with `β_i = C_i B_i`.
#[inline(always)]
fn compose_blocks(out: &mut [f64], f0: &[f64], coef: &[[f64; 4]], d: f64, phi_m1: f64, psi: f64) {
    for ((o, &f), &[a, b, c, _]) in out.iter_mut().zip(f0).zip(coef) {
        *o = if a != 0.0 {
            f + a * d
        } else {
            f + (phi_m1 * f + psi * (c * b))
        };
    }
}
