"""Axisymmetric jellyfish bell: profile, 3D tetrahedral mesh, exact volume.

Geometry (Hoover et al., PNAS 2021 use a hemi-ellipsoidal bell of diameter
4 cm; their supplementary geometry is not available here, so the numbers
below marked *our choice* are ours, not the paper's):

* Outer (exumbrellar) surface: the ellipsoid of revolution with horizontal semi-axis
  ``R = radius`` and vertical semi-axis ``H = height``, from the apex down to the margin plane
  ``c H`` below its centre (``c = margin_cut``, ``0 <= c < 1``):
  ``rho = R sin(phi)``, ``z = H (cos(phi) + c)``, ``phi in [0, phi_m]``,
  ``phi_m = pi/2 + asin(c)``
  (``phi`` the parametric polar angle, 0 at the apex, ``phi_m`` at the margin),
  ``rho`` the distance from the bell axis, ``z`` the height above the margin
  plane.
* ``c = 0`` (the default): the hemi-ellipsoid cut at its equator, ``phi_m = pi/2``; ``R`` is the
  margin radius (0.02 m in the paper), ``H`` the apex height; default ``H = 0.6 R`` (*our
  choice*: an oblate, Aurelia-like bell with fineness ratio H / 2R = 0.3).
* ``c > 0``: the wall continues past the equator (where ``rho = R``, the widest radius) down to
  the cut, so the bell is deeper than a hemi-ellipsoid: margin radius ``R (1 - c^2)^(1/2)``,
  apex ``H (1 + c)`` above the margin plane.  Source of the shape: the 2D bell of Hoover & Miller
  (2015) in IB2d, ``matIB2d/Examples/Example_Jellyfish_Swimming/Hoover_Jellyfish/
  Make_Jelly_Geometry.m``: the ellipse ``x = a cos(theta)``, ``y = b sin(theta)``, ``a = 0.5``,
  ``b = 0.75``, cut at ``y = d = -0.25``, i.e. ``H / R = 1.5`` and ``c = -d / b = 1/3``, the
  muscles on the quarter of each side's arc next to the margin (see
  ``cases/bell_hoover_miller_axisymmetric.toml``, ``docs/axisymmetric/hoover_miller_shape.md``).
* ``sigma in [0, 1]``: outer arc length from the apex divided by the
  apex-to-margin arc length ``S`` (the whole arc to ``phi_m``).
* Wall thickness measured along the inward normal ``n`` of the outer surface,
  tapering from the apex to the margin (profile and values *our choice*):
  ``t(sigma) = t_m + (t_a - t_m) cos(pi sigma / 2)`` — zero slope at the apex
  so the inner surface is smooth on the axis; defaults ``t_a = 0.25 R``
  (5 mm) and ``t_m = 0.10 R`` (2 mm: 3.2 cells at dx = R/32, 6.8 cells at
  the paper's finest dx = 30 cm / 1024).  ``t_a = t_m``: a uniform wall.
* A point of the wall: ``X(sigma, xi) = P(phi(sigma)) - xi t(sigma) n(phi(sigma))``
  with ``xi in [0, 1]`` from the outer (0) to the inner, subumbrellar (1)
  surface.  ``c = 0``: at the margin the normal is horizontal, so the margin is a flat
  annulus ``R - t_m <= rho <= R`` in the plane ``z = 0`` (``rim = "flat"``, the default).
  ``c > 0``: the end face is the normal segment at the outer margin point ``(R (1 - c^2)^(1/2),
  0)``, tilted ``atan(R c / (H (1 - c^2)^(1/2)))`` from the horizontal (13.3 deg for the
  Hoover & Miller bell), its inner edge above the margin plane; the margin plane is that of the
  outer (exumbrellar) margin edge.
* ``rim = "round"`` (*our choice*, a factor of the forward-swimming study): the last
  ``a = t_m / 2`` of the outer arc is rounded inside the flat rim's envelope.  With
  ``sigma_r = 1 - a / S``, each layer is stopped short:
  ``X_round(sigma, xi) = X(sigma_r + (sigma - sigma_r) g(xi), xi)`` for ``sigma > sigma_r``,
  ``g(xi) = (1 - c (1 - 2 xi)^2)^(1/2)``, ``c = 0.9``: the mid-layer keeps its length, the
  surfaces are cut back by ``0.68 a``, and the end is an elliptic arc meeting each surface at
  an interior angle of about 161 deg (``c = 1``, an exact half-round, would collapse the surface
  layers' last elements).  Radius, height and margin plane are unchanged; the two corners,
  1.3 % of the shipped bell's volume (exact: bell_volume.py), are removed.
* Muscle band (*our choice* of extent, after the paper's "coronally oriented,
  subumbrellar musculature" along the margin): the subumbrellar half of the
  wall (``xi >= 1/2``) within ``muscle_fraction`` (default 0.25) of the outer
  arc length from the margin (``sigma >= 1 - muscle_fraction``; with ``c > 0`` a fraction of the
  whole arc down to the cut).  Fibres ``f0 = e_theta`` (circumferential) at each element
  centroid.

Mesh: a triangulated outer surface — apex node, then rings at fixed
``sigma`` (a ring boundary exactly at the muscle edge), ``n_k`` nodes per
ring (a multiple of 4, node 0 at azimuth 0), neighbouring rings zipped by
shortest diagonals, a fan of triangles around the apex (the "cap") — extruded
through ``n_layers`` (even) layers of constant ``xi`` into prisms, each cut
into 3 positively oriented tetrahedra with conforming diagonals.  Node
spacing along rings, along meridians (on every layer) and through the
thickness is <= ``h``.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import asin, ceil, pi

import numpy as np

from ..solid.mesh import SolidMesh, max_edge_length, orient_positive
from .geometry import BodyData, azimuth, e_theta, split_prisms

from .bell_defaults import (APEX_THICKNESS_RATIO, DEFAULT_RADIUS, HEIGHT_RATIO,  # noqa: F401
                            MARGIN_THICKNESS_RATIO, MUSCLE_FRACTION, RIMS, ROUND_RIM_C)


@dataclass(frozen=True)
class BellProfile:
    """Meridional profile of the bell wall in (rho, z) (see the module docstring)."""

    radius: float = DEFAULT_RADIUS
    height: float = HEIGHT_RATIO * DEFAULT_RADIUS
    apex_thickness: float = APEX_THICKNESS_RATIO * DEFAULT_RADIUS
    margin_thickness: float = MARGIN_THICKNESS_RATIO * DEFAULT_RADIUS
    rim: str = "flat"
    margin_cut: float = 0.0     # c: the margin plane c H below the ellipse's centre

    def __post_init__(self):
        R, H, ta, tm = self.radius, self.height, self.apex_thickness, self.margin_thickness
        if self.rim not in RIMS:
            raise ValueError(f"bell: rim must be one of {', '.join(map(repr, RIMS))}, not {self.rim!r}")
        if not 0.0 <= self.margin_cut < 1.0:
            raise ValueError(f"bell: margin_cut must be in [0, 1), not {self.margin_cut!r}")
        if min(R, H, ta, tm) <= 0:
            raise ValueError("bell: radius, height and thicknesses must be positive")
        if ta >= H or tm >= R:
            raise ValueError("bell: apex_thickness must be < height and margin_thickness < radius")
        # fine table for sigma(phi) by the trapezoid rule (the exact-volume
        # route uses the incomplete elliptic integral instead)
        phi = np.linspace(0.0, self.phi_margin, 8193)
        speed = np.sqrt((R * np.cos(phi)) ** 2 + (H * np.sin(phi)) ** 2)
        s = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(phi))])
        object.__setattr__(self, "_phi_table", phi)
        object.__setattr__(self, "_s_table", s)
        if self.rim == "round" and 0.5 * tm >= s[-1]:
            raise ValueError("bell: margin_thickness too large for a round rim (t_m / 2 >= the arc)")
        # the wall map (sigma, xi) -> (rho, z) must be one-to-one
        sig = np.linspace(0.0, 1.0, 2001)
        for xi in (0.0, 0.25, 0.5, 0.75, 1.0):
            d_sig = self.d_dsigma(sig, xi)
            d_xi = self.d_dxi(sig, xi)
            jac = d_sig[:, 0] * d_xi[:, 1] - d_sig[:, 1] * d_xi[:, 0]
            if np.any(jac >= 0):  # (rho, z) frame: d/dsigma x d/dxi < 0 everywhere if valid
                raise ValueError("bell: wall too thick for the curvature (inner surface folds)")

    @property
    def phi_margin(self) -> float:
        """The margin's parametric angle phi_m = pi/2 + asin(c) (pi/2 for the hemi-ellipse)."""
        return pi / 2 + asin(self.margin_cut)

    @property
    def margin_radius(self) -> float:
        """The outer margin edge's distance from the axis, R (1 - c^2)^(1/2) (R for c = 0)."""
        return self.radius * (1.0 - self.margin_cut ** 2) ** 0.5

    @property
    def apex_height(self) -> float:
        """The outer apex's height above the margin plane, H (1 + c)."""
        return self.height * (1.0 + self.margin_cut)

    @property
    def arc_length(self) -> float:
        """Outer apex-to-margin arc length S [m]."""
        return float(self._s_table[-1])

    @property
    def sigma_round(self) -> float:
        """Where the rounded rim's stretch begins (1 for the flat rim)."""
        if self.rim == "flat":
            return 1.0
        return 1.0 - 0.5 * self.margin_thickness / self.arc_length

    def rim_factor(self, xi) -> np.ndarray:
        """g(xi): the fraction of the rim stretch that layer xi keeps (1 for the flat rim)."""
        xi = np.asarray(xi, dtype=float)
        if self.rim == "flat":
            return np.ones_like(xi)
        return np.sqrt(1.0 - ROUND_RIM_C * (1.0 - 2.0 * xi) ** 2)

    def _wall_sigma(self, sigma, xi):
        """(sigma', d sigma'/d sigma, d sigma'/d xi): the flat wall's parameter that the point
        (sigma, xi) of this rim maps to (the identity for the flat rim)."""
        sigma = np.asarray(sigma, dtype=float)
        xi = np.broadcast_to(np.asarray(xi, dtype=float), sigma.shape)
        sr = self.sigma_round
        if self.rim == "flat":
            return sigma, np.ones_like(sigma), np.zeros_like(sigma)
        g = self.rim_factor(xi)
        dg = 2.0 * ROUND_RIM_C * (1.0 - 2.0 * xi) / g
        past = sigma > sr
        sp = np.where(past, sr + (sigma - sr) * g, sigma)
        return sp, np.where(past, g, 1.0), np.where(past, (sigma - sr) * dg, 0.0)

    def phi_of_sigma(self, sigma) -> np.ndarray:
        return np.interp(np.asarray(sigma, dtype=float) * self.arc_length, self._s_table, self._phi_table)

    def thickness(self, sigma) -> np.ndarray:
        sigma = np.asarray(sigma, dtype=float)
        ta, tm = self.apex_thickness, self.margin_thickness
        return tm + (ta - tm) * np.cos(0.5 * pi * sigma)

    def dthickness(self, sigma) -> np.ndarray:
        sigma = np.asarray(sigma, dtype=float)
        return -(self.apex_thickness - self.margin_thickness) * 0.5 * pi * np.sin(0.5 * pi * sigma)

    def normal(self, sigma) -> np.ndarray:
        """(n, 2) outward unit normal (rho, z) of the outer surface."""
        phi = self.phi_of_sigma(sigma)
        n = np.stack([self.height * np.sin(phi), self.radius * np.cos(phi)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def point(self, sigma, xi) -> np.ndarray:
        """(n, 2) wall point (rho, z) at outer-arc fraction sigma and depth xi."""
        sigma = np.atleast_1d(np.asarray(sigma, dtype=float))
        xi = np.broadcast_to(np.asarray(xi, dtype=float), sigma.shape)
        sigma = self._wall_sigma(sigma, xi)[0]
        return self._flat_point(sigma, xi)

    def _flat_point(self, sigma, xi) -> np.ndarray:
        phi = self.phi_of_sigma(sigma)
        p = np.stack([self.radius * np.sin(phi), self.height * (np.cos(phi) + self.margin_cut)], axis=-1)
        p[sigma >= 1.0, 1] = 0.0     # the outer margin edge exactly in the margin plane
        p = p - (xi * self.thickness(sigma))[:, None] * self.normal(sigma)
        p[sigma <= 0.0, 0] = 0.0     # exactly on the axis
        if self.margin_cut == 0.0:
            p[sigma >= 1.0, 1] = 0.0  # c = 0: the normal is horizontal, the whole end in the plane
        return p

    def d_dsigma(self, sigma, xi) -> np.ndarray:
        """(n, 2) derivative dX/dsigma of the wall point at fixed xi (analytic)."""
        sigma = np.atleast_1d(np.asarray(sigma, dtype=float))
        xi = np.broadcast_to(np.asarray(xi, dtype=float), sigma.shape)
        sp, ds, _ = self._wall_sigma(sigma, xi)
        return self._flat_d_dsigma(sp, xi) * ds[:, None]

    def d_dxi(self, sigma, xi) -> np.ndarray:
        """(n, 2) derivative dX/dxi of the wall point at fixed sigma (analytic)."""
        sigma = np.atleast_1d(np.asarray(sigma, dtype=float))
        xi = np.broadcast_to(np.asarray(xi, dtype=float), sigma.shape)
        sp, _, dx = self._wall_sigma(sigma, xi)
        return (-self.thickness(sp)[:, None] * self.normal(sp)
                + self._flat_d_dsigma(sp, xi) * dx[:, None])

    def _flat_d_dsigma(self, sigma, xi) -> np.ndarray:
        R, H = self.radius, self.height
        phi = self.phi_of_sigma(sigma)
        c, s = np.cos(phi), np.sin(phi)
        speed = np.sqrt((R * c) ** 2 + (H * s) ** 2)
        dphi = self.arc_length / speed                   # dphi/dsigma
        a, b, da, db = H * s, R * c, H * c, -R * s       # n ~ (a, b)
        m = np.sqrt(a * a + b * b)
        dm = (a * da + b * db) / m
        n = np.stack([a / m, b / m], axis=-1)
        dn = np.stack([(da * m - a * dm) / m**2, (db * m - b * dm) / m**2], axis=-1)
        dP = np.stack([R * c, -H * s], axis=-1)
        t, dt = self.thickness(sigma), self.dthickness(sigma)
        return (dP - xi[:, None] * t[:, None] * dn) * dphi[:, None] - (xi * dt)[:, None] * n


def _meridional_nodes(profile: BellProfile, h: float, muscle_fraction: float,
                      n_layers: int) -> np.ndarray:
    """Ascending sigma nodes (0 ... 1) with a node at 1 - muscle_fraction and the
    wall spacing between neighbouring nodes <= h on every layer."""
    S = profile.arc_length
    breaks = [0.0, 1.0]
    if 0.0 < muscle_fraction < 1.0:
        breaks.append(1.0 - muscle_fraction)
    if profile.sigma_round < 1.0:                      # a ring where the rounded rim begins
        breaks.append(profile.sigma_round)
    breaks = sorted(set(breaks))
    xis = np.linspace(0.0, 1.0, n_layers + 1)
    factor = 1.0
    for _ in range(50):
        sig = [np.array([0.0])]
        for a, b in zip(breaks[:-1], breaks[1:]):
            n = max(1, ceil(factor * (b - a) * S / h - 1e-9))
            sig.append(np.linspace(a, b, n + 1)[1:])
        sig = np.concatenate(sig)
        worst = max(np.linalg.norm(np.diff(profile.point(sig, xi), axis=0), axis=1).max() for xi in xis)
        if worst <= h * (1 + 1e-12):
            return sig
        factor *= 1.05 * worst / h
    raise RuntimeError("bell: could not meet the meridional spacing")


def _layers(apex_thickness: float, h: float) -> int:
    """Even number of through-thickness layers with spacing <= h (at least 2)."""
    return max(2, 2 * ceil(apex_thickness / (2 * h) - 1e-9))


def _ring_count(rho: float, h: float) -> int:
    """Nodes on a ring of radius rho: a multiple of 4 (nodes at 0, pi/2, pi, 3pi/2), spacing <= h."""
    return max(8, 4 * ceil(2 * pi * rho / (4 * h) - 1e-9))


def _zip_rings(ia: np.ndarray, ib: np.ndarray, pa: np.ndarray, pb: np.ndarray) -> list:
    """Triangulate the strip between two closed rings (node ids ia, ib; positions
    pa, pb in ascending azimuth from 0), advancing along the shorter diagonal."""
    na, nb = len(ia), len(ib)
    tris = []
    i = j = 0
    while i < na or j < nb:
        if i == na:
            adv_a = False
        elif j == nb:
            adv_a = True
        else:
            da = np.sum((pa[(i + 1) % na] - pb[j % nb]) ** 2)
            db = np.sum((pa[i % na] - pb[(j + 1) % nb]) ** 2)
            adv_a = da <= db
        if adv_a:
            tris.append((ia[i % na], ia[(i + 1) % na], ib[j % nb]))
            i += 1
        else:
            tris.append((ia[i % na], ib[(j + 1) % nb], ib[j % nb]))
            j += 1
    return tris


def resolve_profile(radius, height, apex_thickness, margin_thickness, muscle_fraction, h,
                    h_cells_per_radius: int, who: str, rim: str = "flat", margin_cut: float = 0.0):
    """The defaults of the bell's dimensions (our choices, see the module docstring), checked:
    returns (BellProfile, node spacing h; default R / h_cells_per_radius)."""
    R = float(radius)
    height = HEIGHT_RATIO * R if height is None else float(height)
    apex_thickness = APEX_THICKNESS_RATIO * R if apex_thickness is None else float(apex_thickness)
    margin_thickness = MARGIN_THICKNESS_RATIO * R if margin_thickness is None else float(margin_thickness)
    h = R / h_cells_per_radius if h is None else float(h)
    if h <= 0:
        raise ValueError(f"{who}: h must be positive")
    if not 0.0 <= muscle_fraction <= 1.0:
        raise ValueError(f"{who}: muscle_fraction must be in [0, 1]")
    return BellProfile(R, height, apex_thickness, margin_thickness, rim, float(margin_cut)), h


def bell_3d(radius: float = DEFAULT_RADIUS, height: float | None = None,
            apex_thickness: float | None = None, margin_thickness: float | None = None,
            muscle_fraction: float = MUSCLE_FRACTION, h: float | None = None,
            center=(0.0, 0.0, 0.0), max_edge_ratio: float = 1.5, rim: str = "flat",
            margin_cut: float = 0.0) -> SolidMesh:
    """Tetrahedral mesh of the 3D bell, axis along +z (margin toward apex).

    Parameters default to ``height = 0.6 R``, ``apex_thickness = 0.25 R``,
    ``margin_thickness = 0.10 R``, ``muscle_fraction = 0.25``,
    ``h = R / 16``, ``rim = "flat"`` (all our choices; see the module docstring),
    ``margin_cut = 0`` (the hemi-ellipsoid; 1/3 with ``height = 1.5 R``: the Hoover & Miller
    bell).  ``center`` is the centre of the (outer) margin circle: the bell occupies
    ``center_z <= z <= center_z + height (1 + margin_cut)``.

    Node spacing along meridians, along rings and through the thickness is
    <= ``h``; where the surface diagonals and the through-thickness spacing
    are both close to ``h`` (near the apex) the tetrahedra's face diagonals
    would reach ``sqrt(3) h``, so the in-surface spacing is tightened (in 5 %
    steps) until every edge is <= ``max_edge_ratio * h``.

    Returns a :class:`~ibfsi.solid.mesh.SolidMesh` whose ``body_data``
    (:class:`~ibfsi.bodies.geometry.BodyData`, ``kind = "bell_3d"``) has
    ``theta = atan2(y, x)`` of each element centroid about the axis,
    ``fibres = e_theta``, ``margin_nodes`` = the mid-thickness margin ring
    (``xi = 1/2``; radius ``R - t_m/2``, ``z = 0`` for ``margin_cut = 0``; ``"all"``: every margin
    node, all layers), ``apex`` = the outer apex node, ``axis = (0, 0, 1)``,
    ``n_layers`` and ``element_data`` with ``sigma`` and ``xi`` of each element
    (mean over its vertices).
    """
    prof, h = resolve_profile(radius, height, apex_thickness, margin_thickness, muscle_fraction,
                              h, 16, "bell_3d", rim, margin_cut)
    center = np.asarray(center, dtype=float)
    if center.shape != (3,):
        raise ValueError("bell_3d: center must have 3 entries")
    n_layers = _layers(prof.apex_thickness, h)

    h_surf = h
    for _ in range(20):
        points, tets, data = _bell_mesh(prof, h_surf, n_layers, muscle_fraction, center)
        if max_edge_length(points, tets) <= max_edge_ratio * h:
            return SolidMesh(points, tets, body_data=data)
        h_surf *= 0.95
    raise RuntimeError("bell_3d: could not meet max_edge_ratio")


def _bell_mesh(prof: BellProfile, h: float, n_layers: int, muscle_fraction: float,
               center: np.ndarray) -> tuple[np.ndarray, np.ndarray, BodyData]:
    """(points, positively oriented tets, body data) of the bell for in-surface spacing h and a
    given layer count."""
    sig = _meridional_nodes(prof, h, muscle_fraction, n_layers)
    n_rings = len(sig) - 1                                  # rings 1..n_rings (0 = apex)
    rho_outer = prof.point(sig, 0.0)[:, 0]
    counts = np.array([_ring_count(rho_outer[k], h) for k in range(1, n_rings + 1)])
    counts = np.maximum.accumulate(counts)                  # never fewer nodes further out

    # surface (layer-0) node table: sigma and azimuth of each surface node
    surf_sigma = np.concatenate([[0.0]] + [np.full(n, sig[k + 1]) for k, n in enumerate(counts)])
    surf_alpha = np.concatenate([[0.0]] + [2 * pi * np.arange(n) / n for n in counts])
    ring_start = np.concatenate([[1], 1 + np.cumsum(counts)[:-1]])
    n_surf = surf_sigma.size

    def layer_xyz(xi, ids=slice(None)):
        p = prof.point(surf_sigma[ids], xi)
        al = surf_alpha[ids]
        return np.stack([p[:, 0] * np.cos(al), p[:, 0] * np.sin(al), p[:, 1]], axis=1)

    tris, strip = _surface_triangles(counts, ring_start, lambda ids: layer_xyz(0.0, ids))

    # nodes: layer l holds the surface nodes at xi = l / n_layers (l = 0 outer)
    xis = np.arange(n_layers + 1) / n_layers
    points = np.concatenate([layer_xyz(xi) for xi in xis]) + center

    # prisms (one per surface triangle and layer) -> 3 tets each
    layer = np.repeat(np.arange(n_layers), tris.shape[0])
    base = np.tile(tris, (n_layers, 1)) + (layer * n_surf)[:, None]
    tets, owner = split_prisms(np.concatenate([base, base + n_surf], axis=1))
    tets = orient_positive(points, tets)

    strip_t = np.tile(strip, n_layers)[owner]
    layer_t = layer[owner]
    if muscle_fraction > 0:
        in_band = sig[strip_t] >= (1.0 - muscle_fraction) - 1e-12
    else:
        in_band = np.zeros(tets.shape[0], dtype=bool)
    muscle = in_band & (layer_t >= n_layers // 2)

    cent = points[tets].mean(axis=1)
    theta = azimuth(cent, center[:2])
    node_sigma = np.tile(surf_sigma, n_layers + 1)
    node_xi = np.repeat(xis, n_surf)
    data = BodyData(kind="bell_3d", fibres=e_theta(theta, 3), muscle=muscle, theta=theta,
                    margin_nodes=_margin_nodes(ring_start[-1], counts[-1], n_surf, n_layers),
                    axis=np.array([0.0, 0.0, 1.0]), apex=0, n_layers=n_layers,
                    element_data={"sigma": node_sigma[tets].mean(axis=1), "xi": node_xi[tets].mean(axis=1)})
    return points, tets, data


def _surface_triangles(counts, ring_start, ring_xyz) -> tuple[np.ndarray, np.ndarray]:
    """The outer surface's triangles (node ids: 0 the apex, then ring by ring) and the strip of
    each (strip k lies between sigma[k] and sigma[k+1]; strip 0 is the apex fan, the cap).
    ``ring_xyz(ids)``: the surface positions of node ids, for zipping neighbouring rings."""
    tris, strip = [], []
    ring1 = np.arange(ring_start[0], ring_start[0] + counts[0])
    for j in range(counts[0]):                              # apex fan (the cap)
        tris.append((0, ring1[j], ring1[(j + 1) % counts[0]]))
        strip.append(0)
    for k in range(1, len(counts)):
        ia = np.arange(ring_start[k - 1], ring_start[k - 1] + counts[k - 1])
        ib = np.arange(ring_start[k], ring_start[k] + counts[k])
        t = _zip_rings(ia, ib, ring_xyz(ia), ring_xyz(ib))
        tris += t
        strip += [k] * len(t)
    return np.array(tris, dtype=np.int64), np.array(strip, dtype=np.int64)


def _margin_nodes(first: int, nK: int, n_surf: int, n_layers: int) -> dict:
    """The margin ring (surface ids ``first .. first + nK``): its mid-layer nodes with their
    angles, the nodes at theta = 0 and pi, and the ring's nodes in every layer."""
    margin_ring = first + np.arange(nK)
    margin_ids = (n_layers // 2) * n_surf + margin_ring
    return {
        "index": margin_ids,
        "angle": 2 * pi * np.arange(nK) / nK,
        "theta0": int(margin_ids[0]),
        "thetapi": int(margin_ids[nK // 2]),
        "all": (np.arange(n_layers + 1)[:, None] * n_surf + margin_ring[None, :]).ravel(),
    }


# The exact volumes by an independent route (Green's theorem, adaptive quadrature) live in
# bell_volume.py; re-exported here, where the tests and the bell's users look for them.
from .bell_volume import meridional_area_analytic, shell_volume_analytic  # noqa: E402,F401
