"""The production momentum stencil -- ``convection.momentum_terms_at`` on the ghost-padded
copy of the velocity (fluid/padded.py) -- against the independent plain-NumPy reference
(benchmarks/numpy_reference.py: ``np.roll`` QUICK convection and Laplacian), to round-off,
on 2D and 3D grids of odd and even sizes with anisotropic spacing (the ghost copy is exactly
periodic).  Both kernels are checked: the AB2 right-hand side (``rhs``, which also stores
N(u)) and the start-up one (``rhs_advected``: N of a second velocity, L of the first)."""

import sys
from pathlib import Path

import numpy as np
import pytest

from ibfsi.fluid import operators as ops
from ibfsi.fluid.navier_stokes import ADAMS_BASHFORTH2, EXPLICIT_MIDPOINT
from ibfsi.fluid.padded import G, padded_stencil

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import numpy_reference as npref  # noqa: E402

CELLS = [(16, 12), (9, 7), (64, 64), (8, 10, 6), (7, 5, 9), (24, 16, 20)]
RHO, RHO_OVER_DT, MU = 1.3, 900.0, 0.02


def _setup(cells):
    d = len(cells)
    rng = np.random.default_rng(4)
    u = rng.standard_normal((d,) + cells)
    f = rng.standard_normal((d,) + cells)
    n_old = rng.standard_normal((d,) + cells)
    h = [(1.0 + 0.1 * a) / n for a, n in enumerate(cells)]
    inv_h = ops.pad3([1.0 / x for x in h])
    return rng, u, f, n_old, h, inv_h


def _reference_rhs(u, uc, n_old, f, h, weights):
    """s = (rho/dt) u + mu/2 L u - rho (c_new N(uc) - c_old n_old) + f, in NumPy."""
    c_new, c_old = weights
    lap = np.stack([npref.laplacian(u[a], h) for a in range(u.shape[0])])
    return RHO_OVER_DT * u + 0.5 * MU * lap - RHO * (c_new * npref.convection(uc, h) - c_old * n_old) + f


@pytest.mark.parametrize("cells", CELLS)
def test_padded_rhs_matches_numpy_reference(cells):
    _, u, f, n_old, h, inv_h = _setup(cells)
    ps = padded_stencil(cells)
    ps.fill(u)
    U = ps.U.to_numpy()
    idx = tuple(slice(G, G + n) for n in cells)
    assert np.array_equal(U[(slice(None),) + idx], u)
    assert np.array_equal(U[(slice(None),) + tuple(slice(0, G) for _ in cells)],
                          u[(slice(None),) + tuple(slice(n - G, n) for n in cells)])  # periodic corner
    s_ref = _reference_rhs(u, u, n_old, f, h, ADAMS_BASHFORTH2)
    n_ref = npref.convection(u, h)
    s = np.zeros_like(u)
    n_new = n_old.copy()
    ps.rhs(n_new, f, s, inv_h, RHO, RHO_OVER_DT, MU, *ADAMS_BASHFORTH2)
    assert np.abs(s - s_ref).max() < 1e-12 * np.abs(s_ref).max()
    assert np.abs(n_new - n_ref).max() < 1e-12 * np.abs(n_ref).max()  # N^{n-1} <- N(u)


@pytest.mark.parametrize("cells", CELLS)
def test_padded_startup_rhs_matches_numpy_reference(cells):
    rng, u, f, n_old, h, inv_h = _setup(cells)
    uc = rng.standard_normal(u.shape)  # the advecting velocity (u^{n+1/2} in the start-up step)
    ps = padded_stencil(cells)
    ps.fill(u)
    s_ref = _reference_rhs(u, uc, n_old, f, h, EXPLICIT_MIDPOINT)
    s = np.zeros_like(u)
    n_keep = n_old.copy()
    ps.rhs_advected(uc, n_keep, f, s, inv_h, RHO, RHO_OVER_DT, MU, *EXPLICIT_MIDPOINT)
    assert np.abs(s - s_ref).max() < 1e-12 * np.abs(s_ref).max()
    assert np.array_equal(n_keep, n_old)  # the start-up kernel only reads N^{n-1}
    ps.rhs(n_keep, f, s, inv_h, RHO, RHO_OVER_DT, MU, *ADAMS_BASHFORTH2)  # U still holds u
    assert np.abs(s - _reference_rhs(u, u, n_old, f, h, ADAMS_BASHFORTH2)).max() < 1e-12 * np.abs(s).max()
