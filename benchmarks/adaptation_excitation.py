"""Why `frictionlab reproduce` adapts in two stages: β̂₁/LS and k̂/k after single excitations.

    python benchmarks/adaptation_excitation.py        # about a minute; prints a markdown table

Each row starts from Table I's initial estimates (k̂(0) = 1.5 k). docs/paper-notes.md, "Adaptation
schedule", quotes the output.
"""
import numpy as np

import frictionlab as fl
from frictionlab.identify.steady import fit_polynomial

PLANT = fl.Plant.paper()
ROWS = [
    ("slow multisine (default), 60 s", 60.0, fl.Multisine(), 1e6),
    ("sweep P = 4 s, 120 s", 120.0, fl.SpeedSweep(5.3e-3, 4.0), 1e6),
    ("sweep P = 6 s, 240 s, γ_stick = 3e5", 240.0, fl.SpeedSweep(5.3e-3, 6.0), 3e5),
    ("sweep P = 8 s, 160 s", 160.0, fl.SpeedSweep(5.3e-3, 8.0), 1e6),
    ("sweep P = 16 s, 160 s", 160.0, fl.SpeedSweep(5.3e-3, 16.0), 1e6),
]


def main():
    ls = fit_polynomial(PLANT.friction.stribeck, 4)[0]
    true_k = np.array(PLANT.friction.stiffness_n_per_m)
    print("| excitation | β̂₁/LS | k̂/k at the end | k̂/k range over the second half |")
    print("|---|---|---|---|")
    for name, seconds, ref, g_stick in ROWS:
        _, run = fl.adapt_first(PLANT, fl.AdaptiveGMS(gamma_stick=g_stick), seconds, reference=ref)
        e = run.estimates
        k = np.array([e[f"k_{i}"] for i in range(1, 5)]) / true_k[:, None]
        half = k[:, len(run.time) // 2:]
        print(f"| {name} | {e['beta_1'][-1] / ls[0]:.3f} | " + ", ".join(f"{v:.2f}" for v in k[:, -1])
              + f" | {half.min():.2f}–{half.max():.2f} |")


if __name__ == "__main__":
    main()
