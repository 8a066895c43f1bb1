"""Jellyfish diagnostics (Hoover et al. 2021), each measured as documented here.

Conventions.  The bell axis ``a(t) = R(t) a(0)``, with ``a(0)`` the rest axis (from the
margin centre toward the apex) and ``R(t)`` the best-fit rotation of the whole body
(the volume-weighted least-squares rotation of the node positions about their
centroid: the Kabsch / polar-decomposition estimate), so that margin flapping,
which is deformation and not rotation, does not masquerade as a turn.  The
symmetry plane of a turn is the plane of the axis and the theta = 0 direction:
(x, y) in 2D, (x, z) in 3D, "vertical" being y (2D) or z (3D).

* ``turn_angle_deg``: signed angle between ``a(t)`` and ``a(0)`` in the symmetry
  plane, ``atan2(-a_x, a_vert)`` minus its initial value: positive when the axis
  tilts toward -x (the theta = pi side), negative toward +x (theta = 0).
* ``circulation_inside`` / ``circulation_outside``: circulation of the stopping
  vortex at the margin on the inside / outside of the turn (inside = the side the
  axis tilts toward), at ``t_c = far_side_time + diagnostics.circulation_delay``
  (the first output time at or after it).  Vorticity in the symmetry plane
  ``omega = d(u_vert)/dx - d(u_x)/d(vert)`` (3D: on the grid plane through the bell
  centre) is integrated over a disc of radius r/2 about the margin node, keeping
  the sign of the stopping vortex: omega < 0 at the +x margin, omega > 0 at the -x
  margin (the starting vortex of a contracting margin has the other sign).
  Reported as positive magnitudes (m^2/s).
* ``hyperextension_pct`` / ``contraction_pct``: largest outward / inward excursion
  of the distance of the outside-of-the-turn margin node from the axis line,
  in percent of its rest value; sampled every ``diagnostics.probe_every`` steps.
* ``swim_speed``: |centroid(t_end) - centroid(0)| / t_end (m/s), the centroid being
  the volume-weighted mean of the node positions; ``swim_distance_axial``: the
  displacement along the initial axis.  The centroid is in diagnostics.csv.
* ``turn_angle_per_cycle_deg``: turn angle change over each activation period.
* Wave speed (``sector`` pattern): the displacement |x - X| of the margin nodes is
  recorded every ``probe_every`` steps.  With d_ref the peak displacement over the
  run and over the probed margin nodes (the deformation's amplitude), a node's
  arrival time is the first time its displacement exceeds
  ``arrival_threshold * d_ref`` (linearly interpolated between samples).  ``passage_time`` is the
  arrival time at the node opposite the sector centre and ``wave_speed_recorded =
  r pi / passage_time`` (r = body.radius); ``passage_time_spread`` is the relative
  spread of the passage time for thresholds x0.5 and x2, and ``wave_speed_front``
  is the slope of a straight-line fit of the arc distance against the arrival time
  over the nodes outside the sector (offset-free estimate).
  ``wave_speed_theory`` = sqrt(mu_s / rho).
"""

from __future__ import annotations

import math

import numpy as np

from ..activation import wrap_angle
from ..diagnostics import Probe


def _vertical(dim):
    return 1 if dim == 2 else 2


class BellProbe(Probe):
    """Turn angle, margin excursions, centroid, circulation (bell and bell_section)."""

    name = "bell"

    def __init__(self, case, model, dt):
        b = model.body
        geo = b.geometry
        self.dim = b.mesh.dim
        self.vert = _vertical(self.dim)
        mn = geo.margin_nodes
        self.apex = int(geo.apex)
        self.n0 = int(mn["theta0"])
        self.npi = int(mn["thetapi"])
        self.ring = np.asarray(mn.get("index", [self.n0, self.npi]), dtype=int)
        self.r = case["body.radius"]
        self.w = b.mesh.node_volumes / b.mesh.node_volumes.sum()
        self.every = case["diagnostics.probe_every"]
        act = b.activation
        self.period = act.period if (act is not None and act.repeats) else None
        self.cycles = act.cycles if act is not None else 1
        self.t_c = (act.far_side_time() if act is not None else 0.0) + case["diagnostics.circulation_delay"]
        if not math.isfinite(self.t_c):
            self.t_c = None
        x = b.x.astype(np.float64)
        self.X_ref = x.copy()
        self.axis_rest = self._rest_axis(x)
        self.angle0 = self._axis_angle(x)
        self.c0 = self._centroid(x)
        self.axis0 = self._axis(x)
        self.rho0 = self._margin_distances(x)
        self.ext_min = [0.0, 0.0]   # min over time of (rho/rho0 - 1) for +x, -x margins
        self.ext_max = [0.0, 0.0]
        self.steps = 0
        g = model.grid
        self.grid = g
        self.h = g.h

    # ---------------------------------------------------------------- geometry
    def _rest_axis(self, x):
        a = x[self.apex] - x[self.ring].mean(axis=0)
        return a / np.linalg.norm(a)

    def rotation(self, x):
        """Weighted least-squares rotation R minimising sum w |R (X - Xc) - (x - xc)|^2."""
        X = self.X_ref - self._centroid(self.X_ref)
        y = x - self._centroid(x)
        H = (self.w[:, None] * X).T @ y        # sum w X y^T
        U, _, Vt = np.linalg.svd(H)
        D = np.eye(self.dim)
        D[-1, -1] = np.sign(np.linalg.det(Vt.T @ U.T))
        return Vt.T @ D @ U.T

    def _axis(self, x):
        return self.rotation(x) @ self.axis_rest

    def _axis_angle(self, x):
        a = self._axis(x)
        return math.atan2(-a[0], a[self.vert])

    def _centroid(self, x):
        return (self.w[:, None] * x).sum(axis=0)

    def _margin_distances(self, x):
        """Distances of the +x and -x margin nodes from the axis line."""
        a = self._axis(x)
        base = x[self.ring].mean(axis=0)
        out = []
        for n in (self.n0, self.npi):
            v = x[n] - base
            out.append(float(np.linalg.norm(v - np.dot(v, a) * a)))
        return out

    def turn_angle(self, x):
        return math.degrees(wrap_angle(self._axis_angle(x) - self.angle0))

    # ---------------------------------------------------------------- vorticity
    def _plane_vorticity(self, u):
        """omega = d(u_vert)/dx - d(u_x)/d(vert) at the grid nodes (x_i = i h) of the symmetry plane."""
        g, v = self.grid, self.vert
        ux, uv = u[0], u[v]
        if self.dim == 3:
            j = int(round(self.c_now[1] / g.h[1] - 0.5)) % g.cells[1]
            ux, uv = ux[:, j, :], uv[:, j, :]
        # omega at (i h, k h): (uv[i] - uv[i-1])/hx - (ux[k] - ux[k-1])/hv
        return (uv - np.roll(uv, 1, 0)) / g.h[0] - (ux - np.roll(ux, 1, 1)) / g.h[v]

    def circulations(self, model):
        """Stopping-vortex circulation at the +x and -x margins (positive magnitudes)."""
        g, v = self.grid, self.vert
        x = model.body.x
        self.c_now = self._centroid(x)
        om = self._plane_vorticity(model.state.u)
        X = np.arange(g.cells[0])[:, None] * g.h[0]
        Y = np.arange(g.cells[v])[None, :] * g.h[v]
        dA = g.h[0] * g.h[v]
        out = []
        for n, sign in ((self.n0, -1.0), (self.npi, 1.0)):
            p = x[n]
            dx = (X - p[0] + 0.5 * g.length[0]) % g.length[0] - 0.5 * g.length[0]
            dy = (Y - p[v] + 0.5 * g.length[v]) % g.length[v] - 0.5 * g.length[v]
            disc = dx ** 2 + dy ** 2 <= (0.5 * self.r) ** 2
            part = np.where(sign * om > 0, sign * om, 0.0)
            out.append(float((part * disc).sum() * dA))
        return out

    # ---------------------------------------------------------------- protocol
    def update(self, model):
        self.steps += 1
        if self.steps % self.every:
            return
        rho = self._margin_distances(model.body.x.astype(np.float64))
        for k in range(2):
            e = rho[k] / self.rho0[k] - 1.0
            self.ext_min[k] = min(self.ext_min[k], e)
            self.ext_max[k] = max(self.ext_max[k], e)

    def row(self, model):
        x = model.body.x.astype(np.float64)
        c = self._centroid(x)
        rho = self._margin_distances(x)
        gp, gm = self.circulations(model)
        out = {"turn_angle_deg": self.turn_angle(x)}
        for k, name in enumerate("xyz"[: self.dim]):
            out[f"centroid_{name}"] = float(c[k])
        out.update({"margin_px_rel": rho[0] / self.rho0[0] - 1.0,
                    "margin_mx_rel": rho[1] / self.rho0[1] - 1.0,
                    "circulation_px": gp, "circulation_mx": gm})
        return out

    def summary(self, model, rows):
        x = model.body.x.astype(np.float64)
        turn = self.turn_angle(x)
        # the inside of the turn: where the axis tilts (negative angle: toward +x = index 0)
        inside = 0 if turn < 0 else 1
        outside = 1 - inside
        c = self._centroid(x)
        t_end = max(model.t, 1e-300)
        out = {"turn_angle_deg": turn,
               "turn_side": "+x (theta = 0)" if inside == 0 else "-x (theta = pi)",
               "hyperextension_pct": 100.0 * self.ext_max[outside],
               "contraction_pct": -100.0 * self.ext_min[outside],
               "hyperextension_inside_pct": 100.0 * self.ext_max[inside],
               "contraction_inside_pct": -100.0 * self.ext_min[inside],
               "swim_speed": float(np.linalg.norm(c - self.c0) / t_end),
               "swim_distance_axial": float(np.dot(c - self.c0, self.axis0))}
        if self.t_c is not None:
            ts = np.array([r["t"] for r in rows])
            idx = np.nonzero(ts >= self.t_c - 1e-12)[0]
            if len(idx):
                r = rows[int(idx[0])]
                circ = (r["circulation_px"], r["circulation_mx"])
                out["circulation_time"] = r["t"]
                out["circulation_inside"] = circ[inside]
                out["circulation_outside"] = circ[outside]
        if self.period:
            ts = np.array([r["t"] for r in rows])
            ang = np.array([r["turn_angle_deg"] for r in rows])
            marks = [np.interp(k * self.period, ts, ang) for k in range(self.cycles + 1)
                     if k * self.period <= ts[-1] + 1e-12]
            out["turn_angle_per_cycle_deg"] = [float(b - a) for a, b in zip(marks[:-1], marks[1:])]
        return out

    def get_state(self):
        return {"ext_min": self.ext_min, "ext_max": self.ext_max, "steps": self.steps,
                "angle0": self.angle0, "c0": list(self.c0), "axis0": list(self.axis0),
                "rho0": self.rho0}

    def set_state(self, s):
        if not s:
            return
        self.ext_min, self.ext_max, self.steps = s["ext_min"], s["ext_max"], s["steps"]
        self.angle0, self.rho0 = s["angle0"], s["rho0"]
        self.c0, self.axis0 = np.asarray(s["c0"]), np.asarray(s["axis0"])


class WaveSpeedProbe(Probe):
    """Arrival of the deformation around the margin for the ``sector`` pattern (see module doc)."""

    name = "wave_speed"
    N_NODES = 65

    def __init__(self, case, model, dt):
        b = model.body
        mn = b.geometry.margin_nodes
        idx = np.asarray(mn["index"], dtype=int)
        ang = np.asarray(mn["angle"], dtype=float)
        self.theta_p = case["activation.pacemaker_angle"]
        rel = np.abs(wrap_angle(ang - self.theta_p))
        # one side of the symmetric problem, N_NODES nodes from the sector centre to the opposite point
        want = np.linspace(0, math.pi, self.N_NODES)
        pick = [int(np.argmin(np.abs(rel - w) + 1e-9 * np.arange(len(rel)))) for w in want]
        self.nodes = idx[pick]
        self.rel = rel[pick]
        self.X0 = b.x[self.nodes].astype(np.float64).copy()
        self.r = case["body.radius"]
        self.every = case["diagnostics.probe_every"]
        self.thr = case["diagnostics.arrival_threshold"]
        self.sector_half = case["activation.sector_fraction"] * math.pi
        self.mu, self.rho = case["material.shear_modulus"], case["fluid.density"]
        self.t, self.disp = [], []
        self.steps = 0

    def update(self, model):
        self.steps += 1
        if self.steps % self.every:
            return
        d = np.linalg.norm(model.body.x[self.nodes].astype(np.float64) - self.X0, axis=1)
        self.t.append(model.t)
        self.disp.append(d)

    def row(self, model):
        d = np.linalg.norm(model.body.x[self.nodes].astype(np.float64) - self.X0, axis=1)
        return {"disp_sector_centre": float(d[0]), "disp_opposite": float(d[-1])}

    def arrivals(self, thr):
        t = np.asarray(self.t)
        D = np.asarray(self.disp)
        d_ref = D.max()
        out = np.full(D.shape[1], np.nan)
        for k in range(D.shape[1]):
            hit = np.nonzero(D[:, k] >= thr * d_ref)[0]
            if len(hit):
                i = hit[0]
                if i == 0:
                    out[k] = t[0]
                else:  # linear interpolation of the crossing
                    d0, d1 = D[i - 1, k], D[i, k]
                    out[k] = t[i - 1] + (t[i] - t[i - 1]) * (thr * d_ref - d0) / max(d1 - d0, 1e-300)
        return out

    def summary(self, model, rows):
        out = {"wave_speed_theory": math.sqrt(self.mu / self.rho)}
        if len(self.t) < 3:
            return out
        arr = self.arrivals(self.thr)
        tp = arr[-1]
        out["arrival_threshold"] = self.thr
        if not math.isfinite(tp):
            out["passage_time"] = float("nan")
            out["wave_speed_recorded"] = float("nan")
            out["wave_note"] = "the deformation did not reach the opposite point before t_end"
            return out
        out["passage_time"] = float(tp)
        out["wave_speed_recorded"] = self.r * math.pi / tp
        out["wave_speed_ratio"] = out["wave_speed_recorded"] / out["wave_speed_theory"]
        alt = [self.arrivals(self.thr * f)[-1] for f in (0.5, 2.0)]
        vals = [tp] + [a for a in alt if math.isfinite(a)]
        out["passage_time_thresholds"] = {"x0.5": alt[0], "x1": tp, "x2": alt[1]}
        out["passage_time_spread"] = float((max(vals) - min(vals)) / tp)
        sel = (self.rel > self.sector_half) & np.isfinite(arr)
        if sel.sum() >= 3:
            slope = np.polyfit(arr[sel], self.r * self.rel[sel], 1)[0]
            out["wave_speed_front"] = float(slope)
        return out

    def get_state(self):
        return {"t": self.t, "disp": [list(map(float, d)) for d in self.disp], "steps": self.steps}

    def set_state(self, s):
        if s:
            self.t = list(s["t"])
            self.disp = [np.asarray(d) for d in s["disp"]]
            self.steps = s["steps"]


def bell_probes(case, model, dt):
    probes = []
    shape = case["body.shape"]
    if shape in ("bell", "bell_section"):
        probes.append(BellProbe(case, model, dt))
    if case["activation.pattern"] == "sector" and shape in ("bell", "ring"):
        probes.append(WaveSpeedProbe(case, model, dt))
    return probes
