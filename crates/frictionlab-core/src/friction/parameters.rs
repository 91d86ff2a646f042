//! A friction model's parameters: their one list per model ([`Parameters`], with units), how a
//! model is built from any source of values ([`FromParameters`] over a [`ParameterSource`]: a
//! parameter file's table in the binding, a C struct's flat array in the C ABI, an FMU's variables),
//! and the kinds of the model registry ([`for_each_model!`](crate::for_each_model), beside the
//! models' `mod` lines in `friction/mod.rs`).

use crate::error::ParamError;
pub use crate::parameter::{Parameter, ParameterShape};
use crate::stribeck::StribeckCurve;

/// A friction model's parameters, in the order parameter files write them.
pub trait Parameters {
    const PARAMETERS: &'static [Parameter];
}

/// The parameters of [`Terms`](super::Terms) (a `[friction.terms]` table), each optional (none: no term).
pub const TERMS_PARAMETERS: &[Parameter] = &[
    Parameter::scalar(
        "offset_n",
        "N",
        "F_0, a constant force on the plant (present at rest too)",
    )
    .optional(),
    Parameter::scalar(
        "viscous_asymmetry_n_s_per_m",
        "N s/m",
        "delta_sigma: the viscous level sigma2 + delta_sigma forward, sigma2 - delta_sigma backward",
    )
    .optional(),
    Parameter::scalar("map_period_m", "m", "L, the position map's period").optional(),
    Parameter::scalar("map_cos_n", "N", "a_k: P(x) += a_k cos(2 pi k x / L)")
        .per_element()
        .optional(),
    Parameter::scalar("map_sin_n", "N", "b_k: P(x) += b_k sin(2 pi k x / L)")
        .per_element()
        .optional(),
    Parameter::scalar(
        "map_table_n",
        "N",
        "P(j L / K), j = 0..K-1: the map as a periodic table of K >= 3 points (Catmull-Rom), instead of harmonics",
    )
    .per_element()
    .optional(),
    Parameter::scalar(
        "drift_amplitude",
        "1",
        "A: the level lambda(t) = 1 + A (1 - exp(-t/tau)) + r t",
    )
    .optional(),
    Parameter::scalar("drift_time_constant_s", "s", "tau, the drift's time constant").optional(),
    Parameter::scalar("drift_rate_per_s", "1/s", "r, the level's linear drift").optional(),
];

/// The viscous term every model has: `σ₂ v`, optional (0 when a file leaves it out).
pub const VISCOUS: Parameter = Parameter::scalar(
    "viscous_n_s_per_m",
    "N s/m",
    "sigma2, the viscous coefficient (F += sigma2 v)",
)
.optional();

/// Where a model's constructor reads its values. Each method returns `None` for a parameter the
/// source does not give; the source checks shapes (a list for a per-element parameter, a known
/// name for a choice) and reports in its own error type.
pub trait ParameterSource {
    /// The storage of a per-element parameter.
    type Elements: AsRef<[f64]>;
    /// The storage of a Stribeck curve.
    type Curve: StribeckCurve;
    type Error: From<ParamError>;
    fn scalar(&self, p: &Parameter) -> Result<Option<f64>, Self::Error>;
    fn elements(&self, p: &Parameter) -> Result<Option<Self::Elements>, Self::Error>;
    fn curve(&self, p: &Parameter) -> Result<Option<Self::Curve>, Self::Error>;
    /// The index of the chosen name in `p.choices`.
    fn choice(&self, p: &Parameter) -> Result<Option<usize>, Self::Error>;
    /// The error for a required parameter the source does not give.
    fn missing(&self, p: &Parameter) -> Self::Error;

    /// A scalar that must be given.
    fn need_scalar(&self, p: &Parameter) -> Result<f64, Self::Error> {
        self.scalar(p)?.ok_or_else(|| self.missing(p))
    }
    /// A per-element parameter that must be given.
    fn need_elements(&self, p: &Parameter) -> Result<Self::Elements, Self::Error> {
        self.elements(p)?.ok_or_else(|| self.missing(p))
    }
    /// A curve that must be given.
    fn need_curve(&self, p: &Parameter) -> Result<Self::Curve, Self::Error> {
        self.curve(p)?.ok_or_else(|| self.missing(p))
    }
}

/// A model built from its [`Parameters`] list, read from any [`ParameterSource`]: the one
/// constructor every consumer (the binding, the C ABI) calls, so that a new model needs none of its own
/// there. An optional parameter left out takes its neutral value (no viscous term, the first choice).
pub trait FromParameters<P: ParameterSource>: Parameters + Sized {
    fn from_parameters(src: &P) -> Result<Self, P::Error>;
}

macro_rules! kinds {
    (() $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        /// Every model's kind, in the registry's order.
        pub const MODEL_KINDS: &[&str] = &[$($k),*];
    };
}
crate::for_each_model!(kinds!());

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::{Dahl, ElastoPlastic, Gms, LuGre, MaxwellSlip, SlipLaw, Static};
    use crate::stribeck::ExponentialStribeck;

    #[derive(Clone, Copy)]
    enum V {
        S(f64),
        E([f64; 2]),
        Curve,
        Choice(usize),
    }

    /// A table of (name, value): what a parameter file or a C struct hands over.
    struct Table(&'static [(&'static str, V)]);

    impl Table {
        fn get(&self, p: &Parameter) -> Option<V> {
            self.0.iter().find(|(n, _)| *n == p.name).map(|(_, v)| *v)
        }
    }

    impl ParameterSource for Table {
        type Elements = [f64; 2];
        type Curve = ExponentialStribeck;
        type Error = ParamError;
        fn scalar(&self, p: &Parameter) -> Result<Option<f64>, ParamError> {
            Ok(match self.get(p) {
                Some(V::S(x)) => Some(x),
                _ => None,
            })
        }
        fn elements(&self, p: &Parameter) -> Result<Option<[f64; 2]>, ParamError> {
            Ok(match self.get(p) {
                Some(V::E(x)) => Some(x),
                _ => None,
            })
        }
        fn curve(&self, p: &Parameter) -> Result<Option<ExponentialStribeck>, ParamError> {
            Ok(matches!(self.get(p), Some(V::Curve)).then(ExponentialStribeck::paper))
        }
        fn choice(&self, p: &Parameter) -> Result<Option<usize>, ParamError> {
            Ok(match self.get(p) {
                Some(V::Choice(i)) => Some(i),
                _ => None,
            })
        }
        fn missing(&self, p: &Parameter) -> ParamError {
            ParamError::new(p.name, f64::NAN, "is required")
        }
    }

    fn same<T: core::fmt::Debug>(a: T, b: T) {
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
    }

    /// Each model read from a table by its own parameter list equals the one its constructor
    /// builds from the same numbers: the lists' order and the readers agree.
    #[test]
    fn every_model_reads_its_own_parameter_list() {
        let c = ExponentialStribeck::paper();
        let gms = Table(&[
            ("stiffness_n_per_m", V::E([1e4, 5e3])),
            ("alpha", V::E([0.4, 0.6])),
            ("c_n_per_s", V::S(24.0)),
            ("viscous_n_s_per_m", V::S(0.5)),
            ("slip_law", V::Choice(1)),
            ("stribeck", V::Curve),
        ]);
        let direct = Gms::new([1e4, 5e3], [0.4, 0.6], 24.0, c).unwrap();
        let direct = direct.with_viscous(0.5).unwrap().with_slip_law(SlipLaw::AlBender2005);
        same(Gms::from_parameters(&gms).unwrap(), direct);

        let lugre = Table(&[
            ("sigma0_n_per_m", V::S(1e5)),
            ("sigma1_n_s_per_m", V::S(300.0)),
            ("viscous_n_s_per_m", V::S(0.4)),
            ("stribeck", V::Curve),
            ("micro_damping_velocity_m_per_s", V::S(1e-3)),
        ]);
        let direct = LuGre::new(1e5, 300.0, 0.4, c)
            .unwrap()
            .with_micro_damping_velocity(1e-3);
        same(LuGre::from_parameters(&lugre).unwrap(), direct.unwrap());

        let dahl = Table(&[("sigma0_n_per_m", V::S(1e5)), ("coulomb_n", V::S(1.0))]);
        same(Dahl::from_parameters(&dahl).unwrap(), Dahl::new(1e5, 1.0, 0.0).unwrap());

        let ep = Table(&[
            ("sigma0_n_per_m", V::S(1e5)),
            ("sigma1_n_s_per_m", V::S(300.0)),
            ("viscous_n_s_per_m", V::S(0.4)),
            ("breakaway_deflection_m", V::S(1e-6)),
            ("stribeck", V::Curve),
        ]);
        let direct = ElastoPlastic::new(1e5, 300.0, 0.4, 1e-6, c).unwrap();
        same(ElastoPlastic::from_parameters(&ep).unwrap(), direct);

        let ms = Table(&[
            ("stiffness_n_per_m", V::E([1e4, 5e3])),
            ("thresholds_n", V::E([0.2, 0.3])),
        ]);
        let direct = MaxwellSlip::new([1e4, 5e3], [0.2, 0.3], 0.0).unwrap();
        same(MaxwellSlip::from_parameters(&ms).unwrap(), direct);

        let st = Table(&[("viscous_n_s_per_m", V::S(0.4)), ("stribeck", V::Curve)]);
        same(Static::from_parameters(&st).unwrap(), Static::new(c, 0.4).unwrap());
    }

    #[test]
    fn a_missing_or_invalid_value_is_named() {
        let e = Dahl::from_parameters(&Table(&[("coulomb_n", V::S(1.0))])).unwrap_err();
        assert_eq!(e.field, "sigma0_n_per_m");
        let e = Dahl::from_parameters(&Table(&[("sigma0_n_per_m", V::S(-1.0)), ("coulomb_n", V::S(1.0))]));
        assert_eq!(e.unwrap_err().field, "sigma0_n_per_m");
    }

    #[test]
    fn the_registry_lists_every_model_once() {
        assert_eq!(
            MODEL_KINDS,
            ["gms", "lugre", "dahl", "elasto-plastic", "maxwell-slip", "static"]
        );
    }
}
