"""Every Python snippet of README.md runs (so the front page cannot rot) and shows what its comments
say it shows."""
import re
from pathlib import Path

import matplotlib
import numpy as np

import frictionlab as fl

matplotlib.use("Agg")

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_snippets_run_and_show_what_they_say(monkeypatch, paper_adaptation):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) == 3, "README's Python examples: the open loop, the adaptive loop, the real loop"
    # the 60 s adaptation of the second block is the one the other tests share (conftest.py), not a rerun
    real_adapt_first = fl.adapt_first

    def adapt_first(plant, controller, seconds, **kw):
        if plant == fl.Plant.paper() and controller == fl.AdaptiveGMS.paper() and seconds == 60.0 and not kw:
            return paper_adaptation
        return real_adapt_first(plant, controller, seconds, **kw)

    monkeypatch.setattr(fl, "adapt_first", adapt_first)
    ns = {}
    exec(compile(blocks[0], "README.md", "exec"), ns)  # noqa: S102 - our own documentation
    r, loop = ns["r"], ns["loop"]
    # a trajectory, a row per step: it sticks and it slips, both ways
    assert len(r.time) == 4001 and r.time[-1] == 0.4
    assert r.sticking.all(axis=0).any() and (~r.sticking).all(axis=0).any()
    assert r.v.max() > 0 > r.v.min()
    assert loop.dissipated_energy() > 0
    exec(compile(blocks[1], "README.md", "exec"), ns)  # noqa: S102
    # after the adaptation the compensator tracks the triangle well below PID's 5e-6 m
    r = ns["r"]
    assert r.rms_second_half() < 5e-7 and np.isfinite(r.estimates["V"]).all()
    assert fl.AdaptiveGMS.paper().estimates is None and ns["ctrl"].estimates is not None  # it learned
    exec(compile(blocks[2], "README.md", "exec"), ns)  # noqa: S102
    r = ns["r"]
    # behind the encoder the controller sees a quantised position; the drive's limit bounds the force
    assert np.all(np.abs(np.round(r.x_measured / 10e-9) * 10e-9 - r.x_measured) < 1e-15)
    assert np.abs(r.u).max() <= 5.0 and r.rms_second_half() < 1e-5
    import matplotlib.pyplot as plt
    plt.close("all")


def _cli_block():
    """The README's command summary: one entry per command line (continuation lines joined)."""
    text = README.read_text()
    block = text[text.index("Command line:"):]
    block = block[block.index("```sh\n") + 6:]
    block = block[:block.index("```")]
    entries = []
    for line in block.splitlines():
        if line.startswith("frictionlab "):
            entries.append(line)
        elif entries:
            entries[-1] += " " + line.strip()
    return entries


def test_the_readme_command_summary_is_the_command_line():
    """Every command of the CLI is in the README's summary, every flag it shows is one the command
    takes, and every set of choices it shows in braces is the command's whole set."""
    from frictionlab.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    entries = _cli_block()
    shown = {e.split()[1] for e in entries}
    assert shown == set(sub.choices), f"missing: {set(sub.choices) - shown}; unknown: {shown - set(sub.choices)}"
    for e in entries:
        command = sub.choices[e.split()[1]]
        nested = next((a for a in command._actions if a.__class__.__name__ == "_SubParsersAction"), None)
        if nested is not None:  # a command of actions (frictionlab actuator identify ...)
            assert e.split()[2] in nested.choices, f"{e.split()[1]}: no action {e.split()[2]}"
            command = nested.choices[e.split()[2]]
        flags = {o: a for a in command._actions for o in a.option_strings}
        code = e.split(" #")[0]
        for flag in re.findall(r"(--[a-z][a-z0-9-]*)", code):
            assert flag in flags, f"{e.split()[1]}: the README shows {flag}, which the command does not take"
        for flag, choices in re.findall(r"(--[a-z][a-z0-9-]*) \{([^}]*)\}", code):
            want = [str(c) for c in flags[flag].choices]
            assert choices.split(",") == want, f"{e.split()[1]} {flag}: README {{{choices}}}, the CLI {want}"
