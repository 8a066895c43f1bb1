"""Arms: copies of the rod turned about the core's axis, all clamped to one core
(``structure.arms``, ``structure.core_axis``; :class:`ibfsi.structure.core.ArmedCore`).  3D,
a 0.1 m periodic box, a 12 mm sphere at its centre carrying 30 mm brass strips (10 mm wide) at
60 deg from the vertical axis (``angle = -30``: downward and outward), released from a 2 mm tip
deflection; each check's closed form is in its docstring.

* **Momentum**: along the tether (the core's axis, the box's z) the ties' force keeps its box
  mean, so ``P_fluid + sum M (v + dt/2 a)`` over the arms (each turned into the box by its own
  frame) and the core is conserved to round-off.
* **Symmetry**: four arms at 90 deg on the grid's own four-fold symmetry (a cubic periodic box,
  the core's centre on a grid node, the core's points turned onto themselves): the arms move
  alike and their net force on the core across the axis vanishes, both to round-off.  Three
  arms at 120 deg: arms 1 and 2 are mirror images in the grid's x-z plane and agree to
  round-off; arm 0 lies along the grid, the others obliquely, and the grid breaks their 120 deg
  symmetry (measured and stated, see :func:`test_three_arms_differ_only_by_the_grid`).
* **One arm on the axis path**: one arm with ``core_axis`` = its own axis is the single rod's
  tethered core with its other two core dofs removed: the same motion to round-off.
* **Resume**: the state arrays carry every arm (a model loaded from them steps on bit for bit).
"""

from __future__ import annotations

import numpy as np
import pytest

from ibfsi.build import build_model, uniform_step
from ibfsi.io.case import loads_case

ARMS = """[case]
name = "arms_3d"
[grid]
cells = [{n}, {n}, {n}]
length = [0.1, 0.1, 0.1]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[time]
t_end = 0.1
dt = 2.0e-3
[output]
rerun = false
progress = false
[structure]
kind = "rod"
core_radius = 0.012
core_freedom = "{freedom}"
core_density = {density}
{axis}
arms = {arms}
angle = {angle}
initial_deflection = {deflection}
{drive}
[[structure.segment]]
length = 0.03
width = 0.01
layer = [ {{ thickness = 0.4e-3, youngs_modulus = 105.0e9, density = 8500.0 }},
          {{ thickness = 0.23e-3, youngs_modulus = 76.5e9, density = 7500.0{act} }} ]
"""
SETTINGS = dict(n=20, freedom="tethered", density=3000.0, axis="core_axis = [0.0, 0.0, 1.0]", arms=3,
                angle=-30.0, deflection=2e-3, drive="", act="")
DRIVE = """[[structure.drive]]
name = "pzt"
waveform = "sine"
amplitude = 100.0
frequency = 20.0
ramp_up = 0.02"""


def arms_case(**kw):
    return loads_case(ARMS.format(**{**SETTINGS, **kw}))


def run(case, steps: int, each=None):
    model = build_model(case)
    _, dt = uniform_step(case)
    for _ in range(steps):
        model.step(dt)
        if each is not None:
            each(model)
    assert model.failure is None
    return model, dt


def momenta(model, dt):
    """(fluid, [each arm's], core's) momentum in the box: ``rho sum u V_cell``; each arm's
    ``sum M (v + dt/2 a)`` turned from its plane into the box by its frame; the core's along its
    axis."""
    pc = model.structure
    ga, st = pc.ga, pc.st
    cell = float(np.prod(model.grid.h))
    pf = np.array([float(np.asarray(model.state.u[a]).sum()) for a in range(3)]) * cell * model.fluid.rho
    Mv = ga.rod.M @ (ga.v + 0.5 * dt * ga.a)
    n = st.rod.ndof
    arms = [Mv[k * n:(k + 1) * n][0::3].sum() * ax + Mv[k * n:(k + 1) * n][1::3].sum() * nm
            for k, (_, ax, nm, _) in enumerate(st.frames())]
    return pf, arms, Mv[-1] * st.core.axis


def arms_on_core(model) -> np.ndarray:
    """The arms' net force on the core in the box: ``-sum_k (R_0,k[0] axis_k + R_0,k[1] normal_k)``
    (``R_0,k``: the force the core puts on arm k's root, from the reactions)."""
    st = model.structure.st
    R = model.structure.ga.reaction["roots"].reshape(-1, 3)
    return -sum(R[k, 0] * ax + R[k, 1] * nm for k, (_, ax, nm, _) in enumerate(st.frames()))


def tips(model) -> np.ndarray:
    """Each arm's tip deflection along its own normal, from its carried root."""
    st = model.structure.st
    return np.array([st.arm_local(model.structure.ga.q, k)[-2] - st.rod.X0[-1, 1] for k in range(st.n_arms)])


def test_momentum_of_fluid_arms_and_core_is_conserved_along_the_tether():
    """Three arms at 120 deg on a core three times as dense as water, tethered along z, released
    from 2 mm: 20 steps on 20^3.  The ties' force keeps its box mean along z (removed along x, y,
    which the tether holds), and in exact arithmetic

        P_f(t_N) + sum_arms M (v_N + dt/2 a_N) + m_s (V_N + dt/2 A_N) = the same at t_0

    along z (Bossak's telescoped balance, as tests/validation/test_free_core.py: the fluid takes
    ``+sum F dt``, the structure ``-sum F``; the arms' roots are slaves of the core, whose row
    collects their reactions).  Tolerance: 1e-9 of the largest momentum any part carried during
    the run (the fluid or one arm or the core, any direction, any step: the round-off's scale;
    the fluid's is largest at the first step, 5.2e-3 kg m/s, 70 times its 7.4e-5 at the end).
    Measured: 7.8e-15 kg m/s, 1.5e-12 of that scale, growing about linearly with the steps
    (1.7e-15 after 2, 1.8e-14 after 40); the Newton solve's tolerance (1e-10 or 1e-13) does not
    change it."""
    case = arms_case()
    model0 = build_model(case)
    assert np.array_equal(model0.structure.mean_projector, np.diag([1.0, 1.0, 0.0]))
    _, dt = uniform_step(case)
    pf0, arms0, pc0 = momenta(model0, dt)
    norms = []

    def each(model):
        pf, arms, pc = momenta(model, dt)
        norms.extend([float(np.linalg.norm(pf)), float(np.linalg.norm(pc))] + [float(np.linalg.norm(a)) for a in arms])

    model, _ = run(case, 20, each)
    pf, arms, pc = momenta(model, dt)
    e = np.array([0.0, 0.0, 1.0])
    total = lambda pf, arms, pc: float((pf + sum(arms) + pc) @ e)   # noqa: E731
    change = total(pf, arms, pc) - total(pf0, arms0, pc0)
    scale = max(norms)
    X = model.structure.ga.q[-1]
    print(f"along z: arms {float(sum(arms) @ e):.4e}, core {float(pc @ e):.4e}, fluid {float(pf @ e):.4e} kg m/s; "
          f"change of the sum {change:.3e} ({change / scale:.1e} of the scale); core moved {X:.3e} m")
    assert abs(float(sum(arms) @ e)) > 1e-8 and abs(X) > 1e-6       # the arms and the core moved
    assert abs(change) <= 1e-9 * scale


def test_four_arms_on_the_grids_four_fold_symmetry_move_alike():
    """Four arms at 90 deg about z through a grid node of a cubic periodic box: the grid, the
    kernel, the staggered velocities and the core's points (``symmetric_sphere``) are mapped onto
    themselves by the quarter turn, so the four arms solve the same problem: their tip
    deflections agree and their net force on the core across the axis vanishes, to round-off
    (tolerance 1e-9 of the tips' largest deflection and of the largest axial force; 12 steps on
    20^3).  Measured: 1.5e-16 m of 1.1e-3 m (1.4e-13) and 1.5e-10 N of 6.1 N (2.4e-11)."""
    spread, perp, axial, amp = [], [], [], []
    e = np.array([0.0, 0.0, 1.0])

    def each(model):
        w, F = tips(model), arms_on_core(model)
        spread.append(float(w.max() - w.min()))
        amp.append(float(np.max(np.abs(w))))
        perp.append(float(np.linalg.norm(F - (F @ e) * e)))
        axial.append(abs(float(F @ e)))

    run(arms_case(arms=4), 12, each)
    print(f"4 arms: tip spread {max(spread):.2e} m of {max(amp):.2e} m; force across the axis "
          f"{max(perp):.2e} N of {max(axial):.2e} N axial")
    assert max(amp) > 1e-4 and max(axial) > 1e-3
    assert max(spread) <= 1e-9 * max(amp)
    assert max(perp) <= 1e-9 * max(axial)


# The three-arm symmetry breaking measured (20 steps, dt = 2 ms, the case of this file; spread:
# the largest tip difference over the largest tip deflection; force: the largest net force of
# the arms across the axis over the largest axial one), per grid n^3.  It does not fall as h^2 (nor
# steadily at all): the markers across the 10 mm width go from 2 (16^3) to 3 (20^3, 24^3) to 4
# (32^3), and the core's radius from 1.9 to 3.8 h, so each grid has its own tie layout.
MEASURED_3_ARMS = {16: (0.0225, 0.0342), 20: (0.0247, 0.0586), 24: (0.0460, 0.0162), 32: (0.0276, 0.0097)}


def test_three_arms_differ_only_by_the_grid():
    """Three arms at 120 deg, 12 steps on 20^3.  Arms 1 and 2 are mirror images in the x-z
    plane through the core's centre (a grid plane: the box, the kernel, the staggered grid and
    the core's points are symmetric in it), so their tip deflections agree to round-off (1e-9 of
    the largest).  Arm 0 lies along the grid's x, arms 1 and 2 at 120 deg to it: the Cartesian
    grid's layout under their ties differs, so they differ by the grid's anisotropy only.  That
    has no closed form here and was measured (MEASURED_3_ARMS, over 20 steps: spread 2.3-4.6 %,
    force across the axis 1.0-5.9 % over 16^3 to 32^3).  The bounds are a regression check, about
    twice what this test's own 12 steps on 20^3 measured (spread 2.1 % of the largest tip
    deflection, 1.07 mm; force across the axis 5.7 % of the largest axial force, 5.2 N): spread
    <= 5 %, force across the axis <= 12 %, and the spread nonzero (> 1e-6: the grid does break
    the symmetry).  Measured: arms 1-2 1.3e-16 m."""
    spread, mirror, perp, axial, amp = [], [], [], [], []
    e = np.array([0.0, 0.0, 1.0])

    def each(model):
        w, F = tips(model), arms_on_core(model)
        spread.append(float(w.max() - w.min()))
        mirror.append(abs(float(w[1] - w[2])))
        amp.append(float(np.max(np.abs(w))))
        perp.append(float(np.linalg.norm(F - (F @ e) * e)))
        axial.append(abs(float(F @ e)))

    case = arms_case()
    run(case, 12, each)
    print(f"3 arms: tips 1-2 {max(mirror):.2e} m; spread {max(spread) / max(amp):.2%} of {max(amp):.2e} m; "
          f"across the axis {max(perp) / max(axial):.2%} of {max(axial):.2e} N")
    assert max(mirror) <= 1e-9 * max(amp)
    assert max(spread) <= 0.05 * max(amp)
    assert max(perp) <= 0.12 * max(axial)
    assert max(spread) > 1e-6 * max(amp)      # the grid does break it: the check is not empty


def test_one_arm_on_its_own_axis_is_the_tethered_core():
    """``arms = 1`` with ``core_axis`` equal to the rod's reference axis builds the armed system
    (one core dof X along the axis, the root ``q_0 = X (1, 0, 0)``) where the plain tethered core
    has three core dofs with Y and Theta fixed and the root ``g(X, 0, 0)``: the same equations,
    and the same core points (``held_ball``), so the same motion to round-off: the two sum the
    targets in another order (``c + s_m + X e`` against ``root + (s . e_w) e_w + X axis + R(0) s``)
    and solve another Newton system (the pitch's row present, then removed by ``L``).  Their
    round-off is that of the coordinates (0.05 m), not of the small displacements: tolerance
    100 eps x steps x the box length (2.2e-14 m here), on X and on the tip.  Measured: X
    differs by 7.5e-16 m of 1.9e-5 m, the tip by 2.9e-17 m of 1.0e-4 m."""
    common = dict(n=16, angle=0.0, deflection=2e-3, arms=1, density=3000.0)
    a, _ = run(arms_case(axis="core_axis = [1.0, 0.0, 0.0]", **common), 10)
    b, _ = run(arms_case(axis="", **common), 10)
    assert a.structure.st.armed and not b.structure.st.armed
    Xa = a.structure.ga.q[-1]
    Xb = b.structure.ga.q[-3] - b.structure.st.core.reference()[0]
    ta, tb = tips(a)[0], b.structure.ga.q[b.structure.st.rod.ndof - 2] - b.structure.st.rod.X0[-1, 1]
    print(f"core X {Xa:.6e} vs {Xb:.6e} m; tip {ta:.6e} vs {tb:.6e} m")
    assert abs(Xa) > 1e-7
    tol = 100 * np.finfo(float).eps * 10 * max(a.grid.length)
    assert abs(Xa - Xb) <= tol and abs(ta - tb) <= tol


def test_the_state_arrays_carry_every_arm():
    """Driven (100 V, 20 Hz piezo layer on every arm, in phase), 16^3: a model built afresh and
    loaded from another's state arrays after 4 steps steps on with it bit for bit (all arms'
    q, v, a and the markers)."""
    text = dict(n=16, deflection=0.0, drive=DRIVE, act=', actuation = "piezo", e31 = 5.5, drive = "pzt"')
    case = arms_case(**text)
    a, dt = run(case, 4)
    saved = {k: np.array(v, copy=True) for k, v in a.state_arrays().items()}
    b = build_model(case)
    b.load_state_arrays(saved)
    for _ in range(3):
        a.step(dt)
        b.step(dt)
    qa, qb = a.structure.ga.q, b.structure.ga.q
    assert np.max(np.abs(tips(a))) > 1e-7
    assert np.array_equal(qa, qb) and np.array_equal(a.structure.ga.v, b.structure.ga.v)
    assert np.array_equal(a.structure.X, b.structure.X)
