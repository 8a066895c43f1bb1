"""Validation: a spatial strip on a core free in all six dofs, coupled to the fluid (steps 4 and 5
towards ``core_freedom = "free"``; docs/structures/free_core.md).

What is checked, and against what:

* the frame-carried markers (ibfsi.structure.frame_markers): their load passes on the markers'
  net force and moment exactly (identities), and its derivative matches central differences;
* the actuators on the spatial rod: a clamped strip under a uniform active moment and force
  takes the exact discrete shape (its nodes on the regular polygon of the elements' turns, each
  chord shortened by ``N_a / EA``), bending the same way as the planar rod;
* coupled, in a periodic 24^3 box (a 12 mm sphere at 3000 kg/m^3 carrying a 30 mm brass strip
  bent and twisted out of every plane, released): the fluid receives at every step exactly the
  force the structure loses (round-off); the total momentum (with generalised-alpha's
  pseudo-acceleration terms) is conserved to second order in dt; an undriven body at rest stays
  exactly put; a driven strip on a neutral free core moves it while the exchange stays exact;
  a checkpoint's state resumes bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ibfsi.structure.frame_markers import FrameMarkers
from ibfsi.structure.spatial_rod import SpatialRod, exp_so3


def _turned(x, R, b, comp, e):
    x, R = x.copy(), R.copy()
    if comp < 3:
        x[b, comp] += e
    else:
        w = np.zeros(3)
        w[comp - 3] = e
        R[b] = R[b] @ exp_so3(w)            # the body-frame update
    return x, R


def test_frame_markers_pass_on_force_and_moment_and_their_derivative_is_exact():
    """Random bodies and markers: ``sum_b f_b = sum_m w_m``, ``sum_b x_b x f_b + R_b m_b =
    sum_m Y_m x w_m`` (to round-off), J and ``K = J^T G J + H`` against central differences
    (step 1e-6; the differences' own error ~1e-10)."""
    rng = np.random.default_rng(1)
    nb, m = 4, 12
    x, R = rng.normal(size=(nb, 3)), exp_so3(rng.normal(size=(nb, 3)))
    mk = FrameMarkers(rng.integers(0, nb, m), rng.normal(size=(m, 3)), nb)
    w = rng.normal(size=(m, 3))
    f = mk.load(R, w)
    Y = mk.positions(x, R)
    assert np.abs(f[:, :3].sum(0) - w.sum(0)).max() <= 1e-14
    moment = np.cross(x, f[:, :3]).sum(0) + np.einsum("bij,bj->i", R, f[:, 3:])
    assert np.abs(moment - np.cross(Y, w).sum(0)).max() <= 1e-13

    A = rng.normal(size=(3 * m, 3 * m))
    G = A @ A.T + 3 * m * np.eye(3 * m)
    Xt = rng.normal(size=3 * m)

    def load(x, R):
        return mk.load(R, G @ (mk.positions(x, R).ravel() - Xt)).ravel()

    J = mk.jacobian(R).toarray()
    K = J.T @ G @ J + mk.geometric(R, G @ (Y.ravel() - Xt)).toarray()
    e = 1e-6
    Jd, Kd = np.zeros_like(J), np.zeros_like(K)
    for k in range(6 * nb):
        b, comp = divmod(k, 6)
        p, q = _turned(x, R, b, comp, e), _turned(x, R, b, comp, -e)
        Jd[:, k] = (mk.positions(*p).ravel() - mk.positions(*q).ravel()) / (2 * e)
        Kd[:, k] = (load(*p) - load(*q)) / (2 * e)
    print(f"J error {np.abs(J - Jd).max():.2e}; K error {np.abs(K - Kd).max() / np.abs(K).max():.2e} (relative)")
    assert np.abs(J - Jd).max() <= 1e-8
    assert np.abs(K - Kd).max() <= 1e-8 * np.abs(K).max()


def test_active_resultants_bend_a_clamped_spatial_strip_into_the_exact_polygon():
    """A strip (E = 105 GPa, 10 x 0.4 mm, 30 mm, 12 elements) clamped at node 0, free elsewhere,
    under a uniform active moment ``M_a`` and force ``N_a``: every element carries ``kappa_3 =
    -M_a / EI_3`` and ``gamma_1 = 1 - N_a / EA``, so its nodes are exactly those of the polygon
    ``x_k = sum_{j<k} l0 gamma_1 R_0 exp((j + 1/2) psi e_3) e_1``, ``psi = kappa_3 l0`` (to the
    Newton tolerance); and it bends as the planar rod with the same resultants (the same side,
    tip deflections within 1e-6: both elements are exact for a uniform moment)."""
    from ibfsi.structure.constraints import Clamp, Constraints
    from ibfsi.structure.integrator import static_solve
    from ibfsi.structure.rod import PlanarRod

    n_el, L = 12, 0.03
    X0 = np.outer(np.linspace(0, L, n_el + 1), [1.0, 0.0, 0.0])
    rod = SpatialRod.strip(X0, 0.01, 0.4e-3, 105e9, normal=(0.0, 0.0, 1.0))
    EI3, EA = float(rod.Ck[0, 2]), float(rod.Cg[0, 0])
    M_a = -0.6 * EI3 / L                    # a total turn of 0.6 rad (kappa_3 = -M_a / EI_3 > 0)
    N_a = 1e-3 * EA
    rod.set_active(N_a, M_a)
    rod.solve_static(np.zeros(rod.ndof), fixed=np.arange(6), load_steps=4)
    l0 = L / n_el
    psi = -M_a / EI3 * l0
    g1 = 1.0 - N_a / EA
    chords = [l0 * g1 * (rod.R0[0] @ exp_so3(np.array([0, 0, (j + 0.5) * psi])))[:, 0] for j in range(n_el)]
    exact = np.concatenate([[np.zeros(3)], np.cumsum(chords, axis=0)])
    err = np.abs(rod.x - exact).max()
    print(f"polygon: tip {rod.x[-1]}, error {err:.2e} m")
    assert err <= 1e-12 * L

    planar = PlanarRod(X0[:, [0, 2]], EA, EI3, 1.0, 1.0)
    planar.set_active(N_a, M_a)
    con = Constraints(planar.ndof, [Clamp(0, np.zeros(3))])
    q = static_solve(planar, con, np.zeros(planar.ndof), load_steps=4)
    tip_planar, tip_spatial = q[-2], rod.x[-1, 2]
    print(f"tip deflection: spatial {tip_spatial:.6e} m, planar {tip_planar:.6e} m")
    assert tip_spatial > 0 and tip_planar > 0
    assert abs(tip_spatial - tip_planar) <= 1e-6 * abs(tip_planar)


# ---------------------------------------------------------------------------- coupled, 3D
N_CELLS, BOX, RHO = 24, 0.1, 1000.0


class SineMoment:
    """A flapping active moment ``M_0 sin(2 pi f t)`` on every element (the actuators' interface:
    ``apply(rod, t)``)."""

    def __init__(self, M0: float, f: float):
        self.M0, self.f = M0, f

    def apply(self, rod, t: float) -> None:
        rod.set_active(0.0, self.M0 * math.sin(2 * math.pi * self.f * t))


def coupled(dt: float, bend: bool = True, core_density: float = 3000.0, drive=None):
    """The body in its box (module docstring) as an FSIModel, bent by a static tip load (0.3 N
    along its normal, 0.03 N across its width, a 3 mm N twist) with the core held, then freed."""
    from ibfsi.coupling.spatial_penalty import SpatialPenaltyCoupling, free_cored_strip
    from ibfsi.grid import Grid
    from ibfsi.model import FSIModel

    grid = Grid((N_CELLS,) * 3, (BOX,) * 3)
    a30 = math.pi / 6
    axis = np.array([math.cos(a30), 0.0, math.sin(a30)])
    normal = np.array([-math.sin(a30), 0.0, math.cos(a30)])
    st, dyn = free_cored_strip([0.035, 0.05, 0.05], 0.012, axis, normal, 0.03, 0.01, 0.4e-3, 105e9, 8500.0,
                               RHO, core_density=core_density, n_elements=16)
    if bend:
        f = np.zeros(st.rod.ndof)
        tip = 6 * (st.rod.n - 1)
        f[tip:tip + 3] = 0.3 * normal + 0.03 * np.cross(axis, normal)
        f[tip + 3:tip + 6] = 3e-3 * axis
        st.rod.solve_static(f, fixed=np.arange(6), load_steps=4)
    dyn.actuation = drive
    model = FSIModel(grid, density=RHO, viscosity=1e-3, dtype=np.float64,
                     structure=lambda fl: SpatialPenaltyCoupling(fl, st, grid, dt, integrator=dyn, density=RHO,
                                                                 stiffness_factor=2.5e4))
    dyn.start(in_fluid=True)
    return model


def balance(model, dt):
    """(fluid momentum, the structure's generalised-alpha momentum ``sum M v + m_s V + dt (1/2 -
    alpha_f) sum M a - dt alpha_f sum F``, the ties' net force on the fluid sum F, the structure's
    rate of momentum at t_{n+1} ``sum mu_i x_i'' + m_s X''``)."""
    pc, dyn = model.structure, model.structure.ga
    cell = BOX ** 3 / N_CELLS ** 3
    pf = np.array([float(np.asarray(model.state.u[a]).sum()) for a in range(3)]) * cell * RHO

    def translations(z, accel=False):
        return (dyn.M_nodes @ dyn._full(z, accel=accel).reshape(-1, 6)[:, :3]).sum(0) + dyn.m * z[:3]

    Phi = pc.F.sum(0)
    ps = translations(dyn.vz) + dt * (0.5 - dyn.alpha_f) * translations(dyn.az) - dt * dyn.alpha_f * Phi
    return pf, ps, Phi, translations(dyn.vdz, accel=True)


def run(model, dt, steps):
    """Step; per step the fluid's and the structure's exchange errors, and the balance's drift;
    the largest structure momentum and tie force seen."""
    pf0, ps0, _, _ = balance(model, dt)
    worst = dict(fluid=0.0, structure=0.0, drift=[], P=0.0, F=0.0)
    for _ in range(steps):
        pf_before = balance(model, dt)[0]
        model.step(dt)
        assert model.failure is None, model.failure
        pf, ps, Phi, rate = balance(model, dt)
        worst["fluid"] = max(worst["fluid"], float(np.abs((pf - pf_before) / dt - Phi).max()))
        worst["structure"] = max(worst["structure"], float(np.abs(rate + Phi).max()))
        worst["drift"].append(float(np.linalg.norm(pf + ps - pf0 - ps0)))
        worst["P"] = max(worst["P"], float(np.linalg.norm(ps)))
        worst["F"] = max(worst["F"], float(np.abs(model.structure.F).max()))
    return worst


def test_a_free_core_and_strip_exchange_momentum_with_the_fluid_exactly_at_every_step():
    """Released bent and twisted, 16 steps of 1 ms: ``(P_f^{n+1} - P_f^n) / dt = sum F`` and
    ``sum mu x'' + m_s X'' = -sum F`` at every step, to 1e-9 of the largest tie force (measured:
    ~1e-16 and ~1e-12 of it); the body moves in all three directions and turns about all three
    axes."""
    dt = 1e-3
    model = coupled(dt)
    w = run(model, dt, 16)
    dyn = model.structure.ga
    print(f"exchange: fluid {w['fluid']:.2e}, structure {w['structure']:.2e} N (largest tie force {w['F']:.2e} N)")
    assert w["fluid"] <= 1e-9 * w["F"] and w["structure"] <= 1e-9 * w["F"]
    assert np.all(np.abs(dyn.X - np.array([0.035, 0.05, 0.05])) > 1e-9)
    assert np.all(np.abs(dyn.vz[3:6]) > 1e-6)


def test_the_total_momentum_of_fluid_strip_and_free_core_is_conserved_at_second_order():
    """The same release over 16 ms at dt = 1 ms and 0.5 ms: the drift of fluid + structure
    momentum (the generalised-alpha balance of :func:`balance`) stays below 5e-5 of the largest
    momentum and falls by more than 3x when dt halves (second order; measured 1.1e-9 and 2.6e-10
    kg m/s, 1.7e-5 and 5.6e-6 of it, 4.2x).  Not round-off: the clamped root's velocity is the core's rigid one, not an
    unknown of the scheme (ibfsi.coupling.spatial_penalty)."""
    drifts = []
    for dt, n in ((1e-3, 16), (5e-4, 32)):
        w = run(coupled(dt), dt, n)
        drifts.append(max(w["drift"]))
        print(f"dt {dt:g}: drift {drifts[-1]:.3e} of the largest momentum {w['P']:.3e} kg m/s")
        assert drifts[-1] <= 5e-5 * w["P"]
    assert drifts[0] / drifts[1] > 3.0


def test_an_undriven_free_body_at_rest_does_not_drift():
    """Straight, at rest, no drive, a heavy and a neutral core: after 20 steps nothing has moved."""
    for rho_c in (3000.0, RHO):
        model = coupled(2e-3, bend=False, core_density=rho_c)
        x0 = model.structure.ga.rod.x.copy()
        for _ in range(20):
            model.step(2e-3)
        dyn = model.structure.ga
        assert model.failure is None
        assert np.abs(dyn.rod.x - x0).max() <= 1e-15
        assert np.abs(dyn.X - np.array([0.035, 0.05, 0.05])).max() <= 1e-15


def test_a_driven_strip_moves_its_neutral_free_core_with_the_exchange_exact():
    """A neutral core (m_s = 0: its ties' stiffness keeps the Newton matrix regular) and the strip
    flapping under an active moment at 20 Hz: the core moves and turns; the exchange stays exact
    (1e-9 of the largest tie force)."""
    EI3 = 105e9 * 0.01 * 0.4e-3 ** 3 / 12
    model = coupled(1e-3, bend=False, core_density=RHO, drive=SineMoment(0.3 * EI3 / 0.03, 20.0))
    w = run(model, 1e-3, 20)
    dyn = model.structure.ga
    moved = float(np.linalg.norm(dyn.X - np.array([0.035, 0.05, 0.05])))
    print(f"core moved {moved:.3e} m, turned {np.abs(dyn.vz[3:6]).max():.3e} rad/s; "
          f"exchange {w['fluid']:.1e}, {w['structure']:.1e} of {w['F']:.1e} N")
    assert moved > 1e-7 and np.abs(dyn.vz[3:6]).max() > 1e-3
    assert w["fluid"] <= 1e-9 * w["F"] and w["structure"] <= 1e-9 * w["F"]


def test_a_free_cores_checkpoint_state_resumes_bitwise():
    """Ten steps, the coupling's state arrays into a freshly built model, ten more: identical to
    twenty straight (positions, triads, velocities, markers)."""
    dt = 1e-3
    a = coupled(dt)
    for _ in range(20):
        a.step(dt)
    b = coupled(dt)
    for _ in range(10):
        b.step(dt)
    saved = {k: np.array(v) for k, v in b.structure.state_arrays().items()}
    u = np.array(b.state.u)
    c = coupled(dt)
    c.structure.load_state_arrays(saved)
    c.fluid.set_velocity(c.state, u, project=False)
    c.state.n_old[...] = b.state.n_old
    c.state.has_n_old = b.state.has_n_old
    c.t, c.steps = b.t, b.steps
    for _ in range(10):
        c.step(dt)
    for k in ("x", "R", "X", "Rc", "vz"):
        np.testing.assert_array_equal(c.structure.ga.state()[k], a.structure.ga.state()[k])
    np.testing.assert_array_equal(c.structure.X, a.structure.X)


@pytest.mark.parametrize("bad", [dict(remove_mean_force=True), dict(scheme="explicit")])
def test_a_free_core_refuses_a_removed_mean_and_the_explicit_scheme(bad):
    from ibfsi.coupling.spatial_penalty import SpatialPenaltyCoupling, free_cored_strip
    from ibfsi.grid import Grid
    from ibfsi.model import FSIModel

    grid = Grid((16,) * 3, (BOX,) * 3)
    st, dyn = free_cored_strip([0.04, 0.05, 0.05], 0.012, [1, 0, 0], [0, 0, 1], 0.03, 0.01, 0.4e-3, 105e9,
                               8500.0, RHO)
    with pytest.raises(ValueError, match="free core"):
        FSIModel(grid, density=RHO, viscosity=1e-3, dtype=np.float64,
                 structure=lambda fl: SpatialPenaltyCoupling(fl, st, grid, 1e-3, integrator=dyn, density=RHO,
                                                             **bad))


# ---------------------------------------------------------------------------- from a case file
FREE_CASE = """[case]
name = "free_core_strip_3d"
[grid]
cells = [20, 20, 20]
length = [0.1, 0.1, 0.1]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[time]
t_end = {t_end}
dt = 1.0e-3
[output]
rerun = false
progress = false
{output}
[structure]
kind = "rod"
angle = 30.0
core_radius = 0.012
core_freedom = "free"
{core}
[[structure.drive]]
name = "pzt"
waveform = "sine"
amplitude = 100.0
frequency = 20.0
ramp_up = 0.02
[[structure.segment]]
length = 0.03
width = 0.01
layer = [ {{ thickness = 0.4e-3, youngs_modulus = 105.0e9, density = 8500.0 }},
          {{ thickness = 0.23e-3, youngs_modulus = 76.5e9, density = 7500.0, actuation = "piezo", e31 = 5.5, drive = "pzt" }} ]
"""


def test_a_case_with_a_free_core_builds_the_spatial_strip_and_exchanges_momentum_exactly():
    """``core_freedom = "free"`` from a case: the spatial coupling with the planar build's
    geometry, sections and core (every element's EA, EI_3, rho A, rho I_3 the layered section's,
    EI_2, GA, GJ strip_resultants'; one layer's torsion G b t^3 / 3 (1 - 0.63 (t/b)(1 - (t/b)^4 /
    12)) as SpatialRod.strip's; no strip marker inside the sphere), the box mean kept,
    the memory estimate's marker count within 10 % of the built one (measured: 85 and 85; 226
    and 214 at 32^3), the piezo bimorph driving it; 30 steps: the exchange exact (1e-9 of the largest tie force),
    the neutral core moved."""
    from ibfsi.build import build_model
    from ibfsi.coupling.spatial_penalty import SpatialPenaltyCoupling
    from ibfsi.io.case import loads_case
    from ibfsi.structure.spatial_build import strip_resultants

    case = loads_case(FREE_CASE.format(t_end=0.03, output="", core=""))
    model = build_model(case)
    pc = model.structure
    assert isinstance(pc, SpatialPenaltyCoupling) and pc.mean_projector is None
    from ibfsi.structure.section import BeamSection, Layer

    rod, dyn = pc.ga.rod, pc.ga
    seg = case.data["structure"]["segment"][0]
    sec = BeamSection.layered(seg["width"], [Layer(ly["thickness"], ly["youngs_modulus"], ly["density"])
                                             for ly in seg["layer"]])
    r = strip_resultants(seg)
    b = seg["width"]
    # the built rod against the section's resultants (EA, EI_3, rho A, rho I_3: the layers' by
    # composite-beam theory) and strip_resultants (EI_2, GA, GJ), element by element
    for got, want in ((rod.Cg[:, 0], sec.axial_stiffness), (rod.Ck[:, 2], sec.bending_stiffness),
                      (rod.Ck[:, 1], r["EI2"]), (rod.Ck[:, 0], r["GJ"]), (rod.Cg[:, 1], r["GA"]),
                      (rod.Cg[:, 2], r["GA"]), (dyn.J[1:-1, 2], sec.rotary_inertia * rod.l0[0]),
                      (dyn.J[1:-1, 1], sec.mass_per_length * b * b / 12 * rod.l0[0])):
        np.testing.assert_allclose(got, want, rtol=1e-12)
    mass = float(dyn.M_nodes.sum())
    assert abs(mass - sec.mass_per_length * seg["length"]) <= 1e-12 * mass
    # one layer: GJ and EI_2 as SpatialRod.strip's (Roark's thin rectangle, t b^3 / 12)
    one = SpatialRod.strip(np.array([[0, 0, 0], [1, 0, 0.0]]), 0.01, 0.4e-3, 105e9)
    r1 = strip_resultants({"width": 0.01, "layer": [{"thickness": 0.4e-3, "youngs_modulus": 105e9,
                                                      "poisson_ratio": None}]})
    assert abs(r1["GJ"] - one.Ck[0, 0]) <= 1e-13 * one.Ck[0, 0]
    assert abs(r1["EI2"] - one.Ck[0, 1]) <= 1e-13 * one.Ck[0, 1]
    # no strip marker inside the sphere (the planar layout's rule)
    Y = pc.targets()[: pc.n_rod_markers]
    assert np.linalg.norm(Y - pc.st.core_center, axis=1).min() >= pc.st.core_radius
    # the memory estimate's marker count (ibfsi.memory.structure_bytes: 3 (3 m)^2 doubles for the
    # ties' dense matrices, plus the Green's tensor and a fluid state) is the coupling's
    from ibfsi.memory import structure_bytes

    cells = math.prod(case.data["grid"]["cells"])
    m_est = math.sqrt((structure_bytes(case) - 9 * cells * 8 - 9 * cells * 8) / 24) / 3
    print(f"markers: estimated {m_est:.1f}, built {pc.n_markers}")
    assert abs(m_est - pc.n_markers) <= 0.1 * pc.n_markers
    global N_CELLS
    saved, N_CELLS = N_CELLS, 20
    try:
        w = run(model, 1e-3, 30)
    finally:
        N_CELLS = saved
    dyn = pc.ga
    moved = float(np.linalg.norm(dyn.X - pc.st.core_center))
    print(f"case: core moved {moved:.3e} m; exchange {w['fluid']:.1e}, {w['structure']:.1e} of {w['F']:.1e} N")
    assert moved > 1e-8
    assert w["fluid"] <= 1e-9 * w["F"] and w["structure"] <= 1e-9 * w["F"]
    # ParaView's view: the strip's line and the core's points, with their velocities (the core's
    # rigid, V + omega x r) and the strip's width axis
    mesh = pc.to_meshio()
    assert [c.type for c in mesh.cells] == ["line", "vertex"]
    assert len(mesh.points) == rod.n + len(pc.st.core_areas)
    np.testing.assert_allclose(np.linalg.norm(mesh.point_data["width_axis"][1:rod.n - 1], axis=1), seg["width"],
                               rtol=1e-12)


def test_a_free_core_run_killed_and_resumed_is_bitwise(tmp_path):
    """The CLI run (diagnostics with the core's six dofs, summary with its mean speed per cycle)
    SIGKILLed after its first checkpoint and resumed: the diagnostics and the core's summary bit
    for bit the uninterrupted run's."""
    import json

    from tests.helpers import run_killed_and_resumed

    (tmp_path / "case.toml").write_text(FREE_CASE.format(t_end=0.1, output="checkpoint_every = 0.03", core=""))
    full_dir, out = run_killed_and_resumed(tmp_path / "case.toml", tmp_path)
    s_full = json.loads((full_dir / "summary.json").read_text())
    assert s_full["status"] == "completed" and s_full["core_cycles"] == 2
    assert s_full["core_max_displacement"] > 1e-8
    head = (full_dir / "diagnostics.csv").read_text().splitlines()[0]
    for col in ("core_z", "core_roll_deg", "core_yaw_deg", "core_pitch_deg", "core_velocity_width",
                "core_fluid_moment_roll"):
        assert col in head
    assert (full_dir / "diagnostics.csv").read_text() == (out / "diagnostics.csv").read_text()
    s_part = json.loads((out / "summary.json").read_text())
    for k, v in s_full.items():
        if k.startswith("core_"):
            assert s_part[k] == v, k


@pytest.mark.parametrize("extra, key", [
    ('core_shape = "plate"\ncore_size = [0.02, 0.01, 0.001]\ncore_inertia = 1e-6', "core_inertia"),
    ("initial_deflection = 1e-3", "initial_deflection"),
    ("remove_mean_force = true", "remove_mean_force"),
    ("WIDTH", "segment"),
    ("GIVEN", "segment"),
])
def test_a_free_core_refuses_what_is_not_built_for_it_by_name(extra, key):
    from ibfsi.errors import CaseError
    from ibfsi.io.case import loads_case

    text = FREE_CASE.format(t_end=0.01, output="", core="")
    if extra == "WIDTH":            # narrower than thick: the torsion constant's formula fails
        text = text.replace("width = 0.01", "width = 0.5e-3")
    elif extra == "GIVEN":          # a given resultant: no layers to build shear and torsion from
        text = text.replace("length = 0.03\n", "length = 0.03\nbending_stiffness = 1e-3\n")
    elif extra.startswith("[["):
        text += extra + "\n"
    else:
        text = text.replace('core_radius = 0.012\n', 'core_radius = 0.012\n' + extra + "\n")
    if "core_shape" in extra:
        text = text.replace("core_radius = 0.012\n", "")
    with pytest.raises(CaseError, match=key):
        loads_case(text)


def test_a_free_core_in_2d_is_refused():
    from ibfsi.errors import CaseError
    from ibfsi.io.case import loads_case

    text = FREE_CASE.format(t_end=0.01, output="", core="").replace("cells = [20, 20, 20]", "cells = [20, 20]") \
        .replace("length = [0.1, 0.1, 0.1]", "length = [0.1, 0.1]")
    with pytest.raises(CaseError, match="3D only"):
        loads_case(text)


@pytest.mark.parametrize("shape", ["sphere", "plate"])
def test_a_free_core_moving_in_its_plane_follows_the_planar_core(shape):
    """The same case with ``core_freedom = "planar"`` (the planar rod, Euler-Bernoulli, and a
    three-dof core): nothing but the sphere's Fibonacci points breaks the rod plane's symmetry, so
    the free core must follow the planar one in that plane, up to the two rods' formulations (the
    spatial strip's shear, rotary inertia about three axes).  40 steps of the piezo drive:
    the core's in-plane displacement within 2e-3 of the planar core's largest (measured 4.4e-4),
    the tip within 1e-4 of its largest displacement (measured 3.0e-5), the motion out of the plane
    below 3e-3 of the in-plane (measured 1.2e-3: the sphere's points).  A plate head (20 x 10 x
    1 mm, 3000 kg/m^3, its sheet of points symmetric about the plane; the cuboid's inertia
    tensor): measured 1.4e-4, 5.3e-5, 0 (its points are symmetric).  The drive probe's rows
    follow the planar ones: the named point's deflection from the carried root and the
    actuators' power within 1e-3 of their largest (measured 2.6e-5, 4.8e-5; plate 2.4e-5,
    9.4e-5), the root's thrust within 5e-3 (1.4e-3, 2.2e-3: the root element's axial force and
    inertia in the two rod formulations, of either sign from step to step)."""
    from ibfsi.build import build_model
    from ibfsi.io.case import loads_case
    from ibfsi.build import make_probes

    core = ("" if shape == "sphere" else
            'core_shape = "plate"\ncore_size = [0.02, 0.01, 0.001]\ncore_density = 3000.0')
    text = FREE_CASE.format(t_end=0.1, output="", core=core) + \
        '[[structure.point]]\nname = "mid"\narc_length = 0.015\n'
    if shape == "plate":
        text = text.replace("core_radius = 0.012\n", "")
    hist, drive = {}, {}
    for freedom in ("free", "planar"):
        case = loads_case(text.replace('core_freedom = "free"', f'core_freedom = "{freedom}"'))
        model = build_model(case)
        pc = model.structure
        probe = [p for p in make_probes(case, model, 1e-3) if p.name == "drive"][0]
        rows, drows = [], []
        for _ in range(40):
            model.step(1e-3)
            assert model.failure is None
            drows.append([probe.row(model, None)[k] for k in ("mid_deflection", "thrust", "actuator_power")])
            if freedom == "free":
                X, tip = pc.ga.X - pc.st.core_center, pc.ga.rod.x[-1]
            else:
                X, tip = pc.st.core_box(pc.ga.q) - pc.st.core.center, pc.box_positions()[-1]
            rows.append(np.concatenate([X, tip]))
        hist[freedom] = np.array(rows)
        drive[freedom] = np.array(drows)
        tip0 = (pc.ga.rod.X0[-1] if freedom == "free" else pc.st.root + pc.st.rod.X0[-1, 0] * pc.st.axis)
        hist[freedom][:, 3:] -= tip0
    a, b = hist["free"], hist["planar"]
    plane = [0, 2]
    core_err = np.abs(a[:, plane] - b[:, plane]).max() / np.abs(b[:, plane]).max()
    tip_err = np.abs(a[:, 3:][:, plane] - b[:, 3:][:, plane]).max() / np.abs(b[:, 3:][:, plane]).max()
    out_of_plane = np.abs(a[:, [1, 4]]).max() / np.abs(a[:, 3:][:, plane]).max()
    d_err = np.abs(drive["free"] - drive["planar"]).max(axis=0) / np.abs(drive["planar"]).max(axis=0)
    print(f"free vs planar ({shape}): core {core_err:.2e}, tip {tip_err:.2e}; out of the plane "
          f"{out_of_plane:.2e}; drive rows (point, thrust, power) {d_err}")
    assert np.abs(b[:, plane]).max() > 1e-8 and np.abs(b[:, 3:]).max() > 1e-6
    assert core_err <= 2e-3 and tip_err <= 1e-4 and out_of_plane <= 3e-3
    assert np.all(np.abs(drive["planar"]).max(axis=0) > 0)
    assert d_err[0] <= 1e-3 and d_err[1] <= 5e-3 and d_err[2] <= 1e-3


@pytest.mark.parametrize("balanced", [True, False])
def test_a_heavy_free_cores_weight_and_the_boxs_balance_of_it(balanced):
    """A 3000 kg/m^3 sphere under gravity (0, 0, -9.81), W = (m - rho V) g: every step the
    structure's rate of momentum is ``W - sum F`` and the fluid's ``sum F + f V_box``, with the
    balance ``f = -W / V_box`` along all three directions (nothing holds a free core; ibfsi.build.
    weight_balance): the box's momentum is conserved, to 1e-9 of the largest tie force per step;
    without the balance it grows by W per second (measured to the same).  The core sinks."""
    from ibfsi.build import build_model
    from ibfsi.io.case import loads_case

    core = 'core_density = 3000.0\ngravity = [0.0, 0.0, -9.81]' + ("" if balanced else "\ngravity_balance = false")
    case = loads_case(FREE_CASE.format(t_end=0.02, output="", core=core))
    model = build_model(case)
    pc, dyn = model.structure, model.structure.ga
    V = 4.0 / 3.0 * math.pi * 0.012 ** 3
    W = (3000.0 - RHO) * V * np.array([0.0, 0.0, -9.81])
    np.testing.assert_allclose(dyn.core_force, W, rtol=1e-14)
    global N_CELLS
    saved, N_CELLS = N_CELLS, 20
    try:
        worst_f, worst_s, F_max = 0.0, 0.0, 0.0
        for _ in range(20):
            pf0 = balance(model, 1e-3)[0]
            model.step(1e-3)
            assert model.failure is None
            pf, _, Phi, rate = balance(model, 1e-3)
            f_box = -W if balanced else np.zeros(3)
            worst_f = max(worst_f, float(np.abs((pf - pf0) / 1e-3 - Phi - f_box).max()))
            worst_s = max(worst_s, float(np.abs(rate + Phi - W).max()))
            F_max = max(F_max, float(np.abs(pc.F).max()), float(np.abs(W).max()))
    finally:
        N_CELLS = saved
    print(f"weight ({'balanced' if balanced else 'unbalanced'}): fluid {worst_f:.1e}, structure {worst_s:.1e} "
          f"of {F_max:.1e} N; core z {dyn.X[2] - 0.05:+.3e} m")
    assert worst_f <= 1e-9 * F_max and worst_s <= 1e-9 * F_max
    assert dyn.X[2] - pc.st.core_center[2] < -1e-7
