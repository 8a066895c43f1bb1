"""2D bodies: the vertical bell section through the axis, and the margin ring.

``bell_section`` — the cut of the 3D bell (:mod:`ibfsi.bodies.bell`, same
profile, margin cut, thickness taper and defaults) by the plane through the axis
containing the pacemaker: coordinates ``(x, y)`` with ``y`` the bell axis
(height above the margin plane) and the wall arc running from the margin at
``+x`` (azimuth 0) over the apex to the margin at ``-x`` (azimuth pi).  A
structured (arc x thickness) grid of quadrilaterals, each cut into two
triangles with the diagonal mirrored between the halves, so the mesh is
exactly mirror-symmetric under ``x -> -x``.  Fibres are the in-plane unit
tangent of the layer curve through each element centroid (pointing from the
+x toward the -x margin).  Muscle: the subumbrellar half of the wall within
``muscle_fraction`` of the apex-to-margin outer arc length from *each*
margin.  Plane strain is the solver's business, not the mesh's.

``ring`` — a horizontal slice through the margin: an annulus of mean radius
``r`` and radial thickness ``thickness`` (default the bell's margin
thickness, 0.10 r, our choice), fibres ``e_theta``, muscle the radially inner
``muscle_fraction`` of the wall (default all of it).
"""

from __future__ import annotations

from math import ceil, pi

import numpy as np

from ..solid.mesh import SolidMesh, orient_positive
from .bell import (resolve_profile, DEFAULT_RADIUS, MARGIN_THICKNESS_RATIO,
                   MUSCLE_FRACTION, _layers, _meridional_nodes)
from .geometry import BodyData, azimuth, e_theta


def _quads_to_tris(q: np.ndarray, rising: np.ndarray) -> np.ndarray:
    """Quads (a, b, c, d) = (i,l), (i+1,l), (i+1,l+1), (i,l+1) -> 2 triangles each,
    cut along a-c where ``rising`` else along b-d."""
    t_r = np.stack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]], axis=1)
    t_f = np.stack([q[:, [0, 1, 3]], q[:, [1, 2, 3]]], axis=1)
    return np.where(rising[:, None, None], t_r, t_f).reshape(-1, 3)


def _section_nodes(prof, sig, L: int, center):
    """The section's nodes, id = i * (L + 1) + l, arc index i = 0..2M from the +x margin
    (i = 0) over the apex (i = M) to the -x margin (i = 2M), layer l = 0 (outer) .. L:
    (points, node sigma and arc fraction u per arc index, i and l per node, the layers' xi)."""
    M = len(sig) - 1
    node_sig = np.concatenate([sig[::-1], sig[1:]])
    side = np.concatenate([np.ones(M), [0.0], -np.ones(M)])  # sign of x
    node_u = np.where(side >= 0, (1 - node_sig) / 2, (1 + node_sig) / 2)
    node_u[M] = 0.5
    xis = np.arange(L + 1) / L
    ii, ll = np.meshgrid(np.arange(2 * M + 1), np.arange(L + 1), indexing="ij")
    ii, ll = ii.ravel(), ll.ravel()
    p = prof.point(node_sig[ii], xis[ll])
    sgn = np.where(side[ii] < 0, -1.0, 1.0)
    points = np.stack([sgn * p[:, 0], p[:, 1]], axis=1)
    points[side[ii] == 0, 0] = 0.0
    return points + center, node_sig, node_u, ii, ll, xis


def _section_fibres(prof, el_sigma, el_xi, plus):
    """Unit fibres: the tangent of the layer curve xi = el_xi at sigma = el_sigma, oriented
    along +arc (+x half: x = rho, arc increases as sigma decreases; -x half: x = -rho)."""
    d = prof.d_dsigma(el_sigma, el_xi)                       # (d rho, d z) / d sigma
    fib = np.where(plus[:, None], np.stack([-d[:, 0], -d[:, 1]], axis=1),
                   np.stack([-d[:, 0], d[:, 1]], axis=1))
    return fib / np.linalg.norm(fib, axis=1, keepdims=True)


def bell_section(radius: float = DEFAULT_RADIUS, height: float | None = None,
                 apex_thickness: float | None = None, margin_thickness: float | None = None,
                 muscle_fraction: float = MUSCLE_FRACTION, h: float | None = None,
                 center=(0.0, 0.0), rim: str = "flat", margin_cut: float = 0.0) -> SolidMesh:
    """Triangle mesh of the bell's axial cross-section (defaults as :func:`bell_3d`;
    ``h`` defaults to R/32; ``margin_cut`` > 0: the deeper bell cut below the ellipse's centre,
    see :mod:`ibfsi.bodies.bell`).  ``center`` is the centre of the (outer) margin chord.

    The mesh's ``body_data`` (:class:`~ibfsi.bodies.geometry.BodyData`,
    ``kind = "bell_section"``), per element: ``theta`` = 0 on the +x half, pi on the -x half;
    ``arc_fraction`` = outer-arc position of the element (mean of its
    vertices), 0 at the +x margin, 1/2 at the apex, 1 at the -x margin;
    ``element_data["sigma"]`` (apex-to-margin fraction on its own half) and
    ``["xi"]`` (0 outer, 1 inner surface).  ``margin_nodes``: the
    mid-thickness nodes of the two margins (angles 0 and pi).  ``apex``: the
    outer apex node; ``axis = (0, 1)``; ``mirror``: the node map under
    ``x -> 2 c_x - x``; ``n_layers``.
    """
    prof, h = resolve_profile(radius, height, apex_thickness, margin_thickness, muscle_fraction,
                              h, 32, "bell_section", rim, margin_cut)
    center = np.asarray(center, dtype=float)

    L = _layers(prof.apex_thickness, h)
    sig = _meridional_nodes(prof, h, muscle_fraction, L)      # ascending, apex -> margin
    M = len(sig) - 1
    points, node_sig, node_u, ii, ll, xis = _section_nodes(prof, sig, L, center)

    qi, ql = np.meshgrid(np.arange(2 * M), np.arange(L), indexing="ij")
    qi, ql = qi.ravel(), ql.ravel()
    nid = lambda i, l: i * (L + 1) + l
    quads = np.stack([nid(qi, ql), nid(qi + 1, ql), nid(qi + 1, ql + 1), nid(qi, ql + 1)], axis=1)
    tris = _quads_to_tris(quads, rising=qi < M)               # mirrored diagonal on the -x half
    q_of_t = np.repeat(np.arange(quads.shape[0]), 2)
    tris = orient_positive(points, tris)

    # quad (i, i+1) spans sigma between node_sig[i] and node_sig[i+1]
    q_sig_in = np.minimum(node_sig[qi], node_sig[qi + 1])
    in_band = (q_sig_in >= 1.0 - muscle_fraction - 1e-12) & (muscle_fraction > 0)
    muscle = (in_band & (ql >= L // 2))[q_of_t]

    el_sigma = node_sig[ii][tris].mean(axis=1)
    el_xi = xis[ll][tris].mean(axis=1)
    arc = node_u[ii][tris].mean(axis=1)
    plus = (qi < M)[q_of_t]
    theta = np.where(plus, 0.0, pi)

    fib = _section_fibres(prof, el_sigma, el_xi, plus)

    i0, ipi = nid(0, L // 2), nid(2 * M, L // 2)
    margin = {"index": np.array([i0, ipi]), "angle": np.array([0.0, pi]),
              "theta0": int(i0), "thetapi": int(ipi)}
    data = BodyData(kind="bell_section", fibres=fib, muscle=muscle, theta=theta, margin_nodes=margin,
                    axis=np.array([0.0, 1.0]), apex=int(nid(M, 0)), arc_fraction=arc,
                    element_data={"sigma": el_sigma, "xi": el_xi},
                    mirror=nid(2 * M - ii, ll), n_layers=L)       # mirror: node map under x -> -x
    return SolidMesh(points, tris, body_data=data)


def ring(radius: float = DEFAULT_RADIUS, thickness: float | None = None, h: float | None = None,
         muscle_fraction: float = 1.0, center=(0.0, 0.0)) -> SolidMesh:
    """Triangle mesh of an annulus ``radius - thickness/2 <= |x - center| <= radius + thickness/2``.

    ``n_layers`` (even, >= 2) radial layers and ``n_az`` (multiple of 4)
    nodes per circle, spacing <= ``h`` (default R/32) both ways; quads cut
    with diagonals mirrored between quadrants so the mesh is symmetric under
    ``x -> -x`` and ``y -> -y``.  ``theta = atan2`` of each element centroid,
    ``fibres = e_theta``; muscle = elements whose centroid lies in the inner
    ``muscle_fraction`` of the wall (quantised to whole layers; default 1:
    every element).  ``margin_nodes``: the mid-radius circle, with angles.
    ``axis`` and ``apex`` are None (the bell axis is out of plane).  All these
    are the mesh's ``body_data`` (``kind = "ring"``).
    """
    R = float(radius)
    T = MARGIN_THICKNESS_RATIO * R if thickness is None else float(thickness)
    h = R / 32 if h is None else float(h)
    if h <= 0 or T <= 0 or T >= 2 * R:
        raise ValueError("ring: need h > 0 and 0 < thickness < 2 radius")
    if not 0.0 <= muscle_fraction <= 1.0:
        raise ValueError("ring: muscle_fraction must be in [0, 1]")
    center = np.asarray(center, dtype=float)
    L = max(2, 2 * ceil(T / (2 * h) - 1e-9))
    n_az = max(8, 4 * ceil(2 * pi * (R + T / 2) / (4 * h) - 1e-9))
    radii = R - T / 2 + T * np.arange(L + 1) / L
    alpha = 2 * pi * np.arange(n_az) / n_az
    jj, ll = np.meshgrid(np.arange(n_az), np.arange(L + 1), indexing="ij")
    jj, ll = jj.ravel(), ll.ravel()                         # node id = j * (L + 1) + l
    points = np.stack([radii[ll] * np.cos(alpha[jj]), radii[ll] * np.sin(alpha[jj])], axis=1) + center

    qj, ql = np.meshgrid(np.arange(n_az), np.arange(L), indexing="ij")
    qj, ql = qj.ravel(), ql.ravel()
    nid = lambda j, l: (j % n_az) * (L + 1) + l
    quads = np.stack([nid(qj, ql), nid(qj + 1, ql), nid(qj + 1, ql + 1), nid(qj, ql + 1)], axis=1)
    quadrant = (4 * qj) // n_az                              # 0..3, quads never straddle an axis
    tris = _quads_to_tris(quads, rising=(quadrant % 2) == 0)
    q_of_t = np.repeat(np.arange(quads.shape[0]), 2)
    tris = orient_positive(points, tris)

    cent = points[tris].mean(axis=1)
    theta = azimuth(cent, center)
    fibres = e_theta(theta, 2)
    muscle = (ql[q_of_t] + 0.5) / L <= muscle_fraction + 1e-12

    mid = nid(np.arange(n_az), L // 2)
    margin = {"index": mid, "angle": alpha.copy(), "theta0": int(mid[0]),
              "thetapi": int(mid[n_az // 2])}
    data = BodyData(kind="ring", fibres=fibres, muscle=muscle, theta=theta, margin_nodes=margin,
                    n_layers=L, element_data={"xi": (ql[q_of_t] + 0.5) / L})
    return SolidMesh(points, tris, body_data=data)
