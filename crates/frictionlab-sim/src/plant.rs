//! The plant of eq. (1): a mass under GMS friction, `m ẍ = u − F_f`.

use frictionlab_core::friction::{BlockMode, Gms, InverseS};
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

/// A mass `m` \[kg\] under GMS friction.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    mass_kg: f64,
    inv_mass: f64,
    friction: GmsModel,
}

impl Plant {
    pub fn new(mass_kg: f64, friction: GmsModel) -> Result<Self, ParamError> {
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
        })
    }

    /// The paper's plant: m = 1 kg and the friction of eqs. (46)–(47).
    pub fn paper() -> Self {
        Self {
            mass_kg: 1.0,
            inv_mass: 1.0,
            friction: paper_friction(),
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
    pub fn friction(&self) -> &GmsModel {
        &self.friction
    }
    pub fn blocks(&self) -> usize {
        self.friction.blocks()
    }

    /// `ẏ = f(y)` for `y = [x, v, F_1..F_N]` with the modes held fixed, frozen into coefficients by
    /// [`Gms::freeze`] (the integrator freezes them once per step), 1/s taken as `inv_s` says.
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

/// The plant's state: `y = [x, v, F_1..F_N]` and each block's mode.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantState {
    pub y: Vec<f64>,
    pub modes: Vec<BlockMode>,
}

impl PlantState {
    /// At rest at `x = 0`, every block sticking with `F_i = 0`: the paper's initial state.
    pub fn at_rest(blocks: usize) -> Self {
        let mut y = vec![0.0; 2 + blocks];
        y[0] = 0.0;
        Self {
            y,
            modes: vec![BlockMode::Stick; blocks],
        }
    }

    /// A state given by position, velocity and sticking block forces.
    ///
    /// Every block starts sticking; a block whose force is over its threshold at `v` is rejected
    /// (it could not be sticking), rather than silently switched.
    pub fn sticking(plant: &Plant, x_m: f64, v_m_per_s: f64, forces_n: &[f64]) -> Result<Self, SimError> {
        let n = plant.blocks();
        if forces_n.len() != n {
            return Err(SimError::input(
                "initial forces",
                format!("has {} entries; the model has {n} blocks", forces_n.len()),
            ));
        }
        crate::error::check_finite("initial x", &[x_m])?;
        crate::error::check_finite("initial v", &[v_m_per_s])?;
        crate::error::check_finite("initial forces", forces_n)?;
        let g = plant.friction();
        let s = g.stribeck(v_m_per_s);
        for (i, &f) in forces_n.iter().enumerate() {
            if g.breakaway_margin(i, s, f) < 0.0 {
                return Err(SimError::input(
                    format!("initial forces[{i}]"),
                    format!(
                        "{} N exceeds the sticking threshold alpha_i*s(v) = {} N",
                        frictionlab_core::error::Num(f),
                        frictionlab_core::error::Num(g.alpha()[i] * s)
                    ),
                ));
            }
        }
        let mut y = Vec::with_capacity(2 + n);
        y.extend_from_slice(&[x_m, v_m_per_s]);
        y.extend_from_slice(forces_n);
        Ok(Self {
            y,
            modes: vec![BlockMode::Stick; n],
        })
    }

    #[inline]
    pub fn x(&self) -> f64 {
        self.y[0]
    }
    #[inline]
    pub fn v(&self) -> f64 {
        self.y[1]
    }
    #[inline]
    pub fn forces(&self) -> &[f64] {
        &self.y[2..]
    }
}
