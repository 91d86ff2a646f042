"""Position maps of any resolution (identify/maps.py, the core's MapKind): a table and a long series
evaluated alike by the core and numpy, identified from a simulated record with their smoothness chosen by
folds, and their mistakes named."""
import numpy as np
import pytest

import frictionlab as fl
from frictionlab.identify import Record, identify_inverse
from frictionlab.identify.maps import resolvable_order, series_table
from frictionlab.identify.protocol import protocol

PERIOD = 0.01  # m


def true_map():
    """A cogging-like map: orders 3, 6 and 11 over the period, as a table of 64 points."""
    u = np.arange(64) / 64
    return 0.3 * np.cos(2 * np.pi * 3 * u) + 0.2 * np.sin(2 * np.pi * 6 * u + 0.4) + 0.1 * np.cos(2 * np.pi * 11 * u)


@pytest.fixture(scope="module")
def record():
    return make_record()


def make_record():
    """A 1 kg stage under a static (Tustin) curve and the map, moved back and forth over 2.5 periods: the
    force its inverse dynamics gives (the core's friction under the prescribed motion, plus m ẍ), with
    1 mN of noise."""
    curve = fl.ExponentialStribeck(coulomb_n=1.0, static_n=1.2, stribeck_velocity_m_per_s=0.002, shape=1.0)
    friction = fl.WithTerms(fl.StaticFriction(curve, viscous_n_s_per_m=50.0),
                            fl.Terms(map_period_m=PERIOD, map_table_n=tuple(true_map())))
    t = np.arange(0.0, 20.0, 1e-3)
    w1, w2 = 2 * np.pi * 0.1, 2 * np.pi * 0.37
    x = 0.02 * np.sin(w1 * t) + 0.005 * np.sin(w2 * t)
    a = -0.02 * w1 ** 2 * np.sin(w1 * t) - 0.005 * w2 ** 2 * np.sin(w2 * t)
    u = 1.0 * a + fl.simulate_motion(friction, t, x).friction + np.random.default_rng(3).normal(0, 1e-3, len(t))
    return Record(t=t, x=x, u=u)


def test_the_core_evaluates_a_table_and_a_long_series_as_numpy_does():
    d = fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0)
    t = np.linspace(0, 1, 3001)
    x = np.linspace(-0.013, 0.021, 3001)
    plain = fl.simulate_motion(d, t, x).friction
    rng = np.random.default_rng(1)
    for terms in (fl.Terms(map_period_m=0.01, map_table_n=tuple(rng.normal(size=37))),
                  fl.Terms(map_period_m=0.01, map_cos_n=tuple(rng.normal(size=120)),
                           map_sin_n=tuple(rng.normal(size=120)))):
        got = fl.simulate_motion(fl.WithTerms(d, terms), t, x).friction - plain
        assert np.max(np.abs(got[1:] - terms.map_at(x)[1:])) < 1e-11
    # a table passes through its points; the series' table is the series at them
    vals = true_map()
    tab = fl.Terms(map_period_m=PERIOD, map_table_n=tuple(vals))
    assert np.allclose(tab.map_at(np.arange(64) / 64 * PERIOD + 3 * PERIOD), vals, atol=1e-12)
    cos, sin = [0.5, 0.0, 0.1], [0.0, -0.25, 0.0]
    series = fl.Terms(map_period_m=PERIOD, map_cos_n=tuple(cos), map_sin_n=tuple(sin))
    assert np.allclose(series_table(cos, sin, 16), series.map_at(np.arange(16) / 16 * PERIOD), atol=1e-14)


def test_a_table_is_identified_with_its_smoothness_chosen_by_the_folds(record):
    f = identify_inverse(record, model="static", terms="viscous,position-map", map_period_m=PERIOD, map_points=64)
    info = f.protocol_options["map"]
    assert info["points"] == 64 and info["harmonics"] == min(info["resolvable_order"], 32)
    folds = info["smoothness_folds"]
    assert folds["smoothness"] in folds["grid"] and folds["folds"] >= 2
    # the least mean held-out error of the grid is the one chosen
    assert folds["cv_mean"][folds["grid"].index(folds["smoothness"])] == min(folds["cv_mean"])
    table = np.asarray(f.plant.friction.terms.map_table_n)
    truth = true_map()
    assert len(table) == 64
    # measured: correlation 0.99998, RMS difference 0.7% of the map's standard deviation
    assert np.corrcoef(table, truth)[0, 1] > 0.999
    assert np.sqrt(np.mean((table - truth) ** 2)) < 0.03 * np.std(truth)
    # the plant it writes holds the table, and predicts the record as the fit did
    again = fl.identify.predict_force(f.plant, record)
    assert abs(again.relerr_percent - f.relerr_percent) < 0.5


def test_a_series_beyond_what_the_record_resolves_is_named_with_the_limit(record):
    limit = resolvable_order([protocol(record)], PERIOD, 100.0)
    assert 11 <= limit < 200
    with pytest.raises(fl.InputError, match=f"invalid map_harmonics = {limit + 1}: the record resolves orders up to "
                                            f"{limit}"):
        identify_inverse(record, model="static", terms="position-map", map_period_m=PERIOD,
                         map_harmonics=limit + 1)


@pytest.mark.parametrize("kw, match", [
    (dict(map_points=2), "invalid map_points = 2"),
    (dict(map_period_m=0.0), "invalid map_period_m = 0.0"),
    (dict(map_period_m=float("nan")), "invalid map_period_m = nan"),
    (dict(map_smoothness=-1.0), "invalid map_smoothness = -1.0"),
    (dict(map_points=8, map_harmonics=5), "a table of 8 points holds at most 4 orders"),
])
def test_bad_map_options_are_named(record, kw, match):
    with pytest.raises(fl.InputError, match=match):
        identify_inverse(record, model="static", terms="position-map", **{"map_period_m": PERIOD, **kw})


def test_map_options_without_the_map_term_and_bad_tables_are_named(record):
    with pytest.raises(fl.InputError, match="invalid map_points = 64: the fit has no position map"):
        identify_inverse(record, model="static", terms="viscous", map_points=64)
    d = fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0)
    with pytest.raises(fl.InputError, match="needs K >= 3"):
        fl.WithTerms(d, fl.Terms(map_period_m=1.0, map_table_n=(1.0, 2.0)))
    with pytest.raises(fl.InputError, match="not both"):
        fl.WithTerms(d, fl.Terms(map_period_m=1.0, map_table_n=(1.0, 2.0, 3.0), map_cos_n=(1.0,), map_sin_n=(0.0,)))
    with pytest.raises(fl.ParameterError, match="map_period_m"):
        fl.WithTerms(d, fl.Terms(map_period_m=-1.0, map_table_n=(1.0, 2.0, 3.0)))


def test_identify_on_the_command_line_takes_the_map_options_and_names_bad_ones(record, tmp_path, capsys):
    from frictionlab.cli import main

    csv = tmp_path / "r.csv"
    np.savetxt(csv, np.column_stack([record.t, record.x, record.u]), delimiter=",", header="t,x,u", comments="")
    out = tmp_path / "p.json"
    assert main(["identify", "--data", str(csv), "--model", "static", "--terms", "viscous,position-map",
                 "--map-period", str(PERIOD), "--map-points", "64", "--out", str(out)]) == 0
    from frictionlab.io.files import load_plant

    assert len(load_plant(out).friction.terms.map_table_n) == 64
    for extra, match in ((["--map-points", "2"], "invalid map-points = '2'"),
                         (["--map-smoothness", "-3"], "invalid map-smoothness = '-3'"),
                         (["--map-harmonics", "100000"], "the record resolves orders up to")):
        capsys.readouterr()
        try:
            status = main(["identify", "--data", str(csv), "--model", "static", "--terms", "viscous,position-map",
                           "--map-period", str(PERIOD), "--out", str(tmp_path / "q.json")] + extra)
        except SystemExit as e:  # argparse's own refusal of a value
            status = e.code
        assert status == 2 and match in capsys.readouterr().err, extra


def test_max_speed_fits_the_slow_rows_alone_and_names_a_bad_value(record):
    full = identify_inverse(record, model="static", terms="viscous,position-map", map_period_m=PERIOD,
                            map_harmonics=11, map_smoothness=0.0)
    slow = identify_inverse(record, model="static", terms="viscous,position-map", map_period_m=PERIOD,
                            map_harmonics=11, map_smoothness=0.0, max_speed=0.01)
    v = np.abs(protocol(record).decimated(protocol(record).v))
    assert slow.protocol_options["rows_fitted"] == int((v < 0.01).sum()) < len(v)
    assert slow.protocol_options["max_speed"] == 0.01 and "max_speed" not in full.protocol_options
    # on this record the model is right at every speed: the slow rows give the same map
    a, b = (np.asarray(f.plant.friction.terms.map_cos_n) for f in (full, slow))
    assert np.abs(a - b).max() < 0.02
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(fl.InputError, match="invalid max_speed"):
            identify_inverse(record, model="static", terms="viscous", max_speed=bad)
    with pytest.raises(fl.InputError, match="or a max_speed above"):
        identify_inverse(record, model="static", terms="viscous", max_speed=1e-9)


def test_map_max_speed_takes_the_map_from_the_slow_rows_and_the_rest_from_every_row(record):
    f = identify_inverse(record, model="static", terms="viscous,position-map", map_period_m=PERIOD, map_points=64,
                         map_max_speed=0.01)
    first = f.protocol_options["map"]["first_stage"]
    v = np.abs(protocol(record).decimated(protocol(record).v))
    assert first["rows_fitted"] == int((v < 0.01).sum()) and first["max_speed"] == 0.01
    assert "max_speed" not in f.protocol_options  # the second stage fits every row
    assert set(f.linear) <= set(f.intervals)  # the map's intervals are the first stage's
    table = np.asarray(f.plant.friction.terms.map_table_n)
    assert np.corrcoef(table, true_map())[0, 1] > 0.999
    # the record is the model's at every speed: both stages find the plant (mass 1 kg, 50 N s/m)
    assert abs(f.mass_kg - 1.0) < 0.1 and abs(f.linear["viscous_n_s_per_m"] - 50.0) < 2.0
    again = fl.identify.predict_force(f.plant, record)
    assert abs(again.relerr_percent - f.relerr_percent) < 0.5
    with pytest.raises(fl.InputError, match="give one of them"):
        identify_inverse(record, model="static", terms="viscous,position-map", map_period_m=PERIOD,
                         max_speed=0.01, map_max_speed=0.01)
    with pytest.raises(fl.InputError, match="invalid map_max_speed = 0.01: the fit has no position map"):
        identify_inverse(record, model="static", terms="viscous", map_max_speed=0.01)


def test_a_record_that_moves_one_way_says_its_map_holds_the_level():
    t = np.arange(0.0, 6.0, 1e-3)
    x = 0.004 * t + 0.0005 * np.sin(2 * np.pi * 0.5 * t)  # forward all along: 3.5-4.5 mm/s
    curve = fl.ExponentialStribeck(coulomb_n=1.0, static_n=1.2, stribeck_velocity_m_per_s=0.002, shape=1.0)
    friction = fl.WithTerms(fl.StaticFriction(curve, viscous_n_s_per_m=50.0),
                            fl.Terms(map_period_m=PERIOD, map_table_n=tuple(true_map())))
    u = fl.simulate_motion(friction, t, x).friction
    with pytest.warns(UserWarning, match="moves one way only"):
        f = identify_inverse(Record(t=t, x=x, u=u), model="static", terms="viscous,position-map",
                             map_period_m=PERIOD, map_harmonics=3)
    assert f.protocol_options["map"]["one_way"] is True


def test_a_map_is_seen_through_the_position_filter_only_where_it_reaches_a_tenth_of_its_cutoff(record):
    from frictionlab.identify.regressors import drive_position, map_columns, map_needs_filter

    p = protocol(record)
    top = float(np.max(np.abs(p.v)))  # m/s: order 1 is top/L Hz, below 10 Hz here; order 11 above
    assert top / PERIOD < 10.0 < 11 * top / PERIOD
    assert not map_needs_filter(p, PERIOD, 1) and map_needs_filter(p, PERIOD, 11)
    w = 2 * np.pi * drive_position(p) / PERIOD
    assert np.array_equal(map_columns(p, PERIOD, 1)[:, 0], np.cos(w))       # left as it is
    filtered = map_columns(p, PERIOD, 11)[:, 10]                            # through the Butterworth
    assert np.array_equal(filtered, p.filtered(np.cos(11 * w)))
    assert 0 < np.abs(filtered - np.cos(11 * w)).max() < 0.2


def test_a_rotary_files_bad_map_is_named_in_the_files_own_names(tmp_path):
    import json

    from frictionlab.io.files import load_plant, plant_to_dict

    static = fl.StaticFriction(fl.ExponentialStribeck(coulomb_n=0.3, static_n=0.35, stribeck_velocity_m_per_s=1.0,
                                                      shape=1.0), viscous_n_s_per_m=1e-3)
    plant = fl.Plant(mass_kg=2e-3, axis="rotary", friction=fl.WithTerms(
        static, fl.Terms(map_period_m=2 * np.pi, map_table_n=(0.1, -0.1, 0.2, 0.0))))
    d = plant_to_dict(plant)
    assert d["friction"]["terms"]["map_period_rad"] == 2 * np.pi and len(d["friction"]["terms"]["map_table_n_m"]) == 4
    d["friction"]["terms"]["map_period_rad"] = -1.0
    (tmp_path / "p.json").write_text(json.dumps(d))
    with pytest.raises(fl.ParameterError, match="invalid map_period_rad = -1"):
        load_plant(tmp_path / "p.json")
    d["friction"]["terms"]["map_period_rad"] = 2 * np.pi
    d["friction"]["terms"]["map_table_n_m"] = [0.1, 0.2]
    (tmp_path / "p.json").write_text(json.dumps(d))
    with pytest.raises(fl.InputError, match="invalid map_table_n_m: 2 points"):
        load_plant(tmp_path / "p.json")
