"""Monte Carlo sweeps: local batches and a Dask LocalCluster give the same rows; resume; bad input."""
import csv
import dataclasses
import filecmp

import numpy as np

import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.studies.sweep import load_sweep, run_sweep, runs

SMALL = """
[base]
controller = "pid"
reference = "triangle"
t_end_s = 0.5
metrics_from_s = 0.25
record_every = 10
seed = 3

[sweep]
samples = 3

[[axis]]
parameter = "friction.static_n"
distribution = "uniform"
low = 0.8
high = 1.2
relative = true

[[axis]]
parameter = "plant.mass_kg"
distribution = "grid"
values = [1.0, 2.0]
"""


def write(tmp_path, text, name="sweep.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_a_small_sweep_writes_one_row_per_run_with_its_parameters(tmp_path):
    cfg = write(tmp_path, SMALL)
    out = run_sweep(cfg, tmp_path / "a", chunk=2)
    r = rows(out)
    assert [int(x["run"]) for x in r] == list(range(6))
    assert {x["plant.mass_kg"] for x in r} == {"1.0", "2.0"}
    assert all(0.8 <= float(x["friction.static_n"]) <= 1.2 for x in r)
    assert all(x["message"] == "" for x in r)
    # each row's metrics are those of the same run through the API: the paper's plant with the row's
    # mass and the row's factor on the static level, PID on the triangle, over the recorded samples
    # from metrics_from_s on (to round-off: the RMS is summed in another order)
    for x in r:
        g = fl.GMS.paper()
        curve = dataclasses.replace(g.stribeck, static_n=float(x["friction.static_n"]) * g.stribeck.static_n)
        plant = fl.Plant(float(x["plant.mass_kg"]), dataclasses.replace(g, stribeck=curve))
        run = fl.track(plant, fl.PID.paper_pid(), fl.Triangle(), t_end_s=0.5, record_every=10)
        e = run.error[run.time >= 0.25]
        assert float(x["rms_error_m"]) == pytest.approx(np.sqrt(np.mean(e ** 2)), rel=1e-12)
        assert float(x["max_error_m"]) == np.abs(e).max()
    assert (tmp_path / "a" / "summary.md").read_text().startswith("# Sweep")
    assert (tmp_path / "a" / "rms_vs_plant_mass_kg.png").exists()
    # the draws are the seed's: the same on every call, others under another seed; the random axis is
    # drawn once per sample, the grid inside it
    drawn = runs(load_sweep(cfg))
    assert drawn == runs(load_sweep(cfg))
    assert drawn != runs(load_sweep(write(tmp_path, SMALL.replace("seed = 3", "seed = 4"), "other.toml")))
    assert [d["friction.static_n"] for d in drawn[::2]] == [d["friction.static_n"] for d in drawn[1::2]]
    assert [d["plant.mass_kg"] for d in drawn] == [1.0, 2.0] * 3


def test_the_dask_path_gives_the_same_results_file(tmp_path):
    distributed = pytest.importorskip("distributed")
    cfg = write(tmp_path, SMALL)
    local = run_sweep(cfg, tmp_path / "local", chunk=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        dask = run_sweep(cfg, tmp_path / "dask", chunk=2, client=client)
    assert filecmp.cmp(local, dask, shallow=False)


def test_an_interrupted_sweep_resumes_where_it_stopped(tmp_path):
    cfg = write(tmp_path, SMALL)
    whole = run_sweep(cfg, tmp_path / "whole", chunk=2)

    class Stop(Exception):
        pass

    def stop_after_first(done, total):
        if done >= 2:
            raise Stop

    with pytest.raises(Stop):
        run_sweep(cfg, tmp_path / "resumed", chunk=2, progress=stop_after_first)
    assert len(rows(tmp_path / "resumed" / "results.partial.csv")) == 2
    seen = []
    resumed = run_sweep(cfg, tmp_path / "resumed", chunk=2, progress=lambda d, t: seen.append(d))
    assert seen[0] == 4, "the two runs done were not run again"
    assert filecmp.cmp(whole, resumed, shallow=False)


def test_a_blow_up_is_recorded_in_its_row_and_the_sweep_goes_on(tmp_path):
    cfg = write(tmp_path, SMALL.replace("values = [1.0, 2.0]", "values = [1.0, 1e-4]"))
    r = rows(run_sweep(cfg, tmp_path / "b"))
    tiny = [x for x in r if float(x["plant.mass_kg"]) == 1e-4]
    assert tiny and all("blew up" in x["message"] and float(x["blew_up_at_s"]) < 0.5 for x in tiny)
    assert all(x["message"] == "" for x in r if float(x["plant.mass_kg"]) == 1.0)


@pytest.mark.parametrize("change, message", [
    (("plant.mass_kg", "plant.weight"), "unknown parameter 'plant.weight'"),
    (('distribution = "grid"', 'distribution = "lognormal"'), "distribution = 'lognormal'"),
    (("values = [1.0, 2.0]", "values = []"), "non-empty list"),
    (("low = 0.8", "low = 1.5"), "low < high"),
    (('controller = "pid"', 'controller = "lqr"'), "controller = 'lqr'"),
])
def test_bad_sweeps_are_named(tmp_path, change, message):
    cfg = write(tmp_path, SMALL.replace(*change))
    with pytest.raises(fl.InputError, match=message):
        load_sweep(cfg)


def test_a_folder_of_another_sweep_is_refused_and_the_cli_exits_2(tmp_path, capsys):
    run_sweep(write(tmp_path, SMALL), tmp_path / "out")
    other = write(tmp_path, SMALL.replace("samples = 3", "samples = 2"), "other.toml")
    with pytest.raises(fl.InputError, match="another sweep"):
        run_sweep(other, tmp_path / "out")
    assert main(["sweep", "--config", str(other), "--out", str(tmp_path / "out")]) == 2
    assert "another sweep" in capsys.readouterr().err


def test_an_unreachable_scheduler_is_an_error_within_seconds(tmp_path, capsys):
    pytest.importorskip("distributed")
    import time

    t0 = time.perf_counter()
    assert main(["sweep", "--config", str(write(tmp_path, SMALL)), "--out", str(tmp_path / "x"),
                 "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert time.perf_counter() - t0 < 30
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err


SCENARIOS = """
[base]
controller = "dob"
reference = "triangle"
t_end_s = 1.0
record_every = 10

[[axis]]
parameter = "plant.drift_factor"
distribution = "grid"
values = [0.5, 1.0]

[[axis]]
parameter = "plant.drift_time_constant_s"
distribution = "grid"
values = [0.2]

[[axis]]
parameter = "plant.payload_added_kg"
distribution = "grid"
values = [0.0, 1.0]
"""


def test_drift_and_payload_are_axes(tmp_path):
    """The scenario axes run the plant a track of the same plant runs: the row's metrics are fl.track's."""
    r = rows(run_sweep(write(tmp_path, SCENARIOS), tmp_path / "s"))
    assert len(r) == 4
    nominal = fl.Plant.paper()
    for x in r:
        f = float(x["plant.drift_factor"])
        plant = fl.Plant(nominal.mass_kg, fl.WithTerms(nominal.friction, fl.Terms(drift_amplitude=f - 1.0,
                                                                                  drift_time_constant_s=0.2)),
                         payload=fl.Payload(time_s=0.5, added_mass_kg=float(x["plant.payload_added_kg"])))
        t = fl.track(plant, fl.DOB.for_plant(nominal), fl.Triangle(), t_end_s=1.0, record_every=10)
        assert float(x["rms_error_m"]) == pytest.approx(t.rms(0.5), rel=1e-9)
    # and they matter
    assert len({x["rms_error_m"] for x in r}) == 4


@pytest.mark.parametrize("axis, message", [
    ('parameter = "plant.drift_factor"\ndistribution = "grid"\nvalues = [0.0]',
     r"plant.drift_factor = 0.0: it must be > 0"),
    ('parameter = "plant.drift_factor"\ndistribution = "uniform"\nlow = -0.5\nhigh = 1.0',
     r"plant.drift_factor = -0.5: it must be > 0"),
    ('parameter = "plant.payload_time_s"\ndistribution = "grid"\nvalues = [2.0]',
     r"plant.payload_time_s = 2.0: outside the run \[0, 1\] s"),
    ('parameter = "plant.drift_factor"\ndistribution = "grid"\nvalues = [0.5]\nrelative = true',
     "no nominal value to be relative to"),
])
def test_bad_scenario_axes_are_named(tmp_path, axis, message):
    text = '[base]\ncontroller = "pid"\nt_end_s = 1.0\n[[axis]]\n' + axis + "\n"
    with pytest.raises(fl.InputError, match=message):
        load_sweep(write(tmp_path, text))
