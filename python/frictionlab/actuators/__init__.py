"""Servo actuators (a DC motor, its firmware's position loop, a load, and friction that grows with the
torque the gearbox transmits): their logs as they come (:mod:`.logs`), the servo as a plant and its replay
(:mod:`.servo`, stepped by the core's ``servo`` module), its identification from its own logs
(:mod:`.identify`), and the bench inside MuJoCo (:mod:`.mujoco`, which imports MuJoCo only when called).
docs/actuators.md walks through them with the XL330's figures."""
from .identify import MODELS, ServoFit, fit_servo, identify_servo, score
from .logs import (BUNDLED, ENTRY_FIELDS, LOG_FIELDS, PWM_FULL_SCALE, ServoLog, hold_out_kp, read_servo_log,
                   read_servo_logs)
from .servo import MOTORS, Motor, ServoParams, ServoReplay, motor, read_params, replay

__all__ = ["ServoLog", "read_servo_log", "read_servo_logs", "hold_out_kp", "PWM_FULL_SCALE", "ENTRY_FIELDS",
           "LOG_FIELDS", "BUNDLED", "Motor", "MOTORS", "motor", "ServoParams", "ServoReplay", "read_params",
           "replay", "MODELS", "ServoFit", "fit_servo", "identify_servo", "score"]
