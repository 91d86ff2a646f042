"""Studies: many runs from one TOML file, on this machine or a Dask cluster: parameter sweeps
(:mod:`.sweep`) and the league of compensators (:mod:`.league`)."""
from .league import LeagueConfig, load_league, run_league
from .sweep import SweepConfig, load_sweep, run_sweep

__all__ = ["SweepConfig", "load_sweep", "run_sweep", "LeagueConfig", "load_league", "run_league"]
