"""Servo actuators (a motor, its firmware's position loop, a load, and friction): their logs as they
come. The plant, its identification, the replay and the MuJoCo model are the servo issue's next items
(not built yet)."""
from .logs import ENTRY_FIELDS, LOG_FIELDS, PWM_FULL_SCALE, ServoLog, hold_out_kp, read_servo_log, read_servo_logs

__all__ = ["ServoLog", "read_servo_log", "read_servo_logs", "hold_out_kp", "PWM_FULL_SCALE", "ENTRY_FIELDS",
           "LOG_FIELDS"]
