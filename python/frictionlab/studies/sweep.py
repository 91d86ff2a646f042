"""Monte Carlo sweeps: one controller, thousands of closed-loop runs over plant mismatch, sensing
settings and seeds, each reduced to its metrics.

A sweep is a TOML file (``frictionlab sweep --config SWEEP.toml --out DIR``)::

    [base]                        # the scenario every run starts from
    controller = "adaptive"       # pd | pid | adaptive | oracle | model-based
    adapt_first_s = 60.0          # adaptive: adapt this long on the multisine first (nominal plant)
    reference = "triangle"        # step | random-step | ramp | triangle | multisine
    t_end_s = 4.0
    metrics_from_s = 2.0          # RMS and max error over t >= this
    sample_s = 1e-4
    record_every = 10             # the metrics read every k-th sample
    params = "plant.toml"         # optional: the nominal plant (default: the paper's)
    seed = 0                      # draws of the random axes
    [base.sensing]                # fl.Sensing's fields; [base.actuation]: fl.Actuation's
    velocity = "difference"

    [sweep]
    samples = 70                  # Monte Carlo draws of the random axes; grid axes multiply them

    [[axis]]
    parameter = "friction.static_n"
    distribution = "uniform"      # uniform (low, high) | normal (mean, std) | grid (values)
    low = 0.8
    high = 1.2
    relative = true               # values multiply the nominal parameter

The controller is made once, for the nominal plant (and adapted on it), and then runs against every
varied plant: the sweep asks how robust that controller is. Runs go in chunks, each one parallel
Rust batch (all local cores by default, or ``workers``), or one task each on a Dask cluster; results
stream into ``DIR/results.csv``, and a sweep interrupted part way restarts where it stopped (the study
engine, :mod:`frictionlab.studies.engine`).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from .. import control as c
from .._core import track_batch
from .._errors import InputError
from ..control.closed_loop import named_reference, REFERENCE_T_END
from ..control.controllers import CONTROLLERS as _CONTROLLER_REGISTRY
from ..io.files import load_plant
from ..models.friction import CURVE_PARAMETERS, ExponentialStribeck, MODEL_PARAMETERS, MODELS, Payload, Plant
from ..models.terms import Terms, WithTerms
from .engine import Study, check_keys, fingerprint, parse_toml, plain_chunks, read_toml, run_study

__all__ = ["SweepConfig", "load_sweep", "run_sweep", "PARAMETERS"]

def _friction_axes() -> Dict[str, str]:
    """``friction.<name>`` for the Stribeck curve's parameters and every scalar parameter of every
    model of the registry (with its unit and the models that have it), and the two factors on the
    per-element lists."""

    axes = {f"friction.{p.name}": f"{p.description} [{p.unit}] (the exponential Stribeck curve)"
            for p in CURVE_PARAMETERS}
    owners: Dict[str, list] = {}
    for kind, ps in MODEL_PARAMETERS.items():
        for p in ps:
            if p.shape == "scalar" and f"friction.{p.name}" not in axes:
                owners.setdefault(p.name, [p, []])[1].append(MODELS[kind].__name__)
    for name, (p, models) in owners.items():
        axes[f"friction.{name}"] = f"{p.description} [{p.unit}] ({', '.join(models)})"
    axes["friction.stiffness_scale"] = "a factor on every k_i (GMS, Maxwell-slip)"
    axes["friction.threshold_scale"] = "a factor on every W_i (Maxwell-slip)"
    return axes


#: What an axis may vary, and where it lives.
PARAMETERS = {
    "plant.mass_kg": "the plant's mass [kg]",
    "plant.drift_factor": "f: every friction level scaled by 1 + (f - 1)(1 - exp(-t/tau)) (drift_time_constant_s "
                          "tau, default 200 s)",
    "plant.drift_time_constant_s": "tau of the drift [s] (with plant.drift_factor)",
    "plant.ripple_n": "r: the position map r sin(2 pi x / L) added to the friction [N] (ripple_period_m L, "
                      "default 1 mm)",
    "plant.ripple_period_m": "L of the ripple [m] (with plant.ripple_n)",
    "plant.payload_added_kg": "a mass added at plant.payload_time_s (default mid-run) [kg]",
    "plant.payload_time_s": "when the payload is added [s] (with plant.payload_added_kg)",
    **_friction_axes(),
    "sensing.encoder_resolution_m": "encoder resolution [m]",
    "sensing.position_noise_m": "position noise [m]",
    "sensing.seed": "the noise's seed",
    "actuation.delay_samples": "delay [samples]",
    "actuation.u_max_n": "force limit [N]",
    "reference.seed": "the random steps' levels, the multisine's phases",
}
#: The controllers a sweep file may name: the controller registry's.
CONTROLLERS = tuple(_CONTROLLER_REGISTRY)
METRICS = ("rms_error_m", "max_error_m", "final_error_m", "blew_up_at_s")


@dataclass(frozen=True)
class Axis:
    parameter: str
    distribution: str
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    std: float = math.nan
    values: tuple = ()
    relative: bool = False


@dataclass(frozen=True)
class SweepConfig:
    base: dict
    samples: int
    axes: tuple
    text: str

    @property
    def fingerprint(self) -> str:
        """What identifies the sweep's runs: the config's content (:func:`.engine.fingerprint`)."""
        return fingerprint(self.text)


def _axis(d: dict, i: int) -> Axis:
    where = f"axis {i + 1}"
    if not isinstance(d, dict):
        raise InputError(f"invalid {where}: expected a table")
    known = {"parameter", "distribution", "low", "high", "mean", "std", "values", "relative"}
    unknown = sorted(set(d) - known)
    if unknown:
        raise InputError(f"invalid {where}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(known))})")
    param = d.get("parameter")
    if param not in PARAMETERS:
        raise InputError(f"invalid {where}: unknown parameter {param!r}; known: {', '.join(PARAMETERS)}")
    dist = d.get("distribution")
    rel = bool(d.get("relative", False))
    if dist == "uniform":
        lo, hi = float(d.get("low", math.nan)), float(d.get("high", math.nan))
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError(f"invalid {where} ({param}): a uniform distribution needs finite low < high, "
                             f"got low = {d.get('low')!r}, high = {d.get('high')!r}")
        return Axis(param, dist, low=lo, high=hi, relative=rel)
    if dist == "normal":
        mu, sd = float(d.get("mean", math.nan)), float(d.get("std", math.nan))
        if not (math.isfinite(mu) and math.isfinite(sd) and sd > 0):
            raise InputError(f"invalid {where} ({param}): a normal distribution needs a finite mean and std > 0, "
                             f"got mean = {d.get('mean')!r}, std = {d.get('std')!r}")
        return Axis(param, dist, mean=mu, std=sd, relative=rel)
    if dist == "grid":
        values = d.get("values")
        if not isinstance(values, list) or not values:
            raise InputError(f"invalid {where} ({param}): a grid needs a non-empty list of values")
        try:
            vals = tuple(float(v) for v in values)
        except (TypeError, ValueError):
            raise InputError(f"invalid {where} ({param}): grid values must be numbers, got {values!r:.60}") from None
        if not all(math.isfinite(v) for v in vals):
            raise InputError(f"invalid {where} ({param}): grid values must be finite, got {values!r:.60}")
        return Axis(param, dist, values=vals, relative=rel)
    raise InputError(f"invalid {where} ({param}): distribution = {dist!r}; expected 'uniform', 'normal' or 'grid'")


#: The scenario axes (drift, ripple, payload): their values' range, (low, high, low inclusive).
_SCENARIO_AXES = {"plant.drift_factor": (0.0, math.inf, False), "plant.drift_time_constant_s": (0.0, math.inf, False),
                  "plant.ripple_n": (-math.inf, math.inf, True), "plant.ripple_period_m": (0.0, math.inf, False),
                  "plant.payload_added_kg": (-math.inf, math.inf, True), "plant.payload_time_s": None}


def _check_scenario_axis(path: str, a: Axis, t_end: float) -> None:
    """A scenario axis takes absolute values in its range, whatever its distribution can draw: a drift
    factor > 0, a payload time inside the run."""
    if a.parameter not in _SCENARIO_AXES:
        return
    if a.relative:
        raise InputError(f"invalid {path}: the axis {a.parameter} has no nominal value to be relative to")
    lo, hi, closed = _SCENARIO_AXES[a.parameter] or (0.0, t_end, True)
    if a.distribution == "normal":
        if math.isfinite(lo) or math.isfinite(hi):
            raise InputError(f"invalid {path}: the axis {a.parameter} is bounded; give it a uniform or grid distribution")
        return
    values = a.values if a.distribution == "grid" else (a.low, a.high)
    for v in values:
        if not ((v >= lo if closed else v > lo) and v <= hi):
            if a.parameter == "plant.payload_time_s":
                raise InputError(f"invalid {path}: {a.parameter} = {v!r}: outside the run [0, {t_end:g}] s")
            raise InputError(f"invalid {path}: {a.parameter} = {v!r}: it must be {'>=' if closed else '>'} {lo:g}")


def load_sweep(path) -> SweepConfig:
    """Read and validate a sweep file (every error names the key and the value)."""
    return parse_sweep(*read_toml(path))


def parse_sweep(text: str, where: str, base_dir: Path) -> SweepConfig:
    """A sweep from its TOML text; a relative ``params`` path is taken from ``base_dir``."""
    path = where
    data = parse_toml(text, where, ("base", "sweep", "axis"))
    base = dict(data.get("base", {}))
    check_keys(base, ("controller", "adapt_first_s", "reference", "t_end_s", "metrics_from_s", "sample_s",
                      "record_every", "params", "seed", "sensing", "actuation"), where, "[base]")

    if base.get("reference", "triangle") not in REFERENCE_T_END:
        raise InputError(f"invalid {path}: [base] reference = {base.get('reference')!r}; expected one of "
                         f"{', '.join(REFERENCE_T_END)}")
    if base.get("controller", "pid") not in CONTROLLERS:
        raise InputError(f"invalid {path}: [base] controller = {base.get('controller')!r}; expected one of "
                         f"{', '.join(CONTROLLERS)}")
    if "params" in base:
        base["params"] = str((Path(base_dir) / base["params"]).resolve())
    samples = data.get("sweep", {}).get("samples", 1)
    if not isinstance(samples, int) or samples < 1:
        raise InputError(f"invalid {path}: [sweep] samples = {samples!r}; it must be a whole number >= 1")
    axes = tuple(_axis(d, i) for i, d in enumerate(data.get("axis", [])))
    if len({a.parameter for a in axes}) != len(axes):
        raise InputError(f"invalid {path}: a parameter appears on two axes")
    t_end = float(base.get("t_end_s", REFERENCE_T_END[base.get("reference", "triangle")]))
    for a in axes:
        _check_scenario_axis(path, a, t_end)
    cfg = SweepConfig(base=base, samples=samples, axes=axes, text=text)
    _nominal(cfg)  # builds the nominal scenario once, so that a bad base fails now
    return cfg


def _nominal(cfg: SweepConfig):

    b = cfg.base
    plant = load_plant(b["params"]) if "params" in b else Plant.paper()
    sensing = c.Sensing(**b.get("sensing", {}))
    actuation = c.Actuation(**b.get("actuation", {}))
    return plant, sensing, actuation


def runs(cfg: SweepConfig) -> List[Dict[str, float]]:
    """Every run's axis values, in run order: for each Monte Carlo draw, every grid combination."""
    rng = np.random.default_rng(int(cfg.base.get("seed", 0)))
    random_axes = [a for a in cfg.axes if a.distribution != "grid"]
    grid_axes = [a for a in cfg.axes if a.distribution == "grid"]
    draws = []
    for _ in range(cfg.samples):
        row = {}
        for a in random_axes:
            row[a.parameter] = float(rng.uniform(a.low, a.high) if a.distribution == "uniform"
                                     else rng.normal(a.mean, a.std))
        draws.append(row)
    combos = list(itertools.product(*[a.values for a in grid_axes])) or [()]
    out = []
    for d in draws:
        for combo in combos:
            out.append({**d, **{a.parameter: v for a, v in zip(grid_axes, combo)}})
    return out


def _controller(cfg: SweepConfig, plant, sensing, actuation):

    b = cfg.base
    name = b.get("controller", "pid")
    entry = c.CONTROLLERS[name]
    if name == "lugre-observer" and plant.friction.kind != "lugre":
        raise InputError(f"invalid sweep: the lugre-observer controller needs a LuGre plant, not {plant.friction.kind}")
    options = {"u_max_n": actuation.u_max_n} if "u_max_n" in entry.options else {}
    ctrl = c.make_controller(name, plant, **options)
    if b.get("adapt_first_s"):
        if name != "adaptive":
            raise InputError(f"invalid sweep: adapt_first_s needs controller = 'adaptive', not {name!r}")
        ctrl, _ = c.adapt_first(plant, ctrl, float(b["adapt_first_s"]), sample_s=float(b.get("sample_s", 1e-4)),
                                sensing=sensing, actuation=actuation)
    return ctrl


def _scenario(cfg: SweepConfig, nominal, values: Dict[str, float]):
    """The plant, sensing, actuation and reference seed of one run."""
    from dataclasses import replace


    plant, sensing, actuation = nominal
    rel = {a.parameter: a.relative for a in cfg.axes}

    def value(name, nominal_value):
        if name not in values:
            return nominal_value
        return nominal_value * values[name] if rel[name] else values[name]

    f = plant.friction
    curve_axes = ("friction.coulomb_n", "friction.static_n", "friction.stribeck_velocity_m_per_s", "friction.shape")
    changes = {}
    for k in values:
        if not k.startswith("friction.") or k in curve_axes:
            continue
        name = k[len("friction."):]
        if name in ("stiffness_scale", "threshold_scale"):
            field = {"stiffness_scale": "stiffness_n_per_m", "threshold_scale": "thresholds_n"}[name]
            if not hasattr(f, field):
                raise InputError(f"invalid sweep: the axis {k} does not apply to a {f.kind} model")
            changes[field] = [w * values[k] for w in getattr(f, field)]
        elif hasattr(f, name) and isinstance(getattr(f, name), float):
            changes[name] = value(k, getattr(f, name))
        else:
            raise InputError(f"invalid sweep: the axis {k} does not apply to a {f.kind} model")
    if any(k in values for k in curve_axes):
        s = getattr(f, "stribeck", None)
        if not isinstance(s, ExponentialStribeck):
            raise InputError("invalid sweep: the Stribeck axes need the nominal plant's exponential curve")
        changes["stribeck"] = ExponentialStribeck(
            coulomb_n=value("friction.coulomb_n", s.coulomb_n), static_n=value("friction.static_n", s.static_n),
            stribeck_velocity_m_per_s=value("friction.stribeck_velocity_m_per_s", s.stribeck_velocity_m_per_s),
            shape=value("friction.shape", s.shape))
    friction = replace(f, **changes) if changes else f
    friction = _with_terms(friction, values)
    payload = plant.payload
    if "plant.payload_added_kg" in values:

        b = cfg.base
        t_end = float(b.get("t_end_s", REFERENCE_T_END[b.get("reference", "triangle")]))
        payload = Payload(time_s=values.get("plant.payload_time_s", 0.5 * t_end),
                          added_mass_kg=values["plant.payload_added_kg"])
    plant = Plant(mass_kg=value("plant.mass_kg", plant.mass_kg), friction=friction, payload=payload)
    # whole-number parameters are taken as given (a seed) or rounded (a delay), not scaled
    whole = {"sensing.seed": int, "actuation.delay_samples": lambda v: int(round(v))}

    def updated(obj, prefix):
        changes = {}
        for k, v in values.items():
            if k.startswith(prefix):
                field = k[len(prefix):]
                changes[field] = whole[k](v) if k in whole else value(k, getattr(obj, field) or 0.0)
        return replace(obj, **changes)

    sens, act = updated(sensing, "sensing."), updated(actuation, "actuation.")
    return plant, sens, act, int(values.get("reference.seed", 0))


def _with_terms(friction, values: Dict[str, float]):
    """The friction with the drift and the ripple of a run's axes (``fl.Terms`` around it)."""
    from dataclasses import replace


    kw = {}
    if "plant.drift_factor" in values:
        f = values["plant.drift_factor"]
        if not f > 0:
            raise InputError(f"invalid plant.drift_factor = {f!r}: it must be > 0 (the level's final scale)")
        kw.update(drift_amplitude=f - 1.0, drift_time_constant_s=values.get("plant.drift_time_constant_s", 200.0))
    if "plant.ripple_n" in values:
        kw.update(map_period_m=values.get("plant.ripple_period_m", 1e-3), map_cos_n=(0.0,),
                  map_sin_n=(values["plant.ripple_n"],))
    if not kw:
        return friction
    if isinstance(friction, WithTerms):
        return WithTerms(friction.model, replace(friction.terms, **kw))
    return WithTerms(friction, Terms(**kw))


def run_chunk(cfg_text: str, base_dir: str, rows: Sequence[int], threads: int = 0) -> List[dict]:
    """Run the sweep's runs ``rows`` (indices into :func:`runs`) as one Rust batch; return their rows.
    Self-contained (it rebuilds the sweep from its text), so a Dask worker can run it."""
    cfg = parse_sweep(cfg_text, "sweep", Path(base_dir))
    return _Runner(cfg).chunk(rows, threads)


class _Runner:
    """The nominal scenario and the controller, made once per process."""

    _cache: Dict[str, tuple] = {}

    def __init__(self, cfg: SweepConfig):
        self.cfg = cfg
        key = cfg.fingerprint
        if key not in _Runner._cache:
            nominal = _nominal(cfg)
            _Runner._cache[key] = (nominal, _controller(cfg, *nominal), runs(cfg))
        self.nominal, self.controller, self.runs = _Runner._cache[key]

    def chunk(self, rows: Sequence[int], threads: int) -> List[dict]:

        b = self.cfg.base
        name = b.get("reference", "triangle")
        t_end = float(b.get("t_end_s", REFERENCE_T_END[name]))
        jobs = []
        for i in rows:
            plant, sens, act, seed = _scenario(self.cfg, self.nominal, self.runs[i])
            ref = named_reference(name, seed)._core(t_end)
            jobs.append((plant._handle, self.controller._core(plant), ref, sens._core(), act._core()))
        out = track_batch(jobs, sample=float(b.get("sample_s", 1e-4)), t_end=t_end,
                                metrics_from=float(b.get("metrics_from_s", 0.5 * t_end)),
                                record_every=int(b.get("record_every", 10)), threads=int(threads))
        result = []
        for i, (rms, mx, fin, blew, msg) in zip(rows, out):
            result.append({"run": i, **self.runs[i], "rms_error_m": rms, "max_error_m": mx, "final_error_m": fin,
                           "blew_up_at_s": blew, "message": msg or ""})
        return result


def _columns(cfg: SweepConfig) -> List[str]:
    return ["run"] + [a.parameter for a in cfg.axes] + list(METRICS) + ["message"]


def run_sweep(config_path, out_dir, *, workers: int = 0, chunk: int = 16, client=None,
              progress: Optional[Callable[[int, int], None]] = None) -> Path:
    """Run (or resume) a sweep into ``out_dir``; return the path of ``results.csv`` (the study engine,
    :func:`.engine.run_study`: ``workers``, ``chunk``, ``client`` and ``progress`` as there)."""
    cfg = load_sweep(config_path)
    base_dir = str(Path(config_path).resolve().parent)
    study = Study(kind="sweep", text=cfg.text, config=Path(config_path), columns=tuple(_columns(cfg)),
                  total=len(runs(cfg)), chunks=plain_chunks, run=lambda rows, threads: _Runner(cfg).chunk(rows, threads),
                  task=(run_chunk, (cfg.text, base_dir)))
    results, rows, seconds, ran = run_study(study, out_dir, workers=workers, chunk=chunk, client=client,
                                            progress=progress)
    try:  # Parquet beside the CSV where pyarrow is installed (it is not a dependency)
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq
    except ImportError:
        pass
    else:
        pq.write_table(pacsv.read_csv(results), results.parent / "results.parquet")
    _summarise(cfg, rows, results.parent, seconds, ran)
    return results


def _summarise(cfg: SweepConfig, rows: List[dict], out: Path, seconds: float, ran: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rms = np.array([float(r["rms_error_m"]) for r in rows])
    blew = np.array([float(r["blew_up_at_s"]) for r in rows])
    ok = np.isfinite(rms)
    lines = [f"# Sweep {cfg.fingerprint}", "",
             f"{len(rows)} runs ({ran} run now, in {seconds:.1f} s); {int((~ok).sum())} failed "
             f"(blew up or could not run; their rows say when and why).", ""]
    if ok.any():
        q = np.percentile(rms[ok], [0, 50, 90, 100])
        lines += ["| RMS error [m] | min | median | 90% | max |", "|---|---|---|---|---|",
                  "| | " + " | ".join(f"{v:.3e}" for v in q) + " |", ""]
        worst = sorted((r for r, good in zip(rows, ok) if good), key=lambda r: -float(r["rms_error_m"]))[:5]
        lines += ["Worst runs:", "", "| run | " + " | ".join(a.parameter for a in cfg.axes) + " | RMS [m] |",
                  "|---|" + "---|" * (len(cfg.axes) + 1)]
        for r in worst:
            lines.append(f"| {r['run']} | " + " | ".join(f"{float(r[a.parameter]):.4g}" for a in cfg.axes)
                         + f" | {float(r['rms_error_m']):.3e} |")
        lines.append("")
    for a in cfg.axes:
        x = np.array([float(r[a.parameter]) for r in rows])
        fig, ax = plt.subplots(figsize=(5, 3.2))
        ax.semilogy(x[ok], rms[ok], ".", ms=4)
        if (~ok).any():
            ax.plot(x[~ok], np.full((~ok).sum(), np.nanmax(rms) if ok.any() else 1.0), "rx", label="failed")
            ax.legend()
        ax.set_xlabel(a.parameter + (" (factor)" if a.relative else ""))
        ax.set_ylabel("RMS error [m]")
        fig.tight_layout()
        name = f"rms_vs_{a.parameter.replace('.', '_')}.png"
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        lines.append(f"![RMS against {a.parameter}]({name})")
    if np.isfinite(blew).any():
        lines += ["", f"Earliest blow-up: t = {np.nanmin(blew):.6g} s."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
