"""The Python API behaves as a user expects: values compare, inputs are not aliased, names agree."""
import numpy as np
import pytest

import frictionlab as fl
from frictionlab import control

PLANT = fl.Plant.paper()


def _results():
    sim = fl.simulate(PLANT, fl.ForceProfile([0, 0.02, 0.04], [1.2, -1.2, 0.0]), log_switches=10)
    t = np.linspace(0, 0.1, 101)
    motion = fl.simulate_motion(fl.GMS.paper(), t, 1e-3 * t)
    tracking = fl.track(PLANT, fl.PID.paper_pd(), fl.Step(1e-4), t_end_s=0.05)
    return {"simulation": sim, "motion": motion, "tracking": tracking, "switches": sim.switches}


def test_a_force_profile_is_its_own_copy_and_a_value():
    t, u = np.array([0.0, 0.1, 0.2]), np.array([1.0, -1.0, 0.0])
    p = fl.ForceProfile(t, u)
    t[1], u[0] = 5.0, 9.0
    assert p.t[1] == 0.1 and p.u[0] == 1.0, "the caller's arrays changed the profile"
    with pytest.raises(ValueError, match="read-only"):
        p.u[0] = 3.0
    q = fl.ForceProfile([0.0, 0.1, 0.2], [1.0, -1.0, 0.0])
    assert p == q and hash(p) == hash(q)
    assert p != fl.ForceProfile([0.0, 0.1, 0.2], [1.0, -1.0, 0.5])
    assert len({p, q}) == 1


def test_results_compare_and_hash_by_identity():
    first, again = _results(), _results()
    for name, r in first.items():
        other = again[name]
        # the same run twice gives equal arrays but two results: identity, not value, decides
        assert np.array_equal(r.time, other.time), name
        assert (r == other) is False and (r != other) is True, name
        assert hash(r) == object.__hash__(r), name
        assert len({r, other, r}) == 2, name


@pytest.mark.parametrize("name", ["simulation", "motion", "tracking", "switches"])
def test_every_result_has_columns_csv_and_pandas(name, tmp_path):
    pd = pytest.importorskip("pandas")
    r = _results()[name]
    cols = r.columns()
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == len(next(iter(cols.values())))
    assert list(df.columns) == list(cols)[1:] and df.index.name == next(iter(cols))
    path = r.to_csv(tmp_path / f"{name}.csv")
    assert path.read_text().splitlines()[0] == ",".join(cols)


def test_the_switch_log_and_every_result_name_time_the_same_way():
    # every result's times are `time` [s], written as the CSV's first column `t`; none is named otherwise
    for name, r in _results().items():
        cols = r.columns()
        assert list(cols)[0] == "t" and cols["t"] is r.time, name
        assert not any(hasattr(r, alias) for alias in ("t", "times", "t_s")), name
    log = _results()["switches"]
    assert len(log.time) == 10 and np.all(np.diff(log.time) >= 0) and log.time[0] > 0


@pytest.mark.parametrize("name, n_axes", [("simulation", 3), ("motion", 1), ("tracking", 2)])
def test_plot_takes_ax_everywhere(name, n_axes):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = _results()[name]
    fig, ax = plt.subplots(n_axes, 1, squeeze=False)
    given = ax[:, 0] if n_axes > 1 else ax[0, 0]
    got = r.plot(ax=given)
    assert np.all(np.asarray(got) == np.asarray(given))
    plt.close(fig)


def test_rms_takes_times():
    r = fl.track(PLANT, fl.PID.paper_pd(), fl.Step(1e-4), t_end_s=0.5)
    e, t = r.error, r.time
    assert r.rms() == pytest.approx(np.sqrt(np.mean(e ** 2)), rel=1e-15)
    assert r.rms(0.1, 0.2) == pytest.approx(np.sqrt(np.mean(e[(t >= 0.1 - 1e-12) & (t < 0.2 - 1e-12)] ** 2)), rel=1e-15)
    assert r.rms_second_half() == r.rms(0.25)
    with pytest.raises(fl.InputError, match="no sample"):
        r.rms(0.6, 0.7)


def test_control_exports_what_it_defines():
    for name in ("adapt_in_stages", "AdaptationStage", "PAPER_ADAPTATION"):
        assert name in control.__all__
    assert set(control.__all__) <= set(fl.__all__)
