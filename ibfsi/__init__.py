"""ibfsi: immersed-boundary fluid-structure interaction for soft swimmers (Python + Taichi).

The Python API (``ibfsi.run``, ``ibfsi.load``, ``ibfsi.sweep``) is in :mod:`ibfsi.api`;
importing ibfsi does not initialise Taichi.
"""

from .version import __version__  # noqa: F401


def run(*args, **kwargs):
    from .api import run as _run

    return _run(*args, **kwargs)


def load(run_dir):
    from .api import load as _load

    return _load(run_dir)


def sweep(*args, **kwargs):
    from .api import sweep as _sweep

    return _sweep(*args, **kwargs)


run.__doc__ = "Run a case; see ibfsi.api.run."
load.__doc__ = "Open a run directory; see ibfsi.api.load."
sweep.__doc__ = "Run a sweep; see ibfsi.api.sweep."
