//! PD (eq. 49) and PID (eq. 50): `u = k_P e + k_I ∫e dt + k_D ė`, `e = x_d − x`; or with the
//! derivative on the measurement, `u = k_P e + k_I ∫e dt − k_D v̂` (no kick from a reference's
//! velocity: the loop of many drives, and of the EMPS benchmark's stage).

use super::{Controller, Measurement, Setpoint};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters};
use crate::math::Real;

/// PID gains; `k_I = 0` is the PD controller. The integral is accumulated by the backward
/// (implicit) Euler rule `I_k = I_{k−1} + e_k·dt`. Optional anti-windup clamps `|k_I I|`.
///
/// ```
/// use frictionlab_core::control::{Controller, Measurement, Pid, Setpoint};
/// let pd = Pid::paper_pd();
/// let mut s = pd.initial_state();
/// let m = Measurement { t_s: 0.0, x_m: 0.0, v_m_per_s: 0.0 };
/// let r = Setpoint { x_m: 1e-5, v_m_per_s: 0.0, a_m_per_s2: 0.0 };
/// let mut terms = [0.0; 3];
/// assert!((pd.step(&mut s, &m, &r, 1e-4, &mut terms) - 0.4).abs() < 1e-12); // 4e4 · 1e-5
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    kp: f64,
    ki: f64,
    kd: f64,
    integral_limit_n: Option<f64>,
    derivative_on_measurement: bool,
}

/// The integral of the error [m·s].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidState {
    pub integral_m_s: f64,
}

impl Pid {
    /// Validates: all finite and ≥ 0; `integral_limit_n > 0` when given.
    pub fn new(kp: f64, ki: f64, kd: f64, integral_limit_n: Option<f64>) -> Result<Self, ParamError> {
        check::non_negative("kp", kp)?;
        check::non_negative("ki", ki)?;
        check::non_negative("kd", kd)?;
        if let Some(l) = integral_limit_n {
            check::positive("integral_limit_n", l)?;
        }
        Ok(Self {
            kp,
            ki,
            kd,
            integral_limit_n,
            derivative_on_measurement: false,
        })
    }
    /// The same gains with the derivative on the measurement: `−k_D v̂` for `k_D ė`.
    pub fn with_derivative_on_measurement(self) -> Self {
        Self {
            derivative_on_measurement: true,
            ..self
        }
    }
    /// `(k_P, k_I, k_D, the integral's limit, whether the derivative is on the measurement)`.
    pub fn parts(&self) -> (f64, f64, f64, Option<f64>, bool) {
        (
            self.kp,
            self.ki,
            self.kd,
            self.integral_limit_n,
            self.derivative_on_measurement,
        )
    }
    /// Eq. (49): k_P = 4e4, k_D = 200.
    pub fn paper_pd() -> Self {
        Self {
            kp: 4e4,
            ki: 0.0,
            kd: 200.0,
            integral_limit_n: None,
            derivative_on_measurement: false,
        }
    }
    /// Eq. (50): k_P = 4e4, k_I = 4e5, k_D = 200, no anti-windup.
    pub fn paper_pid() -> Self {
        Self {
            kp: 4e4,
            ki: 4e5,
            kd: 200.0,
            integral_limit_n: None,
            derivative_on_measurement: false,
        }
    }
}

impl Controller for Pid {
    type State = PidState;
    fn initial_state(&self) -> PidState {
        PidState::default()
    }
    fn term_names(&self) -> &'static [&'static str] {
        &["p", "i", "d"]
    }
    #[inline]
    fn step(&self, s: &mut PidState, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
        let sample = [m.x_m, m.v_m_per_s, r.x_m, r.v_m_per_s];
        self.law::<f64>().step(&mut s.integral_m_s, sample, dt, terms)
    }
}

/// The PID's law in the float type `T`, what [`Pid`] (in `f64`) and its single-precision twin
/// `PidF32` both run: `u = k_P e + k_I ∫e + k_D ė`, the integral clamped to `±integral_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PidLaw<T> {
    kp: T,
    ki: T,
    kd: T,
    /// `integral_limit_n / ki`, where `limited`
    integral_max: T,
    limited: bool,
    on_measurement: bool,
}

impl Pid {
    /// The law in `T`, its gains converted (and the integral's bound formed in `f64`) once.
    #[inline(always)]
    pub(crate) fn law<T: Real>(&self) -> PidLaw<T> {
        let (integral_max, limited) = match self.integral_limit_n {
            Some(lim) if self.ki > 0.0 => (T::of(lim / self.ki), true),
            _ => (T::INFINITY, false),
        };
        PidLaw {
            kp: T::of(self.kp),
            ki: T::of(self.ki),
            kd: T::of(self.kd),
            integral_max,
            limited,
            on_measurement: self.derivative_on_measurement,
        }
    }
}

impl<T: Real> PidLaw<T> {
    /// One sample on `[x, v, x_ref, v_ref]`: the force, its three terms into `terms`.
    #[inline(always)]
    pub(crate) fn step(&self, integral: &mut T, [x, v, x_ref, v_ref]: [T; 4], dt: T, terms: &mut [T]) -> T {
        let e = x_ref - x;
        let de = if self.on_measurement { -v } else { v_ref - v };
        *integral += e * dt;
        if self.limited {
            *integral = integral.clamp(-self.integral_max, self.integral_max);
        }
        let (p, i, d) = (self.kp * e, self.ki * *integral, self.kd * de);
        terms[0] = p;
        terms[1] = i;
        terms[2] = d;
        p + i + d
    }
}

impl Parameters for Pid {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("kp", "N/m", "k_P, the proportional gain"),
        Parameter::scalar("ki", "N/(m s)", "k_I, the integral gain (0: PD)").optional(),
        Parameter::scalar("kd", "N s/m", "k_D, the derivative gain"),
        Parameter::scalar("integral_limit_n", "N", "the clamp on |k_I I| (absent: none)").optional(),
        Parameter::choice(
            "derivative",
            "what the derivative term differentiates: the error (k_D ė) or the measurement (−k_D v̂)",
            &["error", "measurement"],
        ),
    ];
}

impl<P: ParameterSource> FromParameters<P> for Pid {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        let ki = src.scalar(&ps[1])?.unwrap_or(0.0);
        let pid = Pid::new(
            src.need_scalar(&ps[0])?,
            ki,
            src.need_scalar(&ps[2])?,
            src.scalar(&ps[3])?,
        )?;
        Ok(match src.choice(&ps[4])? {
            Some(1) => pid.with_derivative_on_measurement(),
            _ => pid,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derivative_on_the_measurement_ignores_the_reference_velocity() {
        let c = Pid::new(4e4, 0.0, 200.0, None)
            .unwrap()
            .with_derivative_on_measurement();
        let m = Measurement {
            t_s: 0.0,
            x_m: 1e-6,
            v_m_per_s: -1e-3,
        };
        let r = Setpoint {
            x_m: 3e-6,
            v_m_per_s: 0.5,
            a_m_per_s2: 0.0,
        };
        let mut t = [0.0; 3];
        let u = c.step(&mut c.initial_state(), &m, &r, 1e-4, &mut t);
        assert_eq!(t[2], 200.0 * 1e-3);
        assert!((u - (0.08 + 0.2)).abs() < 1e-14);
    }

    #[test]
    fn pid_by_hand_with_and_without_anti_windup() {
        let c = Pid::new(4e4, 4e5, 200.0, None).unwrap();
        let mut s = c.initial_state();
        let m = Measurement {
            t_s: 0.0,
            x_m: 1e-6,
            v_m_per_s: -1e-3,
        };
        let r = Setpoint {
            x_m: 3e-6,
            v_m_per_s: 0.0,
            a_m_per_s2: 0.0,
        };
        let mut t = [0.0; 3];
        let u1 = c.step(&mut s, &m, &r, 1e-4, &mut t);
        assert!((t[0] - 4e4 * 2e-6).abs() < 1e-15);
        assert!((t[1] - 4e5 * 2e-10).abs() < 1e-15);
        assert!((t[2] - 200.0 * 1e-3).abs() < 1e-15);
        assert!((u1 - (0.08 + 8e-5 + 0.2)).abs() < 1e-14);
        c.step(&mut s, &m, &r, 1e-4, &mut t);
        assert!((s.integral_m_s - 4e-10).abs() < 1e-24);
        let aw = Pid::new(4e4, 4e5, 200.0, Some(1e-5)).unwrap();
        let mut s = aw.initial_state();
        for _ in 0..100 {
            aw.step(&mut s, &m, &r, 1e-4, &mut t);
        }
        assert!((t[1] - 1e-5).abs() < 1e-18, "the integral term is clamped at the limit");
        assert_eq!(Pid::new(-1.0, 0.0, 0.0, None).unwrap_err().field, "kp");
        assert_eq!(Pid::new(1.0, f64::NAN, 0.0, None).unwrap_err().field, "ki");
        assert_eq!(
            Pid::new(1.0, 0.0, 0.0, Some(0.0)).unwrap_err().field,
            "integral_limit_n"
        );
    }
}
