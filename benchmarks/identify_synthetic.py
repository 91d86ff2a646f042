"""The identification case of docs/identification.md: synthetic noisy data, both methods (about a minute).

Usage: python benchmarks/identify_synthetic.py
"""
import numpy as np

import frictionlab as fl

TRUE = fl.GMS([2e4, 8e3, 3e3], [0.5, 0.3, 0.2], 60.0, fl.ExponentialStribeck(0.5, 1.4, 2e-3, 1.3))
rng = np.random.default_rng(1)


def data(x_fn, T=4.0, fs=5000):
    t = np.arange(int(T * fs) + 1) / fs
    x = x_fn(t)
    F = fl.simulate_motion(TRUE, t, x).friction
    return t, x + rng.normal(0, 2e-7, len(t)), F + rng.normal(0, 0.01 * np.ptp(F), len(t))


train = data(lambda t: 2e-3 * np.sin(2 * np.pi * 0.5 * t) + 2e-5 * np.sin(2 * np.pi * 3 * t))
held = data(lambda t: 1.5e-3 * np.sin(2 * np.pi * 0.8 * t + 0.3) + 3e-5 * np.sin(2 * np.pi * 5 * t + 1))
for method in ("pso", "nelder-mead"):
    r = fl.identify_gms(*train, blocks=3, method=method, seed=0, heldout=held)
    s = r.model.stribeck
    print(f"{method}: fit NRMS {100 * r.normalised_rms_error:.2f}%, held-out {100 * r.heldout_normalised_rms_error:.2f}%, "
          f"{r.seconds:.1f} s; F_C {s.coulomb_n:.3g} F_S {s.static_n:.3g} V_S {s.stribeck_velocity_m_per_s:.3g} "
          f"sigma_S {s.shape:.3g} C {r.model.c_n_per_s:.3g}")
