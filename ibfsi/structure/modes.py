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


def explicit_step_limit(rod, constraints) -> float:
    """``2 / omega_max``: the largest stable step of an explicit (central-difference) scheme for
    the rod on its free dofs (the highest mode of K phi = omega^2 M phi, by Lanczos)."""
    fr = constraints.free
    _, K = rod.force_and_tangent(rod.reference())
    w2 = spla.eigsh(K[fr][:, fr].tocsc(), k=1, M=rod.M[fr][:, fr].tocsc(), which="LM",
                    return_eigenvectors=False, tol=1e-6)
    return 2.0 / float(np.sqrt(w2.max()))


def added_mass_matrix(rod, mass_per_length):
    """The consistent mass of a load ``m_a`` per unit length acting normal to each element's
    reference chord (the fluid's added mass of a beam vibrating across its width)."""
    import scipy.sparse as sp

    ne = rod.n - 1
    n = np.stack([-np.sin(rod.beta0), np.cos(rod.beta0)], axis=1)       # normals (ne, 2)
    m = np.asarray(mass_per_length, float) * rod.l0 / 6.0
    nn = np.einsum("ea,eb->eab", n, n)
    Me = np.zeros((ne, 6, 6))
    for (a0, b0, w) in ((0, 0, 2), (3, 3, 2), (0, 3, 1), (3, 0, 1)):
        Me[:, a0:a0 + 2, b0:b0 + 2] = w * m[:, None, None] * nn
    return sp.coo_matrix((Me.ravel(), (rod._rows, rod._cols)), shape=(rod.ndof, rod.ndof)).tocsr()


def wet_modes(rod, constraints, widths, density, viscosity, count=4, iterations=60, f_vac=None):
    """Frequencies in a viscous fluid with Sader's (1998) added mass on each element (width
    ``widths[e]``), each mode iterated to the frequency at which Gamma is evaluated, from the
    vacuum frequencies ``f_vac`` (computed if not given)."""
    from .sader import added_mass_per_length

    fr = constraints.free
    _, K = rod.force_and_tangent(rod.reference())
    Kf = K[fr][:, fr].tocsc()
    if f_vac is None:
        f_vac, _ = natural_modes(rod, constraints, count)
    out = []
    for k, f in enumerate(f_vac):
        for _ in range(iterations):
            ma = added_mass_per_length(2 * np.pi * f, np.asarray(widths), density, viscosity)
            Mw = (rod.M + added_mass_matrix(rod, ma))[fr][:, fr].tocsc()
            w2 = np.sort(spla.eigsh(Kf, k=count, M=Mw, sigma=0.0, which="LM")[0])
            f_new = np.sqrt(w2[k]) / (2 * np.pi)
            if abs(f_new - f) <= 1e-10 * f:
                break
            f = f_new
        out.append(f_new)
    return f_vac, np.array(out)
