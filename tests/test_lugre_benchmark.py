"""The LuGre benchmark (Canudas de Wit et al. 1995) as `frictionlab reproduce --paper lugre-1995`
computes it, against an independent solution: scipy's Radau at rtol 1e-10 on the same equations,
written out here. The issue asks for 0.5% on periods, 0.2% on the limit cycle's extremes and 1% on
the presliding displacement; the agreement measured is ~1e-9 relative, and the test holds 1e-5."""
import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from frictionlab.cli import main
from frictionlab.paper import lugre1995 as L

S0, S1, S2, FC, FS, VS = 1e5, 1e5 ** 0.5, 0.4, 1.0, 1.5, 1e-3


def _radau(u_of, t_end, extra_rates=None, n_extra=0):
    """The benchmark plant under u(t, y), y = [x, v, z, extra...], sampled every ms."""
    def rhs(t, y):
        x, v, z = y[:3]
        g = FC + (FS - FC) * np.exp(-(v / VS) ** 2)
        zd = v - S0 * abs(v) * z / g
        f = S0 * z + S1 * zd + S2 * v
        return [v, u_of(t, y) - f, zd, *(extra_rates(t, y) if extra_rates else [])]
    t_eval = np.linspace(0.0, t_end, int(round(t_end / 1e-3)) + 1)
    s = solve_ivp(rhs, (0.0, t_end), [0.0] * (3 + n_extra), method="Radau", rtol=1e-10, atol=1e-13, t_eval=t_eval)
    assert s.status == 0, s.message
    return s.t, s.y


@pytest.fixture(scope="module")
def ours(tmp_path_factory):
    out = tmp_path_factory.mktemp("lugre")
    assert main(["reproduce", "--paper", "lugre-1995", "--quick", "--out", str(out)]) == 0
    return out, json.loads((out / "summary.json").read_text())


def _close(a, b, rel=1e-5):
    assert abs(a - b) <= rel * abs(b), f"{a} vs {b}: {abs(a - b) / abs(b):.2e} relative"


def test_reproduce_writes_every_figure_and_the_summary(ours):
    out, s = ours
    for name in ("presliding", "hysteresis", "stick_slip", "hunting"):
        assert (out / f"{name}.png").stat().st_size > 0 and (out / f"{name}.csv").stat().st_size > 0
    assert set(s["presliding"]) >= {"displacement_at_peak_force_m"}
    assert set(s["stick_slip"]) >= {"period_s", "peak_velocity_m_per_s"}
    assert set(s["hunting"]) >= {"period_s", "x_min_m", "x_max_m"}
    # the body never slides under 0.95 F_S; presliding is tens of µm
    assert 1e-5 < s["presliding"]["displacement_at_peak_force_m"] < 1e-4
    assert s["presliding"]["max_abs_velocity_m_per_s"] < 1e-4
    # frictional lag: the loops widen with the frequency
    w = s["hysteresis"]["loop_width_at_1.5mm_per_s_n"]
    assert 0 < w["1"] < w["10"] < w["25"]


def test_stick_slip_agrees_with_radau(ours):
    t, y = _radau(lambda t, y: L.STICK_SLIP["spring_n_per_m"] * (L.STICK_SLIP["pull_speed_m_per_s"] * t - y[0]),
                  L.QUICK["stick_slip_s"])
    ref = L.stick_slip_metrics(t, y[1])
    s = ours[1]["stick_slip"]
    _close(s["period_s"], ref["period_s"])
    _close(s["peak_velocity_m_per_s"], ref["peak_velocity_m_per_s"])


def test_hunting_limit_cycle_agrees_with_radau(ours):
    h = L.HUNTING
    t, y = _radau(lambda t, y: h["kp"] * (h["target_m"] - y[0]) - h["kv"] * y[1] - h["ki"] * y[3],
                  L.QUICK["hunting_s"], lambda t, y: [y[0] - h["target_m"]], 1)
    ref = L.hunting_metrics(t, y[0])
    s = ours[1]["hunting"]
    for k in ("period_s", "x_min_m", "x_max_m"):
        _close(s[k], ref[k])


def test_presliding_agrees_with_radau(ours):
    t_peak = L.PRESLIDING_CORNERS[1][0]
    t, y = _radau(lambda t, y: L.presliding_force(t), t_peak)
    _close(ours[1]["presliding"]["displacement_at_peak_force_m"], y[0][-1])
