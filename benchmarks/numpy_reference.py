"""Plain-NumPy implementation of the same fluid step (vectorised, same FFT library).

Used by the benchmarks as the side-by-side reference and by a test that checks it
agrees with the Taichi step to round-off (so the ratio compares equal work).
QUICK conservative convection, CN viscosity, AB2, exact Fourier projection — see
ibfsi/fluid/navier_stokes.py for the scheme.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as sfft

try:
    import ducc0.fft as dfft
except ImportError:  # scipy.fft only
    dfft = None


def _quick_face(u, axis):
    """Upwind-biased value at the upper face (i + 1/2) along axis, and the advecting velocity given."""
    um = np.roll(u, 1, axis)
    up = np.roll(u, -1, axis)
    upp = np.roll(u, -2, axis)
    pos = 0.75 * u + 0.375 * up - 0.125 * um
    neg = 0.75 * up + 0.375 * u - 0.125 * upp
    return pos, neg


def convection(u, h):
    d = u.shape[0]
    N = np.zeros_like(u)
    for a in range(d):
        for b in range(d):
            ax = b  # spatial axis b of the d-dimensional array u[a]
            if a == b:
                ub = 0.5 * (u[a] + np.roll(u[a], -1, ax))
            else:
                ubp = np.roll(u[b], -1, ax)
                ub = 0.5 * (ubp + np.roll(ubp, 1, a))
            pos, neg = _quick_face(u[a], ax)
            flux = ub * np.where(ub >= 0, pos, neg)
            N[a] += (flux - np.roll(flux, 1, ax)) / h[b]
    return N


def laplacian(v, h):
    out = np.zeros_like(v)
    for b in range(v.ndim):
        out += (np.roll(v, -1, b) - 2 * v + np.roll(v, 1, b)) / h[b] ** 2
    return out


class NumpyNavierStokes:
    def __init__(self, cells, length, rho, mu, workers=2, library="scipy"):
        if library == "ducc0" and dfft is None:
            raise ValueError("library 'ducc0' is not installed")
        self.library = library
        self.cells, self.d = tuple(cells), len(cells)
        self.h = [L / n for L, n in zip(length, cells)]
        self.rho, self.mu, self.workers = rho, mu, workers
        ks = []
        for a, (n, L) in enumerate(zip(cells, length)):
            m = np.fft.rfftfreq(n, 1.0 / n) if a == self.d - 1 else np.fft.fftfreq(n, 1.0 / n)
            sh = [1] * self.d
            sh[a] = m.size
            ks.append((2 * np.pi * m / L).reshape(sh))
        self.D = [(np.exp(1j * k * h) - 1) / h for k, h in zip(ks, self.h)]
        self.G = [(1 - np.exp(-1j * k * h)) / h for k, h in zip(ks, self.h)]
        self.L = sum(-(4 / h ** 2) * np.sin(k * h / 2) ** 2 for k, h in zip(ks, self.h))
        self.inv_L = np.where(self.L != 0, 1 / np.where(self.L != 0, self.L, 1), 0)
        self.n_old = None

    def step(self, u, dt, f=None):
        N = convection(u, self.h)
        if self.n_old is None:
            self.n_old = N  # (the benchmark times steady AB2 steps only)
        s = self.rho / dt * u - self.rho * (1.5 * N - 0.5 * self.n_old)
        for a in range(self.d):
            s[a] += 0.5 * self.mu * laplacian(u[a], self.h)
        if f is not None:
            s += f
        self.n_old = N
        axes = tuple(range(1, self.d + 1))
        if self.library == "ducc0":  # plain calls: new output arrays each time
            sh = dfft.r2c(s, axes=axes, nthreads=self.workers)
        else:
            sh = sfft.rfftn(s, axes=axes, workers=self.workers)
        phi = sum(self.D[a] * sh[a] for a in range(self.d)) * self.inv_L
        inv_A = 1 / (self.rho / dt - 0.5 * self.mu * self.L)
        for a in range(self.d):
            sh[a] = (sh[a] - self.G[a] * phi) * inv_A
        if self.library == "ducc0":
            return dfft.c2r(sh, axes=axes, lastsize=self.cells[-1], forward=False, inorm=2,
                            nthreads=self.workers, allow_overwriting_input=True)
        return sfft.irfftn(sh, s=self.cells, axes=axes, workers=self.workers)
