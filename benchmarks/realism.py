"""PD, PID, the adaptive compensator (after 60 s of adaptation under the same loop) and the oracle on the
triangle and on random steps, from ideal sensing to a real loop; and whether PID hunts at a step once
the encoder quantises.

    python benchmarks/realism.py [--adapt S] [--json FILE] [--markdown FILE]

About two minutes. Every loop runs at 10 kHz with one plant step per sample; the velocity a controller
sees is differenced from the measured position wherever an encoder is in the loop.
"""
import argparse
import json
import sys
import time

import numpy as np

import frictionlab as fl

PLANT = fl.Plant.paper()
DIFF = "difference"
LOOPS = {
    "ideal": dict(),
    "1 nm encoder": dict(sensing=fl.Sensing(encoder_resolution_m=1e-9, velocity=DIFF)),
    "10 nm encoder": dict(sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity=DIFF)),
    "10 nm, 1 sample delay": dict(sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity=DIFF),
                                  actuation=fl.Actuation(delay_samples=1)),
    "10 nm, noise 2 nm": dict(sensing=fl.Sensing(encoder_resolution_m=1e-8, position_noise_m=2e-9, velocity=DIFF,
                                                 seed=1)),
    # a drive sized to the largest force the loops need on the triangle (0.42-0.45 N), without margin
    # (random steps need up to 0.8 N); and one that clips only the random steps' moves
    "saturation 0.45 N": dict(actuation=fl.Actuation(u_max_n=0.45)),
    "saturation 0.7 N": dict(actuation=fl.Actuation(u_max_n=0.7)),
}
REFERENCES = {"triangle": (fl.Triangle(), 4.0), "random steps": (fl.RandomSteps(seed=1), 5.0)}


def resolution(loop) -> float:
    s = loop.get("sensing")
    return s.encoder_resolution_m if s is not None else 0.0


def saturated(r, loop) -> float:
    """The fraction of samples at which the command exceeded the actuator's limit."""
    a = loop.get("actuation")
    if a is None or a.u_max_n is None:
        return 0.0
    return float(np.mean(np.abs(r.u_command) > a.u_max_n))


def compare(adapt_s: float):
    rows = []
    for loop_name, loop in LOOPS.items():
        t0 = time.perf_counter()
        # the compensator is told the drive's limit, as the CLI's --u-max does
        a = loop.get("actuation")
        adaptive = fl.AdaptiveGMS(u_max_n=None if a is None else a.u_max_n)
        adapted, _ = fl.adapt_first(PLANT, adaptive, adapt_s, **loop)
        controllers = {"PD": fl.PID.paper_pd(), "PID": fl.PID.paper_pid(), "adaptive": adapted, "oracle": fl.Oracle()}
        for ref_name, (ref, t_end) in REFERENCES.items():
            row = {"loop": loop_name, "reference": ref_name}
            for c_name, c in controllers.items():
                try:
                    r = fl.track(PLANT, c, ref, t_end_s=t_end, record_every=1, **loop)
                    half = r.time >= 0.5 * t_end
                    row[c_name] = {"rms_m": r.rms_second_half(), "max_m": float(np.abs(r.error[half]).max()),
                                   "u_max_n": float(np.abs(r.u).max()),
                                   "saturated_fraction": saturated(r, loop)}
                except fl.SimulationError as e:
                    row[c_name] = {"error": str(e)}
            rows.append(row)
        print(f"{loop_name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    return rows


# The paper's gains, and soft ones whose PD error at rest (up to F_S/k_P ~ 1 mm) is far beyond the
# blocks' presliding range (α_i F_S / k_i = 26-88 µm), so the integral must break the blocks away.
HUNTING_CONTROLLERS = {"PD": fl.PID.paper_pd(), "PID": fl.PID.paper_pid(),
                       "soft PID (kp 1e3, ki 1e4, kd 30)": fl.PID(kp=1e3, ki=1e4, kd=30.0)}


def hunting(t_end: float = 20.0):
    """PD and PID at a 0.1 mm step: after the move, does the mass keep slipping (a stick-slip limit
    cycle)? Counted over the last half: breakaways of the plant's first block, the error's
    peak-to-peak and mean, and how often it changes sign."""
    rows = []
    loops = {"ideal": {}, "1 nm encoder": LOOPS["1 nm encoder"], "10 nm encoder": LOOPS["10 nm encoder"],
             "10 nm, noise 2 nm": LOOPS["10 nm, noise 2 nm"], "100 nm encoder": dict(
                 sensing=fl.Sensing(encoder_resolution_m=1e-7, velocity=DIFF))}
    for name, loop in loops.items():
        for c_name, c in HUNTING_CONTROLLERS.items():
            r = fl.track(PLANT, c, fl.Step(1e-4), t_end_s=t_end, record_every=1, **loop)
            half = r.time >= 0.5 * t_end
            stick = r.plant_sticking[0][half]
            breakaways = int(np.sum(stick[:-1] & ~stick[1:]))
            e = r.error[half]
            rows.append({"loop": name, "controller": c_name, "breakaways": breakaways,
                         "error_p2p_m": float(e.max() - e.min()), "mean_error_m": float(e.mean()),
                         "sign_changes": int(np.sum(np.diff(np.sign(e)) != 0)),
                         "x_p2p_m": float(r.x[half].max() - r.x[half].min())})
    return rows


def cell(d) -> str:
    return "failed" if "error" in d else f"{d['rms_m']:.2e}"


def markdown(rows, hunt) -> str:
    out = ["| loop | reference | PD | PID | adaptive | oracle | PID / adaptive |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = (f"{r['PID']['rms_m'] / r['adaptive']['rms_m']:.0f}"
                 if "rms_m" in r["PID"] and "rms_m" in r["adaptive"] else "")
        out.append(f"| {r['loop']} | {r['reference']} | " + " | ".join(cell(r[c]) for c in
                                                                         ("PD", "PID", "adaptive", "oracle"))
                   + f" | {ratio} |")
    out += ["", "| loop | controller | breakaways (last half) | error peak-to-peak [m] | mean error [m] "
                "| error sign changes | x peak-to-peak [m] |", "|---|---|---|---|---|---|---|"]
    for h in hunt:
        out.append(f"| {h['loop']} | {h['controller']} | {h['breakaways']} | {h['error_p2p_m']:.2e} | "
                   f"{h['mean_error_m']:.2e} | {h['sign_changes']} | {h['x_p2p_m']:.2e} |")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--adapt", type=float, default=60.0, help="seconds of adaptation before each comparison")
    ap.add_argument("--hunt-s", type=float, default=20.0, help="length of the step runs for hunting")
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--markdown", metavar="FILE")
    args = ap.parse_args(argv)
    rows, hunt = compare(args.adapt), hunting(args.hunt_s)
    text = markdown(rows, hunt)
    print(text)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"comparison": rows, "hunting": hunt}, fh, indent=1)
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write(text)
    failed = [r for r in rows if any("error" in r[c] for c in ("PD", "PID", "adaptive", "oracle"))]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
