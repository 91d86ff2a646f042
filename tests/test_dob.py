"""The disturbance observer: the recorded forces of a run reproduced by an independent implementation
of its equations (Python, sharing no code with the core), its exact second-order discretisation, and
its bad inputs."""
import math

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main


def _replay_first_order(r, kp, kd, mn, w, ts):
    """u_k = kp e + kd de + mn a_ref + d_k from the run's recorded measurements, by the equations alone."""
    e_w = math.exp(-w * ts)
    xi, u_prev, out = 0.0, 0.0, []
    for k in range(len(r.time)):
        v = r.v_measured[k]
        xi = e_w * xi + (1.0 - e_w) * (u_prev + mn * w * v)
        d = xi - mn * w * v
        u = kp * (r.x_ref[k] - r.x_measured[k]) + kd * (r.v_ref[k] - v) + mn * r.a_ref[k] + d
        out.append(u)
        u_prev = u
    return np.array(out)


def _replay_second_order(r, kp, kd, mn, w, ts):
    """The binomial Q = W^2/(s+W)^2 as a state space in (xi, x2), inputs (u, v) held over the sample,
    discretised here by scipy's matrix exponential of the augmented system (not the core's formulas)."""
    from scipy.linalg import expm

    A = np.array([[-w, 0.0], [w, -w]])
    B = np.array([[w, mn * w * w], [0.0, -mn * w * w]])
    M = np.zeros((4, 4))
    M[:2, :2], M[:2, 2:] = A * ts, B * ts
    E = expm(M)
    Phi, Gam = E[:2, :2], E[:2, 2:]
    z, u_prev, out = np.zeros(2), 0.0, []
    for k in range(len(r.time)):
        v = r.v_measured[k]
        z = Phi @ z + Gam @ np.array([u_prev, v])
        u = kp * (r.x_ref[k] - r.x_measured[k]) + kd * (r.v_ref[k] - v) + mn * r.a_ref[k] + z[1]
        out.append(u)
        u_prev = u
    return np.array(out)


@pytest.mark.parametrize("sensing", [None, fl.Sensing(encoder_resolution_m=1e-8, velocity="difference")])
def test_the_recorded_forces_are_the_equations_first_order(sensing):
    plant = fl.Plant.paper()
    dob = fl.DOB.for_plant(plant, cutoff_rad_per_s=3000.0)
    r = fl.track(plant, dob, fl.Triangle(), t_end_s=4.0, sensing=sensing)
    u = _replay_first_order(r, 4e4, 200.0, plant.mass_kg, 3000.0, 1e-4)
    err = np.abs(u - r.u_command)
    # relative to each force, with the forces' scale as the floor where a force crosses zero
    assert np.all(err <= 1e-12 * np.maximum(np.abs(u), np.abs(u).max() * 1e-3)), err.max()
    assert np.allclose(r.terms["disturbance"], r.u_command - r.terms["p"] - r.terms["d"] - r.terms["feedforward"],
                       rtol=0, atol=1e-12)


def test_the_second_order_observer_is_its_zoh_state_space():
    plant = fl.Plant.paper()
    dob = fl.DOB.for_plant(plant, cutoff_rad_per_s=2000.0, order=2)
    r = fl.track(plant, dob, fl.Triangle(), t_end_s=1.0)
    u = _replay_second_order(r, 4e4, 200.0, plant.mass_kg, 2000.0, 1e-4)
    # scipy's expm against the core's closed form: a few ulps of the observer's state
    assert np.max(np.abs(u - r.u_command)) <= 1e-10 * np.abs(u).max()


def test_the_observer_beats_pd_on_the_papers_plant_and_triangle():
    plant = fl.Plant.paper()
    pd = fl.track(plant, fl.PID.paper_pd(), fl.Triangle(), t_end_s=4.0)
    dob = fl.track(plant, fl.DOB.for_plant(plant), fl.Triangle(), t_end_s=4.0)
    # measured: PD 8.48e-6 m, the observer at 3000 rad/s 9.98e-8 m (second half; second order 1.27e-7 m)
    assert dob.rms_second_half() < pd.rms_second_half() / 50


def test_bad_observers_are_named(tmp_path, capsys):
    plant = fl.Plant.paper()
    with pytest.raises(fl.ParameterError, match="dob_mass_kg"):
        fl.DOB.for_plant(plant, mass_kg=-1.0)
    with pytest.raises(fl.ParameterError, match="dob_cutoff_rad_per_s"):
        fl.DOB.for_plant(plant, cutoff_rad_per_s=0.0)
    with pytest.raises(fl.ParameterError, match="dob_order"):
        fl.DOB.for_plant(plant, order=3)
    with pytest.raises(fl.InputError, match=r"dob_cutoff_rad_per_s = 40000.*below pi/T_s"):
        fl.track(plant, fl.DOB.for_plant(plant, cutoff_rad_per_s=40000.0), fl.Triangle(), t_end_s=0.1)
    out = str(tmp_path / "o.csv")
    assert main(["track", "--controller", "dob", "--dob-cutoff", "40000", "--reference", "triangle", "--t-end", "0.1",
                 "--out", out]) == 2
    assert "below pi/T_s" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["track", "--controller", "dob", "--dob-cutoff", "-5", "--reference", "triangle", "--out", out])
    assert e.value.code == 2
    assert main(["track", "--controller", "pd", "--dob-cutoff", "300", "--reference", "triangle", "--t-end", "0.1",
                 "--out", out]) == 2
    assert "only the dob and model-based-dob controllers use it" in capsys.readouterr().err


def test_track_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "o.csv"
    assert main(["track", "--controller", "dob", "--dob-cutoff", "3000", "--reference", "triangle", "--t-end", "4",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "second half" in text
    assert out.read_text().splitlines()[0].startswith("t,x_ref,x,u,friction")
