//! Integrators of the plant: a fixed-step RK4 that locates every friction-mode switch inside
//! its step, behind one trait ([`Stepper`]) so that the runs above are written once.
//!
//! * [`gms::Integrator`]: GMS's own, specialised integrator (reduced and composed steps, a local
//!   series of 1/s, steps graded towards the Stribeck curve's onset singularity);
//! * [`hybrid::HybridRk4`]: the same method for any [`FrictionModel`], written over the trait's
//!   rates and switching functions alone; the one a new model gets until it earns its own.
//!
//! [`Simulate`] ties a model to its integrator.

pub mod gms;
pub mod hybrid;

use frictionlab_core::friction::{FrictionModel, Transition};

use crate::error::SimError;
use crate::plant::{GmsModel, Plant, PlantState};

pub use gms::{GmsOptions, Integrator};
pub use hybrid::HybridRk4;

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

/// Per-element counts of regime changes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SwitchCounts {
    /// sticking → slipping, per element.
    pub breakaway: Vec<u64>,
    /// slipping → sticking, per element.
    pub stick: Vec<u64>,
}

impl SwitchCounts {
    pub fn new(elements: usize) -> Self {
        Self {
            breakaway: vec![0; elements],
            stick: vec![0; elements],
        }
    }
    pub(crate) fn count(&mut self, i: usize, t: Transition) {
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
    /// The element (GMS: the block) that switched, 0-based.
    pub block: usize,
    pub transition: Transition,
    /// Velocity at the switch [m/s].
    pub v_m_per_s: f64,
    /// The element's state at the switch (GMS: the block's force \[N\]; NaN for a model whose
    /// elements have no state of their own).
    pub force_n: f64,
}

/// The most switches allowed inside one step before the run is declared Zeno.
pub(crate) const MAX_SWITCHES_PER_STEP_PER_BLOCK: usize = 64;

/// The equal sub-steps an interval of [`Stepper::advance`] is split into.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SubSteps {
    pub(crate) t0_s: f64,
    pub(crate) t1_s: f64,
    pub(crate) n: u64,
}

impl SubSteps {
    /// Sub-step j's start and end (the interval's own ends exactly).
    #[inline]
    pub(crate) fn bounds(&self, j: u64) -> (f64, f64) {
        let start = if j == 0 { self.t0_s } else { self.end_of(j - 1) };
        (start, self.end_of(j))
    }

    /// Sub-step j's end.
    #[inline]
    pub(crate) fn end_of(&self, j: u64) -> f64 {
        if j + 1 == self.n {
            self.t1_s
        } else {
            self.t0_s + (self.t1_s - self.t0_s) * ((j + 1) as f64) / (self.n as f64)
        }
    }
}

/// What a model's integrator offers the runs: advance the plant over an interval under a force
/// `u(t, x, v)` evaluated at every stage, locating the mode switches inside.
pub trait Stepper<F: FrictionModel>: Sized {
    /// An integrator for `plant` with steps of at most `max_step_s` (finite, > 0).
    fn for_plant(plant: &Plant<F>, max_step_s: f64, handling: SwitchHandling) -> Result<Self, SimError>;
    /// Applies the options that concern integration (those a model's integrator has no use for are
    /// ignored).
    fn configure(&mut self, opts: &StepperOptions);
    /// Brings the modes in line with the state (at the start of a run).
    fn settle_modes(&mut self, plant: &Plant<F>, state: &mut PlantState<F::Mode>);
    /// Advances `state` from `t0_s` to `t1_s` in equal steps no longer than the integrator's
    /// largest step.
    fn advance(
        &mut self,
        plant: &Plant<F>,
        state: &mut PlantState<F::Mode>,
        t0_s: f64,
        t1_s: f64,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
    ) -> Result<(), SimError>;
    /// Brings the state's internal states up to date, if the integrator defers them
    /// ([`StepperOptions::defer_states`]); when and how often it is called changes no result.
    fn sync(&mut self, _state: &mut PlantState<F::Mode>) {}
    /// The total friction of `state` (as the integrator holds it) under the applied force `u`
    /// (which only a model with [`FrictionModel::USES_FORCE`] reads: a stuck static model's friction
    /// is the force that holds it).
    fn friction_now(&self, plant: &Plant<F>, state: &PlantState<F::Mode>, u: f64) -> f64 {
        plant
            .friction()
            .friction_with_force(state.v(), state.z(), &state.modes, u)
    }
    /// Switches counted so far, per element.
    fn counts(&self) -> &SwitchCounts;
    /// RK4 steps taken so far (event-location probes not included).
    fn steps(&self) -> u64;
    /// The switches logged so far ([`StepperOptions::log_switches`]).
    fn switch_log(&self) -> &[SwitchEvent];
}

/// The options of an integrator that a run sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepperOptions {
    /// Keep a log of the first this-many switches (0: none).
    pub log_switches: usize,
    /// The GMS integrator's own options (every other integrator ignores them).
    pub gms: gms::GmsOptions,
    /// Let the internal states lag between calls until [`Stepper::sync`] (for callers that read
    /// only x, v and [`Stepper::friction_now`] between calls, and sync before anything else).
    pub defer_states: bool,
    /// [`HybridRk4`]: the largest `|λ| h` of a step, λ the model's
    /// [`fastest_rate`](frictionlab_core::friction::FrictionModel::fastest_rate) (default
    /// [`MAX_RATE_TIMES_STEP`](hybrid::MAX_RATE_TIMES_STEP)); the knob a convergence study varies
    /// where a stiff model's steps are bounded by its rate rather than by dt.
    pub max_rate_times_step: f64,
}

impl Default for StepperOptions {
    fn default() -> Self {
        Self {
            log_switches: 0,
            gms: gms::GmsOptions::default(),
            defer_states: false,
            max_rate_times_step: hybrid::MAX_RATE_TIMES_STEP,
        }
    }
}

/// How a run advances its plant over an interval: [`Plain`] (the stepper's own advance) or
/// [`Payloaded`] (across a payload change). A run is generic over it, so that a plant without a
/// payload runs exactly the code it ran before payloads existed (measured: a run that only carried
/// the payload's branch ran 3-11% slower, code layout in the hot loop).
pub(crate) trait Advance<F: FrictionModel> {
    fn advance<S: Stepper<F>>(
        &self,
        integ: &mut S,
        state: &mut PlantState<F::Mode>,
        t0_s: f64,
        t1_s: f64,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
    ) -> Result<(), SimError>;
}

/// A plant without a payload change.
pub(crate) struct Plain<'a, F>(pub(crate) &'a Plant<F>);

impl<F: FrictionModel> Advance<F> for Plain<'_, F> {
    #[inline(always)]
    fn advance<S: Stepper<F>>(
        &self,
        integ: &mut S,
        state: &mut PlantState<F::Mode>,
        t0_s: f64,
        t1_s: f64,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
    ) -> Result<(), SimError> {
        integ.advance(self.0, state, t0_s, t1_s, u)
    }
}

/// A run's plant before and after its payload change ([`Plant::with_payload`]): the interval that
/// holds the change is split there and continued with the heavier plant (the state continuous).
pub(crate) struct Payloaded<'a, F> {
    before: &'a Plant<F>,
    time_s: f64,
    after: Plant<F>,
}

impl<'a, F: FrictionModel + Clone> Payloaded<'a, F> {
    /// `None` for a plant without a payload.
    pub(crate) fn new(plant: &'a Plant<F>) -> Option<Self> {
        Some(Self {
            before: plant,
            time_s: plant.payload()?.time_s,
            after: plant.after_payload()?,
        })
    }
}

impl<F: FrictionModel + Clone> Advance<F> for Payloaded<'_, F> {
    fn advance<S: Stepper<F>>(
        &self,
        integ: &mut S,
        state: &mut PlantState<F::Mode>,
        t0_s: f64,
        t1_s: f64,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
    ) -> Result<(), SimError> {
        let tp = self.time_s;
        if t0_s >= tp {
            integ.advance(&self.after, state, t0_s, t1_s, u)
        } else if t1_s > tp {
            integ.advance(self.before, state, t0_s, tp, u)?;
            integ.advance(&self.after, state, tp, t1_s, u)
        } else {
            integ.advance(self.before, state, t0_s, t1_s, u)
        }
    }
}

/// The open-loop runs (a force profile or function) hold the mass fixed: a plant with a payload
/// change is refused there, by name. (They ran 10% slower with the payload's path compiled in, and
/// a payload is a closed-loop scenario: run the two masses as two runs, the second from the first's
/// final state, which is what the closed loop does at the change.)
pub(crate) fn refuse_payload<F: FrictionModel>(plant: &Plant<F>) -> Result<(), SimError> {
    match plant.payload() {
        Some(p) => Err(SimError::input(
            "payload",
            format!(
                "at {} s: an open-loop run holds the mass fixed; a payload change runs in closed loop (track, sweeps)",
                p.time_s
            ),
        )),
        None => Ok(()),
    }
}

/// A payload change at or past the run's end is no change in the run: an error naming it.
pub(crate) fn check_payload<F: FrictionModel>(plant: &Plant<F>, t0_s: f64, t_end_s: f64) -> Result<(), SimError> {
    match plant.payload() {
        Some(p) if !(p.time_s > t0_s && p.time_s < t_end_s) => Err(SimError::input(
            "payload time_s",
            format!("= {} s is outside the run ({t0_s} s to {t_end_s} s)", p.time_s),
        )),
        _ => Ok(()),
    }
}

/// A friction model the simulation layer can integrate: it names its integrator.
pub trait Simulate: FrictionModel + Clone + Send + Sync {
    type Stepper: Stepper<Self> + Send;
}

impl Simulate for GmsModel {
    type Stepper = Integrator;
}

/// Every registry model marked `hybrid` runs on [`HybridRk4`]: a new model's one line in
/// [`frictionlab_core::for_each_model!`] is its `Simulate` impl.
macro_rules! simulate_hybrid {
    (() $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        $(simulate_hybrid!(@one $i {$t} <$($g),*>);)*
    };
    (@one own {$t:ty} <$($g:ident),*>) => {};
    (@one hybrid {$t:ty} <$($g:ident),*>) => {
        impl<$($g),*> Simulate for $t
        where
            $t: FrictionModel + Clone + core::fmt::Debug + Send + Sync,
        {
            type Stepper = HybridRk4;
        }
    };
}
frictionlab_core::for_each_model!(simulate_hybrid!());

/// Switch counts and the optional log, shared by the integrators.
#[derive(Debug, Clone)]
pub(crate) struct Switches {
    pub(crate) counts: SwitchCounts,
    log: Option<(usize, Vec<SwitchEvent>)>,
}

impl Switches {
    pub(crate) fn new(elements: usize) -> Self {
        Self {
            counts: SwitchCounts::new(elements),
            log: None,
        }
    }

    pub(crate) fn log_first(&mut self, capacity: usize) {
        self.log = (capacity > 0).then(|| (capacity, Vec::with_capacity(capacity.min(1 << 16))));
    }

    pub(crate) fn log(&self) -> &[SwitchEvent] {
        self.log.as_ref().map(|(_, l)| l.as_slice()).unwrap_or(&[])
    }

    /// Applies `model`'s switching rules to `state` at time `t`, counting (and logging) each change.
    pub(crate) fn settle<F: FrictionModel>(&mut self, model: &F, t: f64, state: &mut PlantState<F::Mode>) {
        self.settle_under(model, t, state, None)
    }

    /// [`Switches::settle`], with the applied force `u` if the model uses it.
    pub(crate) fn settle_under<F: FrictionModel>(
        &mut self,
        model: &F,
        t: f64,
        state: &mut PlantState<F::Mode>,
        u: Option<f64>,
    ) {
        let (counts, log) = (&mut self.counts, &mut self.log);
        let v = state.y[1];
        let z = &state.y[2..];
        let own_state = model.states() == model.modes();
        let record = |i, tr: Transition| {
            counts.count(i, tr);
            if let Some((cap, l)) = log {
                if l.len() < *cap {
                    l.push(SwitchEvent {
                        t_s: t,
                        block: i,
                        transition: tr,
                        v_m_per_s: v,
                        force_n: if own_state { z[i] } else { f64::NAN },
                    });
                }
            }
        };
        match u {
            Some(u) => model.update_modes_with_force(v, z, &mut state.modes, u, record),
            None => model.update_modes(v, z, &mut state.modes, record),
        };
    }
}

/// The error of a step that produced a non-finite `y[index]`.
pub(crate) fn non_finite<F: FrictionModel>(model: &F, index: usize, t_end: f64, t_start: f64) -> SimError {
    let what = match index {
        0 => "position x".to_string(),
        1 => "velocity v".to_string(),
        i => format!("internal state {}", model.state_label(i - 2)),
    };
    SimError::NonFinite {
        t_s: t_end,
        last_good_t_s: t_start,
        what,
    }
}

/// Illinois regula falsi over `[0, h]` for the first τ at which a switching function fires, given
/// `g(0) = ga` (not firing) and `g(h) = gb` (firing). `probe(c)` evaluates the function at `c` on the
/// step's own discrete solution and says whether it fires there. Returns the first firing point found
/// and whether that is still `h` itself (no probe inside fired). τ is resolved to well below the
/// round-off of `t`.
#[inline]
pub(crate) fn first_firing(
    t: f64,
    h: f64,
    mut ga: f64,
    mut gb: f64,
    mut probe: impl FnMut(f64) -> (f64, bool),
) -> (f64, bool) {
    let (mut a, mut b) = (0.0f64, h);
    let mut side = 0i8;
    let tol = (4.0 * f64::EPSILON * t.abs().max(h)).max(1e-3 * f64::EPSILON * h);
    let mut b_is_h = true;
    for _ in 0..200 {
        if b - a <= tol {
            break;
        }
        let mut c = b - gb * (b - a) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let (gc, fired) = probe(c);
        if fired {
            b = c;
            gb = gc;
            b_is_h = false;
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
    (b, b_is_h)
}

/// Stages 2–4 and the weighted sum of one classical RK4 step of size `h` from `(t, y0)` into `out`,
/// with `k1 = ẏ(t, y0)` given. `rhs(u, y, dy)` is the right-hand side with the modes frozen; the
/// force `u(t, x, v)` is evaluated at every stage from the stage's state (a held value, a function of
/// time, or continuous state feedback).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn rk4_after_k1(
    mut rhs: impl FnMut(f64, &[f64], &mut [f64]),
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    t: f64,
    h: f64,
    y0: &[f64],
    out: &mut [f64],
    k1: &[f64],
    [k2, k3, k4, tmp]: [&mut [f64]; 4],
) {
    // zipped iterators: no bounds checks in the stage updates
    let stage = |tmp: &mut [f64], k: &[f64], c: f64| {
        for ((t, &y), &k) in tmp.iter_mut().zip(y0).zip(k) {
            *t = y + c * k;
        }
    };
    let th = t + 0.5 * h;
    stage(tmp, k1, 0.5 * h);
    rhs(u(th, tmp[0], tmp[1]), tmp, k2);
    stage(tmp, k2, 0.5 * h);
    rhs(u(th, tmp[0], tmp[1]), tmp, k3);
    stage(tmp, k3, h);
    rhs(u(t + h, tmp[0], tmp[1]), tmp, k4);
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

/// Any model with terms (GMS too) runs on the generic hybrid integrator: the GMS integrator's
/// reductions are for the plain model's structure.
impl<F, M> Simulate for frictionlab_core::friction::WithTerms<F, M>
where
    F: FrictionModel + Clone + core::fmt::Debug + Send + Sync,
    M: AsRef<[f64]> + Clone + core::fmt::Debug + Send + Sync,
{
    type Stepper = HybridRk4;
}
