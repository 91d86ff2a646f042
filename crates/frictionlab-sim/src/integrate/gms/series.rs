use super::*;

/// How far (relative) the speed may change over a full step for a new Stribeck series to be built
/// at its start; the paper's curve's series reaches 1e-3 or more between 1 µm/s and 1 m/s.
pub(super) const SERIES_STEP_SHARE: f64 = 5e-4;

impl Integrator {
    /// Whether the series held covers the speed `v` (the step's start) and may be used for it.
    #[inline]
    pub(super) fn series_covers(&self, plant: &Plant, v: f64) -> bool {
        match &self.cache.series {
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
    pub(super) fn renew_series(&mut self, plant: &Plant, v: f64, accel: f64) {
        let w = v.abs();
        let change = (accel * self.opts.max_step_s).abs();
        let curve = plant.friction().curve();
        self.cache.series = if !self.would_renew_series(v, accel) {
            None
        } else if change <= SERIES_STEP_SHARE * w {
            curve.reciprocal_series(w)
        } else {
            // change ≤ R/2 · w: would_renew_series holds and the first case did not
            let ahead = if v * accel > 0.0 { 0.75 } else { -0.75 } * self.cache.last_radius;
            curve.reciprocal_series(w * (1.0 + ahead)).filter(|s| s.covers(w))
        };
        if let Some(series) = &self.cache.series {
            self.cache.last_radius = series.radius();
        }
    }

    /// Whether [`Integrator::renew_series`] would try to build a series at speed `v` and
    /// acceleration `accel` (it may still find none that covers `v`).
    #[inline]
    pub(super) fn would_renew_series(&self, v: f64, accel: f64) -> bool {
        let (w, change) = (v.abs(), (accel * self.opts.max_step_s).abs());
        self.opts.use_series && (change <= SERIES_STEP_SHARE * w || change <= 0.5 * self.cache.last_radius * w)
    }
}

/// How the stages of a step get 1/s: not at all when no block slips, else from the series if there
/// is one.
#[inline]
pub(super) fn inverse_s(series: &Option<ReciprocalSeries>, any_slip: bool) -> InverseS<'_> {
    match (series, any_slip) {
        (_, false) => InverseS::Unused,
        (Some(series), true) => InverseS::Series(series),
        (None, true) => InverseS::Evaluate,
    }
}
