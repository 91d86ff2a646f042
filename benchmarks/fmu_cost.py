"""What an FMU step costs: the plant FMU (the paper's GMS plant) stepped by FMPy at a 1e-4 s
communication step under a held force, against `fl.simulate` of the same run (docs/fmi.md,
docs/benchmarks.md "The FMUs").

Three figures per communication step: FMPy's own loop (`simulate_fmu`, its input and output
handling included), the bare `fmi2DoStep` called through ctypes in a Python loop, and a ctypes call
that does nothing (`fmi2GetVersion`), the price of the call itself; against `simulate`'s cost per
sample. Best of five.

    python benchmarks/fmu_cost.py [--t-end 1.0]
"""
import argparse
import ctypes
import tempfile
import time
from pathlib import Path

import numpy as np

import frictionlab as fl


def best(f, n=5):
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        out.append(time.perf_counter() - t0)
    return min(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=1.0)
    a = ap.parse_args()
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    h = 1e-4
    steps = int(round(a.t_end / h))
    t = np.arange(steps + 1) * h
    u = 1.2 * np.sin(2 * np.pi * 2 * t)
    plant = fl.Plant.paper()
    with tempfile.TemporaryDirectory() as d:
        path = fl.export_fmu(plant, out=Path(d) / "p.fmu", step_s=h)
        sim = best(lambda: fl.simulate(plant, (t, u), dt_s=h))
        tt = np.repeat(t, 2)[1:]
        uu = np.repeat(u, 2)[:-1]
        sig = np.array(list(zip(tt, uu)), dtype=[("time", float), ("u", float)])
        fm = best(lambda: fmpy.simulate_fmu(str(path), stop_time=a.t_end, step_size=h, output_interval=h,
                                            input=sig, output=["x"]), n=3)
        md = fmpy.read_model_description(str(path))
        unz = fmpy.extract(str(path), str(Path(d) / "u"))
        f = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier="frictionlab_fmu", instanceName="bench")
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()
        f.setReal([0], [0.5])
        lib = f.dll
        do_step = lib.fmi2DoStep
        do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        do_step.restype = ctypes.c_int
        comp = f.component
        state = f.getFMUstate()

        def loop():
            f.setFMUstate(state)
            for k in range(steps):
                do_step(comp, k * h, h, 1)

        bare = best(loop)
        version = lib.fmi2GetVersion
        version.restype = ctypes.c_char_p

        def nothing():
            for _ in range(steps):
                version()

        call = best(nothing)
        f.freeFMUstate(state)
        f.terminate()
        f.freeInstance()
        c_step = None
        import shutil
        import subprocess

        if shutil.which("cc"):
            exe = Path(d) / "fmu_step"
            subprocess.run(["cc", "-O2", str(Path(__file__).with_name("fmu_step.c")), "-ldl", "-o", str(exe)], check=True)
            out = subprocess.run([str(exe), unz, md.guid, str(steps), repr(h)], capture_output=True, text=True,
                                 check=True)
            c_step = float(out.stdout)
        sim_sq = best(lambda: fl.simulate(plant, (t, np.where((np.arange(steps + 1) // 500) % 2, -1.2, 1.2)),
                                          dt_s=h))
    us = 1e6 / steps
    print(f"{steps} communication steps of {h:g} s (the paper's GMS plant, the integrator's step {h:g} s)")
    print(f"fl.simulate, per sample:                 {sim * us:7.3f} us")
    if c_step is not None:
        print(f"from C (SetReal, DoStep, GetReal):       {c_step * 1e6:7.3f} us against fl.simulate's "
              f"{sim_sq * us:.3f} us on the same square wave ({c_step * steps / sim_sq:.2f}x)")
    print(f"fmi2DoStep through ctypes, per step:     {bare * us:7.3f} us ({bare / sim:.1f}x simulate)")
    print(f"  of which the ctypes call (GetVersion): {call * us:7.3f} us")
    print(f"FMPy simulate_fmu, per step:             {fm * us:7.3f} us ({fm / sim:.0f}x simulate)")


if __name__ == "__main__":
    main()
