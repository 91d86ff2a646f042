//! Continuous-time feedback with an integral, as the 1995 LuGre paper's experiments use it:
//! `u = K_p (x_d + s t − x) − K_v v − K_i ξ`, `ξ̇ = x − x_d − s t` (a PID on a target moving at speed
//! s; with K_v = K_i = 0 and `x_d = 0` it is a spring K_p whose free end is pulled at s).
//!
//! The controller's states are integrated with the plant's, by the same RK4 with located switches:
//! [`WithFeedback`] appends `[x, ξ, t]` to the friction model's states (with the rates `v`,
//! `x − x_d − s t` and one) and returns `F − u` as its "friction", so that the plant under zero input
//! is the closed loop, exactly. [`run_feedback`] unwraps the run: its recording has the true friction, the applied u and
//! the model's own states only.

use frictionlab_core::error::{check, ParamError};
use frictionlab_core::friction::{FrictionModel, Label, Transition};

use crate::error::SimError;
use crate::integrate::{HybridRk4, Simulate};
use crate::plant::Plant;
use crate::run::{run_function, RunOptions, RunOutput};

/// The gains and the target of a continuous-time PID.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousPid {
    pub kp_n_per_m: f64,
    pub kv_n_s_per_m: f64,
    pub ki_n_per_m_s: f64,
    /// x_d \[m\].
    pub target_m: f64,
    /// s \[m/s\]: the target moves as `x_d + s t`.
    pub target_speed_m_per_s: f64,
}

impl ContinuousPid {
    /// Validates: finite gains ≥ 0, a finite target and speed.
    pub fn new(
        kp_n_per_m: f64,
        kv_n_s_per_m: f64,
        ki_n_per_m_s: f64,
        target_m: f64,
        target_speed_m_per_s: f64,
    ) -> Result<Self, ParamError> {
        check::non_negative("kp", kp_n_per_m)?;
        check::non_negative("kv", kv_n_s_per_m)?;
        check::non_negative("ki", ki_n_per_m_s)?;
        check::finite("target_m", target_m)?;
        check::finite("target_speed_m_per_s", target_speed_m_per_s)?;
        Ok(Self {
            kp_n_per_m,
            kv_n_s_per_m,
            ki_n_per_m_s,
            target_m,
            target_speed_m_per_s,
        })
    }

    /// u at `(x, v)` with integral ξ at time t.
    #[inline]
    pub fn force(&self, t: f64, x: f64, v: f64, xi: f64) -> f64 {
        self.kp_n_per_m * (self.target_m + self.target_speed_m_per_s * t - x)
            - self.kv_n_s_per_m * v
            - self.ki_n_per_m_s * xi
    }
}

/// A friction model with a [`ContinuousPid`]'s states appended (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct WithFeedback<F> {
    model: F,
    pid: ContinuousPid,
}

impl<F: FrictionModel> WithFeedback<F> {
    pub fn new(model: F, pid: ContinuousPid) -> Self {
        Self { model, pid }
    }
    #[inline]
    fn n(&self) -> usize {
        self.model.states()
    }
    /// The appended states' rates: `ẋ = v`, `ξ̇ = x − x_d − s t`, `ṫ = 1`.
    #[inline]
    fn controller_rates(&self, v: f64, z: &[f64], out: &mut [f64]) {
        let n = self.n();
        let p = &self.pid;
        out[n] = v;
        out[n + 1] = z[n] - p.target_m - p.target_speed_m_per_s * z[n + 2];
        out[n + 2] = 1.0;
    }

    /// u from the appended states `[x, ξ, t]` and v.
    #[inline]
    fn u(&self, v: f64, z: &[f64]) -> f64 {
        let n = self.n();
        self.pid.force(z[n + 2], z[n], v, z[n + 1])
    }
}

impl<F: FrictionModel> FrictionModel for WithFeedback<F> {
    type Mode = F::Mode;
    frictionlab_core::leading_states_items!();
    // the model sees the controller's force (the plant's own input is 0 under a wrapped run)
    const USES_FORCE: bool = F::USES_FORCE;
    fn friction_with_force(&self, v: f64, z: &[f64], modes: &[F::Mode], u: f64) -> f64 {
        let pid = self.u(v, z);
        self.model.friction_with_force(v, &z[..self.n()], modes, u + pid) - pid
    }
    fn friction_and_rates_with_force(&self, v: f64, z: &[f64], modes: &[F::Mode], u: f64, out: &mut [f64]) -> f64 {
        let n = self.n();
        let pid = self.u(v, z);
        let f = self
            .model
            .friction_and_rates_with_force(v, &z[..n], modes, u + pid, &mut out[..n]);
        self.controller_rates(v, z, out);
        f - pid
    }
    fn switching_value_with_force(&self, i: usize, mode: F::Mode, v: f64, z: &[f64], u: f64) -> f64 {
        self.model
            .switching_value_with_force(i, mode, v, &z[..self.n()], u + self.u(v, z))
    }
    fn update_modes_with_force(
        &self,
        v: f64,
        z: &[f64],
        modes: &mut [F::Mode],
        u: f64,
        on_switch: impl FnMut(usize, Transition),
    ) -> usize {
        self.model
            .update_modes_with_force(v, &z[..self.n()], modes, u + self.u(v, z), on_switch)
    }
    fn states(&self) -> usize {
        self.model.states() + 3
    }
    fn friction(&self, v: f64, z: &[f64]) -> f64 {
        self.model.friction(v, &z[..self.n()]) - self.u(v, z)
    }
    fn friction_in_modes(&self, v: f64, z: &[f64], modes: &[F::Mode]) -> f64 {
        self.model.friction_in_modes(v, &z[..self.n()], modes) - self.u(v, z)
    }
    fn rates(&self, v: f64, z: &[f64], modes: &[F::Mode], out: &mut [f64]) {
        let n = self.n();
        self.model.rates(v, &z[..n], modes, &mut out[..n]);
        self.controller_rates(v, z, out);
    }
    fn friction_and_rates(&self, v: f64, z: &[f64], modes: &[F::Mode], out: &mut [f64]) -> f64 {
        let n = self.n();
        let f = self.model.friction_and_rates(v, &z[..n], modes, &mut out[..n]);
        self.controller_rates(v, z, out);
        f - self.u(v, z)
    }
    fn check_initial(&self, v: f64, z: &[f64]) -> Result<(), ParamError> {
        self.model.check_initial(v, &z[..self.n()])
    }
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [F::Mode],
        on_switch: impl FnMut(usize, Transition),
    ) {
        // not used by a run (prescribed motion has no controller); kept exact for completeness
        let n = self.n();
        let p = self.pid;
        let (x0, t0) = (z[n], z[n + 2]);
        self.model
            .advance_at_constant_velocity(v, dt, &mut z[..n], modes, on_switch);
        z[n + 1] += (x0 - p.target_m - p.target_speed_m_per_s * t0) * dt + 0.5 * (v - p.target_speed_m_per_s) * dt * dt;
        z[n] += v * dt;
        z[n + 2] += dt;
    }
    fn state_label(&self, i: usize) -> Label {
        let n = self.n();
        match i.checked_sub(n) {
            None => self.model.state_label(i),
            Some(0) => Label { stem: "x", index: None },
            Some(1) => Label {
                stem: "xi",
                index: None,
            },
            _ => Label { stem: "t", index: None },
        }
    }
}

impl<F: FrictionModel + Clone + Send + Sync> Simulate for WithFeedback<F>
where
    F::Mode: Send + Sync,
{
    type Stepper = HybridRk4;
}

/// `plant` under the continuous-time `pid` from rest at x = 0 for `t_end_s`. The recording is the
/// plant's own: `u` the PID's force, `friction` the model's, `states` the model's (the controller's
/// states are dropped; ξ at each recorded sample is in the returned vector).
pub fn run_feedback<F: FrictionModel + Clone + Send + Sync>(
    plant: &Plant<F>,
    pid: ContinuousPid,
    t_end_s: f64,
    opts: &RunOptions,
) -> Result<(RunOutput<F::Mode>, Vec<f64>), SimError>
where
    F::Mode: Send + Sync,
{
    let model = plant.friction().clone();
    let n = model.states();
    let wrapped = Plant::new(plant.mass_kg(), WithFeedback::new(model.clone(), pid))?;
    let out = run_function(&wrapped, wrapped.rest_state(), t_end_s, &mut |_| 0.0, opts)?;
    let mut rec = out.recording;
    let width = n + 3;
    let rows = rec.t.len();
    let mut states = Vec::with_capacity(rows * n);
    let mut xi = Vec::with_capacity(rows);
    for k in 0..rows {
        let z = &rec.states[k * width..(k + 1) * width];
        let u = pid.force(z[n + 2], z[n], rec.v[k], z[n + 1]);
        rec.u[k] = u;
        rec.friction[k] += u; // the wrapper recorded F − u
        states.extend_from_slice(&z[..n]);
        xi.push(z[n + 1]);
    }
    rec.states = states;
    rec.n_states = n;
    Ok((
        RunOutput {
            recording: rec,
            counts: out.counts,
            steps: out.steps,
            final_state: crate::plant::PlantState {
                y: out.final_state.y[..2 + n].to_vec(),
                modes: out.final_state.modes,
            },
            switches: out.switches,
        },
        xi,
    ))
}
