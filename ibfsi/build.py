"""The translation layer: a validated case becomes the model's objects.

This module, with the registry entries' own builders and the structure's builder
(:mod:`ibfsi.structure.build`), turns a case into objects; every constructor it calls
takes explicit arguments:

* :func:`build_model`: the grid, the Navier-Stokes solver of the array backend
  (:func:`fluid_class`), the initial velocity (``fluid.initial`` registry), and the immersed body;
* :func:`build_body`: the mesh with its fibres (``body.shape`` registry), the material (its
  ``material.law`` entry, ibfsi.solid.laws, and ``material.viscosity``), the activation
  (``activation.pattern`` registry), the transfer points;
* :func:`build_structure_coupling`: a ``[structure]`` (a rod or a held body), its integrator
  and its coupling to the fluid (:mod:`ibfsi.coupling.penalty`);
* :func:`make_probes`: the probes (``PROBES`` registry) of this case.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from . import backend
from .activation import Activation
from .activation import from_section as activation_from_section
from .bodies.body import ImmersedBody
from .catalog import BODY_SHAPES, INITIAL_FIELDS, PROBES
from .grid import Grid, default_mesh_spacing
from .probe import ALWAYS, OF_SHAPE, WITH_BODY, Probe
from .schedules import uniform_step  # noqa: F401  (re-exported: build.uniform_step)
from .solid.laws import MATERIAL_LAWS, shear_modulus
from .solid.mesh import SolidMesh


def grid_of(case) -> Grid:
    g = case.grid
    return Grid(list(g.cells), list(g.length), geometry=g.geometry, wall=g.wall or "free_slip")


def axisymmetric(case) -> bool:
    return case.grid.geometry == "axisymmetric"


def body_center(case) -> np.ndarray:
    """``body.center``, else the box centre; a bell's height is centred in the box."""
    b = case.body
    if b.center is not None:
        return np.asarray(b.center, float)
    c = np.asarray(case.grid.length, float) / 2
    if axisymmetric(case):
        c[0] = 0.0   # a body of revolution: on the axis
    entry = BODY_SHAPES[b.shape]
    if entry.height is not None:
        c[-1] -= entry.height(b) / 2
    return c


def build_mesh(case, grid) -> SolidMesh:
    """The case's body mesh; for a fibred shape with its ``body_data`` (fibres, muscle, ...)."""
    b = case.body
    if b.mesh_file is not None:
        b = dataclasses.replace(b, mesh_file=str(case.base_dir / b.mesh_file))
    # default node spacing: one grid cell over body.point_density (half a cell by default), so
    # that the nodes are the transfer points; coarser meshes switch to quadrature points (body.transfer)
    h = b.mesh_spacing or default_mesh_spacing(min(grid.h), b.point_density)
    entry = BODY_SHAPES[b.shape]
    try:
        if grid.axisymmetric:
            mesh = entry.meridian(b, body_center(case), h)
        else:
            mesh = entry.build(b, body_center(case), h)
    except ValueError as e:
        if b.shape != "mesh":
            raise
        from .errors import CaseError

        raise CaseError([f"{case.source}: [body] mesh_file: {e}"]) from None
    if mesh.body_data is not None and case.activation.muscle == "all":
        mesh.body_data = dataclasses.replace(mesh.body_data, muscle=np.ones(mesh.n_elements, dtype=bool))
    return mesh


def build_activation(case) -> Activation | None:
    a = case.activation
    if a.pattern == "none":
        return None
    t_max = a.tension if a.tension is not None else a.tension_ratio * shear_modulus(case)
    return activation_from_section(a, t_max)


def transfer_mode(case, grid) -> str:
    """``body.transfer``; "auto" means nodal for a generated mesh whose target node spacing is
    at most h / point_density (IBAMR's rule for nodal coupling: about h/2; the longest edges of
    the structured simplex meshes reach 1.5x that, well inside the 4-cell kernel support) and
    the strict per-element rule of TransferPoints otherwise (user meshes, coarse spacings)."""
    b = case.body
    if b.transfer != "auto" or b.shape == "mesh":
        return b.transfer
    target = b.mesh_spacing or default_mesh_spacing(min(grid.h), b.point_density)
    return "nodal" if target <= min(grid.h) / b.point_density * (1 + 1e-12) else "auto"


def build_body(case, grid) -> ImmersedBody:
    mesh = build_mesh(case, grid)
    b = case.body
    x0 = None
    if b.initial_stretch is not None:
        c = mesh.points.mean(axis=0) if b.center is None else np.asarray(b.center)
        if grid.axisymmetric:   # about the centre on the axis: r scaled, the axis kept
            c = body_center(case)
        x0 = c + (mesh.points - c) * np.asarray(b.initial_stretch)
    material = MATERIAL_LAWS[case.material.law].material(case.material)
    return ImmersedBody(mesh, material, grid, activation=build_activation(case),
                        x0=x0, kernel=b.kernel, transfer=transfer_mode(case, grid),
                        point_density=b.point_density, name=b.shape,
                        viscosity=case.material.viscosity)


def initial_velocity(case, grid) -> np.ndarray:
    f = case.fluid
    try:
        return INITIAL_FIELDS[f.initial].build(grid, f, case.base_dir)
    except (OSError, ValueError) as e:
        if f.initial != "file":
            raise
        from .errors import CaseError

        raise CaseError([f"{case.source}: [fluid] initial_file: {e}"]) from None


def build_structure_coupling(case, fluid, grid):
    """The case's structure (ibfsi.structure.build), its generalised-alpha integrator (started
    from rest, bent to ``structure.initial_deflection`` if given) and its penalty coupling."""
    from .coupling.penalty import PenaltyCoupling
    from .structure.actuators import RodActuation
    from .structure.build import build_structure
    from .structure.integrator import GeneralizedAlpha, static_solve
    from .structure.keys import has_core

    s = case.structure
    remove_mean = s.remove_mean_force if s.remove_mean_force is not None else s.kind != "held"
    if s.kind == "rod" and has_core(case.data["structure"]) and s.remove_mean_force is None:
        remove_mean = None        # a moving core: set below from its freedom
    common = dict(density=case.fluid.density, scheme=s.coupling, mobility_refresh=s.mobility_refresh,
                  mobility_floor=s.mobility_floor, mobility_tolerance=s.mobility_tolerance,
                  damping_factor=s.penalty_damping,
                  stiffness_factor=s.penalty_stiffness or (2.5e4 if s.coupling == "implicit" else 2.5),
                  remove_mean_force=remove_mean, driving_force=s.driving_force)
    if s.kind == "rod":
        common["marker_spacing"] = s.marker_spacing
    _, dt = uniform_step(case)
    if s.kind == "held":
        from .structure.held import held_ball, held_sphere_meridian

        # markers one cell apart (docs/structures/marker_criteria.md: h/2 fails the conditioning
        # and tie-stiffness criteria for the 2D circle)
        spacing = s.marker_spacing or min(grid.h)
        if grid.axisymmetric:   # a sphere on the axis: its meridian's rings (held.py)
            zc = s.center[1] if s.center is not None else grid.length[1] / 2
            body = held_sphere_meridian(zc, s.radius, spacing)
        else:
            center = s.center if s.center is not None else np.asarray(grid.length, float) / 2
            body = held_ball(center, s.radius, spacing)
        return PenaltyCoupling(fluid, body, grid, dt, body_velocity=s.velocity,
                               velocity_ramp=s.velocity_ramp, **common)
    st = build_structure(case)
    if st.core is not None and s.core_freedom == "free":     # six dofs: a spatial strip
        from .coupling.spatial_penalty import SpatialPenaltyCoupling
        from .structure.spatial_build import build_free_core

        body, dyn = build_free_core(case, st, s.rho_infinity)
        dyn.actuation = RodActuation.from_case(case.data["structure"], st.element_segment, st.widths)
        dyn.start(in_fluid=True)          # a_0 = 0, as the planar rod's in the implicit coupling
        common["remove_mean_force"] = False
        _add_weight_balance(common, st, case, grid)
        return SpatialPenaltyCoupling(fluid, body, grid, dt, integrator=dyn, **common)
    system, con = st.rod, st.constraints
    if st.core is not None:
        from .structure.build import core_system

        system, con = core_system(st)
        if remove_mean is None:
            common["remove_mean_force"] = core_mean_projector(st, grid.dim)
        _add_weight_balance(common, st, case, grid)
    ga = GeneralizedAlpha(system, con, rho_inf=s.rho_infinity,
                          variant="bossak" if s.coupling == "implicit" else "chung_hulbert")
    ga.actuation = RodActuation.from_case(case.data["structure"], st.element_segment, st.widths)
    if case.data["structure"].get("linkage"):        # the diaphragm's load on the arms (set_load)
        from .structure.linkage_load import DiaphragmLinkage

        DiaphragmLinkage.from_case(case.data["structure"], st, st.rod.ndof).attach(ga, dt)
    if s.initial_deflection:
        rod = st.rod
        EI_tip = rod.EI[-1]
        fe = np.zeros(rod.ndof)
        L = float(np.sum(rod.l0))
        fe[-2] = 3 * EI_tip * s.initial_deflection / L ** 3   # a first guess, then scaled to the target
        q = static_solve(rod, st.constraints, fe, load_steps=4)
        for _ in range(20):
            got = q[-2] - rod.X0[-1, 1]
            if abs(got - s.initial_deflection) <= 1e-10 * abs(s.initial_deflection):
                break
            fe *= s.initial_deflection / got
            q = static_solve(rod, st.constraints, fe, load_steps=4, q0=q)
        if st.core is None:
            ga.q = q
        else:            # every arm bent alike, each in its own plane
            ga.q = np.concatenate([q] * st.n_arms + [st.core.reference()])
    # implicit coupling: a_0 = 0, since the vacuum a_0 lacks the fluid's added mass, which that
    # solve carries (integrator.start); the partitioned scheme's structure sees M alone, so its
    # consistent a_0 is the vacuum one
    ga.start(in_fluid=s.coupling == "implicit")
    return PenaltyCoupling(fluid, st, grid, dt, integrator=ga, **common)


def _add_weight_balance(common: dict, st, case, grid) -> None:
    """Add :func:`weight_balance`'s force density, if any, to the coupling's driving force."""
    balance = weight_balance(st, case.data["structure"], grid)
    if balance is not None:
        drive = case.structure.driving_force
        common["driving_force"] = list(np.asarray(drive or np.zeros(grid.dim), float) + balance)


def weight_balance(st, s: dict, grid):
    """The uniform force density on the fluid that holds a core's net weight ``W = (m - rho V) g``
    along its free directions (``structure.gravity_balance``, default on with ``gravity``):
    ``f = -(I - P_c) W / V_box``, ``P_c`` the directions the support holds
    (:func:`core_mean_projector`), ``V_box`` the box's volume (2D: its area times the core's
    span).  It stands for the mean pressure gradient of a tank's floor in a periodic box
    (Uhlmann 2005, J. Comput. Phys. 209:448, for settling particles), so that the box's momentum
    is conserved (tests/validation/test_free_core.py); None when there is nothing to balance."""
    if s.get("gravity") is None or s.get("gravity_balance") is False:
        return None
    core = st.core
    W = (core.mass - core.fluid_mass) * np.asarray(s["gravity"], float)
    Pc = core_mean_projector(st, grid.dim)
    held = np.eye(grid.dim) if Pc is True else (np.zeros((grid.dim, grid.dim)) if Pc is False else Pc)
    W_free = (np.eye(grid.dim) - held) @ W
    if not np.any(W_free):
        return None
    volume = float(np.prod(grid.length)) * (core.span if grid.dim == 2 else 1.0)
    return -W_free / volume


def core_mean_projector(st, dim: int):
    """The directions along which the box mean of the ties' force is removed with a rigid core:
    those the structure cannot move in as a whole, whose support (clamp, tether, the plane)
    takes the reaction.  Along a free direction the mean is kept, so that the fluid, the rod and
    the core exchange momentum exactly (tests/validation/test_free_core.py): ``clamped``: all;
    ``tethered`` and ``tethered_pitch``: all but the rod's axis (with arms, tethered: all but the
    core's axis); ``planar``: the out-of-plane axis (3D), none in 2D; ``free``: none."""
    if st.armed:
        free = [st.core.axis] if st.core.freedom == "tethered" else []
    else:
        free = {"clamped": [], "tethered": [st.axis], "tethered_pitch": [st.axis],
                "planar": [st.axis, st.normal], "free": list(np.eye(dim))}[st.core.freedom]
    Pc = np.eye(dim)
    for e in free:
        Pc -= np.outer(e, e)
    Pc[np.abs(Pc) < 1e-15] = 0.0
    if not np.any(Pc):
        return False
    if np.allclose(Pc, np.eye(dim), atol=0, rtol=0):
        return True
    return Pc


def fluid_class(axisymmetric_grid: bool = False, axial_flux: float | None = None):
    """The Navier-Stokes class of the array backend in use: NumPy arrays (``NavierStokes``) or
    device-resident torch tensors (``backend.arrays = "torch"``: ``torch_path.TorchNavierStokes``);
    both run the one step of ``navier_stokes.NavierStokes.step``; on an axisymmetric grid
    ``fluid.axisymmetric.AxisymmetricNavierStokes``, the same step with the cylindrical operators
    (holding the net axial flux at ``axial_flux`` m^3/s when given)."""
    if axisymmetric_grid:
        if backend.current().arrays == "torch":
            raise ValueError("backend.arrays: 'torch' is not available with grid.geometry = "
                             "'axisymmetric' (use numpy)")
        from .fluid.axisymmetric import AxisymmetricNavierStokes

        if axial_flux is not None:   # the net axial flux held (fluid/axisymmetric.py)
            return functools.partial(AxisymmetricNavierStokes, axial_flux=axial_flux)
        return AxisymmetricNavierStokes
    if backend.current().arrays == "torch":
        from .fluid.torch_path import TorchNavierStokes

        return TorchNavierStokes
    from .fluid.navier_stokes import NavierStokes

    return NavierStokes


def build_model(case):
    from .model import FSIModel

    grid = grid_of(case)
    dtype = backend.real_dtype()
    body = build_body(case, grid) if case.has_body else None
    structure = None
    if case.data["structure"]["kind"] != "none":
        structure = lambda fluid: build_structure_coupling(case, fluid, grid)  # noqa: E731
    return FSIModel(grid, density=case.fluid.density, viscosity=case.fluid.viscosity, dtype=dtype,
                    body=body, initial_velocity=initial_velocity(case, grid),
                    cfl_limit=case.time.cfl_limit, structure=structure,
                    fluid_class=fluid_class(grid.axisymmetric, case.fluid.axial_flux))


def make_probes(case, model, dt: float) -> list[Probe]:
    """Every registered probe whose scope covers this case and whose builder accepts it, in
    registration order (so diagnostics.csv columns keep their order)."""
    listed = ()
    if case.has_body:
        entry = BODY_SHAPES[case.body.shape]
        listed = entry.meridian_probes if axisymmetric(case) else entry.probes
    probes: list[Probe] = []
    for entry in PROBES:
        wanted = (entry.scope == ALWAYS or (entry.scope == WITH_BODY and case.has_body)
                  or (entry.scope == OF_SHAPE and entry.name in listed))
        if wanted:
            p = entry.build(case, model, dt)
            if p is not None:
                probes.append(p)
    return probes


def turn_plane_direction(case, model):
    """The horizontal unit vector of the turn plane (snapshots, rerun, plane vorticity): the
    pacemaker's azimuth (``activation.pacemaker_angle``; x by default), in the model's dimension."""
    from .bodies.bell_metrics import pacemaker_direction

    return pacemaker_direction(case.activation.pacemaker_angle, model.grid.dim)

