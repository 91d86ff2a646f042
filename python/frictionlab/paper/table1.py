"""Table I: initial, converged and LS/true parameter values, ours beside the paper's."""
from __future__ import annotations

from pathlib import Path


PAPER = {
    "beta": {"initial": [0.3, 0.0, 0.0, 0.0], "converged": [0.8845, -482.2020, 1.31e5, -1.24e7],
             "ls_true": [0.9200, -516.1794, 1.37e5, -1.24e7]},
    "k": {"initial": [1.50e4, 1.05e4, 0.75e4, 0.45e4], "converged": [0.86e4, 0.66e4, 0.45e4, 0.32e4],
          "ls_true": [1.00e4, 0.70e4, 0.50e4, 0.30e4]},
}


def compute(initial_beta, initial_k, converged_beta, converged_k, ls_beta, true_k) -> list:
    """One row per parameter: ours (initial, converged, LS/true) and the paper's, with relative differences."""
    rows = []
    ours = {"beta": (initial_beta, converged_beta, ls_beta), "k": (initial_k, converged_k, true_k)}
    for group, unit in (("beta", ""), ("k", " [N/m]")):
        ini, conv, ls = ours[group]
        for j in range(4):
            pc, pl = PAPER[group]["converged"][j], PAPER[group]["ls_true"][j]
            rows.append({"parameter": f"{'β' if group == 'beta' else 'k'}_{j + 1}{unit}", "initial": float(ini[j]),
                         "converged_ours": float(conv[j]), "ls_true_ours": float(ls[j]),
                         "converged_paper": pc, "ls_true_paper": pl,
                         "converged_rel_diff": float(conv[j] / pc - 1), "ls_true_rel_diff": float(ls[j] / pl - 1),
                         "converged_vs_ls_true_ours": float(conv[j] / ls[j] - 1)})
    return rows


def write(rows: list, folder: Path) -> None:
    """table1.csv and table1.md."""
    import csv

    keys = list(rows[0])
    with (folder / "table1.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, keys)
        w.writeheader()
        w.writerows(rows)
    lines = ["| parameter | initial | converged (ours) | LS/true (ours) | converged (paper) | LS/true (paper) | "
             "ours vs paper: converged | ours vs paper: LS/true |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['parameter']} | {r['initial']:.4g} | {r['converged_ours']:.4g} | {r['ls_true_ours']:.4g} | "
                     f"{r['converged_paper']:.4g} | {r['ls_true_paper']:.4g} | {100 * r['converged_rel_diff']:+.1f}% | "
                     f"{100 * r['ls_true_rel_diff']:+.2f}% |")
    (folder / "table1.md").write_text("\n".join(lines) + "\n")
