"""A servo's logs as they come (frictionlab.actuators.logs): BAM's JSON format read, its irregular clock
and torque-off segments kept, what `load` holds converted or refused, and each malformed log a named error."""
import json

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.actuators import hold_out_kp, read_servo_log, read_servo_logs


def log(n=50, *, kp=400, dt=None, drop=None, **top):
    """A log in BAM's format: irregular timestamps (unless ``dt``), the torque off from entry 30, the load
    as the Present PWM register (a negative duty wrapped to 16 bits)."""
    rng = np.random.default_rng(0)
    t = np.arange(n) * 0.005 if dt else np.cumsum(rng.uniform(0.004, 0.006, n))
    entries = []
    for i in range(n):
        pwm = int(round(-0.25 * 885)) if i % 2 else 100
        entries.append({"timestamp": float(t[i]), "position": 0.01 * i, "speed": 0.5, "goal_position": 0.02 * i,
                        "input_volts": 7.3, "temp": 28, "torque_enable": i < 30,
                        "load": pwm % 65536, "extra": "ignored"})
        if drop and i == drop[0]:
            del entries[-1][drop[1]]
    d = {"mass": 0.49, "length": 0.1, "kp": kp, "vin": 7.4, "motor": "xl330", "trajectory": "lift_and_drop",
         "entries": entries, **top}
    if dt:
        d["dt"] = dt
    return d


def write(tmp_path, d, name="a.json"):
    p = tmp_path / name
    p.write_text(json.dumps(d))
    return p


def test_a_raw_log_is_read_with_its_clock_its_torque_off_segment_and_its_duty(tmp_path):
    g = read_servo_log(write(tmp_path, log()))
    assert (g.kp, g.vin_v, g.mass_kg, g.length_m, g.motor) == (400.0, 7.4, 0.49, 0.1, "xl330")
    assert not g.uniform and len(g.t) == 50 and np.all(np.diff(g.t) > 0)
    assert g.torque_off() == [(30, 50)]
    duty = g.duty
    assert duty[0] == pytest.approx(100 / 885) and duty[1] == pytest.approx(round(-0.25 * 885) / 885)
    # a resampled log's load crossed the 16-bit wrap when it was interpolated: refused, saying why
    p = read_servo_log(write(tmp_path, log(dt=0.005), "p.json"))
    assert p.uniform
    with pytest.raises(fl.InputError, match="resampled across its 16-bit wrap"):
        p.duty
    # an optional field left out (or null) is NaN
    d = log()
    del d["entries"][2]["temp"]
    d["entries"][3]["speed"] = None
    g2 = read_servo_log(write(tmp_path, d, "o.json"))
    assert np.isnan(g2.temp[2]) and np.isnan(g2.speed[3])
    # a newer recorder's duty ratio is taken as it is
    d = log()
    for e in d["entries"]:
        e["load"] = -0.3
    assert np.all(read_servo_log(write(tmp_path, d, "n.json")).duty == -0.3)


@pytest.mark.parametrize("mutate, match", [
    (lambda d: d.pop("vin"), "missing vin"),
    (lambda d: d.pop("entries"), "missing entries"),
    (lambda d: d.update(vin=0.0), r"vin = 0.0: it must be > 0"),
    (lambda d: d.update(vin=-7.4), r"vin = -7.4: it must be > 0"),
    (lambda d: d.update(kp=float("nan")), r"kp = nan: expected a finite number"),
    (lambda d: d.update(mass=-1.0), r"mass = -1.0: it must be >= 0"),
    (lambda d: d["entries"][7].update(timestamp=d["entries"][6]["timestamp"]), "timestamps must increase: entry 7"),
    (lambda d: d["entries"][3].update(torque_enable="yes"), "entry 3's torque_enable = 'yes'"),
    (lambda d: d["entries"][4].update(position=None), "entry 4's position = None: expected a finite number"),
    (lambda d: d["entries"][5].update(goal_position=float("inf")), "entry 5's goal_position = inf"),
    (lambda d: d.update(entries=d["entries"][:1]), "at least 2 entries"),
])
def test_a_malformed_log_is_a_named_error(tmp_path, mutate, match):
    d = log()
    mutate(d)
    p = write(tmp_path, d)
    with pytest.raises(fl.InputError, match=match):
        read_servo_log(p)


def test_missing_entry_fields_are_named_with_the_entry_and_bad_files_too(tmp_path):
    with pytest.raises(fl.InputError, match="entry 12 has no goal_position"):
        read_servo_log(write(tmp_path, log(drop=(12, "goal_position"))))
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(fl.InputError, match="not JSON"):
        read_servo_log(tmp_path / "bad.json")
    with pytest.raises(fl.InputError, match="cannot read"):
        read_servo_log(tmp_path / "none.json")


def test_a_folder_of_logs_and_a_held_out_gain(tmp_path):
    for kp in (100, 200, 400, 800):
        write(tmp_path, log(kp=kp), f"{kp}.json")
    logs = read_servo_logs(tmp_path)
    fit, held = hold_out_kp(logs, 200)
    assert [g.kp for g in held] == [200.0] and len(fit) == 3
    with pytest.raises(fl.InputError, match=r"validation kp = 300: no log has it \(the logs' kp: 100, 200, 400, 800\)"):
        hold_out_kp(logs, 300)
    with pytest.raises(fl.InputError, match="no \\*.json log"):
        read_servo_logs(tmp_path / "empty" if (tmp_path / "empty").mkdir() is None else tmp_path)
