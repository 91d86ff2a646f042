"""The model-based compensator: eq. (20)'s feedback plus the friction of a known dynamic model."""
import json
import re

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.io import plant_to_dict
from frictionlab.cli import main

PLANT = fl.Plant.paper()
ENCODER = dict(sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity="difference"))


@pytest.fixture(scope="module")
def adapted(paper_adaptation):
    return paper_adaptation[0]


def test_with_the_true_model_it_beats_the_adaptive_compensator_and_matches_the_oracle(adapted):
    rms = {name: fl.track(PLANT, c, fl.Triangle(), t_end_s=4.0).rms_second_half() for name, c in
           [("adaptive", adapted), ("oracle", fl.Oracle()), ("model-based", fl.ModelBased.from_plant(PLANT))]}
    # measured: 6.8e-8, 7.3e-9 and 4.5e-11 m: reading the model at each sample's middle beats the oracle,
    # which holds the friction of the sample's start
    assert rms["model-based"] < rms["adaptive"] / 3
    assert rms["model-based"] < 2 * rms["oracle"]


def test_with_a_10_nm_encoder_the_desired_drive_stays_near_the_oracle(adapted):
    rms = {name: fl.track(PLANT, c, fl.Triangle(), t_end_s=4.0, **ENCODER).rms_second_half() for name, c in
           [("adaptive", adapted), ("oracle", fl.Oracle()),
            ("desired", fl.ModelBased.from_plant(PLANT)),
            ("measured", fl.ModelBased.from_plant(PLANT, follow="measured"))]}
    # measured: 5.0e-8, 1.2e-8, 1.4e-8 and 5.3e-8 m: the measured drive carries the encoder's counts
    assert rms["desired"] < 2 * rms["oracle"] < rms["adaptive"]
    assert rms["desired"] < rms["measured"]


def test_a_wrong_model_costs_what_its_friction_error_costs():
    """With a model of half the true friction, the compensator is between PD and the true model."""
    f = PLANT.friction
    half = fl.GMS(stiffness_n_per_m=f.stiffness_n_per_m, alpha=f.alpha, c_n_per_s=f.c_n_per_s,
                  stribeck=fl.ExponentialStribeck(coulomb_n=0.1, static_n=0.525,
                                                  stribeck_velocity_m_per_s=f.stribeck.stribeck_velocity_m_per_s,
                                                  shape=f.stribeck.shape))
    rms = [fl.track(PLANT, c, fl.Triangle(), t_end_s=4.0).rms_second_half()
           for c in (fl.ModelBased.from_plant(PLANT), fl.ModelBased(friction=half), fl.PID.paper_pd())]
    assert rms[0] < rms[1] < rms[2]


def test_bad_gains_and_drives_are_named():
    with pytest.raises(fl.ParameterError, match="mass_kg"):
        fl.ModelBased(friction=PLANT.friction, mass_kg=-1.0)
    with pytest.raises(fl.ParameterError, match="kappa"):
        fl.ModelBased.from_plant(PLANT, kappa=float("nan"))
    with pytest.raises(fl.InputError, match="follow"):
        fl.ModelBased.from_plant(PLANT, follow="sideways")
    with pytest.raises(TypeError, match="friction"):
        fl.ModelBased(friction="gms")


def test_the_old_drive_keyword_still_works_with_a_deprecation_warning():
    with pytest.warns(DeprecationWarning, match="follow"):
        old = fl.ModelBased.from_plant(PLANT, drive="measured")
    assert old == fl.ModelBased.from_plant(PLANT, follow="measured")


def test_track_cli_model_based_from_a_parameter_file(tmp_path, capsys):
    params = tmp_path / "p.json"
    params.write_text(json.dumps(plant_to_dict(PLANT)))
    out = tmp_path / "o.csv"
    assert main(["track", "--controller", "model-based", "--friction-params", str(params), "--reference", "triangle",
                 "--out", str(out)]) == 0
    # the command runs what the API runs (the model from the file, the triangle's default length), and
    # with its own plant's model the compensator is at the integrator's floor, far below PD's 1e-5 m
    printed = float(re.search(r"second half ([0-9.e+-]+) m", capsys.readouterr().out).group(1))
    want = fl.track(PLANT, fl.ModelBased.from_plant(PLANT), fl.Triangle(),
                    t_end_s=fl.REFERENCE_T_END["triangle"]).rms_second_half()
    assert printed == pytest.approx(want, rel=1e-3) and printed < 1e-9
    # the options belong to the model-based controller alone
    assert main(["track", "--controller", "pid", "--friction-params", str(params), "--reference", "triangle",
                 "--out", str(out)]) == 2
    assert ("only the adaptive-identified, feedforward, friedland-park, model-based, model-based-dob, "
            "adaptive-model and lugre-observer controllers use it") in capsys.readouterr().err


def test_a_parameter_file_for_an_unknown_model_or_with_another_models_keys_is_refused(tmp_path, capsys):
    params = tmp_path / "p.json"
    out = tmp_path / "o.csv"
    d = plant_to_dict(PLANT)
    d["friction"]["model"] = "karnopp"
    params.write_text(json.dumps(d))
    assert main(["track", "--controller", "model-based", "--friction-params", str(params), "--reference", "triangle",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "'karnopp'" in err and all(f"'{m}'" in err for m in ("gms", "lugre", "dahl", "elasto-plastic",
                                                                "maxwell-slip"))
    d["friction"]["model"] = "lugre"  # GMS's keys under LuGre's name
    params.write_text(json.dumps(d))
    assert main(["track", "--controller", "model-based", "--friction-params", str(params), "--reference", "triangle",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "model 'lugre'" in err and "unknown key" in err
