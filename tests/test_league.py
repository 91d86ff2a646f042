"""The league: a small one run locally and on a Dask cluster gives the same results.csv; a run that
blows up is a row with its time; bad league files are named errors."""
import csv
from pathlib import Path
import math

import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.io import load_plant

SMALL = """
[league]
controllers = ["pid", "dob", "model-based", "oracle"]
references = ["triangle"]
t_end_s = 1.0
window_s = 0.5

[identification]
blocks = 2
duration_s = 1.0

[[scenario]]
name = "nominal"

[[scenario]]
name = "tiny-mass"        # the mass to 0.005 kg at 0.2 s: the PD's sampled loop is unstable there
kind = "payload"
payload_fraction = -0.995
payload_time_s = 0.2

[[sensing]]
name = "ideal"

[[sensing]]
name = "encoder"
encoder_resolution_m = 1e-8
velocity = "difference"
delay_samples = 1
seeds = [0, 1]
"""


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def small_league(tmp_path_factory):
    d = tmp_path_factory.mktemp("league")
    cfg = d / "league.toml"
    cfg.write_text(SMALL)
    assert main(["league", "--config", str(cfg), "--out", str(d / "local")]) == 0
    return cfg, d / "local"


def test_the_league_writes_its_table_and_heat_map(small_league):
    cfg, out = small_league
    rows = _rows(out / "results.csv")
    assert len(rows) == 2 * 1 * 3 * 4  # scenarios x references x (sensing, seed) x controllers
    assert [r["run"] for r in rows] == [str(i) for i in range(len(rows))]
    text = (out / "league.md").read_text()
    assert "## nominal" in text and "## tiny-mass" in text and "(×1)" in text
    assert (out / "heatmap.png").stat().st_size > 1000
    assert load_plant(out / "identified.json").mass_kg == pytest.approx(1.0, rel=0.01)
    nominal = {(r["sensing"], r["seed"], r["controller"]): float(r["rms_error_m"]) for r in rows
               if r["scenario"] == "nominal"}
    # the oracle is the floor of the realisable ones under ideal sensing; PID the worst
    assert nominal[("ideal", "0", "oracle")] < nominal[("ideal", "0", "dob")] < nominal[("ideal", "0", "pid")]


def test_a_blown_up_run_is_a_row_with_its_time(small_league):
    _, out = small_league
    rows = [r for r in _rows(out / "results.csv") if r["scenario"] == "tiny-mass"]
    blown = [r for r in rows if math.isfinite(float(r["blew_up_at_s"]))]
    assert blown, "the tiny mass blows up some loop"
    for r in blown:
        assert float(r["blew_up_at_s"]) >= 0.2 and r["message"]
    assert "blew up" in (out / "league.md").read_text()


def test_local_and_dask_results_are_identical(small_league, tmp_path):
    pytest.importorskip("distributed")
    cfg, out = small_league
    assert main(["league", "--config", str(cfg), "--out", str(tmp_path / "dask"), "--dask-local", "2",
                 "--chunk", "5"]) == 0
    assert (tmp_path / "dask" / "results.csv").read_text() == (out / "results.csv").read_text()


@pytest.mark.parametrize("bad, needle", [
    ('[[scenario]]\nname = "drift"\ndrift_factor = 0.0\n', "drift_factor = 0.0: it must be > 0"),
    ('[[scenario]]\nname = "drift"\ndrift_factor = -0.5\n', "drift_factor = -0.5"),
    ('[[scenario]]\nname = "payload"\npayload_time_s = 30.0\n', "payload_time_s = 30.0: outside the run [0, 20] s"),
    ('[[scenario]]\nname = "payload"\npayload_time_s = -1.0\n', "payload_time_s = -1.0"),
    ('[[scenario]]\nname = "wobble"\n', "kind = 'wobble'"),
    ('[[scenario]]\nname = "ripple"\nripple_period_m = 0\n', "ripple_period_m = 0: it must be > 0"),
])
def test_bad_scenarios_are_named(tmp_path, capsys, bad, needle):
    cfg = tmp_path / "l.toml"
    cfg.write_text('[league]\ncontrollers = ["pid"]\n' + bad)
    assert main(["league", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1, err


def test_bad_league_keys_are_named(tmp_path, capsys):
    for text, needle in (('[league]\ncontrollers = ["pdq"]\n', "controllers has 'pdq'"),
                         ('[league]\ncontrollers = ["pid"]\nreferences = ["zigzag"]\n', "references has 'zigzag'"),
                         ('[league]\ncontrollers = ["pid"]\nsample_s = -1\n', "sample_s = -1"),
                         ('[league]\ncontrollers = ["pid"]\n[[sensing]]\nname = "x"\nposition_noise_m = -1\n',
                          "position_noise_m"),
                         ('[league]\ncontrollers = ["pid"]\n[[sensing]]\nname = "x"\nseeds = [-1]\n', "seeds = [-1]")):
        cfg = tmp_path / "l.toml"
        cfg.write_text(text)
        assert main(["league", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
        assert needle in capsys.readouterr().err


def test_a_payload_outside_the_run_is_refused_by_track(tmp_path, capsys):
    plant = fl.Plant(1.0, fl.GMS.paper(), payload=fl.Payload(time_s=5.0, added_mass_kg=0.5))
    with pytest.raises(fl.InputError, match=r"payload time_s = 5: outside the run \[0, 4\] s"):
        fl.track(plant, fl.PID.paper_pd(), fl.Triangle(), t_end_s=4.0)


def test_a_bad_payload_time_or_drift_factor_in_a_parameter_file_exits_2(tmp_path, capsys):
    p = tmp_path / "p.toml"
    out = str(tmp_path / "o.csv")
    p.write_text("[plant]\nmass_kg = 1.0\npayload_time_s = 100.0\npayload_added_mass_kg = 0.5\n")
    assert main(["track", "--params", str(p), "--controller", "pd", "--reference", "triangle", "--t-end", "4",
                 "--out", out]) == 2
    assert "payload time_s = 100: outside the run [0, 4] s" in capsys.readouterr().err
    p.write_text("[friction]\nmodel = \"gms\"\n[friction.terms]\ndrift_amplitude = -1.0\ndrift_time_constant_s = 10.0\n")
    assert main(["track", "--params", str(p), "--controller", "pd", "--reference", "triangle", "--t-end", "1",
                 "--out", out]) == 2
    err = capsys.readouterr().err
    assert "drift_amplitude = -1" in err and "drift factor" in err, err


def test_a_combined_scenario_has_every_effect_it_names_and_the_force_is_quantised(tmp_path):
    from frictionlab.studies.league import load_league, scenario_plant
    cfg = tmp_path / "l.toml"
    cfg.write_text('[league]\ncontrollers = ["pid"]\nt_end_s = 10.0\n[[scenario]]\nname = "all"\nkind = "combined"\n'
                   'drift_factor = 0.5\nripple_fraction = 0.1\npayload_fraction = 0.25\n'
                   '[[sensing]]\nname = "hard"\nencoder_resolution_m = 1e-7\ndelay_samples = 2\nforce_resolution_n = 1e-3\n')
    lg = load_league(cfg)
    plant = scenario_plant(fl.Plant.paper(), lg.scenarios[0])
    t = plant.friction.terms
    assert t.drift_amplitude == -0.5 and t.drift_time_constant_s == 200.0
    assert t.map_period_m == 1e-3 and t.map_sin_n[0] == pytest.approx(0.1 * 0.2)  # the paper's F_C = 0.2 N
    assert plant.payload.time_s == 5.0 and plant.payload.added_mass_kg == 0.25
    se = lg.sensings[0]
    assert (se.delay_samples, se.force_resolution_n) == (2, 1e-3) and "force_resolution_n" not in se.sensing
    # the league's example files parse
    for f in ("league.toml", "league-hard.toml"):
        assert load_league(Path(__file__).parent.parent / "examples" / f).controllers[-2] == "adaptive-model"


@pytest.mark.parametrize("bad, needle", [
    ('kind = "combined"\n', "a combined scenario needs at least one of drift_factor, ripple_fraction, payload_fraction"),
    ('kind = "combined"\ndrift_factor = 0.7\nripple_period_m = 1e-3\n', "ripple_period_m without ripple_fraction"),
    ('kind = "combined"\ndrift_factor = 0.7\nwobble = 1\n', "wobble"),
    ('kind = "drift"\nripple_fraction = 0.2\n', "ripple_fraction"),
])
def test_bad_combined_scenarios_are_named(tmp_path, capsys, bad, needle):
    cfg = tmp_path / "l.toml"
    cfg.write_text('[league]\ncontrollers = ["pid"]\n[[scenario]]\nname = "s"\n' + bad)
    assert main(["league", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1, err


def test_a_negative_force_resolution_is_named(tmp_path, capsys):
    cfg = tmp_path / "l.toml"
    cfg.write_text('[league]\ncontrollers = ["pid"]\n[[sensing]]\nname = "x"\nforce_resolution_n = -1\n')
    assert main(["league", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    assert "force_resolution_n = -1" in capsys.readouterr().err
