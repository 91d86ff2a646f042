"""The closed loop's cost per sample at Ts = dt = 1e-4 from Python, three ways, and their ratios:
the adaptive compensator unrecorded (every 1000th sample), the same recording every sample
(``fl.track``'s default: the estimates, V and the model error), and PD unrecorded.

Each is timed at 0.5 and 2.5 simulated seconds, interleaved, the least of 9; the difference over
the 20,000 samples between is the marginal cost. One line, so that two builds can be run
alternately in the same hour (docs/benchmarks.md, "The loop at one plant step per sample"):

    taskset -c 1 python benchmarks/loop_costs.py
"""
import time

import frictionlab as fl


def main():
    plant, ref = fl.Plant.paper(), fl.Triangle()
    runs = {"adaptive": lambda t: fl.track(plant, fl.AdaptiveGMS.paper(), ref, t_end_s=t, record_every=1000),
            "recorded": lambda t: fl.track(plant, fl.AdaptiveGMS.paper(), ref, t_end_s=t),
            "pd": lambda t: fl.track(plant, fl.PID.paper_pd(), ref, t_end_s=t, record_every=1000)}
    times = {k: {0.5: [], 2.5: []} for k in runs}
    for run in runs.values():
        run(0.5), run(2.5)
    for _ in range(9):
        for k, run in runs.items():
            for t_end in (0.5, 2.5):
                t0 = time.perf_counter()
                run(t_end)
                times[k][t_end].append(time.perf_counter() - t0)
    ns = {k: (min(v[2.5]) - min(v[0.5])) / 20_000 * 1e9 for k, v in times.items()}
    print(" ".join(f"{k} {x:.1f} ns" for k, x in ns.items()),
          f"| adaptive/PD {ns['adaptive'] / ns['pd']:.2f}, recorded/unrecorded {ns['recorded'] / ns['adaptive']:.2f}")


if __name__ == "__main__":
    main()
