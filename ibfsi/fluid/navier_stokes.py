"""Semi-implicit incompressible Navier-Stokes step on the periodic MAC grid.

    rho (du/dt + u.grad u) = -grad p + mu lap u + f,   div u = 0.

Scheme (second order in space and time; cf. Griffith 2009, J. Comput. Phys. 228:7565;
Brown, Cortez & Minion 2001, J. Comput. Phys. 168:464, for the projection; Kim & Moin 1985,
J. Comput. Phys. 59:308, for CN/AB2):

    rho (u^{n+1} - u^n)/dt + G p = mu/2 L (u^{n+1} + u^n)
                                   - rho (3/2 N^n - 1/2 N^{n-1}) + f^{n+1/2},
    D u^{n+1} = 0,

Crank-Nicolson viscosity, Adams-Bashforth-2 convection ``N = div(u u)`` with
QUICK fluxes (Leonard 1979; ``convection.py``, evaluated on a ghost-padded copy of u by
``padded.py``), and the exact discrete projection solved in Fourier space (``fourier.py``), so
``|D u^{n+1}|`` is round-off.  One forward and one inverse real FFT per
velocity component per step.  ``f`` is a force density (N/m^3), e.g. the
spread immersed-boundary force evaluated at ``t^{n+1/2}``.

Start-up (no N^{n-1} yet): an explicit-midpoint step, ``N^{n+1/2} = N(u^{n+1/2})``
with ``u^{n+1/2}`` from a half step with ``N(u^n)``; forward Euler would
amplify every advected mode by ``1 + (k u dt)^2/2`` in that first step.

The explicit convective term of every (sub)step is ``c_new N^new - c_old N^{n-1}``; the
weights ``(c_new, c_old)`` are the named constants below.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .. import backend
from ..grid import Grid
from . import operators as ops
from .fourier import FourierSolver
from .padded import padded_stencil


class ConvectionWeights(NamedTuple):
    """Weights of the explicit convective term ``c_new N^new - c_old N^{n-1}``."""

    c_new: float
    c_old: float


# Forward Euler, ``N^n`` alone (first order): the start-up half step to u^{n+1/2}.
FORWARD_EULER = ConvectionWeights(1.0, 0.0)
# Explicit midpoint (Runge's second-order method), ``N(u^{n+1/2})`` alone: the start-up full
# step, with u^{n+1/2} from the FORWARD_EULER half step (Hairer, Norsett & Wanner, "Solving
# ODEs I", sec. II.1).
EXPLICIT_MIDPOINT = ConvectionWeights(1.0, 0.0)
# Adams-Bashforth 2, ``3/2 N^n - 1/2 N^{n-1}`` (second order; with Crank-Nicolson viscosity
# as in Kim & Moin 1985): every step after the first.
ADAMS_BASHFORTH2 = ConvectionWeights(1.5, 0.5)


class FluidState:
    """Velocity on the faces (d, N...), the previous convective term, pressure (N...)."""

    def __init__(self, grid: Grid, dtype=None):
        dtype = dtype or backend.real_dtype()
        self.grid = grid
        self.u = np.zeros(grid.vector_shape, dtype=dtype)
        self.n_old = np.zeros(grid.vector_shape, dtype=dtype)
        self.p = np.zeros(grid.cells, dtype=dtype)
        self.has_n_old = False

    def arrays(self) -> dict:
        return {"u": self.u, "n_old": self.n_old, "p": self.p,
                "has_n_old": np.array(self.has_n_old)}

    def load(self, arrays: dict):
        self.u[...] = arrays["u"]
        self.n_old[...] = arrays["n_old"]
        self.p[...] = arrays["p"]
        self.has_n_old = bool(arrays["has_n_old"])


class NavierStokes:
    """Advances a FluidState by dt; ``step(state, dt, f)`` with f a force density or None."""

    def __init__(self, grid: Grid, density: float, viscosity: float, dtype=None):
        self.grid = grid
        self.rho = float(density)
        self.mu = float(viscosity)
        self.dtype = dtype or backend.real_dtype()
        self.fourier = FourierSolver(grid, self.dtype)
        self.inv_h = ops.pad3([1.0 / h for h in grid.h])
        self._s = np.zeros(grid.vector_shape, dtype=self.dtype)
        self._sh = np.zeros((grid.dim,) + self.fourier.hat_shape, dtype=self.fourier.cdtype)  # FFT output
        self._u_half = None  # start-up step only
        self._stencil = padded_stencil(grid.cells)  # ghost-padded copy of u + the rhs kernels
        self._zero_f = None  # allocated on the first force-free step only
        self._div = np.zeros(grid.cells, dtype=self.dtype)
        self.timings = {"convection": 0.0, "fourier": 0.0}

    def new_state(self) -> FluidState:
        return FluidState(self.grid, self.dtype)

    def set_velocity(self, state: FluidState, u: np.ndarray, project: bool = True):
        """Set the face velocities (d, N...) and, by default, project them onto div u = 0."""
        u = np.asarray(u, dtype=self.dtype)
        if u.shape != self.grid.vector_shape:
            raise ValueError(f"velocity shape {u.shape} != {self.grid.vector_shape}")
        state.u[...] = self.fourier.project(u) if project else u
        state.has_n_old = False

    def step(self, state: FluidState, dt: float, f: np.ndarray | None = None,
             want_pressure: bool = False):
        import time

        t0 = time.perf_counter()
        if f is None:
            if self._zero_f is None:
                self._zero_f = np.zeros(self.grid.vector_shape, dtype=self.dtype)
            f = self._zero_f
        fs = self.fourier
        ps = self._stencil
        # ghost fill of u^n + right-hand side: one kernel launch (padded.PaddedStencil.fill_rhs)
        if not state.has_n_old:  # midpoint start-up; stores N(u^n) for the next AB2 step
            ps.fill_rhs(state.u, state.n_old, f, self._s, self.inv_h, self.rho, 2 * self.rho / dt,
                        self.mu, *FORWARD_EULER)
            sh, _ = fs.stokes_solve(fs.forward(self._s, self._sh), 2 * self.rho / dt, self.mu)
            if self._u_half is None:
                self._u_half = np.zeros_like(self._s)
            u_half = fs.inverse(sh, self._u_half, overwrite_input=True)
            ps.rhs_advected(u_half, state.n_old, f, self._s, self.inv_h, self.rho, self.rho / dt,
                            self.mu, *EXPLICIT_MIDPOINT)
        else:
            ps.fill_rhs(state.u, state.n_old, f, self._s, self.inv_h, self.rho, self.rho / dt,
                        self.mu, *ADAMS_BASHFORTH2)
        state.has_n_old = True
        t1 = time.perf_counter()
        sh = fs.forward(self._s, self._sh)
        sh, ph = fs.stokes_solve(sh, self.rho / dt, self.mu, want_pressure)
        # u^{n+1} is written over u^n (ducc0) or u is rebound to scipy's new array (no copy)
        state.u = fs.inverse(sh, state.u, overwrite_input=True)
        if want_pressure:
            state.p[...] = fs.inverse(ph[None], overwrite_input=True)[0]
        t2 = time.perf_counter()
        self.timings["convection"] += t1 - t0
        self.timings["fourier"] += t2 - t1

    def divergence(self, u: np.ndarray) -> np.ndarray:
        ops.divergence(u, self._div, self.grid.cells, self.grid.dim, self.inv_h)
        return self._div

    def max_divergence(self, state: FluidState) -> float:
        return float(np.abs(self.divergence(state.u)).max())

    def kinetic_energy(self, state: FluidState) -> float:
        """E = rho/2 sum_a sum_faces u_a^2 h^d (J, or J/m in 2D)."""
        return 0.5 * self.rho * float(np.sum(state.u.astype(np.float64) ** 2)) * self.grid.cell_volume

    def max_speed(self, state: FluidState) -> float:
        return float(np.abs(state.u).max())
