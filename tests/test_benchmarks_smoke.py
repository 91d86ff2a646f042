"""The benchmark script runs and reports the agreed schema (a smoke test: no timing is asserted)."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_compare_quick_writes_the_schema(tmp_path):
    out = tmp_path / "b.json"
    p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "compare.py"), "--quick", "--json", str(out),
                        "--png", str(tmp_path / "wp.png")], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    data = json.loads(out.read_text())
    names = {r["name"] for r in data["results"]}
    assert {"frictionlab", "scipy-solve_ivp", "python-loop"} <= names
    for r in data["results"]:
        assert {"name", "seconds_per_sim_second", "max_abs_error_m", "ns_per_step"} <= set(r)
    # accuracy is part of the contract: frictionlab at its default step beats 1e-9 m here
    fl = next(r for r in data["results"] if r["name"] == "frictionlab" and r["setting"] == "dt=0.0001")
    assert fl["max_abs_error_m"] < 1e-9
    assert (tmp_path / "wp.png").stat().st_size > 1000
    assert {t["target"].split(" ")[0] for t in data["targets"]} >= {"PD", "closed", "batch"}
    assert all(t["ratio"] > 0 for t in data["targets"])
    # one plant step per sample is reported beside the targets, under both controllers
    loops = [i["what"] for i in data["information"]]
    assert "adaptive" in loops[0] and "PD" in loops[1] and "recording every sample" in loops[2]
    assert all(i["ns_per_plant_step"] > 0 and i["ms_per_sim_second"] > 0 for i in data["information"])


def test_long_runs_runs_at_a_tiny_duration(tmp_path):
    out = tmp_path / "long.json"
    table = tmp_path / "long.md"
    p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "long_runs.py"), "--hours", "0.0005",
                        "--json", str(out), "--markdown", str(table)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    rows = json.loads(out.read_text())
    assert len(rows) == 36 and all(r["ok"] for r in rows)
    assert {"m_range", "delta_range", "beta_1_range", "k_1_range"} <= set(rows[0])
    lines = table.read_text().splitlines()
    assert len(lines) == 2 + 12 and all("| 3/3 |" in line for line in lines[2:])


def test_realism_runs_at_a_small_size(tmp_path):
    out, table = tmp_path / "realism.json", tmp_path / "realism.md"
    p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "realism.py"), "--adapt", "2", "--hunt-s", "2",
                        "--json", str(out), "--markdown", str(table)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    data = json.loads(out.read_text())
    assert len(data["comparison"]) == 2 * 7 and len(data["hunting"]) == 5 * 3
    for row in data["comparison"]:
        rms = {c: row[c]["rms_m"] for c in ("PD", "PID", "adaptive", "oracle")}
        # in every loop the oracle (the true friction) and the adaptive compensator beat the PD; the
        # adaptive one beats the PID tenfold (measured: 24x to 110x at this size), except where the
        # drive saturates nearly all the time (0.45 N on random steps: every controller about equal)
        assert 0 < rms["oracle"] < rms["PD"] and rms["adaptive"] < rms["PD"], row
        if row["loop"] != "saturation 0.45 N" or row["reference"] != "random steps":
            assert rms["adaptive"] < rms["PID"] / 10, row
    # the table is the data: every row's numbers, as the JSON holds them
    text = table.read_text()
    for row in data["comparison"]:
        cells = " | ".join(f"{row[c]['rms_m']:.2e}" for c in ("PD", "PID", "adaptive", "oracle"))
        assert f"| {row['loop']} | {row['reference']} | {cells} |" in text, row
    for h in data["hunting"]:
        assert f"| {h['loop']} | {h['controller']} | {h['breakaways']} | {h['error_p2p_m']:.2e} |" in text, h
