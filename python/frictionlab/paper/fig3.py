"""Fig. 3: (a) the Stribeck curve (46); (b) the least-squares error of the polynomial curve, orders 1-10."""
from __future__ import annotations

import numpy as np

from ..identify.steady import PAPER_FIT_INTERVAL_M_PER_S, fit_polynomial
from ..models.friction import ExponentialStribeck

ORDERS = list(range(1, 11))


def compute(curve: ExponentialStribeck = None, interval=PAPER_FIT_INTERVAL_M_PER_S) -> dict:
    """Curve samples and, per order, the max and RMS fit error over Ω [N]."""
    curve = curve or ExponentialStribeck.paper()
    v = np.linspace(0.0, 8e-3, 801)
    fits = [fit_polynomial(curve, n, interval) for n in ORDERS]
    return {"v": v, "s": np.asarray(curve(v)), "order": ORDERS, "max_abs_error": [f[1] for f in fits],
            "rms_error": [f[2] for f in fits], "beta4": fits[3][0], "interval": tuple(interval)}


def plot(d: dict, axes=None):
    """Two panels; returns the axes."""
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    a, b = axes
    a.plot(d["v"] * 1e3, d["s"], label="s(v), eq. (46)")
    beta = d["beta4"]
    lo, hi = d["interval"]
    w = np.clip(d["v"], lo, hi)
    a.plot(d["v"] * 1e3, np.polyval(beta[::-1], w), "--", label="s*(v), n = 4, |v| saturated to Ω")
    a.axvspan(lo * 1e3, hi * 1e3, color="0.9", zorder=0, label="Ω")
    a.set_xlabel("v [mm/s]")
    a.set_ylabel("s [N]")
    a.set_title("(a) Stribeck curve")
    a.legend()
    b.semilogy(d["order"], d["max_abs_error"], "o-", label="max |error| on Ω")
    b.semilogy(d["order"], d["rms_error"], "s-", label="RMS error on Ω")
    b.set_xlabel("order n")
    b.set_ylabel("approximation error [N]")
    b.set_title("(b) least-squares polynomial fit")
    b.legend()
    return axes
