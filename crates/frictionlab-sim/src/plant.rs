//! The plant of eq. (1): a mass under friction, `m ẍ = u − F_f`, for any [`FrictionModel`].

use frictionlab_core::error::{check, Num};
use frictionlab_core::friction::{BlockMode, FrictionModel, Gms, InverseS};
use frictionlab_core::stribeck::{ExponentialStribeck, Stribeck};
use frictionlab_core::ParamError;

use crate::error::SimError;

/// The GMS model with run-time block count and either Stribeck curve.
pub type GmsModel = Gms<Vec<f64>, Stribeck<Vec<f64>>>;

/// The paper's friction, eqs. (46)–(47).
pub fn paper_friction() -> GmsModel {
    Gms::new(
        vec![1.0e4, 0.7e4, 0.5e4, 0.3e4],
        vec![0.25; 4],
        24.0,
        Stribeck::Exponential(ExponentialStribeck::paper()),
    )
    .expect("the paper's parameters are valid")
}

/// A mass `m` \[kg\] under the friction model `F` (GMS unless said otherwise), with an optional
/// [`Payload`] change.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant<F = GmsModel> {
    mass_kg: f64,
    inv_mass: f64,
    friction: F,
    payload: Option<Payload>,
}

/// A payload change: from `time_s` on the mass is `m + added_mass_kg` (a load picked up, or put
/// down where negative). The state (position, velocity, friction states) is continuous there: the
/// load is taken on at the axis' own speed, as a gripper closing on a part carried with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    pub time_s: f64,
    pub added_mass_kg: f64,
}

impl<F: FrictionModel> Plant<F> {
    pub fn new(mass_kg: f64, friction: F) -> Result<Self, ParamError> {
        if !mass_kg.is_finite() {
            return Err(ParamError::new("mass_kg", mass_kg, "must be a finite number"));
        }
        if mass_kg <= 0.0 {
            return Err(ParamError::new("mass_kg", mass_kg, "must be > 0"));
        }
        Ok(Self {
            mass_kg,
            inv_mass: 1.0 / mass_kg,
            friction,
            payload: None,
        })
    }

    /// This plant with a payload change at `time_s` (finite, ≥ 0) adding `added_mass_kg` (finite;
    /// the mass after it must stay > 0).
    pub fn with_payload(mut self, time_s: f64, added_mass_kg: f64) -> Result<Self, ParamError> {
        check::non_negative("payload time_s", time_s)?;
        check::finite("payload added_mass_kg", added_mass_kg)?;
        if !(self.mass_kg + added_mass_kg > 0.0) {
            return Err(ParamError::new(
                "payload added_mass_kg",
                added_mass_kg,
                "must leave a mass > 0 (mass_kg + added_mass_kg)",
            ));
        }
        self.payload = Some(Payload { time_s, added_mass_kg });
        Ok(self)
    }

    pub fn payload(&self) -> Option<Payload> {
        self.payload
    }

    /// The plant after its payload change (none after it), if it has one.
    pub fn after_payload(&self) -> Option<Self>
    where
        F: Clone,
    {
        let p = self.payload?;
        // the mass after it was checked > 0 by with_payload
        Self::new(self.mass_kg + p.added_mass_kg, self.friction.clone()).ok()
    }

    /// The mass at time `t_s`.
    pub fn mass_at(&self, t_s: f64) -> f64 {
        match self.payload {
            Some(p) if t_s >= p.time_s => self.mass_kg + p.added_mass_kg,
            _ => self.mass_kg,
        }
    }

    pub(crate) fn inv_mass(&self) -> f64 {
        self.inv_mass
    }
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }
    /// `v̇ = (u − F_f)/m` under the force `u` and the friction `F_f`.
    #[inline(always)]
    pub fn acceleration(&self, u: f64, friction_n: f64) -> f64 {
        (u - friction_n) * self.inv_mass
    }
    pub fn friction(&self) -> &F {
        &self.friction
    }

    /// `ẏ = f(y)` for `y = [x, v, z…]` with the modes held fixed.
    #[inline]
    pub fn rhs(&self, modes: &[F::Mode], u: f64, y: &[f64], dy: &mut [f64]) {
        let v = y[1];
        let z = &y[2..];
        let (head, rates) = dy.split_at_mut(2);
        head[0] = v;
        head[1] = self.acceleration(u, self.friction.friction_and_rates_with_force(v, z, modes, u, rates));
    }

    /// At rest at `x = 0`, every internal state 0 and every element in its rest mode.
    pub fn rest_state(&self) -> PlantState<F::Mode> {
        // (the states that follow the position and the time, a WithTerms wrapper's, are 0 there too)
        PlantState {
            y: vec![0.0; 2 + self.friction.states()],
            modes: vec![self.friction.rest_mode(); self.friction.modes()],
        }
    }

    /// A state given by position, velocity and internal states, every element in its rest mode (the
    /// states that follow the position and the time, if the model has any, set to `x_m` and 0).
    ///
    /// A state the model cannot be in (for GMS: a sticking block over its threshold at `v`) is
    /// rejected, rather than silently switched.
    pub fn state(&self, x_m: f64, v_m_per_s: f64, z: &[f64]) -> Result<PlantState<F::Mode>, SimError> {
        let g = &self.friction;
        if z.len() != g.states() {
            return Err(SimError::input(
                "initial states",
                format!("has {} entries; the model has {} states", z.len(), g.states()),
            ));
        }
        crate::error::check_finite("initial x", &[x_m])?;
        crate::error::check_finite("initial v", &[v_m_per_s])?;
        g.check_initial(v_m_per_s, z).map_err(|e| match e.index {
            Some(i) => SimError::input(format!("{}[{i}]", e.field), format!("{} {}", Num(e.value), e.rule)),
            None => SimError::Param(e),
        })?;
        let mut y = Vec::with_capacity(2 + z.len());
        y.extend_from_slice(&[x_m, v_m_per_s]);
        y.extend_from_slice(z);
        // the states that follow the position and the time (a WithTerms wrapper's): at x_m, at t = 0
        g.place(0.0, x_m, &mut y[2..]);
        Ok(PlantState {
            y,
            modes: vec![g.rest_mode(); g.modes()],
        })
    }

    /// Whether `state` has the shape this plant's model needs.
    pub fn fits(&self, state: &PlantState<F::Mode>) -> bool {
        state.y.len() == 2 + self.friction.states() && state.modes.len() == self.friction.modes()
    }
}

impl Plant<GmsModel> {
    /// The paper's plant: m = 1 kg and the friction of eqs. (46)–(47).
    pub fn paper() -> Self {
        Self {
            mass_kg: 1.0,
            inv_mass: 1.0,
            friction: paper_friction(),
            payload: None,
        }
    }

    pub fn blocks(&self) -> usize {
        self.friction.blocks()
    }

    /// [`Plant::rhs`] with the modes frozen into coefficients by [`Gms::freeze`] (the GMS
    /// integrator freezes them once per step), 1/s taken as `inv_s` says.
    #[inline]
    pub fn rhs_frozen(&self, coef: &[[f64; 4]], inv_s: InverseS<'_>, u: f64, y: &[f64], dy: &mut [f64]) {
        let v = y[1];
        let forces = &y[2..];
        let (head, rates) = dy.split_at_mut(2);
        head[0] = v;
        head[1] = self.acceleration(u, self.friction.friction(v, forces));
        self.friction.frozen_rates(v, forces, coef, inv_s, rates);
    }
}

/// The plant's state: `y = [x, v, z…]` (for GMS `z` = the block forces) and each element's mode.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantState<M = BlockMode> {
    pub y: Vec<f64>,
    pub modes: Vec<M>,
}

impl<M> PlantState<M> {
    #[inline]
    pub fn x(&self) -> f64 {
        self.y[0]
    }
    #[inline]
    pub fn v(&self) -> f64 {
        self.y[1]
    }
    /// The friction model's internal states.
    #[inline]
    pub fn z(&self) -> &[f64] {
        &self.y[2..]
    }
}

impl PlantState<BlockMode> {
    /// At rest at `x = 0`, every block sticking with `F_i = 0`: the paper's initial state.
    pub fn at_rest(blocks: usize) -> Self {
        Self {
            y: vec![0.0; 2 + blocks],
            modes: vec![BlockMode::Stick; blocks],
        }
    }

    /// A GMS state given by position, velocity and sticking block forces ([`Plant::state`]).
    pub fn sticking(plant: &Plant, x_m: f64, v_m_per_s: f64, forces_n: &[f64]) -> Result<Self, SimError> {
        if forces_n.len() != plant.blocks() {
            return Err(SimError::input(
                "initial forces",
                format!(
                    "has {} entries; the model has {} blocks",
                    forces_n.len(),
                    plant.blocks()
                ),
            ));
        }
        plant.state(x_m, v_m_per_s, forces_n)
    }

    /// The block forces.
    #[inline]
    pub fn forces(&self) -> &[f64] {
        &self.y[2..]
    }
}
