"""rerun recording (``recording.rrd``) of a run: open with ``rerun recording.rrd``.

Logged on the ``sim_time`` timeline (seconds):
* ``body/mesh``: the solid's surface (2D: its triangles in the z = 0 plane;
  3D: the boundary triangles) coloured by active tension (nodal average of the
  element tension, blue = 0 to red = max);
* ``fluid/vorticity``: the turn-plane vorticity (2D: the whole field; 3D: the
  vertical plane through the body centroid along the pacemaker direction), the same
  field the circulations and snapshots use (``OutputFields.turn_plane``), as a
  colour image;
* ``diagnostics/<name>``: every scalar of the diagnostics row.
"""

from __future__ import annotations

import numpy as np


class RerunRecorder:
    def __init__(self, path, model):
        import rerun as rr

        self.rr = rr
        self.rec = rr.RecordingStream("ibfsi", recording_id=str(path))
        self.rec.save(str(path))
        self.model = model
        self.tris = None
        if model.body is not None:
            mesh = model.body.mesh
            self.tris = mesh.cells if mesh.dim == 2 else mesh.boundary_facets()

    def _tension_colours(self, body):
        v = body.mesh.nodal_average(body.tension)
        s = v / v.max() if v.max() > 0 else v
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
        if model.body is not None:
            x = model.body.x.astype(np.float32)
            if x.shape[1] == 2:
                x = np.concatenate([x, np.zeros((len(x), 1), np.float32)], axis=1)
            rec.log("body/mesh", rr.Mesh3D(vertex_positions=x, triangle_indices=self.tris.astype(np.uint32),
                                           vertex_colors=self._tension_colours(model.body)))
        rec.log("fluid/vorticity", rr.Image(self._vorticity_image(fields)))
        for k, v in row.items():
            if isinstance(v, (int, float)) and k not in ("step",) and np.isfinite(v):
                rec.log(f"diagnostics/{k}", rr.Scalars(float(v)))

    def close(self):
        self.rec.flush()
