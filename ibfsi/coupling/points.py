"""Transfer points of a P1 simplex mesh: nodal, or element quadrature points.

If Lagrangian points are further apart than about h/2 the fluid leaks between them.
For a finite-element solid the force is therefore spread from (and the velocity
interpolated to) points placed inside the elements at a prescribed density, and mapped
to and from the nodes with the element shape functions (Griffith & Luo 2017, "Hybrid
finite difference/finite element immersed boundary method", Int. J. Numer. Meth.
Biomed. Engng. 33:e2888; in IBAMR the per-element quadrature order is chosen from
``IB_POINT_DENSITY``, default 2 points per grid cell).  The rule below is a simple
equal-weight rule in that spirit, not IBAMR's Gauss rules.

Quadrature rule of order ``k`` on an element with vertices ``x_0..x_d``: the points
with barycentric coordinates ``lambda_j = (i_j + 1/(d+1)) / k`` for every integer tuple
``i_0..i_d >= 0`` summing to ``k - 1`` (the centroids of the upright sub-simplices of the
k-fold regular refinement), all with weight ``w_q = V_e / n_k``.  ``k`` is chosen per
element so that ``(longest reference edge) / k <= h_min / point_density``.

For transfer point ``q`` in element ``e`` with nodes ``n_q0..n_qd``:

    x_q   = sum_i lambda_qi x_{n_qi}                                (positions)
    F_q   = sum_i alpha_qi F_{n_qi},  alpha_qi = lambda_qi w_q / m_{n_qi}   (point forces)
    U_n   = sum_{(q,i): n_qi = n} alpha_qi U(x_q)                   (nodal velocities)
    m_n   = sum_{(q,i): n_qi = n} lambda_qi w_q                     (lumped volume)

``F_n`` are nodal forces (force units), ``F_n / m_n`` a nodal force density that the
shape functions interpolate to ``x_q``; ``U_n`` is the lumped-mass L2 projection of the
interpolated velocity.  Since ``m_n`` is summed from the same points,
``sum_q F_q = sum_n F_n`` exactly and the map nodes -> grid is the exact adjoint of
grid -> nodes: ``<nodes_to_grid(F), u>_grid h^d = <F, grid_to_nodes(u)>_nodes``.

``mode="nodal"`` uses the nodes themselves (``alpha = 1``), i.e. plain spreading and
interpolation at the nodes; ``mode="auto"`` picks it when every reference edge is
already ``<= h_min / point_density``, otherwise ``"quadrature"``.
"""

import itertools
from types import SimpleNamespace

import numpy as np
from ..kernel_lib import ti

from ..solid.mesh import simplex_volumes

from .. import backend
from ..grid import Grid
from .names import TRANSFER_MODES
from .transfer import Transfer

MODES = TRANSFER_MODES   # ("auto", "nodal", "quadrature"), listed in coupling/names.py

_cache: dict = {}


def barycentric_points(k: int, dim: int) -> np.ndarray:
    """Barycentric coordinates ``(n_k, d+1)`` of the order-``k`` points of a d-simplex:
    ``lambda_j = (i_j + 1/(d+1)) / k`` over integer tuples ``i >= 0`` summing to ``k - 1``."""
    if k < 1:
        raise ValueError("barycentric_points: order k must be >= 1")
    slots = k - 1 + dim
    rows = []
    for bars in itertools.combinations(range(slots), dim):  # stars and bars
        edges = (-1,) + bars + (slots,)
        rows.append([edges[j + 1] - edges[j] - 1 for j in range(dim + 1)])
    i = np.array(rows, dtype=float)
    return (i + 1.0 / (dim + 1)) / k


def _max_edges(points: np.ndarray, cells: np.ndarray) -> np.ndarray:
    x = points[cells]
    pairs = list(itertools.combinations(range(cells.shape[1]), 2))
    return np.max([np.linalg.norm(x[:, i] - x[:, j], axis=-1) for i, j in pairs], axis=0)


def _kernels(dim: int, precision: str) -> SimpleNamespace:
    key = (dim, precision)
    if key in _cache:
        return _cache[key]
    real = ti.f64 if precision == "f64" else ti.f32
    nv = dim + 1

    @ti.kernel
    def to_points(xn: ti.types.ndarray(), Fn: ti.types.ndarray(), pn: ti.types.ndarray(),
                  plam: ti.types.ndarray(), palpha: ti.types.ndarray(), Xq: ti.types.ndarray(),
                  Fq: ti.types.ndarray(), with_f: ti.template()):
        """``X_q = sum_i lambda_qi x_{n_qi}``; if ``with_f``, ``F_q = sum_i alpha_qi F_{n_qi}``."""
        for q in range(pn.shape[0]):
            X = ti.Vector.zero(real, dim)
            F = ti.Vector.zero(real, dim)
            for i in ti.static(range(nv)):
                node = pn[q, i]
                for b in ti.static(range(dim)):
                    X[b] += plam[q, i] * xn[node, b]
                    if ti.static(with_f):
                        F[b] += palpha[q, i] * Fn[node, b]
            for b in ti.static(range(dim)):
                Xq[q, b] = X[b]
                if ti.static(with_f):
                    Fq[q, b] = F[b]

    @ti.kernel
    def gather(Uq: ti.types.ndarray(), ptr: ti.types.ndarray(), entries: ti.types.ndarray(),
               alpha: ti.types.ndarray(), Un: ti.types.ndarray()):
        """``U_n = sum_{(q,i): n_qi = n} alpha_qi U_q`` (CSR by node; no atomics)."""
        for node in range(Un.shape[0]):
            acc = ti.Vector.zero(real, dim)
            for e in range(ptr[node], ptr[node + 1]):
                flat = entries[e]
                q = flat // nv
                for b in ti.static(range(dim)):
                    acc[b] += alpha[flat] * Uq[q, b]
            for b in ti.static(range(dim)):
                Un[node, b] = acc[b]

    ns = SimpleNamespace(to_points=to_points, gather=gather)
    _cache[key] = ns
    return ns


def _checked_mesh(points, cells, volumes, dim: int):
    """(points float64 (n, d), cells int64 (n_el, d+1), positive volumes (n_el,)), checked."""
    points = np.asarray(points, dtype=np.float64)
    cells = np.asarray(cells, dtype=np.int64)
    if points.ndim != 2 or points.shape[1] != dim:
        raise ValueError(f"TransferPoints: points must have shape (n_nodes, {dim}), "
                         f"got {points.shape}")
    if cells.ndim != 2 or cells.shape[1] != dim + 1:
        raise ValueError(f"TransferPoints: cells must have shape (n_el, {dim + 1}), "
                         f"got {cells.shape}")
    n_nodes = points.shape[0]
    if cells.size and (cells.min() < 0 or cells.max() >= n_nodes):
        raise ValueError("TransferPoints: cells refer to nodes outside points")
    if volumes is None:
        volumes = np.abs(simplex_volumes(points, cells))
    volumes = np.asarray(volumes, dtype=np.float64)
    if volumes.shape != (cells.shape[0],) or np.any(volumes <= 0):
        raise ValueError("TransferPoints: volumes must be positive, one per cell")
    return points, cells, volumes


class TransferPoints:
    """Spreading from / interpolation to the nodes of a P1 simplex mesh via transfer points.

    Parameters
    ----------
    transfer : a ``Transfer`` (grid + delta kernel), or a ``Grid`` (then ``Transfer(grid, kernel)``)
    points : reference node positions ``(n_nodes, d)``
    cells : node indices of the simplices ``(n_el, d+1)``
    point_density : transfer points per grid cell (per ``h_min``) along each direction
    mode : ``"auto"``, ``"nodal"`` or ``"quadrature"`` (see the module docstring)
    volumes : reference element volumes ``(n_el,)``; computed from ``points`` if omitted
    kernel : delta kernel name when ``transfer`` is a ``Grid``
    """

    def __init__(self, transfer, points, cells, *, point_density: float = 2.0,
                 mode: str = "auto", volumes=None, kernel: str = "ib4"):
        if isinstance(transfer, Grid):
            transfer = Transfer(transfer, kernel)
        from .axisymmetric import AxisymmetricTransfer

        if isinstance(transfer, AxisymmetricTransfer) and mode == "quadrature":
            raise ValueError("TransferPoints.mode: the axisymmetric transfer couples at the nodes")
        if not isinstance(transfer, (Transfer, AxisymmetricTransfer)):
            raise TypeError("TransferPoints: transfer must be a Transfer or a Grid")
        if mode not in MODES:
            raise ValueError(f"TransferPoints.mode: {mode!r} is not one of {', '.join(MODES)}")
        if not point_density > 0:
            raise ValueError("TransferPoints.point_density: must be > 0")
        self.transfer = transfer
        self.dim = dim = transfer.dim
        points, cells, volumes = _checked_mesh(points, cells, volumes, dim)
        self.n_nodes = n_nodes = points.shape[0]
        self.point_density = float(point_density)
        self.spacing = min(transfer.grid.h) / self.point_density  # target point spacing
        edges = _max_edges(points, cells)
        if mode == "auto":
            mode = "nodal" if edges.max(initial=0.0) <= self.spacing else "quadrature"
        self.mode = mode
        self._cells = cells
        self._ref_edges = edges

        used = np.zeros(n_nodes, bool)
        used[cells.ravel()] = True
        if not used.all():
            raise ValueError(f"TransferPoints: {int((~used).sum())} node(s) belong to no cell")

        if mode == "nodal":
            self.orders = np.zeros(cells.shape[0], np.int64)
            self.n_points = n_nodes
            # lumped volumes of the P1 mesh, for reference (not used by the nodal transfer)
            self.node_volumes = np.bincount(cells.ravel(), np.repeat(volumes / (dim + 1), dim + 1),
                                            minlength=n_nodes)
            self._host = None
            return

        self._build_quadrature(cells, volumes, edges)
        self._typed: dict = {}
        self._scratch: dict = {}

    def _build_quadrature(self, cells, volumes, edges) -> None:
        """The quadrature points: order k per element (its longest edge / the target spacing,
        rounded up), each element's barycentric points of that order with equal weights, and the
        node-to-point weights alpha (P1 shape functions times the point weight over the lumped
        node volume) with the CSR map node -> points that spreading gathers through."""
        dim, n_nodes = self.dim, self.n_nodes
        k = np.maximum(1, np.ceil(edges / self.spacing * (1.0 - 1e-12))).astype(np.int64)
        self.orders = k
        pel, plam = [], []
        for kk in np.unique(k):
            els = np.nonzero(k == kk)[0]
            lam = barycentric_points(int(kk), dim)  # (n_k, d+1)
            pel.append(np.repeat(els, lam.shape[0]))
            plam.append(np.tile(lam, (els.size, 1)))
        pel = np.concatenate(pel)
        order = np.argsort(pel, kind="stable")  # element by element: spatially coherent
        pel, plam = pel[order], np.concatenate(plam)[order]
        pn = cells[pel]
        npts_el = np.bincount(pel, minlength=cells.shape[0])
        pw = volumes[pel] / npts_el[pel]
        m = np.bincount(pn.ravel(), (plam * pw[:, None]).ravel(), minlength=n_nodes)
        alpha = plam * pw[:, None] / m[pn]
        self.n_points = pn.shape[0]
        self.node_volumes = m
        self.point_weights = pw
        self.point_lambda = plam
        self.point_nodes = pn
        self.point_alpha = alpha
        flat_nodes = pn.ravel()
        entries = np.argsort(flat_nodes, kind="stable")
        ptr = np.zeros(n_nodes + 1, np.int64)
        ptr[1:] = np.cumsum(np.bincount(flat_nodes, minlength=n_nodes))
        if self.n_points * (dim + 1) > np.iinfo(np.int32).max:
            raise ValueError("TransferPoints: too many transfer points for 32-bit indices")
        self._host = dict(pn=pn.astype(np.int32), plam=plam, palpha=alpha,
                          ptr=ptr.astype(np.int32), entries=entries.astype(np.int32),
                          alpha_flat=alpha.ravel())

    # ------------------------------------------------------------------ helpers
    def _arrays(self, real) -> dict:
        key = np.dtype(real).name
        if key not in self._typed:
            h = self._host
            self._typed[key] = dict(pn=h["pn"], ptr=h["ptr"], entries=h["entries"],
                                    plam=np.ascontiguousarray(h["plam"], dtype=real),
                                    palpha=np.ascontiguousarray(h["palpha"], dtype=real),
                                    alpha_flat=np.ascontiguousarray(h["alpha_flat"], dtype=real))
        return self._typed[key]

    def _buf(self, name: str, real) -> np.ndarray:
        a = self._scratch.get(name)
        if a is None or a.dtype != real:
            a = self._scratch[name] = np.empty((self.n_points, self.dim), dtype=real)
        return a

    def _nodal(self, name: str, A, real) -> np.ndarray:
        A = np.ascontiguousarray(A, dtype=real)
        if A.shape != (self.n_nodes, self.dim):
            raise ValueError(f"TransferPoints: {name} must have shape "
                             f"({self.n_nodes}, {self.dim}), got {A.shape}")
        return A

    # ------------------------------------------------------------------ API
    def positions(self, x_nodes, out=None) -> np.ndarray:
        """Transfer-point positions ``x_q = sum_i lambda_qi x_{n_qi}``, shape (n_points, d)."""
        real = backend.real_dtype()
        x_nodes = self._nodal("x_nodes", x_nodes, real)
        if self.mode == "nodal":
            if out is None:
                return x_nodes.copy()
            out[...] = x_nodes
            return out
        if out is None:
            out = np.empty((self.n_points, self.dim), dtype=real)
        a = self._arrays(real)
        _kernels(self.dim, backend.current().precision).to_points(
            x_nodes, x_nodes, a["pn"], a["plam"], a["palpha"], out, out, False)
        return out

    def nodes_to_grid(self, F_nodes, x_nodes, f=None, accumulate: bool = False) -> np.ndarray:
        """Spread nodal forces ``F_nodes`` (n_nodes, d) of the mesh at ``x_nodes`` to a force
        density ``f`` on the grid (zeroed first unless ``accumulate``); returns ``f``."""
        real = backend.real_dtype()
        x_nodes = self._nodal("x_nodes", x_nodes, real)
        F_nodes = self._nodal("F_nodes", F_nodes, real)
        if self.mode == "nodal":
            return self.transfer.spread(F_nodes, x_nodes, f, accumulate)
        a = self._arrays(real)
        Xq, Fq = self._buf("Xq", real), self._buf("Fq", real)
        _kernels(self.dim, backend.current().precision).to_points(
            x_nodes, F_nodes, a["pn"], a["plam"], a["palpha"], Xq, Fq, True)
        return self.transfer.spread(Fq, Xq, f, accumulate)

    def grid_to_nodes(self, u, x_nodes, U_nodes=None) -> np.ndarray:
        """Nodal velocities ``U_n = sum alpha_qi u(x_q)`` (lumped L2 projection of the
        interpolated grid velocity ``u``) for the mesh at ``x_nodes``; returns ``U_nodes``."""
        real = backend.real_dtype()
        x_nodes = self._nodal("x_nodes", x_nodes, real)
        if U_nodes is None:
            U_nodes = np.empty((self.n_nodes, self.dim), dtype=real)
        elif (not isinstance(U_nodes, np.ndarray) or U_nodes.shape != (self.n_nodes, self.dim)
              or U_nodes.dtype != real or not U_nodes.flags.c_contiguous):
            raise ValueError(f"TransferPoints: U_nodes must be a C-contiguous {np.dtype(real)} "
                             f"array of shape ({self.n_nodes}, {self.dim})")
        if self.mode == "nodal":
            return self.transfer.interpolate(u, x_nodes, U_nodes)
        a = self._arrays(real)
        ns = _kernels(self.dim, backend.current().precision)
        Xq, Uq = self._buf("Xq", real), self._buf("Uq", real)
        ns.to_points(x_nodes, x_nodes, a["pn"], a["plam"], a["palpha"], Xq, Xq, False)
        self.transfer.interpolate(u, Xq, Uq)
        ns.gather(Uq, a["ptr"], a["entries"], a["alpha_flat"], U_nodes)
        return U_nodes

    def max_spacing(self, x_nodes=None) -> float:
        """Largest (longest element edge) / k over the elements, in the reference
        configuration or at ``x_nodes``: compare with ``h / 2`` to check for leaks."""
        pts = self._ref_edges if x_nodes is None else _max_edges(np.asarray(x_nodes, float),
                                                                 self._cells)
        k = np.maximum(self.orders, 1)
        return float(np.max(pts / k, initial=0.0))
