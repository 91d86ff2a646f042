use super::linalg::{spd_inverse, symmetric_eigen};
use super::*;
use crate::control::{Controller, Measurement, Setpoint};

fn params() -> AdaptiveGmsParams {
    let mut gamma_slip = [[0.0; MAX_ORDER]; MAX_ORDER];
    for (j, row) in gamma_slip.iter_mut().enumerate().take(2) {
        row[j] = 10.0 * (j + 1) as f64;
    }
    let mut k0 = [0.0; MAX_BLOCKS];
    k0[0] = 2e4;
    k0[1] = 1e4;
    let mut b0 = [0.0; MAX_ORDER];
    b0[0] = 0.4;
    b0[1] = -20.0;
    AdaptiveGmsParams {
        blocks: 2,
        order: 2,
        kappa: 200.0,
        eta_delta: 2000.0,
        robust_a: 10.0,
        robust_b: 1.0,
        robust_gain_max: 1e3,
        robust_slope_ratio: f64::INFINITY,
        gamma_m: 5.0,
        sigma_m: 0.1,
        gamma_delta: 3.0,
        sigma_delta: 0.5,
        sigma_theta: 1e-3,
        gamma_theta_stick: 1e6,
        gamma_theta_slip: gamma_slip,
        speed_interval_m_per_s: (0.0, 5e-3),
        stick_regressor: StickRegressor::DisplacementSinceStick,
        mass_range_kg: (1e-3, f64::INFINITY),
        delta_max_n: f64::INFINITY,
        stiffness_max_n_per_m: f64::INFINITY,
        theta_slip_radius: f64::INFINITY,
        u_max_n: f64::INFINITY,
        initial_mass_kg: 0.9,
        initial_delta_n: 0.01,
        initial_stiffness_n_per_m: k0,
        initial_beta: b0,
        velocity_filter_rad_per_s: 0.0,
    }
}

/// A NaN or an infinity in any estimate the laws use is caught; the unused tail is not read.
#[test]
fn state_is_finite_catches_each_estimate() {
    let c = AdaptiveGms::new(params()).unwrap();
    let s0 = c.initial_state();
    assert!(c.state_is_finite(&s0));
    let mut tail = s0;
    tail.psi[MAX_BLOCKS - 1][MAX_ORDER - 1] = f64::NAN;
    assert!(c.state_is_finite(&tail));
    let spoil: [fn(&mut AdaptiveGmsState, f64); 6] = [
        |s, v| s.mass_kg = v,
        |s, v| s.delta_n = v,
        |s, v| s.stiffness_n_per_m[1] = v,
        |s, v| s.psi[1][1] = v,
        |s, v| s.deflection_m[0] = v,
        |s, v| s.stick_offset_n[1] = v,
    ];
    for (k, f) in spoil.iter().enumerate() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut s = s0;
            f(&mut s, bad);
            assert!(!c.state_is_finite(&s), "field {k} = {bad}");
        }
        let mut s = s0;
        f(&mut s, f64::MAX);
        assert!(c.state_is_finite(&s), "field {k} = MAX is finite");
    }
    // finite estimates whose sum overflows: the check goes value by value, and finds them finite
    let mut s = s0;
    for f in &spoil {
        f(&mut s, f64::MAX);
    }
    assert!(c.state_is_finite(&s), "every field at MAX");
    s.deflection_m[1] = f64::NAN;
    assert!(!c.state_is_finite(&s), "and a NaN among them");
}

#[test]
fn first_step_by_hand() {
    let c = AdaptiveGms::new(params()).unwrap();
    let mut s = c.initial_state();
    assert!((c.theta_slip(&s)[0][0] - 0.2).abs() < 1e-15); // β̂_1(0)/N
    let m = Measurement {
        t_s: 0.5,
        x_m: 1e-6,
        v_m_per_s: 1e-3,
    };
    let r = Setpoint {
        x_m: 3e-6,
        v_m_per_s: 2e-3,
        a_m_per_s2: 0.05,
    };
    let mut terms = [0.0; 4];
    let dt = 1e-4;
    let u = c.step(&mut s, &m, &r, dt, &mut terms);
    // every block sticks with zero deflection (the first sample has no displacement yet)
    let (e1, de1): (f64, f64) = (2e-6, 1e-3);
    let e2 = de1 + 200.0 * e1;
    let lam = 0.01 * 2000.0 * (10.5 * e2).tanh();
    let want = 0.9 * 0.05 + 200.0 * e2 + e1 + 0.9 * 200.0 * de1 + 0.0 + lam;
    assert!((u - want).abs() < 1e-13, "{u} vs {want}");
    assert_eq!(terms[2], 0.0);
    assert!((terms[3] - lam).abs() < 1e-15);
    // laws (29)–(31), forward Euler
    let m_want = 0.9 + dt * 5.0 * ((0.05 + 200.0 * de1) * e2 - 0.1 * 0.9);
    assert!((s.mass_kg - m_want).abs() < 1e-15);
    let d_want = 0.01 + dt * 3.0 * (e2.abs() - 0.5 * 0.01);
    assert!((s.delta_n - d_want).abs() < 1e-15);
    // sticking: slip parameters only leak, θ̂ += −dt Γ σ θ̂ (Γ diagonal here)
    assert!((c.theta_slip(&s)[0][1] - (-10.0 - dt * 20.0 * 1e-3 * -10.0)).abs() < 1e-12);
    // k̂ with zero deflection only leaks
    assert!((s.stiffness_n_per_m[0] - (2e4 - dt * 1e6 * 1e-3 * 2e4)).abs() < 1e-9);
}

#[test]
fn estimator_breaks_away_on_its_own_threshold_and_resticks_at_reversal() {
    let mut p = params();
    p.gamma_theta_stick = 1e-30;
    p.gamma_theta_slip[0][0] = 1e-30;
    p.gamma_theta_slip[1][1] = 1e-30;
    p.gamma_m = 1e-30;
    p.gamma_delta = 1e-30;
    p.sigma_theta = 0.0;
    let c = AdaptiveGms::new(p).unwrap();
    let mut s = c.initial_state();
    let mut terms = [0.0; 4];
    let r = Setpoint::default();
    let v = 1e-3;
    // threshold of each block: θ_1 + θ_2 |v| = 0.2 − 10·1e-3 = 0.19 N; block 0 (k̂ = 2e4) needs 9.5 µm
    let mut x = 0.0;
    let mut broke_at = None;
    for k in 0..200 {
        let m = Measurement {
            t_s: k as f64 * 1e-4,
            x_m: x,
            v_m_per_s: v,
        };
        c.step(&mut s, &m, &r, 1e-4, &mut terms);
        if broke_at.is_none() && s.slip_direction[0] == 1 {
            broke_at = Some(x);
        }
        x += v * 1e-4;
    }
    let xb = broke_at.unwrap();
    assert!(xb > 0.19 / 2e4 && xb < 0.19 / 2e4 + 2e-7, "breakaway at {xb}");
    assert_eq!(s.slip_direction[1], 1, "block 1 (needs 19 µm) broke away too by 20 µm");
    let f0 = s.block_force_n[0];
    assert!((f0 - 0.19).abs() < 1e-12, "slipping: F̂ = threshold");
    // reversal: re-stick with the force kept, then unload as a spring
    let m = Measurement {
        t_s: 0.1,
        x_m: x - 1e-7,
        v_m_per_s: -v,
    };
    c.step(&mut s, &m, &r, 1e-4, &mut terms);
    assert_eq!(s.slip_direction[0], 0);
    assert_eq!(s.stick_offset_n[0], f0, "re-sticks with the force it had");
    assert!(s.deflection_m[0].abs() < 1e-18);
    assert!((s.block_force_n[0] - f0).abs() < 1e-12, "continuous at the re-stick");
}

/// The whitened Γ of the Python front for n = 4 on Ω = [1.7e-5, 5.3e-3] m/s, γ = 1e3:
/// `γ D G⁻¹ D` with G the Gram matrix of (w/v_ref)^j on 2001 points (eigenvalues ~1e4 … 1.3e20).
fn whitened_gamma() -> [[f64; MAX_ORDER]; MAX_ORDER] {
    let (lo, vref) = (1.7e-5, 5.3e-3);
    let mut gram = [[0.0; MAX_ORDER]; MAX_ORDER];
    for k in 0..2001 {
        let w = lo / vref + (1.0 - lo / vref) * k as f64 / 2000.0;
        for (j, row) in gram.iter_mut().enumerate().take(4) {
            for (l, g) in row.iter_mut().enumerate().take(4) {
                *g += w.powi((j + l) as i32) / 2001.0;
            }
        }
    }
    let inv = spd_inverse(&gram, 4).unwrap();
    let mut g = [[0.0; MAX_ORDER]; MAX_ORDER];
    for j in 0..4 {
        for l in 0..4 {
            g[j][l] = 1e3 * inv[j][l] / vref.powi((j + l) as i32);
        }
    }
    for j in 0..4 {
        for l in 0..j {
            let m = 0.5 * (g[j][l] + g[l][j]);
            g[j][l] = m;
            g[l][j] = m;
        }
    }
    g
}

/// `params` with n = 4, the whitened (full) Γ_slip and the paper's Ω.
fn full_gamma_params() -> AdaptiveGmsParams {
    let mut p = params();
    p.order = 4;
    p.gamma_theta_slip = whitened_gamma();
    p.speed_interval_m_per_s = (1.7e-5, 5.3e-3);
    p
}

#[test]
fn eigen_decomposition_reconstructs_a_graded_matrix() {
    let g = whitened_gamma();
    let (q, lam) = symmetric_eigen(&g, 4);
    for i in 0..4 {
        for j in 0..4 {
            let qtq: f64 = (0..4).map(|k| q[k][i] * q[k][j]).sum();
            assert!(
                (qtq - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14,
                "QᵀQ[{i}][{j}] = {qtq}"
            );
            let back: f64 = (0..4).map(|l| q[i][l] * lam[l] * q[j][l]).sum();
            let scale = (g[i][i] * g[j][j]).sqrt();
            assert!(
                (back - g[i][j]).abs() < 1e-13 * scale,
                "QΛQᵀ[{i}][{j}] = {back} vs {}",
                g[i][j]
            );
        }
    }
    assert!(lam[..4].iter().all(|&l| l > 0.0));
}

#[test]
fn slip_law_in_the_eigenbasis_is_the_law_as_written() {
    // θ̂_i(k+1) = θ̂_i + dt Γ (ω_i e₂ − σ θ̂_i) with a full Γ, for a slipping and a sticking block
    let mut p = full_gamma_params();
    p.sigma_theta = 1e-3 / 1.3e20;
    p.initial_beta[..4].copy_from_slice(&[0.9, -500.0, 1.3e5, -1.2e7]);
    let c = AdaptiveGms::new(p).unwrap();
    let mut s = c.initial_state();
    s.slip_direction[0] = 1; // block 0 slipping forwards, block 1 sticking
    let before = c.theta_slip(&s);
    let (v, dt) = (2e-3, 1e-4);
    let m = Measurement {
        t_s: 1.0,
        x_m: 0.0,
        v_m_per_s: v,
    };
    let r = Setpoint {
        x_m: 1e-7,
        v_m_per_s: 2.1e-3,
        a_m_per_s2: 0.0,
    };
    c.step(&mut s, &m, &r, dt, &mut [0.0; 4]);
    let e2 = (2.1e-3 - v) + 200.0 * 1e-7;
    let after = c.theta_slip(&s);
    for (i, sign) in [(0usize, 1.0), (1, 0.0)] {
        for j in 0..4 {
            let g: f64 = (0..4)
                .map(|l| p.gamma_theta_slip[j][l] * (sign * v.powi(l as i32) * e2 - p.sigma_theta * before[i][l]))
                .sum();
            let want = before[i][j] + dt * g;
            assert!(
                (after[i][j] - want).abs() < 1e-12 * want.abs().max(1.0),
                "block {i}, θ_{j}: {} vs {want}",
                after[i][j]
            );
        }
    }
}

/// The compensator of `full_gamma_params`, with a different θ̂ in each of its two blocks.
fn full_gamma_with_two_thetas() -> (AdaptiveGms, AdaptiveGmsState, [[f64; 4]; 2]) {
    let c = AdaptiveGms::new(full_gamma_params()).unwrap();
    let mut s = c.initial_state();
    let thetas = [[0.5, -300.0, 1.1e5, -1.0e7], [0.4, -150.0, 0.2e5, -0.3e7]];
    for (i, th) in thetas.iter().enumerate() {
        c.set_theta_slip(&mut s, i, th);
    }
    (c, s, thetas)
}

#[test]
fn betas_are_the_block_sums_of_theta() {
    let (c, s, thetas) = full_gamma_with_two_thetas();
    let betas = c.betas(&s);
    for j in 0..4 {
        let want = thetas[0][j] + thetas[1][j];
        assert!(
            (betas[j] - want).abs() < 1e-12 * want.abs(),
            "β_{j}: {} vs {want}",
            betas[j]
        );
        assert_eq!(c.beta(&s, j), betas[j]);
    }
    assert!(betas[4..].iter().all(|&b| b == 0.0));
}

#[test]
#[allow(clippy::type_complexity)]
fn rejects_bad_gains() {
    let ok = params();
    let cases: [(&str, fn(&mut AdaptiveGmsParams)); 17] = [
        ("eta_delta", |p| p.eta_delta = 1.0),
        ("mass_range_kg.lo", |p| p.mass_range_kg = (0.0, 2.0)),
        ("mass_range_kg.hi", |p| p.mass_range_kg = (0.5, 0.5)),
        ("mass_range_kg.hi", |p| p.mass_range_kg = (0.5, f64::NAN)),
        ("initial_mass_kg", |p| p.mass_range_kg = (1.0, 2.0)),
        ("delta_max_n", |p| p.delta_max_n = 0.0),
        ("initial_delta_n", |p| p.delta_max_n = 1e-3),
        ("initial_stiffness_n_per_m", |p| p.stiffness_max_n_per_m = 1.5e4),
        ("initial_beta", |p| p.theta_slip_radius = 1e-3),
        ("kappa", |p| p.kappa = f64::NAN),
        ("gamma_m", |p| p.gamma_m = -1.0),
        ("blocks", |p| p.blocks = 0),
        ("order", |p| p.order = 0),
        ("speed_interval_m_per_s.hi", |p| p.speed_interval_m_per_s = (1e-3, 1e-3)),
        ("gamma_theta_slip", |p| p.gamma_theta_slip[0][1] = 5.0),
        ("gamma_theta_slip", |p| p.gamma_theta_slip[1][1] = -1.0),
        ("sigma_delta", |p| p.sigma_delta = -1.0),
    ];
    for (field, f) in cases {
        let mut p = ok;
        f(&mut p);
        assert_eq!(AdaptiveGms::new(p).unwrap_err().field, field);
    }
}

/// The robust gain is capped so that κ(1 + m̂) + Δ̂ η_Δ g stays at ρ m̂ / T_s (the sampled loop's
/// velocity-feedback limit), and is g(t) itself below the cap or with ρ infinite.
#[test]
fn robust_gain_is_capped_by_the_sampled_loops_slope_limit() {
    let mut p = params();
    p.robust_slope_ratio = 0.5;
    p.robust_gain_max = 1e4;
    p.robust_a = 1e4;
    let c = AdaptiveGms::new(p).unwrap();
    let mut s = c.initial_state();
    let ts = 1e-4;
    s.delta_n = 1e-3; // Δ̂ η_Δ g = 2e4 uncapped, over the budget 0.5/1e-4 − 200·(1 + 1) = 4600
    let g = c.robust_gain_at(0.0, &s, ts);
    let slope = p.kappa * (1.0 + s.mass_kg) + s.delta_n * p.eta_delta * g;
    assert!((slope - 0.5 * s.mass_kg / ts).abs() < 1e-9 * slope, "{slope}");
    // an m̂ drifted above the mass the compensator was given does not loosen the cap
    s.mass_kg = 1.5;
    let g_drifted = c.robust_gain_at(0.0, &s, ts);
    let slope = p.kappa * (1.0 + s.mass_kg) + s.delta_n * p.eta_delta * g_drifted;
    assert!((slope - 0.5 * p.initial_mass_kg / ts).abs() < 1e-9 * slope, "{slope}");
    s.mass_kg = 1.0;
    s.delta_n = 1e-5; // 200, under the budget: g(t) as it is
    assert_eq!(c.robust_gain_at(0.0, &s, ts), 1e4);
    p.robust_slope_ratio = f64::INFINITY;
    s.delta_n = 1e-3;
    assert_eq!(AdaptiveGms::new(p).unwrap().robust_gain_at(0.0, &s, ts), 1e4);
    p.robust_slope_ratio = 0.0;
    assert_eq!(AdaptiveGms::new(p).unwrap_err().field, "robust_slope_ratio");
}

/// Driven by a persistent error far beyond any the loop would see, every estimate stops at the
/// boundary of its known set, and each block's slip parameters at the Γ_slip⁻¹ radius; with the set
/// unbounded the same drive carries them far past it.
#[test]
fn projection_keeps_every_estimate_in_its_known_set() {
    let mut p = AdaptiveGmsParams::paper();
    p.robust_slope_ratio = f64::INFINITY;
    let run = |p: AdaptiveGmsParams| {
        let c = AdaptiveGms::new(p).unwrap();
        let mut s = c.initial_state();
        let mut terms = [0.0; 4];
        let dt = 1e-4;
        for k in 0..200_000 {
            // the reference runs ahead at 1 mm/s, accelerating, while the measured motion creeps at a
            // tenth of that: e₂ stays large and positive, the blocks stick, then slip
            let t = k as f64 * dt;
            let m = Measurement {
                t_s: t,
                x_m: 1e-4 * t,
                v_m_per_s: 1e-4,
            };
            let r = Setpoint {
                x_m: 1e-3 * t + 1e-4,
                v_m_per_s: 1e-3,
                a_m_per_s2: 1.0,
            };
            c.step(&mut s, &m, &r, dt, &mut terms);
        }
        let theta = c.theta_slip(&s);
        // θᵀΓ⁻¹θ, independently of the eigenbasis: solve Γ y = θ
        let inv = spd_inverse(&p.gamma_theta_slip, p.order).unwrap();
        let norm = (0..p.blocks)
            .map(|i| {
                let th = &theta[i][..p.order];
                (0..p.order)
                    .map(|j| (0..p.order).map(|l| th[j] * inv[j][l] * th[l]).sum::<f64>())
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0f64, f64::max);
        (s, norm)
    };
    let (s, norm) = run(p);
    assert_eq!(s.mass_kg, p.mass_range_kg.1, "m̂ at the top of its range");
    assert_eq!(s.delta_n, p.delta_max_n, "Δ̂ at its bound");
    assert!(
        norm <= p.theta_slip_radius * (1.0 + 1e-12),
        "{norm} vs {}",
        p.theta_slip_radius
    );
    assert!(norm >= p.theta_slip_radius * (1.0 - 1e-9), "on the boundary: {norm}");
    assert!(s.stiffness_n_per_m[..4]
        .iter()
        .all(|&k| (0.0..=p.stiffness_max_n_per_m).contains(&k)));
    let c = AdaptiveGms::new(p).unwrap();
    assert!(c.check_estimates(&s).is_ok());

    let mut free = p;
    free.mass_range_kg = (1e-6, f64::INFINITY);
    free.delta_max_n = f64::INFINITY;
    free.stiffness_max_n_per_m = f64::INFINITY;
    free.theta_slip_radius = f64::INFINITY;
    let (s_free, norm_free) = run(free);
    assert!(s_free.mass_kg > 2.0 * p.mass_range_kg.1, "{}", s_free.mass_kg);
    assert!(s_free.delta_n > 2.0 * p.delta_max_n, "{}", s_free.delta_n);
    assert!(norm_free > 2.0 * p.theta_slip_radius, "{norm_free}");
    let e = c.check_estimates(&s_free).unwrap_err();
    assert_eq!(e.field, "mass_kg");
}

/// The paper's design: the radius is slip_force_max_n/√γ_slip, and with the whitened Γ_slip that
/// is the block's RMS slip force over Ω: a constant slip force of F per block has norm F/√γ.
#[test]
fn the_slip_radius_is_an_rms_force_over_omega() {
    let d = AdaptiveGmsDesign::paper();
    let p = d.params().unwrap();
    assert!((p.theta_slip_radius - d.slip_force_max_n / d.gamma_slip.sqrt()).abs() < 1e-15);
    let inv = spd_inverse(&p.gamma_theta_slip, p.order).unwrap();
    // θ = [F, 0, 0, 0]: the polynomial is F everywhere on Ω, RMS F; θᵀΓ⁻¹θ = F² (Γ⁻¹)₀₀
    let f = 0.3;
    let norm = (f * inv[0][0] * f).sqrt();
    let rms = f / d.gamma_slip.sqrt();
    assert!((norm - rms).abs() < 1e-3 * rms, "{norm} vs {rms}");
}

/// While the command exceeds the actuator's limit the laws pause: the estimates are those of the
/// sample before, bit for bit, and the command itself is the unpaused law's.
#[test]
fn the_laws_pause_while_the_command_saturates() {
    let mut p = params();
    let free = AdaptiveGms::new(p).unwrap();
    p.u_max_n = 0.05;
    let limited = AdaptiveGms::new(p).unwrap();
    let (mut a, mut b) = (free.initial_state(), limited.initial_state());
    let mut terms = [0.0; 4];
    let r = Setpoint {
        x_m: 3e-6,
        v_m_per_s: 2e-3,
        a_m_per_s2: 0.05,
    };
    let mut paused = 0;
    for k in 0..50 {
        let m = Measurement {
            t_s: 1e-4 * k as f64,
            x_m: 1e-6 + 1e-8 * k as f64,
            v_m_per_s: 1e-3,
        };
        let before = b;
        let ua = free.step(&mut a, &m, &r, 1e-4, &mut terms);
        let ub = limited.step(&mut b, &m, &r, 1e-4, &mut terms);
        assert_eq!(
            ua.to_bits(),
            ub.to_bits(),
            "sample {k}: the same command while the estimates agree"
        );
        if ub.abs() > 0.05 {
            paused += 1;
            assert_eq!(b.mass_kg, before.mass_kg);
            assert_eq!(b.delta_n, before.delta_n);
            assert_eq!(b.stiffness_n_per_m, before.stiffness_n_per_m);
            assert_eq!(limited.theta_slip(&b), limited.theta_slip(&before));
            // the free law went on learning; put it back so the next sample compares like with like
            a = b;
        } else {
            assert_eq!(a, b);
        }
    }
    assert!(paused > 10, "the drive saturates most samples here: {paused}");
}

/// `step_deferred`, with `finish_step` now and then (or never: the next step applies what is
/// pending), is `step`: the same force and terms at every sample and, once finished, the same
/// state, bit for bit, in f64 and f32, through reversals (re-sticks, breakaways) and the
/// saturation pause.
#[test]
fn a_deferred_step_is_a_step() {
    let mut p = AdaptiveGmsParams::paper();
    p.u_max_n = 0.3;
    let w = std::f64::consts::PI * 2.0;
    let sample = |k: usize| {
        let t = k as f64 * 1e-4;
        let m = Measurement {
            t_s: t,
            x_m: 1e-3 * crate::math::sin(w * t),
            v_m_per_s: 1e-3 * w * crate::math::sin(w * t + 0.5 * std::f64::consts::PI),
        };
        let r = Setpoint {
            x_m: m.x_m + 2e-6 * crate::math::sin(37.0 * t),
            v_m_per_s: m.v_m_per_s,
            a_m_per_s2: 0.0,
        };
        (m, r)
    };
    fn run<C: Controller>(c: &C, sample: &dyn Fn(usize) -> (Measurement, Setpoint)) -> usize
    where
        C::State: PartialEq + core::fmt::Debug,
    {
        let (mut a, mut b) = (c.initial_state(), c.initial_state());
        let (mut ta, mut tb) = ([0.0; 4], [0.0; 4]);
        let mut paused = 0;
        for k in 0..20_000 {
            let (m, r) = sample(k);
            let ua = c.step(&mut a, &m, &r, 1e-4, &mut ta);
            let ub = c.step_deferred(&mut b, &m, &r, 1e-4, &mut tb);
            assert_eq!(ua.to_bits(), ub.to_bits(), "sample {k}");
            assert_eq!(ta.map(f64::to_bits), tb.map(f64::to_bits), "sample {k}");
            paused += usize::from(ua.abs() > 0.3);
            if k % 7 == 0 {
                c.finish_step(&mut b);
                assert_eq!(a, b, "sample {k}");
            }
        }
        paused
    }
    let paused = run(&AdaptiveGms::new(p).unwrap(), &sample);
    assert!(paused > 10, "the pause is tested ({paused} samples)");
    run(&AdaptiveGmsF32::new(p).unwrap(), &sample);
}
