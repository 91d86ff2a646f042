"""From a rig's records to a compensator, end to end, on a virtual rig whose parameters are hidden.

    python examples/chain.py [--small] [--seed N]

1. a stage (1.7 kg, a three-block GMS friction unlike the paper's) behind a 10 nm encoder, sampled
   at 5 kHz by the paper's PID, runs the identification experiment (4 s) and records t,x,u;
2. the mass and a GMS model are identified from t,x,u alone, with 95% intervals;
3. the identified model is checked on a held-out motion against the hidden friction;
4. the triangle is tracked by PID, the adaptive compensator (after 60 s of adaptation), the
   model-based compensator with the identified model, and the oracle: ideal and with the encoder.

``--small`` runs a shortened identification (for the test suite: seconds, not a minute).
"""
import argparse
import sys

import numpy as np

import frictionlab as fl
from frictionlab.identify.rig import identify_from_rig
from frictionlab.experiments.rig import experiment, run_rig

HIDDEN = fl.Plant(mass_kg=1.7, friction=fl.GMS(
    stiffness_n_per_m=[2e4, 8e3, 3e3], alpha=[0.5, 0.3, 0.2], c_n_per_s=60.0,
    stribeck=fl.ExponentialStribeck(coulomb_n=0.5, static_n=1.4, stribeck_velocity_m_per_s=2e-3, shape=1.3)))
ENCODER = fl.Sensing(encoder_resolution_m=1e-8, velocity="difference")
SAMPLE_S = 2e-4  # the rig's 5 kHz


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--small", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    t_ref, x_ref = experiment("identification", sample_s=SAMPLE_S, duration_s=2.0 if args.small else 4.0)
    t, x, u, _ = run_rig(HIDDEN, t_ref, x_ref, sample_s=SAMPLE_S, sensing=ENCODER)
    print(f"1. rig: {len(t)} samples of t,x,u at {1 / SAMPLE_S:g} Hz, encoder 10 nm")

    th = np.arange(0.0, 4.0, SAMPLE_S)
    xh = 1.5e-3 * np.sin(1.6 * np.pi * th + 0.3) + 3e-5 * np.sin(10 * np.pi * th + 1.0)
    fh = fl.simulate_motion(HIDDEN.friction, th, xh).friction
    search = dict(swarm=12, iterations=8, starts=2, maxfev=300) if args.small else {}
    ident = identify_from_rig(t, x, u, blocks=3, seed=args.seed, heldout=(th, xh, fh), **search)
    lo, hi = ident.intervals["mass_kg"]
    i = ident.identification
    print(f"2. identified: mass {ident.mass_kg:.4f} kg (hidden 1.7; {100 * (ident.mass_kg / 1.7 - 1):+.2f}%, 95% "
          f"{lo:.4f} to {hi:.4f}); fit {100 * i.normalised_rms_error:.2f}% of the force range; {i.seconds:.1f} s")
    loose = [k for k, ok in ident.pinned.items() if not ok]
    print("   not pinned down by the data: " + (", ".join(loose) if loose else "none"))
    print(f"3. held-out motion: friction error {100 * i.heldout_normalised_rms_error:.2f}% of its range (NRMS)")

    adapt_s = 10.0 if args.small else 60.0
    rows = []
    for loop_name, sensing in (("ideal", None), ("10 nm encoder", ENCODER)):
        adapted, _ = fl.adapt_first(HIDDEN, fl.AdaptiveGMS.paper(), adapt_s, sensing=sensing)
        ctrls = {"PID": fl.PID.paper_pid(), f"adaptive (after {adapt_s:g} s)": adapted,
                 "model-based (identified)": fl.ModelBased.from_plant(ident.plant()),
                 "model-based (hidden, true)": fl.ModelBased.from_plant(HIDDEN), "oracle": fl.Oracle()}
        rows.append((loop_name, {k: fl.track(HIDDEN, c, fl.Triangle(), t_end_s=4.0, sensing=sensing).rms_second_half()
                                 for k, c in ctrls.items()}))
    names = list(rows[0][1])
    print("4. triangle, RMS error over the second half [m]:")
    print("   | loop | " + " | ".join(names) + " |")
    print("   |---|" + "---|" * len(names))
    for loop_name, r in rows:
        print(f"   | {loop_name} | " + " | ".join(f"{r[n]:.2e}" for n in names) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
