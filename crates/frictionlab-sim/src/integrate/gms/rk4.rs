use super::*;

/// One classical RK4 step of size `h` from `(t, y0)` into `out`, modes frozen, with `k[0]` already
/// holding `ẏ(t, y0)`: block by block.
#[inline]
pub(super) fn rk4_from_k1(
    plant: &Plant,
    (coef, inv_s): (&[[f64; 4]], InverseS<'_>),
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    t: f64,
    h: f64,
    y0: &[f64],
    out: &mut [f64],
    [k1, k2, k3, k4, tmp]: [&mut Vec<f64>; 5],
) {
    let (k1, rest) = (&k1[..], [&mut k2[..], &mut k3[..], &mut k4[..], &mut tmp[..]]);
    super::super::rk4_after_k1(
        |uc, y, dy| plant.rhs_frozen(coef, inv_s, uc, y, dy),
        u,
        t,
        h,
        y0,
        out,
        k1,
        rest,
    );
}

/// The start of a step with frozen modes: `ẏ` there, and the modes reduced where they can be.
///
/// **The reduction.** With the modes frozen, block i's rate is `Ḟ_i = A_i v + β_i − μ_i F_i/s(v)`
/// ([`Gms::freeze`](frictionlab_core::friction::Gms::freeze): sticking `A_i = k_i`, slipping
/// `β_i = C_i B_i`, `μ_i = C_i E_i`). When every slipping block has the same μ (always so with the
/// paper's law, whose μ is C; with Al-Bender's when the slipping α_i are equal), the sums
/// `G = Σ_slip F_i` and `Q = Σ_stick F_i` obey a closed system of their own,
/// `Ġ = Σβ_i − μ G/s(v)`, `Q̇ = (Σ_stick k_i) v`, `m v̇ = u − G − Q − f_v v`, `ẋ = v`,
/// and RK4 commutes with that linear map: stepping the four scalars gives the x, v and force sum
/// that stepping the N blocks gives, to round-off. The blocks then follow from the four stages:
/// a sticking block gains `k_i Δ` with `Δ = h/6 (v_1 + 2v_2 + 2v_3 + v_4)`, and a slipping one,
/// whose stages are linear in `(F_i, β_i)`, ends at `F_i + (φ−1) F_i + ψ β_i` with the same φ, ψ
/// for every block. The chain from one stage to the next no longer runs through N blocks.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct StepStart {
    /// whether the step is taken reduced (else block by block, from `k1` in the integrator)
    pub(super) reduced: bool,
    /// v̇ at the start
    pub(super) accel: f64,
    pub(super) mu: f64,
    pub(super) beta: f64,
    pub(super) stiffness: f64,
    /// the reduced state `[x, v, G, Q]` and its rate at the start
    pub(super) r0: [f64; 4],
    pub(super) k1: [f64; 4],
    /// 1/s at the start (0 if no block slips)
    pub(super) q1: f64,
}

impl StepStart {
    /// `k1` receives `ẏ` block by block when the modes cannot be reduced (or `reduce` is false).
    #[inline]
    pub(super) fn new(
        plant: &Plant,
        coef: &[[f64; 4]],
        inv_s: InverseS<'_>,
        u: f64,
        y: &[f64],
        k1: &mut [f64],
        reduce: bool,
    ) -> Self {
        let (mut mu, mut beta, mut stiffness, mut g, mut q) = (f64::NAN, 0.0, 0.0, 0.0, 0.0);
        let mut reduced = reduce;
        for (&f, &[a, b, c, e]) in y[2..].iter().zip(coef) {
            if a != 0.0 {
                stiffness += a;
                q += f;
            } else {
                let m = c * e;
                reduced &= mu.is_nan() || m == mu;
                mu = m;
                beta += c * b;
                g += f;
            }
        }
        if !reduced {
            plant.rhs_frozen(coef, inv_s, u, y, k1);
            return Self {
                accel: k1[1],
                ..Self::default()
            };
        }
        let mu = if mu.is_nan() { 0.0 } else { mu };
        let r0 = [y[0], y[1], g, q];
        let q1 = plant.friction().reciprocal_s(y[1], inv_s);
        let mut out = Self {
            reduced: true,
            accel: 0.0,
            mu,
            beta,
            stiffness,
            r0,
            k1: [0.0; 4],
            q1,
        };
        out.k1 = out.rate(plant, u, q1, &r0);
        out.accel = out.k1[1];
        out
    }

    /// The reduced right-hand side at `r = [x, v, G, Q]`, with 1/s(v) = `q`.
    #[inline(always)]
    pub(super) fn rate(&self, plant: &Plant, u: f64, q: f64, r: &[f64; 4]) -> [f64; 4] {
        let friction = plant.friction().friction_of_sum(r[1], r[2] + r[3]);
        [
            r[1],
            plant.acceleration(u, friction),
            self.beta - self.mu * q * r[2],
            self.stiffness * r[1],
        ]
    }
}

/// What a reduced RK4 step gives: the four sums at its end, and what each block's force gains.
#[derive(Debug, Clone, Copy)]
pub(super) struct ReducedStep {
    /// `[x, v, G, Q]` at the step's end
    pub(super) end: [f64; 4],
    /// the step in x: a sticking block's force gains `k_i Δ`
    pub(super) delta: f64,
    /// a slipping block's force goes from F to `F + (φ−1) F + ψ β_i`
    pub(super) phi_m1: f64,
    pub(super) psi: f64,
}

/// The reduced RK4 step of size `h` from `start` (which must be reduced) at time `t`.
///
/// The stages are written out, with one association chosen for speed: the stage velocity is
/// `(v₀ + cκ p) − cκ G`, where `p = u − Q − f_v v` is the force on the mass but the slipping blocks'
/// and κ = 1/m, rather than `v₀ + c κ (u − (G + Q + f_v v))`. G depends on the previous stage's
/// 1/s, which is the longest chain from one stage to the next (a series or an evaluation of s);
/// p does not, so its part is ready early and G meets one multiply and one subtraction instead of
/// three additions and two multiplies. (The same association for G itself gains nothing on the
/// clock and loses accuracy: `G₀ + cβ` and `c μ q G` nearly cancel in a steady slip.) It rounds
/// differently from the block-by-block step; `reduced_steps_agree_with_block_by_block` bounds that.
#[inline(always)]
pub(super) fn reduced_rk4(
    plant: &Plant,
    inv_s: InverseS<'_>,
    start: &StepStart,
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    t: f64,
    h: f64,
) -> ReducedStep {
    let g = plant.friction();
    let (kap, fv) = (plant.inv_mass(), g.viscous_n_s_per_m());
    let (mu, beta, stiffness) = (start.mu, start.beta, start.stiffness);
    let [x0, v0, g0, q0] = start.r0;
    let (hh, th) = (0.5 * h, t + 0.5 * h);
    // stage 1 is the step's start: v̇ = a1, μ/s = m1
    let (a1, m1) = (start.k1[1], mu * start.q1);
    // stage 2 (c = h/2)
    let x2 = x0 + hh * v0;
    let v2 = v0 + hh * a1;
    let g2 = g0 + hh * (beta - m1 * g0);
    let p2 = u(th, x2, v2) - (q0 + (hh * stiffness) * v0) - fv * v2;
    let m2 = mu * g.reciprocal_s(v2, inv_s);
    // stage 3 (c = h/2)
    let x3 = x0 + hh * v2;
    let v3 = (v0 + (hh * kap) * p2) - (hh * kap) * g2;
    let g3 = g0 + hh * (beta - m2 * g2);
    let p3 = u(th, x3, v3) - (q0 + (hh * stiffness) * v2) - fv * v3;
    let m3 = mu * g.reciprocal_s(v3, inv_s);
    // stage 4 (c = h)
    let x4 = x0 + h * v3;
    let v4 = (v0 + (h * kap) * p3) - (h * kap) * g3;
    let g4 = g0 + h * (beta - m3 * g3);
    let p4 = u(t + h, x4, v4) - (q0 + (h * stiffness) * v3) - fv * v4;
    let m4 = mu * g.reciprocal_s(v4, inv_s);
    // the weights 1, 2, 2, 1: x from the stage velocities, v from the stage accelerations κ(p − G)
    let h6 = h / 6.0;
    // Δ, the step in x, is also what every sticking block's force gains per unit stiffness
    let delta = h6 * (v0 + 2.0 * (v2 + v3) + v4);
    let (a2, a3) = (kap * p2 - kap * g2, kap * p3 - kap * g3);
    let v_end = (v0 + h6 * (a1 + 2.0 * (a2 + a3) + kap * p4)) - (h6 * kap) * g4;
    // φ − 1 and ψ for the slipping blocks, from the stages of F' = β − m F started at (F, β) =
    // (1, 0) and (0, 1)
    let s1 = -m1;
    let s2 = -m2 * (1.0 + hh * s1);
    let s3 = -m3 * (1.0 + hh * s2);
    let s4 = -m4 * (1.0 + h * s3);
    let phi_m1 = h6 * (s1 + 2.0 * (s2 + s3) + s4);
    let b2 = 1.0 - m2 * hh;
    let b3 = 1.0 - m3 * (hh * b2);
    let b4 = 1.0 - m4 * (h * b3);
    let psi = h6 * (1.0 + 2.0 * (b2 + b3) + b4);
    // the sums as the blocks would add up: G + (φ−1) G + ψ Σβ_i, and Q + (Σk_i) Δ
    let end = [
        x0 + delta,
        v_end,
        g0 + (phi_m1 * g0 + psi * beta),
        q0 + stiffness * delta,
    ];
    ReducedStep {
        end,
        delta,
        phi_m1,
        psi,
    }
}

/// One RK4 step of size `h` from `(t, y0)` into `out`, modes frozen, from the step's start: reduced
/// when it could be ([`StepStart`]), else block by block from `k[0]` (which then holds `ẏ(t, y0)`).
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn rk4_from_start(
    plant: &Plant,
    (coef, inv_s): (&[[f64; 4]], InverseS<'_>),
    start: &StepStart,
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    t: f64,
    h: f64,
    y0: &[f64],
    out: &mut [f64],
    k: [&mut Vec<f64>; 5],
) {
    if !start.reduced {
        return rk4_from_k1(plant, (coef, inv_s), u, t, h, y0, out, k);
    }
    let step = reduced_rk4(plant, inv_s, start, u, t, h);
    out[0] = step.end[0];
    out[1] = step.end[1];
    compose_blocks(&mut out[2..], &y0[2..], coef, step.delta, step.phi_m1, step.psi);
}

/// The block forces after reduced steps from `f0` (one step, or a run of them): a sticking block
/// (rate coefficients `[k_i, 0, 0, 0]`, [`Gms::freeze`](frictionlab_core::friction::Gms::freeze))
/// gains `k_i d`, a slipping one goes to `F⁰ + (φ−1) F⁰ + ψ β_i` with `β_i = C_i B_i`.
#[inline(always)]
pub(super) fn compose_blocks(out: &mut [f64], f0: &[f64], coef: &[[f64; 4]], d: f64, phi_m1: f64, psi: f64) {
    for ((o, &f), &[a, b, c, _]) in out.iter_mut().zip(f0).zip(coef) {
        *o = if a != 0.0 {
            f + a * d
        } else {
            f + (phi_m1 * f + psi * (c * b))
        };
    }
}
