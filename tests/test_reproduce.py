"""A shortened reproduction (seconds): the files, the summary schema and the LS column of Table I."""
import json

import numpy as np
import pytest

from frictionlab.cli import main
from frictionlab.paper.table1 import PAPER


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


def test_ls_column_reproduces_table_1_within_one_percent(quick):
    s = json.loads((quick / "summary.json").read_text())
    ours = np.array(s["table1"]["ls"]["beta"])
    paper = np.array(PAPER["beta"]["ls_true"])
    np.testing.assert_allclose(ours, paper, rtol=0.01)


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
