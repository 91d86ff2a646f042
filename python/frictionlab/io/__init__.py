"""Files in and out: CSV columns, parameter files (TOML/JSON), and FMUs (:mod:`frictionlab.io.fmu`).

Above :mod:`frictionlab.models` (it builds models from files) and below everything that reads or writes.
"""
from . import fmu
from .files import KNOWN_MODELS, load_plant, plant_from_dict, plant_to_dict, read_force_csv, read_text
from .fmu import export_fmu, fmu_binary, fmu_config
from .table import read_csv_columns, write_csv

__all__ = ["read_csv_columns", "write_csv", "read_force_csv", "read_text", "load_plant", "plant_from_dict",
           "plant_to_dict", "KNOWN_MODELS", "fmu", "export_fmu", "fmu_binary", "fmu_config"]
