"""Jellyfish diagnostics (Hoover et al. 2021), each measured as documented here.

The measurements themselves (frame, rotation, excursions, vorticity, circulation)
are in :mod:`ibfsi.bodies.bell_metrics`; this module schedules them and names them.
*Inside* is the pacemaker's margin (azimuth theta_p), *outside* the margin opposite
(theta_p + pi, where the two activation waves meet) — fixed before the run.

* ``turn_angle_deg``: best-fit (Kabsch) rotation of the whole body, its axis tilt
  in the turn plane (e_p, vertical), positive away from the pacemaker (toward the
  margin that fires second), negative toward it.
* ``axis_turn_deg``: the same angle for the paper's central axis, apex node minus
  the centroid of the margin nodes.
* Margin excursion e(t) = (rho(t) - rho_0) / r: the radial distance of a margin node
  from the moving, rotating bell axis (rigid motion removed) less its rest value, in
  percent of r.  Sampled every ``diagnostics.probe_every`` steps and at every output row.
  - ``contraction_pct``: the outside margin's largest inward excursion, -min_t e(t);
  - ``hyperextension_pct``: the paper's hyperextension (its Fig. 3), the outside
    margin's outward *flare ahead of its contraction*: max e(t) over t_on <= t <= t_c,
    with t_on the margin's activation onset (the far-side time tau for the outside,
    0 for the pacemaker's margin) and t_c the time of its largest inward excursion
    within its first cycle [t_on, t_on + period) (the whole run for one cycle);
    0 when it never moves outward before contracting;
  - where the flare is 0 by construction (``ibfsi run`` prints the reason beside the 0,
    ``ibfsi report RUN --out DIR`` puts it in its table: :func:`flare_notes`): ``hyperextension_inside_pct`` (and, under ``uniform``
    activation, ``hyperextension_pct`` too) — the margin's window opens at its own onset
    t = 0 with the margin at rest (e = 0) and its tension pulls it inward from that step, so
    nothing flares ahead of its contraction; it reads more than 0 only when the margin swings
    back out and then contracts deeper still (its swing out after the contraction is
    ``overshoot_inside_pct``, the flare the paper means is the far side's).
    ``hyperextension_pct`` is 0 as well for a run that ends before the outside's onset tau
    (an empty window: t_end < tau);
  - ``overshoot_pct``: the largest outward excursion over the whole run, max_t e(t)
    (so it also counts the ringing after the tension is released);
  - ``*_inside_pct``: the same for the inside (pacemaker's) margin.
* ``circulation_inside`` / ``circulation_outside``: the stopping vortex's
  circulation on each side (positive magnitudes, m^2/s) at ``t_c = far_side_time +
  diagnostics.circulation_delay`` (the first output time at or after it), over a disc
  of radius ``diagnostics.circulation_radius * r`` about the margin node in the turn
  plane through the centroid, leaving out points closer to the solid than
  ``diagnostics.circulation_exclusion`` kernel radii (the wall's own shear layer);
  ``circulation_ratio`` = outside / inside; ``circulation_tension_fraction``: the
  far side's activation level a(t_c - tau) at that time, its tension as a fraction of
  its peak (above ~0.05 the far side is still being pulled in, so the circulation is not
  yet the stopping vortex of the passive re-expansion).
* ``swim_speed``: |centroid(t_end) - centroid(0)| / t_end (m/s), centroid the
  volume-weighted node mean; ``swim_distance_axial``: displacement along the rest
  axis (m, positive = apex first = forward); ``swim_speed_axial`` its mean rate;
  ``swim_distance_per_cycle``: axial displacement over each activation period;
  ``swim_stroke_per_cycle``: its part in each period's first quarter (the pulse and the
  recoil) and ``swim_drift_speed_per_cycle`` the drift speed over each period's last 40 %
  (m/s; :func:`ibfsi.bodies.bell_metrics.stroke_and_drift`).
* ``turn_angle_per_cycle_deg`` / ``axis_turn_per_cycle_deg``: change over each period.
* Wave speed (``sector`` pattern): the displacement |x - X| of the margin nodes is
  recorded every ``probe_every`` steps.  With d_ref the peak displacement over the
  run and over the probed margin nodes (the deformation's amplitude), a node's
  arrival time is the first time its displacement exceeds
  ``arrival_threshold * d_ref`` (linearly interpolated between samples).  ``passage_time`` is the
  arrival time at the node opposite the sector centre and ``wave_speed_recorded =
  r pi / passage_time`` (r = body.radius); ``passage_time_spread`` is the relative
  spread of the passage time for thresholds x0.5 and x2 and ``wave_speed_recorded_min`` /
  ``_max`` the c_r those give; ``wave_speed_front`` is the slope of a straight-line fit
  of the arc distance against the arrival time over the nodes outside the sector (an
  offset-free estimate: a start-up delay shifts every arrival alike and drops out), with
  ``wave_speed_front_min`` / ``_max`` over the same three thresholds as its error bar.
  ``wave_speed_theory`` = sqrt(mu_s / rho).
"""

from __future__ import annotations

import math

import numpy as np

from ..activation import wrap_angle
from ..keys import Key
from ..probe import PROBE_EVERY, PROBES, Probe, ProbeEntry
from ..solid.laws import shear_modulus
from . import bell_metrics as bm

SIDES = ("inside", "outside")
THRESHOLD_FACTORS = (0.5, 1.0, 2.0)   # the arrival threshold x these: the wave-speed error bar


class Flare:
    """The flare ahead of the contraction, streamed: over samples (t, e) with
    t_on <= t < t_stop, the largest e seen up to the sample that holds the smallest e so
    far.  At the end ``value`` = max(0, max e(t) for t_on <= t <= argmin e)."""

    def __init__(self, t_on: float, t_stop: float):
        self.t_on, self.t_stop = float(t_on), float(t_stop)
        self.run_max, self.run_min, self.value = -math.inf, math.inf, 0.0

    def update(self, t: float, e: float):
        if not (self.t_on - 1e-12 <= t < self.t_stop):
            return
        self.run_max = max(self.run_max, e)
        if e < self.run_min:
            self.run_min = e
            self.value = max(0.0, self.run_max)

    def get_state(self):
        return [self.run_max, self.run_min, self.value]

    def set_state(self, s):
        self.run_max, self.run_min, self.value = (float(v) for v in s)


class MarginExtremes(Probe):
    """Running extremes and flares of the inside / outside margin excursions (module doc),
    sampled every ``probe_every`` steps (``sample_every``) and at every output row;
    subclasses give ``excursions(x) -> {side: (rho - rho0) / r}``."""

    def _init_extremes(self, every: int, activation=None):
        self.sample_every = every
        self.ext_min = {k: 0.0 for k in SIDES}
        self.ext_max = {k: 0.0 for k in SIDES}
        self.flare = flares_for(activation)
        self.onsets = onsets_for(activation)

    def excursions(self, x) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def _sample(self, x, t: float):
        e = self.excursions(x)
        for k in SIDES:
            self.ext_min[k] = min(self.ext_min[k], e[k])
            self.ext_max[k] = max(self.ext_max[k], e[k])
            self.flare[k].update(t, e[k])
        return e

    def sample(self, model):
        self._sample(model.body.x.astype(np.float64), model.t)

    def notes(self, summary: dict) -> dict:
        """Why a flare metric of ``summary`` is 0, where it is so by construction (module doc)."""
        return flare_notes(summary, self.onsets)

    def _init_cycles(self, act, circulation_delay: float):
        """The activation's period and cycles (for the per-cycle metrics) and the time t_c of
        the stopping-vortex circulation, far_side_time + circulation_delay (None: never)."""
        self.activation = act
        self.period = act.period if (act is not None and act.repeats) else None
        self.cycles = act.cycles if act is not None else 1
        self.t_c = (act.far_side_time() if act is not None else 0.0) + circulation_delay
        if not math.isfinite(self.t_c):
            self.t_c = None

    def _per_cycle(self, rows, key):
        """The change of ``key`` over each activation period, from the output rows."""
        ts = np.array([r["t"] for r in rows])
        val = np.array([r[key] for r in rows])
        marks = [np.interp(k * self.period, ts, val) for k in range(self.cycles + 1)
                 if k * self.period <= ts[-1] + 1e-12]
        return [float(b - a) for a, b in zip(marks[:-1], marks[1:])]

    def _stroke_and_drift(self, rows, out: dict):
        """``swim_stroke_per_cycle`` (m) and ``swim_drift_speed_per_cycle`` (m/s) from the output
        rows' ``swim_distance_axial`` (:func:`ibfsi.bodies.bell_metrics.stroke_and_drift`)."""
        parts = bm.stroke_and_drift([r["t"] for r in rows], [r["swim_distance_axial"] for r in rows],
                                    self.period, self.cycles)
        out["swim_stroke_per_cycle"] = [c["stroke"] for c in parts]
        out["swim_drift_speed_per_cycle"] = [c["drift_speed"] for c in parts]

    def _circulation_row(self, rows, out: dict):
        """The first output row at or after t_c: its time and circulations copied into ``out``;
        returns the row (None if there is none)."""
        if self.t_c is None or not rows:
            return None
        ts = np.array([r["t"] for r in rows])
        idx = np.nonzero(ts >= self.t_c - 1e-12)[0]
        if not len(idx):
            return None
        r = rows[int(idx[0])]
        out["circulation_time"] = r["t"]
        out["circulation_inside"] = r["circulation_inside"]
        out["circulation_outside"] = r["circulation_outside"]
        return r

    def extremes_summary(self) -> dict:
        return {"hyperextension_pct": 100.0 * self.flare["outside"].value,
                "contraction_pct": -100.0 * self.ext_min["outside"],
                "overshoot_pct": 100.0 * self.ext_max["outside"],
                "hyperextension_inside_pct": 100.0 * self.flare["inside"].value,
                "contraction_inside_pct": -100.0 * self.ext_min["inside"],
                "overshoot_inside_pct": 100.0 * self.ext_max["inside"]}

    def get_state(self):
        return {"ext_min": self.ext_min, "ext_max": self.ext_max,
                "flare": {k: f.get_state() for k, f in self.flare.items()}}

    def set_state(self, s):
        if s and isinstance(s.get("ext_min"), dict):
            self.ext_min, self.ext_max = dict(s["ext_min"]), dict(s["ext_max"])
            for k, v in (s.get("flare") or {}).items():
                self.flare[k].set_state(v)


def flares_for(activation) -> dict:
    """One :class:`Flare` per side: onsets 0 (inside) and the far-side time (outside), each
    window one activation period long (unbounded for a single cycle or no activation)."""
    if activation is None:
        return {k: Flare(0.0, math.inf) for k in SIDES}
    far = activation.far_side_time()
    far = far if math.isfinite(far) else 0.0
    window = activation.period if (activation.repeats and activation.period) else math.inf
    return {"inside": Flare(0.0, window), "outside": Flare(far, far + window)}


ZERO_FLARE = 1e-9   # % of r: a flare this small reads as 0 (round-off of a margin at rest)


def flare_notes(summary: dict, onsets: dict) -> dict:
    """``{metric: why it is 0}`` for the flare metrics (``hyperextension_pct``,
    ``hyperextension_inside_pct``) of ``summary`` that read 0, given each side's activation onset
    (:func:`onsets_for`): by construction when the run ended before the margin's onset, or when
    the margin fires at t = 0 (the module doc); otherwise it did not move outward before its
    deepest contraction.  ``ibfsi run`` prints these beside the values, ``ibfsi report RUN``
    puts them in its summary table."""
    out = {}
    t_end = summary.get("t_end")
    for side, key, other in (("outside", "hyperextension_pct", "overshoot_pct"),
                             ("inside", "hyperextension_inside_pct", "overshoot_inside_pct")):
        v, t_on = summary.get(key), onsets.get(side)
        if not isinstance(v, (int, float)) or abs(v) > ZERO_FLARE or t_on is None:
            continue   # not 0, or a margin that is never activated (no activation, sector's far side)
        if isinstance(t_end, (int, float)) and t_end < t_on:
            out[key] = (f"0 by construction: the run ended at t = {t_end:.3g} s, before this "
                        f"margin's activation onset at {t_on:.3g} s, so it had no time to flare")
        elif t_on <= 0.0:
            out[key] = ("0 by construction: this margin fires at t = 0 from rest and its tension "
                        "pulls it inward at once, so nothing flares ahead of its contraction; "
                        f"its swing outward afterwards is {other}")
        else:
            out[key] = (f"0: this margin did not move outward between its onset at {t_on:.3g} s "
                        f"and its deepest contraction; its largest outward excursion is {other}")
    return out


def onsets_for(activation) -> dict:
    """Each side's activation onset (s): 0 for the pacemaker's margin, the far-side time for the
    one opposite; a side that never fires (no activation; the ``sector`` pattern's far side) is
    left out."""
    if activation is None:
        return {}
    far = activation.far_side_time()
    return {"inside": 0.0, **({"outside": float(far)} if math.isfinite(far) else {})}


class BellProbe(MarginExtremes):
    """Turn angles, margin excursions, centroid, circulations (bell and bell_section)."""

    name = "bell"

    def __init__(self, model, *, radius: float, pacemaker_angle: float, probe_every: int,
                 circulation_radius: float, circulation_exclusion: float, kernel_support: float,
                 circulation_delay: float):
        b = model.body
        data = b.body_data
        mn = data.margin_nodes
        self.grid = model.grid
        self.r = radius
        w = b.mesh.node_volumes / b.mesh.node_volumes.sum()
        self.frame = bm.BellFrame(b.x.astype(np.float64), w, data.apex, mn["index"], mn["angle"],
                                  pacemaker_angle, self.r)
        act = b.activation
        self._init_extremes(probe_every, act)
        self.circ_radius = circulation_radius * self.r
        self.exclusion = circulation_exclusion * 0.5 * kernel_support * max(self.grid.h)
        self._init_cycles(act, circulation_delay)
        self.c0 = self.frame.C0.copy()
        self.axis0 = self.frame.axis_rest.copy()

    # ---------------------------------------------------------------- protocol
    def excursions(self, x) -> dict:
        return self.frame.excursions(x)

    def row(self, model, fields):
        x = fields.body_x
        R = self.frame.rotation(x)
        c = bm.centroid(x, self.frame.w)
        e = self._sample(x, model.t)
        gam = bm.stopping_circulations(model.state.u, self.grid, x, self.frame, self.circ_radius,
                                       self.exclusion, plane=fields.turn_plane)
        out = {"turn_angle_deg": self.frame.turn_angle_deg(x, R),
               "axis_turn_deg": self.frame.axis_turn_deg(x)}
        for k, name in enumerate("xyz"[: self.frame.dim]):
            out[f"centroid_{name}"] = float(c[k])
        out["swim_distance_axial"] = float(np.dot(c - self.c0, self.axis0))
        out.update({"margin_inside_pct": 100.0 * e["inside"], "margin_outside_pct": 100.0 * e["outside"],
                    "circulation_inside": gam["inside"], "circulation_outside": gam["outside"]})
        return out

    def tension_fraction(self, t: float) -> float:
        """The far side's activation level at time t (its tension / its peak tension)."""
        a = self.activation
        if a is None:
            return 0.0
        far = a.far_side_time()
        return float(a.level(t, far if math.isfinite(far) else 0.0))

    def summary(self, model, rows):
        x = model.body.x.astype(np.float64)
        c = bm.centroid(x, self.frame.w)
        t_end = max(model.t, 1e-300)
        axial = float(np.dot(c - self.c0, self.axis0))
        out = {"turn_angle_deg": self.frame.turn_angle_deg(x),
               "axis_turn_deg": self.frame.axis_turn_deg(x),
               **self.extremes_summary(),
               "swim_speed": float(np.linalg.norm(c - self.c0) / t_end),
               "swim_distance_axial": axial,
               "swim_speed_axial": axial / t_end}
        r = self._circulation_row(rows, out)
        if r is not None:
            if r["circulation_inside"] > 0:
                out["circulation_ratio"] = r["circulation_outside"] / r["circulation_inside"]
            out["circulation_tension_fraction"] = self.tension_fraction(r["t"])
        if self.period and rows:
            out["turn_angle_per_cycle_deg"] = self._per_cycle(rows, "turn_angle_deg")
            out["axis_turn_per_cycle_deg"] = self._per_cycle(rows, "axis_turn_deg")
            out["swim_distance_per_cycle"] = self._per_cycle(rows, "swim_distance_axial")
            self._stroke_and_drift(rows, out)
        return out


class RingProbe(MarginExtremes):
    """Margin excursions of the top-view margin ring (``shape = "ring"``), the reduced 2D
    mode's resonance study: the radial distance of the mid-wall node at the pacemaker
    (inside) and opposite it (outside) from the ring's centroid, ``(rho(t) - rho(0)) / r``
    (a rigid motion changes neither).  Summary ``hyperextension_pct`` (the flare ahead of the
    contraction), ``contraction_pct``, ``overshoot_pct`` (whole-run outward maximum) and their
    ``*_inside_pct`` as for the bell."""

    name = "ring"

    def __init__(self, model, *, radius: float, pacemaker_angle: float, probe_every: int):
        b = model.body
        mn = b.body_data.margin_nodes
        self.r = radius
        self.w = b.mesh.node_volumes / b.mesh.node_volumes.sum()
        theta_p = pacemaker_angle
        idx, ang = np.asarray(mn["index"], dtype=int), np.asarray(mn["angle"], dtype=float)
        self.nodes = {"inside": int(idx[np.argmin(np.abs(wrap_angle(ang - theta_p)))]),
                      "outside": int(idx[np.argmin(np.abs(wrap_angle(ang - theta_p - math.pi)))])}
        x = b.x.astype(np.float64)
        c = bm.centroid(x, self.w)
        self.rho0 = {k: float(np.linalg.norm(x[n] - c)) for k, n in self.nodes.items()}
        self._init_extremes(probe_every, b.activation)

    def excursions(self, x) -> dict:
        c = bm.centroid(x, self.w)
        return {k: (float(np.linalg.norm(x[n] - c)) - self.rho0[k]) / self.r for k, n in self.nodes.items()}

    def row(self, model, fields):
        e = self._sample(fields.body_x, model.t)
        return {"margin_inside_pct": 100.0 * e["inside"], "margin_outside_pct": 100.0 * e["outside"]}

    def summary(self, model, rows):
        return self.extremes_summary()


class WaveSpeedProbe(Probe):
    """Arrival of the deformation around the margin for the ``sector`` pattern (see module doc)."""

    name = "wave_speed"
    N_NODES = 65

    def __init__(self, model, *, radius: float, pacemaker_angle: float, probe_every: int,
                 arrival_threshold: float, sector_fraction: float, shear_modulus: float, density: float):
        b = model.body
        mn = b.body_data.margin_nodes
        idx = np.asarray(mn["index"], dtype=int)
        ang = np.asarray(mn["angle"], dtype=float)
        self.theta_p = pacemaker_angle
        rel = np.abs(wrap_angle(ang - self.theta_p))
        # one side of the symmetric problem, N_NODES nodes from the sector centre to the opposite point
        want = np.linspace(0, math.pi, self.N_NODES)
        pick = [int(np.argmin(np.abs(rel - w) + 1e-9 * np.arange(len(rel)))) for w in want]
        self.nodes = idx[pick]
        self.rel = rel[pick]
        self.X0 = b.x[self.nodes].astype(np.float64).copy()
        self.r = radius
        self.sample_every = probe_every
        self.thr = arrival_threshold
        self.sector_half = sector_fraction * math.pi
        self.mu, self.rho = shear_modulus, density
        self.t, self.disp = [], []

    def sample(self, model):
        d = np.linalg.norm(model.body.x[self.nodes].astype(np.float64) - self.X0, axis=1)
        self.t.append(model.t)
        self.disp.append(d)

    def row(self, model, fields):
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
        arrs = {f: (arr if f == 1.0 else self.arrivals(self.thr * f)) for f in THRESHOLD_FACTORS}
        alt = [arrs[f][-1] for f in (0.5, 2.0)]
        vals = [tp] + [a for a in alt if math.isfinite(a)]
        out["passage_time_thresholds"] = {"x0.5": alt[0], "x1": tp, "x2": alt[1]}
        out["passage_time_spread"] = float((max(vals) - min(vals)) / tp)
        recorded = [self.r * math.pi / v for v in vals if v > 0]
        out["wave_speed_recorded_min"] = float(min(recorded))
        out["wave_speed_recorded_max"] = float(max(recorded))
        fronts = {f: self.front_speed(a) for f, a in arrs.items()}
        if fronts[1.0] is not None:
            out["wave_speed_front"] = fronts[1.0]
            got = [v for v in fronts.values() if v is not None]
            out["wave_speed_front_thresholds"] = {f"x{f:g}": fronts[f] for f in THRESHOLD_FACTORS}
            out["wave_speed_front_min"] = float(min(got))
            out["wave_speed_front_max"] = float(max(got))
        return out

    def front_speed(self, arr) -> float | None:
        """Offset-free front speed: the slope ds/dt of the least-squares line s = c (t - t0)
        through (arrival time, arc distance s = r |theta - theta_p|) over the probed nodes outside
        the loaded sector; None with fewer than 3 arrivals."""
        sel = (self.rel > self.sector_half) & np.isfinite(arr)
        if sel.sum() < 3:
            return None
        return float(np.polyfit(arr[sel], self.r * self.rel[sel], 1)[0])

    def get_state(self):
        return {"t": self.t, "disp": [list(map(float, d)) for d in self.disp]}

    def set_state(self, s):
        if s:
            self.t = list(s["t"])
            self.disp = [np.asarray(d) for d in s["disp"]]


def _bell(case, model, dt):
    from ..coupling.delta import get_kernel

    d = case.diagnostics
    return BellProbe(model, radius=case.body.radius, pacemaker_angle=case.activation.pacemaker_angle,
                     probe_every=d.probe_every, circulation_radius=d.circulation_radius,
                     circulation_exclusion=d.circulation_exclusion,
                     kernel_support=get_kernel(case.body.kernel).support,
                     circulation_delay=d.circulation_delay)


def _ring(case, model, dt):
    if case.activation.pattern not in ("uniform", "bidirectional"):
        return None
    return RingProbe(model, radius=case.body.radius, pacemaker_angle=case.activation.pacemaker_angle,
                     probe_every=case.diagnostics.probe_every)


def _wave_speed(case, model, dt):
    if case.activation.pattern != "sector":
        return None
    return WaveSpeedProbe(model, radius=case.body.radius, pacemaker_angle=case.activation.pacemaker_angle,
                          probe_every=case.diagnostics.probe_every,
                          arrival_threshold=case.diagnostics.arrival_threshold,
                          sector_fraction=case.activation.sector_fraction,
                          shear_modulus=shear_modulus(case), density=case.fluid.density)


CIRCULATION_KEYS = {
    "circulation_delay": Key("float", 0.5, "circulation measured this long after the wave reaches the far side",
                             unit="s", min=0),
    "circulation_radius": Key("float", 0.5, "stopping-vortex circulation: disc radius about the margin, "
                              "fraction of body.radius", gt=0, max=2),
    "circulation_exclusion": Key("float", 2.0, "stopping-vortex circulation: points closer to the solid than "
                                 "this many kernel radii are left out (the wall's own shear layer)", min=0),
}
PROBES.register(ProbeEntry("bell", "turn angles, margin excursions, swimming, stopping-vortex circulations",
                           _bell, keys={**CIRCULATION_KEYS, "probe_every": PROBE_EVERY}))
PROBES.register(ProbeEntry("ring", "margin excursions of the top-view ring", _ring,
                           keys={"probe_every": PROBE_EVERY}))
PROBES.register(ProbeEntry("wave_speed", "arrival of the deformation round the margin (sector pattern)",
                           _wave_speed, keys={"arrival_threshold": Key(
                               "float", 0.05, "wave arrival: fraction of the peak margin displacement of the run",
                               gt=0, max=1), "probe_every": PROBE_EVERY}))
