"""The AB2 right-hand side on a ghost-padded copy of the velocity (the fluid step's hot loop).

Each step the face velocities ``u`` (a NumPy array, shared with the FFT library) are copied
into a Taichi field with ``G = 2`` periodic ghost layers per side,

    U[a, I + G] = u[a, I mod N]    for  -G <= I_b < N_b + G,

and the right-hand side of the CN/AB2 step (navier_stokes.py),

    s_a = (rho/dt) u_a + mu/2 L u_a - rho (3/2 N_a(u) - 1/2 N_a^{n-1}) + f_a,   N^{n-1} <- N(u),

is evaluated from ``U`` by the same function as the wrap-indexed kernel
(``convection.momentum_terms_at``, with ``wrap = False``).  Why: with ghosts the stencil
needs no periodic index wrap, and a field's shape is a compile-time constant, so its
addresses fold to constant offsets; cells are swept in rows along the last (contiguous)
axis.  Measured at 128^3 f64 on 2 cores (stencil column of benchmarks/run.py, the copy
included): 96.9 ms with the wrap-indexed kernel on the NumPy arrays, 51.3 ms with this.
The results agree with ``operators.explicit_rhs`` to round-off
(tests/unit/test_padded_stencil.py).

One field per grid shape and precision, cached here and dropped when Taichi is reset.
"""

import math

import taichi as ti

from .. import backend
from .convection import momentum_terms_at

G = 2  # ghost layers: QUICK reaches two cells upwind
_ROW_TARGET = 4096  # outer (parallel) iterations wanted; Taichi runs <= 512 on one thread

_cache: dict = {}
backend.on_reset(_cache.clear)


def _chunks(cells) -> int:
    """Pieces the last axis is cut into so the parallel loop has ~_ROW_TARGET iterations."""
    rows = math.prod(cells[:-1])
    m = cells[-1]
    want = max(1, -(-_ROW_TARGET // rows))
    for c in range(want, m + 1):
        if m % c == 0:
            return c
    return m


class PaddedStencil:
    """Ghost-padded field ``U`` for one grid shape, with its two kernels (``fill``, ``rhs``)."""

    def __init__(self, cells: tuple):
        self.cells = cells = tuple(int(n) for n in cells)
        d = self.dim = len(cells)
        self.U = ti.field(float, shape=(d,) + tuple(n + 2 * G for n in cells))
        U = self.U
        head = cells[:-1]
        m = cells[-1]
        nch = _chunks(cells)
        clen = m // nch

        @ti.kernel
        def fill_rows(u: ti.types.ndarray()):
            """U[a, I + G] = u[a, I mod N], in rows along the last axis."""
            for P in ti.grouped(ti.ndrange(d, *[(-G, n + G) for n in head])):
                dst = ti.Vector([P[0]] + [P[q + 1] + G for q in ti.static(range(d - 1))] + [0], ti.i32)
                src = ti.Vector([P[0]] + [(P[q + 1] + head[q]) % head[q]
                                          for q in ti.static(range(d - 1))] + [0], ti.i32)
                for k in range(m):
                    dst[d] = k + G
                    src[d] = k
                    U[dst] = u[src]
                for k in ti.static(range(G)):
                    dst[d] = k
                    src[d] = m - G + k
                    U[dst] = u[src]
                    dst[d] = m + G + k
                    src[d] = k
                    U[dst] = u[src]

        @ti.kernel
        def rhs(n_old: ti.types.ndarray(), f: ti.types.ndarray(), s: ti.types.ndarray(),
                inv_h: ti.template(), rho: float, rho_over_dt: float, mu: float,
                c_new: float, c_old: float):
            ih = ti.Vector([inv_h[b] for b in ti.static(range(d))], dt=float)
            ih2 = ih * ih
            for R in ti.grouped(ti.ndrange(*head, nch)):
                for k in range(R[d - 1] * clen, (R[d - 1] + 1) * clen):
                    I = ti.Vector([R[q] for q in ti.static(range(d - 1))] + [k], ti.i32)
                    for a in ti.static(range(d)):
                        N, lap = momentum_terms_at(U, a, I + G, I, ih, ih2, d, False)
                        s[a, I] = (rho_over_dt * U[a, I + G] + 0.5 * mu * lap
                                   - rho * (c_new * N - c_old * n_old[a, I]) + f[a, I])
                        n_old[a, I] = N

        self.fill = fill_rows
        self.rhs = rhs


def padded_stencil(cells) -> PaddedStencil:
    """The (cached) padded stencil of a grid shape under the active precision."""
    key = (tuple(cells), backend.current().precision)
    if key not in _cache:
        _cache[key] = PaddedStencil(cells)
    return _cache[key]
