"""Exact Stokes solve of the axisymmetric (r, z) MAC grid: FFT in z, a banded direct solve in r.

Swirl-free axisymmetric flow on the staggered grid of ``grid.py`` (``geometry =
"axisymmetric"``): ``u_r`` on the r-faces ``r_i = i h_r`` (``u_r = 0`` on the axis ``i = 0``
and on the wall ``i = N_r``), ``u_z`` and ``p`` at the cell radii ``rc_i = (i + 1/2) h_r``.
The discrete operators are the finite-volume cylindrical ones of Verzicco & Orlandi (1996,
J. Comput. Phys. 123:402) in primitive variables (cf. Fukagata & Kasagi 2002, J. Comput.
Phys. 181:478, for the same differences near the axis):

    divergence (cells):   D u = (r_{i+1} u_r[i+1] - r_i u_r[i]) / (rc_i h_r) + D_z u_z
    gradient  (r-faces):  G_r p = (p_i - p_{i-1}) / h_r,          G_z p at the z-faces
    Laplacian of u_z:     L u_z = [r_{i+1}(u_{i+1} - u_i) - r_i (u_i - u_{i-1})] / (rc_i h_r^2)
                                  + d_zz u_z
    Laplacian of u_r:     L u_r = [(r_{i+1} u_{i+1} - r_i u_i)/rc_i - (r_i u_i - r_{i-1} u_{i-1})/rc_{i-1}] / h_r^2
                                  + d_zz u_r,

the last the discrete ``d/dr((1/r) d(r u_r)/dr) + d^2 u_r/dz^2``, i.e. the r-component of the
vector Laplacian (``lap u_r - u_r/r^2``) written as G_r D_r.  The axis needs no condition
beyond ``u_r(0) = 0``: its r-flux ``r_0 (...)`` vanishes.  The wall ``r = R``: ``u_r = 0``;
free slip ``d u_z/dr = 0`` (no flux in L u_z) or no slip ``u_z = 0`` (ghost ``-u_z``).

Fourier in z (``k = 2 pi m / L_z``, ``theta = k h_z / 2``, ``sigma = 2 sin(theta) / h_z``):
``D_z = e^{i theta} i sigma``, ``G_z = e^{-i theta} i sigma``, ``d_zz = -sigma^2``.  With
``w = i e^{i theta} u_z^`` every coefficient is real, and the Crank-Nicolson Stokes system of
the fluid step (navier_stokes.py)

    (rho/dt - mu/2 L) u + G p = s,      D u = 0

becomes, for each z-wavenumber, one real banded system in r: unknowns ordered
``(u_r[i], p_i, w_i)`` per radius, bandwidth 3 + 3.  It is factored once per
``(rho/dt, mu)`` (LAPACK dgbtrf, partial pivoting) and solved for the real and imaginary
parts of s: LAPACK's dgbtrs algorithm (the row interchanges and unit-lower multipliers of the
factor, then the banded upper-triangular back substitution), written as one Taichi kernel
parallel over the wavenumbers (``banded_solve``; ``stokes_solve_lapack`` calls dgbtrs per
wavenumber and is the reference it is tested against).  So the discrete divergence of the new velocity is zero to round-off,
as in the Cartesian solver.  At ``k = 0`` the pressure is fixed by ``p_{N_r - 1} = 0`` in
place of that cell's continuity equation, which the others imply: the r-weighted sum of the
continuity rows telescopes to ``r_{N_r} u_r[N_r] - r_0 u_r[0] = 0``.

The Leray projection is the same solve with ``rho/dt = 1, mu = 0``.
"""

# (no "from __future__ import annotations": Taichi reads the kernel annotations as objects)

import numpy as np
import scipy.fft
from scipy.linalg import lapack

from .. import backend
from ..grid import Grid
from ..kernel_lib import ti

KL = KU = 3   # the band: (u_r, p, w) per radius, neighbours one radius (3 unknowns) away


@ti.kernel
def banded_solve(lu: ti.types.ndarray(), piv: ti.types.ndarray(), b: ti.types.ndarray(),
                 kl: ti.template(), ku: ti.template()):
    """In place on ``b`` (n_k, n, 2): ``A_k x = b_k`` for every k from the dgbtrf factors ``lu``
    stored column by column, ``lu[k, j, :]`` = column j of LAPACK's band (n_k, n, 2 kl + ku + 1),
    and 0-based pivots ``piv`` (n_k, n): LAPACK dgbtrs, no transpose."""
    kd = kl + ku
    for k in range(b.shape[0]):           # parallel over the wavenumbers, serial within one
        n = b.shape[1]
        for j in range(n - 1):
            lm = ti.min(kl, n - j - 1)
            l = piv[k, j]
            if l != j:
                for c in ti.static(range(2)):
                    tmp = b[k, l, c]
                    b[k, l, c] = b[k, j, c]
                    b[k, j, c] = tmp
            for i in range(1, lm + 1):
                m = lu[k, j, kd + i]
                for c in ti.static(range(2)):
                    b[k, j + i, c] -= m * b[k, j, c]
        for jj in range(n):
            j = n - 1 - jj
            d = lu[k, j, kd]
            for c in ti.static(range(2)):
                b[k, j, c] /= d
            for i in range(ti.max(0, j - kd), j):
                u = lu[k, j, kd + i - j]
                for c in ti.static(range(2)):
                    b[k, i, c] -= u * b[k, j, c]


class CylindricalSolver:
    """z-transforms and the per-wavenumber banded Stokes solve of one axisymmetric grid
    (the ``fourier`` object of ``AxisymmetricNavierStokes``; same methods as ``FourierSolver``)."""

    def __init__(self, grid: Grid, dtype=None):
        if not grid.axisymmetric:
            raise ValueError("CylindricalSolver needs grid.geometry = 'axisymmetric'")
        self.grid = grid
        self.dtype = np.dtype(dtype or backend.real_dtype())
        self.cdtype = np.result_type(self.dtype, np.complex64)
        nr, nz = grid.cells
        hr, hz = grid.h
        self.nr, self.nz, self.hr, self.hz = nr, nz, hr, hz
        self.r_face = np.arange(nr + 1) * hr          # r_i, i = 0..N_r (axis .. wall)
        self.r_cell = (np.arange(nr) + 0.5) * hr      # rc_i
        m = np.fft.rfftfreq(nz, 1.0 / nz)
        theta = np.pi * m / nz                        # k h_z / 2
        self.sigma = 2.0 * np.sin(theta) / hz
        self.phase = 1j * np.exp(1j * theta)          # w = phase * u_z^
        self.hat_shape = (nr, nz // 2 + 1)
        self._factors: dict = {}

    # ------------------------------------------------------------------ transforms in z
    def forward(self, v: np.ndarray, buffer=None) -> np.ndarray:
        """rfft along z (the last axis) of (2, N_r, N_z) or (N_r, N_z) data."""
        return scipy.fft.rfft(v, axis=-1, workers=backend.fft_workers())

    def inverse(self, vh: np.ndarray, buffer=None, overwrite_input: bool = False) -> np.ndarray:
        out = scipy.fft.irfft(vh, n=self.nz, axis=-1, workers=backend.fft_workers(),
                              overwrite_x=overwrite_input)
        return out.astype(self.dtype, copy=False)

    # ------------------------------------------------------------------ the banded system
    def band_matrices(self, rho_over_dt: float, mu: float) -> np.ndarray:
        """The systems of all wavenumbers in LAPACK band storage, (n_k, 2 KL + KU + 1, 3 N_r):
        ``ab[k, KL + KU + row - col, col] = A_k[row, col]``."""
        nr, hr = self.nr, self.hr
        rf, rc = self.r_face, self.r_cell
        s2 = self.sigma ** 2
        nk, n = s2.size, 3 * nr
        ab = np.zeros((nk, 2 * KL + KU + 1, n))
        a, m = float(rho_over_dt), 0.5 * float(mu)
        no_slip = self.grid.wall == "no_slip"

        def put(row, col, val):
            ab[:, KL + KU + row - col, col] += val

        for i in range(nr):
            R, P, W = 3 * i, 3 * i + 1, 3 * i + 2
            # r-momentum at the face r_i: a u - m L_r u + G_r p
            if i == 0:
                put(R, R, 1.0)                                   # u_r = 0 on the axis
            else:
                put(R, R, a + m * (rf[i] / rc[i] + rf[i] / rc[i - 1]) / hr**2 + m * s2)
                if i + 1 < nr:
                    put(R, R + 3, -m * rf[i + 1] / (rc[i] * hr**2))
                if i - 1 >= 1:
                    put(R, R - 3, -m * rf[i - 1] / (rc[i - 1] * hr**2))
                put(R, P, 1.0 / hr)
                put(R, P - 3, -1.0 / hr)
            # continuity in cell i: D_r u_r + sigma w = 0 (k = 0, last cell: p = 0 instead)
            if i + 1 < nr:
                put(P, R + 3, rf[i + 1] / (rc[i] * hr))
            if i >= 1:
                put(P, R, -rf[i] / (rc[i] * hr))
            put(P, W, self.sigma)
            # z-momentum in cell i: a w - m L_z w - sigma p
            diag = a + m * (rf[i + 1] + rf[i]) / (rc[i] * hr**2) + m * s2
            if i + 1 == nr:   # the wall: free slip, no flux; no slip, ghost w = -w
                diag = diag - m * rf[i + 1] / (rc[i] * hr**2) * (-1.0 if no_slip else 1.0)
            put(W, W, diag)
            if i + 1 < nr:
                put(W, W + 3, -m * rf[i + 1] / (rc[i] * hr**2))
            if i >= 1:
                put(W, W - 3, -m * rf[i] / (rc[i] * hr**2))
            put(W, P, -self.sigma)
        # k = 0: replace the last cell's continuity row by p_{N_r - 1} = 0
        last = 3 * (nr - 1) + 1
        for col in range(max(0, last - KU), min(n, last + KL + 1)):
            ab[0, KL + KU + last - col, col] = 0.0
        ab[0, KL + KU, last] = 1.0
        return ab

    def _factor(self, rho_over_dt: float, mu: float):
        key = (float(rho_over_dt), float(mu))
        if key not in self._factors:
            if len(self._factors) >= 3:   # the start-up, the step, the projection (memory.py)
                self._factors.pop(next(iter(self._factors)))
            ab = self.band_matrices(rho_over_dt, mu)
            piv = np.empty(ab.shape[::2], dtype=np.int32)
            for k in range(ab.shape[0]):
                ab[k], piv[k], info = lapack.dgbtrf(ab[k], KL, KU)
                if info != 0:
                    raise FloatingPointError(f"axisymmetric Stokes system singular at z-mode {k} "
                                             f"(dgbtrf info {info})")
            self._factors[key] = (np.ascontiguousarray(ab.transpose(0, 2, 1)), piv)   # columns contiguous
        return self._factors[key]

    def _rhs(self, sh):
        nr, nk = self.nr, self.sigma.size
        rhs = np.zeros((nk, 3 * nr), dtype=np.complex128)
        rhs[:, 0::3] = sh[0].T
        rhs[:, 0] = 0.0                                      # the axis face
        rhs[:, 2::3] = (sh[1] * self.phase[None, :]).T
        return rhs

    def _unpack(self, x, sh, want_pressure):
        sh[0] = x[:, 0::3].T
        sh[1] = (x[:, 2::3] / self.phase[:, None]).T
        ph = x[:, 1::3].T.astype(self.cdtype) if want_pressure else None
        return sh, ph

    def stokes_solve(self, sh: np.ndarray, rho_over_dt: float, mu: float,
                     want_pressure: bool = False):
        """``sh`` (2, N_r, n_k): z-transformed right-hand side; returns (u^ in sh, p^ or None)
        solving ``(rho/dt - mu/2 L) u + G p = s, D u = 0`` exactly (module docstring)."""
        lu, piv = self._factor(rho_over_dt, mu)
        x = self._rhs(sh)
        banded_solve(lu, piv, x.view(np.float64).reshape(x.shape + (2,)), KL, KU)
        return self._unpack(x, sh, want_pressure)

    def stokes_solve_lapack(self, sh: np.ndarray, rho_over_dt: float, mu: float,
                            want_pressure: bool = False):
        """``stokes_solve`` with LAPACK's dgbtrs per wavenumber (the reference)."""
        lu, piv = self._factor(rho_over_dt, mu)
        rhs = self._rhs(sh)
        n = rhs.shape[1]
        x = np.empty_like(rhs)
        for k in range(rhs.shape[0]):
            b = np.ascontiguousarray(rhs[k].view(np.float64).reshape(n, 2))
            sol, info = lapack.dgbtrs(np.ascontiguousarray(lu[k].T), KL, KU, b, piv[k])
            x[k] = sol[:, 0] + 1j * sol[:, 1]
        return self._unpack(x, sh, want_pressure)

    def project(self, u: np.ndarray) -> np.ndarray:
        """Exact discrete Leray projection: ``u - G phi`` with ``D u - D G phi = 0`` (the solve
        with rho/dt = 1, mu = 0)."""
        uh = self.forward(np.asarray(u, dtype=np.float64))
        uh, _ = self.stokes_solve(uh, 1.0, 0.0)
        return self.inverse(uh).astype(u.dtype, copy=False)

    # ------------------------------------------------------------------ real-space operators
    def divergence(self, u: np.ndarray) -> np.ndarray:
        """D u at the cell centres (module docstring), NumPy."""
        rf, rc, hr, hz = self.r_face, self.r_cell, self.hr, self.hz
        flux = np.zeros((self.nr + 1, self.nz))
        flux[:-1] = rf[:-1, None] * u[0]
        flux[0] = 0.0
        return ((flux[1:] - flux[:-1]) / (rc[:, None] * hr)
                + (np.roll(u[1], -1, axis=1) - u[1]) / hz)

    def measure(self, component: int | None = None) -> np.ndarray:
        """``2 pi r h_r h_z`` at the faces of ``component`` (0: r, 1: z) or the centres (None),
        shape (N_r, 1): the volume each value stands for."""
        r = self.r_face[:-1] if component == 0 else self.r_cell
        return (2 * np.pi * r * self.hr * self.hz)[:, None]
