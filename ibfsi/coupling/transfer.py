"""Spreading and interpolation between Lagrangian points and the staggered grid.

Interpolation of the velocity to a point ``X`` (Peskin 2002, "The immersed boundary
method", Acta Numerica 11:479-517), component by component on the face lattice of that
component:

    U_a(X) = sum_{x in faces_a} u_a(x) delta_h(x - X) h_1 ... h_d,

and spreading of point forces ``F_q`` to a force density on the same faces:

    f_a(x) = sum_q F_{q,a} delta_h(x - X_q).

With these weights spreading ``S`` is exactly the adjoint of interpolation ``J``,
``<S F, u>_grid h^d = <F, J u>_points``, so the pair transfers energy without loss
(Peskin 2002); with a kernel of zero first moment spreading conserves total force
and torque.  ``delta_h`` is a tensor product of 1D kernels (``ibfsi.coupling.delta``).

Grid conventions are those of ``ibfsi.grid``: ``u_a[I]`` sits at ``x_a = I_a h_a``,
``x_b = (I_b + 1/2) h_b`` (b != a) on the periodic box ``[0, L)``; points may lie anywhere
(they are wrapped periodically).  Vector fields are handled as flat 1D views (in place).

Implementation.  Every loop over points is a Taichi parallel loop; one code path serves
d = 2 and 3 (static loops over the ``W^d`` support, the contiguous axis innermost).

* Sorting (CPU default): points are counting-sorted by *block* (>= 5 cells per axis) and
  copied into block order.  On random input this makes the grid accesses cache friendly
  (10^6 random points, 128^3 grid, 2 threads: interpolation 5x, atomic spreading 6x
  faster, sort included; see benchmarks/ib_transfer_micro.py); the sort is stable, hence
  deterministic.
* Spreading ``"colour"`` (CPU default): after the sort the 2^d colours of blocks (even /
  odd block index per axis) are processed one after the other, the blocks of a colour in
  parallel and the points of a block serially, with plain (non-atomic) adds.  Blocks of one
  colour are a whole block (>= 5 cells) apart and the support reaches 2 cells beyond a
  point's cell (3 if rounding puts the point into the next cell), so no two threads write
  one face.  No compare-and-swap loops, bit-identical results run to run, and 1.5-3x
  faster than sorted atomics on the CPU (more where points crowd, as in a solid).
* Spreading ``"sorted"``: the sort, then atomic adds; ``"atomic"``: atomic adds in the
  given point order (the usual GPU formulation, the default off the CPU).
"""

import os
from types import SimpleNamespace

import numpy as np

from .. import backend
from ..grid import Grid
from .delta import get_kernel
from .transfer_kernels import _INDEX_LIMIT, _MIN_BLOCK, _kernels

METHODS = ("auto", "atomic", "sorted", "colour")
# Stencil work (points * d * W^d) below which the CPU loops over points run serially, per
# operation; see Transfer(serial_below=...).  Measured on 2 cores (benchmarks/launch_costs.py,
# serial/parallel time): sort + interpolation 0.52 (2D, 3.2e4), 0.95 (2D, 3.2e5), 1.40 (2D,
# 9.6e5), 0.99 (3D, 1.9e6), 1.47 (3D, 5.8e6); sort + colour spreading 0.17 (2D, 3.2e4), 0.82
# (2D, 9.6e5), 0.52 (3D, 1.9e6), 0.69 (3D, 5.8e6).
SERIAL_BELOW = {"interpolate": 400_000, "spread": 5_000_000}

def _points_array(name: str, A, n, dim: int, real) -> np.ndarray:
    A = np.ascontiguousarray(A, dtype=real)
    if A.ndim != 2 or A.shape[1] != dim or (n is not None and A.shape[0] != n):
        want = f"({n if n is not None else 'n'}, {dim})"
        raise ValueError(f"transfer: {name} must have shape {want}, got {A.shape}")
    return A


def _output_array(name: str, A, shape, real) -> np.ndarray:
    if not isinstance(A, np.ndarray) or A.shape != tuple(shape):
        raise ValueError(f"transfer: {name} must be a NumPy array of shape {tuple(shape)}, "
                         f"got {getattr(A, 'shape', type(A))}")
    if A.dtype != real or not A.flags.c_contiguous or not A.flags.writeable:
        raise ValueError(f"transfer: {name} must be a writeable C-contiguous {np.dtype(real)} "
                         f"array (it is written in place)")
    return A


class Transfer:
    """Spreading and interpolation on a periodic staggered ``Grid`` with one delta kernel.

    Parameters
    ----------
    grid : Grid
    kernel : ``"ib4"`` (default), ``"ib3"`` or ``"bspline3"`` (``ibfsi.coupling.delta``)
    method : spreading algorithm, ``"auto"`` (``"colour"`` on the CPU when every axis has
        >= 10 cells, else ``"sorted"``; ``"atomic"`` on GPUs), ``"colour"``, ``"sorted"``
        or ``"atomic"``.
    sort_interp : sort the points by block before interpolating (``None``: on the CPU).
    block : target block width in cells for sorting/colouring (at least 5).  12 measured
        best on 2 CPU threads at 128^3 (8: 10-30 % slower spreading, 32: slower again);
        with many threads smaller blocks give more parallel work per colour.
    serial_below : on the CPU, the loops over points run on one thread when the points'
        stencil work ``n_points * d * W^d`` is below this (``None``: ``SERIAL_BELOW``, one
        threshold for interpolation and one for spreading).
        A parallel loop costs ~0.1-0.15 ms to dispatch to Taichi's CPU thread pool
        (``benchmarks/launch_costs.py`` measures the crossover), more than
        the work of a few thousand points; the serial loops do the same operations in the
        same order (bitwise the same results).
    """

    def __init__(self, grid: Grid, kernel: str = "ib4", method: str = "auto",
                 sort_interp: bool | None = None, block: int = 12,
                 serial_below: int | None = None):
        if method not in METHODS:
            raise ValueError(f"transfer.method: {method!r} is not one of {', '.join(METHODS)}")
        self.grid = grid
        self.kernel = get_kernel(kernel)
        self.dim = grid.dim
        if grid.dim * grid.n_cells > _INDEX_LIMIT:
            raise ValueError("transfer: grid too large for 32-bit face indices")
        self.block = max(int(block), _MIN_BLOCK)
        n = np.array(grid.cells)
        nb = np.maximum(2, 2 * (n // (2 * self.block)))  # even number of blocks per axis
        self.colourable = bool(np.all(n // nb >= _MIN_BLOCK))
        if not self.colourable:  # sorting only: any block count works
            nb = np.maximum(1, n // self.block)
        if method == "colour" and not self.colourable:
            raise ValueError(f"transfer.method: 'colour' needs >= {2 * _MIN_BLOCK} cells per "
                             f"axis, the grid has {grid.cells}")
        self.method = method
        self.sort_interp = sort_interp
        self._nb = tuple(int(v) for v in nb)
        self._nblocks = int(np.prod(nb))
        self._bstrides = tuple(int(np.prod(self._nb[b + 1:])) for b in range(self.dim))
        self._inv_h = tuple(1.0 / v for v in grid.h)
        self._n = tuple(grid.cells)
        self._strides = tuple(int(np.prod(grid.cells[b + 1:])) for b in range(self.dim))
        self._ntot = grid.n_cells
        self.serial_below = (dict(SERIAL_BELOW) if serial_below is None else
                             {op: int(serial_below) for op in SERIAL_BELOW})
        self._geom: dict = {}
        self._scratch: dict = {}

    # ------------------------------------------------------------------ helpers
    def _ns(self) -> SimpleNamespace:
        return _kernels(self.dim, self.kernel, backend.current().precision)

    def spread_method(self) -> str:
        """The spreading algorithm in use (``"auto"`` resolved for the active backend)."""
        if self.method != "auto":
            return self.method
        if backend.current().arch != "cpu":
            return "atomic"
        return "colour" if self.colourable else "sorted"

    def serial(self, n_points: int, op: str) -> bool:
        """Whether ``op`` ("interpolate" or "spread") of ``n_points`` points runs its loops
        serially (CPU, small stencil work)."""
        if backend.current().arch != "cpu":
            return False
        return n_points * self.dim * self.kernel.support ** self.dim < self.serial_below[op]

    def _geometry(self) -> tuple[np.ndarray, np.ndarray]:
        """The kernels' grid constants ``(gi, gr)`` (layout at ``geometry`` in ``_kernels``)
        for the active precision and thread count, built once."""
        cfg = backend.current()
        key = (cfg.precision, cfg.threads)
        if key not in self._geom:
            nworkers = 512 * (cfg.threads or os.cpu_count() or 1)
            nbhalf = tuple(v // 2 for v in self._nb)
            gi = np.array(self._n + self._strides + self._nb + nbhalf + self._bstrides
                          + (self._ntot, self._nblocks // 2 ** self.dim, nworkers), np.int32)
            gr = np.array(self._inv_h + (1.0 / self.grid.cell_volume,), cfg.real)
            self._geom[key] = (gi, gr)
        return self._geom[key]

    def sorts_interp(self) -> bool:
        """Whether interpolation sorts the points first (``sort_interp`` resolved)."""
        if self.sort_interp is not None:
            return bool(self.sort_interp)
        return backend.current().arch == "cpu"

    def _sort(self, X: np.ndarray, F: np.ndarray | None) -> dict:
        """Counting-sort the points by block; returns the scratch dict (start, perm, Xs, Fs)."""
        s = self._scratch_for(X)
        with_f = F is not None
        self._ns().sort_points(X, F if with_f else X, s["blk"], s["start"], s["cursor"],
                               s["perm"], s["Xs"], s["Fs"], *self._geometry(), with_f,
                               self.serial(X.shape[0], "spread"))
        self._sorted_at(X)
        return s

    def _scratch_for(self, X: np.ndarray) -> dict:
        """The sort's scratch arrays for ``X.shape[0]`` points (allocated on first use)."""
        s = self._scratch
        if s.get("n") != X.shape[0] or s["Xs"].dtype != X.dtype:
            npts = X.shape[0]
            s.clear()
            s.update(n=npts, blk=np.empty(npts, np.int32), perm=np.empty(npts, np.int32),
                     start=np.empty(self._nblocks + 1, np.int32),
                     cursor=np.empty(self._nblocks, np.int32),
                     counter=np.zeros(1, np.int32),
                     Xs=np.empty_like(X), Fs=np.empty_like(X), X_at=np.empty_like(X),
                     valid=False)
        return s

    def _sorted_at(self, X: np.ndarray):
        """Record that the scratch (perm, Xs, start) now holds the sort of the points ``X``."""
        s = self._scratch
        np.copyto(s["X_at"], X)
        s["valid"] = True

    def _is_sorted_at(self, X: np.ndarray) -> bool:
        """Whether the last sort was of exactly these positions (then its perm/Xs/start are
        reused: the sort is deterministic, so this changes no result).  The integrator
        interpolates at X^{n+1/2} right after spreading from it: one sort saved per step."""
        s = self._scratch
        return bool(s.get("valid")) and s["X_at"].shape == X.shape and np.array_equal(s["X_at"], X)

    # ------------------------------------------------------------------ API
    def interpolate(self, u: np.ndarray, X: np.ndarray,
                    out: np.ndarray | None = None) -> np.ndarray:
        """Velocity at points: ``out[q, a] = sum_{faces of a} u_a(x) delta_h(x - X_q) h^d``.

        ``u`` has the grid's vector shape ``(d, N_1..N_d)``, ``X`` shape ``(n, d)``; ``out``
        (``(n, d)``, written in place) is allocated if not given.  Returns ``out``.
        """
        real = backend.real_dtype()
        X = _points_array("X", X, None, self.dim, real)
        u = np.ascontiguousarray(u, dtype=real)
        if u.shape != self.grid.vector_shape:
            raise ValueError(f"transfer: u must have shape {self.grid.vector_shape}, got {u.shape}")
        if out is None:
            out = np.empty_like(X)
        _output_array("out", out, X.shape, real)
        if X.shape[0] == 0:
            return out
        ns = self._ns()
        args = (*self._geometry(), self.serial(X.shape[0], "interpolate"))
        if self.sorts_interp():
            s = self._scratch_for(X)
            if self._is_sorted_at(X):
                ns.interpolate_sorted(u.reshape(-1), s["Xs"], s["perm"], out, *args)
            else:  # sort + interpolation in one launch
                ns.sort_interpolate(u.reshape(-1), X, s["blk"], s["start"], s["cursor"],
                                    s["perm"], s["Xs"], out, *args)
                self._sorted_at(X)
        else:
            ns.interpolate(u.reshape(-1), X, out, *args)
        return out

    def spread(self, F: np.ndarray, X: np.ndarray, f: np.ndarray | None = None,
               accumulate: bool = False) -> np.ndarray:
        """Force density on the faces: ``f_a(x) (+)= sum_q F_{q,a} delta_h(x - X_q)``.

        ``F`` (point forces) and ``X`` have shape ``(n, d)``; ``f`` has the grid's vector
        shape, is written in place (allocated if not given) and zeroed first unless
        ``accumulate``.  Returns ``f``.
        """
        real = backend.real_dtype()
        X = _points_array("X", X, None, self.dim, real)
        F = _points_array("F", F, X.shape[0], self.dim, real)
        if f is None:
            f = np.zeros(self.grid.vector_shape, dtype=real)
        else:
            _output_array("f", f, self.grid.vector_shape, real)
            if not accumulate:
                f.fill(0.0)
        if X.shape[0] == 0:
            return f
        ns = self._ns()
        ff = f.reshape(-1)
        gi, gr = self._geometry()
        serial = self.serial(X.shape[0], "spread")
        method = self.spread_method()
        if method == "atomic":
            ns.spread_atomic(F, X, ff, gi, gr, serial)
        elif method == "sorted":
            s = self._sort(X, F)
            ns.spread_atomic(s["Fs"], s["Xs"], ff, gi, gr, serial)
        elif serial:  # colour: the sort and the 2^d colours on one thread, one launch
            s = self._scratch_for(X)
            ns.sort_spread_serial(F, X, s["blk"], s["start"], s["cursor"], s["perm"], s["Xs"],
                                  s["Fs"], ff, gi, gr)
            self._sorted_at(X)
        else:
            s = self._sort(X, F)
            for colour in range(2 ** self.dim):
                ns.spread_colour(s["Fs"], s["Xs"], ff, s["start"], s["counter"], gi, gr, colour)
        return f
