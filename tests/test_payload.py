"""A payload change (the mass stepping during a run): exact across the change, in every run, in
parameter files, and refused with a named error where it cannot apply."""
import json

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.io import load_plant, plant_to_dict


def _plant(payload=None, model=None):
    return fl.Plant(1.0, model or fl.GMS.paper(), payload=payload)


@pytest.mark.parametrize("model", [fl.GMS.paper(), fl.LuGre.benchmark()], ids=["gms", "lugre"])
def test_a_run_across_the_change_is_the_two_runs_joined_there(model):
    """Under a constant force, the run with the mass stepping at 0.25 s equals a run of the first
    plant to 0.25 s continued, from its final state (velocity and friction states included), by a run
    of the heavier plant: the state is continuous, the mass changes, nothing else."""
    u, tp, dt = 2.0, 0.25, 1e-4
    whole = fl.simulate(_plant(fl.Payload(time_s=tp, added_mass_kg=0.5), model), u, t_end_s=0.5, dt_s=dt)
    first = fl.simulate(_plant(None, model), u, t_end_s=tp, dt_s=dt)
    start = fl.InitialState(x_m=float(first.x[-1]), v_m_per_s=float(first.v[-1]), states=list(first.states[:, -1]))
    second = fl.simulate(fl.Plant(1.5, model), u, t_end_s=0.25, dt_s=dt, initial=start)
    k = len(first.x) - 1
    assert whole.time[k] == pytest.approx(tp, abs=1e-15)
    np.testing.assert_allclose(whole.x[: k + 1], first.x, rtol=0, atol=1e-15)
    np.testing.assert_allclose(whole.x[k:], second.x, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(whole.v[k:], second.v, rtol=1e-12, atol=1e-13)
    # the acceleration steps by the mass ratio at the change, the velocity does not
    a_before = (whole.v[k] - whole.v[k - 1]) / dt
    a_after = (whole.v[k + 1] - whole.v[k]) / dt
    assert 0.6 < a_after / a_before < 0.72  # about 1/1.5, the friction changing a little over a step


def test_a_heavier_load_in_closed_loop_shows_in_the_error_after_the_change():
    """PD on the triangle: a +50% load at mid-run (the gains unchanged) raises the second half's
    tracking error against the unloaded run, and leaves the first half's untouched."""
    pd = fl.PID.paper_pd()
    base = fl.track(_plant(), pd, fl.Triangle(), t_end_s=4.0)
    loaded = fl.track(_plant(fl.Payload(time_s=2.0, added_mass_kg=0.5)), pd, fl.Triangle(), t_end_s=4.0)
    half = base.time < 2.0
    assert np.array_equal(loaded.error[half], base.error[half])
    rms = lambda e: float(np.sqrt(np.mean(e ** 2)))
    assert rms(loaded.error[~half]) != rms(base.error[~half])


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
    with pytest.raises(fl.InputError, match="payload time_s"):
        fl.simulate(_plant(fl.Payload(time_s=5.0, added_mass_kg=0.5)), 1.0, t_end_s=1.0)
