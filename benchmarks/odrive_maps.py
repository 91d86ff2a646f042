"""The ODrive motor's measured holding-current maps against each other and against the map the drive
held in its compensated spin-ups (the cogging issue's item 2, the part that needs no identified map):
how repeatable the maps are, which orders of a revolution they hold, and what the drive added.

    python benchmarks/odrive_maps.py --dir DIR/odrive

DIR/odrive holds G. Chen's measurements (github.com/gchenfc/ODrive, analysis/cogging_torque/, commit
54611550, MIT licence, ODrive Robotics; not shipped with frictionlab): `cogging_map_<trial>_<step>.csv`
(position_counts 0–8191 every `step` counts, holding_current_a) and `spinup_3_comp.csv` (the spin-ups
with the drive's anticogging on: run, set_current_a, t_s, position_counts, iq_a; runs 2k and 2k+1
command +I and −I). Prints, for each map against trial a (at the same 16-count positions): the
correlation and the RMS difference over a's amplitude, at the shift (a multiple of 16 counts) that
correlates best; the orders of a revolution carrying 90% of a's variance; and, from the compensated
spin-ups at standstill (no count moved over 20 ms), iq − the command against map a at the same
positions.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from frictionlab.io import read_csv_columns

CPR = 8192


def load_map(path):
    c = read_csv_columns(path, ["position_counts", "holding_current_a"])
    return c["position_counts"].astype(int), c["holding_current_a"]


def compare(a, b):
    """(shift [counts], correlation, RMS difference / a's peak-to-peak / 2) of b against a, both on
    the same grid, at the circular shift of b that correlates best."""
    best = None
    for s in range(len(a)):
        r = float(np.corrcoef(a, np.roll(b, s))[0, 1])
        if best is None or r > best[1]:
            best = (s, r)
    s, r = best
    d = np.roll(b, s) - a
    return s, r, float(np.sqrt(np.mean(d ** 2)) / (0.5 * np.ptp(a)))


def standstill(path):
    """(positions [counts], iq - command [A]) of a spin-up file where no count moved over 20 ms."""
    c = read_csv_columns(path, ["run", "set_current_a", "t_s", "position_counts", "iq_a"])
    cmd = c["set_current_a"] * np.where(c["run"] % 2 == 0, 1.0, -1.0)
    held, pos = [], []
    for run in np.unique(c["run"]):
        m = np.flatnonzero(c["run"] == run)
        t, x = c["t_s"][m], c["position_counts"][m]
        for j in range(len(m)):
            w = (t >= t[j] - 0.01) & (t <= t[j] + 0.01)
            if np.ptp(x[w]) < 1.0:  # no count moved over 20 ms
                held.append(c["iq_a"][m[j]] - cmd[m[j]])
                pos.append(x[j])
    return np.array(pos), np.array(held)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", required=True, help="the folder of the ODrive CSVs")
    a = ap.parse_args()
    d = Path(a.dir)
    pa, va = load_map(d / "cogging_map_a_4.csv")
    print(f"map a (step 4): {len(va)} points, {va.min():.3f} to {va.max():.3f} A, std {va.std():.3f} A, "
          f"mean {va.mean():.3f} A")
    spec = np.abs(np.fft.rfft(va - va.mean())) ** 2
    order = np.argsort(spec)[::-1]
    cum = np.cumsum(spec[order]) / spec.sum()
    top = order[: int(np.searchsorted(cum, 0.9)) + 1]
    print(f"orders of a revolution holding 90% of map a's variance: {sorted(int(k) for k in top)}")
    a16 = va[::4]
    for name in ("a_16", "b_16", "c_16", "d_16", "a_4_interp"):
        p, v = load_map(d / f"cogging_map_{name}.csv")
        v16 = v[::16] if name == "a_4_interp" else v
        s, r, rel = compare(a16, v16)
        print(f"map {name:10s} against a: shift {s * 16:5d} counts, correlation {r:.3f}, RMS difference "
              f"{rel:.3f} of a's half range")
    # the compensated spin-ups at standstill: iq - command, against map a
    pos, held = standstill(d / "spinup_3_comp.csv")
    if len(held) == 0:
        print("no standstill samples in the compensated spin-ups")
        return
    k = np.mod(np.rint(pos).astype(int), CPR)
    ref = np.interp(k, pa, va, period=CPR)
    r = float(np.corrcoef(held, ref)[0, 1])
    fit = np.polyfit(ref, held, 1)
    print(f"compensated spin-ups at standstill: {len(held)} samples at {len(np.unique(k // 16))} positions "
          f"(of 512 16-count bins); iq - command {held.min():.3f} to {held.max():.3f} A; against map a at "
          f"the same counts: correlation {r:.3f}, held = {fit[0]:.3f} map a + {fit[1]:.3f} A")


if __name__ == "__main__":
    main()
