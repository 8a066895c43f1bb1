"""Initial velocity fields and exact solutions on the staggered grid.

* ``taylor_green``: 2D ``u = U0 + U sin(k(x - U0 t)) cos(k(y - V0 t)) e^{-2 nu k^2 t}``,
  ``v = V0 - U cos(k(x - U0 t)) sin(k(y - V0 t)) e^{-2 nu k^2 t}`` — an exact
  Navier-Stokes solution (Taylor & Green 1937), translated by a uniform
  background velocity (U0, V0) so that the convective discretisation is
  exercised (without it the nonlinear term is a pure gradient).
  3D: the standard Taylor-Green field ``u = U sin x cos y cos z``,
  ``v = -U cos x sin y cos z``, ``w = 0`` (Brachet et al. 1983).
* ``shear_layer``: the double shear layer of Bell, Colella & Glaz (1989) on a
  periodic box (rho = 80 layers, perturbation 0.05), 2D.
* ``random``: a random field with a smooth spectrum (projected afterwards).
* ``from_function``: any user field ``u_a = f(x, y[, z])[a]`` sampled at each
  component's own face locations; ``load``: a field saved with ``np.savez(path, u=u)``.
"""

from __future__ import annotations

import numpy as np

from ..grid import Grid


def taylor_green(grid: Grid, t: float = 0.0, nu: float = 0.0, amplitude: float = 1.0,
                 wavenumber: int = 1, background=None) -> np.ndarray:
    d = grid.dim
    bg = np.zeros(d) if background is None else np.asarray(background, float)
    ks = [2 * np.pi * wavenumber / L for L in grid.length]
    u = np.zeros(grid.vector_shape)
    if d == 2:
        decay = np.exp(-nu * (ks[0] ** 2 + ks[1] ** 2) * t)
        x, y = grid.coordinates(0)
        X, Y = ks[0] * (x - bg[0] * t), ks[1] * (y - bg[1] * t)
        u[0] = bg[0] + amplitude * decay * np.sin(X) * np.cos(Y)
        x, y = grid.coordinates(1)
        X, Y = ks[0] * (x - bg[0] * t), ks[1] * (y - bg[1] * t)
        u[1] = bg[1] - amplitude * decay * (ks[0] / ks[1]) * np.cos(X) * np.sin(Y)
    else:
        if t != 0.0:
            raise ValueError("3D Taylor-Green has no closed-form solution for t > 0")
        x, y, z = grid.coordinates(0)
        u[0] = amplitude * np.sin(ks[0] * x) * np.cos(ks[1] * y) * np.cos(ks[2] * z)
        x, y, z = grid.coordinates(1)
        u[1] = -amplitude * np.cos(ks[0] * x) * np.sin(ks[1] * y) * np.cos(ks[2] * z)
        u += bg.reshape((d,) + (1,) * d)
    return u


def shear_layer(grid: Grid, amplitude: float = 1.0, width: float = 80.0, delta: float = 0.05) -> np.ndarray:
    if grid.dim != 2:
        raise ValueError("the double shear layer is a 2D initial field")
    Lx, Ly = grid.length
    u = np.zeros(grid.vector_shape)
    x, y = grid.coordinates(0)
    yy = y / Ly
    u[0] = amplitude * np.where(yy <= 0.5, np.tanh(width * (yy - 0.25)), np.tanh(width * (0.75 - yy))) + 0 * x
    x, y = grid.coordinates(1)
    u[1] = amplitude * delta * np.sin(2 * np.pi * x / Lx) + 0 * y
    return u


def random_field(grid: Grid, amplitude: float = 1.0, seed: int = 0, k_max: int = 4) -> np.ndarray:
    """Sum of random Fourier modes |m| <= k_max per axis, RMS ~ amplitude (not yet solenoidal)."""
    rng = np.random.default_rng(seed)
    u = np.zeros(grid.vector_shape)
    for a in range(grid.dim):
        xs = grid.coordinates(a)
        for _ in range(8):
            phase = rng.uniform(0, 2 * np.pi)
            m = rng.integers(-k_max, k_max + 1, size=grid.dim)
            arg = sum(2 * np.pi * mi * xi / L for mi, xi, L in zip(m, xs, grid.length))
            u[a] += rng.normal() * np.cos(arg + phase)
    u *= amplitude / max(np.sqrt(np.mean(u ** 2)), 1e-300)
    return u


def from_function(grid: Grid, func) -> np.ndarray:
    """Sample ``func(*coords) -> sequence of d arrays`` at the staggered face locations:
    component a of the result is taken from ``func`` evaluated on the faces of a."""
    u = np.zeros(grid.vector_shape)
    for a in range(grid.dim):
        xs = grid.coordinates(a)
        u[a] = np.broadcast_to(np.asarray(func(*xs)[a], dtype=float), grid.cells)
    return u


def load(grid: Grid, path) -> np.ndarray:
    """A face-velocity field from ``np.savez(path, u=u)``, u of shape (d, N_1, ..., N_d)."""
    with np.load(path) as z:
        if "u" not in z.files:
            raise ValueError(f"{path}: no array 'u'")
        u = np.asarray(z["u"], dtype=float)
    if u.shape != grid.vector_shape:
        raise ValueError(f"{path}: u has shape {u.shape}, the grid needs {grid.vector_shape}")
    return u
