//! A servo actuator: a DC motor behind a gearbox, driven by the servo's own firmware position loop
//! from a supply voltage, holding a load, against friction whose level grows with the torque the
//! gearbox transmits. One allocation-free [`Servo::step`] advances it by a sample; the simulation crate
//! replays whole logs with it, and a host (MuJoCo) can call the same friction ([`Servo::friction`]).
//!
//! The model is BAM's (Duclusaud, Passault, Padois & Ly, *Extended Friction Models for the Physics
//! Simulation of Servo Actuators*, ICRA 2025), written as one family whose special cases are BAM's six
//! models (M1 Coulomb–viscous … M6 with a quadratic load term: `docs/actuators.md`):
//!
//! * **Firmware** (voltage control): duty `d = kp · e_gain · (q_goal − q)`, then the firmware's current
//!   limit as a window on the duty, `(k_t ω ± R I_max) / V_in`, then the duty limit `±d_max`.
//! * **Motor**: `τ_m = (k_t / R) (d V_in − k_t ω)` while the torque is enabled, else 0.
//! * **Load**: `τ_e = −c_g sin(q + q_offset) + τ_ext` (a pendulum: `c_g = (m + m_arm/2) g l`).
//! * **Friction budget**: `F_max = F_C + F_S s + |k_e τ_e − k_m τ_m| + |k_eS τ_e − k_mS τ_m| s + s q_2 + b|ω|`
//!   with `s = exp(−|ω/ω_S|^α)` and the quadratic term `q_2` of M6; the friction is the torque that
//!   would stop the joint within the step, `τ_stop = J ω / h + τ_m + τ_e`, clipped to `±F_max`: the
//!   implicit (time-stepping) treatment of a set-valued Coulomb law, so the joint sticks exactly
//!   when the budget holds it, without an event.
//! * **Integration**: semi-implicit Euler (`ω += a h; q += ω h`, MuJoCo's Euler), or BAM's own update
//!   (`q += ω h + a h²/2` with the new ω, kept to reproduce BAM's published scores).

use crate::error::ParamError;
use crate::math::{exp, powf, sgn as sign0, sin};
use crate::parameter::Parameter;

/// The identified parameters of a servo, in [`Servo::from_values`]'s order: **the one place their
/// units are held**.
pub const SERVO_PARAMETERS: [Parameter; 15] = [
    Parameter::scalar(
        "kt",
        "N*m/A",
        "torque constant k_t (= back-EMF constant, V*s/rad), at the output",
    ),
    Parameter::scalar("resistance", "ohm", "winding resistance R"),
    Parameter::scalar(
        "armature",
        "kg*m^2",
        "the motor's and gearbox's inertia at the output J_a",
    ),
    Parameter::scalar(
        "q_offset",
        "rad",
        "the bench's angle offset (load angle = q + q_offset)",
    ),
    Parameter::scalar("coulomb", "N*m", "Coulomb level F_C"),
    Parameter::scalar("stribeck", "N*m", "Stribeck excess F_S at rest"),
    Parameter::scalar("stribeck_speed", "rad/s", "Stribeck speed omega_S"),
    Parameter::scalar("stribeck_exponent", "1", "Stribeck exponent alpha"),
    Parameter::scalar("viscous", "N*m*s/rad", "viscous coefficient b"),
    Parameter::scalar("load_motor", "1", "load-dependent level per N*m of motor torque k_m"),
    Parameter::scalar(
        "load_external",
        "1",
        "load-dependent level per N*m of external torque k_e",
    ),
    Parameter::scalar(
        "load_motor_stribeck",
        "1",
        "Stribeck load-dependent level per N*m of motor torque k_mS",
    ),
    Parameter::scalar(
        "load_external_stribeck",
        "1",
        "Stribeck load-dependent level per N*m of external torque k_eS",
    ),
    Parameter::scalar(
        "quad_motor",
        "1/(N*m)",
        "quadratic level per (N*m)^2 of motor torque (M6)",
    ),
    Parameter::scalar(
        "quad_external",
        "1/(N*m)",
        "quadratic level per (N*m)^2 of external torque (M6)",
    ),
];

/// How a step moves the position once the acceleration is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integration {
    /// `ω += a h; q += ω h` (semi-implicit Euler: MuJoCo's Euler integrator).
    SemiImplicit,
    /// `ω += a h; q += ω h + a h²/2` with the new ω (BAM 1.0.2's `Simulator.step`).
    Bam,
}

/// The firmware's constants of a servo family (BAM measured them; `docs/actuators.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Firmware {
    /// Duty per unit of the firmware gain per radian of error.
    pub error_gain: f64,
    /// The duty's limit, in (0, 1].
    pub max_duty: f64,
    /// The firmware's current limit (A) (`f64::INFINITY`: none).
    pub max_current_a: f64,
}

impl Firmware {
    pub fn new(error_gain: f64, max_duty: f64, max_current_a: f64) -> Result<Self, ParamError> {
        if !(error_gain > 0.0) || !error_gain.is_finite() {
            return Err(ParamError::new("error_gain", error_gain, "must be finite and > 0"));
        }
        if !(max_duty > 0.0 && max_duty <= 1.0) {
            return Err(ParamError::new("max_duty", max_duty, "must be in (0, 1]"));
        }
        if !(max_current_a > 0.0) {
            return Err(ParamError::new(
                "max_current",
                max_current_a,
                "must be > 0 (inf: no limit)",
            ));
        }
        Ok(Self {
            error_gain,
            max_duty,
            max_current_a,
        })
    }
}

/// What the servo holds: the load's inertia at the output and its gravity torque's amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    pub inertia_kg_m2: f64,
    /// `c_g` (N·m): the gravity torque is `−c_g sin(q + q_offset)` (0: no gravity).
    pub gravity_nm: f64,
}

/// Standard gravity (m/s²) (BAM's pendulum uses it).
pub const STANDARD_GRAVITY: f64 = 9.80665;

impl Load {
    /// BAM's pendulum: a point `mass` at `length` on an arm of `arm_mass` (a uniform rod).
    pub fn pendulum(mass_kg: f64, length_m: f64, arm_mass_kg: f64) -> Result<Self, ParamError> {
        for (field, v) in [("mass", mass_kg), ("length", length_m), ("arm_mass", arm_mass_kg)] {
            if !(v >= 0.0) || !v.is_finite() {
                return Err(ParamError::new(field, v, "must be finite and >= 0"));
            }
        }
        Ok(Self {
            inertia_kg_m2: (mass_kg + arm_mass_kg / 3.0) * length_m * length_m,
            gravity_nm: (mass_kg + arm_mass_kg / 2.0) * STANDARD_GRAVITY * length_m,
        })
    }
}

/// The servo's state: the output's angle and speed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ServoState {
    pub q_rad: f64,
    pub omega_rad_s: f64,
}

/// One sample's inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoInput {
    pub goal_rad: f64,
    /// The firmware's gain (the register's value).
    pub kp: f64,
    pub vin_v: f64,
    pub torque_enable: bool,
    /// An external torque (N·m) beside the load's gravity.
    pub external_nm: f64,
}

/// What a step computed (for a recording or a host that applies the torques itself).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ServoTorques {
    pub duty: f64,
    pub motor_nm: f64,
    pub external_nm: f64,
    pub friction_nm: f64,
}

/// A servo's identified parameters (the [`SERVO_PARAMETERS`], checked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    values: [f64; 15],
}

/// The limit BAM puts on the speed of its simulation (rad/s).
const MAX_SPEED_RAD_S: f64 = 100.0;

impl Servo {
    /// From the values in [`SERVO_PARAMETERS`]'s order: finite; `kt`, `resistance`, `stribeck_speed`,
    /// `stribeck_exponent` > 0; the others but `q_offset` ≥ 0.
    pub fn from_values(values: [f64; 15]) -> Result<Self, ParamError> {
        for (i, (p, &v)) in SERVO_PARAMETERS.iter().zip(values.iter()).enumerate() {
            if !v.is_finite() {
                return Err(ParamError::new(p.name, v, "must be finite"));
            }
            let positive = matches!(i, 0 | 1 | 6 | 7);
            if positive && !(v > 0.0) {
                return Err(ParamError::new(p.name, v, "must be > 0"));
            }
            if !positive && i != 3 && !(v >= 0.0) {
                return Err(ParamError::new(p.name, v, "must be >= 0"));
            }
        }
        Ok(Self { values })
    }

    pub fn values(&self) -> &[f64; 15] {
        &self.values
    }

    #[inline]
    fn v(&self, i: usize) -> f64 {
        self.values[i]
    }

    /// The duty the firmware applies at angle `q` and speed `ω` (before the torque enable).
    #[inline]
    pub fn duty(&self, fw: &Firmware, goal_rad: f64, kp: f64, vin_v: f64, q: f64, omega: f64) -> f64 {
        let mut d = (goal_rad - q) * kp * fw.error_gain;
        if fw.max_current_a.is_finite() {
            let centre = self.v(0) * omega / vin_v;
            let span = self.v(1) * fw.max_current_a / vin_v;
            d = d.max(centre - span).min(centre + span);
        }
        d.max(-fw.max_duty).min(fw.max_duty)
    }

    /// The motor's torque at duty `d`, supply `V_in` and speed `ω`.
    #[inline]
    pub fn motor_torque(&self, duty: f64, vin_v: f64, omega: f64) -> f64 {
        let (kt, r) = (self.v(0), self.v(1));
        kt / r * (duty * vin_v - kt * omega)
    }

    /// The friction budget `F_max` (the module docs) at speed `ω` with motor torque `τ_m` and
    /// external torque `τ_e`.
    #[inline]
    pub fn budget(&self, motor_nm: f64, external_nm: f64, omega: f64) -> f64 {
        let v = &self.values;
        let s = exp(-powf((omega / v[6]).abs(), v[7]));
        let mut level = v[4] + v[5] * s;
        level += (v[10] * external_nm - v[9] * motor_nm).abs();
        level += (v[12] * external_nm - v[11] * motor_nm).abs() * s;
        if v[13] != 0.0 || v[14] != 0.0 {
            // BAM's M6: where motor and load pull against each other, the larger's square
            if sign0(external_nm) != sign0(motor_nm) {
                let (e, m) = (external_nm.abs(), motor_nm.abs());
                let q2 = if e < m {
                    v[14] * e * e
                } else if e > m {
                    v[13] * m * m
                } else {
                    0.0
                };
                level += s * q2;
            }
        }
        level + v[8] * omega.abs()
    }

    /// The friction torque over a step `h` from speed `ω` with net torque `τ` and inertia `J`: the
    /// stopping torque clipped to the budget (the module docs).
    #[inline]
    pub fn friction(&self, budget: f64, net_nm: f64, omega: f64, inertia: f64, h: f64) -> f64 {
        let stop = inertia / h * omega + net_nm;
        -sign0(stop) * stop.abs().min(budget)
    }

    /// The total inertia at the output with `load`.
    #[inline]
    pub fn inertia(&self, load: &Load) -> f64 {
        load.inertia_kg_m2 + self.v(2)
    }

    /// The step's torques at state `s` under `u` with the external torque `external_nm` (the load's
    /// and any other) and the total inertia `inertia`: the firmware's duty, the motor's torque and the
    /// friction over a step `h` (what a host that integrates the joint itself applies: MuJoCo).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn torques_with(
        &self,
        fw: &Firmware,
        s: &ServoState,
        u: &ServoInput,
        external_nm: f64,
        inertia: f64,
        h: f64,
    ) -> ServoTorques {
        self.torques_beside(fw, s, u, external_nm, 0.0, inertia, h)
    }

    /// [`Servo::torques_with`] beside a further torque `beside_nm` on the joint (a dynamic friction
    /// model's, from its states): it enters the stopping torque the budget is clipped against, not the
    /// load-dependent level (which grows with the torques the gearbox transmits, the motor's and the
    /// load's).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn torques_beside(
        &self,
        fw: &Firmware,
        s: &ServoState,
        u: &ServoInput,
        external_nm: f64,
        beside_nm: f64,
        inertia: f64,
        h: f64,
    ) -> ServoTorques {
        let omega = s.omega_rad_s;
        let duty = self.duty(fw, u.goal_rad, u.kp, u.vin_v, s.q_rad, omega);
        let motor = if u.torque_enable {
            self.motor_torque(duty, u.vin_v, omega)
        } else {
            0.0
        };
        let net = motor + external_nm + beside_nm;
        let friction = self.friction(self.budget(motor, external_nm, omega), net, omega, inertia, h);
        ServoTorques {
            duty,
            motor_nm: motor,
            external_nm,
            friction_nm: friction,
        }
    }

    /// The load's torque at `s` with `u`'s external torque: gravity and the rest.
    #[inline]
    pub fn load_torque(&self, load: &Load, s: &ServoState, u: &ServoInput) -> f64 {
        -load.gravity_nm * sin(s.q_rad + self.v(3)) + u.external_nm
    }

    /// Moves `s` by `h` under the acceleration `a` (`integration`'s update; the speed within BAM's limit).
    #[inline]
    pub fn integrate(integration: Integration, s: &mut ServoState, a: f64, h: f64) {
        s.omega_rad_s = (s.omega_rad_s + a * h).clamp(-MAX_SPEED_RAD_S, MAX_SPEED_RAD_S);
        s.q_rad += match integration {
            Integration::SemiImplicit => s.omega_rad_s * h,
            Integration::Bam => s.omega_rad_s * h + 0.5 * a * h * h,
        };
    }

    /// Advances `s` by `h` (s) under `u` (the firmware's control computed from `s`, held over the
    /// step); returns the step's torques.
    #[inline]
    pub fn step(
        &self,
        fw: &Firmware,
        load: &Load,
        integration: Integration,
        s: &mut ServoState,
        u: &ServoInput,
        h: f64,
    ) -> ServoTorques {
        let external = self.load_torque(load, s, u);
        let inertia = self.inertia(load);
        let t = self.torques_with(fw, s, u, external, inertia, h);
        Self::integrate(
            integration,
            s,
            (t.motor_nm + t.external_nm + t.friction_nm) / inertia,
            h,
        );
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn servo() -> Servo {
        let mut v = [0.0; 15];
        v[0] = 0.38;
        v[1] = 3.4;
        v[2] = 0.0019;
        v[4] = 0.01;
        v[6] = 1.0;
        v[7] = 1.0;
        v[8] = 0.004;
        Servo::from_values(v).unwrap()
    }

    #[test]
    fn a_held_joint_sticks_exactly() {
        let s = servo();
        let fw = Firmware::new(0.0029, 1.0, f64::INFINITY).unwrap();
        let load = Load::pendulum(0.0, 0.1, 0.0).unwrap();
        let mut st = ServoState::default();
        let u = ServoInput {
            goal_rad: 0.0,
            kp: 100.0,
            vin_v: 7.4,
            torque_enable: false,
            external_nm: 0.009,
        };
        for _ in 0..100 {
            s.step(&fw, &load, Integration::SemiImplicit, &mut st, &u, 0.005);
        }
        assert_eq!(st, ServoState::default());
        // above the budget it slides, against the friction
        let u = ServoInput { external_nm: 0.02, ..u };
        let t = s.step(&fw, &load, Integration::SemiImplicit, &mut st, &u, 0.005);
        assert!((t.friction_nm + 0.01).abs() < 1e-15 && st.omega_rad_s > 0.0);
    }

    #[test]
    fn the_current_limit_bounds_the_duty() {
        let s = servo();
        let fw = Firmware::new(0.0029, 1.0, 1.75).unwrap();
        let d = s.duty(&fw, 1.0, 800.0, 7.4, 0.0, 0.0);
        assert!((d - 3.4 * 1.75 / 7.4).abs() < 1e-15);
        assert_eq!(s.duty(&fw, 10.0, 800.0, 7.4, 0.0, 30.0), 1.0);
    }

    #[test]
    fn bad_values_are_named() {
        let mut v = *servo().values();
        v[1] = -1.0;
        assert_eq!(Servo::from_values(v).unwrap_err().field, "resistance");
        v[1] = 1.0;
        v[9] = f64::NAN;
        assert_eq!(Servo::from_values(v).unwrap_err().field, "load_motor");
        assert_eq!(Firmware::new(1.0, 1.5, 1.0).unwrap_err().field, "max_duty");
    }
}
