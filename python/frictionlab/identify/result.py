"""What an identification returns: a :class:`Fit` (the fitted model, its figures, ``to_dict`` in the
parameter-file layout of docs/parameters.md and ``save``), whichever method made it.

* :class:`IdentificationResult`: a friction model from ``t,x,friction`` (:func:`identify_gms`,
  :func:`identify_model`);
* :class:`frictionlab.identify.rig.RigIdentification`: and a mass from ``t,x,u`` by the kernel method;
* :class:`frictionlab.identify.inverse.InverseFit`: and a mass and terms by inverse dynamics;
* :class:`frictionlab.identify.linear.IdimFit`: a model linear in its parameters.

Each fills :meth:`Fit.to_dict` with its own fields; saving, the JSON layout and the intervals' form
(``name -> (low, high)``, 95%) are the base's.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Tuple

from ..models.friction import GMS

__all__ = ["Fit", "IdentificationResult", "interval95"]


def interval95(value: float, std: float) -> Tuple[float, float]:
    """``value ± 1.96 std``: the 95% interval of a normally distributed estimate."""
    return (value - 1.96 * std, value + 1.96 * std)


class Fit:
    """The base of every identification's result: :meth:`to_dict` (each kind's) and :meth:`save`."""

    def to_dict(self) -> dict:  # pragma: no cover - each kind defines its own
        raise NotImplementedError

    def save(self, path) -> Path:
        """Write :meth:`to_dict` as JSON (a parameter file every command loads)."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=2))
        return path


@dataclass(frozen=True)
class IdentificationResult(Fit):
    """An identified GMS model and its fit.

    Attributes
    ----------
    model : GMS, or another friction model (:func:`frictionlab.identify_model`)
    rms_error_n : float
        RMS force error on the data it was fitted to [N].
    normalised_rms_error : float
        ``rms_error_n`` divided by the force range of that data.
    heldout_rms_error_n, heldout_normalised_rms_error : float or None
        The same on a second data set, when one was given.
    method : str
    evaluations : int
    seconds : float
    smooth_s : float
        The smoothing window the model was driven with.
    parameters : int or None
        How many free parameters the search fitted (GMS with N blocks: N stiffnesses, N − 1
        fractions, C and the curve's four).
    """

    model: object
    rms_error_n: float
    normalised_rms_error: float
    heldout_rms_error_n: Optional[float]
    heldout_normalised_rms_error: Optional[float]
    method: str
    evaluations: int
    seconds: float
    smooth_s: float = 0.0
    parameters: Optional[int] = None

    def to_dict(self) -> dict:
        """The PARAMS.json layout (accepted by ``frictionlab simulate --params``): for GMS the compact
        layout ``identify`` has always written; for another model its ``[friction]`` table with the
        fit's figures under ``fit``."""
        m = self.model
        if not isinstance(m, GMS):
            fit = {"rms_error": self.rms_error_n, "normalised_rms_error": self.normalised_rms_error,
                   "method": self.method, "evaluations": self.evaluations, "smooth_s": self.smooth_s}
            if self.heldout_rms_error_n is not None:
                fit["heldout_rms_error"] = self.heldout_rms_error_n
                fit["heldout_normalised_rms_error"] = self.heldout_normalised_rms_error
            return {"friction": m.to_dict(), "fit": fit}
        s = m.stribeck
        d = {"k": list(m.stiffness_n_per_m), "alpha": list(m.alpha), "C": m.c_n_per_s,
             "stribeck": {"F_C": s.coulomb_n, "F_S": s.static_n, "V_S": s.stribeck_velocity_m_per_s, "sigma_S": s.shape},
             "rms_error": self.rms_error_n, "normalised_rms_error": self.normalised_rms_error,
             "method": self.method, "evaluations": self.evaluations, "smooth_s": self.smooth_s}
        if self.heldout_rms_error_n is not None:
            d["heldout_rms_error"] = self.heldout_rms_error_n
        return d
