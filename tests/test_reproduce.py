"""A shortened reproduction (seconds): the files, the summary schema and the LS column of Table I."""
import json

import numpy as np
import pytest

from frictionlab.cli import main
from frictionlab.paper.table1 import PAPER
from conftest import independent_polynomial_fit


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    assert main(["reproduce", "--out", str(out), "--quick"]) == 0
    return out


def test_files(quick):
    for name in ["fig3.png", "fig4.png", "fig5.png", "fig6.png", "fig7.png", "fig3.csv", "fig4.csv", "fig5.csv",
                 "fig6.csv", "fig7.csv", "table1.csv", "table1.md", "summary.json", "report.md"]:
        assert (quick / name).stat().st_size > 100, name


def test_summary_schema(quick):
    s = json.loads((quick / "summary.json").read_text())
    t = s["table1"]
    assert len(t["ls"]["beta"]) == 4 and len(t["ls"]["fit_interval_m_per_s"]) == 2
    for key in ("converged", "initial"):
        assert len(t[key]["beta"]) == 4 and len(t[key]["k"]) == 4
    assert len(t["true"]["k"]) == 4
    assert s["fig3"]["order"] == list(range(1, 11))
    assert len(s["fig3"]["max_abs_error"]) == 10 and len(s["fig3"]["rms_error"]) == 10
    for ref in ("random_step", "ramp"):
        for ctrl in ("pd", "pid", "adaptive"):
            m = s["tracking"][ref][ctrl]
            assert set(m) >= {"rms", "max", "steady_state"} and all(np.isfinite(v) for v in m.values())
    assert s["seconds"] > 0


def test_ls_column_is_the_least_squares_fit_on_its_interval(quick):
    """Table I's LS column is the least-squares polynomial of the paper's curve on Ω. Ω itself was
    chosen (by a search, docs/paper-notes.md) so that this column lands on the paper's: agreeing with
    the paper is what Ω was picked for, not evidence of the fit, so the fit is checked against an
    independent least squares on the same Ω and samples; and that it stays near the paper's column
    (within 1%) is kept as the regression check of the choice of Ω."""
    import frictionlab as fl
    from frictionlab.identify.steady import PAPER_FIT_SAMPLES

    s = json.loads((quick / "summary.json").read_text())
    ours = np.array(s["table1"]["ls"]["beta"])
    omega = s["table1"]["ls"]["fit_interval_m_per_s"]
    want = independent_polynomial_fit(fl.ExponentialStribeck.paper(), 4, omega, PAPER_FIT_SAMPLES)
    np.testing.assert_allclose(ours, want, rtol=1e-8)
    np.testing.assert_allclose(ours, np.array(PAPER["beta"]["ls_true"]), rtol=0.01)


def test_fig3_errors_fall_with_order(quick):
    s = json.loads((quick / "summary.json").read_text())
    e = np.array(s["fig3"]["rms_error"])
    assert np.all(np.diff(e) <= 1e-12) and e[3] < e[0] / 10


def test_deterministic(quick, tmp_path):
    assert main(["reproduce", "--out", str(tmp_path), "--quick"]) == 0
    a = json.loads((quick / "summary.json").read_text())
    b = json.loads((tmp_path / "summary.json").read_text())
    a.pop("seconds"), b.pop("seconds")
    assert a == b


def test_the_reports_verdicts_follow_the_numbers():
    """report.md judges each claim from the run's numbers: the same report with other numbers says otherwise."""
    import importlib
    rp = importlib.import_module("frictionlab.paper.reproduce")

    def summary(pd_ss, pid_ss, pid_max):
        m = lambda rms, mx, ss: {"rms": rms, "max": mx, "steady_state": ss}  # noqa: E731
        return {"tracking": {"random_step": {"adaptive": m(1e-7, 4e-7, 1e-7), "pd": m(9e-6, 2e-5, pd_ss),
                                             "pid": m(5e-6, 2e-5, 9e-7)},
                             "ramp": {"adaptive": m(1e-8, 6e-8, 1e-11), "pd": m(2e-5, 2.3e-5, 2.3e-5),
                                      "pid": m(1.4e-6, pid_max, pid_ss)}},
                "table1": {"converged": {"beta": [0.9], "k": []}, "ls": {"beta": [0.92], "fit_interval_m_per_s": []},
                           "true": {"k": []}},
                "fig3": {"max_abs_error": []}, "adaptation": {"stages": [], "rms_first_quarter": 0, "rms_last_quarter": 0},
                "seconds": 1.0, "quick": False}
    rows = [{"parameter": "β_1", "initial": 0.3, "converged_ours": 0.9, "ls_true_ours": 0.92, "converged_paper": 0.88,
             "ls_true_paper": 0.92, "converged_rel_diff": 0.01, "ls_true_rel_diff": 0.001}]
    settled = rp._report(summary(9e-6, 4e-16, 5e-6), rows, {"ramp": {"pd": 1e-18, "pid": 1e-17}})
    assert "PID settles" in settled and "PID does not reproduce" in settled
    cycling = rp._report(summary(9e-6, 2e-6, 5e-6), rows, {"ramp": {"pd": 1e-18, "pid": 4e-6}})
    assert "PID keeps oscillating" in cycling and "limit cycles: PD does not reproduce, PID reproduces" in cycling
    small_pd = rp._report(summary(5e-7, 4e-16, 5e-6), rows, {"ramp": {"pd": 1e-18, "pid": 1e-17}})
    assert "PD's error is considerable (> 10× the adaptive one's): does not reproduce" in small_pd


def test_the_default_csvs_are_every_kth_row_of_the_full_ones(quick, tmp_path):
    from frictionlab.paper.reproduce import FIG45_EVERY

    assert main(["reproduce", "--out", str(tmp_path), "--quick", "--full"]) == 0
    for name in ("fig4.csv", "fig5.csv"):
        full = (tmp_path / name).read_text().splitlines()
        short = (quick / name).read_text().splitlines()
        assert short[0] == full[0]  # the header
        assert short[1:] == full[1::FIG45_EVERY], name
        assert len(short) - 1 == -(-(len(full) - 1) // FIG45_EVERY)
    # the figures and the summary do not depend on it
    a = json.loads((quick / "summary.json").read_text())
    b = json.loads((tmp_path / "summary.json").read_text())
    a.pop("seconds"), b.pop("seconds")
    assert a == b
