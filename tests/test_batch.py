"""The batch API and continuous state feedback."""
import numpy as np
import pytest

import frictionlab as fl
from frictionlab import _core
from frictionlab.simulate.reference import solve_ivp_pd


def test_batch_matches_sequential_runs():
    prof = fl.ForceProfile([0.0, 0.03, 0.06, 0.1], [1.2, -1.1, 0.9, 0.0])
    plants = [fl.Plant(1.0, fl.GMS([k, 7e3], [0.5, 0.5], 24.0, fl.ExponentialStribeck.paper())) for k in (5e3, 1e4, 2e4)]
    seen = []
    batch = fl.simulate_batch(plants, prof, record_every=2, progress=False)
    for p, r in zip(plants, batch):
        np.testing.assert_array_equal(r.x, fl.simulate(p, prof, record_every=2).x)
    # one plant, several profiles
    profs = [fl.ForceProfile([0.0, 0.05], [a, 0.0]) for a in (0.5, 1.0, 1.5)]
    rs = fl.simulate_batch(fl.Plant.paper(), profs)
    assert [r.x[-1] for r in rs] == sorted(r.x[-1] for r in rs)
    del seen


def test_batch_errors_name_the_scenario():
    good = fl.ForceProfile([0.0, 0.1], [0.0, 0.0])
    with pytest.raises(fl.InputError, match="2 plants but 3 profiles"):
        fl.simulate_batch([fl.Plant.paper()] * 2, [good] * 3)
    curve = fl.PolynomialStribeck([1.0, -1000.0])
    bad = fl.Plant(1.0, fl.GMS([1e4], [1.0], 24.0, curve))
    with pytest.raises(fl.SimulationError, match="scenario 1"):
        fl.simulate_batch([fl.Plant(1.0, fl.GMS([1e4], [1.0], 24.0, fl.ExponentialStribeck.paper())), bad],
                          fl.ForceProfile([0.0, 1.0], [3.0, 3.0]))


def test_continuous_pd_matches_solve_ivp():
    p = fl.Plant.paper()
    x_ref, _ = solve_ivp_pd(p, 4e4, 200.0, 1e-3, 0.3, rtol=1e-12, atol=1e-15, method="DOP853")
    d = _core.simulate_pd_continuous(p._handle, 4e4, 200.0, 1e-3, 0.3, _core.RunOptions(dt=1e-4))
    assert abs(d["x"][-1] - x_ref) < 1e-11
    assert d["switches"] > 0
    with pytest.raises(fl.InputError, match="kp"):
        _core.simulate_pd_continuous(p._handle, float("nan"), 200.0, 1e-3, 0.3, _core.RunOptions(dt=1e-4))
