"""The fluid step's explicit right-hand side on ghost-padded copies of the velocity (its hot loop).

Each step the face velocities ``u`` (a NumPy array, shared with the FFT library) are copied
into a Taichi field with ``G = 2`` periodic ghost layers per side,

    U[a, I + G] = u[a, I mod N]    for  -G <= I_b < N_b + G,

and the right-hand side of the CN/AB2 step (navier_stokes.py; Kim & Moin 1985),

    s_a = (rho/dt) u_a + mu/2 L u_a - rho (c_new N_a(u) - c_old N_a^{n-1}) + f_a,   N^{n-1} <- N(u),

is evaluated from ``U`` by ``convection.momentum_terms_at`` (QUICK convection, Leonard 1979,
and the (2d+1)-point Laplacian), the one implementation of that stencil.  The start-up step
also needs ``N`` of a second velocity (the midpoint ``u^{n+1/2}``): ``rhs_advected`` copies it
into a second ghost field ``V`` (allocated on first use) and takes ``N`` from ``V``, ``L u``
from ``U``.  Why ghosts: the stencil needs no periodic index wrap, and a field's shape is a
compile-time constant, so its addresses fold to constant offsets; cells are swept in rows
along the last (contiguous) axis (faster than a wrap-indexed kernel on the NumPy arrays;
the stencil column of benchmarks/run.py).

One stencil object per grid shape and precision, cached here and dropped when Taichi is reset.
"""

import math

from ..kernel_lib import ti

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
    """Ghost-padded field ``U`` for one grid shape, with its kernels.

    * ``fill(u)``: ``U <- `` ghost copy of ``u`` (d, N...).
    * ``rhs(n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old)``:
      ``s = rho_over_dt u + mu/2 L u - rho (c_new N(u) - c_old n_old) + f`` with ``u`` the
      field last filled, then ``n_old <- N(u)``.
    * ``rhs_advected(uc, n_old, f, s, ...)``: the same with ``N(uc)`` in place of ``N(u)``
      (``L u`` still from ``U``), ``n_old`` left unchanged (the start-up step).
    * ``fill_rhs(u, n_old, f, s, ...)``: ``fill(u)`` then ``rhs(...)`` in one kernel launch
      (what the fluid step calls).

    Launches: a Taichi kernel runs its top-level loops one after the other, each complete
    before the next starts (on the CPU and on GPUs), so the ghost fill and the stencil sweep,
    which reads the ghosts of its neighbours, can share one kernel: ``fill_rhs`` and
    ``rhs_advected`` are one launch each (the loop bodies are the same ``ti.func``s as in the
    separate kernels, so the results are bitwise those of ``fill`` + ``rhs``).
    """

    def __init__(self, cells: tuple):
        self.cells = cells = tuple(int(n) for n in cells)
        self.dim = len(cells)
        self._padded_shape = (self.dim,) + tuple(n + 2 * G for n in cells)
        self.U = ti.field(float, shape=self._padded_shape)
        self._fill_rows = self._fill_func()
        self._fill = self._fill_kernel()
        self._rhs = self._rhs_kernel(self.U, store=True)
        self._fill_and_rhs = self._rhs_kernel(self.U, store=True, fill=self.U)
        self._V = None  # ghost copy of the advecting velocity (start-up step only)
        self._rhs_advected = None

    def fill(self, u):
        """U <- ghost copy of u (d, N...)."""
        self._fill(u, self.U)

    def rhs(self, n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old):
        """s = rho_over_dt u + mu/2 L u - rho (c_new N(u) - c_old n_old) + f; n_old <- N(u)."""
        self._rhs(n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old)

    def fill_rhs(self, u, n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old):
        """``fill(u)`` then ``rhs(...)``, in one kernel launch."""
        self._fill_and_rhs(u, n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old)

    def rhs_advected(self, uc, n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old):
        """s = rho_over_dt u + mu/2 L u - rho (c_new N(uc) - c_old n_old) + f (``u`` the
        field last filled; ``n_old`` is only read)."""
        if self._V is None:
            self._V = ti.field(float, shape=self._padded_shape)
            self._rhs_advected = self._rhs_kernel(self._V, store=False, fill=self._V)
        self._rhs_advected(uc, n_old, f, s, inv_h, rho, rho_over_dt, mu, c_new, c_old)

    def _fill_kernel(self):
        fill_rows = self._fill_rows

        @ti.kernel
        def fill(u: ti.types.ndarray(), U: ti.template()):
            fill_rows(u, U)

        return fill

    def _fill_func(self):
        cells, d = self.cells, self.dim
        head = cells[:-1]
        m = cells[-1]

        @ti.func
        def fill_rows(u: ti.template(), U: ti.template()):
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

        return fill_rows

    def _rhs_kernel(self, Uc, store: bool, fill=None):
        """The right-hand-side kernel with N from ``Uc`` (``U`` itself: the fused stencil,
        one call per face) and L u from ``U``; ``store``: n_old <- N.  With ``fill`` (a ghost
        field), the kernel takes the velocity ``src`` as its first argument and first fills
        ``fill`` from it (``fill_rows``), then sweeps: one launch.

        The sweep is written out in the kernel body, not as a ``ti.func`` taking the scalars:
        that variant compiled to different floating-point code (s differed from the kernel
        below in the last bit), and the default path is kept bitwise."""
        cells, d, U = self.cells, self.dim, self.U
        head = cells[:-1]
        m = cells[-1]
        nch = _chunks(cells)
        clen = m // nch
        fused = Uc is U
        with_fill = fill is not None
        fill_rows = self._fill_rows
        Fill = fill if with_fill else U

        @ti.kernel
        def fill_rhs(src: ti.types.ndarray(), n_old: ti.types.ndarray(), f: ti.types.ndarray(),
                     s: ti.types.ndarray(), inv_h: ti.template(), rho: float,
                     rho_over_dt: float, mu: float, c_new: float, c_old: float):
            if ti.static(with_fill):
                fill_rows(src, Fill)  # complete before the sweep starts (top-level loops)
            ih = ti.Vector([inv_h[b] for b in ti.static(range(d))], dt=float)
            ih2 = ih * ih
            for R in ti.grouped(ti.ndrange(*head, nch)):
                for k in range(R[d - 1] * clen, (R[d - 1] + 1) * clen):
                    I = ti.Vector([R[q] for q in ti.static(range(d - 1))] + [k], ti.i32)
                    for a in ti.static(range(d)):
                        N = 0.0
                        lap = 0.0
                        if ti.static(fused):
                            N, lap = momentum_terms_at(U, a, I + G, ih, ih2, d)
                        else:  # (the compiler drops the unused half of each call)
                            N, _ = momentum_terms_at(Uc, a, I + G, ih, ih2, d)
                            _, lap = momentum_terms_at(U, a, I + G, ih, ih2, d)
                        s[a, I] = (rho_over_dt * U[a, I + G] + 0.5 * mu * lap
                                   - rho * (c_new * N - c_old * n_old[a, I]) + f[a, I])
                        if ti.static(store):
                            n_old[a, I] = N

        if with_fill:
            return fill_rhs

        def rhs(*args):  # no fill: ``src`` unused (the first array stands in for it)
            fill_rhs(args[0], *args)

        return rhs


def padded_stencil(cells) -> PaddedStencil:
    """The (cached) padded stencil of a grid shape under the active precision."""
    key = (tuple(cells), backend.current().precision)
    if key not in _cache:
        _cache[key] = PaddedStencil(cells)
    return _cache[key]
