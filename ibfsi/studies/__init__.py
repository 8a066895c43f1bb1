"""Parameter studies: sweep files, the sweep runner (local / dask / Slurm) and reports.

``ibfsi sweep`` / ``ibfsi gather`` -> :mod:`ibfsi.studies.sweep`;
``ibfsi converge`` -> :mod:`ibfsi.studies.converge`;
``ibfsi report`` -> :mod:`ibfsi.studies.report` (imports matplotlib only when used).
"""

from .point_cases import validate_points
from .results import gather
from .spec import Point, Sweep, SweepError, expand_values, lin_range, load_sweep, log_range
from .sweep import run_sweep

__all__ = ["Point", "Sweep", "SweepError", "expand_values", "gather", "lin_range", "load_sweep",
           "log_range", "run_sweep", "validate_points"]
