"""The rigid core's keys (``structure.core_*``, ``structure.gravity``; ibfsi.structure.core):
each malformed case fails with a message naming the key and what is allowed; the core's
kinematics (the root's clamp ``g(Q)``, the turning surface points) have the Jacobians the
Newton solve uses (checked against central differences); the summary's cycle speeds; the memory
estimate counts the core's points."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ibfsi.io.case import CaseError, loads_case

BASE = """
[grid]
cells = [{n}, {n}]
length = [0.1, 0.1]
[fluid]
density = 1000.0
viscosity = 1e-3
[time]
t_end = 0.1
dt = 1e-3
[structure]
kind = "{kind}"
{keys}
[[structure.segment]]
length = 0.03
width = 0.01
layer = [ {{ thickness = 0.4e-3, youngs_modulus = 105e9, density = 8500.0 }} ]
"""


def case(keys="", kind="rod", n=32):
    return loads_case(BASE.format(keys=keys, kind=kind, n=n))


def errors(keys, kind="rod") -> str:
    with pytest.raises(CaseError) as e:
        case(keys, kind)
    return str(e.value)


def test_a_good_core_loads_and_defaults_to_clamped_neutral():
    from ibfsi.build import build_structure_coupling, fluid_class, grid_of

    c = case('core_radius = 0.01')
    s = c.data["structure"]
    assert s["core_freedom"] is None and s["core_density"] is None and s["gravity"] is None
    grid = grid_of(c)
    pc = build_structure_coupling(c, fluid_class()(grid, 1000.0, 1e-3, np.float64), grid)
    core = pc.st.core
    assert core.freedom == "clamped" and pc.ga.con.free.tolist() == list(range(3, pc.ga.rod.ndof - 3))
    assert core.mass == pytest.approx(1000.0 * math.pi * 0.01 ** 2 * 0.01, rel=1e-12)   # rho pi a^2 b
    assert core.mass_excess == 0.0 and core.inertia_excess == 0.0
    assert np.array_equal(pc.mean_projector, np.eye(2))       # clamped: the mean removed, as a clamp


@pytest.mark.parametrize("keys, gist", [
    ('core_radius = 0.01\ncore_freedom = "swim"', "[structure] core_freedom: "),
    ('core_radius = 0.01\ncore_freedom = "free"', "[structure] core_freedom: 'free' (six dofs) is built in 3D only (the grid is 2D)"),
    ('core_radius = 0.01\ncore_mass = -1.0', "[structure] core_mass: must be > 0"),
    ('core_radius = 0.01\ncore_inertia = 0.0', "[structure] core_inertia: must be > 0"),
    ('core_radius = -0.01', "[structure] core_radius: must be > 0"),
    ('core_radius = 0.01\ncore_mass = 1.0\ncore_density = 900.0', "[structure] core_mass: give core_mass or core_density"),
    ('core_freedom = "planar"', "[structure] core_freedom: applies to a rigid core only"),
    ('core_density = 900.0', "[structure] core_density: applies to a rigid core only"),
    ('gravity = [0.0, -9.81]', "[structure] gravity: applies to a rigid core only"),
    ('core_radius = 0.01\ncore_offset = [0.01]', "[structure] core_offset: "),
    ('core_radius = 0.01\ngravity = [0.0, 0.0, -9.81]', "[structure] gravity: has 3 entries for a 2D grid"),
    ('core_radius = 0.01\ngravity_balance = false', "[structure] gravity_balance: applies with structure.gravity only"),
    ('gravity_balance = true', "[structure] gravity_balance: applies to a rigid core only"),
    ('core_radius = 0.01\nclamp = "none"', "[structure] clamp: with a core the root is clamped to it"),
    ('core_radius = 0.01\ncoupling = "explicit"', "[structure] coupling: a rigid core uses the implicit coupling"),
    # the root at x = 0.03 m puts the centre at 0.01 m: the radius and the kernel's 2 h cross x = 0
    ('core_radius = 0.02\nroot = [0.03, 0.05]', "[structure] core_radius: the core (centre 0.01 m along axis 0"),
    ('core_radius = 0.06', "overlaps the box edge [0, 0.1] m"),
])
def test_bad_core_keys_are_keyed_errors(keys, gist):
    assert gist in errors(keys)


def test_an_unknown_freedom_lists_the_allowed_ones():
    msg = errors('core_radius = 0.01\ncore_freedom = "swim"')
    for allowed in ("clamped", "tethered", "tethered_pitch", "planar", "free"):
        assert allowed in msg


def test_a_freedom_on_a_held_body_is_a_keyed_error():
    msg = errors('radius = 0.01\ncore_freedom = "planar"', kind="held")
    assert "[structure] core_freedom: a held body stays in place" in msg


def test_a_core_on_a_held_body_is_a_keyed_error():
    msg = errors('radius = 0.01\ncore_radius = 0.01', kind="held")
    assert "[structure] core_radius: a core carries a rod: kind = 'rod', not 'held'" in msg


def _core(offset=(0.012, -0.004)):
    from ibfsi.structure.core import RigidCore

    return RigidCore(0.01, np.zeros(2), np.zeros((0, 2)), np.zeros(0), 1.0, 1.0, 0.0, 0.0, "planar",
                     np.asarray(offset, float))


def test_the_root_clamp_jacobian_and_curvature_match_differences():
    """``T = dg/dQ`` and ``d(T^T w)/dQ`` of the clamp ``g(Q)`` (structure/core.py) against
    central differences at a large pitch (1.1 rad): the Newton solve is exact for any pitch."""
    core = _core()
    Q = np.array([0.003, -0.002, 1.1])
    w = np.array([0.7, -1.3, 0.2])
    eps = 1e-6
    T = core.root_jacobian(Q)
    H = core.root_curvature(Q, w)
    for k in range(3):
        e = np.zeros(3)
        e[k] = eps
        dg = (core.root(Q + e) - core.root(Q - e)) / (2 * eps)
        np.testing.assert_allclose(T[:, k], dg, atol=1e-9)
        dTw = (core.root_jacobian(Q + e).T @ w - core.root_jacobian(Q - e).T @ w) / (2 * eps)
        np.testing.assert_allclose(H[:, k], dTw, atol=1e-9)


@pytest.mark.parametrize("form", ["inverse", "factor"])
def test_the_core_ties_load_jacobian_matches_differences(form):
    """The core's ties' load ``f(q) = J^T D G (Y(q) - X~)`` and the Jacobian the Newton solve
    uses (coupling/penalty.py ``_core_load``) against central differences of f, on a planar core
    with a rod, at a pitch of 0.4 rad, with a random symmetric positive definite G, given as an
    explicit matrix (a held body's) and as the Cholesky factor of its inverse (``SPDSolve``, a
    moving structure's): both forms must give the Jacobian."""
    from ibfsi.build import build_structure_coupling, grid_of
    from ibfsi.build import fluid_class

    c = case('core_radius = 0.01\ncore_freedom = "planar"\nangle = 20.0')
    grid = grid_of(c)
    fluid = fluid_class()(grid, 1000.0, 1e-3, np.float64)
    pc = build_structure_coupling(c, fluid, grid)
    rng = np.random.default_rng(3)
    N = pc.n_markers * 2
    A = rng.standard_normal((N, N))
    pc.G = A @ A.T / N + np.eye(N)
    if form == "factor":
        from ibfsi.coupling.penalty import SPDSolve

        pc.G = SPDSolve(np.linalg.inv(pc.G))
    import scipy.sparse as sp

    pc.K_imp = sp.csr_matrix((sp.diags(pc.depth) @ pc.P).T @ (pc.G @ pc.P.toarray()))
    q = pc.ga.q.copy()
    q[-3:] += [0.002, -0.001, 0.4]
    q[:-3] += 1e-3 * rng.standard_normal(len(q) - 3)
    X_t = pc._Y(q) + 1e-3 * rng.standard_normal(N)
    load = pc._core_load(X_t)
    f, K = load(q)
    K = K.toarray()
    eps = 1e-7
    for k in [0, 1, 2, 4, len(q) - 3, len(q) - 2, len(q) - 1]:
        e = np.zeros(len(q))
        e[k] = eps
        df = (load(q + e)[0] - load(q - e)[0]) / (2 * eps)
        np.testing.assert_allclose(K[:, k], df, rtol=1e-6, atol=1e-6 * np.abs(K).max())


def test_cycle_speeds_and_the_cycles_to_periodic():
    """``core_summary``: a track that moves at 1 mm/s from the third cycle on (0.5 mm/s in the
    first two) has a mean speed of 1 mm/s per cycle, periodic after 2 cycles; the net
    displacement is the track's last less the reference."""
    from ibfsi.structure.probes import core_summary

    T = 0.5
    t = np.arange(1, 401) * 0.01          # 8 cycles
    x = np.where(t < 2 * T, 0.5e-3 * t, 0.5e-3 * 2 * T + 1e-3 * (t - 2 * T))
    track = np.stack([x - 0.01, np.zeros_like(t), np.zeros_like(t)], axis=1)
    s = core_summary(t, track, np.array([-0.01, 0.0, 0.0]), T)
    assert s["core_speed_axial"] == pytest.approx(1e-3, rel=1e-9)
    assert s["core_periodic"] and s["core_cycles_to_periodic"] == 2 and s["core_cycles"] == 8
    assert s["core_net_displacement_axial"] == pytest.approx(x[-1], rel=1e-12)


def test_the_memory_estimate_counts_the_core_points():
    """A core of radius a adds 2 pi a / h points in 2D: the dense arrays grow by 3 (m d)^2 doubles."""
    from ibfsi.memory import structure_bytes

    bare = structure_bytes(case(""))
    cored = structure_bytes(case("core_radius = 0.01"))
    h = 0.1 / 32
    m_rod = (bare - 2 * 2 * 32 * 32 * 8 - 3 * 2 * 32 * 32 * 8) / (3 * 4 * 8)
    m_rod = math.sqrt(m_rod)
    m_core = math.ceil(2 * math.pi * 0.01 / h)
    assert cored - bare == pytest.approx(3 * 8 * 4 * ((m_rod + m_core) ** 2 - m_rod ** 2), rel=1e-9)


@pytest.mark.parametrize("keys, gist", [
    ('core_shape = "plate"', "core_size = [length, height, thickness]"),
    ('core_shape = "plate"\ncore_size = [0.02, 0.01, 1e-3]\ncore_radius = 0.01', "sized by structure.core_size"),
    ('core_radius = 0.01\ncore_size = [0.02, 0.01, 1e-3]', "core_shape = 'plate' only"),
    ('core_shape = "plate"\ncore_size = [0.02, 0.01]', "expected 3 entries"),
    ('core_shape = "plate"\ncore_size = [0.02, 0.0, 1e-3]', "must be > 0"),
    ('core_shape = "disc"\ncore_radius = 0.01', "allowed values: sphere, plate"),
])
def test_a_plate_cores_keys_are_checked(keys, gist):
    assert gist in errors(keys)


def test_a_plate_core_builds_its_sheet_mass_and_inertia():
    """A 20 x 10 x 1 mm plate of PMMA-like density 1200 kg/m^3 in a 2D box (its span is the
    root segment's width, 10 mm): points about one cell apart along its length (2D), centred on
    each cell of length l / n; mass rho l t b, moment of inertia m (l^2 + t^2) / 12; the root
    at its rear edge (offset l / 2); the rod's markers start past it."""
    from ibfsi.build import build_model

    c = case('core_shape = "plate"\ncore_size = [0.02, 0.01, 1e-3]\ncore_density = 1200.0\n'
             'core_freedom = "planar"', n=64)
    model = build_model(c)
    core = model.structure.st.core
    l, t, b = 0.02, 1e-3, 0.01
    m = 1200.0 * l * t * b
    assert core.mass == pytest.approx(m, rel=1e-12)
    assert core.inertia == pytest.approx(m * (l * l + t * t) / 12, rel=1e-12)
    assert core.fluid_mass == pytest.approx(1000.0 * l * t * b, rel=1e-12)
    assert np.allclose(core.offset, [l / 2, 0.0])
    assert len(core.offsets) == math.ceil(l / (0.1 / 64))
    assert np.allclose(core.offsets[:, 1], 0.0) and core.areas.sum() == pytest.approx(l, rel=1e-12)
    pc = model.structure
    rod_x = pc.targets(pc.ga.q)[: pc.n_rod_markers, 0]
    assert rod_x.min() > core.center[0] + l / 2


def test_a_plate_core_in_3d_lies_in_the_rods_axis_width_plane():
    """3D: the plate's points fill its length x height rectangle in the plane of the rod's axis
    and width (the rod at 30 deg in the x-z plane), about a cell apart; the coupling's targets
    of the core's points at the reference are the centre plus those offsets (the turned-plate
    path of the coupling, ``Y_m = root + (X + R(Theta) s_m) + s_w e_w``)."""
    from ibfsi.build import build_model

    text = BASE.format(keys='angle = 30.0\ncore_shape = "plate"\ncore_size = [0.02, 0.01, 1e-3]\n'
                       'core_freedom = "planar"', kind="rod", n=24)
    text = text.replace("cells = [24, 24]", "cells = [24, 24, 24]").replace("length = [0.1, 0.1]",
                                                                          "length = [0.1, 0.1, 0.1]")
    model = build_model(loads_case(text))
    pc, core = model.structure, model.structure.st.core
    axis, e_w = pc.st.axis, np.array([0.0, 1.0, 0.0])
    n_l, n_b = math.ceil(0.02 / (0.1 / 24)), math.ceil(0.01 / (0.1 / 24))
    assert len(core.offsets) == n_l * n_b
    u, w = core.offsets @ axis, core.offsets @ e_w
    assert np.allclose(core.offsets, np.outer(u, axis) + np.outer(w, e_w), atol=1e-15)
    assert u.max() - u.min() == pytest.approx(0.02 * (1 - 1 / n_l)) and abs(w).max() < 0.005
    Y = pc.targets(pc.ga.q)[pc.n_rod_markers:]
    assert np.allclose(Y, core.center + core.offsets, atol=1e-14)
