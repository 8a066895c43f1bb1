"""Jellyfish measurements from node positions and the fluid velocity (pure NumPy).

Each function measures one thing that Hoover et al. (PNAS 2021) report; the
frame they share is fixed *before* the run from the rest mesh and the
pacemaker, never from the outcome:

* ``e_v``: the rest bell axis direction (vertical: y in 2D, z in 3D);
* ``e_p = (cos theta_p, sin theta_p[, 0])``: the horizontal direction of the
  pacemaker; the *inside* margin of the turn is the margin node nearest
  azimuth ``theta_p``, the *outside* margin the node nearest ``theta_p + pi``
  (where the two activation waves meet);
* the turn plane is spanned by ``e_p`` and ``e_v``; an angle in it is
  ``atan2(-a . e_p, a . e_v)``: **positive when the axis tilts away from the
  pacemaker** (toward the margin that fires second), negative toward it.

Rigid motion is removed with the volume-weighted least-squares rotation of the
whole body about its centroid (Kabsch 1976; the polar factor of
``H = sum_n w_n (X_n - C) (x_n - c)^T``), so that margin flapping, which is
deformation, does not count as a turn.

Vorticity in the turn plane, ``omega_n = d u_v / d s - d u_s / d v`` (``s`` along
``e_p``), is formed at cell centres from face velocities averaged to the cell
centre and central differences (second order), and sampled on the plane through
the body centroid by trilinear interpolation (3D).  Circulation of the stopping
vortex: ``Gamma = int_D max(sigma omega_n, 0) dA`` over the disc ``D`` of radius
``circulation_radius * r`` about the margin node, with the stopping-vortex sign
``sigma = -1`` on the inside (``s > 0``) and ``+1`` on the outside, and with the
body's own boundary layers removed: points closer than ``exclusion`` (default two
kernel radii, i.e. the kernel's full support width ``W h``) to any solid node are
left out, because there the vorticity is the no-slip shear layer of the wall
smeared by the regularised delta function, not the shed vortex.
"""

from __future__ import annotations

import math

import numpy as np

from ..fluid.vorticity import plane_vorticity


def pacemaker_direction(theta_p: float, dim: int) -> np.ndarray:
    """Unit horizontal vector toward the pacemaker azimuth."""
    if dim == 2:
        return np.array([math.cos(theta_p), 0.0])
    return np.array([math.cos(theta_p), math.sin(theta_p), 0.0])


def vertical(dim: int) -> np.ndarray:
    e = np.zeros(dim)
    e[dim - 1] = 1.0
    return e


def centroid(x: np.ndarray, w: np.ndarray) -> np.ndarray:
    return (w[:, None] * x).sum(axis=0)


def best_fit_rotation(X: np.ndarray, x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rotation R minimising ``sum_n w_n |R (X_n - C) - (x_n - c)|^2`` (Kabsch)."""
    Y0 = X - centroid(X, w)
    Y = x - centroid(x, w)
    H = (w[:, None] * Y0).T @ Y
    U, _, Vt = np.linalg.svd(H)
    D = np.eye(X.shape[1])
    D[-1, -1] = np.sign(np.linalg.det(Vt.T @ U.T))
    return Vt.T @ D @ U.T


def plane_angle(a: np.ndarray, e_p: np.ndarray, e_v: np.ndarray) -> float:
    """Angle of vector ``a`` from ``e_v`` in the turn plane, positive away from the pacemaker."""
    return math.atan2(-float(np.dot(a, e_p)), float(np.dot(a, e_v)))


def wrap(x: float) -> float:
    return math.pi - (math.pi - x) % (2 * math.pi)


class BellFrame:
    """Rest geometry of a bell plus its pacemaker: turn angles and margin excursions.

    ``X`` rest node positions (n, d), ``w`` node weights (sum 1), ``apex`` the apex
    node, ``ring`` the margin nodes (3D: the whole margin ring; 2D: the two margins),
    ``ring_angle`` their rest azimuths, ``theta_p`` the pacemaker azimuth, ``r`` the
    margin radius (the excursions' unit).
    """

    def __init__(self, X, w, apex: int, ring, ring_angle, theta_p: float, r: float):
        self.X = np.asarray(X, dtype=np.float64).copy()
        self.dim = self.X.shape[1]
        self.w = np.asarray(w, dtype=np.float64) / np.sum(w)
        self.apex = int(apex)
        self.ring = np.asarray(ring, dtype=int)
        ang = np.asarray(ring_angle, dtype=float)
        self.theta_p = float(theta_p)
        self.r = float(r)
        self.e_p = pacemaker_direction(self.theta_p, self.dim)
        self.e_v = vertical(self.dim)
        d_in = np.abs([wrap(a - self.theta_p) for a in ang])
        d_out = np.abs([wrap(a - self.theta_p - math.pi) for a in ang])
        self.inside = int(self.ring[int(np.argmin(d_in))])
        self.outside = int(self.ring[int(np.argmin(d_out))])
        self.C0 = centroid(self.X, self.w)
        a = self.central_axis(self.X)
        self.axis_rest = a / np.linalg.norm(a)
        self.angle0 = plane_angle(self.axis_rest, self.e_p, self.e_v)
        self.rho0 = {k: self._radial(self.X[n] - self.C0) for k, n in self.margins().items()}

    def margins(self) -> dict:
        return {"inside": self.inside, "outside": self.outside}

    def central_axis(self, x) -> np.ndarray:
        """Apex minus the centroid of the margin nodes (not normalised)."""
        return x[self.apex] - x[self.ring].mean(axis=0)

    def _radial(self, y) -> float:
        a = self.axis_rest
        return float(np.linalg.norm(y - np.dot(y, a) * a))

    def rotation(self, x) -> np.ndarray:
        return best_fit_rotation(self.X, x, self.w)

    def turn_angle_deg(self, x, R=None) -> float:
        """Best-fit body rotation projected on the turn plane (``turn_angle_deg``)."""
        R = self.rotation(x) if R is None else R
        return math.degrees(wrap(plane_angle(R @ self.axis_rest, self.e_p, self.e_v) - self.angle0))

    def axis_turn_deg(self, x) -> float:
        """Tilt of the central axis (apex to margin centroid) in the turn plane (``axis_turn_deg``)."""
        return math.degrees(wrap(plane_angle(self.central_axis(x), self.e_p, self.e_v) - self.angle0))

    def excursions(self, x, R=None) -> dict:
        """Radial excursion of each margin node from the moving, rotating bell axis,
        ``(rho(t) - rho(0)) / r``: the node is taken to the rest frame,
        ``y = R^T (x_n - c)``, and ``rho`` is its distance from the rest axis line
        through the centroid.  Positive = outward (hyperextension)."""
        R = self.rotation(x) if R is None else R
        c = centroid(x, self.w)
        return {k: (self._radial(R.T @ (x[n] - c)) - self.rho0[k]) / self.r
                for k, n in self.margins().items()}


def stopping_circulations(u, grid, x, frame: BellFrame, radius: float, exclusion: float,
                          plane=None) -> dict:
    """Stopping-vortex circulation on the inside and outside of the turn (positive
    magnitudes, m^2/s; see the module docstring).  ``plane`` = a precomputed
    ``plane_vorticity`` result."""
    from scipy.spatial import cKDTree

    c = centroid(x, frame.w)
    om, S, V, dA = plane_vorticity(u, grid, c, frame.e_p) if plane is None else plane
    e_v = frame.e_v
    # distance of every plane sample from the solid (periodic)
    L = np.asarray(grid.length)
    pts = (c[None, :] + S.reshape(-1, 1) * frame.e_p + V.reshape(-1, 1) * e_v) % L
    tree = cKDTree(np.mod(np.asarray(x, dtype=np.float64), L), boxsize=L)
    dist, _ = tree.query(pts, distance_upper_bound=exclusion)
    free = ~np.isfinite(dist).reshape(S.shape) | (dist.reshape(S.shape) >= exclusion)
    out = {}
    for side, sign in (("inside", -1.0), ("outside", 1.0)):
        m = x[frame.margins()[side]] - c
        ms, mv = float(np.dot(m, frame.e_p)), float(np.dot(m, e_v))
        disc = (S - ms) ** 2 + (V - mv) ** 2 <= radius ** 2
        part = np.where(sign * om > 0, sign * om, 0.0)
        out[side] = float((part * (disc & free)).sum() * dA)
    return out


def stroke_and_drift(t, x, period: float, cycles: int | None = None, stroke_fraction: float = 0.25,
                     drift_from: float = 0.6) -> list[dict]:
    """Each whole cycle k (``t_k = k T``) of a swim history ``x(t)`` split into its stroke and
    its coast, and the coast's late drift speed:

        stroke_k = x(t_k + f_s T) - x(t_k),      coast_k = x(t_k + T) - x(t_k + f_s T),
        U_d,k = the least-squares slope of x over [t_k + f_d T, t_k + T],

    with ``f_s = stroke_fraction`` (0.25: the first 0.5 s of the shipped 2 s cycle, the pulse of
    0.35 s and the recoil) and ``f_d = drift_from`` (0.6: the last 0.8 s).  Also the largest and
    the smallest speed within the stroke, ``peak_forward`` and ``peak_backward`` (differences of
    the samples, ``numpy.gradient``: centred inside, one-sided at the window's ends; both keep
    their signs, so a stroke that never goes backward has ``peak_backward > 0``).  Where the
    coast is a steady drift, ``coast_k ~ U_d,k (1 - f_s) T``.  x is interpolated linearly
    between samples and taken as its first sample before it.  A cycle counts if it ends by the
    last sample (to 1e-12, as the per-cycle displacements of the bell probes); ``cycles`` caps
    the count.  The units are x's, and x's per unit of t."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if len(t) < 2 or period <= 0:
        return []
    n_cyc = 0
    while (n_cyc + 1) * period <= t[-1] + 1e-12 and (cycles is None or n_cyc < cycles):
        n_cyc += 1
    eps = 1e-9 * period
    out = []
    for k in range(n_cyc):
        t0 = k * period
        x0, xs, x1 = np.interp([t0, t0 + stroke_fraction * period, t0 + period], t, x)
        late = (t >= t0 + drift_from * period - eps) & (t <= t0 + period + eps)
        early = (t >= t0 - eps) & (t <= t0 + stroke_fraction * period + eps)
        drift = float(np.polyfit(t[late], x[late], 1)[0]) if late.sum() >= 2 else float("nan")
        v = np.gradient(x[early], t[early]) if early.sum() >= 2 else np.array([float("nan")])
        out.append({"cycle": k + 1, "swim": float(x1 - x0), "stroke": float(xs - x0),
                    "coast": float(x1 - xs), "drift_speed": drift,
                    "peak_forward": float(np.max(v)), "peak_backward": float(np.min(v))})
    return out
