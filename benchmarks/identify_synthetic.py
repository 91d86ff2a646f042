"""The identification cases of docs/identification.md: synthetic noisy data, every method, in one run
(about two minutes): the documented three-block case and data of the paper's four-block GMS.

Usage: python benchmarks/identify_synthetic.py
"""
import numpy as np

import frictionlab as fl

CASES = {
    "3-block (documented)": (fl.GMS([2e4, 8e3, 3e3], [0.5, 0.3, 0.2], 60.0, fl.ExponentialStribeck(0.5, 1.4, 2e-3, 1.3)), 3),
    "4-block (the paper's GMS)": (fl.GMS.paper(), 4),
}


def data(model, rng, x_fn, T=4.0, fs=5000):
    t = np.arange(int(T * fs) + 1) / fs
    x = x_fn(t)
    F = fl.simulate_motion(model, t, x).friction
    return t, x + rng.normal(0, 2e-7, len(t)), F + rng.normal(0, 0.01 * np.ptp(F), len(t))


for name, (model, blocks) in CASES.items():
    rng = np.random.default_rng(1)
    train = data(model, rng, lambda t: 2e-3 * np.sin(2 * np.pi * 0.5 * t) + 2e-5 * np.sin(2 * np.pi * 3 * t))
    held = data(model, rng, lambda t: 1.5e-3 * np.sin(2 * np.pi * 0.8 * t + 0.3) + 3e-5 * np.sin(2 * np.pi * 5 * t + 1))
    out = {}
    for method in ("lsq", "pso", "nelder-mead"):
        r = fl.identify_gms(*train, blocks=blocks, method=method, seed=0, heldout=held)
        out[method] = r
        s = r.model.stribeck
        print(f"{name}, {method}: fit NRMS {100 * r.normalised_rms_error:.3f}%, held-out "
              f"{100 * r.heldout_normalised_rms_error:.3f}%, {r.seconds:.1f} s, {r.evaluations} model runs; F_C "
              f"{s.coulomb_n:.3g} F_S {s.static_n:.3g} V_S {s.stribeck_velocity_m_per_s:.3g} sigma_S {s.shape:.3g} "
              f"C {r.model.c_n_per_s:.3g}", flush=True)
    lsq, pso = out["lsq"], out["pso"]
    print(f"{name}: lsq is {pso.seconds / lsq.seconds:.1f}x faster than pso; its held-out error is "
          f"{lsq.heldout_normalised_rms_error / pso.heldout_normalised_rms_error:.3f}x pso's")
