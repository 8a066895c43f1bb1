"""Natural frequencies and mode shapes in vacuum: the generalised eigenproblem of the rod
linearised about its reference state, on the free (unclamped) dofs,

    K_t(q_ref) phi = omega^2 M phi,     f = omega / (2 pi),

solved by shift-invert Lanczos (``scipy.sparse.linalg.eigsh``, sigma below zero so that a
singular K is still factorised).  Modes are M-normalised, ``phi^T M phi = 1``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla


def natural_modes(rod, constraints, count: int = 6, q=None):
    """(frequencies in Hz (count,), mode shapes (count, ndof)), lowest first."""
    fr = constraints.free
    if len(constraints.fixed) == 0:
        raise ValueError("natural modes need a clamp: an unclamped structure has rigid-body modes")
    q = rod.reference() if q is None else q
    _, K = rod.force_and_tangent(q)
    Kf = K[fr][:, fr].tocsc()
    Mf = rod.M[fr][:, fr].tocsc()
    k = min(count, len(fr) - 1)
    shift = -1e-6 * abs(Kf.diagonal()).max() / max(abs(Mf.diagonal()).max(), 1e-300)
    w2, phi = spla.eigsh(Kf, k=k, M=Mf, sigma=shift, which="LM")
    order = np.argsort(w2)
    w2, phi = w2[order], phi[:, order]
    shapes = np.zeros((k, rod.ndof))
    shapes[:, fr] = phi.T
    return np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi), shapes
