"""Mesh generators for simple solids; each returns a positively oriented :class:`SolidMesh`.

``h`` is the target node spacing (nearest-neighbour distance <= h).

2D
  * ``disk``, ``ellipse``: concentric (elliptic) rings with about one node per ``h`` of arc
    and ring spacing ``sqrt(3)/2 h`` (nearly equilateral triangles), Delaunay triangulated.
  * ``annulus``: structured (radial x angular), the same node count on every ring, alternate
    rings shifted by half an angular step (no preferred diagonal).
3D
  * ``ball``, ``ellipsoid``, ``spherical_shell``: a "cubed sphere".  The integer lattice
    ``q in [-n, n]^3`` is mapped shell by shell (``s = |q|_inf``) onto spheres of radius
    ``r(s)``; the direction is the equiangular gnomonic map ``w = tan(pi q / (4 s))``,
    ``x = r(s) w / |w|`` (Ronchi, Iacono & Paolucci 1996, J. Comput. Phys. 124), which keeps
    the tangential spacing uniform within about 10% on every shell.  Each lattice hexahedron
    is cut into the 6 Kuhn (Freudenthal) tetrahedra around its diagonal pointing away from the
    centre, mirrored octant by octant, so the mesh is conforming and reflection-symmetric.

Boundary nodes lie on the exact surface, so the mesh volume is slightly below the analytic
one (inscribed polygon/polyhedron): about 1% at radius/h = 5, decreasing as h^2
(0.25% at radius/h = 10).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.spatial import Delaunay

from .mesh import SolidMesh

_RING_SPACING = math.sqrt(3.0) / 2.0  # ring spacing / arc spacing of an equilateral lattice


def _check_h(h, *lengths):
    if not h > 0:
        raise ValueError(f"mesh spacing h must be positive, got {h}")
    if min(lengths) <= 0:
        raise ValueError(f"radii / semi-axes must be positive, got {lengths}")


def _center(center, d):
    c = np.zeros(d) if center is None else np.asarray(center, dtype=np.float64)
    if c.shape != (d,):
        raise ValueError(f"center must have {d} coordinates, got {c.shape}")
    return c


def _count(length, h, minimum=1):
    return max(minimum, math.ceil(length / h - 1e-9))


# -- 2D ------------------------------------------------------------------------------------
def _points_on_ellipse(a, b, h, phase):
    """About ``perimeter / h`` points equally spaced in arc length on an ellipse."""
    t = np.linspace(0.0, 2.0 * np.pi, 4097)
    xy = np.stack([a * np.cos(t), b * np.sin(t)], axis=1)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    n = _count(s[-1], h, minimum=6)
    ti = np.interp((np.arange(n) + phase) * s[-1] / n, s, t)
    return np.stack([a * np.cos(ti), b * np.sin(ti)], axis=1)


def _elliptic_rings(a, b, h):
    n_rings = _count(max(a, b), _RING_SPACING * h)
    rings = [np.zeros((1, 2))]
    for k in range(1, n_rings + 1):
        s = k / n_rings
        rings.append(_points_on_ellipse(s * a, s * b, h, phase=0.5 * (k % 2)))
    points = np.concatenate(rings)
    return points, Delaunay(points).simplices


def ellipse(semi_axes, center=None, h=0.1) -> SolidMesh:
    """Filled ellipse ``(x/a)^2 + (y/b)^2 <= 1``; ``h`` applies along the major axis."""
    a, b = (float(v) for v in semi_axes)
    _check_h(h, a, b)
    points, cells = _elliptic_rings(a, b, h)
    return SolidMesh(points + _center(center, 2), cells)


def half_disk(radius, z_center=0.0, h=0.1) -> SolidMesh:
    """The meridian of a ball for the axisymmetric geometry: the half disk ``r >= 0``,
    ``r^2 + (z - z_c)^2 <= R^2`` in (r, z), on rings ``rho_k = k R / n`` (``n = ceil(R / (0.9 h))``)
    of ``ceil(pi rho_k / h)`` equal arcs from the south to the north pole, both poles on the
    axis (r = 0 exactly), Delaunay-triangulated (the half disk is convex)."""
    R = float(radius)
    _check_h(h, R)
    n = _count(R, _RING_SPACING * h)
    pts = [np.zeros((1, 2))]
    for k in range(1, n + 1):
        rho = k * R / n
        m = _count(math.pi * rho, h, minimum=2)
        phi = np.linspace(-0.5 * math.pi, 0.5 * math.pi, m + 1)
        ring = np.stack([rho * np.cos(phi), rho * np.sin(phi)], axis=1)
        ring[0, 0] = ring[-1, 0] = 0.0
        pts.append(ring)
    points = np.concatenate(pts)
    points[:, 0] = np.maximum(points[:, 0], 0.0)
    cells = Delaunay(points).simplices
    A = np.abs(np.cross(points[cells[:, 1]] - points[cells[:, 0]], points[cells[:, 2]] - points[cells[:, 0]]))
    cells = cells[A > 1e-12 * R * R]                    # slivers along the axis, if any
    return SolidMesh(points + np.array([0.0, float(z_center)]), cells)


def disk(radius, center=None, h=0.1) -> SolidMesh:
    """Filled disk of the given radius."""
    return ellipse((radius, radius), center, h)


def annulus(inner_radius, outer_radius, center=None, h=0.1) -> SolidMesh:
    """Thick ring ``r_i <= |x| <= r_o``, structured in (radius, angle).

    ``ceil(2 pi r_o / h)`` nodes on every ring and ``ceil((r_o - r_i) / (sqrt(3)/2 h))``
    layers; odd rings are rotated by half an angular step.
    """
    ri, ro = float(inner_radius), float(outer_radius)
    _check_h(h, ri, ro)
    if ri >= ro:
        raise ValueError(f"annulus: inner radius {ri} must be below outer radius {ro}")
    n_layers = _count(ro - ri, _RING_SPACING * h)
    n = _count(2.0 * np.pi * ro, h, minimum=6)
    j = np.arange(n_layers + 1)[:, None]
    i = np.arange(n)[None, :]
    theta = 2.0 * np.pi * (i + 0.5 * (j % 2)) / n
    r = np.linspace(ri, ro, n_layers + 1)[:, None]
    points = np.stack([(r * np.cos(theta)).ravel(), (r * np.sin(theta)).ravel()], axis=1)

    def node(layer, k):
        return layer * n + k % n

    cells = []
    k = np.arange(n)
    for layer in range(n_layers):
        lo, hi = layer, layer + 1
        if layer % 2 == 0:  # node k of the outer ring sits between inner nodes k and k+1
            cells += [np.stack([node(lo, k), node(lo, k + 1), node(hi, k)], axis=1),
                      np.stack([node(hi, k), node(lo, k + 1), node(hi, k + 1)], axis=1)]
        else:  # outer node k+1 sits between inner nodes k and k+1
            cells += [np.stack([node(lo, k), node(lo, k + 1), node(hi, k + 1)], axis=1),
                      np.stack([node(lo, k), node(hi, k + 1), node(hi, k)], axis=1)]
    return SolidMesh(points + _center(center, 2), np.concatenate(cells))


# -- 3D ------------------------------------------------------------------------------------
def _kuhn_tetrahedra(corners):
    """6 tetrahedra per lattice cube given by its low corner (n_hex, 3) integer array.

    Each cube is split around its diagonal from the corner nearest the origin to the one
    furthest away; returns (6 n_hex, 4, 3) lattice coordinates, positive in lattice space.
    """
    sign = np.where(corners >= 0, 1, -1)
    origin = np.where(corners >= 0, corners, corners + 1)
    octant = np.prod(sign, axis=1)
    tets = []
    for perm in itertools.permutations(range(3)):
        perm_sign = np.linalg.det(np.eye(3)[list(perm)])
        v = [origin]
        for axis in perm:
            step = np.zeros_like(corners)
            step[:, axis] = sign[:, axis]
            v.append(v[-1] + step)
        v = np.stack(v, axis=1)
        flip = perm_sign * octant < 0
        v[flip, 1], v[flip, 2] = v[flip, 2].copy(), v[flip, 1].copy()
        tets.append(v)
    return np.concatenate(tets)


def _cubed_sphere(n, inner_layer, radius_of_layer):
    """Tetrahedral mesh of the cubed-sphere lattice between shells ``inner_layer..n``."""
    c = np.arange(-n, n)
    corners = np.stack(np.meshgrid(c, c, c, indexing="ij"), axis=-1).reshape(-1, 3)
    low_layer = np.max(np.minimum(np.abs(corners), np.abs(corners + 1)), axis=1)
    corners = corners[low_layer >= inner_layer]
    lattice = _kuhn_tetrahedra(corners)  # (n_tet, 4, 3)
    q, cells = np.unique(lattice.reshape(-1, 3), axis=0, return_inverse=True)
    cells = cells.reshape(-1, 4)
    s = np.abs(q).max(axis=1)
    w = np.tan(0.25 * np.pi * q / np.maximum(s, 1)[:, None])
    norm = np.linalg.norm(w, axis=1)
    direction = np.divide(w, norm[:, None], out=np.zeros_like(w), where=norm[:, None] > 0)
    points = radius_of_layer(s)[:, None] * direction
    Dm = np.swapaxes(points[cells[:, 1:]] - points[cells[:, :1]], 1, 2)
    if np.any(np.linalg.det(Dm) <= 0):
        raise RuntimeError("cubed-sphere mesh: the radial map inverted an element (report this)")
    return points, cells


def _unit_ball(h_over_radius):
    n = _count(1.0, h_over_radius)
    return _cubed_sphere(n, 0, lambda s: s / n)


def ball(radius, center=None, h=0.1) -> SolidMesh:
    """Solid ball ``|x - c| <= R`` (cubed sphere, ``ceil(R / h)`` shells)."""
    R = float(radius)
    _check_h(h, R)
    points, cells = _unit_ball(h / R)
    return SolidMesh(R * points + _center(center, 3), cells)


def ellipsoid(semi_axes, center=None, h=0.1) -> SolidMesh:
    """Solid ellipsoid ``sum (x_i / a_i)^2 <= 1``: the unit ball mesh stretched along the axes
    (``h`` applies along the longest axis; elements are flattened by ``a_min / a_max``)."""
    a = np.asarray(semi_axes, dtype=np.float64)
    if a.shape != (3,):
        raise ValueError(f"ellipsoid: need 3 semi-axes, got {a.shape}")
    _check_h(h, *a)
    points, cells = _unit_ball(h / a.max())
    return SolidMesh(points * a + _center(center, 3), cells)


def spherical_shell(inner_radius, outer_radius, center=None, h=0.1) -> SolidMesh:
    """Thick spherical shell ``r_i <= |x - c| <= r_o``.

    ``m = ceil((r_o - r_i) / h)`` layers of thickness ``dr``; the inner sphere is cubed-sphere
    shell ``k_i = ceil(r_i / dr)`` (so its tangential spacing is at most ``pi/4 dr``) and
    shell ``k`` is placed at radius ``r_i + (k - k_i) dr``.
    """
    ri, ro = float(inner_radius), float(outer_radius)
    _check_h(h, ri, ro)
    if ri >= ro:
        raise ValueError(f"spherical_shell: inner radius {ri} must be below outer radius {ro}")
    layers = _count(ro - ri, h)
    dr = (ro - ri) / layers
    k_inner = max(1, math.ceil(ri / dr - 1e-9))
    points, cells = _cubed_sphere(k_inner + layers, k_inner, lambda s: ri + (s - k_inner) * dr)
    return SolidMesh(points + _center(center, 3), cells)
