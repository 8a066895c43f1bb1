"""The fluid step in the axisymmetric geometry (``grid.geometry = "axisymmetric"``).

The scheme is ``navier_stokes.NavierStokes.step``, written once (CN viscosity, AB2 QUICK
convection with the explicit-midpoint start-up, exact projection); this module supplies
only what the geometry changes, behind the hooks the step already has:

* the explicit right-hand side: ``cylindrical_stencil.CylindricalStencil`` (the cylindrical
  Laplacian and the conservative cylindrical QUICK convection) in place of the padded
  Cartesian stencil;
* the transforms and the Stokes solve: ``cylindrical.CylindricalSolver`` (real FFT in z, one
  banded direct solve in r per z-wavenumber) in place of the Fourier symbols;
* the measure ``2 pi r dr dz`` in the kinetic energy and the divergence of ``cylindrical.py``.

Velocity array (2, N_r, N_z): ``u[0]`` = u_r on the r-faces (``u[0, 0] = 0``, the axis),
``u[1]`` = u_z on the z-faces (grid.py).
"""

from __future__ import annotations

import numpy as np

from .. import backend
from ..grid import Grid
from .cylindrical import CylindricalSolver
from .cylindrical_stencil import cylindrical_stencil
from .navier_stokes import NavierStokes


class AxisymmetricNavierStokes(NavierStokes):
    """``NavierStokes`` on an axisymmetric grid (module docstring)."""

    def __init__(self, grid: Grid, density: float, viscosity: float, dtype=None):
        if not grid.axisymmetric:
            raise ValueError("AxisymmetricNavierStokes needs grid.geometry = 'axisymmetric'")
        self.grid = grid
        self.rho = float(density)
        self.mu = float(viscosity)
        self.dtype = dtype or backend.real_dtype()
        self.fourier = CylindricalSolver(grid, self.dtype)
        self.inv_h = tuple(1.0 / h for h in grid.h)
        self._s = np.zeros(grid.vector_shape, dtype=self.dtype)
        self._sh = None
        self._u_half = None
        self._stencil = cylindrical_stencil(grid)
        self._zero_f = None
        self.timings = {"convection": 0.0, "fourier": 0.0}

    def set_velocity(self, state, u, project: bool = True):
        u = np.array(u, dtype=self.dtype)
        u[0, 0] = 0.0   # the axis
        super().set_velocity(state, u, project)

    def _stokes(self, sh, rho_over_dt, want_pressure=False):
        return self.fourier.stokes_solve(sh, rho_over_dt, self.mu, want_pressure)

    def _store_velocity(self, state, u_new):
        state.u[...] = u_new

    def divergence(self, u: np.ndarray) -> np.ndarray:
        return self.fourier.divergence(u)

    def kinetic_energy(self, state) -> float:
        """E = rho/2 sum_a sum_faces u_a^2 2 pi r h_r h_z (J; r of each component's faces)."""
        f = self.fourier
        u = state.u.astype(np.float64)
        return 0.5 * self.rho * float(np.sum(u[0] ** 2 * f.measure(0)) + np.sum(u[1] ** 2 * f.measure(1)))
