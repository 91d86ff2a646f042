//! What runs inside `fmi2DoStep`: the plant under the event-locating integrator (the same stepper
//! [`frictionlab_sim::run_zoh`] drives, kept from step to step, so the FMU's communication points are
//! `simulate`'s samples), or the friction element alone under the held velocity (as
//! `simulate_motion` advances it). Every model of the core's registry, built from the FMU's values
//! by the core's own constructor ([`FromParameters`]).
use std::any::Any;

use frictionlab_core::friction::{
    FrictionModel, FromParameters, Parameter, ParameterShape, ParameterSource, Parameters, Terms, WithTerms,
    TERMS_PARAMETERS,
};
use frictionlab_core::stribeck::{ExponentialStribeck, Stribeck};
use frictionlab_core::ParamError;
use frictionlab_sim::integrate::{Simulate, Stepper, StepperOptions, SwitchHandling};
pub use frictionlab_sim::GmsOptions;
use frictionlab_sim::{Plant, PlantState};

use crate::spec::Kind;

/// The storages the registry's types are written over here (as the binding's).
type E = Vec<f64>;
type C = Stribeck<Vec<f64>>;

/// An error of the model or the run, as the logger gets it.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure(pub String);

impl From<ParamError> for Failure {
    fn from(e: ParamError) -> Self {
        Failure(e.to_string())
    }
}

/// A simulation an FMU instance runs.
pub trait Sim: Send {
    /// Advances from `t` by `h` with the input held.
    fn step(&mut self, t: f64, h: f64, input: f64) -> Result<(), Failure>;
    /// The outputs ([`crate::spec::output_names`], then the states) at the current point, the input
    /// being `input`.
    fn outputs(&self, input: f64, out: &mut Vec<f64>);
    /// A copy of the state (a saved FMU state).
    fn save(&mut self) -> Box<dyn Any + Send>;
    /// Back to a saved state (of this simulation).
    fn restore(&mut self, saved: &(dyn Any + Send)) -> Result<(), Failure>;
}

/// The model's state names and whether its force reads the applied force.
pub struct Shape {
    pub states: Vec<String>,
    pub uses_force: bool,
}

/// The values of one model's parameters, by their position in its list.
pub struct Values<'a> {
    pub list: &'static [Parameter],
    /// For each parameter of the list, its values (None: left out).
    pub values: &'a [Option<Vec<f64>>],
}

impl Values<'_> {
    fn of(&self, p: &Parameter) -> Option<&[f64]> {
        let i = self.list.iter().position(|q| q.name == p.name)?;
        self.values[i].as_deref()
    }
}

impl ParameterSource for Values<'_> {
    type Elements = E;
    type Curve = C;
    type Error = Failure;
    fn scalar(&self, p: &Parameter) -> Result<Option<f64>, Failure> {
        Ok(self.of(p).map(|v| v[0]))
    }
    fn elements(&self, p: &Parameter) -> Result<Option<E>, Failure> {
        Ok(self.of(p).map(<[f64]>::to_vec))
    }
    fn curve(&self, p: &Parameter) -> Result<Option<C>, Failure> {
        match self.of(p) {
            Some(v) => Ok(Some(Stribeck::Exponential(ExponentialStribeck::new(
                v[0], v[1], v[2], v[3],
            )?))),
            None => Ok(None),
        }
    }
    fn choice(&self, p: &Parameter) -> Result<Option<usize>, Failure> {
        match self.of(p) {
            Some(&[i, ..]) if i >= 0.0 && i.fract() == 0.0 && (i as usize) < p.choices.len() => Ok(Some(i as usize)),
            Some(v) => Err(Failure(format!(
                "invalid {} = {}: expected the index of one of {}",
                p.name,
                v[0],
                p.choices.join(", ")
            ))),
            None => Ok(None),
        }
    }
    fn missing(&self, p: &Parameter) -> Failure {
        Failure(format!("invalid {}: the model requires it", p.name))
    }
}

/// How the plant is integrated inside a communication step: `simulate`'s step and its GMS options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integration {
    pub step_s: f64,
    pub gms: GmsOptions,
}

/// The plant: the mass under the model's friction, integrated by the model's stepper.
struct PlantSim<F: Simulate> {
    plant: Plant<F>,
    state: PlantState<F::Mode>,
    integ: F::Stepper,
    integration: Integration,
}

fn stepper<F: Simulate>(
    plant: &Plant<F>,
    state: &mut PlantState<F::Mode>,
    integration: Integration,
) -> Result<F::Stepper, Failure> {
    let mut integ =
        F::Stepper::for_plant(plant, integration.step_s, SwitchHandling::Locate).map_err(|e| Failure(e.to_string()))?;
    // the options `simulate` runs with (RunOptions' defaults but the GMS ones given), the states
    // synced after every step
    integ.configure(&StepperOptions {
        defer_states: true,
        gms: integration.gms,
        ..StepperOptions::default()
    });
    integ.settle_modes(plant, state);
    Ok(integ)
}

impl<F: Simulate + 'static> PlantSim<F>
where
    F::Mode: 'static,
{
    fn new(friction: F, mass_kg: f64, integration: Integration, t0: f64) -> Result<Self, Failure> {
        let step_s = integration.step_s;
        if !(step_s > 0.0 && step_s.is_finite()) {
            return Err(Failure(format!(
                "invalid step_s = {step_s}: it must be a finite number > 0"
            )));
        }
        let plant = Plant::new(mass_kg, friction)?;
        let mut state = plant.rest_state();
        // the states that follow the position and the time (the terms') start where the run does
        let x0 = state.x();
        plant.friction().place(t0, x0, &mut state.y[2..]);
        let integ = stepper(&plant, &mut state, integration)?;
        Ok(Self {
            plant,
            state,
            integ,
            integration,
        })
    }
}

impl<F: Simulate + 'static> Sim for PlantSim<F>
where
    F::Mode: 'static,
{
    fn step(&mut self, t: f64, h: f64, u: f64) -> Result<(), Failure> {
        self.integ
            .advance(&self.plant, &mut self.state, t, t + h, &mut |_, _, _| u)
            .map_err(|e| Failure(e.to_string()))?;
        self.integ.sync(&mut self.state);
        Ok(())
    }
    fn outputs(&self, u: f64, out: &mut Vec<f64>) {
        out.clear();
        out.push(self.state.x());
        out.push(self.state.v());
        out.push(self.integ.friction_now(&self.plant, &self.state, u));
        out.extend_from_slice(self.state.z());
    }
    fn save(&mut self) -> Box<dyn Any + Send> {
        self.integ.sync(&mut self.state);
        Box::new(self.state.clone())
    }
    fn restore(&mut self, saved: &(dyn Any + Send)) -> Result<(), Failure> {
        let s = saved
            .downcast_ref::<PlantState<F::Mode>>()
            .ok_or_else(|| Failure("the FMU state is not one of this instance".into()))?;
        self.state = s.clone();
        self.integ = stepper(&self.plant, &mut self.state, self.integration)?;
        Ok(())
    }
}

/// The friction element alone: its states advanced at the held velocity, exactly where the model
/// has a closed form (as `simulate_motion` does).
struct FrictionSim<F: FrictionModel> {
    model: F,
    z: Vec<f64>,
    modes: Vec<F::Mode>,
    x: f64,
    v_last: f64,
}

#[derive(Clone)]
struct FrictionState<M> {
    z: Vec<f64>,
    modes: Vec<M>,
    x: f64,
    v_last: f64,
}

impl<F: FrictionModel + Send + 'static> Sim for FrictionSim<F>
where
    F::Mode: 'static,
{
    fn step(&mut self, t: f64, h: f64, v: f64) -> Result<(), Failure> {
        self.model.advance_at_constant_velocity_bounded(
            v,
            h,
            frictionlab_core::friction::elasto_plastic::DEFAULT_MAX_RATE_TIMES_STEP,
            &mut self.z,
            &mut self.modes,
            |_, _| {},
        );
        self.x += v * h;
        self.v_last = v;
        if let Some(i) = self.z.iter().position(|z| !z.is_finite()) {
            return Err(Failure(format!(
                "the run blew up at t = {:e} s: internal state {} is not finite (the last good point t = {t:e} s)",
                t + h,
                self.model.state_label(i)
            )));
        }
        Ok(())
    }
    fn outputs(&self, _v: f64, out: &mut Vec<f64>) {
        out.clear();
        // the friction at the velocity of the step that ended here (0 before the first), as
        // simulate_motion reports each sample
        out.push(self.model.friction(self.v_last, &self.z));
        out.push(self.x);
        out.extend_from_slice(&self.z);
    }
    fn save(&mut self) -> Box<dyn Any + Send> {
        Box::new(FrictionState {
            z: self.z.clone(),
            modes: self.modes.clone(),
            x: self.x,
            v_last: self.v_last,
        })
    }
    fn restore(&mut self, saved: &(dyn Any + Send)) -> Result<(), Failure> {
        let s = saved
            .downcast_ref::<FrictionState<F::Mode>>()
            .ok_or_else(|| Failure("the FMU state is not one of this instance".into()))?;
        self.z = s.z.clone();
        self.modes = s.modes.clone();
        self.x = s.x;
        self.v_last = s.v_last;
        Ok(())
    }
}

fn shape_of<F: FrictionModel>(m: &F) -> Shape {
    Shape {
        states: (0..m.states()).map(|i| m.state_label(i).to_string()).collect(),
        uses_force: F::USES_FORCE,
    }
}

macro_rules! registry {
    (() $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        /// The parameter list of the model kind `model` (None: no such kind).
        pub fn parameters_of(model: &str) -> Option<&'static [Parameter]> {
            match model {
                $($k => Some(<$t as Parameters>::PARAMETERS),)*
                _ => None,
            }
        }

        /// The simulation of `kind` over the model `model` with `values` (and `terms` around it),
        /// starting at `t0`, and the model's shape.
        pub fn build(
            model: &str,
            kind: Kind,
            values: &Values,
            terms: Option<Terms<frictionlab_sim::MapStore>>,
            mass_kg: f64,
            integration: Integration,
            t0: f64,
        ) -> Result<(Box<dyn Sim>, Shape), Failure> {
            match model {
                $($k => {
                    let m = <$t as FromParameters<Values>>::from_parameters(values)?;
                    simulation(m, kind, terms, mass_kg, integration, t0)
                })*
                other => Err(Failure(format!("invalid model {other:?}: the registry has {}",
                    [$($k),*].join(", ")))),
            }
        }
    };
}
frictionlab_core::for_each_model!(registry!());

/// The terms of `values` (by their position in [`TERMS_PARAMETERS`]; None: left out), or None if
/// none is given.
pub fn terms_of(values: &[Option<Vec<f64>>]) -> Result<Option<Terms<frictionlab_sim::MapStore>>, Failure> {
    if values.iter().all(Option::is_none) {
        return Ok(None);
    }
    let one = |name: &str| -> f64 {
        TERMS_PARAMETERS
            .iter()
            .position(|p| p.name == name)
            .and_then(|i| values[i].as_ref())
            .map(|v| v[0])
            .unwrap_or(0.0)
    };
    let many = |name: &str| -> Vec<f64> {
        TERMS_PARAMETERS
            .iter()
            .position(|p| p.name == name)
            .and_then(|i| values[i].clone())
            .unwrap_or_default()
    };
    let scalars = frictionlab_sim::TermScalars {
        offset_n: one("offset_n"),
        viscous_asymmetry_n_s_per_m: one("viscous_asymmetry_n_s_per_m"),
        map_period_m: one("map_period_m"),
        drift_amplitude: one("drift_amplitude"),
        drift_time_constant_s: one("drift_time_constant_s"),
        drift_rate_per_s: one("drift_rate_per_s"),
    };
    let t = frictionlab_sim::host_terms(scalars, &many("map_cos_n"), &many("map_sin_n"), &many("map_table_n"))?;
    Ok(Some(t))
}

/// The simulation of `kind` over `m` (with `terms` around it, if any).
fn simulation<F: Simulate + core::fmt::Debug + 'static>(
    m: F,
    kind: Kind,
    terms: Option<Terms<frictionlab_sim::MapStore>>,
    mass_kg: f64,
    integration: Integration,
    t0: f64,
) -> Result<(Box<dyn Sim>, Shape), Failure>
where
    F::Mode: 'static,
{
    fn make<G: Simulate + 'static>(
        m: G,
        kind: Kind,
        mass_kg: f64,
        integration: Integration,
        t0: f64,
    ) -> Result<(Box<dyn Sim>, Shape), Failure>
    where
        G::Mode: 'static,
    {
        let shape = shape_of(&m);
        let sim: Box<dyn Sim> = match kind {
            Kind::Plant => Box::new(PlantSim::new(m, mass_kg, integration, t0)?),
            Kind::Friction => {
                let (n, nm) = (m.states(), m.modes());
                let rest = m.rest_mode();
                let mut z = vec![0.0; n];
                m.place(t0, 0.0, &mut z);
                Box::new(FrictionSim {
                    model: m,
                    z,
                    modes: vec![rest; nm],
                    x: 0.0,
                    v_last: 0.0,
                })
            }
        };
        Ok((sim, shape))
    }
    match terms {
        None => make(m, kind, mass_kg, integration, t0),
        Some(t) => make(WithTerms::new(m, t)?, kind, mass_kg, integration, t0),
    }
}

/// How many values a parameter of the list takes with `elements` elements.
pub fn width(p: &Parameter, elements: usize) -> usize {
    match p.shape {
        ParameterShape::Scalar | ParameterShape::Choice => 1,
        ParameterShape::PerElement => elements,
        ParameterShape::Curve => 4,
    }
}
