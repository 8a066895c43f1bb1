"""Immersed-boundary transfer on the axisymmetric (r, z) grid: the 3D delta integrated over theta.

A Lagrangian point of the meridional plane at ``X = (X_r, X_z)`` stands for the ring of
radius ``X_r``; it carries a force per radian ``F`` (N/rad: the ring's total force is
``2 pi F``, along e_r(theta) and e_z).  Averaging the 3D spreading ``f = sum F delta_h``
around the ring gives, to the kernel's accuracy, the r-weighted 2D spreading

    f_a(r, z) = F_a delta_h(r - X_r) delta_h(z - X_z) / r,

and interpolation is its adjoint in the inner product of the axisymmetric grid,
``<f, u> = sum f u 2 pi r h_r h_z`` (Peskin 2002, sec. 4, the adjointness that makes the
transfer conserve energy):

    U_a(X) = sum_{faces of a} u_a delta_h(r - X_r) delta_h(z - X_z) h_r h_z,

so that ``<S F, u> = 2 pi sum_q F_q . U(X_q)`` exactly (the power identity).

The axis: the kernel's support of a point near ``r = 0`` reaches values at ``r < 0``, which are
those of the regular field reflected (``u_r`` odd, ``u_z`` even; cylindrical_stencil.py).  Both
operators are written on the *doubled* periodic Cartesian grid ``-R <= x < R`` (``2 N_r x N_z``
cells) through the shared :class:`ibfsi.coupling.transfer.Transfer`: interpolation reads the
field extended by parity; spreading spreads there and folds the mirror half back with the same
parity, then divides by r.  A point on the axis then has ``U_r = 0`` and spreads no radial force,
and the total axial force ``sum f_z 2 pi r h_r h_z = 2 pi sum F_z`` holds near the axis as
elsewhere (the folded weights still sum to one).  The doubled grid's periodic seam is the wall
``r = R``: bodies must stay a kernel half-width away from it (``check_points``), so the seam is
never reached.
"""

from __future__ import annotations

import numpy as np

from .. import backend
from ..grid import Grid
from .transfer import Transfer


class AxisymmetricTransfer:
    """Spreading (force per radian -> force density) and interpolation on an axisymmetric grid."""

    def __init__(self, grid: Grid, kernel: str = "ib4", method: str = "auto", **kw):
        if not grid.axisymmetric:
            raise ValueError("AxisymmetricTransfer needs grid.geometry = 'axisymmetric'")
        self.grid = grid
        nr, nz = grid.cells
        R, Lz = grid.length
        self.doubled = Grid((2 * nr, nz), (2 * R, Lz))
        self._cart = Transfer(self.doubled, kernel, method, **kw)
        self.kernel = self._cart.kernel
        self.dim = 2
        self._nr = nr
        self._shift = np.array([R, 0.0])
        hr = grid.h[0]
        self._r_face = np.arange(nr) * hr
        self._r_cell = (np.arange(nr) + 0.5) * hr
        inv = np.zeros(nr)
        inv[1:] = 1.0 / self._r_face[1:]
        self._inv_r_face = inv[:, None]          # the axis face i = 0 gets no force
        self._inv_r_cell = (1.0 / self._r_cell)[:, None]
        self._big = None

    @property
    def reach(self) -> float:
        """Distance (m) beyond which a point's kernel touches no face: half the support."""
        return 0.5 * self.kernel.support * max(self.grid.h)

    def check_points(self, X: np.ndarray, what: str = "body"):
        """Points must lie in 0 <= r <= R - reach (a kernel half-width off the wall)."""
        X = np.asarray(X)
        R = self.grid.length[0]
        if X.size and X[:, 0].min() < -1e-12 * R:
            raise ValueError(f"{what}: points at r < 0 (r min {X[:, 0].min():.4g} m): an "
                             f"axisymmetric body lies in r >= 0 and may touch the axis, not cross it")
        if X.size and X[:, 0].max() > R - self.reach:
            raise ValueError(f"{what}: points reach r = {X[:, 0].max():.4g} m, within the kernel's "
                             f"half-width {self.reach:.3g} m of the wall r = grid.length[0] = {R:g} m: "
                             f"make grid.length[0] larger")

    def _buffer(self, dtype):
        if self._big is None or self._big.dtype != dtype:
            self._big = np.zeros(self.doubled.vector_shape, dtype=dtype)
        return self._big

    def extend(self, u: np.ndarray) -> np.ndarray:
        """The field on the doubled grid, extended by parity: ``u_r`` odd, ``u_z`` even."""
        nr = self._nr
        big = self._buffer(u.dtype)
        big[0, nr:] = u[0]
        big[0, 1:nr] = -u[0, :0:-1]
        big[0, 0] = 0.0                            # x = -R: the wall's mirror
        big[1, nr:] = u[1]
        big[1, :nr] = u[1, ::-1]
        return big

    def fold(self, big: np.ndarray, f: np.ndarray, accumulate: bool):
        """Doubled-grid density -> (r, z) density: mirror half folded with parity, over r."""
        nr = self._nr
        fr = big[0, nr:].copy()
        fr[1:] -= big[0, nr - 1:0:-1]
        fz = big[1, nr:] + big[1, nr - 1::-1]
        if not accumulate:
            f.fill(0.0)
        f[0] += fr * self._inv_r_face
        f[1] += fz * self._inv_r_cell

    def spread(self, F: np.ndarray, X: np.ndarray, f: np.ndarray | None = None,
               accumulate: bool = False) -> np.ndarray:
        """``f_a(x) (+)= sum_q F_{q,a} delta_h(x - X_q) / r`` (module docstring); F in N/rad."""
        real = backend.real_dtype()
        if f is None:
            f = np.zeros(self.grid.vector_shape, dtype=real)
            accumulate = True
        X = np.asarray(X, dtype=real)
        big = self._buffer(real)
        self._cart.spread(np.ascontiguousarray(F, dtype=real), X + self._shift, big)
        self.fold(big, f, accumulate)
        return f

    def interpolate(self, u: np.ndarray, X: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """``U_a(X) = sum u_a delta_h h_r h_z`` over the parity-extended field."""
        real = backend.real_dtype()
        X = np.asarray(X, dtype=real)
        return self._cart.interpolate(self.extend(np.asarray(u, dtype=real)), X + self._shift, out)
