"""Body geometry container and small simplex-mesh helpers (pure NumPy).

A body is a P1 simplex mesh: ``points`` (n_nodes, d) float64 and ``cells``
(n_el, d+1) int — triangles in 2D, tetrahedra in 3D — every cell *positively
oriented*, i.e. ``det[x1 - x0, ..., xd - x0] > 0``.  Per-element data (fibre
direction, muscle mask, activation azimuth) travel with it in
:class:`BodyGeometry`.  The generators in :mod:`ibfsi.bodies.bell` and
:mod:`ibfsi.bodies.section` return one; nothing here depends on Taichi or on
the solver's own mesh class.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..solid.mesh import SimplexSizes, simplex_volumes  # simplex_volumes: re-exported for the generators


@dataclass
class BodyGeometry(SimplexSizes):
    """A meshed body in its reference configuration.

    Attributes
    ----------
    points : (n_nodes, d) float64
        Reference node positions [m].
    cells : (n_el, d+1) int64
        Triangles (d = 2) or tetrahedra (d = 3), all positively oriented.
    fibres : (n_el, d) float64
        Unit reference fibre direction ``f0`` of each element (the direction
        of the active stress ``P_a = T (F f0) (x) f0``).
    muscle : (n_el,) bool
        Elements that carry active tension.
    theta : (n_el,) float64
        Azimuth of each element centroid in the activation convention
        (``theta = atan2(y, x)`` about the bell axis, 0 on +x; for the 2D
        bell section 0 on the +x half and pi on the -x half).
    margin_nodes : dict
        ``{"index": (m,) node ids, "angle": (m,) their azimuths (ascending),
        "theta0": node id at azimuth 0, "thetapi": node id at azimuth pi}``
        — nodes to watch for wave arrival; each generator says which
        nodes these are.
    axis : (d,) float64 or None
        Unit bell axis pointing from the margin toward the apex (None for a
        body without one, e.g. the 2D ring, whose axis is out of plane).
    apex : int or None
        Node id of the exumbrellar apex (None if there is none).
    info : dict
        Derived numbers (counts, thicknesses, arc length, volume, parameters).
    arc_fraction : (n_el,) float64 or None
        2D bell section only: position along the arc, 0 at the +x margin,
        1 at the -x margin (used by the arc-wise activation wave).
    element_data : dict of (n_el,) arrays
        Further per-element data (e.g. ``sigma`` meridional arc fraction,
        ``xi`` through-thickness coordinate).
    """

    points: np.ndarray
    cells: np.ndarray
    fibres: np.ndarray
    muscle: np.ndarray
    theta: np.ndarray
    margin_nodes: dict
    axis: np.ndarray | None = None
    apex: int | None = None
    info: dict = field(default_factory=dict)
    arc_fraction: np.ndarray | None = None
    element_data: dict = field(default_factory=dict)

    def __post_init__(self):
        self.points = np.ascontiguousarray(self.points, dtype=np.float64)
        self.cells = np.ascontiguousarray(self.cells, dtype=np.int64)
        self.fibres = np.ascontiguousarray(self.fibres, dtype=np.float64)
        self.muscle = np.ascontiguousarray(self.muscle, dtype=bool)
        self.theta = np.ascontiguousarray(self.theta, dtype=np.float64)
        d = self.points.shape[1] if self.points.ndim == 2 else -1
        if d not in (2, 3):
            raise ValueError("BodyGeometry.points: expected shape (n_nodes, 2 or 3)")
        n_el = self.cells.shape[0]
        if self.cells.ndim != 2 or self.cells.shape[1] != d + 1:
            raise ValueError(f"BodyGeometry.cells: expected shape (n_el, {d + 1})")
        if self.cells.min() < 0 or self.cells.max() >= self.points.shape[0]:
            raise ValueError("BodyGeometry.cells: node index out of range")
        if self.fibres.shape != (n_el, d):
            raise ValueError(f"BodyGeometry.fibres: expected shape ({n_el}, {d})")
        for name in ("muscle", "theta"):
            if getattr(self, name).shape != (n_el,):
                raise ValueError(f"BodyGeometry.{name}: expected shape ({n_el},)")
        if self.axis is not None:
            self.axis = np.asarray(self.axis, dtype=np.float64)
            if self.axis.shape != (d,):
                raise ValueError(f"BodyGeometry.axis: expected shape ({d},)")
        if self.arc_fraction is not None:
            self.arc_fraction = np.asarray(self.arc_fraction, dtype=np.float64)
            if self.arc_fraction.shape != (n_el,):
                raise ValueError(f"BodyGeometry.arc_fraction: expected shape ({n_el},)")

    def volumes(self) -> np.ndarray:
        """Element measures (areas in 2D, volumes in 3D), signed."""
        return simplex_volumes(self.points, self.cells)

    def centroids(self) -> np.ndarray:
        return element_centroids(self.points, self.cells)

    def volume(self) -> float:
        return float(self.volumes().sum())


def orient_positive(points: np.ndarray, cells: np.ndarray, rel_tol: float = 1e-12) -> np.ndarray:
    """Copy of ``cells`` with the last two vertices swapped where the volume is negative.

    Raises ``ValueError`` if any simplex is degenerate (``|vol| <= rel_tol *
    max|vol|``): a generator bug, not something to paper over.
    """
    cells = np.array(cells, dtype=np.int64, copy=True)
    vol = simplex_volumes(points, cells)
    scale = np.abs(vol).max() if vol.size else 1.0
    if np.any(np.abs(vol) <= rel_tol * scale):
        raise ValueError(f"orient_positive: {int(np.sum(np.abs(vol) <= rel_tol * scale))} degenerate cells")
    neg = vol < 0
    cells[neg, -2], cells[neg, -1] = cells[neg, -1].copy(), cells[neg, -2].copy()
    return cells


def element_centroids(points: np.ndarray, cells: np.ndarray) -> np.ndarray:
    return points[cells].mean(axis=1)


def unique_edges(cells: np.ndarray) -> np.ndarray:
    """(n_edges, 2) sorted node pairs of all simplex edges, each once."""
    k = cells.shape[1]
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    e = np.concatenate([cells[:, [i, j]] for i, j in pairs], axis=0)
    e.sort(axis=1)
    n = int(e.max()) + 1 if e.size else 1
    key = np.unique(e[:, 0] * n + e[:, 1])        # 1D keys: much faster than unique(axis=0)
    return np.stack([key // n, key % n], axis=1)


def edge_lengths(points: np.ndarray, cells: np.ndarray) -> np.ndarray:
    e = unique_edges(cells)
    return np.linalg.norm(points[e[:, 1]] - points[e[:, 0]], axis=1)


def azimuth(xy: np.ndarray, center=(0.0, 0.0)) -> np.ndarray:
    """``atan2(y - cy, x - cx)`` in (-pi, pi] of points (use the first two columns)."""
    return np.arctan2(xy[:, 1] - center[1], xy[:, 0] - center[0])


def e_theta(theta: np.ndarray, dim: int) -> np.ndarray:
    """Circumferential unit vector ``(-sin theta, cos theta[, 0])`` about the z axis."""
    out = np.zeros((theta.shape[0], dim))
    out[:, 0] = -np.sin(theta)
    out[:, 1] = np.cos(theta)
    return out


def split_prisms(prisms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split triangular prisms into 3 tetrahedra each, conformingly.

    ``prisms`` is (n, 6): bottom triangle (v0, v1, v2) and top (v3, v4, v5)
    with ``v_i -- v_{i+3}`` the lateral edges.  Each quadrilateral face is cut
    along the diagonal through its smallest global node id (Dompierre et al.
    1999, "How to subdivide pyramids, prisms and hexahedra into tetrahedra"),
    so neighbouring prisms always agree on the shared face.  Returns
    ``(tets (3n, 4), owner (3n,))``: ``owner`` is the prism each tet came from.
    Orientation is *not* fixed here (use :func:`orient_positive`).
    """
    prisms = np.asarray(prisms, dtype=np.int64)
    # prism symmetries taking vertex p to position 0
    perms = np.array([
        [0, 1, 2, 3, 4, 5],
        [1, 2, 0, 4, 5, 3],
        [2, 0, 1, 5, 3, 4],
        [3, 5, 4, 0, 2, 1],
        [4, 3, 5, 1, 0, 2],
        [5, 4, 3, 2, 1, 0],
    ])
    p = np.argmin(prisms, axis=1)
    v = np.take_along_axis(prisms, perms[p], axis=1)
    diag15 = np.minimum(v[:, 1], v[:, 5]) < np.minimum(v[:, 2], v[:, 4])
    t_a = np.stack([v[:, [0, 1, 2, 5]], v[:, [0, 1, 5, 4]], v[:, [0, 4, 5, 3]]], axis=1)
    t_b = np.stack([v[:, [0, 1, 2, 4]], v[:, [0, 4, 2, 5]], v[:, [0, 4, 5, 3]]], axis=1)
    tets = np.where(diag15[:, None, None], t_a, t_b).reshape(-1, 4)
    owner = np.repeat(np.arange(prisms.shape[0]), 3)
    return tets, owner
