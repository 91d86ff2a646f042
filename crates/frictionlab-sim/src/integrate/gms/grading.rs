use super::*;
use frictionlab_core::stribeck::OnsetSingularity;

impl Integrator {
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
    pub(super) fn graded_step(
        &self,
        sing: Option<OnsetSingularity>,
        v: f64,
        a: f64,
        t: f64,
        to_zero: Option<f64>,
    ) -> Option<f64> {
        let sing = sing?;
        let e = sing.exponent;
        if e >= 4.0 || !self.any_slip {
            return None;
        }
        let h = self.opts.max_step_s;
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
    pub(super) fn jump_floor(&self, t: f64) -> f64 {
        1e3 * f64::EPSILON * t.abs().max(self.opts.max_step_s)
    }

    /// `d_min` of [`Integrator::graded_step`]: how close to a velocity zero one step may jump, with
    /// the acceleration `a` at the step's start.
    pub(super) fn jump_distance(&self, sing: Option<OnsetSingularity>, a: f64, t: f64) -> f64 {
        let h = self.opts.max_step_s;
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
}
