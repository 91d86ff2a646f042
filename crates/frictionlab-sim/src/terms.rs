//! The terms of a host's models: [`Terms`] over a shared map
//! storage ([`MapStore`]), built from the parameter files' names (the binding's and the FMU's one
//! path).
use std::sync::Arc;

use frictionlab_core::friction::{MapKind, Terms};
use frictionlab_core::ParamError;

/// A host's position-map storage: shared, so a model's clones (a batch's runs) share one map.
pub type MapStore = Arc<[f64]>;

/// The terms' scalars, in [`frictionlab_core::friction::TERMS_PARAMETERS`]' names.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TermScalars {
    pub offset_n: f64,
    pub viscous_asymmetry_n_s_per_m: f64,
    pub map_period_m: f64,
    pub drift_amplitude: f64,
    pub drift_time_constant_s: f64,
    pub drift_rate_per_s: f64,
}

/// The terms of `scalars` with a map of harmonics (`cos`, `sin`: as many of each) or a table (`table`),
/// validated; both a series and a table is an error, as is a series' sines and cosines of different
/// counts.
pub fn host_terms(
    scalars: TermScalars,
    cos: &[f64],
    sin: &[f64],
    table: &[f64],
) -> Result<Terms<MapStore>, ParamError> {
    if cos.len() != sin.len() {
        return Err(ParamError::new(
            "map_sin_n",
            sin.len() as f64,
            "one sine coefficient per harmonic: as many as map_cos_n",
        ));
    }
    if !table.is_empty() && !cos.is_empty() {
        return Err(ParamError::new(
            "map_table_n",
            table.len() as f64,
            "a map is a harmonic series (map_cos_n, map_sin_n) or a table, not both",
        ));
    }
    let (kind, values): (MapKind, MapStore) = if table.is_empty() {
        (MapKind::Harmonics, cos.iter().chain(sin).copied().collect())
    } else {
        (MapKind::Table, table.into())
    };
    let t = Terms {
        offset_n: scalars.offset_n,
        viscous_asymmetry_n_s_per_m: scalars.viscous_asymmetry_n_s_per_m,
        map_period_m: scalars.map_period_m,
        map_kind: kind,
        map_values: values,
        drift_amplitude: scalars.drift_amplitude,
        drift_time_constant_s: scalars.drift_time_constant_s,
        drift_rate_per_s: scalars.drift_rate_per_s,
    };
    t.validate()?;
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_and_a_table_are_read_and_their_mistakes_named() {
        let s = TermScalars {
            map_period_m: 1.0,
            ..Default::default()
        };
        let t = host_terms(s, &[1.0, 2.0], &[3.0, 4.0], &[]).unwrap();
        assert_eq!(
            (t.map_kind, &*t.map_values),
            (MapKind::Harmonics, &[1.0, 2.0, 3.0, 4.0][..])
        );
        assert_eq!(t.map_harmonics(), 2);
        let t = host_terms(s, &[], &[], &[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(t.map_kind, MapKind::Table);
        assert_eq!(host_terms(s, &[1.0], &[], &[]).unwrap_err().field, "map_sin_n");
        assert_eq!(
            host_terms(s, &[1.0], &[1.0], &[1.0, 2.0, 3.0]).unwrap_err().field,
            "map_table_n"
        );
        assert_eq!(host_terms(s, &[], &[], &[1.0, 2.0]).unwrap_err().field, "map_table_n");
        let no_period = TermScalars::default();
        assert_eq!(
            host_terms(no_period, &[], &[], &[1.0, 2.0, 3.0]).unwrap_err().field,
            "map_period_m"
        );
        assert!(host_terms(no_period, &[], &[], &[]).unwrap().is_none());
    }
}
