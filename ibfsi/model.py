"""FSIModel: the physical state (fluid + optional immersed body) and ``step(dt)``.

Without a body this is the periodic Navier-Stokes solver.  With a body the
step is the explicit-midpoint IB/FE scheme (Griffith & Luo 2017, IBAMR's
default; see ``ibfsi.coupling.integrator``).
"""

from __future__ import annotations

import math

import numpy as np

from . import backend
from .fluid import initial
from .fluid.navier_stokes import NavierStokes
from .grid import Grid
from .io.case import Case


class FSIModel:
    def __init__(self, case: Case):
        self.case = case
        self.grid = Grid(case["grid.cells"], case["grid.length"])
        self.dtype = backend.real_dtype()
        self.fluid = NavierStokes(self.grid, case["fluid.density"], case["fluid.viscosity"], self.dtype)
        self.state = self.fluid.new_state()
        self.t = 0.0
        self.steps = 0
        self.body = None
        self.ib = None
        if case.has_body:
            from .coupling.integrator import ExplicitMidpointIB
            from .bodies.factory import build_body

            self.body = build_body(case, self.grid)
            self.ib = ExplicitMidpointIB(self.fluid, self.body, self.grid)
        self._set_initial_velocity()

    # ------------------------------------------------------------------ set-up
    def _set_initial_velocity(self):
        c, g = self.case, self.grid
        kind = c["fluid.initial"]
        U = c["fluid.amplitude"]
        if kind == "rest":
            u = np.zeros(g.vector_shape)
            if c["fluid.background_velocity"]:
                u += np.asarray(c["fluid.background_velocity"]).reshape((g.dim,) + (1,) * g.dim)
        elif kind == "taylor_green":
            u = initial.taylor_green(g, 0.0, 0.0, U, c["fluid.wavenumber"], c["fluid.background_velocity"])
        elif kind == "shear_layer":
            u = initial.shear_layer(g, U)
        elif kind == "file":
            from .io.case import CaseError

            path = c.base_dir / c["fluid.initial_file"]
            try:
                u = initial.load(g, path)
            except (OSError, ValueError) as e:
                raise CaseError([f"{c.source}: [fluid] initial_file: {e}"]) from None
        else:
            u = initial.random_field(g, U, c["fluid.seed"])
        self.fluid.set_velocity(self.state, u, project=True)

    # ------------------------------------------------------------------ stepping
    def step(self, dt: float, want_pressure: bool = False):
        if self.ib is None:
            self.fluid.step(self.state, dt, None, want_pressure)
        else:
            self.ib.step(self.state, self.t, dt, want_pressure)
        self.steps += 1
        self.t = self.steps * dt  # no accumulated round-off in the clock (dt is uniform)

    def health(self, dt: float) -> str | None:
        """None if the state is fine, else the reason to stop (NaN, CFL, inverted element)."""
        umax = self.fluid.max_speed(self.state)
        if not math.isfinite(umax):
            return "non-finite velocity (NaN/Inf) in the fluid"
        cfl = umax * dt / min(self.grid.h)
        if cfl > self.case["time.cfl_limit"]:
            return f"CFL number {cfl:.3g} exceeds time.cfl_limit = {self.case['time.cfl_limit']:g}"
        if self.body is not None:
            reason = self.body.health()
            if reason:
                return reason
        return None

    def cfl(self, dt: float) -> float:
        return self.fluid.max_speed(self.state) * dt / min(self.grid.h)

    # ------------------------------------------------------------------ checkpoint state
    def state_arrays(self) -> dict:
        out = {f"fluid_{k}": v for k, v in self.state.arrays().items()}
        out["t"] = np.array(self.t)
        out["steps"] = np.array(self.steps)
        if self.body is not None:
            out.update({f"body_{k}": v for k, v in self.body.state_arrays().items()})
        return out

    def load_state_arrays(self, arrays: dict):
        self.state.load({k[6:]: arrays[k] for k in arrays if k.startswith("fluid_")})
        self.t = float(arrays["t"])
        self.steps = int(arrays["steps"])
        if self.body is not None:
            self.body.load_state_arrays({k[5:]: arrays[k] for k in arrays if k.startswith("body_")})
