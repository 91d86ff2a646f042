"""The elasto-plastic model against an independent solution written here from its paper.

Dupont, Hayward, Armstrong & Altpeter, "Single state elastoplastic friction models", IEEE TAC 47(5),
2002: ``dz/dt = v (1 - alpha(z, v) sigma0 z sgn(v) / g(v))``, ``F = sigma0 z + sigma1 dz/dt + sigma2 v``,
alpha = 0 for sgn(v) z <= z_ba, 1 for sgn(v) z >= z_max = g(v)/sigma0, and the sine blend
``1/2 sin(pi (a - (z_max + z_ba)/2) / (z_max - z_ba)) + 1/2`` between (a = sgn(v) z).

Nothing here calls frictionlab's integration: the reference solves each smooth piece with scipy's
DOP853 at rtol 1e-13 and locates the blend's edges and the reversals as events. The 1995 LuGre
curve, sigma0 = 1e5 N/m, sigma1 = sqrt(1e5) N s/m, sigma2 = 0.4 N s/m, and z_ba up to 0.99 F_C/sigma0,
where the blend is 1e-7 m wide and the force moves by about 2e8 N per metre of z.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import frictionlab as fl

FC, FS, VS = 1.0, 1.5, 1e-3
S0, S1, S2 = 1e5, np.sqrt(1e5), 0.4
FRACTIONS = (0.5, 0.9, 0.99)


def g(v):
    return FC + (FS - FC) * np.exp(-(v / VS) ** 2)


def blend_alpha(a, zba, zmax):
    return 0.5 * np.sin(np.pi * (a - 0.5 * (zmax + zba)) / (zmax - zba)) + 0.5


def zone_of(a, zba, zmax):
    return 0 if a <= zba else (1 if a < zmax else 2)


def rate_in_zone(v, d, zone, z, zba):
    """dz/dt on one zone's branch (0 elastic, 1 blend, 2 plastic) in the direction d: smooth there."""
    gg = g(abs(v))
    alpha = (0.0, blend_alpha(d * z, zba, gg / S0), 1.0)[zone]
    return v - alpha * S0 * z * d * v / gg


def zdot(v, z, zba):
    """dz/dt, the zone read off the state."""
    if v == 0:
        return 0.0
    d = np.sign(v)
    return rate_in_zone(v, d, zone_of(d * z, zba, g(abs(v)) / S0), z, zba)


def model(zba):
    return fl.ElastoPlastic(S0, S1, S2, zba, fl.ExponentialStribeck(FC, FS, VS, 2.0))


# -- prescribed motion: the velocity is constant on each segment ---------------------------------

def motion(t):
    """2 mm at 3 Hz + 3 um at 30 Hz + 10 um/s drift, the clock held from 0.40 to 0.43 s: 30 reversals."""
    tau = np.where(t < 0.40, t, np.where(t < 0.43, 0.40, t - 0.03))
    return 2e-3 * np.sin(2 * np.pi * 3 * tau) + 3e-6 * np.sin(2 * np.pi * 30 * tau) + 1e-5 * tau


def advance(v, dt, z, zba):
    """z after dt at constant v: ż = v up to z_ba (exactly), then the blend by DOP853 (it rises towards
    z_max and never reaches it), or LuGre's exponential above z_max (never crossing it)."""
    if v == 0:
        return z
    d, s = np.sign(v), abs(v)
    gg = g(s)
    zmax = gg / S0
    a, rem = d * z, dt
    if a <= zba:
        to_edge = (zba - a) / s
        if to_edge >= rem:
            return z + v * rem
        a, rem = zba, rem - to_edge
    if a >= zmax:
        return d * (zmax + (a - zmax) * np.exp(-S0 * s / gg * rem))
    sol = solve_ivp(lambda t, y: [s * (1 - blend_alpha(y[0], zba, zmax) * y[0] / zmax)], (0, rem), [a],
                    method="DOP853", rtol=1e-13, atol=1e-24)
    return d * sol.y[0, -1]


def motion_reference(t, x, zba):
    z, forces = 0.0, [0.0]
    for k in range(len(t) - 1):
        dt = t[k + 1] - t[k]
        v = (x[k + 1] - x[k]) / dt
        z = advance(v, dt, z, zba)
        forces.append(S0 * z + S1 * zdot(v, z, zba) + S2 * v)
    return np.array(forces)


@pytest.fixture(scope="module")
def the_motion():
    t = np.round(np.arange(0, 0.5 + 1e-12, 1e-4), 12)
    x = motion(t)
    return t, x, {f: motion_reference(t, x, f * FC / S0) for f in FRACTIONS}


def _motion_error(t, x, ref, zba, **kw):
    r = fl.simulate_motion(model(zba), t, x, **kw)
    return np.max(np.abs(r.friction - ref)) / np.max(np.abs(ref))


@pytest.mark.parametrize("frac", FRACTIONS)
def test_simulate_motion_agrees_with_the_independent_solution(the_motion, frac):
    t, x, refs = the_motion
    # before the blend's rate and edges were part of the integration: 1.3e-6, 1.9e-4 and 1.6e-2
    assert _motion_error(t, x, refs[frac], frac * FC / S0) <= 1e-8


@pytest.mark.parametrize("frac", FRACTIONS)
def test_simulate_motion_converges_in_its_sub_step(the_motion, frac):
    t, x, refs = the_motion
    bounds = (0.4, 0.2, 0.1, 0.05)
    errors = [_motion_error(t, x, refs[frac], frac * FC / S0, max_rate_times_step=c) for c in bounds]
    order = np.polyfit(np.log2(bounds), np.log2(errors), 1)[0]
    # measured: 3.88 (0.5), 3.96 (0.9), 3.66 (0.99) over this range
    assert order > 3.5, (errors, order)
    assert all(a > b for a, b in zip(errors, errors[1:])), errors


def test_simulate_motion_names_a_bad_sub_step():
    t = np.linspace(0, 0.01, 11)
    for bad in (0.0, -0.1, 3.0, float("nan")):
        with pytest.raises(fl.InputError, match="max_rate_times_step"):
            fl.simulate_motion(model(0.5e-5), t, 1e-3 * t, max_rate_times_step=bad)


# -- a mass under a force profile: the velocity changes within a step ----------------------------

MASS = 1.0


def mass_reference(tk, uk, zba):
    """x, v, z of m x'' = u - F at the profile's times: each smooth piece by DOP853, its end at a
    reversal (d v = 0) or a zone edge (z_ba, z_max(v), the latter with a 1e-12 relative margin so that
    a bristle resting on z_max does not switch at every round-off), the mode set by which one fired."""
    y, d, zone = np.zeros(3), 1.0, 0
    out, forces = [y.copy()], [0.0]
    for k in range(len(tk) - 1):
        u, t0, t1 = uk[k], tk[k], tk[k + 1]
        while t0 < t1:
            def rhs(t, y, d=d, zone=zone):
                zd = rate_in_zone(y[1], d, zone, y[2], zba)
                return [y[1], (u - (S0 * y[2] + S1 * zd + S2 * y[1])) / MASS, zd]
            events, next_zone = [lambda t, y, d=d: d * y[1]], [None]
            if zone == 0:
                events.append(lambda t, y, d=d: zba - d * y[2]); next_zone.append(1)
            elif zone == 1:
                events.append(lambda t, y, d=d: d * y[2] - zba); next_zone.append(0)
                events.append(lambda t, y, d=d: g(abs(y[1])) / S0 * (1 + 1e-12) - d * y[2]); next_zone.append(2)
            else:
                events.append(lambda t, y, d=d: d * y[2] - g(abs(y[1])) / S0 * (1 - 1e-12)); next_zone.append(1)
            for e in events:
                e.terminal, e.direction = True, -1
            sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-13, atol=[1e-18, 1e-16, 1e-22],
                            events=events)
            y, t0 = sol.y[:, -1].copy(), sol.t[-1]
            if sol.status == 1:
                fired = next(i for i, te in enumerate(sol.t_events) if len(te))
                if fired == 0:  # a reversal: the new direction is the acceleration's
                    d = 1.0 if u - S0 * y[2] > 0 else -1.0
                    zone = zone_of(d * y[2], zba, g(abs(y[1])) / S0)
                else:
                    zone = next_zone[fired]
        out.append(y.copy())
        forces.append(S0 * y[2] + S1 * zdot(y[1], y[2], zba) + S2 * y[1])
    return np.array(out), np.array(forces)


@pytest.fixture(scope="module")
def the_pushes():
    tk = np.round(np.arange(0, 0.5 + 1e-12, 1e-3), 12)
    uk = 2.5 * np.sin(2 * np.pi * 6 * (tk + 0.01)) + 1.2 * np.sin(2 * np.pi * 45 * tk)
    return tk, uk, {f: mass_reference(tk, uk, f * FC / S0) for f in FRACTIONS}


@pytest.mark.parametrize("frac", FRACTIONS)
def test_simulate_converges_at_fourth_order_to_the_independent_solution(the_pushes, frac):
    tk, uk, refs = the_pushes
    states, forces = refs[frac]
    plant = fl.Plant(mass_kg=MASS, friction=model(frac * FC / S0))
    steps = ((2e-4, 0.2), (1e-4, 0.1), (5e-5, 0.05), (2.5e-5, 0.025))   # (dt, max |lambda| h), halved
    errors, force_errors = [], []
    for dt, c in steps:
        r = fl.simulate(plant, fl.ForceProfile(tk, uk), dt_s=dt, max_rate_times_step=c)
        errors.append(np.max(np.abs(r.x - states[:, 0])))
        force_errors.append(np.max(np.abs(r.friction - forces)) / np.max(np.abs(forces)))
    order = np.polyfit(np.log2([s[0] for s in steps]), np.log2(errors), 1)[0]
    # measured: x within 2.5e-13, 2.2e-12, 4.2e-13 m at the finest; orders 4.48, 3.94, 4.40
    assert order > 3.5, (errors, order)
    assert errors[-1] < 1e-11 and force_errors[-1] < 1e-7, (errors, force_errors)
    # the default (dt = 1e-4, |lambda| h <= 0.5): before the fix 1.2e-9, 7.0e-9 and 1.7e-6 m
    r = fl.simulate(plant, fl.ForceProfile(tk, uk))
    assert np.max(np.abs(r.x - states[:, 0])) < 5e-9
