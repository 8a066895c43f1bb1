"""Parameter studies: sweep files, the sweep runner (local / dask / Slurm) and reports.

``ibfsi sweep`` / ``ibfsi gather`` -> :mod:`ibfsi.studies.sweep`;
``ibfsi report`` -> :mod:`ibfsi.studies.report` (imports matplotlib only when used).
"""

from .sweep import (Point, Sweep, SweepError, expand_values, gather, lin_range, load_sweep,
                    log_range, run_sweep, validate_points)

__all__ = ["Point", "Sweep", "SweepError", "expand_values", "gather", "lin_range", "load_sweep",
           "log_range", "run_sweep", "validate_points"]
