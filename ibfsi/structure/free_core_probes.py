"""Diagnostics of a strip on a free core (``core_freedom = "free"``; ibfsi.coupling.spatial_penalty),
the same names as the planar core's (ibfsi.structure.probes) where they mean the same, in the
frame of the body's reference: ``axial`` along the strip's reference axis, ``normal`` along its
bending normal, ``width`` along its width (d3 = axis x normal).

Rows: the tip's deflection from the root the core carries (in the core's frame, along the
reference normal and axis), gap and slip, the structure's energy; the core's centre in the box,
its displacement, velocity, its rotation (the rotation vector's components along the three axes,
deg: ``pitch`` about the width axis, as the planar core's, ``roll`` about the axis, ``yaw`` about
the normal) and angular velocity (box frame), and the fluid's force and moment on it.

Summary: the planar core's (``core_summary``: net displacement, mean speed per drive cycle along
the axis and the normal once periodic, the cycles it took), ``core_net_displacement_width`` and
``core_final_rotation_deg`` (the total angle turned).
"""

from __future__ import annotations

import numpy as np

from ..probe import Probe
from .probes import core_summary, rod_summary
from scipy.spatial.transform import Rotation


class FreeCoreProbe(Probe):
    name = "structure"
    sample_every = 1

    def __init__(self, model):
        self.pc = model.structure
        dyn = self.pc.ga
        self.dyn = dyn
        R0 = dyn.rod.R0[0]
        self.e = {"axial": R0[:, 0], "normal": R0[:, 1], "width": R0[:, 2]}
        self.X_ref = np.asarray(self.pc.st.core_center, float)
        self.t: list[float] = []
        self.tip: list[float] = []
        self.core_track: list[list[float]] = []
        self.period = None
        act = dyn.actuation
        if act is not None:
            from .actuation import WAVEFORMS

            periodic = [d for d in act.drives() if WAVEFORMS[d["waveform"]].periodic]
            self.period = 1.0 / periodic[0]["frequency"] if periodic else None

    def _tip(self):
        d = self.pc.carried_displacement()[-1]
        return float(d @ self.e["normal"]), float(d @ self.e["axial"])

    def _rotation(self) -> np.ndarray:
        """The core's rotation vector (any angle up to pi; scipy's, robust near pi)."""
        return Rotation.from_matrix(self.dyn.Rc).as_rotvec()

    def _track(self) -> list[float]:
        dX = self.dyn.X - self.X_ref
        return [float(dX @ self.e["axial"]), float(dX @ self.e["normal"]),
                float(self._rotation() @ self.e["width"])]

    def sample(self, model):
        self.t.append(model.t)
        self.tip.append(self._tip()[0])
        self.core_track.append(self._track())

    def row(self, model, fields):
        dyn, pc = self.dyn, self.pc
        w, u = self._tip()
        out = {"tip_deflection": w, "tip_axial": u, "gap_over_h": pc.gap, "slip_over_h": pc.slip,
               "structure_energy": dyn.energy()}
        X, V = dyn.X, dyn.vz[:3]
        out.update(core_x=float(X[0]), core_y=float(X[1]), core_z=float(X[2]))
        rot = self._rotation()
        omega = dyn.Rc @ dyn.vz[3:6]                          # box frame
        f = pc.core_fluid_load()
        for k, (e, turn) in {"axial": (self.e["axial"], "roll"), "normal": (self.e["normal"], "yaw"),
                             "width": (self.e["width"], "pitch")}.items():
            out[f"core_displacement_{k}"] = float((X - self.X_ref) @ e)
            out[f"core_velocity_{k}"] = float(V @ e)
            out[f"core_{turn}_deg"] = float(np.degrees(rot @ e))
            out[f"core_{turn}_rate"] = float(omega @ e)
            out[f"core_fluid_force_{k}"] = float(f[:3] @ e)
            out[f"core_fluid_moment_{turn}"] = float(f[3:] @ e)
        out["core_fluid_moment"] = out["core_fluid_moment_pitch"]     # the planar core's name
        return out

    def summary(self, model, rows):
        out = rod_summary(rows, self.t, self.tip, self.pc)
        out.update(core_summary(self.t, self.core_track, np.zeros(3), self.period))
        out["core_net_displacement_width"] = float((self.dyn.X - self.X_ref) @ self.e["width"])
        out["core_final_rotation_deg"] = float(np.degrees(np.linalg.norm(self._rotation())))
        return out

    def get_state(self):
        return {"t": self.t, "tip": self.tip, "core_track": self.core_track,
                "mobility_updates": int(getattr(self.pc, "mobility_updates", 0))}

    def set_state(self, state):
        self.t, self.tip = list(state["t"]), list(state["tip"])
        self.pc.mobility_updates = int(state.get("mobility_updates", 0))
        self.core_track = [list(map(float, r)) for r in state.get("core_track", [])]
