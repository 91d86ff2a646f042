"""Compensators on both plants (the 1995 LuGre benchmark's and the GMS paper's): PID, the adaptive
GMS compensator (after adapting), the model-based compensator and the LuGre observer (each with the
plant's true model, and with a model of the *other* family identified from the plant's friction),
and the oracle; ideal sensing and a 10 nm encoder with one sample of delay. RMS error over the
second half of 4 s on the ±2 mm/s triangle. Prints a markdown table (docs/models.md).

    python benchmarks/model_family.py
"""
import time

import numpy as np

import frictionlab as fl


def identified(plant, model, blocks=4):
    """A ``model`` fitted to the plant's friction under a 2 mm, 0.5 Hz sine with a 20 µm ripple."""
    t = np.arange(0, 4.0, 2e-4)
    x_fn = lambda t: 2e-3 * np.sin(np.pi * t) + 2e-5 * np.sin(6 * np.pi * t)  # noqa: E731
    f = fl.simulate_motion(plant.friction, t, x_fn(t)).friction
    th = np.arange(0, 3.0, 2e-4)
    xh = 1.5e-3 * np.sin(1.6 * np.pi * th + 0.3) + 3e-5 * np.sin(10 * np.pi * th + 1)
    fh = fl.simulate_motion(plant.friction, th, xh).friction
    r = fl.identify_model(t, x_fn(t), f, model=model, blocks=blocks, heldout=(th, xh, fh), smooth_s=0.0)
    return r.model, r.heldout_normalised_rms_error


def main():
    plants = {"LuGre (1995)": fl.Plant(1.0, fl.LuGre.benchmark()), "GMS (paper)": fl.Plant.paper()}
    loops = {"ideal": {}, "10 nm, delay 1": dict(sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity="difference"),
                                                 actuation=fl.Actuation(delay_samples=1))}
    print("| plant | compensator | " + " | ".join(loops) + " |")
    print("|---|---|" + "---|" * len(loops))
    notes = []
    for pname, plant in plants.items():
        t0 = time.perf_counter()
        if plant.friction.kind == "lugre":
            lugre, gms = plant.friction, None
            gms, err = identified(plant, "gms")
            notes.append(f"GMS-4 fitted to the LuGre plant's friction: held-out NRMS {100 * err:.2f}%")
        else:
            gms = plant.friction
            lugre, err = identified(plant, "lugre")
            notes.append(f"LuGre fitted to the GMS plant's friction: held-out NRMS {100 * err:.2f}%")
        rows = {"PID": lambda: fl.PID.paper_pid(),
                "adaptive GMS (after 20 s)": None,
                "model-based, true model": lambda: fl.ModelBased.from_plant(plant),
                f"model-based, fitted {'GMS-4' if plant.friction.kind == 'lugre' else 'LuGre'}":
                    lambda: fl.ModelBased(gms if plant.friction.kind == "lugre" else lugre, mass_kg=1.0),
                "LuGre observer, " + ("true model" if plant.friction.kind == "lugre" else "fitted LuGre"):
                    lambda: fl.LuGreObserver(lugre),
                "oracle": lambda: fl.Oracle()}
        for cname, make in rows.items():
            cells = []
            for lname, kw in loops.items():
                if make is None:
                    ctrl, _ = fl.adapt_first(plant, fl.AdaptiveGMS.paper(), 20.0, **kw)
                else:
                    ctrl = make()
                try:
                    r = fl.track(plant, ctrl, fl.Triangle(), t_end_s=4.0, **kw)
                    cells.append(f"{r.rms_second_half():.2e}")
                except fl.SimulationError as e:
                    cells.append(f"blew up ({str(e)[:40]}…)")
            print(f"| {pname} | {cname} | " + " | ".join(cells) + " |")
        notes.append(f"{pname}: {time.perf_counter() - t0:.1f} s")
    print()
    for n in notes:
        print("*", n)


if __name__ == "__main__":
    main()
