"""Identification: friction models (and a mass) from records.

* :mod:`.steady`: Stribeck curves from steady-state (speed, friction) pairs;
* :mod:`.motion`: a model from a displacement/friction record (``t,x,friction``);
* :mod:`.selection`: every model of the family from such a record, and their comparison; the search
  spaces, keyed by the model's kind;
* :mod:`.rig`: a GMS model and the mass from a rig's ``t,x,u`` (the kernel method);
* :mod:`.inverse`: any model, its terms and the mass from a stage's ``t,x,u`` by inverse dynamics
  (the protocol method, :mod:`.protocol`), and :mod:`.compare`, every model on one record;
  :mod:`.linear`, the models linear in their parameters (IDIM-LS).

One engine under all of them (:mod:`.engine`: the batch of model runs, the finite-difference
Jacobian, the least-squares driver, the swarm), one check of a record (:mod:`.record`), one set of
error measures (:mod:`.metrics`), one result base (:mod:`.result`).
"""
from .compare import compare_on_record
from .inverse import TERM_NAMES, InverseFit, identify_inverse
from .prediction import Prediction, predict_force
from .linear import IdimFit, idim_ls
from .metrics import mae, nrms, relerr, rms
from .motion import identify_gms, read_motion_csv, smooth_displacement
from .protocol import Protocol, protocol
from .record import SAMPLING_TOLERANCE, Record, check_columns, sample_period
from .result import Fit, IdentificationResult
from .rig import RigIdentification, identify_from_rig, read_rig_csv
from .selection import MODEL_NAMES, compare_models, identify_model
from .spaces import SEARCH_SPACES, search_space
from .steady import (PAPER_FIT_INTERVAL_M_PER_S, PAPER_FIT_SAMPLES, fit_exponential_stribeck, fit_polynomial,
                     fit_polynomial_stribeck)

__all__ = ["fit_polynomial", "fit_polynomial_stribeck", "fit_exponential_stribeck", "PAPER_FIT_INTERVAL_M_PER_S",
           "PAPER_FIT_SAMPLES", "identify_gms", "IdentificationResult", "Fit", "read_motion_csv",
           "smooth_displacement", "identify_model", "compare_models", "MODEL_NAMES", "SEARCH_SPACES", "search_space",
           "identify_from_rig", "RigIdentification", "read_rig_csv", "identify_inverse", "predict_force",
           "InverseFit", "Prediction", "TERM_NAMES", "compare_on_record", "Record", "SAMPLING_TOLERANCE",
           "check_columns", "sample_period", "Protocol", "protocol", "IdimFit", "idim_ls", "relerr", "nrms", "rms",
           "mae"]
