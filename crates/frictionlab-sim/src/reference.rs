//! Reference trajectories `x_d(t)` with their derivatives `ẋ_d`, `ẍ_d`.
//!
//! Ramps and triangles are piecewise-linear *velocity* profiles (bounded acceleration at the
//! corners, so ẍ_d exists, as the paper assumes); position is integrated exactly. Steps are
//! ideal (ẋ_d = ẍ_d = 0). The multisine fades in over `fade_s` so that it starts at rest.

use frictionlab_core::control::Setpoint;

use crate::error::SimError;

/// A reference trajectory.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// `x_d = amplitude` for `t ≥ at_s`, else 0.
    Step { amplitude_m: f64, at_s: f64 },
    /// Held levels: `x_d = levels[k]` on `[k·hold_s, (k+1)·hold_s)`.
    Steps { levels_m: Vec<f64>, hold_s: f64 },
    /// Velocity linear between knots; `x` at the knots precomputed.
    Velocity { t: Vec<f64>, v: Vec<f64>, x: Vec<f64> },
    /// `Σ A_j sin(2π f_j t + φ_j)`, times a fade-in `1 − exp(−(t/τ)²)`.
    Multisine {
        amplitude_m: Vec<f64>,
        frequency_hz: Vec<f64>,
        phase_rad: Vec<f64>,
        fade_s: f64,
    },
    /// Samples of x, ẋ, ẍ, linearly interpolated (a recorded profile).
    Samples {
        t: Vec<f64>,
        x: Vec<f64>,
        v: Vec<f64>,
        a: Vec<f64>,
    },
}

/// The segment of the knots `tk` (sorted, at least two) that `t` falls in: the last k with
/// `tk[k] ≤ t`, at least 0 and at most the last segment. `hint` holds the last answer: the segment
/// it names and the next are tried first, then a binary search.
#[inline]
fn segment(tk: &[f64], t: f64, hint: &mut usize) -> usize {
    let last = tk.len() - 2;
    let holds = |k: usize| tk[k] <= t && (k == last || t < tk[k + 1]);
    let h = *hint;
    let k = if h <= last && holds(h) {
        h
    } else if h < last && holds(h + 1) {
        h + 1
    } else {
        tk.partition_point(|&s| s <= t).saturating_sub(1).min(last)
    };
    *hint = k;
    k
}

fn positive(field: &str, v: f64) -> Result<f64, SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SimError::input(field, format!("{v} must be a finite number > 0")))
    }
}

/// SplitMix64: a tiny, fully specified generator, so a seed gives the same steps on every machine.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

impl Reference {
    /// The ideal step [`Reference::Step`], validated: a finite amplitude, a finite `at_s ≥ 0`.
    pub fn step(amplitude_m: f64, at_s: f64) -> Result<Self, SimError> {
        if !amplitude_m.is_finite() {
            return Err(SimError::input(
                "amplitude",
                format!("{amplitude_m} must be a finite number"),
            ));
        }
        if !(at_s.is_finite() && at_s >= 0.0) {
            return Err(SimError::input("at", format!("{at_s} must be a finite number >= 0")));
        }
        Ok(Reference::Step { amplitude_m, at_s })
    }

    /// Seeded random steps: levels uniform in `[−amplitude, amplitude]`, each held `hold_s`, enough for `t_end_s`.
    pub fn random_steps(amplitude_m: f64, hold_s: f64, t_end_s: f64, seed: u64) -> Result<Self, SimError> {
        positive("amplitude", amplitude_m)?;
        positive("hold", hold_s)?;
        positive("t_end", t_end_s)?;
        let n = (t_end_s / hold_s).ceil() as usize + 1;
        let mut rng = SplitMix64::new(seed);
        let levels_m = (0..n).map(|_| amplitude_m * (2.0 * rng.next_f64() - 1.0)).collect();
        Ok(Reference::Steps { levels_m, hold_s })
    }

    /// Point-to-point moves: from 0 through `levels_m[k]` at `k·hold_s`, each move with acceleration
    /// `accel` and speed at most `max_speed` (a triangular or trapezoidal velocity profile), so ẋ_d
    /// and ẍ_d exist and are bounded as the paper's design assumes. Each move must end within its hold.
    pub fn moves(levels_m: &[f64], hold_s: f64, max_speed_m_per_s: f64, accel_m_per_s2: f64) -> Result<Self, SimError> {
        positive("hold", hold_s)?;
        positive("max_speed", max_speed_m_per_s)?;
        positive("accel", accel_m_per_s2)?;
        let (mut t, mut v) = (vec![0.0], vec![0.0]);
        let mut from = 0.0;
        for (k, &to) in levels_m.iter().enumerate() {
            if !to.is_finite() {
                return Err(SimError::input(format!("levels[{k}]"), format!("{to} is not finite")));
            }
            let t0 = k as f64 * hold_s;
            let d = to - from;
            let sgn = if d < 0.0 { -1.0 } else { 1.0 };
            let dist = d.abs();
            if dist > 0.0 {
                let tp = (dist / accel_m_per_s2).sqrt();
                let knots: Vec<(f64, f64)> = if accel_m_per_s2 * tp <= max_speed_m_per_s {
                    vec![(t0, 0.0), (t0 + tp, sgn * accel_m_per_s2 * tp), (t0 + 2.0 * tp, 0.0)]
                } else {
                    let ta = max_speed_m_per_s / accel_m_per_s2;
                    let tc = (dist - max_speed_m_per_s * ta) / max_speed_m_per_s;
                    let vm = sgn * max_speed_m_per_s;
                    vec![(t0, 0.0), (t0 + ta, vm), (t0 + ta + tc, vm), (t0 + 2.0 * ta + tc, 0.0)]
                };
                let end = knots[knots.len() - 1].0;
                if end > t0 + hold_s {
                    return Err(SimError::input(
                        "hold",
                        format!("{hold_s} s is too short: the move to level {k} takes {} s", end - t0),
                    ));
                }
                for (tk, vk) in knots {
                    if tk > t[t.len() - 1] {
                        t.push(tk);
                        v.push(vk);
                    }
                }
            }
            from = to;
        }
        Self::from_velocity_knots(t, v)
    }

    /// Seeded random point-to-point moves (see [`Reference::moves`] and [`Reference::random_steps`]).
    pub fn random_moves(
        amplitude_m: f64,
        hold_s: f64,
        t_end_s: f64,
        seed: u64,
        max_speed: f64,
        accel: f64,
    ) -> Result<Self, SimError> {
        match Self::random_steps(amplitude_m, hold_s, t_end_s, seed)? {
            Reference::Steps { levels_m, hold_s } => Self::moves(&levels_m, hold_s, max_speed, accel),
            _ => unreachable!("random_steps returns Steps"),
        }
    }

    /// From rest, accelerate at `accel` to `speed`, then hold it.
    pub fn ramp(speed_m_per_s: f64, accel_m_per_s2: f64) -> Result<Self, SimError> {
        positive("accel", accel_m_per_s2)?;
        if !speed_m_per_s.is_finite() || speed_m_per_s == 0.0 {
            return Err(SimError::input(
                "speed",
                format!("{speed_m_per_s} must be a finite, non-zero number"),
            ));
        }
        let tb = speed_m_per_s.abs() / accel_m_per_s2;
        Self::from_velocity_knots(vec![0.0, tb], vec![0.0, speed_m_per_s])
    }

    /// A triangle wave in x: ±`speed` legs, reversals every `half_period_s` (the first after half a
    /// leg, so x swings symmetrically about 0), blended at `accel` so ẍ_d is bounded. Reversals
    /// are laid out to beyond `t_end_s`; after the last one the leg goes on at constant speed.
    pub fn triangle(
        speed_m_per_s: f64,
        half_period_s: f64,
        accel_m_per_s2: f64,
        t_end_s: f64,
    ) -> Result<Self, SimError> {
        positive("speed", speed_m_per_s)?;
        positive("half_period", half_period_s)?;
        positive("accel", accel_m_per_s2)?;
        positive("t_end", t_end_s)?;
        let blend = 2.0 * speed_m_per_s / accel_m_per_s2;
        if blend >= half_period_s {
            return Err(SimError::input(
                "accel",
                format!("{accel_m_per_s2} m/s^2 is too low: a reversal takes {blend} s, longer than the half period"),
            ));
        }
        let start = speed_m_per_s / accel_m_per_s2;
        let (mut t, mut v) = (vec![0.0, start], vec![0.0, speed_m_per_s]);
        let mut centre = 0.5 * half_period_s + 0.5 * start;
        let mut sign = 1.0;
        while centre - 0.5 * blend < t_end_s + half_period_s {
            t.push(centre - 0.5 * blend);
            v.push(sign * speed_m_per_s);
            t.push(centre + 0.5 * blend);
            v.push(-sign * speed_m_per_s);
            sign = -sign;
            centre += half_period_s;
        }
        Self::from_velocity_knots(t, v)
    }

    /// A velocity profile linear between the knots `(t[k], v[k])`, from x = 0 (held after the last knot).
    pub fn velocity_knots(t: Vec<f64>, v: Vec<f64>) -> Result<Self, SimError> {
        crate::error::check_times("t", &t)?;
        if v.len() != t.len() {
            return Err(SimError::input(
                "v",
                format!("has {} samples but t has {}", v.len(), t.len()),
            ));
        }
        crate::error::check_finite("v", &v)?;
        Self::from_velocity_knots(t, v)
    }

    /// The profile through the knots, with the last velocity held after the last knot (a knot 1e9 s
    /// on; without it `at` would extrapolate the last segment's acceleration for ever).
    fn from_velocity_knots(mut t: Vec<f64>, mut v: Vec<f64>) -> Result<Self, SimError> {
        t.push(t[t.len() - 1] + 1e9);
        v.push(v[v.len() - 1]);
        let mut x = vec![0.0; t.len()];
        for k in 1..t.len() {
            x[k] = x[k - 1] + 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1]);
        }
        Ok(Reference::Velocity { t, v, x })
    }

    /// A multisine whose components each have velocity amplitude `speed_each`, with seeded phases.
    pub fn multisine(frequency_hz: &[f64], speed_each_m_per_s: f64, fade_s: f64, seed: u64) -> Result<Self, SimError> {
        positive("speed", speed_each_m_per_s)?;
        positive("fade", fade_s)?;
        if frequency_hz.is_empty() {
            return Err(SimError::input("frequencies", "needs at least one frequency"));
        }
        for &f in frequency_hz {
            positive("frequency", f)?;
        }
        let mut rng = SplitMix64::new(seed);
        let amplitude_m = frequency_hz
            .iter()
            .map(|f| speed_each_m_per_s / (2.0 * core::f64::consts::PI * f))
            .collect();
        let phase_rad = frequency_hz
            .iter()
            .map(|_| 2.0 * core::f64::consts::PI * rng.next_f64())
            .collect();
        Ok(Reference::Multisine {
            amplitude_m,
            frequency_hz: frequency_hz.to_vec(),
            phase_rad,
            fade_s,
        })
    }

    /// A recorded profile: strictly increasing `t`, finite samples of x, ẋ, ẍ.
    pub fn samples(t: Vec<f64>, x: Vec<f64>, v: Vec<f64>, a: Vec<f64>) -> Result<Self, SimError> {
        crate::error::check_times("t", &t)?;
        for (name, s) in [("x", &x), ("v", &v), ("a", &a)] {
            if s.len() != t.len() {
                return Err(SimError::input(
                    name,
                    format!("has {} samples but t has {}", s.len(), t.len()),
                ));
            }
            crate::error::check_finite(name, s)?;
        }
        Ok(Reference::Samples { t, x, v, a })
    }

    /// The setpoint at time `t`.
    pub fn at(&self, t: f64) -> Setpoint {
        let mut cursor = usize::MAX; // no segment known: search
        self.at_from(t, &mut cursor)
    }

    /// [`Reference::at`] for a caller that goes forward in time: `cursor` remembers the segment of a
    /// piecewise profile (start it at `usize::MAX`), so that the next time, in the same segment or
    /// the next, is found without a search. The same values as `at`, whatever the cursor holds.
    pub fn at_from(&self, t: f64, cursor: &mut usize) -> Setpoint {
        match self {
            Reference::Step { amplitude_m, at_s } => Setpoint {
                x_m: if t >= *at_s { *amplitude_m } else { 0.0 },
                ..Setpoint::default()
            },
            Reference::Steps { levels_m, hold_s } => {
                let k = ((t / hold_s).floor().max(0.0) as usize).min(levels_m.len() - 1);
                Setpoint {
                    x_m: levels_m[k],
                    ..Setpoint::default()
                }
            }
            Reference::Velocity { t: tk, v, x } => {
                let k = segment(tk, t, cursor);
                let a = (v[k + 1] - v[k]) / (tk[k + 1] - tk[k]);
                let d = t - tk[k];
                Setpoint {
                    x_m: x[k] + v[k] * d + 0.5 * a * d * d,
                    v_m_per_s: v[k] + a * d,
                    a_m_per_s2: a,
                }
            }
            Reference::Multisine {
                amplitude_m,
                frequency_hz,
                phase_rad,
                fade_s,
            } => {
                let (mut s, mut ds, mut dds) = (0.0, 0.0, 0.0);
                for j in 0..amplitude_m.len() {
                    let w = 2.0 * core::f64::consts::PI * frequency_hz[j];
                    let (sn, cs) = (w * t + phase_rad[j]).sin_cos();
                    s += amplitude_m[j] * sn;
                    ds += amplitude_m[j] * w * cs;
                    dds -= amplitude_m[j] * w * w * sn;
                }
                let q = t / fade_s;
                let e = (-q * q).exp();
                let (f, df, ddf) = (
                    1.0 - e,
                    2.0 * t / (fade_s * fade_s) * e,
                    (2.0 / (fade_s * fade_s)) * (1.0 - 2.0 * q * q) * e,
                );
                Setpoint {
                    x_m: f * s,
                    v_m_per_s: df * s + f * ds,
                    a_m_per_s2: ddf * s + 2.0 * df * ds + f * dds,
                }
            }
            Reference::Samples { t: tk, x, v, a } => {
                if t <= tk[0] {
                    return Setpoint {
                        x_m: x[0],
                        v_m_per_s: v[0],
                        a_m_per_s2: a[0],
                    };
                }
                let k = segment(tk, t, cursor);
                let f = ((t - tk[k]) / (tk[k + 1] - tk[k])).min(1.0);
                let lerp = |s: &[f64]| s[k] + f * (s[k + 1] - s[k]);
                Setpoint {
                    x_m: lerp(x),
                    v_m_per_s: lerp(v),
                    a_m_per_s2: lerp(a),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cursor changes nothing: forward, backward, jumping and past either end, the values are
    /// bit for bit those of the search, from any cursor.
    #[test]
    fn the_cursor_gives_the_values_of_the_search() {
        let refs = [
            Reference::triangle(2e-3, 0.5, 0.1, 3.0).unwrap(),
            Reference::samples(
                vec![0.0, 0.1, 0.25, 0.3, 0.7],
                vec![0.0, 1.0, 2.0, 1.5, 0.0],
                vec![1.0, 0.0, -1.0, 2.0, 0.5],
                vec![0.0, 0.5, 0.2, -0.3, 0.1],
            )
            .unwrap(),
        ];
        let mut times: Vec<f64> = (0..4000).map(|k| k as f64 * 1e-3 - 0.2).collect();
        times.extend([2.5, 0.05, 0.05, 3.5, -1.0, 0.1, 0.1, 0.25, f64::NAN, 0.3]);
        for r in &refs {
            let mut cursor = usize::MAX;
            for &t in &times {
                let (a, b) = (r.at(t), r.at_from(t, &mut cursor));
                let bits = |s: Setpoint| [s.x_m.to_bits(), s.v_m_per_s.to_bits(), s.a_m_per_s2.to_bits()];
                assert_eq!(bits(a), bits(b), "t = {t}");
            }
            for start in [0, 1, 2, 3, 7, 1000] {
                let mut cursor = start;
                let (a, b) = (r.at(0.26), r.at_from(0.26, &mut cursor));
                assert_eq!(a, b, "cursor {start}");
            }
        }
    }

    /// The triangle's legs alternate at ±speed up to t_end, and past its last reversal the leg goes
    /// on at that speed (it once extrapolated the last reversal's acceleration).
    #[test]
    fn triangle_holds_its_speed_past_the_last_reversal() {
        let r = Reference::triangle(2e-3, 0.5, 0.1, 1.0).unwrap();
        // mid-leg at 0.5 s (between the reversals centred at 0.26 and 0.76 s)
        let mid = r.at(0.5);
        assert!(
            (mid.v_m_per_s.abs() - 2e-3).abs() < 1e-15 && mid.a_m_per_s2 == 0.0,
            "{mid:?}"
        );
        for t in [1.5, 3.0, 10.0, 1e3] {
            let s = r.at(t);
            assert!((s.v_m_per_s.abs() - 2e-3).abs() < 1e-15, "v({t}) = {}", s.v_m_per_s);
            assert_eq!(s.a_m_per_s2, 0.0, "a({t})");
        }
    }
}
