"""The ghost-padded stencil (fluid/padded.py) computes the same AB2 right-hand side as the
wrap-indexed kernel (fluid/operators.py) to round-off, on 2D and 3D grids of odd and even
sizes (the ghost copy is exactly periodic)."""

import numpy as np
import pytest

from ibfsi.fluid import operators as ops
from ibfsi.fluid.padded import G, padded_stencil


@pytest.mark.parametrize("cells", [(16, 12), (9, 7), (64, 64), (8, 10, 6), (7, 5, 9), (24, 16, 20)])
def test_padded_rhs_matches_wrapped_kernel(cells):
    d = len(cells)
    rng = np.random.default_rng(4)
    u = rng.standard_normal((d,) + cells)
    f = rng.standard_normal((d,) + cells)
    n_a = rng.standard_normal((d,) + cells)
    n_b = n_a.copy()
    s_a = np.zeros_like(u)
    s_b = np.zeros_like(u)
    inv_h = ops.pad3([n / (1.0 + 0.1 * a) for a, n in enumerate(cells)])
    args = (1.3, 900.0, 0.02, 1.5, 0.5)
    ops.explicit_rhs(u, u, n_a, f, s_a, cells, d, inv_h, *args, True)
    ps = padded_stencil(cells)
    ps.fill(u)
    U = ps.U.to_numpy()
    idx = tuple(slice(G, G + n) for n in cells)
    assert np.array_equal(U[(slice(None),) + idx], u)
    assert np.array_equal(U[(slice(None),) + tuple(slice(0, G) for _ in cells)],
                          u[(slice(None),) + tuple(slice(n - G, n) for n in cells)])  # periodic corner
    ps.rhs(n_b, f, s_b, inv_h, *args)
    assert np.abs(s_b - s_a).max() < 1e-12 * np.abs(s_a).max()
    assert np.abs(n_b - n_a).max() < 1e-12 * np.abs(n_a).max()
