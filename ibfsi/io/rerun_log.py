"""rerun recording (``recording.rrd``) of a run: open with ``rerun recording.rrd``.

Logged on the ``sim_time`` timeline (seconds):
* ``body/mesh``: the solid's surface (2D: its triangles in the z = 0 plane; 3D: the
  boundary triangles, with only the boundary nodes' positions logged per frame)
  coloured by active tension (nodal average of the element tension, blue = 0 to
  red = the largest tension of the run's activation); the triangles are logged
  once, as static data;
* ``fluid/vorticity``: the turn-plane vorticity (2D: the whole field; 3D: the
  vertical plane through the body centroid along the pacemaker direction), the same
  field the circulations and snapshots use (``OutputFields.turn_plane``), as a
  colour image (red positive, blue negative, symmetric about 0 per frame);
* ``diagnostics/<name>``: every scalar of the diagnostics row.

The recording carries a blueprint, so the viewer opens with the body (3D view) beside
the vorticity image above the time series of the diagnostics.  Frames are written every
``output.rerun_every`` seconds (default: ``output.mesh_every``, else ``t_end / 100``);
``output.rerun = false`` turns the recording off.
"""

from __future__ import annotations

import numpy as np

FRAMES = 100   # default number of frames of a run


def blueprint():
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/body", name="body (tension)"),
            rrb.Vertical(rrb.Spatial2DView(origin="/fluid", name="turn-plane vorticity"),
                         rrb.TimeSeriesView(origin="/diagnostics", name="diagnostics")),
            column_shares=[3, 2]),
        collapse_panels=True)


class RerunRecorder:
    def __init__(self, path, model):
        import rerun as rr

        self.rr = rr
        self.rec = rr.RecordingStream("ibfsi", recording_id=str(path))
        self.rec.save(str(path), default_blueprint=blueprint())
        self.model = model
        self.last_t = None     # time of the last frame (the end is recorded once)
        self.nodes = None
        self.t_scale = None
        if model.body is not None:
            mesh = model.body.mesh
            tris = mesh.cells if mesh.dim == 2 else mesh.boundary_facets()
            self.nodes, local = np.unique(tris, return_inverse=True)   # only the surface's nodes
            act = model.body.activation
            self.t_scale = act.t_max if act is not None and act.t_max > 0 else None
            self.rec.log("body/mesh", rr.Mesh3D.from_fields(
                triangle_indices=local.reshape(tris.shape).astype(np.uint32)), static=True)

    def _tension_colours(self, body):
        v = body.mesh.nodal_average(body.tension)[self.nodes]
        scale = self.t_scale or max(float(v.max()), 1e-300)
        s = np.clip(v / scale, 0.0, 1.0)
        return (np.stack([s, 0.2 + 0 * s, 1 - s, 1 + 0 * s], axis=1) * 255).astype(np.uint8)

    @staticmethod
    def _vorticity_image(fields):
        w = fields.turn_plane[0]
        lim = max(np.abs(w).max(), 1e-30)
        import matplotlib

        rgb = matplotlib.colormaps["RdBu_r"](0.5 + 0.5 * w.T[::-1] / lim)[..., :3]
        return (rgb * 255).astype(np.uint8)

    def log(self, model, row: dict, fields):
        rr, rec = self.rr, self.rec
        rec.set_time("sim_time", duration=float(model.t))
        self.last_t = model.t
        if model.body is not None:
            x = model.body.x[self.nodes].astype(np.float32)
            if x.shape[1] == 2:
                x = np.concatenate([x, np.zeros((len(x), 1), np.float32)], axis=1)
            rec.log("body/mesh", rr.Mesh3D.from_fields(vertex_positions=x,
                                                       vertex_colors=self._tension_colours(model.body)))
        pc = getattr(model, "structure", None)
        if pc is not None:
            def to3(x):
                x = np.asarray(x, np.float32)
                return np.concatenate([x, np.zeros((len(x), 1), np.float32)], axis=1) if x.shape[1] == 2 else x
            if not pc.held and hasattr(pc, "_arm_box"):      # a rod, or its arms: one strip each
                strips = [to3(pc._arm_box(k)[0]) for k in range(pc._n_arms())]
            else:
                strips = [to3(pc.box_positions())]
            rec.log("body/structure", rr.LineStrips3D(strips))
            if getattr(getattr(pc, "st", None), "core", None) is not None or getattr(pc, "spatial", False):
                # a rigid core: its surface points
                rec.log("body/core", rr.Points3D(to3(pc.targets(getattr(pc.ga, "q", None))[pc.n_rod_markers:])))
        rec.log("fluid/vorticity", rr.Image(self._vorticity_image(fields)))
        for k, v in row.items():
            if isinstance(v, (int, float)) and k not in ("step",) and np.isfinite(v):
                rec.log(f"diagnostics/{k}", rr.Scalars(float(v)))

    def close(self, timeout: float = 30.0):
        """Flush the recording (bounded: a full disk must not hang the run's exit), then detach."""
        try:
            self.rec.flush(timeout_sec=timeout)
        except Exception:  # noqa: BLE001 - the recording is an optional output
            pass
        self.abandon()

    def abandon(self):
        """Detach from the file without waiting for it (after a write failure)."""
        try:
            self.rec.disconnect()
        except Exception:  # noqa: BLE001
            pass
