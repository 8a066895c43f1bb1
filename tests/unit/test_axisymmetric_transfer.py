"""The immersed-boundary transfer of the axisymmetric geometry (``ibfsi.coupling.axisymmetric``).

* Adjointness (the power identity): ``<S F, u>_r = 2 pi sum_q F_q . (J u)(X_q)`` at round-off,
  with ``<f, u>_r = sum f u 2 pi r h_r h_z``, for points anywhere in ``0 <= r <= R - reach``,
  the axis and the kernel's reach across it included.
* Force balance: the total axial force of the spread density ``sum f_z 2 pi r h_r h_z`` is
  ``2 pi sum F_z`` for any points (the folded kernel weights sum to one), and points on the
  axis spread no radial force and interpolate ``U_r = 0``.
* Accuracy: interpolating a smooth regular axisymmetric field (``u_r ~ r``, ``u_z`` even in r)
  at points near and on the axis converges at second order (the parity extension is right).
* Points across the axis or within the kernel's reach of the wall are refused.
"""

import numpy as np
import pytest

from ibfsi.coupling.axisymmetric import AxisymmetricTransfer
from ibfsi.grid import Grid


def _setup(nr=24, nz=32, R=1.0, Lz=1.5):
    g = Grid((nr, nz), (R, Lz), geometry="axisymmetric")
    return g, AxisymmetricTransfer(g, "ib4")


def _points(tr, n, rng, near_axis=False):
    R, Lz = tr.grid.length
    rmax = 3 * tr.grid.h[0] if near_axis else R - tr.reach
    X = np.stack([rng.uniform(0, rmax, n), rng.uniform(0, Lz, n)], axis=1)
    X[:3, 0] = 0.0   # some on the axis
    return X


def _inner(g, f, u):
    hr, hz = g.h
    rf = (np.arange(g.cells[0]) * hr)[:, None]
    rc = ((np.arange(g.cells[0]) + 0.5) * hr)[:, None]
    return float(np.sum(f[0] * u[0] * rf) + np.sum(f[1] * u[1] * rc)) * 2 * np.pi * hr * hz


@pytest.mark.parametrize("near_axis", [False, True])
def test_spreading_is_the_adjoint_of_interpolation(near_axis):
    rng = np.random.default_rng(3)
    g, tr = _setup()
    X = _points(tr, 200, rng, near_axis)
    F = rng.standard_normal(X.shape)
    u = rng.standard_normal(g.vector_shape)
    u[0, 0] = 0.0
    f = tr.spread(F, X)
    U = tr.interpolate(u, X)
    lhs, rhs = _inner(g, f, u), 2 * np.pi * float(np.sum(F * U))
    assert abs(lhs - rhs) < 1e-12 * (abs(lhs) + np.abs(F).sum() * np.abs(u).max())


def test_total_axial_force_and_the_axis():
    rng = np.random.default_rng(4)
    g, tr = _setup()
    hr, hz = g.h
    X = _points(tr, 100, rng, near_axis=True)
    F = rng.standard_normal(X.shape)
    f = tr.spread(F, X)
    rc = ((np.arange(g.cells[0]) + 0.5) * hr)[:, None]
    total_z = float(np.sum(f[1] * rc)) * 2 * np.pi * hr * hz
    assert total_z == pytest.approx(2 * np.pi * F[:, 1].sum(), rel=1e-12, abs=1e-12)
    on_axis = X[:3]
    Fr = np.zeros((3, 2))
    Fr[:, 0] = 1.0
    assert np.abs(tr.spread(Fr, on_axis)[0]).max() < 1e-12
    u = rng.standard_normal(g.vector_shape)
    u[0, 0] = 0.0
    assert np.abs(tr.interpolate(u, on_axis)[:, 0]).max() < 1e-13 * np.abs(u).max()


def test_interpolation_second_order_near_the_axis():
    k = 2 * np.pi / 1.5
    errs = []
    for n in (16, 32, 64):
        g, tr = _setup(n, 2 * n)
        (rr, zr), (rz, zz) = g.coordinates(0), g.coordinates(1)
        u = np.stack([(rr * np.exp(-rr**2) * np.sin(k * zr)) * np.ones_like(zr),
                      np.exp(-rz**2) * np.cos(k * zz)])
        u[0, 0] = 0.0
        X = np.array([[0.0, 0.3], [0.013, 0.5], [0.05, 0.7], [0.11, 0.2], [0.4, 1.1]])
        U = tr.interpolate(u, X)
        exact = np.stack([X[:, 0] * np.exp(-X[:, 0]**2) * np.sin(k * X[:, 1]),
                          np.exp(-X[:, 0]**2) * np.cos(k * X[:, 1])], axis=1)
        errs.append(np.abs(U - exact).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print(f"interpolation near the axis, h = R/16, R/32, R/64: max errors {errs}, orders {orders}")
    assert np.all(orders > 1.8)


def test_points_across_the_axis_or_at_the_wall_are_refused():
    g, tr = _setup()
    with pytest.raises(ValueError, match="r < 0"):
        tr.check_points(np.array([[-0.01, 0.5]]))
    with pytest.raises(ValueError, match="within the kernel's half-width"):
        tr.check_points(np.array([[0.99, 0.5]]))
    tr.check_points(np.array([[0.0, 0.5], [0.5, 1.0]]))
