"""Outputs of a driven structure: what a roboticist sizing an actuator asks for (probe
``drive``; the probe protocol is :mod:`ibfsi.probe`).

Sampled every step: the drives' voltages (an antagonistic drive's two halves each), the normal
deflection (from the reference) of the tip and of each named point (``[[structure.point]]``,
linear between the rod's nodes by arc length), the clamp's reaction along the rod's axis and
the actuators' mechanical power on the structure ``P = -f_a(q) . v`` (:meth:`ibfsi.structure.rod.PlanarRod.active_force`).

Summary, over the **analysis window**: the whole periods of the first periodic drive that fit in
``[max(ramp_up, t_end / 2), t_end]`` (the second half of the run lets the start's transient
decay; at least one period, else these metrics are None).  A signal ``y`` there is split by
least squares into a slow part and the drive's periodic part (:func:`periodic_part`),

    y(t) ~ c0 + c1 s + c2 s^2 + sum_{k=1..3} (a_k sin k phi + b_k cos k phi),   phi = 2 pi f t + phase,

``s`` the time from the window's centre: a mode much slower than the drive, which the start
excites and which has not decayed in the window (the clamped DEA fish's first mode in water has a
30 s period against its 4 s drive), is the quadratic; the steady oscillation is the harmonics.

* ``<point>_peak_to_peak`` (``tip_peak_to_peak`` always): max - min over one period of the
  normal deflection's periodic part, m; ``<point>_peak_to_peak_raw``: max - min of the samples;
* ``tip_lab_peak_to_peak`` (with a core, ``structure.core_radius``): the same for the tip's
  normal displacement in the box's frame (the rod plane's fixed axes), not from the carried
  root: the tail's lateral excursion that a camera above a tethered fish sees and that its
  Strouhal number ``St = f A / U`` uses (``tip_peak_to_peak`` is then the bending from the
  moving, pitching root);
* ``drive_drift``: the tip's slow part's range over the window / ``tip_peak_to_peak`` (how far
  the window is from a periodic steady state: 0 there);
* ``thrust_mean``, ``thrust_oscillation``: the mean of the samples and the peak to peak of the
  periodic part of the clamp's reaction along the rod's axis, N (positive pushes the clamp from
  the tip towards the root: a fish's forward thrust when its head is the root; a 2D run's force
  is that of the strip's width);
* ``actuator_work_per_cycle``: ``int P dt`` over the window / its periods, J;
* ``tip_phase_deg``: the phase of the tip deflection's component at the drive frequency against
  the drive, ``w_tip ~ sin(2 pi f t + phase_drive + tip_phase)``, by least squares over the
  window, in (-180, 180] (0 or 180 well below resonance, about -90 or 90 at it);
* ``drive_frequency_hz``, ``drive_window_periods``, ``drive_window_start``.
"""

from __future__ import annotations

import math

import numpy as np

from ..probe import ALWAYS, PROBES, Probe, ProbeEntry
from .actuation import WAVEFORMS, voltage


def _trapezoid(y, x) -> float:
    y, x = np.asarray(y, float), np.asarray(x, float)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def periodic_part(t, y, frequency: float, phase_deg: float = 0.0, harmonics: int = 3):
    """Least-squares split of ``y(t)`` over a window into a quadratic (slow) part and the
    drive's first ``harmonics`` harmonics; returns ``(peak_to_peak of the periodic part over one
    period, range of the slow part over the window, (a_1, b_1))``."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    s = t - 0.5 * (t[0] + t[-1])
    w = 2 * math.pi * frequency
    ph = w * t + math.radians(phase_deg)
    cols = [np.ones_like(s), s, s * s]
    for k in range(1, harmonics + 1):
        cols += [np.sin(k * ph), np.cos(k * ph)]
    A = np.stack(cols, axis=1)
    scale = np.max(np.abs(A), axis=0)
    scale[scale == 0] = 1.0
    c, *_ = np.linalg.lstsq(A / scale, y, rcond=None)
    c = c / scale
    fine = np.linspace(0.0, 2 * math.pi, 721)
    per = sum(c[3 + 2 * (k - 1)] * np.sin(k * fine) + c[4 + 2 * (k - 1)] * np.cos(k * fine)
              for k in range(1, harmonics + 1))
    slow = c[0] + c[1] * s + c[2] * s * s
    return float(per.max() - per.min()), float(slow.max() - slow.min()), (float(c[3]), float(c[4]))


def _point_weights(rod, s: float) -> tuple[int, int, float]:
    """Nodes (i, i + 1) and the weight of i + 1 at arc length ``s`` of the reference rod."""
    arc = rod.arc_length()
    i = int(np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(arc) - 2))
    w = (s - arc[i]) / (arc[i + 1] - arc[i])
    return i, i + 1, float(np.clip(w, 0.0, 1.0))


def analysis_window(t_last: float, frequency: float, ramp_up: float, t_end: float):
    """The drive's analysis window: the whole periods ``T = 1 / frequency`` that end at the last
    sample ``t_last`` and start no earlier than ``max(ramp_up, t_end / 2)``; ``(start, periods)``,
    or None if not one whole period fits.  (One rule for the probes' summaries and the tools'
    tables, tools/drive_sweep_table.py and tools/swim_sweep_table.py.)"""
    T = 1.0 / frequency
    start_min = max(ramp_up, 0.5 * t_end)
    periods = int(math.floor((t_last - start_min) / T + 1e-4))   # t_end written to 6-7 digits
    if periods < 1:
        return None
    return t_last - periods * T, periods


class DriveProbe(Probe):
    name = "drive"
    sample_every = 1

    def __init__(self, model, case):
        self.pc = model.structure
        self.ga = self.pc.ga
        self.rod = self.pc.st.rod
        self.act = self.ga.actuation
        s = case.data["structure"]
        self.points = [("tip", (self.rod.n - 2, self.rod.n - 1, 1.0))]
        self.points += [(p["name"], _point_weights(self.rod, p["arc_length"])) for p in s["point"]]
        self.lab = getattr(self.pc.st, "core", None) is not None or getattr(self.pc, "spatial", False)
        #          (the tip in the box's frame too, with a core)
        self.drives = self.act.drives() if self.act is not None else []
        periodic = [d for d in self.drives if WAVEFORMS[d["waveform"]].periodic]
        self.ref = periodic[0] if periodic else None
        self.t_end = case.time.t_end
        self.series: dict[str, list[float]] = {k: [] for k in self._keys()}

    def _channels(self):
        """(column, drive, half) of each voltage a layer sees: an antagonistic drive has two."""
        out = []
        for d in self.drives:
            if WAVEFORMS[d["waveform"]].halves:
                out += [(f"voltage_{d['name']}_{h}", d, h) for h in ("first", "second")]
            else:
                out.append((f"voltage_{d['name']}", d, None))
        return out

    def _keys(self):
        return ["t", "thrust", "power"] + [f"{n}_deflection" for n, _ in self.points] + \
            (["tip_lab_deflection"] if self.lab else []) + [c for c, _, _ in self._channels()]

    def _deflection(self, q, w):
        i, j, a = w
        d = (1 - a) * (q[3 * i + 1] - self.rod.X0[i, 1]) + a * (q[3 * j + 1] - self.rod.X0[j, 1])
        return float(d)

    def _now(self, model) -> dict:
        if getattr(self.pc, "spatial", False):
            return self._now_spatial(model)
        ga = self.ga
        R = ga.reaction.get("root")
        nr = self.rod.ndof
        power = -float(self.rod.active_force(ga.q[:nr]) @ ga.v[:nr]) if self.act is not None else 0.0
        out = {"t": float(model.t), "thrust": float(R[0]) if R is not None else 0.0, "power": power}
        q_local = self.pc.st.rod_local(ga.q)      # from the root carried by a core, if any
        for n, w in self.points:
            out[f"{n}_deflection"] = self._deflection(q_local, w)
        if self.lab:
            out["tip_lab_deflection"] = self._deflection(ga.q, self.points[0][1])
        for col, d, half in self._channels():
            out[col] = voltage(d, model.t, half)
        return out

    def _now_spatial(self, model) -> dict:
        """The same for a strip on a free core (ibfsi.coupling.spatial_penalty): deflections along
        the reference normal from the root the core carries (and, lab, in the box), the core's
        force on the root along its carried axis, the actuators' power."""
        pc = self.pc
        out = {"t": float(model.t), "thrust": pc.root_thrust(),
               "power": pc.actuator_power() if self.act is not None else 0.0}
        carried = pc.carried_normal_deflection()
        for n, (i, j, a) in self.points:
            out[f"{n}_deflection"] = float((1 - a) * carried[i] + a * carried[j])
        lab = pc.lab_normal_deflection()
        i, j, a = self.points[0][1]
        out["tip_lab_deflection"] = float((1 - a) * lab[i] + a * lab[j])
        for col, d, half in self._channels():
            out[col] = voltage(d, model.t, half)
        return out

    def sample(self, model):
        for k, v in self._now(model).items():
            self.series[k].append(v)

    def row(self, model, fields):
        now = self._now(model)
        now.pop("t")
        now["actuator_power"] = now.pop("power")
        return {k: v for k, v in now.items() if k != "tip_deflection"}   # the structure probe has it

    def window(self):
        """(start, periods) of the analysis window (:func:`analysis_window`), or None."""
        if self.ref is None or not self.series["t"]:
            return None
        return analysis_window(self.series["t"][-1], self.ref["frequency"], self.ref["ramp_up"], self.t_end)

    def summary(self, model, rows):
        out: dict = {"drive_frequency_hz": self.ref["frequency"] if self.ref else None}
        names = [n for n, _ in self.points] + (["tip_lab"] if self.lab else [])
        win = self.window()
        if win is None:
            out.update({f"{n}_peak_to_peak": None for n in names})
            out.update({f"{n}_peak_to_peak_raw": None for n in names})
            out["drive_drift"] = None
            out.update(thrust_mean=None, thrust_oscillation=None, actuator_work_per_cycle=None,
                       tip_phase_deg=None, drive_window_periods=0, drive_window_start=None)
            return out
        start, periods = win
        t = np.asarray(self.series["t"])
        sel = t >= start - 1e-12 * max(1.0, abs(start))
        f, phase = self.ref["frequency"], self.ref["phase"]
        tw = t[sel]
        for n in names:
            y = np.asarray(self.series[f"{n}_deflection"])[sel]
            pp, drift, ab = periodic_part(tw, y, f, phase)
            out[f"{n}_peak_to_peak"] = pp
            out[f"{n}_peak_to_peak_raw"] = float(y.max() - y.min())
            if n == "tip":
                out["drive_drift"] = drift / pp if pp > 0 else None
                a, b = ab
        th = np.asarray(self.series["thrust"])[sel]
        out["thrust_mean"] = float(np.mean(th))
        out["thrust_oscillation"] = periodic_part(tw, th, f, phase)[0]
        # the work: trapezoids of the power over the window's samples (every step)
        pw = np.asarray(self.series["power"])[sel]
        out["actuator_work_per_cycle"] = float(_trapezoid(pw, tw) / periods) if len(tw) > 1 else None
        out["tip_phase_deg"] = float(math.degrees(math.atan2(b, a)))   # a sin + b cos = r sin(ph + atan2(b, a))
        out["drive_window_periods"] = periods
        out["drive_window_start"] = float(start)
        return out

    def get_state(self):
        return {k: list(v) for k, v in self.series.items()}

    def set_state(self, state):
        self.series = {k: list(state.get(k, [])) for k in self._keys()}


def _build(case, model, dt):
    pc = getattr(model, "structure", None)
    if pc is None or pc.held or getattr(pc, "ga", None) is None:
        return None
    s = case.data["structure"]
    if pc.ga.actuation is None and not s["point"]:
        return None
    return DriveProbe(model, case)


PROBES.register(ProbeEntry(
    "drive", "a driven rod: peak-to-peak motion of the tip and named points, the clamp's mean thrust "
    "and its oscillation, the actuators' work per cycle, the tip's phase against the drive",
    build=_build, scope=ALWAYS))
