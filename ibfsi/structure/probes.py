"""Diagnostics of a structure coupled to the fluid (the probe protocol is :mod:`ibfsi.probe`).

Rows: the tip's deflection along the rod's normal and along its axis (from the reference),
the marker-structure gap and the markers' slip from the fluid in one step (both in grid cells;
:mod:`ibfsi.coupling.penalty`), the clamp's reaction (force along the rod's axis and
normal and moment; per unit depth in 2D) and the structure's kinetic + strain energy.

Summary: ``max_gap_over_h``; ``tip_amplitude`` (largest |deflection|); ``tip_frequency_hz``
from the tip's deflection sampled every step: the mean spacing of its successive downward
crossings of the mean, each located by linear interpolation (None with fewer than two).
"""

from __future__ import annotations

import math

import numpy as np

from ..probe import ALWAYS, PROBES, Probe, ProbeEntry


def crossing_frequency(t, y) -> float | None:
    t, y = np.asarray(t, float), np.asarray(y, float)
    if len(t) < 4:
        return None
    z = y - 0.5 * (y.max() + y.min())
    idx = np.flatnonzero((z[:-1] > 0) & (z[1:] <= 0))
    if len(idx) < 2:
        return None
    tc = t[idx] + (t[idx + 1] - t[idx]) * z[idx] / (z[idx] - z[idx + 1])
    return float(1.0 / np.mean(np.diff(tc)))


class StructureProbe(Probe):
    name = "structure"
    sample_every = 1

    def __init__(self, model):
        self.pc = model.structure
        self.rod = self.pc.st.rod
        self.t: list[float] = []
        self.tip: list[float] = []
        self.core = getattr(self.pc.st, "core", None)
        self.core_track: list[list[float]] = []     # (X, Y, Theta) each step (summary)
        self.period = None
        act = self.pc.ga.actuation
        if act is not None:
            from .actuation import WAVEFORMS

            periodic = [d for d in act.drives() if WAVEFORMS[d["waveform"]].periodic]
            self.period = 1.0 / periodic[0]["frequency"] if periodic else None
        self.linkage = getattr(self.pc.ga, "linkage", None)
        self.power: list[float] = []              # the linkage's power each step (summary)
        if self.linkage is not None and self.period is None:
            from .actuation import WAVEFORMS

            d = self.linkage.drive
            self.period = 1.0 / d["frequency"] if WAVEFORMS[d["waveform"]].periodic else None

    def core_state(self) -> np.ndarray:
        """(X, Y, Theta, U, V, Omega) of the core's centre, rod-plane components from its
        reference position (so X, Y are its displacement plus the reference centre); with arms
        (:class:`ibfsi.structure.core.ArmedCore`), ``(X, 0, 0, U, 0, 0)``: its displacement and
        velocity along the core's axis."""
        ga, n = self.pc.ga, self.rod.ndof
        if not self.core.turns:
            return np.array([ga.q[-1], 0.0, 0.0, ga.v[-1], 0.0, 0.0])
        return np.concatenate([ga.q[n:n + 3], ga.v[n:n + 3]])

    def _core_row(self) -> dict:
        st, ga = self.pc.st, self.pc.ga
        X, Y, th, U, V, W = self.core_state()
        c = st.core_box(ga.q)
        names = ("x", "y") if len(c) == 2 else ("x", "z")
        ref = np.pad(self.core.reference(), (0, 2)) if not self.core.turns else self.core.reference()
        out = {f"core_{names[0]}": float(c[0]), f"core_{names[1]}": float(c[-1]),
               "core_displacement_axial": float(X - ref[0]), "core_displacement_normal": float(Y - ref[1]),
               "core_pitch_deg": float(np.degrees(th)), "core_velocity_axial": float(U),
               "core_velocity_normal": float(V), "core_pitch_rate": float(W)}
        for key, f in (("fluid", self.pc.core_fluid_load()), ("rod", ga.reaction.get("core_structure")),
                       ("support", ga.reaction.get("core_support"))):
            f = np.zeros(3) if f is None else np.pad(f, (0, 3 - len(f)))   # arms: the axial force only
            out.update({f"core_{key}_force_axial": float(f[0]), f"core_{key}_force_normal": float(f[1]),
                        f"core_{key}_moment": float(f[2])})
        return out
    def _tip(self, q):
        d = self.rod.positions(self.pc.st.rod_local(q))[-1] - self.rod.X0[-1]
        return float(d[1]), float(d[0])

    def arm_tip_spread(self, q) -> float:
        """With arms: the largest difference between the arms' tip deflections along their own
        normals, from their carried roots (0 for arms that move alike: a symmetry check)."""
        st = self.pc.st
        w = [q_k[-2] - self.rod.X0[-1, 1] for q_k in (st.arm_local(q, k) for k in range(st.n_arms))]
        return float(max(w) - min(w))

    def sample(self, model):
        self.t.append(model.t)
        self.tip.append(self._tip(self.pc.ga.q)[0])
        if self.core is not None:
            self.core_track.append(self.core_state()[:3].tolist())
        if self.linkage is not None:
            self.power.append(self.linkage.now(self.pc.ga.q, self.pc.ga.v, model.t)["linkage_power"])

    def row(self, model, fields):
        ga = self.pc.ga
        w, u = self._tip(ga.q)
        out = {"tip_deflection": w, "tip_axial": u, "gap_over_h": self.pc.gap, "slip_over_h": self.pc.slip,
               "structure_energy": ga.energy()}
        R = ga.reaction.get("root")
        if R is not None:
            out.update(reaction_axial=float(R[0]), reaction_normal=float(R[1]), reaction_moment=float(R[2]))
        if self.core is not None:
            out.update(self._core_row())
            if self.pc.st.n_arms > 1:
                out["arm_tip_spread"] = self.arm_tip_spread(ga.q)
        if self.linkage is not None:
            out.update(self.linkage.now(ga.q, ga.v, model.t))
        return out

    def summary(self, model, rows):
        out = rod_summary(rows, self.t, self.tip, self.pc)
        if self.core is not None:
            ref = self.core.reference() if self.core.turns else np.zeros(3)
            out.update(core_summary(self.t, self.core_track, ref, self.period))
            if self.pc.st.n_arms > 1:
                out["max_arm_tip_spread"] = max(abs(r["arm_tip_spread"]) for r in rows)
        if self.linkage is not None:
            out["linkage_work_per_cycle"] = linkage_work_per_cycle(self.t, self.power, self.period)
        return out

    def get_state(self):
        out = {"t": self.t, "tip": self.tip}
        if self.core is not None:
            out["core_track"] = self.core_track
        if self.linkage is not None:
            out["linkage_power"] = self.power
        out["mobility_updates"] = int(getattr(self.pc, "mobility_updates", 0))
        return out

    def set_state(self, state):
        self.t, self.tip = list(state["t"]), list(state["tip"])
        if hasattr(self.pc, "mobility_updates"):   # the count goes on over a resume (older
            # checkpoints: from 0); the resume's own recomputation of the mobility is counted
            self.pc.mobility_updates = int(state.get("mobility_updates", 0))
        self.core_track = [list(map(float, r)) for r in state.get("core_track", [])]
        self.power = [float(p) for p in state.get("linkage_power", [])]


def rod_summary(rows, t, tip, pc) -> dict:
    """The summary every coupled rod reports: the largest gap and slip, the tip's amplitude and
    crossing frequency, and the implicit coupling's dense mobility computations (their count
    sets the cost)."""
    return {"max_gap_over_h": max(r["gap_over_h"] for r in rows),
            "max_slip_over_h": max(r["slip_over_h"] for r in rows),
            "tip_amplitude": max(abs(r["tip_deflection"]) for r in rows),
            "tip_frequency_hz": crossing_frequency(t, tip),
            "mobility_updates": int(getattr(pc, "mobility_updates", 0))}


def linkage_work_per_cycle(t, power, period) -> list | None:
    """The linkage's work on the arms over each whole drive period from t = 0,
    ``W_k = int_{kT}^{(k+1)T} P dt`` (the trapezoidal rule over the steps' samples, the
    period's ends interpolated linearly); None without a periodic drive or a whole period."""
    if period is None or len(t) < 2:
        return None
    t, p = np.concatenate([[0.0], np.asarray(t, float)]), np.concatenate([[0.0], np.asarray(power, float)])
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))])
    n = int(math.floor(t[-1] / period + 1e-9))
    if n < 1:
        return None
    W = np.interp(np.arange(n + 1) * period, t, cum)
    return [float(x) for x in np.diff(W)]


PERIODIC_TOL = 0.02     # successive cycles' mean speeds within 2 % (of the last): periodic


def core_summary(t, track, ref, period, tol: float = PERIODIC_TOL) -> dict:
    """A core's net motion over the run and, with a periodic drive of period ``T``, its mean
    speed per cycle ``U_k = (X(t_k + T) - X(t_k)) / T`` (along the rod's reference axis and its
    normal; with arms, along the core's axis, the normal part 0; ``t_k = k T`` from the start, X interpolated linearly between steps).  The motion
    is *periodic* from the first cycle k after which every next cycle's ``U`` is within ``tol``
    of the one before (relative to the last cycle's |U|, or to 1e-12 m/s if that is smaller);
    ``core_speed_axial``/``_normal`` are the means over the periodic cycles (over the last
    cycle if it never became periodic, then ``core_periodic`` is false) and
    ``core_cycles_to_periodic`` is k."""
    t = np.asarray(t, float)
    tr = np.asarray(track, float).reshape(-1, 3)
    if len(tr) == 0:
        return {}
    out = {"core_net_displacement_axial": float(tr[-1, 0] - ref[0]),
           "core_net_displacement_normal": float(tr[-1, 1] - ref[1]),
           "core_final_pitch_deg": float(np.degrees(tr[-1, 2])),
           "core_max_displacement": float(np.max(np.hypot(tr[:, 0] - ref[0], tr[:, 1] - ref[1])))}
    if period is None or len(t) < 2:
        return out
    ts = np.concatenate([[0.0], t]) if t[0] > 0 else t
    xs = np.vstack([ref[:2], tr[:, :2]]) if t[0] > 0 else tr[:, :2]
    n_cyc = int(np.floor((ts[-1] + 1e-9 * period) / period))
    if n_cyc < 1:
        return out
    tk = period * np.arange(n_cyc + 1)
    Xk = np.stack([np.interp(tk, ts, xs[:, 0]), np.interp(tk, ts, xs[:, 1])], axis=1)
    U = np.diff(Xk, axis=0) / period                           # (n_cyc, 2)
    speed = np.hypot(U[:, 0], U[:, 1])
    scale = max(speed[-1], 1e-12)
    ok = np.hypot(*(np.diff(U, axis=0)).T) <= tol * scale if n_cyc > 1 else np.zeros(0, bool)
    k = n_cyc - 1
    while k > 0 and ok[k - 1]:
        k -= 1
    periodic = k < n_cyc - 1
    use = U[k:] if periodic else U[-1:]
    out.update(core_speed_axial=float(use[:, 0].mean()), core_speed_normal=float(use[:, 1].mean()),
               core_periodic=bool(periodic), core_cycles_to_periodic=int(k) if periodic else None,
               core_cycles=n_cyc)
    return out


class HeldProbe(Probe):
    """A held body: its drag (the sum of its tie forces; per unit depth in 2D), the fluid's mean
    (superficial) velocity over the box, and the drag normalised as the periodic-array results
    are: 2D ``F / (mu U)`` (Sangani & Acrivos 1982), 3D ``K = F / (6 pi mu a U)`` (Zick & Homsy
    1982), along the driving force's direction."""

    name = "held"

    def __init__(self, model, case):
        self.pc = model.structure
        self.mu = case.fluid.viscosity
        self.a = case.structure.radius
        self.axisymmetric = model.grid.axisymmetric
        d = np.asarray(case.structure.driving_force or np.eye(model.grid.dim)[0], float)
        self.e = d / np.linalg.norm(d)
        self.last_two = [math.nan, math.nan]     # axisymmetric: the last two steps' axial force
        self.sample_every = 1 if self.axisymmetric else 0

    def sample(self, model):
        if self.axisymmetric:
            self.last_two = [self.last_two[1], -2 * math.pi * float(self.pc.F[:, 1].sum())]

    def get_state(self):
        return {"last_two": list(self.last_two)} if self.axisymmetric else {}

    def set_state(self, state):
        self.last_two = [float(v) for v in state.get("last_two", [math.nan, math.nan])]

    def row(self, model, fields):
        if self.axisymmetric:
            return self._row_axisymmetric(model)
        F = -self.pc.F.sum(axis=0)          # on the body: the ties pull the fluid by +F
        U = np.array([float(model.state.u[a].mean()) for a in range(model.grid.dim)])
        Fe, Ue = float(F @ self.e), float(U @ self.e)
        out = {"drag": Fe, "mean_velocity": Ue, "gap_over_h": self.pc.gap}
        if Ue != 0 and self.mu > 0:
            out["drag_number"] = Fe / (self.mu * Ue) if model.grid.dim == 2 else Fe / (6 * np.pi * self.mu * self.a * Ue)
        return out

    def _row_axisymmetric(self, model):
        """A sphere on the axis of a pipe: its axial force ``2 pi sum F_z`` (N; the ties' forces
        are per radian), the fluid's velocity relative to the body, ``U = Q / (pi R^2) - V`` (the
        cross-section mean less the body's velocity; Q = 0 and U = -V for a sphere moving along a
        closed pipe), and ``K = F . e_U / (6 pi mu a |U|)``: the drag over Stokes's, the wall
        correction of Haberman & Sayre (1958) for the moving sphere.  No correction for the held
        flux's uniform force density g: inside the body it is the gradient of the linear part of
        the physical pressure, whose push ``g V_body`` on the body is part of its drag (the ties
        hold the interior fluid, so their sum is the whole traction of the outside fluid)."""
        fl, pc = model.fluid, self.pc
        Fz = -2 * np.pi * float(pc.F[:, 1].sum())          # on the body (N)
        R = model.grid.length[0]
        Q = fl.flux(model.state.u)
        U = Q / (np.pi * R * R) - float(pc.V[1])
        Fe = Fz * (np.sign(U) if U != 0 else 1.0)
        a, b = self.last_two
        change = abs(b - a) / abs(b) if b and math.isfinite(a) else math.nan
        out = {"drag": Fe, "mean_velocity": U, "flux": Q,
               "pressure_gradient": float(getattr(fl, "pressure_gradient", 0.0)), "gap_over_h": pc.gap,
               "drag_step_change": change}
        if U != 0 and self.mu > 0:
            out["drag_number"] = Fe / (6 * np.pi * self.mu * self.a * abs(U))
        return out

    def summary(self, model, rows):
        last = rows[-1]
        n = max(2, len(rows) // 10)
        tail = [r.get("drag_number") for r in rows[-n:] if r.get("drag_number") is not None]
        extra = {}
        if self.axisymmetric:   # the ties' force alternates from step to step (coupling/penalty.py)
            extra["drag_step_change"] = last.get("drag_step_change")
        return {**extra, "drag_number": last.get("drag_number"), "drag": last["drag"],
                "mean_velocity": last["mean_velocity"],
                "drag_number_change_last_tenth": (max(tail) - min(tail)) / abs(tail[-1]) if tail else None,
                "max_gap_over_h": max(r["gap_over_h"] for r in rows)}


def _build(case, model, dt):
    pc = getattr(model, "structure", None)
    if pc is None:
        return None
    if getattr(pc, "spatial", False):         # a strip on a free core (ibfsi.coupling.spatial_penalty)
        from .free_core_probes import FreeCoreProbe

        return FreeCoreProbe(model)
    return HeldProbe(model, case) if pc.held else StructureProbe(model)


PROBES.register(ProbeEntry(
    "structure", "a coupled structure: tip deflection, marker gap, clamp reaction and energy of a "
    "rod; drag and mean velocity past a held body",
    build=_build, scope=ALWAYS))
