"""Probes of the fluid alone (the protocol is :mod:`ibfsi.probe`): kinetic energy,
divergence, CFL, and the Taylor-Green checks."""

from __future__ import annotations

import numpy as np

from .fluid import initial
from .probe import ALWAYS, PROBES, Probe, ProbeEntry


class FluidProbe(Probe):
    """Kinetic energy E = rho/2 sum u^2 h^d, max |div u| (1/s), max |u|, CFL = max|u| dt/h."""

    name = "fluid"

    def __init__(self, dt: float):
        self.dt = dt

    def row(self, model, fields):
        return {
            "kinetic_energy": model.fluid.kinetic_energy(model.state),
            "max_divergence": model.fluid.max_divergence(model.state),
            "max_speed": model.fluid.max_speed(model.state),
            "cfl": model.cfl(self.dt),
        }

    def summary(self, model, rows):
        return {
            "max_divergence": model.fluid.max_divergence(model.state),
            "kinetic_energy_final": model.fluid.kinetic_energy(model.state),
            "max_cfl": max((r.get("cfl", 0.0) for r in rows), default=0.0),
        }


class TaylorGreenProbe(Probe):
    """2D: ``l2_error_u`` = ||u - u_exact||_2 / ||u_exact - U0||_2 at t_end against the exact
    translating, decaying Taylor-Green vortex (``fluid.initial``).

    3D: there is no exact solution; at early times the kinetic energy decays at the
    viscous rate of the initial modes, -d ln E/dt = 2 nu |k|^2 (nonlinear transfer
    conserves E).  We report ``ke_decay_rate`` (fitted to ln E over the run's
    first 10 % of time), ``ke_decay_rate_theory`` = 2 nu |k|^2 with the discrete
    Laplacian's eigenvalue, and ``l2_error_u`` := |rate - theory| / theory.
    """

    name = "taylor_green"

    def __init__(self, nu: float, amplitude: float, wavenumber: int, background, t_end: float):
        self.nu, self.amplitude, self.wavenumber = nu, amplitude, wavenumber
        self.background, self.t_end = background, t_end

    def summary(self, model, rows):
        g, nu = model.grid, self.nu
        if g.dim == 2:
            ex = initial.taylor_green(g, model.t, nu, self.amplitude, self.wavenumber, self.background)
            bg = np.zeros(g.dim) if self.background is None else np.asarray(self.background)
            ref = ex - bg.reshape((g.dim,) + (1,) * g.dim)
            err = np.linalg.norm(model.state.u - ex) / np.linalg.norm(ref)
            return {"l2_error_u": float(err)}
        # discrete eigenvalue of the Laplacian for the modes of u (|m| = wavenumber per axis)
        k2 = sum((4 / h ** 2) * np.sin((2 * np.pi * self.wavenumber / L) * h / 2) ** 2
                 for h, L in zip(g.h, g.length))
        theory = 2 * nu * k2
        ts = np.array([r["t"] for r in rows])
        E = np.array([r["kinetic_energy"] for r in rows])
        early = ts <= 0.1 * self.t_end + 1e-12
        if early.sum() < 2:
            early = np.arange(len(ts)) < max(2, len(ts) // 10)
        rate = -np.polyfit(ts[early], np.log(E[early]), 1)[0]
        return {"ke_decay_rate": float(rate), "ke_decay_rate_theory": float(theory),
                "l2_error_u": float(abs(rate - theory) / theory)}


def _taylor_green(case, model, dt):
    f = case.fluid
    if f.initial != "taylor_green" or case.has_body:
        return None
    return TaylorGreenProbe(f.viscosity / f.density, f.amplitude, f.wavenumber, f.background_velocity,
                            case.time.t_end)


PROBES.register(ProbeEntry("fluid", "kinetic energy, divergence, speed, CFL",
                           lambda case, model, dt: FluidProbe(dt), scope=ALWAYS))
PROBES.register(ProbeEntry("taylor_green", "error against the Taylor-Green solution", _taylor_green,
                           scope=ALWAYS))
