"""The league: which compensator to ship. Compensators × plant scenarios × references × sensing, every
run on the sweep engine's batches (all local cores, or one Dask task per chunk), each compensator
tuned by its documented rule and fed, where it needs a model, by the identification a user would
run on the nominal plant (``experiment`` → ``rig`` → ``identify``), never by the true parameters
(except the oracle, the floor).

A league is a TOML file (``frictionlab league --config LEAGUE.toml --out DIR``; docs/league.md)::

    [league]
    controllers = ["pid", "dob", "adaptive", "oracle"]   # names of the controller registry
    references = ["triangle", "random-step"]
    sample_s = 1e-4
    t_end_s = 20.0             # each run (a scenario may set its own)
    window_s = 10.0            # RMS and max error over the last window_s of each run
    params = "plant.toml"      # optional: the nominal plant (default: the paper's)
    reference_seed = 0         # the random steps' levels, the multisine's phases (the same in every row)

    [identification]           # what the model-fed compensators get (docs/rig-to-compensator.md)
    blocks = 4
    sample_s = 2e-4
    duration_s = 4.0
    encoder_resolution_m = 1e-8
    seed = 0

    [[scenario]]
    name = "drift"             # nominal | drift | ripple | payload
    drift_factor = 0.7         # levels(t) = levels (1 + (f - 1)(1 - exp(-t/tau)))
    drift_time_constant_s = 200.0
    t_end_s = 600.0
    window_s = 60.0

    [[sensing]]
    name = "encoder"
    encoder_resolution_m = 1e-8
    position_noise_m = 2e-9
    velocity = "difference"
    delay_samples = 1
    force_resolution_n = 0.0   # the force's quantum at the plant (0: exact)
    seeds = [0, 1, 2]

Scenarios: ``nominal``; ``drift`` (``drift_factor`` f > 0, ``drift_time_constant_s`` τ: every friction
level scaled by ``1 + (f − 1)(1 − e^{−t/τ})``, ``fl.Terms``' drift); ``ripple`` (``ripple_fraction`` r,
``ripple_period_m`` L: the position map ``P(x) = r F_C sin(2π x / L)`` added to the friction, F_C the
nominal Coulomb level); ``payload`` (``payload_fraction`` p, ``payload_time_s``: the mass times
``1 + p`` from that time on, default mid-run, the velocity continuous); ``combined``: the effects of
every kind whose first key it gives (``drift_factor``, ``ripple_fraction``, ``payload_fraction``) at
once, each with its other keys and defaults as above (a second key without its first is an error).

A sensing case's ``delay_samples`` and ``force_resolution_n`` are the drive's actuation: the force
reaches the plant that many samples late and rounded to that step (a DAC's or a current loop's
quantum; 0: exact).

Writes ``DIR/results.csv`` (one row per run; a run that blew up is a row with its time and
message), ``DIR/league.md`` (a table per scenario: RMS and max error, the ratio to the best) and
``DIR/heatmap.png``; ``DIR/identified.json`` is the identification the model-fed compensators got.
A league is a study on the study engine (:mod:`frictionlab.studies.engine`): one TOML loader, one
fingerprint, one chunking, one local or Dask runner, one results writer with the sweep, and it
resumes as a sweep does.
"""
from __future__ import annotations

import itertools
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .._convert import finite_number
from .._core import track_batch
from .._errors import InputError
from ..control.controllers import (AdaptiveGMS, CONTROLLERS, DOB, dob_cutoff_rule, FrictionFeedforward,
                                   FriedlandPark, ModelBased, Oracle, PID)
from ..control.adaptive_model import AdaptiveModel
from ..control.loop import Actuation, Sensing
from ..control.references import named_reference, REFERENCE_T_END
from ..experiments.rig import experiment, run_rig
from ..identify.rig import identify_from_rig
from ..io.files import load_plant, plant_from_dict
from ..models.friction import Payload, Plant
from ..models.terms import Terms, WithTerms
from .engine import Study, check_keys, fingerprint, parse_toml, plain_chunks, read_toml, run_study

__all__ = ["LeagueConfig", "load_league", "run_league", "SCENARIO_KINDS", "COLUMNS"]

SCENARIO_KINDS = ("nominal", "drift", "ripple", "payload", "combined")
_EFFECT_KEYS = {
    "drift": {"drift_factor", "drift_time_constant_s"},
    "ripple": {"ripple_fraction", "ripple_period_m"},
    "payload": {"payload_fraction", "payload_time_s"},
}
_SCENARIO_KEYS = {"nominal": set(), **_EFFECT_KEYS, "combined": set().union(*_EFFECT_KEYS.values())}
#: A combined scenario has the effect of each kind whose first key it gives.
_EFFECT_TRIGGERS = {"drift": "drift_factor", "ripple": "ripple_fraction", "payload": "payload_fraction"}
_SENSING_KEYS = {"name", "encoder_resolution_m", "position_noise_m", "velocity", "velocity_cutoff_hz", "seeds",
                 "delay_samples", "force_resolution_n"}
_ACTUATION_KEYS = ("delay_samples", "force_resolution_n")
#: One row of ``results.csv`` per run, in this order.
COLUMNS = ("run", "scenario", "reference", "sensing", "seed", "controller", "rms_error_m", "max_error_m",
           "final_error_m", "blew_up_at_s", "message")


@dataclass(frozen=True)
class Scenario:
    name: str
    kind: str
    t_end_s: float
    window_s: float
    options: Dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class SensingCase:
    name: str
    sensing: dict
    delay_samples: int
    seeds: Tuple[int, ...]
    force_resolution_n: float = 0.0


@dataclass(frozen=True)
class LeagueConfig:
    controllers: Tuple[str, ...]
    references: Tuple[str, ...]
    scenarios: Tuple[Scenario, ...]
    sensings: Tuple[SensingCase, ...]
    sample_s: float
    record_every: int
    params: Optional[str]
    identification: dict
    text: str
    reference_seed: int = 0

    @property
    def fingerprint(self) -> str:
        return fingerprint(self.text)

    def runs(self) -> List[Tuple[Scenario, str, SensingCase, int, str]]:
        """Every run, in run order: scenario, reference, sensing, seed, controller."""
        return [(sc, ref, se, seed, c) for sc in self.scenarios for ref in self.references for se in self.sensings
                for seed in se.seeds for c in self.controllers]


def _number(where: str, key: str, value, *, positive=False, non_negative=False) -> float:
    return finite_number(f"{where} {key}", value, positive=positive, non_negative=non_negative)


def load_league(path) -> LeagueConfig:
    """Read and validate a league file (every error names the key and the value)."""
    return parse_league(*read_toml(path))


def parse_league(text: str, where: str, base_dir: Path) -> LeagueConfig:

    data = parse_toml(text, where, ("league", "identification", "scenario", "sensing"))
    lg = dict(data.get("league", {}))
    check_keys(lg, ("controllers", "references", "sample_s", "t_end_s", "window_s", "params", "record_every",
                    "reference_seed"), where, "[league]")
    controllers = tuple(lg.get("controllers", ()))
    if not controllers:
        raise InputError(f"invalid {where}: [league] controllers must name at least one controller")
    for c in controllers:
        if c not in CONTROLLERS or c == "lugre-observer":
            raise InputError(f"invalid {where}: [league] controllers has {c!r}; expected names of "
                             f"{', '.join(k for k in CONTROLLERS if k != 'lugre-observer')}")
    references = tuple(lg.get("references", ("triangle",)))
    for r in references:
        if r not in REFERENCE_T_END:
            raise InputError(f"invalid {where}: [league] references has {r!r}; expected names of "
                             f"{', '.join(REFERENCE_T_END)}")
    sample_s = _number("[league]", "sample_s", lg.get("sample_s", 1e-4), positive=True)
    t_end = _number("[league]", "t_end_s", lg.get("t_end_s", 20.0), positive=True)
    window = _number("[league]", "window_s", lg.get("window_s", 0.5 * t_end), positive=True)
    record_every = lg.get("record_every", 10)
    if not isinstance(record_every, int) or record_every < 1:
        raise InputError(f"invalid {where}: [league] record_every = {record_every!r}; a whole number >= 1")
    params = str((Path(base_dir) / lg["params"]).resolve()) if "params" in lg else None
    reference_seed = lg.get("reference_seed", 0)
    if not isinstance(reference_seed, int) or reference_seed < 0:
        raise InputError(f"invalid {where}: [league] reference_seed = {reference_seed!r}; a whole number >= 0")

    ident = dict(data.get("identification", {}))
    check_keys(ident, ("blocks", "sample_s", "duration_s", "encoder_resolution_m", "seed"), where, "[identification]")

    scenarios = []
    for i, d in enumerate(data.get("scenario", [{"name": "nominal"}])):
        w = f"{where}: [[scenario]] {i + 1}"
        name = d.get("name")
        kind = d.get("kind", name)
        if kind not in SCENARIO_KINDS:
            raise InputError(f"invalid {w}: kind = {kind!r}; expected one of {', '.join(SCENARIO_KINDS)} (the name "
                             f"is the kind unless kind is given)")
        check_keys(d, _SCENARIO_KEYS[kind] | {"name", "kind", "t_end_s", "window_s"}, w, what=f"for a {kind} scenario")
        st = _number(w, "t_end_s", d.get("t_end_s", t_end), positive=True)
        sw = _number(w, "window_s", d.get("window_s", window if "t_end_s" not in d else 0.5 * st), positive=True)
        if sw > st:
            raise InputError(f"invalid {w}: window_s = {sw:g} is longer than the run, t_end_s = {st:g}")
        opts = {k: d[k] for k in _SCENARIO_KEYS[kind] if k in d}
        effects = [kind] if kind in _EFFECT_KEYS else [e for e, k in _EFFECT_TRIGGERS.items() if k in d]
        if kind == "combined":
            if not effects:
                raise InputError(f"invalid {w}: a combined scenario needs at least one of "
                                 f"{', '.join(_EFFECT_TRIGGERS.values())} (each effect is there iff its key is)")
            for e, trigger in _EFFECT_TRIGGERS.items():
                extra = sorted(k for k in _EFFECT_KEYS[e] - {trigger} if k in d and e not in effects)
                if extra:
                    raise InputError(f"invalid {w}: {extra[0]} without {trigger} (the {e} effect is there iff "
                                     f"{trigger} is)")
        if "drift" in effects:
            opts["drift_factor"] = _number(w, "drift_factor", opts.get("drift_factor", 0.7), positive=True)
            opts["drift_time_constant_s"] = _number(w, "drift_time_constant_s", opts.get("drift_time_constant_s", 200.0),
                                                    positive=True)
        if "ripple" in effects:
            opts["ripple_fraction"] = _number(w, "ripple_fraction", opts.get("ripple_fraction", 0.2), non_negative=True)
            opts["ripple_period_m"] = _number(w, "ripple_period_m", opts.get("ripple_period_m", 1e-3), positive=True)
        if "payload" in effects:
            opts["payload_fraction"] = _number(w, "payload_fraction", opts.get("payload_fraction", 0.5))
            if not opts["payload_fraction"] > -1:
                raise InputError(f"invalid {w}: payload_fraction = {opts['payload_fraction']!r}: the mass times "
                                 f"(1 + p) must stay > 0, so p > -1")
            tp = _number(w, "payload_time_s", opts.get("payload_time_s", 0.5 * st))
            if not 0 <= tp <= st:
                raise InputError(f"invalid {w}: payload_time_s = {tp!r}: outside the run [0, {st:g}] s")
            opts["payload_time_s"] = tp
        scenarios.append(Scenario(str(name), kind, st, sw, opts))
    if len({s.name for s in scenarios}) != len(scenarios):
        raise InputError(f"invalid {where}: two scenarios have the same name")

    sensings = []
    for i, d in enumerate(data.get("sensing", [{"name": "ideal"}])):
        w = f"{where}: [[sensing]] {i + 1}"
        check_keys(d, _SENSING_KEYS, w)
        seeds = d.get("seeds", [0])
        if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) and s >= 0 for s in seeds):
            raise InputError(f"invalid {w}: seeds = {seeds!r}; expected a list of whole numbers >= 0")
        delay = d.get("delay_samples", 0)
        if not isinstance(delay, int) or delay < 0:
            raise InputError(f"invalid {w}: delay_samples = {delay!r}; a whole number >= 0")
        if "force_resolution_n" in d:
            _number(w, "force_resolution_n", d["force_resolution_n"], non_negative=True)
        sens = {k: v for k, v in d.items() if k not in ("name", "seeds", *_ACTUATION_KEYS)}

        Sensing(**sens)  # validates now, naming the field
        sensings.append(SensingCase(str(d.get("name", f"sensing-{i + 1}")), sens, delay, tuple(seeds),
                                    float(d.get("force_resolution_n", 0.0))))
    cfg = LeagueConfig(controllers, references, tuple(scenarios), tuple(sensings), sample_s, record_every, params,
                       ident, text, reference_seed)
    return cfg


def nominal_plant(cfg: LeagueConfig):

    return load_plant(cfg.params) if cfg.params else Plant.paper()


def identify_nominal(cfg: LeagueConfig) -> dict:
    """The identification a user would run on the nominal plant: the identification experiment on
    the rig (the paper's PID, a 10 nm encoder by default), then ``identify``; its parameter dict."""

    o = cfg.identification
    sample = float(o.get("sample_s", 2e-4))
    t_ref, x_ref = experiment("identification", sample_s=sample, duration_s=float(o.get("duration_s", 4.0)))
    sensing = Sensing(encoder_resolution_m=float(o.get("encoder_resolution_m", 1e-8)), velocity="difference")
    t, x, u, _ = run_rig(nominal_plant(cfg), t_ref, x_ref, sample_s=sample, sensing=sensing)
    ident = identify_from_rig(t, x, u, blocks=int(o.get("blocks", 4)), seed=int(o.get("seed", 0)))
    return ident.to_dict()


def scenario_plant(nominal, sc: Scenario):
    """The plant a scenario runs (the nominal one changed as the module docs say; a combined
    scenario with each effect it gives the keys of, at once)."""

    o = sc.options
    terms = {}
    if "drift_factor" in o:
        terms.update(drift_amplitude=o["drift_factor"] - 1.0, drift_time_constant_s=o["drift_time_constant_s"])
    if "ripple_fraction" in o:
        curve, _ = nominal.friction.steady_curve()
        terms.update(map_period_m=o["ripple_period_m"], map_cos_n=(0.0,),
                     map_sin_n=(o["ripple_fraction"] * curve.coulomb_n,))
    friction = WithTerms(nominal.friction, Terms(**terms)) if terms else nominal.friction
    payload = None
    if "payload_fraction" in o:
        payload = Payload(time_s=o["payload_time_s"], added_mass_kg=o["payload_fraction"] * nominal.mass_kg)
    if friction is nominal.friction and payload is None:
        return nominal
    return Plant(nominal.mass_kg, friction, payload=payload)


def build_controller(name: str, nominal, identified, sample_s: float, delay_samples: int,
                     sensing: Optional[dict] = None):
    """A league compensator, tuned by its documented rule (docs/controllers.md): the observers'
    bandwidth from the sample period and the delay, every model and mass from the identification
    ``identified`` (a Plant), the adaptive one with the paper's start or the identified model's; the
    adaptive model-based one by its rule from the sample period, the delay and the row's encoder
    (``sensing``: the row's sensing keys)."""

    w = dob_cutoff_rule(sample_s, delay_samples)
    if name == "pd":
        return PID.paper_pd()
    if name == "pid":
        return PID.paper_pid()
    if name == "dob":
        return DOB.for_plant(identified, cutoff_rad_per_s=w)
    if name == "feedforward":
        return FrictionFeedforward.from_plant(identified)
    if name == "friedland-park":
        return FriedlandPark.for_plant(identified, rate_per_s=w)
    if name == "model-based":
        return ModelBased.from_plant(identified)
    if name == "model-based-dob":
        return ModelBased.from_plant(identified, dob_cutoff_rad_per_s=w)
    if name == "adaptive":
        return AdaptiveGMS.paper()
    if name == "adaptive-identified":
        return AdaptiveGMS.from_plant(identified)
    if name == "adaptive-model":
        se = sensing or {}
        return AdaptiveModel.for_plant(identified, sample_s=sample_s, delay_samples=delay_samples,
                                       encoder_resolution_m=float(se.get("encoder_resolution_m", 0.0)),
                                       position_noise_m=float(se.get("position_noise_m", 0.0)))
    if name == "oracle":
        return Oracle()
    raise InputError(f"invalid controller = {name!r}: the league has no tuning rule for it")


def run_chunk(cfg_text: str, base_dir: str, identified: dict, rows: Sequence[int], threads: int = 0) -> List[dict]:
    """The league's runs ``rows`` (indices into :meth:`LeagueConfig.runs`, all of one scenario), as
    one Rust batch. Self-contained (it rebuilds everything from the config's text and the
    identification's dict), so a Dask worker runs it, and the local path runs the same code."""

    cfg = parse_league(cfg_text, "league", Path(base_dir))
    nominal = nominal_plant(cfg)
    ident = plant_from_dict(identified, "the identification")
    all_runs = cfg.runs()
    chosen = [all_runs[i] for i in rows]
    scs = {r[0].name for r in chosen}
    if len(scs) != 1:
        raise ValueError("a league chunk holds the runs of one scenario")
    sc = chosen[0][0]
    plant = scenario_plant(nominal, sc)
    jobs = []
    for (_, ref, se, seed, name) in chosen:
        ctrl = build_controller(name, nominal, ident, cfg.sample_s, se.delay_samples, se.sensing)
        sens = Sensing(**{**se.sensing, "seed": seed})
        act = Actuation(delay_samples=se.delay_samples, force_resolution_n=se.force_resolution_n)
        # the seeds are the noise's; the reference is the same in every row (its own seed), so that
        # the sensing cases compare on one motion
        jobs.append((plant._handle, ctrl._core(plant), named_reference(ref, cfg.reference_seed)._core(sc.t_end_s),
                     sens._core(), act._core()))
    out = track_batch(jobs, sample=cfg.sample_s, t_end=sc.t_end_s, metrics_from=sc.t_end_s - sc.window_s,
                            record_every=cfg.record_every, threads=int(threads))
    result = []
    for i, (sc_, ref, se, seed, name), (rms, mx, fin, blew, msg) in zip(rows, chosen, out):
        result.append({"run": i, "scenario": sc_.name, "reference": ref, "sensing": se.name, "seed": seed,
                       "controller": name, "rms_error_m": rms, "max_error_m": mx, "final_error_m": fin,
                       "blew_up_at_s": blew, "message": msg or ""})
    return result


def _chunks(cfg: LeagueConfig, todo: Sequence[int], chunk: int) -> List[List[int]]:
    """The runs ``todo`` in chunks of at most ``chunk``, each of one scenario (one batch shares t_end)."""
    out: List[List[int]] = []
    all_runs = cfg.runs()
    for _, idx in itertools.groupby(todo, key=lambda i: all_runs[i][0].name):
        out += plain_chunks(list(idx), chunk)
    return out


def run_league(config_path, out_dir, *, workers: int = 0, chunk: int = 12, client=None,
               progress: Optional[Callable[[int, int], None]] = None) -> Path:
    """Run (or resume) a league into ``out_dir``; return the path of ``results.csv`` (the study engine,
    :func:`.engine.run_study`: ``workers``, ``chunk``, ``client`` and ``progress`` as there). The
    nominal plant is identified first, every time (deterministic: its seed is the file's), into
    ``identified.json``."""
    cfg = load_league(config_path)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    identified = identify_nominal(cfg)
    (out / "identified.json").write_text(json.dumps(identified, indent=2))
    t_ident = time.perf_counter() - t0

    ident = plant_from_dict(identified, "the identification")
    for se in cfg.sensings:  # every compensator built and its sample period checked before anything runs
        for name in cfg.controllers:
            ctrl = build_controller(name, None, ident, cfg.sample_s, se.delay_samples)
            if hasattr(ctrl, "check_sample"):
                ctrl.check_sample(cfg.sample_s)
    base_dir = str(Path(config_path).resolve().parent)
    study = Study(kind="league", text=cfg.text, config=Path(config_path), columns=COLUMNS, total=len(cfg.runs()),
                  chunks=lambda todo, n: _chunks(cfg, todo, n),
                  run=lambda rows, threads: run_chunk(cfg.text, base_dir, identified, rows, threads),
                  task=(run_chunk, (cfg.text, base_dir, identified)))
    results, rows, seconds, _ = run_study(study, out, workers=workers, chunk=chunk, client=client, progress=progress)
    _report(cfg, rows, out, time.perf_counter() - t0, t_ident, identified)
    return results


def summary(cfg: LeagueConfig, rows: List[dict]) -> Dict[Tuple[str, str, str], Dict[str, Tuple[float, float, int]]]:
    """(scenario, reference, sensing) -> controller -> (mean RMS over the seeds, the largest max
    error, how many of its runs blew up); a blown-up run's error counts as inf."""
    out: Dict[Tuple[str, str, str], Dict[str, list]] = {}
    for r in rows:
        key = (r["scenario"], r["reference"], r["sensing"])
        cell = out.setdefault(key, {}).setdefault(r["controller"], [[], [], 0])
        rms, mx = float(r["rms_error_m"]), float(r["max_error_m"])
        blew = math.isfinite(float(r["blew_up_at_s"])) or not math.isfinite(rms)
        cell[0].append(math.inf if blew else rms)
        cell[1].append(math.inf if blew else mx)
        cell[2] += int(blew)
    return {k: {c: (float(np.mean(v[0])), float(np.max(v[1])), v[2]) for c, v in d.items()} for k, d in out.items()}


def _describe(identified: dict) -> str:

    p = plant_from_dict(identified, "the identification")
    f = p.friction
    size = len(getattr(f, "stiffness_n_per_m", ())) or len(getattr(f, "thresholds_n", ()))
    nrms = identified.get("normalised_rms_error")
    return (f"mass {p.mass_kg:.5g} kg, a {f.kind} model" + (f" of {size} elements" if size else "")
            + (f", its fit's RMS residual {100 * nrms:.3g}% of the record's force range" if nrms is not None else ""))


def _report(cfg: LeagueConfig, rows: List[dict], out: Path, seconds: float, t_ident: float, identified: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = summary(cfg, rows)
    blown = [r for r in rows if math.isfinite(float(r["blew_up_at_s"])) or not math.isfinite(float(r["rms_error_m"]))]
    lines = [f"# League {cfg.fingerprint}", "",
             f"{len(rows)} runs in {seconds:.1f} s (the identification {t_ident:.1f} s of it); {len(blown)} blew up "
             f"or could not run (results.csv says when and why).", "",
             f"The model-fed compensators got the identification in identified.json: {_describe(identified)}.", "",
             "Each cell: the RMS error [m] over the last window of the run (the mean over the seeds), and in "
             "brackets its ratio to the best compensator of the row; below it the largest max error [m]. "
             "`blew up` where a run did.", ""]
    for sc in cfg.scenarios:
        desc = ", ".join(f"{k} = {v:g}" for k, v in sc.options.items())
        lines += [f"## {sc.name}" + (f" ({desc})" if desc else ""), "",
                  f"Runs of {sc.t_end_s:g} s, errors over the last {sc.window_s:g} s.", "",
                  "| reference | sensing | " + " | ".join(cfg.controllers) + " |",
                  "|---|---|" + "---|" * len(cfg.controllers)]
        for ref in cfg.references:
            for se in cfg.sensings:
                cells = table[(sc.name, ref, se.name)]
                best = min(v[0] for v in cells.values())
                row = []
                for c in cfg.controllers:
                    rms, mx, nb = cells[c]
                    if nb:
                        row.append(f"blew up ({nb})")
                    else:
                        row.append(f"{rms:.3g} (×{rms / best:.3g})<br>max {mx:.3g}")
                lines.append(f"| {ref} | {se.name} | " + " | ".join(row) + " |")
        lines.append("")
    lines.append("![log10 of each RMS error over the best of its row](heatmap.png)")
    (out / "league.md").write_text("\n".join(lines) + "\n")

    keys = [(sc.name, ref, se.name) for sc in cfg.scenarios for ref in cfg.references for se in cfg.sensings]
    grid = np.full((len(keys), len(cfg.controllers)), np.nan)
    for i, k in enumerate(keys):
        cells = table[k]
        best = min(v[0] for v in cells.values())
        for j, c in enumerate(cfg.controllers):
            v = cells[c][0]
            grid[i, j] = math.log10(v / best) if math.isfinite(v) and best > 0 else np.nan
    fig, ax = plt.subplots(figsize=(1.0 + 0.9 * len(cfg.controllers), 1.2 + 0.32 * len(keys)))
    im = ax.imshow(np.where(np.isfinite(grid), grid, np.nanmax(grid) if np.isfinite(grid).any() else 0.0),
                   cmap="viridis_r", aspect="auto")
    for i, j in zip(*np.where(~np.isfinite(grid))):
        ax.text(j, i, "×", ha="center", va="center", color="red")
    ax.set_xticks(range(len(cfg.controllers)), cfg.controllers, rotation=45, ha="right")
    ax.set_yticks(range(len(keys)), [" / ".join(k) for k in keys], fontsize=7)
    fig.colorbar(im, ax=ax, label="log10(RMS / best of the row)")
    ax.set_title("League: RMS error over the best compensator of each row")
    fig.tight_layout()
    fig.savefig(out / "heatmap.png", dpi=110)
    plt.close(fig)
