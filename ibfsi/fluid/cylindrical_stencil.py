"""The fluid step's explicit right-hand side on the axisymmetric (r, z) MAC grid (Taichi).

The same right-hand side as the Cartesian ``padded.PaddedStencil`` (navier_stokes.py; CN/AB2,
Kim & Moin 1985),

    s_a = (rho/dt) u_a + mu/2 L u_a - rho (c_new N_a(u) - c_old N_a^{n-1}) + f_a,   N^{n-1} <- N(u),

with the cylindrical Laplacian of ``cylindrical.py`` (the very operator the banded solve
inverts, so Crank-Nicolson is exact) and the convective term ``N = div(u u)`` in the
conservative cylindrical form of a swirl-free flow (Verzicco & Orlandi 1996, eqs. 6-7; no
``u_theta^2 / r`` term):

    N_r = (1/r) d(r u_r u_r)/dr + d(u_z u_r)/dz,     N_z = (1/r) d(r u_r u_z)/dr + d(u_z u_z)/dz,

each on its control volume, e.g. at the r-face ``r_i``

    N_r = [rc_i F_rr(i) - rc_{i-1} F_rr(i-1)] / (r_i h_r) + [F_zr(j+1) - F_zr(j)] / h_z,

and at the cell ``rc_i``

    N_z = [r_{i+1} F_rz(i+1) - r_i F_rz(i)] / (rc_i h_r) + [F_zz(j) - F_zz(j-1)] / h_z,

every flux ``F = (centred advecting velocity) x (QUICK upwind-biased advected value)``, as in
the Cartesian ``convection.py`` (Leonard 1979: ``6/8 u_C + 3/8 u_D - 1/8 u_U``): the same
scheme, so the same QUICK dissipation keeps coarse IB runs stable.  The flux through the axis
carries the factor ``r_0 = 0`` and the one through the wall an advecting ``u_r = 0``.
Accuracy: N_z is second order everywhere; N_r is the control volume's exact average of the
conservative flux difference, which near the axis differs from its value at the face by O(h)
(for u_r = a r: 3.25 a^2 h against 3 a^2 h at the first face, 8 %, falling as 1/i^2 away from
the axis), so N_r is first order in the maximum norm next to the axis and second order away
from it (measured: max-norm orders 0.68, 0.93, 0.98 for N_r and 2.0 for N_z on a regular field).

Values beyond the axis and the wall, which QUICK's three-point stencil reaches, are the
reflections of a regular axisymmetric field (Verzicco & Orlandi 1996, sec. 2): ``u_r`` is odd
in r about the axis (``u_r(-r) = -u_r(r)``) and about the wall (``u_r = 0`` there), ``u_z`` even
about the axis, even about a free-slip wall and odd about a no-slip one.  z is periodic.
"""

import numpy as np

from ..kernel_lib import ti

from .. import backend
from .convection import quick

_cache: dict = {}
backend.on_reset(_cache.clear)


class CylindricalStencil:
    """``fill_rhs`` / ``rhs_advected`` of ``padded.PaddedStencil``, for one axisymmetric grid
    (no ghost copy: the reflections are computed in the index functions)."""

    def __init__(self, cells, h, no_slip: bool):
        self.cells = nr, nz = tuple(int(n) for n in cells)
        self.r_face = np.ascontiguousarray(np.arange(nr + 1) * h[0])
        self.r_cell = np.ascontiguousarray((np.arange(nr) + 0.5) * h[0])
        self._u = None
        self._kernel = _rhs_kernel(nr, nz, bool(no_slip))

    def fill_rhs(self, u, n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old):
        """s from u; n_old <- N(u)."""
        self._u = u
        self._kernel(u, u, n_old, f, s, self.r_face, self.r_cell, float(inv_h[0]), float(inv_h[1]),
                     rho, rho_over_dt, mu, c_new, c_old, 1)

    def rhs_advected(self, uc, n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old):
        """s with N(uc) and L u, u the velocity of the last ``fill_rhs``; n_old only read."""
        self._kernel(uc, self._u, n_old, f, s, self.r_face, self.r_cell, float(inv_h[0]),
                     float(inv_h[1]), rho, rho_over_dt, mu, c_new, c_old, 0)


def cylindrical_stencil(grid) -> CylindricalStencil:
    key = (tuple(grid.cells), tuple(grid.h), grid.wall, backend.current().precision)
    if key not in _cache:
        _cache[key] = CylindricalStencil(grid.cells, grid.h, grid.wall == "no_slip")
    return _cache[key]


def _rhs_kernel(nr: int, nz: int, no_slip: bool):
    wall_sign = -1.0 if no_slip else 1.0

    @ti.func
    def ur(u: ti.template(), i, j):
        """u_r at r-face i (any integer i in [-2, N_r + 2]), z-centre j (periodic)."""
        jj = (j + nz) % nz
        v = 0.0
        if i < 0:
            v = -u[0, -i, jj]
        elif i > nr:
            v = -u[0, 2 * nr - i, jj]
        elif i < nr:
            v = u[0, i, jj]
        return v   # (i == N_r: the wall, 0; i == 0: the stored axis value, 0)

    @ti.func
    def uz(u: ti.template(), i, j):
        """u_z at cell radius i (any integer in [-2, N_r + 1]), z-face j (periodic)."""
        jj = (j + nz) % nz
        v = 0.0
        if i < 0:
            v = u[1, -i - 1, jj]
        elif i >= nr:
            v = wall_sign * u[1, 2 * nr - 1 - i, jj]
        else:
            v = u[1, i, jj]
        return v

    @ti.func
    def upwind(vel, uU, uC, uD, dU, dC, dD):
        """QUICK value at a face: (U, C, D) when the advecting velocity is >= 0, else the
        mirrored triple (dU, dC, dD)."""
        return ti.select(vel >= 0, quick(uU, uC, uD), quick(dU, dC, dD))

    @ti.func
    def n_r(u: ti.template(), i, j, rf: ti.template(), rc: ti.template(), ihr, ihz):
        """N_r at r-face i >= 1, z-centre j."""
        acc = 0.0
        for c in ti.static(range(2)):        # cells i - 1 (c = 0) and i (c = 1)
            ci = i - 1 + c
            vel = 0.5 * (ur(u, ci, j) + ur(u, ci + 1, j))
            q = upwind(vel, ur(u, ci - 1, j), ur(u, ci, j), ur(u, ci + 1, j),
                       ur(u, ci + 2, j), ur(u, ci + 1, j), ur(u, ci, j))
            acc += (2 * c - 1) * rc[ci] * vel * q
        acc = acc * ihr / rf[i]
        for c in ti.static(range(2)):        # z-faces j (c = 0) and j + 1 (c = 1)
            jf = j + c
            vel = 0.5 * (uz(u, i - 1, jf) + uz(u, i, jf))
            q = upwind(vel, ur(u, i, jf - 2), ur(u, i, jf - 1), ur(u, i, jf),
                       ur(u, i, jf + 1), ur(u, i, jf), ur(u, i, jf - 1))
            acc += (2 * c - 1) * vel * q * ihz
        return acc

    @ti.func
    def n_z(u: ti.template(), i, j, rf: ti.template(), rc: ti.template(), ihr, ihz):
        """N_z at cell radius i, z-face j."""
        acc = 0.0
        for c in ti.static(range(2)):        # r-faces i (c = 0) and i + 1 (c = 1)
            fi = i + c
            vel = 0.5 * (ur(u, fi, j - 1) + ur(u, fi, j))
            q = upwind(vel, uz(u, fi - 2, j), uz(u, fi - 1, j), uz(u, fi, j),
                       uz(u, fi + 1, j), uz(u, fi, j), uz(u, fi - 1, j))
            acc += (2 * c - 1) * rf[fi] * vel * q
        acc = acc * ihr / rc[i]
        for c in ti.static(range(2)):        # z-centres j - 1 (c = 0) and j (c = 1)
            jc = j - 1 + c
            vel = 0.5 * (uz(u, i, jc) + uz(u, i, jc + 1))
            q = upwind(vel, uz(u, i, jc - 1), uz(u, i, jc), uz(u, i, jc + 1),
                       uz(u, i, jc + 2), uz(u, i, jc + 1), uz(u, i, jc))
            acc += (2 * c - 1) * vel * q * ihz
        return acc

    @ti.func
    def lap_r(u: ti.template(), i, j, rf: ti.template(), rc: ti.template(), ihr, ihz):
        """d/dr((1/r) d(r u_r)/dr) + d_zz u_r at r-face i >= 1 (cylindrical.py)."""
        hi = (rf[i + 1] * ur(u, i + 1, j) - rf[i] * ur(u, i, j)) / rc[i]
        lo = (rf[i] * ur(u, i, j) - rf[i - 1] * ur(u, i - 1, j)) / rc[i - 1]
        return ((hi - lo) * ihr * ihr
                + (ur(u, i, j + 1) - 2.0 * ur(u, i, j) + ur(u, i, j - 1)) * ihz * ihz)

    @ti.func
    def lap_z(u: ti.template(), i, j, rf: ti.template(), rc: ti.template(), ihr, ihz):
        """(1/r) d/dr(r du_z/dr) + d_zz u_z at cell radius i (cylindrical.py)."""
        v = uz(u, i, j)
        flux = rf[i + 1] * (uz(u, i + 1, j) - v) - rf[i] * (v - uz(u, i - 1, j))
        return flux * ihr * ihr / rc[i] + (uz(u, i, j + 1) - 2.0 * v + uz(u, i, j - 1)) * ihz * ihz

    @ti.kernel
    def rhs(uc: ti.types.ndarray(), u: ti.types.ndarray(), n_old: ti.types.ndarray(),
            f: ti.types.ndarray(), s: ti.types.ndarray(), rf: ti.types.ndarray(),
            rc: ti.types.ndarray(), ihr: float, ihz: float, rho: float, rho_over_dt: float,
            mu: float, c_new: float, c_old: float, store: ti.i32):
        for i, j in ti.ndrange(nr, nz):
            # r-component (the axis face i = 0 stays at rest)
            if i == 0:
                s[0, i, j] = 0.0
                if store:
                    n_old[0, i, j] = 0.0
            else:
                N = n_r(uc, i, j, rf, rc, ihr, ihz)
                lap = lap_r(u, i, j, rf, rc, ihr, ihz)
                s[0, i, j] = (rho_over_dt * u[0, i, j] + 0.5 * mu * lap
                              - rho * (c_new * N - c_old * n_old[0, i, j]) + f[0, i, j])
                if store:
                    n_old[0, i, j] = N
            N = n_z(uc, i, j, rf, rc, ihr, ihz)
            lap = lap_z(u, i, j, rf, rc, ihr, ihz)
            s[1, i, j] = (rho_over_dt * u[1, i, j] + 0.5 * mu * lap
                          - rho * (c_new * N - c_old * n_old[1, i, j]) + f[1, i, j])
            if store:
                n_old[1, i, j] = N

    return rhs
