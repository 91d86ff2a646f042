"""`frictionlab actuator`: a servo actuator from its own logs: ``identify`` (the motor and its friction fitted
to the replay of the logs), ``replay`` (each log simulated from its first state, scored by BAM's mean absolute
angle error), ``mujoco`` (the bench as a MuJoCo model)."""
from __future__ import annotations

from ._common import positive_float, whole_number


def _logs(folder):
    from ..actuators.logs import read_servo_logs

    return read_servo_logs(folder)


def run_identify(args) -> int:
    from ..actuators.identify import identify_servo
    from ..actuators.servo import motor

    fam = motor(args.motor)
    logs = _logs(args.logs)
    fit = identify_servo(logs, fam.name, args.model, validation_kp=args.validation_kp, folds=args.cv_folds,
                         supply=args.supply, integration=args.integration, substeps=args.substeps,
                         starts=args.starts)
    fit.params.save(args.out)
    kps = sorted({g.kp for g in logs if args.validation_kp is None or g.kp != args.validation_kp})
    line = (f"wrote {args.out}: {fit.params.model} for {fam.name} from {len(logs)} logs (fitted on kp = "
            f"{', '.join(f'{k:g}' for k in kps)}); training MAE {fit.train_mae:.5f} rad")
    if "held_out_mae" in fit.held_out:
        line += f"; held-out (kp = {args.validation_kp:g}) MAE {fit.held_out['held_out_mae']:.5f} rad"
    line += f" (supply {fit.params.supply}, integration {fit.params.integration})"
    cv = {k[3:]: v for k, v in fit.held_out.items() if k.startswith("cv_")}
    if cv:
        line += "; cross-validated within the training logs: " + ", ".join(f"{k} {v:.5f}" for k, v in cv.items())
    print(line + f"; {fit.seconds:.1f} s")
    return 0


def run_replay(args) -> int:
    from pathlib import Path

    import numpy as np

    from ..actuators.servo import read_params, replay
    from ..io import write_csv

    params = read_params(args.params)
    logs = _logs(args.logs)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for g in logs:
        r = replay(params, g)
        write_csv(out / f"{g.name}.csv", {"t": g.t, "position": g.position, "q_sim": r.q, "omega_sim": r.omega,
                                        "goal_position": g.goal_position})
        rows.append((g.name, g.kp, g.trajectory, r.mae))
    lines = ["log,kp,trajectory,mae_rad"] + [f"{n},{k:g},{t},{m:.9g}" for n, k, t, m in rows]
    (out / "scores.csv").write_text("\n".join(lines) + "\n")
    mean = float(np.mean([r[3] for r in rows]))
    print(f"wrote {out}: {len(rows)} replays and scores.csv; mean MAE {mean:.5f} rad ({params.model or 'servo'})")
    return 0


def run_mujoco(args) -> int:
    from ..actuators.mujoco import bench_xml
    from ..actuators.servo import read_params

    params = read_params(args.params)
    xml = bench_xml(params, mass_kg=args.mass, length_m=args.length, arm_mass_kg=args.arm_mass, dt_s=args.dt,
                    plugin=args.plugin, kp=args.kp, vin_v=args.vin)
    with open(args.out, "w") as f:
        f.write(xml)
    how = ("the servo is the actuator plugin frictionlab.servo: load its library (examples/mujoco/servo_plugin.c) "
           "with mujoco.mj_loadPluginLibrary, then set ctrl to the goal angle" if args.plugin else
           "drive it with frictionlab.actuators.mujoco.ServoDriver")
    print(f"wrote {args.out}: the bench (a {args.mass:g} kg mass at {args.length:g} m on a hinge, armature "
          f"{params.values['armature']:.6g} kg*m^2); {how}")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ..actuators.identify import BUDGET_MODELS, MODELS

    p = sub.add_parser("actuator", help="a servo actuator identified from its own logs, replayed, in MuJoCo",
                       description="A servo (motor, firmware position loop, load, friction) from logs in BAM's "
                                   "JSON format (docs/actuators.md).")
    s = p.add_subparsers(dest="action", required=True, metavar="ACTION")
    i = s.add_parser("identify", help="fit the motor and the friction to the replay of the logs",
                     description="Least squares on the replay of every log (BAM's score: the mean absolute angle "
                                 "error), the logs with kp = K held out; --model auto chooses among "
                                 + ", ".join(BUDGET_MODELS) + " by cross-validation within the training logs "
                                 "(--cv-folds).")
    i.add_argument("--logs", required=True, metavar="DIR", help="a folder of *.json (or *.json.gz) logs")
    i.add_argument("--motor", required=True, metavar="NAME", help="the servo family (xl330, mx64, mx106, xl320)")
    i.add_argument("--model", default="auto", choices=("auto",) + tuple(MODELS))
    i.add_argument("--out", required=True, metavar="P.json")
    i.add_argument("--validation-kp", type=positive_float("validation-kp"), default=None, metavar="K",
                   help="hold out the logs with this gain (BAM's --validation_kp)")
    i.add_argument("--cv-folds", default="trajectory", choices=("trajectory", "gain"),
                   help="--model auto's folds: one trajectory's logs left out at a time (default), or one gain's")
    i.add_argument("--supply", default="entries", choices=("entries", "log", "auto"),
                   help="the supply voltage: each entry's input_volts (default), the log's vin, or chosen by the "
                        "cross-validation with the model")
    i.add_argument("--integration", default="semi-implicit", choices=("semi-implicit", "bam", "auto"),
                   help="the replay's update: semi-implicit Euler (MuJoCo's; default), BAM's, or chosen by the "
                        "cross-validation with the model")
    i.add_argument("--substeps", type=whole_number("substeps", 1), default=1, metavar="N",
                   help="steps (and firmware updates) per log interval")
    i.add_argument("--starts", type=whole_number("starts", 1), default=4, metavar="N",
                   help="quasi-random starts per model beside the nested models' fits")
    i.set_defaults(run=run_identify)
    r = s.add_parser("replay", help="simulate each log from its first state and score it",
                     description="Each log of DIR simulated from its first state under its goal positions and "
                                 "supply; writes one CSV per log (t, position, q_sim, omega_sim, goal_position) and "
                                 "scores.csv (BAM's score, the mean absolute angle error, per log).")
    r.add_argument("--params", required=True, metavar="P.json", help="frictionlab's servo parameters or BAM's")
    r.add_argument("--logs", required=True, metavar="DIR")
    r.add_argument("--out", required=True, metavar="DIR")
    r.set_defaults(run=run_replay)
    m = s.add_parser("mujoco", help="the bench as a MuJoCo model (MJCF)",
                     description="Writes the bench as MJCF: a hinge, the pendulum's mass, the servo's armature; "
                                 "frictionlab.actuators.mujoco.ServoDriver applies the motor and the friction "
                                 "each step, or (--plugin) the C actuator plugin frictionlab.servo does.")
    m.add_argument("--params", required=True, metavar="P.json")
    m.add_argument("--out", required=True, metavar="bench.xml")
    m.add_argument("--mass", type=positive_float("mass"), default=0.49, metavar="KG")
    m.add_argument("--length", type=positive_float("length"), default=0.1, metavar="M")
    m.add_argument("--arm-mass", type=float, default=0.0, metavar="KG")
    m.add_argument("--dt", type=positive_float("dt"), default=0.005, metavar="S")
    m.add_argument("--plugin", action="store_true",
                   help="the servo as the C actuator plugin frictionlab.servo (the model runs without Python)")
    m.add_argument("--kp", type=positive_float("kp"), default=400.0, metavar="K",
                   help="--plugin: the firmware's gain at a reset (the plugin's first state)")
    m.add_argument("--vin", type=positive_float("vin"), default=7.4, metavar="V",
                   help="--plugin: the supply voltage at a reset (the plugin's second state)")
    m.set_defaults(run=run_mujoco)
