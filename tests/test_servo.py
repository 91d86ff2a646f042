"""The servo actuator as a plant (core ``servo``), its replay of BAM's logs, its identification and its
command line (docs/actuators.md)."""
import json
from pathlib import Path

import numpy as np
import pytest

from frictionlab import InputError, ParameterError
from frictionlab.actuators import logs as servo_logs
from frictionlab.actuators.identify import fit_servo, identify_servo, score
from frictionlab.actuators.servo import MOTORS, ServoParams, motor, read_params, replay
from frictionlab.cli import main

BUNDLED = servo_logs.BUNDLED
REFERENCE = json.loads((Path(__file__).parent / "data" / "bam_reference.json").read_text())


@pytest.fixture(scope="module")
def processed():
    return servo_logs.read_servo_logs(BUNDLED / "processed")


@pytest.mark.parametrize("model", ["m1", "m2", "m3", "m4", "m5", "m6"])
def test_the_replay_is_bams_simulator_on_every_log(processed, model):
    """BAM's published parameters replayed with BAM's update give BAM's own scores, log by log (BAM's code
    computed them: tests/data/bam_reference.json) to round-off."""
    params = read_params(BUNDLED / "params" / f"{model}.json")
    assert params.integration == "bam"
    ref = REFERENCE["scores"][model]
    for g in processed:
        assert replay(params, g).mae == pytest.approx(ref[f"{g.name}.json"], abs=1e-12), g.name


def test_the_firmware_law_is_what_the_servo_recorded():
    """The raw logs' Present PWM is the duty the firmware applied: it is kp · error · (4096/2π)/(256·885)
    (BAM's XL330 constant) within 4 % on every log, correlation above 0.999."""
    fw = motor("xl330")
    for g in servo_logs.read_servo_logs(BUNDLED / "raw"):
        law = (g.goal_position - g.position) * g.kp * fw.error_gain
        on = g.torque_enable & (np.abs(law) > 0.02) & (np.abs(law) < 0.9)
        slope = np.sum(g.duty[on] * law[on]) / np.sum(law[on] ** 2)
        assert 0.96 < slope < 1.01 and np.corrcoef(g.duty[on], law[on])[0, 1] > 0.999, g.path


def test_a_recorded_clock_replays_on_its_own_steps(processed):
    """A raw log (irregular clock) replays on its timestamps; its score is close to the resampled log's."""
    raw = servo_logs.read_servo_log(BUNDLED / "raw" / Path(processed[0].path).name)
    assert not raw.uniform
    params = read_params(BUNDLED / "params" / "m3.json")
    a, b = replay(params, raw).mae, replay(params, processed[0]).mae
    assert a == pytest.approx(b, rel=0.25)


def test_an_external_torque_is_held_by_the_friction_budget_until_it_exceeds_it(processed):
    """A limp servo without gravity (mass 0) under a constant external torque: below the Coulomb level it
    does not move at all; above it, it accelerates at (τ − F_C)/J_a (no viscous term)."""
    from dataclasses import replace

    g = processed[0]
    limp = replace(g, mass_kg=0.0, torque_enable=np.zeros(g.t.size, dtype=bool), speed=np.zeros(g.t.size))
    p = ServoParams("xl330", {"kt": 0.35, "resistance": 3.1, "armature": 0.002, "coulomb": 0.01}, supply="log")
    held = replay(p, limp, external_nm=np.full(g.t.size, 0.0099))
    assert np.all(held.q == g.position[0])
    sliding = replay(p, limp, external_nm=np.full(g.t.size, 0.011))
    assert sliding.omega[100] == pytest.approx(0.001 / 0.002 * (g.t[100] - g.t[0]), rel=1e-9)
    with pytest.raises(InputError, match="external_torque"):
        replay(p, limp, external_nm=np.zeros(3))


def _beside(params, sigma0, substeps):
    """``params`` with its Coulomb, Stribeck and viscous levels moved into a LuGre model beside the budget
    (which keeps the load-dependent level)."""
    from frictionlab.models import ExponentialStribeck, LuGre

    v = params.values
    curve = ExponentialStribeck(coulomb_n=v["coulomb"], static_n=v["coulomb"] + v["stribeck"],
                                stribeck_velocity_m_per_s=v["stribeck_speed"], shape=v["stribeck_exponent"])
    lugre = LuGre(sigma0_n_per_m=sigma0, sigma1_n_s_per_m=0.01, viscous_n_s_per_m=v["viscous"], stribeck=curve)
    return params.with_values({"coulomb": 0.0, "stribeck": 0.0, "viscous": 0.0}, friction=lugre, substeps=substeps)


def test_a_stiff_dynamic_model_beside_the_budget_is_the_budgets_coulomb_law(processed, tmp_path):
    """BAM's M4 with its levels moved into a LuGre model (the load-dependent level left in the budget): as the
    bristles stiffen, the replay tends to M4's own (a bristle model tends to the set-valued Coulomb law), and
    a log too coarse for the explicit coupling asks for the substeps it needs; the model is kept in the
    parameter file (rotary names) and read back."""
    m4 = read_params(BUNDLED / "params" / "m4.json")
    logs = processed[::4]
    own = np.array([replay(m4.with_values({}, substeps=8), g).mae for g in logs])
    gaps = [np.max(np.abs([replay(_beside(m4, s0, 8), g).mae for g in logs] - own)) for s0 in (30.0, 300.0, 3000.0)]
    assert gaps[2] < 5e-5 and gaps[2] < 0.3 * gaps[1] < 0.3 ** 2 * gaps[0], gaps  # measured 6.1e-4, 1.6e-4, 3.0e-5
    with pytest.raises(InputError, match=r"substeps: 1: .* needs substeps >= 3"):
        replay(_beside(m4, 3000.0, 1), logs[0])
    saved = _beside(m4, 3000.0, 8).save(tmp_path / "lugre.json")
    text = saved.read_text()
    assert '"sigma0_n_m_per_rad": 3000.0' in text and '"model": "lugre"' in text
    assert read_params(saved) == _beside(m4, 3000.0, 8)
    assert main(["actuator", "replay", "--params", str(saved), "--logs", str(BUNDLED / "processed"),
                 "--out", str(tmp_path / "r")]) == 0


def test_a_bad_dynamic_model_is_named(tmp_path, capsys):
    from frictionlab.models import StaticFriction

    m4 = read_params(BUNDLED / "params" / "m4.json")
    with pytest.raises(InputError, match="model 'static' has no states"):
        m4.with_values({}, friction=StaticFriction.from_dict({"model": "static", "stribeck": {
            "kind": "exponential", "coulomb_n": 0.01, "static_n": 0.02, "stribeck_velocity_m_per_s": 0.1,
            "shape": 2.0}}))
    d = json.loads(_beside(m4, 300.0, 4).save(tmp_path / "p.json").read_text())
    assert main(["actuator", "mujoco", "--params", str(tmp_path / "p.json"), "--out", str(tmp_path / "b.xml")]) == 2
    assert "a lugre model beside the budget has states the MuJoCo bench does not integrate" in capsys.readouterr().err
    for change, message in [({"model": "hysteresis"}, "model = 'hysteresis'"),
                            ({"sigma0_n_m_per_rad": -1.0}, "sigma0"),
                            ({"sigma0_n_per_m": 300.0}, "is a linear field in a rotary file")]:
        bad = {**d, "friction": {**d["friction"], **change}}
        if "sigma0_n_per_m" in change:
            del bad["friction"]["sigma0_n_m_per_rad"]
        (tmp_path / "bad.json").write_text(json.dumps(bad))
        assert main(["actuator", "replay", "--params", str(tmp_path / "bad.json"), "--logs",
                     str(BUNDLED / "processed"), "--out", str(tmp_path / "r")]) == 2, change
        assert message in capsys.readouterr().err, change


def _synthetic_logs(processed, truth):
    """Four logs whose positions are ``truth``'s replay of them: what an identification must recover."""
    from dataclasses import replace

    out = []
    for g in processed[::4]:
        n = 500
        cut = replace(g, t=g.t[:n], position=g.position[:n], speed=g.speed[:n], goal_position=g.goal_position[:n],
                      input_volts=g.input_volts[:n], torque_enable=g.torque_enable[:n], load=g.load[:n],
                      temp=g.temp[:n])
        out.append(replace(cut, position=replay(truth, cut).q))
    return out


def test_the_identification_recovers_a_servo_it_simulated(processed):
    truth = ServoParams("xl330", {"kt": 0.35, "resistance": 3.1, "armature": 0.002, "q_offset": 0.02,
                                  "coulomb": 0.01, "viscous": 0.005, "load_motor": 0.15, "load_external": 0.15},
                        supply="entries")
    logs = _synthetic_logs(processed, truth)
    fit = fit_servo(logs, "xl330", "m3", starts=4)
    assert fit.train_mae < 2e-4
    assert fit.params.values["load_motor"] == pytest.approx(0.15, rel=0.1)
    assert fit.params.values["q_offset"] == pytest.approx(0.02, abs=2e-3)


def test_the_identification_finds_bristles_it_simulated(processed):
    """Logs made by a servo with soft LuGre bristles beside its budget: ``m4-lugre``, started from the M4 fit
    (stiff bristles: M4's own law), finds the softness, and fits the logs far better than M4 can."""
    from frictionlab.actuators.identify import _as_replayed

    m4 = {"kt": 0.35, "resistance": 3.1, "armature": 0.002, "coulomb": 0.01, "stribeck": 0.005,
          "stribeck_speed": 0.5, "stribeck_exponent": 2.0, "viscous": 0.005, "load_motor": 0.15,
          "load_external": 0.15}
    base = ServoParams("xl330", {"kt": 0.35, "resistance": 3.1}, supply="entries")
    truth = _as_replayed(base, "m4-lugre", {**base.values, **m4, "sigma0": 20.0, "sigma1": 0.01})
    logs = _synthetic_logs(processed, truth)[:2]
    chain = {"m4": base.with_values(m4, model="m4")}  # M4's fit taken as given: the test is m4-lugre's search
    fit = fit_servo(logs, "xl330", "m4-lugre", starts=1, _chain=chain)
    budget = score(chain["m4"], logs)
    assert fit.params.substeps > 1 and fit.train_mae < 0.2 * budget, (fit.train_mae, budget)
    assert fit.params.friction.sigma0_n_per_m == pytest.approx(20.0, rel=0.3)


def test_auto_chooses_the_model_that_made_the_logs(processed):
    truth = ServoParams("xl330", {"kt": 0.35, "resistance": 3.1, "armature": 0.002, "coulomb": 0.01,
                                  "viscous": 0.005, "load_motor": 0.2, "load_external": 0.2}, supply="entries")
    logs = [g for g in _synthetic_logs(processed, truth) if g.kp in (100, 800)]
    fit = identify_servo(logs, "xl330", "auto", candidates=("m1", "m3"), folds="gain", starts=2)
    cv = fit.held_out
    assert fit.params.model == "m3" and cv["cv_m3/entries/semi-implicit"] < 0.5 * cv["cv_m1/entries/semi-implicit"], cv
    # the replay's options chosen with the model: every combination scored, the least kept
    both = identify_servo(logs, "xl330", "m1", folds="gain", starts=1, integration="auto")
    scores = {k: v for k, v in both.held_out.items() if k.startswith("cv_")}
    assert set(scores) == {"cv_m1/entries/semi-implicit", "cv_m1/entries/bam"}
    assert f"cv_m1/entries/{both.params.integration}" == min(scores, key=scores.get)
    with pytest.raises(InputError, match="folds = trajectory needs logs of two trajectories"):
        identify_servo(logs, "xl330", "auto", candidates=("m1", "m3"))


def test_bad_servo_input_is_named(processed, tmp_path):
    with pytest.raises(InputError, match="motor = 'ax12'.*xl330"):
        motor("ax12")
    with pytest.raises(ParameterError, match="resistance"):
        ServoParams("xl330", {"kt": 0.3, "resistance": -1.0})
    with pytest.raises(InputError, match="validation kp = 300.*100, 200, 400, 800"):
        identify_servo(processed, "xl330", "m1", validation_kp=300)
    with pytest.raises(InputError, match="model = 'm9'"):
        fit_servo(processed, "xl330", "m9")
    with pytest.raises(InputError, match="unknown friction_level"):
        ServoParams("xl330", {"kt": 0.3, "resistance": 3.0, "friction_level": 1.0})
    assert set(MOTORS) >= {"xl330", "mx64", "xl320"}
    from dataclasses import replace

    sagging = replace(processed[0], input_volts=np.where(np.arange(processed[0].t.size) == 7, 0.0, 7.4))
    with pytest.raises(InputError, match=r"invalid vin\[7\]: 0 V; the supply voltage must be finite and > 0"):
        replay(read_params(BUNDLED / "params" / "m1.json").with_values({}, supply="entries"), sagging)


def _write_logs(folder, logs_json):
    folder.mkdir()
    for i, d in enumerate(logs_json):
        (folder / f"log{i}.json").write_text(json.dumps(d))
    return folder


def _log_json(**top):
    entries = [{"timestamp": 0.005 * i, "position": 0.0, "speed": 0.0, "goal_position": 0.1, "torque_enable": True,
                "input_volts": 7.4, "load": 0.0, "temp": 30.0} for i in range(20)]
    d = {"mass": 0.49, "length": 0.1, "kp": 100, "vin": 7.4, "motor": "xl330", "dt": 0.005, "entries": entries}
    d.update(top)
    return d


def test_the_command_line_refuses_bad_input_with_exit_2(tmp_path, capsys):
    good = _write_logs(tmp_path / "good", [_log_json()])
    out = str(tmp_path / "p.json")
    cases = [
        (["--logs", str(good), "--motor", "ax12"], "motor = 'ax12'"),
        (["--logs", str(good), "--motor", "xl330", "--validation-kp", "300"], "validation kp = 300"),
        (["--logs", str(_write_logs(tmp_path / "novin", [{k: v for k, v in _log_json().items() if k != "vin"}])),
          "--motor", "xl330"], "missing vin"),
        (["--logs", str(_write_logs(tmp_path / "neg", [_log_json(vin=-7.4)])), "--motor", "xl330"], "vin = -7.4"),
    ]
    bad_t = _log_json()
    bad_t["entries"][5]["timestamp"] = bad_t["entries"][4]["timestamp"]
    cases.append((["--logs", str(_write_logs(tmp_path / "t", [bad_t])), "--motor", "xl330"], "timestamps must increase"))
    no_goal = _log_json()
    del no_goal["entries"][3]["goal_position"]
    cases.append((["--logs", str(_write_logs(tmp_path / "g", [no_goal])), "--motor", "xl330"], "entry 3 has no goal_position"))
    for argv, message in cases:
        assert main(["actuator", "identify", *argv, "--model", "m1", "--out", out]) == 2, argv
        assert message in capsys.readouterr().err, message


def test_replay_and_mujoco_commands_write_what_they_say(tmp_path, capsys):
    out = tmp_path / "replay"
    assert main(["actuator", "replay", "--params", str(BUNDLED / "params" / "m3.json"), "--logs",
                 str(BUNDLED / "processed"), "--out", str(out)]) == 0
    scores = (out / "scores.csv").read_text().splitlines()
    assert len(scores) == 17
    mean = np.mean([float(line.split(",")[-1]) for line in scores[1:]])
    assert mean == pytest.approx(np.mean(list(REFERENCE["scores"]["m3"].values())), abs=1e-12)
    assert "mean MAE 0.068" in capsys.readouterr().out
    xml = tmp_path / "bench.xml"
    assert main(["actuator", "mujoco", "--params", str(BUNDLED / "params" / "m3.json"), "--out", str(xml)]) == 0
    assert 'armature="0.001917772275220315' in xml.read_text()
