"""Points carried by rigid frames: the immersed-boundary markers of a spatial rod's strip and of a
rigid core (step 4 towards ``core_freedom = "free"``; docs/structures/free_core.md).

Body ``b`` (a node of :class:`ibfsi.structure.spatial_rod.SpatialRod`, or the core) has a
position ``x_b`` and a triad ``R_b``; marker ``m`` sits at a fixed offset ``s_m`` in its body's
frame,

    Y_m = x_b + R_b s_m,

so a strip's markers across its width (``s_m = w_m d3``, d3 the width axis) follow the node's
twist and both bendings, and a core's surface points follow its six dofs, at any rotation.  With
the body-frame update of the spatial dynamics (``R <- R exp([dTheta]_x)``),

    dY_m = dx_b - R_b [s_m]_x dTheta_b,        J_m = [I, -R_b [s_m]_x]    (3 x 6 per marker).

A force ``w_m`` on marker m loads its body with the force ``w_m`` and the body-frame moment
``s_m x (R_b^T w_m)`` (``J_m^T w_m``), so the markers' forces and their moments about any point
are passed on exactly.  The penalty ties' load on the structure is ``f(q) = J^T D G (Y(q) - X~)``
(ibfsi.coupling.penalty), whose derivative along the update is

    K = J^T D G J + H,    H_b = sum_m [s_m]_x [a_m]_x  (the Theta_b Theta_b block),  a_m = R_b^T w_m,

the second term from the turning of ``R_b^T`` (``d(R^T w) = -[dTheta]_x R^T w``): exact Newton
at any rotation (tests/validation/test_spatial_coupling.py checks it against differences).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .spatial_rod import hat


class FrameMarkers:
    """Markers ``m`` on bodies ``body[m]`` (0 .. n_bodies - 1) at the body-frame offsets
    ``offsets[m]`` (module docstring).  ``x`` (n_bodies, 3) and ``R`` (n_bodies, 3, 3) are the
    bodies' positions and triads, passed to each method."""

    def __init__(self, body, offsets, n_bodies: int):
        self.body = np.asarray(body, int)
        self.s = np.asarray(offsets, float).reshape(-1, 3)
        if len(self.body) != len(self.s):
            raise ValueError("one body per marker offset")
        if len(self.body) and (self.body.min() < 0 or self.body.max() >= n_bodies):
            raise ValueError("a marker's body is not among the bodies")
        self.n_bodies = int(n_bodies)
        self.S = hat(self.s)                                      # [s_m]_x, (m, 3, 3)

    def __len__(self) -> int:
        return len(self.body)

    def positions(self, x, R) -> np.ndarray:
        """``Y_m = x_b + R_b s_m``, (m, 3)."""
        b = self.body
        return x[b] + np.einsum("mij,mj->mi", R[b], self.s)

    def jacobian(self, R) -> sp.csr_matrix:
        """``dY / d(x_b, Theta_b)``, (3 m, 6 n_bodies): ``[I, -R_b [s_m]_x]`` per marker."""
        m, b = len(self.body), self.body
        blocks = np.zeros((m, 3, 6))
        blocks[:, :, :3] = np.eye(3)
        blocks[:, :, 3:] = -R[b] @ self.S
        rows = np.broadcast_to((3 * np.arange(m))[:, None, None] + np.arange(3)[None, :, None], (m, 3, 6))
        cols = np.broadcast_to((6 * b)[:, None, None] + np.arange(6)[None, None, :], (m, 3, 6))
        return sp.coo_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())),
                             shape=(3 * m, 6 * self.n_bodies)).tocsr()

    def load(self, R, w) -> np.ndarray:
        """``J^T w`` as (n_bodies, 6): each body's force and body-frame moment from the marker
        forces ``w`` (m, 3)."""
        w = np.asarray(w, float).reshape(-1, 3)
        b = self.body
        a = np.einsum("mji,mj->mi", R[b], w)                      # R_b^T w_m
        out = np.zeros((self.n_bodies, 6))
        np.add.at(out[:, :3], b, w)
        np.add.at(out[:, 3:], b, np.cross(self.s, a))
        return out

    def geometric(self, R, w) -> sp.csr_matrix:
        """``H``: the load's derivative at fixed ``w`` (the turning of ``R_b^T``), block
        diagonal in the bodies' rotations: ``sum_m [s_m]_x [R_b^T w_m]_x``."""
        w = np.asarray(w, float).reshape(-1, 3)
        b = self.body
        a = np.einsum("mji,mj->mi", R[b], w)
        H = np.zeros((self.n_bodies, 3, 3))
        np.add.at(H, b, self.S @ hat(a))
        nb = self.n_bodies
        base = 6 * np.arange(nb)[:, None, None] + 3
        rows = np.broadcast_to(base + np.arange(3)[None, :, None], (nb, 3, 3))
        cols = np.broadcast_to(base + np.arange(3)[None, None, :], (nb, 3, 3))
        return sp.coo_matrix((H.ravel(), (rows.ravel(), cols.ravel())), shape=(6 * nb, 6 * nb)).tocsr()

