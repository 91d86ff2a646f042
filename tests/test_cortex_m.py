"""The single-precision path on the drive's processor: no double-precision arithmetic reachable from
an f32 step of the C ABI's thumbv7em build (the Cortex-M4F has a single-precision FPU only, so a
double becomes a call into the compiler's software helpers), read from the disassembly, with a
scratch `double` in the same steps as the check that it can fail; and the C ABI on the emulated
Cortex-M4F and M7 (scripts/cortex-m.sh) against this machine, bit for bit."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TARGET = "thumbv7em-none-eabihf"
sys.path.insert(0, str(ROOT / "scripts"))
from arm_callgraph import call_graph, doubles_reached, llvm_tool, reachable  # noqa: E402


def _needs_tools():
    if shutil.which("rustup") is None or shutil.which("cargo") is None:
        return "needs rustup and cargo"
    installed = subprocess.run(["rustup", "target", "list", "--installed"], capture_output=True, text=True).stdout
    if TARGET not in installed.split():
        return f"needs the {TARGET} target (rustup target add {TARGET})"
    if llvm_tool("llvm-objdump") is None:
        return "needs an objdump for ARM (rustup component add llvm-tools, or binutils-arm-none-eabi)"
    return None


MISSING = _needs_tools()
pytestmark = pytest.mark.skipif(MISSING is not None and os.environ.get("CI") != "true", reason=str(MISSING))

#: The single-precision steps of the C ABI.
F32_STEPS = [f"fl_{k}_sp_step{c}" for k in ("pid", "dob", "feedforward", "adaptive_gms", "adaptive_model")
             for c in ("", "_checked")]


def _graph_of_build(*extra):
    """The release thumbv7em build's call graph (`extra`: cargo's options for another build)."""
    assert MISSING is None, MISSING
    target_dir = ROOT / "target"
    if extra:
        target_dir = target_dir / "scratch-double"
    subprocess.run(["cargo", "build", "-p", "frictionlab-ffi", "--release", "--target", TARGET, "--locked", "--quiet",
                    "--target-dir", str(target_dir), *extra], cwd=ROOT, check=True, timeout=1800)
    return call_graph(target_dir / TARGET / "release" / "libfrictionlab_ffi.a", llvm_tool("llvm-objdump"))


@pytest.fixture(scope="module")
def graph():
    return _graph_of_build()


@pytest.mark.parametrize("step", F32_STEPS)
def test_no_double_precision_is_reachable_from_an_f32_step(graph, step):
    assert step in graph, f"{step} is not in the build"
    # (a step inlined whole calls nothing; that the graph is read at all, the checks below show)
    assert doubles_reached(graph, step) == []


def test_the_check_fails_on_a_scratch_double():
    """The negative check: the same build with one `double` multiplication in every single-precision
    step (the C ABI's test-only feature `scratch-double`) fails the check at every f32 step."""
    scratch = _graph_of_build("--features", "scratch-double")
    for step in F32_STEPS:
        found = doubles_reached(scratch, step)
        assert {"__aeabi_f2d", "__aeabi_dmul", "__aeabi_d2f"} <= set(found), (step, found)


def test_the_check_finds_the_double_interfaces_doubles(graph):
    """The double interface's steps (the same laws in f64, and the f32 law behind a double interface)
    reach the helpers."""
    assert sum(len(v) for v in graph.values()) > 100
    assert len(reachable(graph, "fl_adaptive_gms_sp_step")) > 1  # the f32 law's maths: expf, sqrtf
    for step in ("fl_pid_step_checked", "fl_dob_step_checked", "fl_adaptive_gms_step_checked",
                 "fl_adaptive_gms_f32_step_checked"):
        found = doubles_reached(graph, step)
        assert any(f.startswith("__aeabi_d") for f in found), (step, found)
    # the f32 law behind the double interface converts its inputs and output: f2d and d2f
    assert {"__aeabi_f2d", "__aeabi_d2f"} <= set(doubles_reached(graph, "fl_adaptive_gms_f32_step_checked"))


# ---------------------------------------------------------------- the emulated Cortex-M4F and M7

#: What the budget lists; the harness also replays the f32 law behind the double interface.
NAMES = ["pid", "pid-f32", "dob", "dob-f32", "feedforward", "feedforward-f32", "adaptive", "adaptive-f32",
         "model-based", "adaptive-model", "adaptive-model-f32"]
# (the double adaptive-model step's bits are the core's by crates/frictionlab-ffi/tests/adaptive_model.rs;
# its replay here would add half a minute to the suite for what that test shows)
REPLAYED = [n for n in NAMES if n != "adaptive-model"] + ["adaptive-f32-double"]
QEMU = shutil.which("qemu-system-arm")
emulator = pytest.mark.skipif(QEMU is None and os.environ.get("CI") != "true",
                              reason="needs qemu-system-arm (Debian: apt-get install qemu-system-arm)")


def _stream(tmp_path, reference, encoder, name):
    import numpy as np

    import frictionlab as fl

    sensing = fl.Sensing(encoder_resolution_m=1e-8, velocity="difference") if encoder else None
    r = fl.track(fl.Plant.paper(), fl.AdaptiveGMS.paper(), fl.named_reference(reference), t_end_s=0.2,
                 sensing=sensing)
    s = np.column_stack([r.time, r.x_measured, r.v_measured, r.x_ref, r.v_ref, r.a_ref])
    path = tmp_path / f"{name}.csv"
    np.savetxt(path, s, delimiter=",", header="t_s,x_m,v_m_per_s,x_ref_m,v_ref_m_per_s,a_ref_m_per_s2", comments="",
               fmt="%.17g")
    return path


def _replay(name, stream, out, *extra):
    p = subprocess.run(["bash", str(ROOT / "scripts" / "cortex-m.sh"), "replay", "--controller", name, "--stream",
                        str(stream), "--out", str(out), *extra], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    return out.read_text()


@pytest.fixture(scope="module")
def streams(tmp_path_factory):
    d = tmp_path_factory.mktemp("streams")
    return {f"{ref}-{'10nm' if enc else 'ideal'}": _stream(d, ref, enc, f"{ref}-{enc}")
            for ref in ("triangle", "random-step") for enc in (False, True)}


@emulator
@pytest.mark.parametrize("name", REPLAYED)
def test_the_emulated_m4f_gives_the_hosts_bits(streams, tmp_path, name):
    """Every controller, every stream: the C ABI on the emulated Cortex-M4F and on this machine (the
    same maths: libm on both) command the same forces, bit for bit."""
    for label, stream in streams.items():
        target = _replay(name, stream, tmp_path / f"{label}-m4.csv")
        host = _replay(name, stream, tmp_path / f"{label}-host.csv", "--host")
        lines = target.splitlines()
        assert lines[0] == "u_n,u_bits" and len(lines) == 2002
        assert len(lines[5].split(",")[1]) == (8 if name.endswith("-f32") else 16)
        assert target == host, f"{name} on {label}: the first difference at row " \
            f"{next(i for i, (a, b) in enumerate(zip(target.splitlines(), host.splitlines())) if a != b)}"


@emulator
def test_a_perturbed_stream_gives_other_bits(streams, tmp_path):
    """The negative check: one position one nanometre off, and the forces from that sample on differ."""
    src = streams["triangle-10nm"].read_text().splitlines()
    row = src[1000].split(",")
    row[1] = repr(float(row[1]) + 1e-9)
    src[1000] = ",".join(row)
    bad = tmp_path / "perturbed.csv"
    bad.write_text("\n".join(src) + "\n")
    for name in ("pid-f32", "adaptive"):
        a = _replay(name, streams["triangle-10nm"], tmp_path / "a.csv", "--host").splitlines()
        b = _replay(name, bad, tmp_path / "b.csv").splitlines()
        assert a[:1000] == b[:1000]  # row 0 is the header: samples 0-998 agree
        assert a[1000] != b[1000]


@emulator
@pytest.mark.parametrize("name", ["pid", "adaptive", "adaptive-f32", "model-based"])
def test_the_emulated_m7_gives_the_hosts_bits(streams, tmp_path, name):
    """The double path on a Cortex-M7 with the double-precision FPU: the same bits again."""
    stream = streams["random-step-10nm"]
    assert _replay(name, stream, tmp_path / "m7.csv", "--m7") == _replay(name, stream, tmp_path / "h.csv", "--host")


@emulator
def test_the_budget_lists_every_controller(tmp_path):
    p = subprocess.run(["bash", str(ROOT / "scripts" / "cortex-m.sh"), "budget"], capture_output=True, text=True,
                       timeout=900)
    assert p.returncode == 0, p.stderr
    lines = [l.split() for l in p.stdout.splitlines() if l and not l.startswith("#")]
    assert lines[0] == ["NAME", "INSTRUCTIONS_PER_STEP", "STACK_BYTES", "FLASH_BYTES", "STATE_BYTES"]
    rows = {w[0]: [int(v) for v in w[1:]] for w in lines[1:]}
    assert list(rows) == NAMES
    # the single-precision path is what makes the M4F's budget: software double costs it 10x or more
    for name in ("pid", "dob", "feedforward", "adaptive"):
        assert rows[name][0] > 8 * rows[f"{name}-f32"][0], (name, rows[name], rows[f"{name}-f32"])
    assert all(r[1] > 0 and r[2] > 0 and r[3] > 0 for r in rows.values())
