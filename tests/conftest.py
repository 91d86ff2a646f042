import os

import matplotlib
import numpy as np
import pytest
from hypothesis import settings

matplotlib.use("Agg")

settings.register_profile("ci", max_examples=40, deadline=None)
settings.register_profile("dev", max_examples=40, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

REVERSALS = [1.2, -1.1, 0.9, 1.2, -1.2, 0.3, -0.8, 1.15, -1.05, 0.0]


@pytest.fixture
def reversal_profile():
    """300 ms of held forces around +-1.2 N with several reversals and 44 switches."""
    t = np.arange(len(REVERSALS) + 1) * 0.03
    u = np.asarray(REVERSALS + [0.0])
    return t, u
