"""The implicit penalty coupling's mobility from the grid's Green's tensor equals the mobility
built column by column (spread a unit force, Stokes solve, interpolate), which is its
definition ``Mob = J B (S - <S>)`` (ibfsi/coupling/mobility.py): an identity of the discrete
operators, so the two agree to round-off for any marker positions, kernel, dimension and
mean-force treatment."""

from pathlib import Path

import numpy as np
import pytest

from ibfsi.build import build_model
from ibfsi.coupling.transfer import Transfer
from ibfsi.io.case import load_case

CASES = Path(__file__).resolve().parents[2] / "cases" / "validation"


def coupling(name, **overrides):
    case = load_case(CASES / f"{name}.toml", {"output.rerun": False, **overrides})
    return build_model(case).ib      # on the session's backend (tests/conftest.py: cpu, f64)


def scattered(pc, seed=0):
    """The markers moved off the lattice by up to half a cell (sub-cell offsets of every kind)."""
    rng = np.random.default_rng(seed)
    return pc.X + 0.5 * pc.h * rng.uniform(-1, 1, pc.X.shape)


@pytest.mark.parametrize("kernel", ["ib4", "ib3", "bspline3"])
@pytest.mark.parametrize("remove_mean", [True, False])
def test_green_mobility_equals_the_column_by_column_mobility_2d(kernel, remove_mean):
    pc = coupling("brass_strip_2d", **{"grid.cells": [32, 32], "structure.remove_mean_force": remove_mean})
    pc.transfer = Transfer(pc.grid, kernel)
    X = scattered(pc)
    ref = pc.mobility_columns(X, pc.dt_built)
    mob = pc.mobility(X, pc.dt_built)
    assert np.abs(mob - ref).max() <= 1e-12 * np.abs(ref).max()
    # and it is a mobility: symmetric positive semi-definite
    assert np.allclose(mob, mob.T, rtol=0, atol=1e-14 * np.abs(mob).max())
    assert np.linalg.eigvalsh(mob)[0] > -1e-12 * np.abs(mob).max()


def test_green_mobility_equals_the_column_by_column_mobility_3d():
    pc = coupling("clamped_strip_water_3d", **{"grid.cells": [20, 10, 20]})
    X = scattered(pc, seed=1)
    ref = pc.mobility_columns(X, pc.dt_built)
    mob = pc.mobility(X, pc.dt_built)
    assert pc.n_markers > 20
    assert np.abs(mob - ref).max() <= 1e-12 * np.abs(ref).max()


def test_green_tensor_is_recomputed_for_a_new_time_step():
    pc = coupling("brass_strip_2d", **{"grid.cells": [32, 32]})
    X = scattered(pc, seed=2)
    a = pc.mobility(X, pc.dt_built)
    b = pc.mobility(X, 0.5 * pc.dt_built)
    ref = pc.mobility_columns(X, 0.5 * pc.dt_built)
    assert np.abs(b - ref).max() <= 1e-12 * np.abs(ref).max()
    assert np.abs(a - b).max() > 1e-3 * np.abs(a).max()     # dt enters: not a stale tensor


@pytest.mark.parametrize("name, overrides", [
    ("brass_strip_2d", {}),
    ("cylinder_array_2d", {}),
    ("clamped_strip_water_3d", {"grid.cells": [40, 20, 40]}),
])
def test_default_markers_give_a_well_conditioned_mobility(name, overrides):
    """Criterion M1 of docs/structures/marker_criteria.md, for the default marker layout (one
    grid cell apart): no eigenvalue of the markers' mobility below 1e-6 of the largest (markers
    h/2 apart put 34-60 % of them there)."""
    pc = coupling(name, **overrides)
    ev = np.linalg.eigvalsh(pc.mobility(pc.X, pc.dt_built))
    assert ev[0] > 1e-6 * ev[-1], (pc.n_markers, ev[0] / ev[-1])
    half = coupling(name, **overrides, **{"structure.marker_spacing": 0.5 * pc.h})
    ev_half = np.linalg.eigvalsh(half.mobility(half.X, half.dt_built))
    assert np.mean(ev_half < 1e-6 * ev_half[-1]) > 0.3      # the layout the criterion rejects


def test_spd_inverse_is_the_inverse_and_exactly_symmetric():
    """The ties' G = A^-1 by Cholesky (LAPACK dpotrf/dpotri) equals the general inverse to
    round-off and is symmetric bit for bit; an indefinite A falls back to the general inverse."""
    from ibfsi.coupling.penalty import spd_inverse

    rng = np.random.default_rng(3)
    B = rng.standard_normal((60, 60))
    A = B @ B.T + 0.1 * np.eye(60)
    G = spd_inverse(A)
    assert np.array_equal(G, G.T)
    assert np.allclose(G @ A, np.eye(60), atol=1e-9)
    S = B + B.T                                   # symmetric, indefinite
    assert np.allclose(spd_inverse(S) @ S, np.eye(60), atol=1e-8)
    A2 = A.copy()
    assert np.array_equal(spd_inverse(A2, overwrite=True), G)   # in place: the same numbers
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        spd_inverse(S.copy(), overwrite=True)          # in place there is no general fallback


def test_spd_solve_applies_the_inverse_through_the_factor():
    """A moving structure's G = A^-1 applied through A's Cholesky factor (dpotrf once, dpotrs per
    product) gives the explicit inverse's products to round-off (relative 1e-12 of the
    product's size; A's condition number here is ~1e3), for one vector and for a block of
    columns (the tie stiffness P^T G P); the factor lives in A's own storage (no copy: at the DE
    jellyfish's 21k rows a copy would be another 3.7 GB); an indefinite A raises, naming the ties'
    matrix."""
    from ibfsi.coupling.penalty import SPDSolve, spd_inverse

    rng = np.random.default_rng(4)
    B = rng.standard_normal((80, 80))
    A = B @ B.T + 0.1 * np.eye(80)
    G = spd_inverse(A)
    A_own = A.copy()
    S = SPDSolve(A_own)
    assert np.shares_memory(S.c, A_own)
    x, P = rng.standard_normal(80), rng.standard_normal((80, 5))
    for y in (x, P):
        ref = G @ y
        assert np.abs(S @ y - ref).max() <= 1e-12 * np.abs(ref).max()
    assert (S @ P).shape == (80, 5) and S.shape == (80, 80)
    assert np.abs(S.toarray() - G).max() <= 1e-12 * np.abs(G).max()
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        SPDSolve(B + B.T)
