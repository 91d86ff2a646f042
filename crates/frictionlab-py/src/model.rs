//! The friction models the binding knows, as one enum, and the plant over each: every entry point
//! that takes a plant or a friction model matches once (`with_plant!`, `with_model!`) and then runs
//! the generic Rust code for that model.

use frictionlab_core::control::{ModelBased, ModelBasedParams};
use frictionlab_core::friction::{Dahl, ElastoPlastic, LuGre, MaxwellSlip, Static};
use frictionlab_core::stribeck::Stribeck;
use frictionlab_sim::{
    run_job, Actuation, GmsModel, Plant, Reference, RunMetrics, Sensing, SweepController, SweepJob, SweepOptions,
};

pub type LuGreModel = LuGre<Stribeck<Vec<f64>>>;
pub type ElastoPlasticModel = ElastoPlastic<Stribeck<Vec<f64>>>;
pub type MaxwellSlipModel = MaxwellSlip<Vec<f64>>;
pub type StaticModel = Static<Stribeck<Vec<f64>>>;

/// A validated friction model of any kind.
#[derive(Debug, Clone)]
pub enum Model {
    Gms(GmsModel),
    LuGre(LuGreModel),
    Dahl(Dahl),
    ElastoPlastic(ElastoPlasticModel),
    MaxwellSlip(MaxwellSlipModel),
    Static(StaticModel),
}

/// A plant under any friction model.
#[derive(Debug, Clone)]
pub enum AnyPlant {
    Gms(Plant<GmsModel>),
    LuGre(Plant<LuGreModel>),
    Dahl(Plant<Dahl>),
    ElastoPlastic(Plant<ElastoPlasticModel>),
    MaxwellSlip(Plant<MaxwellSlipModel>),
    Static(Plant<StaticModel>),
}

/// `with_model!(model, m => body)`: `body` with `m` bound to the concrete model.
macro_rules! with_model {
    ($model:expr, $m:ident => $body:expr) => {
        match $model {
            $crate::model::Model::Gms($m) => $body,
            $crate::model::Model::LuGre($m) => $body,
            $crate::model::Model::Dahl($m) => $body,
            $crate::model::Model::ElastoPlastic($m) => $body,
            $crate::model::Model::MaxwellSlip($m) => $body,
            $crate::model::Model::Static($m) => $body,
        }
    };
}

/// `with_plant!(plant, p => body)`: `body` with `p` bound to the concrete `Plant<F>`.
macro_rules! with_plant {
    ($plant:expr, $p:ident => $body:expr) => {
        match $plant {
            $crate::model::AnyPlant::Gms($p) => $body,
            $crate::model::AnyPlant::LuGre($p) => $body,
            $crate::model::AnyPlant::Dahl($p) => $body,
            $crate::model::AnyPlant::ElastoPlastic($p) => $body,
            $crate::model::AnyPlant::MaxwellSlip($p) => $body,
            $crate::model::AnyPlant::Static($p) => $body,
        }
    };
}
pub(crate) use {with_model, with_plant};

/// A model type's name in the parameter files.
pub trait Kind {
    const KIND: &'static str;
}
impl Kind for GmsModel {
    const KIND: &'static str = "gms";
}
impl Kind for LuGreModel {
    const KIND: &'static str = "lugre";
}
impl Kind for Dahl {
    const KIND: &'static str = "dahl";
}
impl Kind for ElastoPlasticModel {
    const KIND: &'static str = "elasto-plastic";
}
impl Kind for MaxwellSlipModel {
    const KIND: &'static str = "maxwell-slip";
}
impl Kind for StaticModel {
    const KIND: &'static str = "static";
}
fn kind_of<F: Kind>(_: &F) -> &'static str {
    F::KIND
}

impl Model {
    /// The parameter files' name of the model.
    pub fn kind(&self) -> &'static str {
        with_model!(self, m => kind_of(m))
    }
    /// The plant of mass `mass_kg` under this model.
    pub fn plant(&self, mass_kg: f64) -> Result<AnyPlant, frictionlab_core::error::ParamError> {
        Ok(match self {
            Model::Gms(m) => AnyPlant::Gms(Plant::new(mass_kg, m.clone())?),
            Model::LuGre(m) => AnyPlant::LuGre(Plant::new(mass_kg, m.clone())?),
            Model::Dahl(m) => AnyPlant::Dahl(Plant::new(mass_kg, *m)?),
            Model::ElastoPlastic(m) => AnyPlant::ElastoPlastic(Plant::new(mass_kg, m.clone())?),
            Model::MaxwellSlip(m) => AnyPlant::MaxwellSlip(Plant::new(mass_kg, m.clone())?),
            Model::Static(m) => AnyPlant::Static(Plant::new(mass_kg, m.clone())?),
        })
    }
}

/// The model-based compensator over any friction model.
#[derive(Debug, Clone)]
pub enum AnyModelBased {
    Gms(ModelBased<GmsModel>),
    LuGre(ModelBased<LuGreModel>),
    Dahl(ModelBased<Dahl>),
    ElastoPlastic(ModelBased<ElastoPlasticModel>),
    MaxwellSlip(ModelBased<MaxwellSlipModel>),
    Static(ModelBased<StaticModel>),
}

/// `with_model_based!(c, m => body)`: `body` with `m` bound to the concrete `ModelBased<F>`.
macro_rules! with_model_based {
    ($c:expr, $m:ident => $body:expr) => {
        match $c {
            $crate::model::AnyModelBased::Gms($m) => $body,
            $crate::model::AnyModelBased::LuGre($m) => $body,
            $crate::model::AnyModelBased::Dahl($m) => $body,
            $crate::model::AnyModelBased::ElastoPlastic($m) => $body,
            $crate::model::AnyModelBased::MaxwellSlip($m) => $body,
            $crate::model::AnyModelBased::Static($m) => $body,
        }
    };
}
pub(crate) use with_model_based;

impl AnyModelBased {
    /// The parameter files' name of its model.
    pub fn kind(&self) -> &'static str {
        with_model_based!(self, m => kind_of(m.model()))
    }

    pub fn new(model: &Model, p: ModelBasedParams) -> Result<Self, frictionlab_core::error::ParamError> {
        Ok(match model {
            Model::Gms(m) => AnyModelBased::Gms(ModelBased::new(m.clone(), p)?),
            Model::LuGre(m) => AnyModelBased::LuGre(ModelBased::new(m.clone(), p)?),
            Model::Dahl(m) => AnyModelBased::Dahl(ModelBased::new(*m, p)?),
            Model::ElastoPlastic(m) => AnyModelBased::ElastoPlastic(ModelBased::new(m.clone(), p)?),
            Model::MaxwellSlip(m) => AnyModelBased::MaxwellSlip(ModelBased::new(m.clone(), p)?),
            Model::Static(m) => AnyModelBased::Static(ModelBased::new(m.clone(), p)?),
        })
    }
}

/// A sweep's job on a plant of any model.
pub enum AnyJob {
    Gms(SweepJob<GmsModel>),
    LuGre(SweepJob<LuGreModel>),
    Dahl(SweepJob<Dahl>),
    ElastoPlastic(SweepJob<ElastoPlasticModel>),
    MaxwellSlip(SweepJob<MaxwellSlipModel>),
    Static(SweepJob<StaticModel>),
}

impl AnyJob {
    pub fn new(
        plant: &AnyPlant,
        controller: SweepController,
        reference: Reference,
        sensing: Sensing,
        actuation: Actuation,
    ) -> Self {
        macro_rules! job {
            ($variant:ident, $p:expr) => {
                AnyJob::$variant(SweepJob {
                    plant: $p.clone(),
                    controller,
                    reference,
                    sensing,
                    actuation,
                })
            };
        }
        match plant {
            AnyPlant::Gms(p) => job!(Gms, p),
            AnyPlant::LuGre(p) => job!(LuGre, p),
            AnyPlant::Dahl(p) => job!(Dahl, p),
            AnyPlant::ElastoPlastic(p) => job!(ElastoPlastic, p),
            AnyPlant::MaxwellSlip(p) => job!(MaxwellSlip, p),
            AnyPlant::Static(p) => job!(Static, p),
        }
    }

    pub fn run(&self, opts: &SweepOptions) -> RunMetrics {
        match self {
            AnyJob::Gms(j) => run_job(j, opts),
            AnyJob::LuGre(j) => run_job(j, opts),
            AnyJob::Dahl(j) => run_job(j, opts),
            AnyJob::ElastoPlastic(j) => run_job(j, opts),
            AnyJob::MaxwellSlip(j) => run_job(j, opts),
            AnyJob::Static(j) => run_job(j, opts),
        }
    }
}
