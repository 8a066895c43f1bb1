"""Per-element data of a generated body, and small helpers of the body generators (NumPy).

A body is a :class:`ibfsi.solid.mesh.SolidMesh` — a P1 simplex mesh, ``points``
(n_nodes, d) and ``cells`` (n_el, d+1), triangles in 2D, tetrahedra in 3D, every
cell *positively oriented*, ``det[x1 - x0, ..., xd - x0] > 0``
(:func:`ibfsi.solid.mesh.orient_positive`) — whose ``body_data`` is a
:class:`BodyData`: fibre directions, muscle mask, activation azimuth and the
landmarks the probes watch.  The generators in :mod:`ibfsi.bodies.bell` and
:mod:`ibfsi.bodies.section` return such a mesh, :func:`ibfsi.bodies.simple_shapes.hoop_fibres`
makes the data of any mesh with circumferential fibres.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class BodyData:
    """What a body carries besides its mesh: per-element fibres, muscle and azimuth, and landmarks.

    Attributes
    ----------
    kind : str
        The generator: ``"bell_3d"``, ``"bell_section"``, ``"ring"``, or ``"hoop"`` (hoop
        fibres on a mesh of :mod:`ibfsi.solid.shapes` or a user file).
    fibres : (n_el, d) float64
        Unit reference fibre direction ``f0`` of each element (the direction
        of the active stress ``P_a = T (F f0) (x) f0``); ``e_theta`` on the
        bell, the ring and the hoop-fibred shapes.
    muscle : (n_el,) bool
        Elements that carry active tension.
    theta : (n_el,) float64
        Azimuth of each element centroid in the activation convention
        (``theta = atan2(y, x)`` about the bell axis, 0 on +x; for the 2D
        bell section 0 on the +x half and pi on the -x half).
    margin_nodes : dict or None
        ``{"index": (m,) node ids, "angle": (m,) their azimuths (ascending),
        "theta0": node id at azimuth 0, "thetapi": node id at azimuth pi}``
        — nodes to watch for wave arrival; each generator says which
        nodes these are (None: no margin).
    axis : (d,) float64 or None
        Unit bell axis pointing from the margin toward the apex (None for a
        body without one, e.g. the 2D ring, whose axis is out of plane).
    apex : int or None
        Node id of the exumbrellar apex (None if there is none).
    arc_fraction : (n_el,) float64 or None
        2D bell section only: position along the arc, 0 at the +x margin,
        1 at the -x margin (used by the arc-wise activation wave).
    element_data : dict of (n_el,) arrays
        Further per-element data (e.g. ``sigma`` meridional arc fraction,
        ``xi`` through-thickness coordinate).
    mirror : (n_nodes,) int or None
        2D bell section only: the node map of the mirror image ``x -> 2 c_x - x``
        (the section is exactly mirror-symmetric).
    n_layers : int or None
        Element layers through the wall (bell, section, ring).
    """

    kind: str
    fibres: np.ndarray
    muscle: np.ndarray
    theta: np.ndarray
    margin_nodes: dict | None = None
    axis: np.ndarray | None = None
    apex: int | None = None
    arc_fraction: np.ndarray | None = None
    element_data: dict = field(default_factory=dict)
    mirror: np.ndarray | None = None
    n_layers: int | None = None

    def __post_init__(self):
        self.fibres = np.ascontiguousarray(self.fibres, dtype=np.float64)
        self.muscle = np.ascontiguousarray(self.muscle, dtype=bool)
        self.theta = np.ascontiguousarray(self.theta, dtype=np.float64)
        if self.axis is not None:
            self.axis = np.asarray(self.axis, dtype=np.float64)
        if self.arc_fraction is not None:
            self.arc_fraction = np.asarray(self.arc_fraction, dtype=np.float64)
        if self.mirror is not None:
            self.mirror = np.asarray(self.mirror, dtype=np.int64)

    def check(self, mesh) -> None:
        """Raise ``ValueError`` unless the arrays fit ``mesh`` (a :class:`~ibfsi.solid.mesh.SolidMesh`;
        called when the data is attached to it)."""
        n_el, d, n = mesh.n_elements, mesh.dim, mesh.n_nodes
        if self.fibres.shape != (n_el, d):
            raise ValueError(f"BodyData.fibres: expected shape ({n_el}, {d}), got {self.fibres.shape}")
        per_element = {"muscle": self.muscle, "theta": self.theta, "arc_fraction": self.arc_fraction,
                       **{f"element_data[{k!r}]": v for k, v in self.element_data.items()}}
        for name, v in per_element.items():
            if v is not None and np.shape(v) != (n_el,):
                raise ValueError(f"BodyData.{name}: expected shape ({n_el},), got {np.shape(v)}")
        if self.axis is not None and self.axis.shape != (d,):
            raise ValueError(f"BodyData.axis: expected shape ({d},), got {self.axis.shape}")
        if self.mirror is not None and self.mirror.shape != (n,):
            raise ValueError(f"BodyData.mirror: expected shape ({n},), got {self.mirror.shape}")
        nodes = [np.atleast_1d(self.apex)] if self.apex is not None else []
        nodes += [np.atleast_1d(v) for k, v in (self.margin_nodes or {}).items() if k != "angle"]
        if self.mirror is not None:
            nodes.append(self.mirror)
        if any(v.size and (v.min() < 0 or v.max() >= n) for v in nodes):
            raise ValueError(f"BodyData: node index (apex, margin_nodes or mirror) outside [0, {n})")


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
    Orientation is *not* fixed here (use :func:`ibfsi.solid.mesh.orient_positive`).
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
