"""An identified model in the forms drives accept (frictionlab.export): each table read back and
interpolated as the drive does it gives the stated error; the ODrive map indexes the same positions."""
import json
import math

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.drive import (export, interpolate_cogging_table, interpolate_velocity_table, odrive_index,
                                position_map, read_cogging_table, read_odrive_map, read_velocity_table,
                                steady_friction)


def _motor(period=2 * math.pi):
    terms = fl.Terms(map_period_m=period, map_cos_n=(0.1, 0, 0, 0, 0, 0, 0.3, 0.05),
                     map_sin_n=(0, 0.02, 0, 0, 0, 0, -0.2, 0))
    static = fl.StaticFriction(stribeck=fl.ExponentialStribeck(coulomb_n=0.3, static_n=0.35,
                                                               stribeck_velocity_m_per_s=1.0, shape=1.0),
                               viscous_n_s_per_m=1e-3)
    return fl.Plant(mass_kg=2.3e-3, friction=fl.WithTerms(static, terms), axis="rotary")


@pytest.mark.parametrize("points", [5, 20])
def test_a_velocity_table_read_back_deviates_as_stated_and_beats_even_breakpoints(tmp_path, points):
    plant = fl.Plant.paper()
    with pytest.warns(UserWarning, match="drops presliding"):  # GMS as a table: what it drops is named
        r = export(plant, "velocity-table", tmp_path / "v.csv", points=points, max_velocity=0.2, plot=tmp_path / "v.png")
    assert (tmp_path / "v.png").stat().st_size > 10_000
    d, v, f, meta = read_velocity_table(tmp_path / "v.csv")
    assert len(v) == 2 * points and meta["max_deviation"] == r["max_deviation"]
    # an independent grid, both sides, the drive's interpolation against the model's curve
    s = np.concatenate([np.geomspace(1e-9, 0.2, 20001), np.linspace(0, 0.2, 20001)[1:]])  # v = 0: any level in ±F_S
    grid = np.concatenate([-s, s])
    dev = np.abs(interpolate_velocity_table(d, v, f, grid) - steady_friction(plant.friction, grid)).max()
    assert dev == pytest.approx(r["max_deviation"], rel=0.02)
    # the same count of breakpoints evenly spaced deviates more
    even = np.linspace(0, 0.2, points)
    fe = steady_friction(plant.friction, np.maximum(even, 1e-300))
    dev_even = np.abs(np.interp(s, even, fe) - steady_friction(plant.friction, np.maximum(s, 1e-300))).max()
    assert r["max_deviation"] < 0.5 * dev_even
    assert r["max_deviation"] < (0.05 if points == 5 else 0.0025)  # N: of a 1.05 N static peak


def test_a_cogging_table_read_back_differs_from_the_map_as_stated(tmp_path):
    plant = _motor()
    L, P = position_map(plant.friction)
    for K, kw in ((64, {}), (256, {"int8": True})):
        r = export(plant, "cogging-table", tmp_path / f"c{K}.csv", points=K, plot=tmp_path / "c.png", **kw)
        period, values, scale, meta = read_cogging_table(tmp_path / f"c{K}.csv")
        x = np.random.default_rng(K).uniform(-20, 20, 20000)
        err = np.abs(interpolate_cogging_table(period, values, x, scale=scale) - P(x)).max()
        assert err <= r["max_error"] * 1.02 and err >= 0.8 * r["max_error"]
        assert (scale is None) == (not kw) and json.loads((tmp_path / f"c{K}.csv.json").read_text())["unit"] == "force_n_m"
    assert r["scale"] == pytest.approx(r["amplitude"] / 127)
    with pytest.raises(fl.InputError, match=r"clip by .* a scale >= "):
        export(plant, "cogging-table", tmp_path / "x.csv", points=64, int8_scale=1e-3)
    with pytest.raises(fl.InputError, match="K >= 3"):
        export(plant, "cogging-table", tmp_path / "x.csv", points=2)
    with pytest.raises(fl.InputError, match="no position map"), pytest.warns(UserWarning, match="drops presliding"):
        export(fl.Plant.paper(), "cogging-table", tmp_path / "x.csv", points=64)


def test_an_odrive_map_indexes_the_positions_the_firmware_reads(tmp_path):
    plant = _motor()
    L, P = position_map(plant.friction)
    r = export(plant, "odrive-anticogging", tmp_path / "od.csv", current_units=True)
    values, meta = read_odrive_map(tmp_path / "od.csv")
    assert len(values) == 8192 and meta["unit"] == "A"
    counts = np.random.default_rng(0).uniform(-1e5, 1e5, 5000)  # continuous across turns, both ways
    got = values[odrive_index(counts, 8192, "fork-54611550")]
    assert np.abs(got - P(2 * np.pi * counts / 8192)).max() <= r["max_error"] * 1.001
    loader = (tmp_path / "od.odrivetool.py").read_text()
    assert "odrv0.axis0.controller.write_anticogging_map(i, v)" in loader and loader.count(",\n") == 8191
    # mainline: 3600 entries of N·m by the turn's fraction; the model in amperes needs the torque constant
    with pytest.raises(fl.InputError, match="missing torque_constant"):
        export(plant, "odrive-anticogging", tmp_path / "m.csv", current_units=True, firmware="mainline")
    r = export(plant, "odrive-anticogging", tmp_path / "m.csv", current_units=True, firmware="mainline",
               torque_constant=0.0085, plot=tmp_path / "m.png")
    assert (tmp_path / "m.png").stat().st_size > 10_000
    values, meta = read_odrive_map(tmp_path / "m.csv")
    got = values[odrive_index(counts, 8192, "mainline")]
    assert len(values) == 3600 and np.abs(got - 0.0085 * P(2 * np.pi * counts / 8192)).max() <= r["max_error"] * 1.001
    with pytest.raises(fl.InputError, match="does not divide one revolution"):
        export(_motor(period=2.0), "odrive-anticogging", tmp_path / "x.csv", current_units=True)


def test_bad_exports_are_named_errors_with_exit_2(tmp_path, capsys):
    params = tmp_path / "p.json"
    params.write_text(json.dumps(fl.io.plant_to_dict(fl.Plant.paper())))
    for extra, match in ((["--format", "cogging-table", "--points", "16"], "no position map"),
                         (["--format", "velocity-table", "--points", "5"], "missing points or max_velocity"),
                         (["--format", "odrive-anticogging"], "no position map"),
                         (["--format", "c-header", "--name", "lower"], "upper-case C identifier")):
        assert main(["export", "--params", str(params), "--out", str(tmp_path / "o")] + extra) == 2, extra
        assert match in capsys.readouterr().err, extra


def test_a_model_whose_map_is_a_table_exports_as_a_cogging_table_and_an_odrive_map(tmp_path):
    """A table map (map_table_n, the periodic Catmull-Rom cubic) tabulates like a series: read back, the
    drive's interpolation differs from the map as stated; the ODrive map indexes the same positions."""
    u = np.arange(512) / 512
    table = tuple(0.3 * np.cos(2 * np.pi * 7 * u) + 0.1 * np.sin(2 * np.pi * 36 * u))
    base = _motor().friction.model
    plant = fl.Plant(mass_kg=2.3e-3, friction=fl.WithTerms(base, fl.Terms(map_period_m=2 * math.pi, map_table_n=table)),
                     axis="rotary")
    L, P = position_map(plant.friction)
    assert np.allclose(P(2 * np.pi * u), table, atol=1e-12)  # the map passes through its points
    r = export(plant, "cogging-table", tmp_path / "c.csv", points=1024)
    period, values, scale, meta = read_cogging_table(tmp_path / "c.csv")
    x = np.random.default_rng(5).uniform(-20, 20, 20000)
    err = np.abs(interpolate_cogging_table(period, values, x, scale=scale) - P(x)).max()
    assert err <= r["max_error"] * 1.02 and err >= 0.8 * r["max_error"] and r["max_error"] < 0.01
    r = export(plant, "odrive-anticogging", tmp_path / "od.csv", current_units=True)
    values, meta = read_odrive_map(tmp_path / "od.csv")
    counts = np.random.default_rng(1).uniform(-1e5, 1e5, 5000)
    assert np.abs(values[odrive_index(counts, 8192, "fork-54611550")] - P(2 * np.pi * counts / 8192)).max() \
        <= r["max_error"] * 1.001
