//! What lies between the plant and the controller on a real machine: the sensing chain that turns
//! the true motion into the [`Measurement`] a drive has, and the actuation chain that turns the
//! controller's command into the force the plant feels.
//!
//! * **Sensing**: position noise (Gaussian, σ in m, seeded), then encoder quantisation
//!   (`q · round(x/q)`); the velocity is the true one ([`VelocityEstimate::Exact`], the ideal and the
//!   default), or estimated from the measured positions: the backward difference
//!   `(x_k − x_{k−1})/T_s`, or that difference through a first-order low-pass filter with cut-off
//!   `f_c` ([`VelocityEstimate::Filtered`]: `v̂_k = v̂_{k−1} + a (d_k − v̂_{k−1})`,
//!   `a = 1 − exp(−2π f_c T_s)`), or the difference of two-sample means,
//!   `v̂_k = (x̄_k − x̄_{k−1})/T_s` with `x̄_k = (x_k + x_{k−1})/2`, that is `(x_k − x_{k−2})/(2 T_s)`
//!   ([`VelocityEstimate::Averaged`], the EMPS benchmark's drive). The estimates start at 0 and the
//!   position history at the first measurement (the plant starts at rest, or the history is its
//!   first position held).
//! * **Actuation**: the command is quantised (`q_u · round(u/q_u)`, a DAC or a current loop's
//!   resolution), saturated (`|u| ≤ u_max`), and applied after a computation delay of whole samples
//!   (the force of sample k acts from sample k + d; 0 N before the first command arrives).
//!
//! The defaults are ideal: exact position and velocity, no delay, no limit; with them a loop gives
//! bit for bit what it gave before this module existed. Every part is allocation-free per sample
//! (the delay line is sized once per run).

use frictionlab_core::control::Measurement;
use frictionlab_core::error::Num;

use crate::error::SimError;
use crate::reference::SplitMix64;

/// How the controller's velocity is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum VelocityEstimate {
    /// The plant's true velocity (simulation only).
    #[default]
    Exact,
    /// The backward difference of the measured position.
    Difference,
    /// The backward difference through a first-order low-pass filter with this cut-off \[Hz\].
    Filtered { cutoff_hz: f64 },
    /// The difference of two-sample means, `(x_k − x_{k−2})/(2 T_s)`.
    Averaged,
}

/// The sensing chain (see the module docs). `Default` is ideal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensing {
    /// Encoder resolution q \[m\]; 0 = continuous.
    pub encoder_resolution_m: f64,
    /// Standard deviation of the position noise \[m\]; 0 = none.
    pub position_noise_m: f64,
    pub velocity: VelocityEstimate,
    /// Seed of the noise.
    pub seed: u64,
}

/// The actuation chain (see the module docs). `Default` is ideal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation {
    /// Computation delay in whole samples.
    pub delay_samples: usize,
    /// Saturation |u| ≤ u_max \[N\]; infinite = none.
    pub u_max_n: f64,
    /// Force resolution q_u \[N\]; 0 = continuous.
    pub force_resolution_n: f64,
}

impl Default for Actuation {
    fn default() -> Self {
        Self {
            delay_samples: 0,
            u_max_n: f64::INFINITY,
            force_resolution_n: 0.0,
        }
    }
}

/// The longest computation delay accepted, in samples (a drive's is one or two).
pub const MAX_DELAY_SAMPLES: usize = 1000;

fn non_negative_finite(field: &str, v: f64, what: &str) -> Result<(), SimError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(SimError::input(
            field,
            format!("{} must be a finite number >= 0 ({what})", Num(v)),
        ))
    }
}

impl Sensing {
    /// The ideal sensing: what the plant does, exactly.
    pub fn ideal() -> Self {
        Self::default()
    }

    /// Whether the controller sees the true position and velocity.
    pub fn is_ideal(&self) -> bool {
        self.encoder_resolution_m == 0.0 && self.position_noise_m == 0.0 && self.velocity == VelocityEstimate::Exact
    }

    /// Checks every field; errors name it and the value.
    pub fn validate(&self) -> Result<(), SimError> {
        non_negative_finite(
            "encoder_resolution_m",
            self.encoder_resolution_m,
            "0 means a continuous position",
        )?;
        non_negative_finite("position_noise_m", self.position_noise_m, "0 means no noise")?;
        if let VelocityEstimate::Filtered { cutoff_hz } = self.velocity {
            if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
                return Err(SimError::input(
                    "velocity_cutoff_hz",
                    format!("{} must be a finite number > 0", Num(cutoff_hz)),
                ));
            }
        }
        Ok(())
    }
}

impl Actuation {
    /// The ideal actuation: the command acts at once, unlimited and unquantised.
    pub fn ideal() -> Self {
        Self::default()
    }

    /// Checks every field; errors name it and the value.
    pub fn validate(&self) -> Result<(), SimError> {
        if self.delay_samples > MAX_DELAY_SAMPLES {
            return Err(SimError::input(
                "delay_samples",
                format!("{} exceeds {MAX_DELAY_SAMPLES} samples", self.delay_samples),
            ));
        }
        if !(self.u_max_n > 0.0) {
            return Err(SimError::input(
                "u_max_n",
                format!("{} must be > 0 (infinite for no saturation)", Num(self.u_max_n)),
            ));
        }
        non_negative_finite(
            "force_resolution_n",
            self.force_resolution_n,
            "0 means a continuous force",
        )
    }
}

/// `q · round(x/q)`, or `x` for `q = 0`.
#[inline(always)]
fn quantise(x: f64, q: f64) -> f64 {
    if q > 0.0 {
        q * (x / q).round()
    } else {
        x
    }
}

/// The sensing chain's state over a run.
#[derive(Debug, Clone)]
pub struct Sensor {
    s: Sensing,
    rng: SplitMix64,
    /// a second Gaussian draw kept from the last Box–Muller pair
    spare: Option<f64>,
    /// the last two measured positions (the last first), and the velocity estimate
    x_prev: Option<f64>,
    x_prev2: Option<f64>,
    v_hat: f64,
    /// the filter's gain a
    gain: f64,
    /// the sample period the difference divides by
    sample_s: f64,
}

impl Sensor {
    /// A sensor for a loop sampled every `sample_s`.
    pub fn new(s: Sensing, sample_s: f64) -> Result<Self, SimError> {
        s.validate()?;
        let gain = match s.velocity {
            VelocityEstimate::Filtered { cutoff_hz } => {
                1.0 - (-2.0 * core::f64::consts::PI * cutoff_hz * sample_s).exp()
            }
            _ => 1.0,
        };
        Ok(Self {
            s,
            rng: SplitMix64::new(s.seed),
            spare: None,
            x_prev: None,
            x_prev2: None,
            v_hat: 0.0,
            gain,
            sample_s,
        })
    }

    /// A standard normal draw (Box–Muller on the seeded generator).
    fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1]: the logarithm stays finite
        let u1 = 1.0 - self.rng.next_f64();
        let u2 = self.rng.next_f64();
        let r = (-2.0 * u1.ln()).sqrt();
        let phi = 2.0 * core::f64::consts::PI * u2;
        self.spare = Some(r * phi.sin());
        r * phi.cos()
    }

    /// What the controller measures at `t` when the plant is at `(x, v)` (one call per sample).
    #[inline]
    pub fn measure(&mut self, t_s: f64, x_m: f64, v_m_per_s: f64) -> Measurement {
        if self.s.is_ideal() {
            return Measurement { t_s, x_m, v_m_per_s };
        }
        let noisy = if self.s.position_noise_m > 0.0 {
            x_m + self.s.position_noise_m * self.gaussian()
        } else {
            x_m
        };
        let xm = quantise(noisy, self.s.encoder_resolution_m);
        let v = match self.s.velocity {
            VelocityEstimate::Exact => v_m_per_s,
            VelocityEstimate::Difference | VelocityEstimate::Filtered { .. } => {
                let d = match self.x_prev {
                    Some(xp) => (xm - xp) / self.sample_s,
                    None => 0.0,
                };
                self.v_hat += self.gain * (d - self.v_hat);
                self.v_hat
            }
            VelocityEstimate::Averaged => {
                // x̄_k − x̄_{k−1} = (x_k − x_{k−2})/2, the history at the first position
                let first = self.x_prev.unwrap_or(xm);
                (xm - self.x_prev2.unwrap_or(first)) / (2.0 * self.sample_s)
            }
        };
        self.x_prev2 = self.x_prev.or(Some(xm));
        self.x_prev = Some(xm);
        Measurement {
            t_s,
            x_m: xm,
            v_m_per_s: v,
        }
    }
}

/// The actuation chain's state over a run: the delay line.
#[derive(Debug, Clone)]
pub struct Actuator {
    a: Actuation,
    /// the last `delay` commands, oldest at `head`
    line: Vec<f64>,
    head: usize,
}

impl Actuator {
    pub fn new(a: Actuation) -> Result<Self, SimError> {
        a.validate()?;
        Ok(Self {
            a,
            line: vec![0.0; a.delay_samples],
            head: 0,
        })
    }

    /// The force the plant feels over the coming sample when the controller commands `u_n`.
    #[inline]
    pub fn apply(&mut self, u_n: f64) -> f64 {
        let u = quantise(u_n, self.a.force_resolution_n).clamp(-self.a.u_max_n, self.a.u_max_n);
        if self.line.is_empty() {
            return u;
        }
        let out = core::mem::replace(&mut self.line[self.head], u);
        self.head = (self.head + 1) % self.line.len();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_averaged_estimate_is_the_difference_of_two_sample_means() {
        let s = Sensing {
            velocity: VelocityEstimate::Averaged,
            ..Sensing::ideal()
        };
        let mut sensor = Sensor::new(s, 0.5).unwrap();
        let xs = [1.0, 2.0, 4.0, 7.0];
        let v: Vec<f64> = xs.iter().map(|&x| sensor.measure(0.0, x, 99.0).v_m_per_s).collect();
        // x̄ = 1, 1.5, 3, 5.5 (the history at the first position): v̂ = 0, 1, 3, 5
        assert_eq!(v, [0.0, 1.0, 3.0, 5.0]);
    }

    #[test]
    fn ideal_sensing_and_actuation_change_nothing() {
        let mut s = Sensor::new(Sensing::ideal(), 1e-4).unwrap();
        let m = s.measure(0.3, 1.234567e-3, -2.5e-3);
        assert_eq!((m.t_s, m.x_m, m.v_m_per_s), (0.3, 1.234567e-3, -2.5e-3));
        let mut a = Actuator::new(Actuation::ideal()).unwrap();
        assert_eq!(a.apply(0.123456789), 0.123456789);
    }

    #[test]
    fn an_encoder_quantises_and_the_difference_has_its_quantum() {
        let q = 1e-8;
        let s = Sensing {
            encoder_resolution_m: q,
            velocity: VelocityEstimate::Difference,
            ..Sensing::ideal()
        };
        let mut sensor = Sensor::new(s, 1e-4).unwrap();
        let m0 = sensor.measure(0.0, 3.4e-8, 0.0);
        assert!((m0.x_m - 3e-8).abs() < 1e-22 && m0.v_m_per_s == 0.0, "{m0:?}");
        let m1 = sensor.measure(1e-4, 5.6e-8, 0.0);
        assert!((m1.x_m - 6e-8).abs() < 1e-22);
        // one quantum per sample: q/T_s = 100 µm/s
        assert!((m1.v_m_per_s - 3e-8 / 1e-4).abs() < 1e-12, "{}", m1.v_m_per_s);
    }

    #[test]
    fn the_filter_follows_a_constant_speed_with_its_time_constant() {
        let (ts, fc) = (1e-4, 200.0);
        let s = Sensing {
            velocity: VelocityEstimate::Filtered { cutoff_hz: fc },
            ..Sensing::ideal()
        };
        let mut sensor = Sensor::new(s, ts).unwrap();
        let v = 2e-3;
        let a = 1.0 - (-2.0 * core::f64::consts::PI * fc * ts).exp();
        let mut last = 0.0;
        for k in 0..200 {
            last = sensor.measure(k as f64 * ts, v * k as f64 * ts, v).v_m_per_s;
        }
        // the first difference arrives at k = 1: v̂_k = v (1 − (1 − a)^k) after 199 updates
        let want = v * (1.0 - (1.0 - a).powi(199));
        assert!((last - want).abs() < 1e-15, "{last} vs {want}");
    }

    #[test]
    fn noise_has_its_standard_deviation_and_its_seed() {
        let s = Sensing {
            position_noise_m: 2e-9,
            seed: 7,
            ..Sensing::ideal()
        };
        let draws = |seed: u64| {
            let mut sensor = Sensor::new(Sensing { seed, ..s }, 1e-4).unwrap();
            (0..20_000)
                .map(|k| sensor.measure(k as f64, 0.0, 0.0).x_m)
                .collect::<Vec<_>>()
        };
        let x = draws(7);
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
        assert!(
            mean.abs() < 5e-11 && (sd / 2e-9 - 1.0).abs() < 0.03,
            "mean {mean:e}, sd {sd:e}"
        );
        assert_eq!(x, draws(7));
        assert_ne!(x, draws(8));
    }

    #[test]
    fn the_actuator_quantises_saturates_and_delays() {
        let mut a = Actuator::new(Actuation {
            delay_samples: 2,
            u_max_n: 1.0,
            force_resolution_n: 0.01,
        })
        .unwrap();
        let got: Vec<f64> = [0.123, 5.0, -0.456, 0.2].iter().map(|&u| a.apply(u)).collect();
        assert_eq!(got[..2], [0.0, 0.0]);
        assert!((got[2] - 0.12).abs() < 1e-15 && got[3] == 1.0, "{got:?}");
    }

    #[test]
    fn bad_settings_are_named() {
        let bad = |s: Sensing| Sensor::new(s, 1e-4).unwrap_err().to_string();
        assert!(bad(Sensing {
            encoder_resolution_m: -1e-9,
            ..Sensing::ideal()
        })
        .contains("encoder_resolution_m"));
        assert!(bad(Sensing {
            position_noise_m: f64::NAN,
            ..Sensing::ideal()
        })
        .contains("position_noise_m"));
        assert!(bad(Sensing {
            velocity: VelocityEstimate::Filtered { cutoff_hz: 0.0 },
            ..Sensing::ideal()
        })
        .contains("velocity_cutoff_hz"));
        let bad = |a: Actuation| Actuator::new(a).unwrap_err().to_string();
        assert!(bad(Actuation {
            u_max_n: 0.0,
            ..Actuation::ideal()
        })
        .contains("u_max_n"));
        assert!(bad(Actuation {
            force_resolution_n: f64::INFINITY,
            ..Actuation::ideal()
        })
        .contains("force_resolution_n"));
        assert!(bad(Actuation {
            delay_samples: 5000,
            ..Actuation::ideal()
        })
        .contains("delay_samples"));
    }
}
