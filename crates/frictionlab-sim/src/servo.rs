//! Replaying a servo's log: the core's [`Servo::step`] run from the log's first state under its
//! recorded goal positions, torque enables and supply voltage, on the log's own clock (a resampled log's
//! fixed step or a recorded log's irregular one), the firmware's control recomputed from the simulated
//! state `substeps` times an interval (BAM recomputes it once a sample).

use frictionlab_core::error::Num;
use frictionlab_core::friction::FrictionModel;
use frictionlab_core::servo::{Firmware, Integration, Load, Servo, ServoInput, ServoState};

use crate::error::{check_times, SimError};

/// One log's inputs to a replay.
#[derive(Debug, Clone, Copy)]
pub struct ServoLogInputs<'a> {
    /// The entries' timestamps (s), strictly increasing.
    pub t_s: &'a [f64],
    pub goal_rad: &'a [f64],
    pub torque_enable: &'a [bool],
    /// The supply voltage at each entry (V) (> 0).
    pub vin_v: &'a [f64],
    /// An external torque at each entry (N·m) beside the load's gravity, held over the interval (empty:
    /// none).
    pub external_nm: &'a [f64],
    pub kp: f64,
    /// The first state (the log's first position and speed).
    pub q0_rad: f64,
    pub omega0_rad_s: f64,
}

/// How a replay steps.
#[derive(Debug, Clone, Copy)]
pub struct ReplayOptions {
    pub integration: Integration,
    /// Steps (and firmware updates) per interval between entries (≥ 1).
    pub substeps: u32,
}

/// Replays `log` into `q_out` / `omega_out` (one value per entry: the simulated state at the entry's
/// time, before its step, as BAM records it). A state that stops being finite is an error naming when.
pub fn replay_servo_into(
    servo: &Servo,
    fw: &Firmware,
    load: &Load,
    opts: ReplayOptions,
    log: &ServoLogInputs<'_>,
    q_out: &mut [f64],
    omega_out: &mut [f64],
) -> Result<(), SimError> {
    check_log(servo, load, opts, log, q_out, omega_out)?;
    run(log, opts, q_out, omega_out, |s, u, h| {
        servo.step(fw, load, opts.integration, s, u, h);
    })
}

/// The checks every replay makes of its inputs.
fn check_log(
    servo: &Servo,
    load: &Load,
    opts: ReplayOptions,
    log: &ServoLogInputs<'_>,
    q_out: &[f64],
    omega_out: &[f64],
) -> Result<(), SimError> {
    let n = log.t_s.len();
    for (field, len) in [
        ("goal_position", log.goal_rad.len()),
        ("torque_enable", log.torque_enable.len()),
        ("vin", log.vin_v.len()),
        ("q_out", q_out.len()),
        ("omega_out", omega_out.len()),
    ] {
        if len != n {
            return Err(SimError::input(field, format!("{len} values for {n} timestamps")));
        }
    }
    if !log.external_nm.is_empty() && log.external_nm.len() != n {
        return Err(SimError::input(
            "external_torque",
            format!("{} values for {n} timestamps (or none)", log.external_nm.len()),
        ));
    }
    if let Some(i) = log.external_nm.iter().position(|v| !v.is_finite()) {
        return Err(SimError::input(
            format!("external_torque[{i}]"),
            format!("{}; it must be finite", Num(log.external_nm[i])),
        ));
    }
    check_times("timestamp", log.t_s)?;
    if opts.substeps == 0 {
        return Err(SimError::input("substeps", "0; it must be >= 1"));
    }
    if !(log.kp > 0.0) || !log.kp.is_finite() {
        return Err(SimError::input(
            "kp",
            format!("{}; it must be finite and > 0", Num(log.kp)),
        ));
    }
    for (field, v) in [("position[0]", log.q0_rad), ("speed[0]", log.omega0_rad_s)] {
        if !v.is_finite() {
            return Err(SimError::input(field, format!("{}; it must be finite", Num(v))));
        }
    }
    if let Some(i) = log.vin_v.iter().position(|v| !(*v > 0.0) || !v.is_finite()) {
        return Err(SimError::input(
            format!("vin[{i}]"),
            format!("{} V; the supply voltage must be finite and > 0", Num(log.vin_v[i])),
        ));
    }
    if let Some(i) = log.goal_rad.iter().position(|v| !v.is_finite()) {
        return Err(SimError::input(
            format!("goal_position[{i}]"),
            format!("{}; it must be finite", Num(log.goal_rad[i])),
        ));
    }
    let inertia = servo.inertia(load);
    if !(inertia > 0.0) || !inertia.is_finite() {
        return Err(SimError::input(
            "inertia",
            format!(
                "{} kg*m^2 (the load's {} and the armature {}); the total must be finite and > 0",
                Num(inertia),
                Num(load.inertia_kg_m2),
                Num(servo.values()[2])
            ),
        ));
    }
    Ok(())
}

/// The replay's loop: `step(state, input, h)` `substeps` times an interval, the states recorded.
fn run(
    log: &ServoLogInputs<'_>,
    opts: ReplayOptions,
    q_out: &mut [f64],
    omega_out: &mut [f64],
    mut step: impl FnMut(&mut ServoState, &ServoInput, f64),
) -> Result<(), SimError> {
    let n = log.t_s.len();
    let mut s = ServoState {
        q_rad: log.q0_rad,
        omega_rad_s: log.omega0_rad_s,
    };
    let m = opts.substeps as f64;
    for i in 0..n {
        q_out[i] = s.q_rad;
        omega_out[i] = s.omega_rad_s;
        if i + 1 == n {
            break;
        }
        let h = (log.t_s[i + 1] - log.t_s[i]) / m;
        let u = ServoInput {
            goal_rad: log.goal_rad[i],
            kp: log.kp,
            vin_v: log.vin_v[i],
            torque_enable: log.torque_enable[i],
            external_nm: log.external_nm.get(i).copied().unwrap_or(0.0),
        };
        for _ in 0..opts.substeps {
            step(&mut s, &u, h);
        }
        if !s.q_rad.is_finite() || !s.omega_rad_s.is_finite() {
            return Err(SimError::NonFinite {
                t_s: log.t_s[i + 1],
                last_good_t_s: log.t_s[i],
                what: "the servo's angle or speed".into(),
            });
        }
    }
    Ok(())
}

/// A dynamic friction model beside the servo's own friction: its states, and the step the explicit
/// coupling holds to.
pub struct ModelFriction<'a, F: FrictionModel> {
    pub model: &'a F,
    /// The model's states at the log's start (`None`: zeros, every element in its rest mode).
    pub initial_states: Option<&'a [f64]>,
    /// The largest `|λ| h` of a numerical sub-step (the elasto-plastic blend; the models with a closed
    /// form at constant velocity ignore it).
    pub max_rate_times_step: f64,
}

/// The presliding stiffness `k` (N·m/rad) and damping `c` (N·m·s/rad) of `model` from rest, probed
/// at a speed far below any presliding range over `h` and `2h`: `F(t) ≈ (c + k t) ε`.
pub fn presliding_stiffness_and_damping<F: FrictionModel>(model: &F, h: f64) -> (f64, f64) {
    const EPS: f64 = 1e-9;
    let probe = |dt: f64| {
        let mut z = vec![0.0; model.states()];
        let mut modes = vec![model.rest_mode(); model.modes()];
        model.advance_at_constant_velocity(EPS, dt, &mut z, &mut modes, |_, _| {});
        model.friction(EPS, &z)
    };
    let (f1, f2) = (probe(h), probe(2.0 * h));
    let k = ((f2 - f1) / (EPS * h)).max(0.0);
    (k, (f1 / EPS - k * h).max(0.0))
}

/// The longest step at which the explicit coupling of a joint of inertia `j` with a friction of
/// stiffness `k` and damping `c` keeps a margin of 2 within semi-implicit Euler's stability limit
/// (`k h²/J + 2 c h/J < 4`): `k h² + 2 c h ≤ 2 J`.
pub fn longest_coupled_step(k: f64, c: f64, j: f64) -> f64 {
    if k > 0.0 {
        (-c + (c * c + 2.0 * k * j).sqrt()) / k
    } else if c > 0.0 {
        j / c
    } else {
        f64::INFINITY
    }
}

/// [`replay_servo_into`] with a registry model's friction beside the servo's own (its budget: the
/// load-dependent level, and whatever Coulomb, Stribeck and viscous levels the servo's values keep).
///
/// Each sub-step applies the model's torque `−F(ω, z)` from its states at the sub-step's start
/// (explicit coupling), clips the budget against the stopping torque with it, moves the joint, and
/// then advances the model's states under the joint's motion over the sub-step (constant velocity: the
/// prescribed-motion update, exact for the models with a closed form). The explicit coupling is stable
/// while `k h² + 2 c h ≤ 2 J` (`longest_coupled_step`, with the model's presliding stiffness and
/// damping): a log whose intervals over `substeps` are longer is refused with the substeps it needs. A
/// model whose force is the applied force's (the static model) has no states to couple: it is the
/// servo's own budget, and refused here.
#[allow(clippy::too_many_arguments)]
pub fn replay_servo_with_model_into<F: FrictionModel>(
    servo: &Servo,
    fw: &Firmware,
    load: &Load,
    opts: ReplayOptions,
    friction: &ModelFriction<'_, F>,
    log: &ServoLogInputs<'_>,
    q_out: &mut [f64],
    omega_out: &mut [f64],
) -> Result<(), SimError> {
    check_log(servo, load, opts, log, q_out, omega_out)?;
    let model = friction.model;
    if F::USES_FORCE || model.states() == 0 {
        return Err(SimError::input(
            "friction",
            "a model without states (the static model): the servo's own values (coulomb, stribeck, viscous) are that model; a model beside them has states (GMS, LuGre, Dahl, Maxwell-slip, elasto-plastic)",
        ));
    }
    crate::error::check_rate_step(friction.max_rate_times_step)?;
    let mut z = crate::motion::initial_states_of(model, friction.initial_states)?;
    let mut modes = vec![model.rest_mode(); model.modes()];
    let inertia = servo.inertia(load);
    let longest_interval = log.t_s.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let h_max = longest_interval / opts.substeps as f64;
    let (k, c) = presliding_stiffness_and_damping(model, h_max);
    let h_stable = longest_coupled_step(k, c, inertia);
    if h_max > h_stable {
        let needed = (longest_interval / h_stable).ceil();
        return Err(SimError::input(
            "substeps",
            format!(
                "{}: the friction model's presliding stiffness {} N*m/rad and damping {} N*m*s/rad with the inertia {} kg*m^2 hold the explicit coupling stable to steps of {} s; the log's longest interval {} s needs substeps >= {needed}",
                opts.substeps,
                Num(k),
                Num(c),
                Num(inertia),
                Num(h_stable),
                Num(longest_interval)
            ),
        ));
    }
    run(log, opts, q_out, omega_out, |s, u, h| {
        let beside = -model.friction(s.omega_rad_s, &z);
        let external = servo.load_torque(load, s, u);
        let t = servo.torques_beside(fw, s, u, external, beside, inertia, h);
        let q0 = s.q_rad;
        Servo::integrate(
            opts.integration,
            s,
            (t.motor_nm + external + beside + t.friction_nm) / inertia,
            h,
        );
        let v = (s.q_rad - q0) / h;
        // a state that stops being finite makes the next step's speed so: the loop reports when
        model.advance_at_constant_velocity_bounded(v, h, friction.max_rate_times_step, &mut z, &mut modes, |_, _| {});
    })
}

/// The mean absolute difference of `simulated` and `logged` (BAM's score of a replay).
pub fn mean_absolute_error(simulated: &[f64], logged: &[f64]) -> f64 {
    let n = simulated.len().min(logged.len());
    simulated.iter().zip(logged).map(|(a, b)| (a - b).abs()).sum::<f64>() / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use frictionlab_core::friction::LuGre;
    use frictionlab_core::stribeck::ExponentialStribeck;

    /// A servo with no friction of its own (its budget zero): the registry model is all there is.
    fn bare_servo() -> (Servo, Firmware) {
        let mut v = [0.0; 15];
        v[0] = 0.4; // kt
        v[1] = 4.0; // resistance
        v[2] = 0.002; // armature
        v[6] = 1.0;
        v[7] = 1.0;
        (
            Servo::from_values(v).unwrap(),
            Firmware::new(0.0029, 1.0, f64::INFINITY).unwrap(),
        )
    }

    fn lugre(sigma0: f64) -> LuGre<ExponentialStribeck> {
        LuGre::new(
            sigma0,
            0.5,
            0.01,
            ExponentialStribeck::new(0.05, 0.08, 0.5, 2.0).unwrap(),
        )
        .unwrap()
    }

    struct Log {
        t: Vec<f64>,
        goal: Vec<f64>,
        enable: Vec<bool>,
        vin: Vec<f64>,
        external: Vec<f64>,
    }

    impl Log {
        fn new(n: usize, dt: f64, enable: bool, external: f64) -> Self {
            let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
            let goal = t.iter().map(|t| 0.8 * (2.0 * t).sin()).collect();
            Self {
                t,
                goal,
                enable: vec![enable; n],
                vin: vec![7.4; n],
                external: vec![external; n],
            }
        }

        fn inputs(&self) -> ServoLogInputs<'_> {
            ServoLogInputs {
                t_s: &self.t,
                goal_rad: &self.goal,
                torque_enable: &self.enable,
                vin_v: &self.vin,
                external_nm: &self.external,
                kp: 400.0,
                q0_rad: 0.0,
                omega0_rad_s: 0.0,
            }
        }
    }

    fn replay(model: &LuGre<ExponentialStribeck>, log: &Log, load: &Load, substeps: u32) -> Result<Vec<f64>, SimError> {
        let (servo, fw) = bare_servo();
        let n = log.t.len();
        let (mut q, mut w) = (vec![0.0; n], vec![0.0; n]);
        let friction = ModelFriction {
            model,
            initial_states: None,
            max_rate_times_step: 0.1,
        };
        let opts = ReplayOptions {
            integration: Integration::SemiImplicit,
            substeps,
        };
        replay_servo_with_model_into(&servo, &fw, load, opts, &friction, &log.inputs(), &mut q, &mut w)?;
        Ok(w.into_iter().chain(q).collect())
    }

    #[test]
    fn a_limp_joint_under_a_constant_torque_slides_at_the_models_steady_speed() {
        // torque off, no gravity: J dω/dt = τ − F(ω, z); LuGre's steady state is g(ω) + σ₂ω
        let model = lugre(50.0);
        let load = Load {
            inertia_kg_m2: 0.01,
            gravity_nm: 0.0,
        };
        let steady = |w: f64| 0.05 + 0.03 * (-(w / 0.5f64).powi(2)).exp() + 0.01 * w;
        // below the static level 0.08 it sticks ...
        let out = replay(&model, &Log::new(2001, 0.005, false, 0.075), &load, 10).unwrap();
        assert!(out[2000].abs() < 1e-9, "ω = {}", out[2000]);
        // ... above it, it slides at the speed where the steady friction is the torque
        let out = replay(&model, &Log::new(4001, 0.005, false, 0.09), &load, 10).unwrap();
        let omega_end = out[4000];
        assert!(
            (steady(omega_end) - 0.09).abs() < 1e-6,
            "ω = {omega_end}, F = {}",
            steady(omega_end)
        );
    }

    #[test]
    fn the_split_step_converges_at_first_order() {
        let model = lugre(50.0);
        let load = Load::pendulum(0.3, 0.1, 0.0).unwrap();
        let log = Log::new(601, 0.005, true, 0.0);
        let reference = replay(&model, &log, &load, 256).unwrap();
        let err = |m| {
            let r = replay(&model, &log, &load, m).unwrap();
            r.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
        };
        let (e8, e16, e32) = (err(8), err(16), err(32));
        assert!(e8 > 0.0 && e16 < 0.7 * e8 && e32 < 0.7 * e16, "{e8} {e16} {e32}");
    }

    #[test]
    fn a_stiff_model_asks_for_the_substeps_it_needs() {
        let model = lugre(1e5);
        let load = Load::pendulum(0.3, 0.1, 0.0).unwrap();
        let log = Log::new(201, 0.005, true, 0.0);
        let e = replay(&model, &log, &load, 1).unwrap_err().to_string();
        assert!(e.contains("substeps") && e.contains("needs substeps >="), "{e}");
        let needed: u32 = e.rsplit(">= ").next().unwrap().trim().parse().unwrap();
        assert!(replay(&model, &log, &load, needed)
            .unwrap()
            .iter()
            .all(|x| x.is_finite()));
        assert!(replay(&model, &log, &load, needed - 1).is_err());
    }

    #[test]
    fn the_probe_finds_the_bristles_stiffness_and_damping() {
        // c = σ₁ + σ₂
        let (k, c) = presliding_stiffness_and_damping(&lugre(1234.0), 1e-3);
        assert!((k - 1234.0).abs() < 1e-3 * 1234.0 && (c - 0.51).abs() < 1e-2, "{k} {c}");
    }
}
