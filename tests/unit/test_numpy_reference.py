"""The benchmarks' NumPy reference step computes the same thing as the Taichi step
(to round-off), so the speed-up ratio compares equal work."""

import sys
from pathlib import Path

import numpy as np

from ibfsi.fluid import initial
from ibfsi.fluid.navier_stokes import NavierStokes
from ibfsi.grid import Grid

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from numpy_reference import NumpyNavierStokes  # noqa: E402


def test_numpy_reference_matches_taichi_step():
    for cells in [(16, 12), (8, 10, 12)]:
        g = Grid(cells, tuple(1.0 + 0.1 * a for a in range(len(cells))))
        ns = NavierStokes(g, 1.0, 0.01)
        st = ns.new_state()
        ns.set_velocity(st, initial.random_field(g, 1.0, seed=5))
        ref = NumpyNavierStokes(g.cells, g.length, 1.0, 0.01, workers=1)
        u = st.u.copy()
        dt = 0.01
        ns.step(st, dt)          # Taichi start-up step (midpoint)
        st.u[...] = u            # restart both from u with N_old = N(u): plain AB2 from here
        ref.n_old = None
        for _ in range(3):
            ns.step(st, dt)
            u = ref.step(u, dt)
        assert np.abs(st.u - u).max() < 1e-11 * np.abs(u).max()

