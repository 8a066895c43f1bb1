"""Spreading and interpolation between Lagrangian points and the staggered grid.

Interpolation of the velocity to a point ``X`` (Peskin 2002, Acta Numerica 11, eq. 4.5),
component by component on the face lattice of that component:

    U_a(X) = sum_{x in faces_a} u_a(x) delta_h(x - X) h_1 ... h_d,

and spreading of point forces ``F_q`` to a force density on the same faces (eq. 4.4):

    f_a(x) = sum_q F_{q,a} delta_h(x - X_q).

With these weights spreading ``S`` is exactly the adjoint of interpolation ``J``:
``<S F, u>_grid h^d = <F, J u>_points`` (Peskin 2002, sec. 4), so the pair conserves
energy; with a kernel of zero first moment spreading conserves total force and torque.

Grid conventions are those of ``ibfsi.grid``: ``u_a[I]`` sits at ``x_a = I_a h_a``,
``x_b = (I_b + 1/2) h_b`` (b != a) on the periodic box ``[0, L)``; points may lie anywhere
(they are wrapped periodically).

Implementation (all loops over points are Taichi parallel loops; the kernels are written
once for d = 2 and 3 with static loops over the ``W^d`` support):

* interpolation: a parallel loop over points, a gather per point; no atomics.
* spreading, ``method="atomic"``: a parallel loop over points with atomic adds (the usual
  GPU formulation).
* spreading, ``method="colour"`` (CPU default): points are counting-sorted into blocks of
  >= 5 cells per axis (an even number of blocks per axis); the 2^d colours of blocks are
  processed one after the other, the blocks of one colour in parallel and the points of a
  block serially, with plain (non-atomic) adds -- blocks of one colour are at least one
  block apart, wider than the kernel support, so no two threads write the same face.
  This is both faster on the CPU (no compare-and-swap loops, better cache reuse) and
  deterministic (bit-identical results run to run).
"""


import itertools
from types import SimpleNamespace

import numpy as np
import taichi as ti

from .. import backend
from ..grid import Grid
from .delta import DeltaKernel, get_kernel

METHODS = ("auto", "atomic", "colour")
_MIN_BLOCK = 5  # cells; the support reaches 2 cells either side of a point's cell (+1 rounding)
_INDEX_LIMIT = 2**31 - 1

_cache: dict = {}


def _kernels(dim: int, kern: DeltaKernel, precision: str) -> SimpleNamespace:
    """Taichi kernels for one (dimension, delta kernel, precision), built once and cached."""
    key = (dim, kern.name, precision)
    if key in _cache:
        return _cache[key]
    real = ti.f64 if precision == "f64" else ti.f32
    W = kern.support
    phi = kern.phi_ti
    vreal = ti.types.vector(dim, real)
    vint = ti.types.vector(dim, ti.i32)
    # static stencil: all axes but the last in an outer unrolled loop (W^(d-1) <= 16 entries),
    # the last (contiguous) axis in an inner unrolled loop of W.
    outer = tuple(itertools.product(range(W), repeat=dim - 1))
    last = dim - 1

    @ti.func
    def axis_weights(s, n, stride):
        """Weights phi(j - s) and flat offsets j*stride of the W lattice nodes near s."""
        s = s - n * ti.floor(s / n)  # periodic wrap to [0, n)
        fl = ti.floor(s - 0.5 * W)
        base = ti.cast(fl, ti.i32) + 1
        r0 = fl + 1.0 - s
        w = ti.Vector([phi(r0 + k) for k in ti.static(range(W))], dt=real)
        o = ti.Vector([0] * W, dt=ti.i32)
        for k in ti.static(range(W)):
            j = base + k
            if j < 0:
                j += n
            elif j >= n:
                j -= n
            o[k] = j * stride
        return w, o

    @ti.func
    def point_weights(x, inv_h, n, strides):
        """Per axis, weights/offsets on the integer lattice (face of that axis) and on
        the half-shifted lattice (cell centres along that axis)."""
        w0 = ti.Matrix.zero(real, dim, W)
        w1 = ti.Matrix.zero(real, dim, W)
        o0 = ti.Matrix.zero(ti.i32, dim, W)
        o1 = ti.Matrix.zero(ti.i32, dim, W)
        for b in ti.static(range(dim)):
            s = x[b] * inv_h[b]
            wa, oa = axis_weights(s, n[b], strides[b])
            wb, ob = axis_weights(s - 0.5, n[b], strides[b])
            for k in ti.static(range(W)):
                w0[b, k] = wa[k]
                o0[b, k] = oa[k]
                w1[b, k] = wb[k]
                o1[b, k] = ob[k]
        return w0, o0, w1, o1

    @ti.func
    def interp_point(u: ti.template(), x, inv_h, n, strides, ntot):
        w0, o0, w1, o1 = point_weights(x, inv_h, n, strides)
        U = ti.Vector.zero(real, dim)
        for a in ti.static(range(dim)):
            acc = ti.cast(0.0, real)
            for K in ti.static(outer):
                wo = ti.cast(1.0, real)
                lo = a * ntot
                for b in ti.static(range(dim - 1)):
                    if ti.static(b == a):
                        wo *= w0[b, K[b]]
                        lo += o0[b, K[b]]
                    else:
                        wo *= w1[b, K[b]]
                        lo += o1[b, K[b]]
                for k in ti.static(range(W)):
                    if ti.static(last == a):
                        acc += wo * w0[last, k] * u[lo + o0[last, k]]
                    else:
                        acc += wo * w1[last, k] * u[lo + o1[last, k]]
            U[a] = acc
        return U

    @ti.func
    def spread_point(f: ti.template(), x, F, inv_h, n, strides, ntot, atomic: ti.template()):
        w0, o0, w1, o1 = point_weights(x, inv_h, n, strides)
        for a in ti.static(range(dim)):
            for K in ti.static(outer):
                wo = F[a]
                lo = a * ntot
                for b in ti.static(range(dim - 1)):
                    if ti.static(b == a):
                        wo *= w0[b, K[b]]
                        lo += o0[b, K[b]]
                    else:
                        wo *= w1[b, K[b]]
                        lo += o1[b, K[b]]
                for k in ti.static(range(W)):
                    v = wo * w1[last, k]
                    idx = lo + o1[last, k]
                    if ti.static(last == a):
                        v = wo * w0[last, k]
                        idx = lo + o0[last, k]
                    if ti.static(atomic):
                        ti.atomic_add(f[idx], v)
                    else:
                        f[idx] = f[idx] + v

    @ti.func
    def load(X: ti.template(), q):
        return ti.Vector([X[q, b] for b in ti.static(range(dim))], dt=real)

    @ti.kernel
    def interpolate(u: ti.types.ndarray(), X: ti.types.ndarray(), out: ti.types.ndarray(),
                    inv_h: vreal, n: vint, strides: vint, ntot: ti.i32):
        for q in range(X.shape[0]):
            U = interp_point(u, load(X, q), inv_h, n, strides, ntot)
            for a in ti.static(range(dim)):
                out[q, a] = U[a]

    @ti.kernel
    def spread_atomic(F: ti.types.ndarray(), X: ti.types.ndarray(), f: ti.types.ndarray(),
                      inv_h: vreal, n: vint, strides: vint, ntot: ti.i32, inv_vol: real):
        for q in range(X.shape[0]):
            spread_point(f, load(X, q), load(F, q) * inv_vol, inv_h, n, strides, ntot, True)

    @ti.kernel
    def sort_blocks(X: ti.types.ndarray(), blk: ti.types.ndarray(), start: ti.types.ndarray(),
                    cursor: ti.types.ndarray(), perm: ti.types.ndarray(),
                    inv_h: vreal, n: vint, nb: vint, bstrides: vint):
        """Counting sort of the points by block (stable, hence deterministic)."""
        nblocks = start.shape[0] - 1
        for i in range(nblocks + 1):
            start[i] = 0
        for q in range(X.shape[0]):
            bl = 0
            for b in ti.static(range(dim)):
                s = X[q, b] * inv_h[b]
                s = s - n[b] * ti.floor(s / n[b])
                c = ti.min(ti.max(ti.cast(ti.floor(s), ti.i32), 0), n[b] - 1)
                bl += (c * nb[b] // n[b]) * bstrides[b]
            blk[q] = bl
            ti.atomic_add(start[bl + 1], 1)
        ti.loop_config(serialize=True)
        for i in range(nblocks):
            start[i + 1] += start[i]
        for i in range(nblocks):
            cursor[i] = start[i]
        ti.loop_config(serialize=True)
        for q in range(X.shape[0]):
            bl = blk[q]
            perm[cursor[bl]] = q
            cursor[bl] += 1

    @ti.kernel
    def spread_colour(F: ti.types.ndarray(), X: ti.types.ndarray(), f: ti.types.ndarray(),
                      perm: ti.types.ndarray(), start: ti.types.ndarray(),
                      inv_h: vreal, n: vint, strides: vint, ntot: ti.i32, inv_vol: real,
                      nbhalf: vint, bstrides: vint, nhalf: ti.i32, colour: ti.i32):
        """One colour: its blocks in parallel, the points of a block serially."""
        for jb in range(nhalf):
            rem = jb
            bl = 0
            for b in ti.static(range(dim)):
                m = rem % nbhalf[b]
                rem = rem // nbhalf[b]
                bl += (2 * m + ((colour >> b) & 1)) * bstrides[b]
            for i in range(start[bl], start[bl + 1]):
                q = perm[i]
                spread_point(f, load(X, q), load(F, q) * inv_vol, inv_h, n, strides, ntot, False)

    ns = SimpleNamespace(interpolate=interpolate, spread_atomic=spread_atomic,
                         sort_blocks=sort_blocks, spread_colour=spread_colour,
                         interp_point=interp_point, spread_point=spread_point, load=load,
                         real=real, vreal=vreal, vint=vint)
    _cache[key] = ns
    return ns


def _points_array(name: str, A, n: int | None, dim: int, real) -> np.ndarray:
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
    """Spreading / interpolation on a periodic staggered ``Grid`` with a delta kernel.

    ``method`` selects the spreading algorithm: ``"atomic"``, ``"colour"`` or ``"auto"``
    (colour on the CPU when every axis has at least 10 cells, atomic otherwise).
    ``block`` is the target block width in cells of the colour method.
    """

    def __init__(self, grid: Grid, kernel: str = "ib4", method: str = "auto", block: int = 8):
        if method not in METHODS:
            raise ValueError(f"transfer.method: {method!r} is not one of {', '.join(METHODS)}")
        self.grid = grid
        self.kernel = get_kernel(kernel)
        self.dim = grid.dim
        if grid.dim * grid.n_cells > _INDEX_LIMIT:
            raise ValueError("transfer: grid too large for 32-bit face indices")
        self.block = max(int(block), _MIN_BLOCK)
        n = np.array(grid.cells)
        nb = np.maximum(2, 2 * (n // (2 * self.block)))
        self._colourable = bool(np.all(n // nb >= _MIN_BLOCK))
        self._nb = tuple(int(v) for v in nb)
        if method == "colour" and not self._colourable:
            raise ValueError(f"transfer.method: 'colour' needs >= {2 * _MIN_BLOCK} cells per "
                             f"axis, grid has {grid.cells}")
        self.method = method
        self._inv_h = tuple(1.0 / v for v in grid.h)
        self._n = tuple(grid.cells)
        self._strides = tuple(int(np.prod(grid.cells[b + 1:])) for b in range(self.dim))
        self._ntot = grid.n_cells
        self._bstrides = tuple(int(np.prod(self._nb[b + 1:])) for b in range(self.dim))
        self._nblocks = int(np.prod(self._nb))
        self._scratch: dict = {}

    # ------------------------------------------------------------------ helpers
    def _ns(self) -> SimpleNamespace:
        return _kernels(self.dim, self.kernel, backend.current().precision)

    def spread_method(self) -> str:
        """The spreading algorithm actually used (resolves ``"auto"``)."""
        if self.method != "auto":
            return self.method
        return "colour" if (backend.current().arch == "cpu" and self._colourable) else "atomic"

    def _sort_scratch(self, npts: int):
        s = self._scratch
        if s.get("n") != npts:
            s.update(n=npts, blk=np.empty(npts, np.int32), perm=np.empty(npts, np.int32),
                     start=np.empty(self._nblocks + 1, np.int32),
                     cursor=np.empty(self._nblocks, np.int32))
        return s

    # ------------------------------------------------------------------ API
    def interpolate(self, u: np.ndarray, X: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """``out[q, a] = sum_faces u_a(x) delta_h(x - X_q) h^d`` for points ``X`` of shape (n, d)."""
        real = backend.real_dtype()
        X = _points_array("X", X, None, self.dim, real)
        u = np.ascontiguousarray(u, dtype=real)
        if u.shape != self.grid.vector_shape:
            raise ValueError(f"transfer: u must have shape {self.grid.vector_shape}, got {u.shape}")
        if out is None:
            out = np.empty_like(X)
        _output_array("out", out, X.shape, real)
        if X.shape[0]:
            self._ns().interpolate(u.reshape(-1), X, out, self._inv_h, self._n, self._strides,
                                   self._ntot)
        return out

    def spread(self, F: np.ndarray, X: np.ndarray, f: np.ndarray | None = None,
               accumulate: bool = False) -> np.ndarray:
        """``f_a(x) (+)= sum_q F_{q,a} delta_h(x - X_q)`` on the faces of component ``a``.

        ``F`` and ``X`` have shape (n, d); ``f`` has the grid's vector shape (d, N_1..N_d) and
        is zeroed first unless ``accumulate``.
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
        inv_vol = 1.0 / self.grid.cell_volume
        if self.spread_method() == "atomic":
            ns.spread_atomic(F, X, ff, self._inv_h, self._n, self._strides, self._ntot, inv_vol)
        else:
            s = self._sort_scratch(X.shape[0])
            ns.sort_blocks(X, s["blk"], s["start"], s["cursor"], s["perm"], self._inv_h, self._n,
                           self._nb, self._bstrides)
            nbhalf = tuple(v // 2 for v in self._nb)
            nhalf = self._nblocks // 2 ** self.dim
            for colour in range(2 ** self.dim):
                ns.spread_colour(F, X, ff, s["perm"], s["start"], self._inv_h, self._n,
                                 self._strides, self._ntot, inv_vol, nbhalf, self._bstrides,
                                 nhalf, colour)
        return f
