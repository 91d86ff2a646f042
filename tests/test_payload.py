"""A payload change (the mass stepping during a closed-loop run), in parameter files, and refused with
a named error where it cannot apply. That a run across the change is the two runs joined there, to
1e-12, is checked in Rust (crates/frictionlab-sim/tests/integration/payload.rs)."""
import json

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.io import load_plant, plant_to_dict


def _plant(payload=None, model=None):
    return fl.Plant(1.0, model or fl.GMS.paper(), payload=payload)


def test_a_heavier_load_in_closed_loop_shows_in_the_error_after_the_change():
    """PD on the triangle: a +50% load at mid-run (the gains unchanged) leaves the first half's tracking
    error untouched, and after the change the heavier plant lags by the force its extra inertia needs:
    where the reference accelerates, the error grows by Δm·a/k_p on average (the quasi-static reading
    of a PD loop; the friction's share and the loop's transients make it inexact: 20% allowed, measured
    1.14e-6 m against Δm·a/k_p = 1.25e-6 m). The RMS error alone does not show it: it is friction's, and
    the load moves it by half a percent (downwards)."""
    pd = fl.PID.paper_pd()
    added = 0.5
    base = fl.track(_plant(), pd, fl.Triangle(), t_end_s=4.0)
    loaded = fl.track(_plant(fl.Payload(time_s=2.0, added_mass_kg=added)), pd, fl.Triangle(), t_end_s=4.0)
    half = base.time < 2.0
    assert np.array_equal(loaded.error[half], base.error[half])
    kp = pd.linear_gains(_plant())[0]
    accelerating = ~half & (np.abs(base.a_ref) > 0)
    lag = np.mean((loaded.error - base.error)[accelerating] * np.sign(base.a_ref[accelerating]))
    want = added * np.abs(base.a_ref[accelerating]).mean() / kp
    assert lag == pytest.approx(want, rel=0.2)


def test_a_payload_is_read_and_written_by_parameter_files(tmp_path):
    plant = _plant(fl.Payload(time_s=1.5, added_mass_kg=0.25))
    path = tmp_path / "p.json"
    path.write_text(json.dumps(plant_to_dict(plant)))
    back = load_plant(path)
    assert back.payload == plant.payload and back.mass_at(2.0) == 1.25


@pytest.mark.parametrize("payload, message", [
    (dict(time_s=1.0, added_mass_kg=-1.0), "payload added_mass_kg"),
    (dict(time_s=-1.0, added_mass_kg=0.5), "payload time_s"),
    (dict(time_s=float("nan"), added_mass_kg=0.5), "payload time_s"),
])
def test_a_payload_that_cannot_be_is_a_named_error(payload, message):
    with pytest.raises(fl.ParameterError, match=message):
        _plant(fl.Payload(**payload))


def test_a_payload_outside_the_run_is_a_named_error():
    with pytest.raises(fl.InputError, match="payload time_s"):
        fl.track(_plant(fl.Payload(time_s=5.0, added_mass_kg=0.5)), fl.PID.paper_pd(), fl.Triangle(), t_end_s=4.0)
    # an open-loop run holds the mass fixed
    with pytest.raises(fl.InputError, match="open-loop run holds the mass fixed"):
        fl.simulate(_plant(fl.Payload(time_s=0.5, added_mass_kg=0.5)), 1.0, t_end_s=1.0)
