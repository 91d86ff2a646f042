import os

import matplotlib
import numpy as np
import pytest
from hypothesis import settings

matplotlib.use("Agg")

# CI draws the same examples every run (a failure there reproduces as it is, with the blob to replay
# it); a developer's run draws new ones each time, so the properties see more of their space over time
settings.register_profile("ci", max_examples=40, deadline=None, derandomize=True, print_blob=True)
settings.register_profile("dev", max_examples=40, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

def independent_polynomial_fit(curve, order, interval, samples):
    """β of ``Σ_j β_j v^(j-1)`` fitted to ``curve`` at ``samples`` uniform speeds of ``interval``, by
    numpy's own polynomial class (a least squares in a basis mapped to [-1, 1], converted back): a
    second implementation to check frictionlab's ``fit_polynomial`` against, not a copy of it."""
    from numpy.polynomial import Polynomial

    v = np.linspace(interval[0], interval[1], samples)
    return Polynomial.fit(v, curve(v), order - 1).convert().coef


@pytest.fixture(scope="session")
def paper_adaptation():
    """``fl.adapt_first(fl.Plant.paper(), fl.AdaptiveGMS.paper(), 60.0)``, run once for every test that
    starts from it (the compensator after 60 s on the slow multisine, and the run)."""
    import frictionlab as fl

    return fl.adapt_first(fl.Plant.paper(), fl.AdaptiveGMS.paper(), 60.0)


REVERSALS = [1.2, -1.1, 0.9, 1.2, -1.2, 0.3, -0.8, 1.15, -1.05, 0.0]


@pytest.fixture
def reversal_profile():
    """300 ms of held forces around +-1.2 N with several reversals and 44 switches."""
    t = np.arange(len(REVERSALS) + 1) * 0.03
    u = np.asarray(REVERSALS + [0.0])
    return t, u
