"""The ODrive motor's cogging map identified from its uncompensated spin-ups (the cogging issue's item 2):
against the measured holding-current maps, on held-out runs, on the compensated file, and what it
explains of the breakaway current.

    python benchmarks/odrive_cogging.py --dir DIR/odrive [--out OUT_DIR] [--quick]

DIR/odrive holds G. Chen's measurements (github.com/gchenfc/ODrive, analysis/cogging_torque/, commit
54611550, MIT licence, ODrive Robotics; not shipped with frictionlab): `spinup_4_nocomp.csv`,
`spinup_3_comp.csv` (run, set_current_a, t_s, position_counts, iq_a) and `cogging_map_a_4.csv`
(position_counts, holding_current_a). x is in rad (8192 counts a revolution) and u the measured iq [A]:
without the torque constant the "mass" is J/k_t [A s²/rad] and every level, the map's too, is in A.

Every fit: the static model with the viscous and asymmetry terms and a position map over one revolution,
from all 50 uncompensated runs (each run a record), at decimation 4 (the 100 Hz Butterworth then sets
the pass band: decimation 10's 53 Hz edge resolves half the orders). Printed, for each resolution: the
fit's time and error (the slow fits, ``max_speed``: fitted on the rows below SLOW_RAD_S alone; their
error on those rows), and the map against map a at a's 2048 positions (correlation at zero shift, the
best circular shift, RMS difference over a's half range, the least-squares scale of a on the map); the
held-out error of 5 folds of 10 consecutive runs with and without the map; the compensated file's force
predicted by the uncompensated file's model (no refit), with and without the map; the map the drive held
at standstill in the compensated file against the identified one; and the breakaway of the runs that start
at rest (0-16), simulated forward under their measured iq with the identified map, with the measured map a
in its place, and with friction alone: which spin and where the others come to rest.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from frictionlab.identify import identify_inverse, predict_force
from frictionlab.identify.maps import resolvable_order
from frictionlab.identify.metrics import relerr
from frictionlab.identify.protocol import protocol
from frictionlab.identify.record import is_uniform, resample
from frictionlab.identify.validate import cross_validate
from odrive_maps import load_map, standstill
from odrive_spinups import COUNTS_PER_REV, records

TERMS = ("viscous", "asymmetry", "position-map")
#: The orders of a revolution compared one by one (the 4 holding 90% of map a's variance, and 21, 42).
ORDERS = (7, 14, 21, 28, 36, 42)
#: The speed below which the "slow" fits take their rows [rad/s] (the pass band holds order 28 there).
SLOW_RAD_S = 30.0
PROTOCOL = {"decimation": 4}


def fit(recs, **kw):
    t0 = time.perf_counter()
    f = identify_inverse(recs, model="static", terms=TERMS if kw else ("viscous", "asymmetry"),
                         **({"map_period_m": 2 * math.pi} if kw else {}), **kw, **PROTOCOL)
    return f, time.perf_counter() - t0


def against(mine, ref):
    """Correlation at zero shift, the best shift [counts] and its correlation, RMS difference over ref's
    half range, and the scale of ref on mine (least squares), at ref's positions."""
    r0 = float(np.corrcoef(mine, ref)[0, 1])
    step = COUNTS_PER_REV // len(ref)
    spec = np.fft.irfft(np.fft.rfft(ref - ref.mean()) * np.conj(np.fft.rfft(mine - mine.mean())), len(ref))
    s = int(np.argmax(spec))
    rs = float(np.corrcoef(np.roll(mine, s), ref)[0, 1])
    rms = float(np.sqrt(np.mean((mine - ref) ** 2)) / (0.5 * np.ptp(ref)))
    scale = float(np.dot(mine - mine.mean(), ref - ref.mean()) / np.dot(mine - mine.mean(), mine - mine.mean()))
    fm, fr = np.fft.rfft(mine) / len(mine) * 2, np.fft.rfft(ref) / len(ref) * 2
    orders = {int(k): {"amplitude_map_a": float(abs(fm[k])), "amplitude_measured_a": float(abs(fr[k])),
                       "phase_difference_deg": float(np.degrees(np.angle(fm[k] * np.conj(fr[k]))))}
              for k in ORDERS}
    shift = (s if s <= len(ref) // 2 else s - len(ref)) * step
    return {"orders": orders, "correlation": r0, "best_shift_counts": shift,
            "correlation_at_best_shift": rs, "rms_difference_over_half_range": rms, "scale_of_measured_on_map": scale,
            "map_std_a": float(np.std(mine)), "measured_std_a": float(np.std(ref))}


def comp_prediction(plant, comp):
    """The compensated runs' decimated force and its prediction by ``plant``, stacked: relerr [%]."""
    y, yh = [], []
    for r in comp:
        r = r if is_uniform(r.t) else resample(r)[0]
        p = predict_force(plant, r, **PROTOCOL)
        q = protocol(r, **PROTOCOL)
        y.append(q.decimated(q.u))
        yh.append(q.decimated(p.u_pred))
    return relerr(np.concatenate(y), np.concatenate(yh))


def with_map(plant, terms):
    """``plant`` with its friction's map replaced by ``terms``' (its offset and asymmetry kept)."""
    import dataclasses

    import frictionlab as fl

    fr = plant.friction
    model = getattr(fr, "model", fr)
    old = getattr(fr, "terms", fl.Terms())
    new = dataclasses.replace(old, map_period_m=terms.map_period_m, map_cos_n=terms.map_cos_n,
                              map_sin_n=terms.map_sin_n, map_table_n=terms.map_table_n)
    return fl.Plant(mass_kg=plant.mass_kg, friction=fl.WithTerms(model, new), axis=plant.axis)


def breakaway(recs, plants, first=17):
    """The runs that start at rest (0 to first - 1) simulated forward from their first sample under their
    measured iq by each plant: whether the rotor spins (travels over a revolution, as runs 16 on do) and
    where it comes to rest, against the record."""
    import frictionlab as fl

    rows = []
    for r in recs[:first]:
        rr = r if is_uniform(r.t) else resample(r)[0]
        counts = rr.x * COUNTS_PER_REV / (2 * math.pi)
        row = {"run": r.meta["run"], "command_a": r.meta["set_current_a"] * (1 if r.meta["run"] % 2 == 0 else -1),
               "travel_counts": float(counts[-1] - counts[0]),
               "spins": bool(abs(counts[-1] - counts[0]) > COUNTS_PER_REV)}
        for name, plant in plants.items():
            sim = fl.simulate(plant, fl.ForceProfile(rr.t - rr.t[0], rr.u), initial=fl.InitialState(x_m=float(rr.x[0])),
                              dt_s=2e-5)
            travel = float((sim.x[-1] - rr.x[0]) * COUNTS_PER_REV / (2 * math.pi))
            row[name] = {"travel_counts": travel, "spins": bool(abs(travel) > COUNTS_PER_REV)}
        rows.append(row)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", required=True)
    ap.add_argument("--out", default=None, help="a folder for summary.json and the figure maps.png")
    ap.add_argument("--quick", action="store_true", help="one series and one table, no folds")
    a = ap.parse_args()
    d = Path(a.dir)
    recs = records(d / "spinup_4_nocomp.csv")
    comp = records(d / "spinup_3_comp.csv")
    pa, va = load_map(d / "cogging_map_a_4.csv")
    xa = pa * 2 * math.pi / COUNTS_PER_REV
    out = {"protocol": PROTOCOL, "resolutions": [], "folds": {}}
    plain, s_plain = fit(recs)
    print(f"no map: relerr {plain.relerr_percent:.2f}% in {s_plain:.1f} s")
    configs = ([("table", {"map_points": 8192}), ("two-stage", {"map_points": 8192})] if a.quick else
               [("series", {"map_harmonics": 7}), ("series", {"map_harmonics": 14}), ("series", {"map_harmonics": 28}),
                ("series", {}), ("table", {"map_points": 256}), ("table", {"map_points": 2048}),
                ("table", {"map_points": 8192}), ("slow", {"map_harmonics": 28}), ("slow", {"map_points": 8192}),
                ("two-stage", {"map_points": 8192})])
    limit = resolvable_order([protocol(r if is_uniform(r.t) else resample(r)[0], **PROTOCOL) for r in recs],
                             2 * math.pi, 100.0)
    fits = {}
    for kind, kw in configs:
        if kind == "series" and not kw:
            kw = {"map_harmonics": limit}
        extra = {"map_smoothness": "folds"} if kind == "series" else {}
        if kind == "slow":
            extra = {"max_speed": SLOW_RAD_S, **({} if "map_points" in kw else {"map_smoothness": "folds"})}
        if kind == "two-stage":
            extra = {"map_max_speed": SLOW_RAD_S}
        f, s = fit(recs, **kw, **extra)
        info = f.protocol_options["map"]
        label = f"table K={info['points']}" if "map_points" in kw else f"series n={info['harmonics']}"
        if kind == "slow":
            label += f", |v| < {SLOW_RAD_S:g}"
        if kind == "two-stage":
            label += f", map from |v| < {SLOW_RAD_S:g}"
        cmp = against(f.plant.friction.terms.map_at(xa), va)
        row = {"label": label, "seconds": s, "relerr_percent": f.relerr_percent, "harmonics": info["harmonics"],
               "resolvable_order": info["resolvable_order"],
               "smoothness": (lambda i: i.get("smoothness", i.get("smoothness_folds", {}).get("smoothness")))(
                   info.get("first_stage", info)), **cmp}
        out["resolutions"].append(row)
        fits[label] = f
        print(f"{label:16s} {s:5.1f} s  relerr {f.relerr_percent:6.2f}%  order {info['harmonics']:3d} "
              f"(resolvable {info['resolvable_order']})  smoothness {row['smoothness']:.0e}  "
              f"vs map a: r {cmp['correlation']:.3f} (best {cmp['correlation_at_best_shift']:.3f} at "
              f"{cmp['best_shift_counts']} counts), RMS diff {cmp['rms_difference_over_half_range']:.3f} of its "
              f"half range, scale {cmp['scale_of_measured_on_map']:.2f}, std {cmp['map_std_a']:.3f} A")
        print("    by order (amplitude identified / measured [A], phase difference [deg]): " + ", ".join(
            f"{k}: {o['amplitude_map_a']:.3f}/{o['amplitude_measured_a']:.3f} {o['phase_difference_deg']:+.0f}"
            for k, o in cmp["orders"].items()))
    every = max((r for r in out["resolutions"] if "|v|" not in r["label"]), key=lambda r: r["correlation"])["label"]
    best = max((r for r in out["resolutions"] if ", |v|" not in r["label"]), key=lambda r: r["correlation"])["label"]
    f_map = fits[best]
    out["best"] = best
    if not a.quick:
        for label in ("no map", every, best):
            t0 = time.perf_counter()
            if label == "no map":
                cv = cross_validate(recs, folds=5, model="static", terms=("viscous", "asymmetry"), **PROTOCOL)
            else:
                info = fits[label].protocol_options
                two = info["map"].get("first_stage")
                kw = {"map_harmonics": info["map"]["harmonics"],
                      **({"map_points": info["map"]["points"]} if "points" in info["map"] else {}),
                      **({"map_max_speed": two["max_speed"]} if two else {"map_smoothness": "folds"})}
                cv = cross_validate(recs, folds=5, model="static", terms=TERMS, map_period_m=2 * math.pi, **kw,
                                    **PROTOCOL)
            out["folds"][label] = {**cv.to_dict(), "seconds_total": time.perf_counter() - t0}
            print(f"held out, 5 folds of 10 runs, {label}: mean {cv.mean:.2f}% (worst {cv.worst:.2f}%, se "
                  f"{cv.se:.2f}) in {time.perf_counter() - t0:.0f} s")
    import frictionlab as fl

    table_a = fl.Terms(map_period_m=2 * math.pi, map_table_n=tuple(va - va.mean()))
    plant_a = with_map(f_map.plant, table_a)
    out["compensated"] = {"with_map_relerr_percent": comp_prediction(f_map.plant, comp),
                          "no_map_relerr_percent": comp_prediction(plain.plant, comp),
                          "map_a_in_its_place_relerr_percent": comp_prediction(plant_a, comp), "map": best}
    out["uncompensated_with_map_a_relerr_percent"] = comp_prediction(plant_a, recs)
    print(f"compensated file predicted by the uncompensated model ({best}): relerr "
          f"{out['compensated']['with_map_relerr_percent']:.2f}% with the map, "
          f"{out['compensated']['no_map_relerr_percent']:.2f}% without, "
          f"{out['compensated']['map_a_in_its_place_relerr_percent']:.2f}% with map a in its place; the "
          f"uncompensated file with map a in its place: {out['uncompensated_with_map_a_relerr_percent']:.2f}% "
          f"(the fit: {f_map.relerr_percent:.2f}%)")
    pos, held = standstill(d / "spinup_3_comp.csv")
    mine = f_map.plant.friction.terms.map_at(pos * 2 * math.pi / COUNTS_PER_REV)
    ref = np.interp(np.mod(pos, COUNTS_PER_REV), pa, va, period=COUNTS_PER_REV)
    out["held_at_standstill"] = {"samples": int(len(held)), "positions_16_count_bins": int(len(np.unique(
        np.mod(np.rint(pos).astype(int), COUNTS_PER_REV) // 16))), "correlation_with_map": float(
        np.corrcoef(held, mine)[0, 1]), "correlation_with_map_a": float(np.corrcoef(held, ref)[0, 1]),
        "held_std_a": float(np.std(held)), "map_std_a": float(np.std(mine))}
    h = out["held_at_standstill"]
    print(f"the drive's held map at standstill ({h['samples']} samples, {h['positions_16_count_bins']} positions): "
          f"correlation {h['correlation_with_map']:.3f} with the identified map, {h['correlation_with_map_a']:.3f} "
          f"with map a")
    plants = {"identified map": f_map.plant, "map a (measured, mean removed)": plant_a,
              "friction alone": plain.plant}
    rows = breakaway(recs, plants)
    out["breakaway"] = rows
    print("runs from rest simulated under their measured iq: travel [counts] (spins: over a revolution)")
    print("  run  command  record        " + "".join(f"{n[:24]:>26s}" for n in plants))
    for r in rows:
        print(f"  {r['run']:3d}  {r['command_a']:+.2f} A  {r['travel_counts']:9.1f} {'S' if r['spins'] else ' '}  "
              + "".join(f"{r[n]['travel_counts']:24.1f} {'S' if r[n]['spins'] else ' '}" for n in plants))
    for n in plants:
        right = sum(r[n]["spins"] == r["spins"] for r in rows)
        still = [r for r in rows if not r["spins"] and not r[n]["spins"] and abs(r["command_a"]) >= 0.2]
        err = np.median([abs(r[n]["travel_counts"] - r["travel_counts"]) for r in still]) if still else float("nan")
        out.setdefault("breakaway_summary", {})[n] = {"spin_right": right, "runs": len(rows),
                                                      "median_rest_error_counts": float(err)}
        print(f"  {n}: spins right in {right} of {len(rows)} runs; where both stay in the detent (|I| >= 0.2 A), the "
              f"rest position's median error {err:.1f} counts")
    if a.out:
        d_out = Path(a.out)
        d_out.mkdir(parents=True, exist_ok=True)
        (d_out / "summary.json").write_text(json.dumps(out, indent=1) + "\n")
        figure(d_out / "maps.png", xa, va, {label: f.plant.friction.terms.map_at(xa) for label, f in fits.items()
                                            if label in (every, best)}, rows)
        print(f"wrote {d_out / 'summary.json'} and {d_out / 'maps.png'}")


def figure(path, xa, va, maps, rows):
    """Map a against the identified maps over a revolution and around the detent the runs start in,
    and each run's rest position against its command (the record's and the simulations')."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    counts = xa * COUNTS_PER_REV / (2 * math.pi)
    fig, ax = plt.subplots(3, 1, figsize=(10, 10))
    for a_, lo, hi in ((ax[0], 0, COUNTS_PER_REV), (ax[1], 600, 2200)):
        m = (counts >= lo) & (counts <= hi)
        a_.plot(counts[m], va[m] - va.mean(), "k", lw=1.2, label="map a, measured holding current (mean removed)")
        for label, v in maps.items():
            a_.plot(counts[m], v[m], lw=1, label=f"identified from the uncompensated spin-ups: {label}")
        a_.set_xlabel("position [counts, 8192 a revolution]")
        a_.set_ylabel("map [A]")
        a_.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    ax[1].set_title("around the detent the runs from rest start in (1150 counts)", fontsize=9)
    names = [k for k in rows[0] if isinstance(rows[0][k], dict)]
    for n, mk in zip(["record"] + names, "os^v"):
        rest = [r["travel_counts"] if n == "record" else r[n]["travel_counts"] for r in rows]
        ax[2].plot([r["command_a"] for r in rows], np.clip(rest, -800, 800), mk, ms=5, label=n, alpha=0.8)
    ax[2].set_xlabel("commanded current [A] (runs 0-16, from rest)")
    ax[2].set_ylabel("travel in the run [counts], clipped at ±800 (spun)")
    ax[2].legend(fontsize=8)
    ax[2].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
