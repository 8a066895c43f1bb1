"""The memory estimate refuses a run that will not fit, before anything is allocated
(ibfsi.memory; its agreement with measured peak RSS is benchmarks/memory.py's job)."""

import sys

import pytest

from ibfsi import memory
from ibfsi.io.case import CaseError, load_case
from ibfsi.simulation import Simulation
from tests.helpers import CASES


def test_estimate_scales_with_the_grid_and_counts_the_body():
    small = memory.estimate(load_case(CASES / "taylor_green_3d.toml", {"grid.cells": [64, 64, 64]}))
    big = memory.estimate(load_case(CASES / "taylor_green_3d.toml", {"grid.cells": [128, 128, 128]}))
    fields = lambda e: e["total"] - e["process baseline"] - e["solid"]   # noqa: E731
    assert fields(big) / fields(small) == pytest.approx(8.0, rel=0.05)   # N^3, ghost layers aside
    bell = memory.estimate(load_case(CASES / "bell_turn_3d.toml"))                 # nodes 1 cell apart
    finer = memory.estimate(load_case(CASES / "bell_turn_3d.toml", {"body.point_density": 2.0}))
    assert finer["solid"] > 0.05 * memory.GB and small["solid"] == 0.0            # nodes h/2 apart
    # nodes and elements ∝ point_density^3; above 1e5 elements the gather's slots add to it
    assert 7.6 < finer["solid"] / bell["solid"] < 12.0


def test_a_run_that_will_not_fit_is_refused_with_both_numbers(tmp_path):
    case = load_case(CASES / "taylor_green_3d.toml", {"grid.cells": [512, 512, 512],
                                                      "time.allow_unstable_dt": True,
                                                      "backend.memory_limit_gb": 2.0})
    with pytest.raises(CaseError) as e:
        Simulation(case, tmp_path / "run")
    msg = str(e.value)
    assert "needs about" in msg and "but 2.00 GB is available (backend.memory_limit_gb = 2)" in msg
    assert "fluid state" in msg
    assert not (tmp_path / "run").exists()        # nothing was created


def test_the_check_can_be_turned_off():
    case = load_case(CASES / "taylor_green_3d.toml", {"grid.cells": [512, 512, 512],
                                                      "backend.memory_limit_gb": 0.0})
    memory.check(case)   # no error: the batch system knows better


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/meminfo")
def test_the_default_limit_is_the_machines_available_memory():
    avail = memory.available_bytes()
    assert avail is not None and avail > 0
    huge = load_case(CASES / "taylor_green_3d.toml", {"grid.cells": [2048, 2048, 2048]})
    with pytest.raises(CaseError, match="MemAvailable"):
        memory.check(huge)


def test_axisymmetric_estimate_counts_the_banded_factors(tmp_path):
    """The axisymmetric estimate's banded-factor part is the bytes the solver's three factor
    sets (start-up, step, projection) really hold, within 2 %; there are no ghost copies."""
    import numpy as np

    from ibfsi.fluid.axisymmetric import AxisymmetricNavierStokes
    from ibfsi.build import grid_of
    from ibfsi.io.case import load_case
    from ibfsi.memory import estimate

    case = load_case(CASES / "bell_swim_axisymmetric.toml",
                     {"grid.cells": [32, 64]})
    est = estimate(case)
    assert "stencil ghost copies" not in est
    ns = AxisymmetricNavierStokes(grid_of(case), 1000.0, 1e-3)
    st = ns.new_state()
    ns.set_velocity(st, np.zeros(ns.grid.vector_shape))        # the projection's factors
    ns.step(st, 1e-3)                                           # the start-up's
    ns.step(st, 1e-3)                                           # the step's
    held = sum(lu.nbytes + piv.nbytes for lus, pivs in ns.fourier._factors.values()
               for lu, piv in zip(lus, pivs))
    assert len(ns.fourier._factors) == 3
    assert est["banded Stokes factors"] == pytest.approx(held, rel=0.02)
    assert 0 < est["solid"] < est["total"]
