"""The uncertainty of an inverse-dynamics fit (:mod:`.inverse`): the mass's standard deviation with the
model's parameters free too and its partner coordinate, and the model's parameters' standard
deviations from the variable-projection Jacobian by the delta method."""
from __future__ import annotations

import math
from typing import Dict

import numpy as np

from .._errors import InputError
from .engine import fd_jacobian

__all__ = ["joint_mass_std", "model_values", "model_std"]


def joint_mass_std(train_frictions, q, active, W, mass_index: int, s2: float):
    """The mass's standard deviation with the model's parameters free as well: ``s² (JᵀJ)⁺`` of the
    residual ``y − F_θ − W β`` over (θ, β) jointly (columns equilibrated first, as the rig's intervals
    do), where the linear parameters' own ``std`` holds θ fixed; and the index into ``active`` of the
    coordinate whose holding narrows it most (the mass's partner). ``(None, None)`` if no probe of θ
    was valid."""
    dF, _ = fd_jacobian(train_frictions, q, W.shape[0])
    J = np.column_stack([-dF[:, active], -W])
    d = len(active)

    def mass_var(cols):
        Jc = J[:, cols]
        norms = np.linalg.norm(Jc, axis=0)
        seen = norms > 0
        m = cols.index(d + mass_index)
        if not seen[m]:
            return None
        Js = Jc[:, seen] / norms[seen]
        inner = np.linalg.pinv(Js.T @ Js) / np.outer(norms[seen], norms[seen])
        k = int(np.flatnonzero(np.flatnonzero(seen) == m)[0])
        return max(s2 * inner[k, k], 0.0)

    every = list(range(J.shape[1]))
    joint = mass_var(every)
    if joint is None:
        return None, None
    without = [mass_var([c for c in every if c != j]) for j in range(d)]
    partner = min(range(d), key=lambda j: without[j], default=None) if d else None
    return float(math.sqrt(joint)), partner


def model_values(m) -> Dict[str, float]:
    """A model's searched parameters by name (a per-element one by element, the curve's as
    ``stribeck.NAME``), its viscous term (fitted linearly) and its choices left out."""
    out: Dict[str, float] = {}
    for p in m.parameters():
        v = getattr(m, p.name)
        if p.name == "viscous_n_s_per_m" or v is None or p.shape == "choice":
            continue
        if p.shape == "per-element":
            out.update({f"{p.name}[{i}]": float(x) for i, x in enumerate(v)})
        elif p.shape == "curve":
            out.update({f"stribeck.{k}": float(x) for k, x in v.to_dict().items()
                        if isinstance(x, (int, float)) and not isinstance(x, bool)})
        else:
            out[p.name] = float(v)
    return out


def model_std(red, q, J, s2, active):
    """The model's parameters at the optimum and their standard deviations: the variable-projection
    Jacobian ``J`` (the residual with the linear parameters re-solved, so its covariance
    ``s² (JᵀJ)⁺`` is the nonlinear parameters' own) over the ``active`` coordinates (those at a bound
    are held there), mapped from the search coordinates to each parameter by the delta method
    (central differences of the coordinates' map)."""
    base = model_values(red.model(q))
    J = J[:, active]
    cov = s2 * np.linalg.pinv(J.T @ J)
    cols = []
    for j in active:
        h = 1e-6 * max(1.0, abs(q[j]))
        qp, qm = q.copy(), q.copy()
        qp[j] += h
        qm[j] -= h
        try:
            vp, vm = model_values(red.model(qp)), model_values(red.model(qm))
            cols.append([(vp[k] - vm[k]) / (2 * h) for k in base])
        except (ValueError, InputError):
            cols.append([0.0] * len(base))
    G = np.array(cols).T if cols else np.zeros((len(base), 0))
    var = np.einsum("ij,jk,ik->i", G, cov, G) if len(base) else np.zeros(0)
    return base, {k: float(math.sqrt(max(v, 0.0))) for k, v in zip(base, var)}
