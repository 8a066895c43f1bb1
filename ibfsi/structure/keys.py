"""The case keys of ``[structure]`` (pure Python: the schema imports this, never the numerics).

A structure is a chain of segments from its root (clamped by default) to its tip; each segment
has a width and either layers (``[[structure.segment.layer]]``, bottom to top, whose resultants
EA, EI, rho A come from :mod:`ibfsi.structure.section`) or its resultants given directly (for
parts such as flexure hinges that are described by an equivalent stiffness).  Given resultants
override those of the layers, so a document's printed stiffness can be used beside its layers.
"""

from __future__ import annotations

from ..keys import REQUIRED, Key
from .actuation import DRIVE, LAYER_ACTUATION, check_actuation
from .linkage import LINKAGE, check_linkage

STRUCTURE_KINDS = ("none", "rod", "plate", "held")
CORE_FREEDOMS = ("clamped", "tethered", "tethered_pitch", "planar", "free")   # ibfsi.structure.core

LAYER = (
    ("name", Key("str", "", "a label (printed with the section)")),
    ("thickness", Key("float", REQUIRED, "layer thickness", unit="m", gt=0)),
    ("youngs_modulus", Key("float", REQUIRED, "Young's modulus E", unit="Pa", gt=0)),
    ("density", Key("float", REQUIRED, "density", unit="kg/m^3", gt=0)),
    ("poisson_ratio", Key("float", None, "Poisson's ratio nu (plates: required; a rod on a free core: its shear and torsion stiffness, default 0.3; other rods do not use it)",
                          min=0, max=0.499)),
) + LAYER_ACTUATION

POINT = (
    ("name", Key("str", REQUIRED, "the point's name (its outputs are <name>_peak_to_peak, ...)")),
    ("arc_length", Key("float", REQUIRED, "its distance from the root along the rod", unit="m", min=0)),
)

SEGMENT = (
    ("name", Key("str", "", "a label (printed with the modes)")),
    ("length", Key("float", REQUIRED, "length along the rod", unit="m", gt=0)),
    ("width", Key("float", REQUIRED, "width across the rod (the span the fluid sees)", unit="m", gt=0)),
    ("layer", Key("tables", [], "the layers through the thickness, bottom to top", fields=LAYER)),
    ("bending_stiffness", Key("float", None, "EI, overrides the layers'", unit="N m^2", gt=0)),
    ("axial_stiffness", Key("float", None, "EA, overrides the layers'", unit="N", gt=0)),
    ("mass_per_length", Key("float", None, "rho A, overrides the layers'", unit="kg/m", gt=0)),
)

KEYS = {
    "kind": Key("str", "none", "a structure with its own mass and stiffness (rod: a planar "
                "geometrically exact beam; plate: a rectangular Kirchhoff plate of layered segments, "
                "for `ibfsi modes` in vacuum) or a rigid body held in place (held: a circle in 2D, a "
                "sphere in 3D, its surface tied to fixed targets)", choices=STRUCTURE_KINDS),
    "radius": Key("float", None, "held: the body's radius", unit="m", gt=0),
    "center": Key("floats", None, "held: the body's centre (default: the box centre; axisymmetric: [0, z] on the axis, "
                  "default z = L_z / 2)", unit="m", length=(2, 3)),
    "velocity": Key("floats", None, "held, axisymmetric geometry: the body translates at this "
                    "velocity [0, w] along the axis through the fluid (run in its frame: the targets "
                    "stay on the grid, the fluid's velocity is the lab frame's, the wall at rest), e.g. "
                    "a sphere falling along a pipe (default: at rest)", unit="m/s", length=(2, 3)),
    "velocity_ramp": Key("float", None, "held, moving: the velocity rises from rest to its value over "
                         "this time by a half cosine (default: 100 time steps; an impulsive start leaves "
                         "the ties' force alternating from step to step)", unit="s", min=0),
    "marker_spacing": Key("float", None, "spacing of a rod's markers along it (and across its width "
                          "in 3D), or of a held body's surface points (default: one grid cell)",
                          unit="m", gt=0),
    "driving_force": Key("floats", None, "a uniform force density on the fluid (a mean pressure "
                         "gradient), e.g. driving flow past a held body", unit="N/m^3", length=(2, 3)),
    "remove_mean_force": Key("bool", None, "remove the box mean of the ties' force from the fluid "
                             "(default: true for a clamped rod, whose support takes the reaction; "
                             "false for a held body, whose drag balances driving_force; with a core, "
                             "along the directions it cannot move in only, so that fluid, rod and core "
                             "exchange momentum exactly)"),
    "root": Key("floats", None, "position of the root (default: the box centre)", unit="m", length=(2, 3)),
    "angle": Key("float", 0.0, "direction root -> tip, from the x axis towards the last axis",
                 unit="deg", min=-360, max=360),
    "element_length": Key("float", None, "target element length (default: half a grid cell)",
                          unit="m", gt=0),
    "clamp": Key("str", "root", "the root is clamped (position and rotation fixed) or free",
                 choices=("root", "none")),
    "rho_infinity": Key("float", 0.8, "generalised-alpha spectral radius at infinite frequency "
                        "(1: no numerical damping)", min=0, max=1),
    "coupling": Key("str", "implicit", "how the structure is tied to the fluid: implicit (the fluid's "
                    "response inside the structure's solve; stable for light structures in water) or "
                    "explicit (the partitioned penalty IB method of Kim & Peskin 2007)",
                    choices=("implicit", "explicit")),
    "mobility_refresh": Key("float", 0.1, "implicit coupling: recompute the fluid's mobility at the "
                            "markers when they have moved this many grid cells", gt=0),
    "mobility_floor": Key("float", 0.001, "implicit coupling: floor added to the fluid's mobility at the "
                          "markers, as a fraction of its largest eigenvalue", min=0),
    "mobility_tolerance": Key("float", 0.5, "implicit coupling: correct a moving structure's (stale) mobility "
                              "by the fluid's current response until the change is below this fraction of "
                              "the floor's share of the markers' motion (0: no correction, the scheme "
                              "before 2026-12-24; ibfsi.coupling.penalty._solve_ties)", min=0),
    "penalty_stiffness": Key("float", None, "tie spring kappa = c rho h / dt^2 per unit area (default: "
                             "2.5 explicit, IBAMR's target points; 2.5e4 implicit, nearly no-slip)", gt=0),
    "penalty_damping": Key("float", 1.5, "tie damper eta = c rho h / dt per unit area (IBAMR: 1.5)", min=0),
    "initial_deflection": Key("float", 0.0, "start from rest, bent by a tip load to this tip deflection "
                              "(along the rod's normal), and released", unit="m"),
    "modes": Key("int", 6, "how many natural modes `ibfsi modes` computes", min=1, max=200),
    "segment": Key("tables", [], "the segments from root to tip ([[structure.segment]])", fields=SEGMENT),
    "drive": Key("tables", [], "voltage drives of the layers' actuation laws ([[structure.drive]]; "
                 "ibfsi.structure.actuation)", fields=DRIVE),
    "point": Key("tables", [], "named points along a rod whose motion is reported (the tip always "
                 "is, as 'tip')", fields=POINT),
    "core_radius": Key("float", None, "rod: a rigid core (a circle in 2D, a sphere in 3D) of this radius "
                       "that the rod's root is clamped to and that moves with it, tied to the fluid "
                       "through its surface (ibfsi.structure.core; default: none, the root clamped in place)",
                       unit="m", gt=0),
    "core_freedom": Key("str", None, "the core's freedom: clamped (held in place; the default), tethered "
                        "(free along the rod's reference axis only), tethered_pitch (along that axis and in pitch), planar (x, z and pitch in the rod's "
                        "bending plane); free (all six, 3D: a spatial strip with torsion and both bendings on a "
                        "sphere or a plate; ibfsi.coupling.spatial_penalty)", choices=CORE_FREEDOMS),
    "core_shape": Key("str", "sphere", "the core's shape: sphere (a circle in 2D; structure.core_radius) "
                      "or plate (a rigid flat plate in the plane of the rod's axis and width, as a fish's "
                      "head plate, one sheet of surface points; structure.core_size)", choices=("sphere", "plate")),
    "core_size": Key("floats", None, "plate core: [length along the rod's axis, height across its width "
                     "(3D; in 2D the root segment's width spans it, as every 2D core), thickness along its "
                     "normal (its volume only: the sheet of points is not resolved across it)]", unit="m",
                     length=(3,), gt=0),
    "core_density": Key("float", None, "the core's density (default: the fluid's, neutrally buoyant)",
                        unit="kg/m^3", gt=0),
    "core_mass": Key("float", None, "the core's mass, instead of core_density (2D: of its span, the root "
                     "segment's width)", unit="kg", gt=0),
    "core_inertia": Key("float", None, "the core's moment of inertia about its centre for the pitch "
                        "(core_freedom = 'free': about all three axes) (default: uniform, 1/2 m a^2 in 2D, "
                        "2/5 m a^2 in 3D)", unit="kg m^2", gt=0),
    "core_offset": Key("floats", None, "where the rod's root sits from the core's centre, along the rod's "
                       "axis and normal (default: [core_radius, 0], on its surface; a plate: [length / 2, 0], its rear edge)", unit="m", length=(2,)),
    "core_force": Key("floats", None, "a constant force on the core (box components; 2D: on its span), "
                      "e.g. a tow", unit="N", length=(2, 3)),
    "arms": Key("int", 1, "rod with a core, 3D: this many copies of the rod (arms) on the core, arm k "
                "turned by 360 k / arms deg about core_axis through the core's centre, each driven by "
                "the case's drives in phase (ibfsi.structure.core, ArmedCore); arms > 1 needs core_freedom "
                "clamped or tethered", min=1, max=64),
    "core_axis": Key("floats", None, "rod with a core, 3D: the core's axis, a box direction in the rod's "
                     "bending plane (default: the rod's reference axis): tethered, the core moves along it "
                     "only; with arms > 1, the arms are turned about it", length=(3,)),
    "root_joint": Key("str", "clamped", "arms on a core (structure.arms > 1 or core_axis): each arm's "
                      "root is clamped to the core (position and rotation slaved to it) or a pin (a hinge: "
                      "position slaved, rotation free, no moment transmitted; ibfsi.structure.core)",
                      choices=("clamped", "pin")),
    "linkage": Key("tables", [], "arms on a core: a lumped actuator in the core driving every arm "
                   "through a linkage at a point along it ([structure.linkage], one table; "
                   "ibfsi.structure.linkage)", fields=LINKAGE, length=(0, 1)),
    "gravity": Key("floats", None, "gravity on the core: its weight less its buoyancy (m - rho V) g "
                   "(default: none; a neutrally buoyant core feels none)", unit="m/s^2", length=(2, 3)),
    "gravity_balance": Key("bool", None, "with gravity: the fluid carries the mean pressure gradient that "
                           "holds the core's net weight W = (m - rho V) g along its free directions, a "
                           "uniform force density -W / V_box (a tank's floor; Uhlmann 2005), so the box's "
                           "momentum is conserved (default: true); false: nothing holds it and the whole "
                           "box accelerates (its momentum grows by W t)"),
}

CORE_KEYS = ("core_size", "core_axis", "core_freedom", "core_density", "core_mass", "core_inertia", "core_offset", "core_force", "gravity", "gravity_balance")


def has_core(s: dict) -> bool:
    """A rigid core is given: a sphere's ``core_radius`` or a plate's ``core_size``."""
    return s.get("core_radius") is not None or (s.get("core_shape") == "plate" and s.get("core_size") is not None)


def core_extent(s: dict) -> tuple[float, float]:
    """(the core's half-extent in the rod's plane, the radius of the sphere around it): a
    sphere's radius twice; a plate's half-length and half-diagonal."""
    import math

    if s.get("core_shape") == "plate" and s.get("core_size") is not None:
        l, b, _ = s["core_size"]
        return 0.5 * l, 0.5 * math.hypot(l, b)
    return s["core_radius"], s["core_radius"]


def _check_core(s: dict, err) -> None:
    """The rigid core's keys: with kind = 'rod' and core_radius (a sphere) or core_size (a
    plate) only; the freedoms built."""
    if s.get("core_shape") == "plate":
        if s["core_radius"] is not None:
            err("core_radius", "a plate core is sized by structure.core_size, not core_radius")
        if s["core_size"] is None:
            err("core_size", "core_shape = 'plate' needs core_size = [length, height, thickness]")
        if (s.get("arms") or 1) > 1 or s.get("core_axis") is not None:
            err("core_shape", "a plate core with arms or core_axis is not built; use core_shape = 'sphere'")
    elif s["core_size"] is not None:
        err("core_size", "applies to core_shape = 'plate' only")
    given = [k for k in CORE_KEYS if s[k] is not None]
    if not has_core(s):
        for k in given:
            if k == "core_freedom" and s["kind"] == "held":
                err(k, "a held body stays in place; a rigid body that moves is a core: kind = 'rod' "
                    "with structure.core_radius")
            else:
                err(k, "applies to a rigid core only: give structure.core_radius (kind = 'rod')")
        return
    if s["kind"] != "rod":
        err("core_radius" if s["core_radius"] is not None else "core_size",
            f"a core carries a rod: kind = 'rod', not {s['kind']!r}")
        return
    if s["core_freedom"] == "free":
        check_free_core(s, err)
    if s["clamp"] != "root":
        err("clamp", "with a core the root is clamped to it: clamp = 'root'")
    if s["coupling"] != "implicit":
        err("coupling", "a rigid core uses the implicit coupling")
    if s["core_mass"] is not None and s["core_density"] is not None:
        err("core_mass", "give core_mass or core_density, not both")
    if s["gravity_balance"] is not None and s["gravity"] is None:
        err("gravity_balance", "applies with structure.gravity only")
    armed = (s.get("arms") or 1) > 1 or s.get("core_axis") is not None
    if armed and s["core_freedom"] not in (None, "clamped", "tethered"):
        what = "arms > 1" if (s.get("arms") or 1) > 1 else "core_axis"
        err("core_freedom", f"with {what} the core is clamped or tethered (along core_axis), not "
            f"{s['core_freedom']!r}: use 'clamped' or 'tethered'")
    if s.get("core_axis") is not None:
        import math

        e = s["core_axis"]
        n = math.sqrt(sum(x * x for x in e))
        if n == 0.0:
            err("core_axis", "is the zero vector; give a direction")
        elif abs(e[1]) > 1e-9 * n:
            a = math.radians(s["angle"])
            err("core_axis", f"{list(e)} is not in the rod's bending plane (its axis and normal, "
                f"[{math.cos(a):.6g}, 0, {math.sin(a):.6g}] and [{-math.sin(a):.6g}, 0, {math.cos(a):.6g}]: "
                f"the box's x-z plane): its y component must vanish (to 1e-9)")


def check_free_core(s: dict, err) -> None:
    """``core_freedom = "free"`` (ibfsi.coupling.spatial_penalty): a sphere or a plate carrying one
    strip of layers (the spatial strip's shear and torsion stiffness come from them), started straight,
    with the box mean of the ties' force kept; what is not built for it is refused by name."""
    if s["core_shape"] == "plate" and s["core_inertia"] is not None:
        err("core_inertia", "a free plate's inertia tensor follows from its core_size and mass "
            "(a uniform cuboid); leave core_inertia out")
    if (s.get("arms") or 1) > 1 or s.get("core_axis") is not None:
        return                                     # (refused with the arms' own message)
    for k, why in (("linkage", "a linkage"),):
        if s.get(k):
            err(k, f"{why} is not built for core_freedom = 'free'; use 'planar' or leave it out")
    if s["initial_deflection"]:
        err("initial_deflection", "core_freedom = 'free' starts straight (initial_deflection = 0)")
    if s["remove_mean_force"]:
        err("remove_mean_force", "a free core keeps the ties' box mean (nothing holds the body): "
            "leave it out or set it false")
    if s.get("root_joint", "clamped") != "clamped":
        err("root_joint", "core_freedom = 'free': the strip's root is clamped to the core")
    for i, seg in enumerate(s["segment"]):
        given = [k for k in ("axial_stiffness", "bending_stiffness", "mass_per_length") if seg.get(k) is not None]
        if given or not seg.get("layer"):
            err("segment", f"[{i}]: core_freedom = 'free' builds the strip's shear and torsion stiffness from "
                "its layers: give [[structure.segment.layer]] tables, not " +
                (", ".join(given) if given else "no layers"))
        elif seg["width"] < sum(ly["thickness"] for ly in seg["layer"]):
            err("segment", f"[{i}]: core_freedom = 'free' needs a strip at least as wide as it is thick "
                f"(the torsion constant's formula; width {seg['width']:g} m, thickness "
                f"{sum(ly['thickness'] for ly in seg['layer']):g} m)")


def check_core_fits(s: dict, grid: dict, err) -> None:
    """The core (its centre: ``root`` less the offset, or the box centre) lies inside the box
    with its kernel's reach (2 h) clear of the edges; ``gravity`` and ``core_force`` have the
    grid's dimension."""
    import math

    d = len(grid["cells"])
    for k in ("core_force", "gravity"):
        if s[k] is not None and len(s[k]) != d:
            err(k, f"has {len(s[k])} entries for a {d}D grid")
    if d != 3:
        if s["core_freedom"] == "free" and has_core(s):
            err("core_freedom", f"'free' (six dofs) is built in 3D only (the grid is {d}D); use 'planar'")
        if (s.get("arms") or 1) > 1:
            err("arms", f"arms > 1 turn about an axis in 3D only (the grid is {d}D); use arms = 1")
        if s.get("core_axis") is not None:
            err("core_axis", f"applies to a 3D grid only (the grid is {d}D)")
    elif (s.get("arms") or 1) > 1 and s["core_radius"] is not None and s["kind"] == "rod":
        _check_arm_roots(s, err)
    if not has_core(s) or s["kind"] != "rod" or (s["root"] is not None and len(s["root"]) != d):
        return
    half, radius = core_extent(s)
    L = grid["length"]
    h = min(Li / n for Li, n in zip(L, grid["cells"]))
    a = math.radians(s["angle"])
    axis = [0.0] * d
    normal = [0.0] * d
    axis[0], axis[-1] = math.cos(a), math.sin(a)
    normal[0], normal[-1] = -math.sin(a), math.cos(a)
    off = s["core_offset"] if s["core_offset"] is not None else (half, 0.0)
    if s["root"] is None:
        c = [Li / 2 for Li in L]
    else:
        c = [s["root"][i] - off[0] * axis[i] - off[1] * normal[i] for i in range(d)]
    reach = radius + 2 * h
    for i in range(d):
        if c[i] - reach < 0 or c[i] + reach > L[i]:
            err("core_radius" if s["core_radius"] is not None else "core_size",
                f"the core (centre {c[i]:g} m along axis {i}, radius {radius:g} m, "
                f"and the kernel's 2 h) overlaps the box edge [0, {L[i]:g}] m; move structure.root or "
                f"shrink the core")
            break
    if d == 3 and (s.get("arms") or 1) > 1 and s["segment"]:
        _check_arms_fit(s, c, axis, normal, L, h, err)


def _unit_core_axis(s: dict, axis):
    """(the core's axis as a unit vector, or None if it is the zero vector; the root's offset
    from the core's centre), for the arms' checks."""
    import math

    e = s["core_axis"] if s.get("core_axis") is not None else axis
    n = math.sqrt(sum(x * x for x in e))
    off = s["core_offset"] if s["core_offset"] is not None else (s["core_radius"], 0.0)
    return ([x / n for x in e] if n > 0.0 else None), off


def _check_arms_fit(s: dict, c, axis, normal, L, h, err) -> None:
    """Every arm's straight reference (root to tip, turned about core_axis through the centre
    ``c``) keeps the kernel's reach (2 h) from the box edges."""
    import math

    e, off = _unit_core_axis(s, axis)
    if e is None:
        return
    length = sum(seg["length"] for seg in s["segment"])
    r0 = [off[0] * axis[i] + off[1] * normal[i] for i in range(3)]
    tip = [r0[i] + length * axis[i] for i in range(3)]
    for k in range(s["arms"]):
        ph = 2 * math.pi * k / s["arms"]
        for name, p in (("root", r0), ("tip", tip)):
            # Rodrigues: p cos + (e x p) sin + e (e.p)(1 - cos)
            ep = sum(e[i] * p[i] for i in range(3))
            ex = (e[1] * p[2] - e[2] * p[1], e[2] * p[0] - e[0] * p[2], e[0] * p[1] - e[1] * p[0])
            x = [c[i] + p[i] * math.cos(ph) + ex[i] * math.sin(ph) + e[i] * ep * (1 - math.cos(ph))
                 for i in range(3)]
            for i in range(3):
                if x[i] < 2 * h or x[i] > L[i] - 2 * h:
                    err("arms", f"arm {k}'s {name} (straight, at {x[i]:.4g} m along axis {i}) is within "
                        f"the kernel's 2 h = {2 * h:.3g} m of the box edge [0, {L[i]:g}] m; enlarge the box "
                        f"or move structure.root")
                    return


def _check_arm_roots(s: dict, err) -> None:
    """With arms > 1 the roots must differ: arm 0's root off the core's axis (else every arm
    shares it)."""
    import math

    a = math.radians(s["angle"])
    axis, normal = (math.cos(a), 0.0, math.sin(a)), (-math.sin(a), 0.0, math.cos(a))
    e, off = _unit_core_axis(s, axis)
    if e is None:
        return
    r = [off[0] * axis[i] + off[1] * normal[i] for i in range(3)]     # the root from the centre
    along = sum(r[i] * e[i] for i in range(3))
    dist = math.sqrt(max(0.0, sum(x * x for x in r) - along * along))
    if dist <= 1e-9 * s["core_radius"]:
        err("core_offset", f"arm 0's root lies on the core's axis, so all {s['arms']} arms would share it; "
            "tilt the rod (structure.angle) or core_axis, or move the root (core_offset)")


def check(s: dict, err) -> None:
    """Cross-checks of a type-checked ``[structure]``; ``err(key, message)``."""
    if (s.get("arms") or 1) > 1 and (s["core_radius"] is None or s["kind"] != "rod"):
        err("arms", "the arms are carried by a core: kind = 'rod' with structure.core_radius")
    _check_core(s, err)
    _check_joint(s, err)
    check_linkage(s, err)
    if s["kind"] == "none":
        if s["segment"]:
            err("kind", "segments are given but kind = 'none'; set kind = 'rod'")
        return
    if s["kind"] == "held":
        if s["radius"] is None:
            err("radius", "is required for kind = 'held'")
        if s["segment"]:
            err("segment", "a held body has no segments (they belong to kind = 'rod')")
        if s["drive"] or s["point"]:
            err("drive", "drives and named points apply to kind = 'rod' only, not 'held'")
        if s["coupling"] != "implicit":
            err("coupling", "a held body uses the implicit coupling")
        return
    for key in ("radius", "center", "velocity", "velocity_ramp"):
        if s[key] is not None:
            err(key, f"applies to kind = 'held' only, not {s['kind']!r}")
    if not s["segment"]:
        err("segment", f"kind = {s['kind']!r} needs at least one [[structure.segment]]")
    if s["kind"] == "rod":
        check_actuation(s, err)
        length = sum(seg["length"] for seg in s["segment"])
        names = set()
        for i, p in enumerate(s["point"]):
            if p["arc_length"] > length * (1 + 1e-12):
                err("point", f"[{i}] ({p['name']}): arc_length {p['arc_length']:g} m is beyond the tip "
                    f"(the rod is {length:g} m long)")
            if p["name"] in names or p["name"] == "tip":
                err("point", f"[{i}]: the name {p['name']!r} is taken")
            names.add(p["name"])
    elif s["drive"] or s["point"] or any(ly["actuation"] != "none" for seg in s["segment"]
                                         for ly in seg["layer"]):
        err("drive", f"drives, actuated layers and named points apply to kind = 'rod' only, not {s['kind']!r}")
    if s["kind"] == "plate":
        _check_plate(s, err)
        return
    for i, seg in enumerate(s["segment"]):
        direct = [k for k in ("bending_stiffness", "axial_stiffness", "mass_per_length") if seg[k] is None]
        if not seg["layer"] and direct:
            err("segment", f"[{i}] ({seg['name'] or 'unnamed'}): give its layers "
                f"([[structure.segment.layer]]) or all of {', '.join(direct)}")


def _check_joint(s: dict, err) -> None:
    """``root_joint = "pin"``: built for arms on a core (:class:`ibfsi.structure.core.ArmedCore`)
    only, started straight (no initial_deflection)."""
    if s.get("root_joint", "clamped") != "pin":
        return
    armed = has_core(s) and ((s.get("arms") or 1) > 1 or s.get("core_axis") is not None)
    if s["kind"] != "rod" or not armed or s.get("core_shape") == "plate":
        err("root_joint", "'pin' is built for arms on a sphere core only (kind = 'rod' with "
            "structure.core_radius and arms > 1 or core_axis); allowed otherwise: 'clamped'")
    elif s["initial_deflection"]:
        err("root_joint", "'pin' with initial_deflection is not built (a pinned arm has no static "
            "bent shape under a tip load); start it straight (initial_deflection = 0) or use 'clamped'")


def _check_plate(s: dict, err) -> None:
    """A plate: one width for all segments (a rectangle), and layers with a Poisson ratio."""
    widths = {seg["width"] for seg in s["segment"]}
    if len(widths) > 1:
        err("segment", f"a plate is a rectangle: its segments need one width, got "
            f"{', '.join(f'{w:g}' for w in sorted(widths))} m")
    for i, seg in enumerate(s["segment"]):
        name = seg["name"] or "unnamed"
        given = [k for k in ("bending_stiffness", "axial_stiffness", "mass_per_length") if seg[k] is not None]
        if given:
            err("segment", f"[{i}] ({name}): a plate's section comes from its layers; "
                f"{', '.join(given)} apply to kind = 'rod' only")
        if not seg["layer"]:
            err("segment", f"[{i}] ({name}): a plate segment needs its layers ([[structure.segment.layer]])")
        for j, ly in enumerate(seg["layer"]):
            if ly["poisson_ratio"] is None:
                err("segment", f"[{i}] ({name}): layer [{j}] needs poisson_ratio for kind = 'plate'")
