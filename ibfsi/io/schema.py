"""The case-file schema: every section, key, type, default, allowed values and unit.

A case is a TOML document of tables (sections).  ``SCHEMA[section][key]`` is a
``Key`` describing one entry; ``ibfsi.io.case.load_case`` checks a document
against it and fills in the defaults.  ``ibfsi schema`` prints this table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

from .. import backend


@dataclass(frozen=True)
class Key:
    kind: str                      # "float", "int", "bool", "str", "floats", "ints"
    default: Any = None            # None: optional with no default; REQUIRED: must be given
    doc: str = ""
    unit: str = ""
    choices: tuple = ()
    min: float | None = None       # inclusive lower bound
    gt: float | None = None        # exclusive lower bound
    max: float | None = None       # inclusive upper bound
    length: tuple[int, ...] = ()   # allowed list lengths
    check: Callable[[Any], str | None] | None = field(default=None, compare=False)


REQUIRED = object()

SHAPES_2D = ("disk", "annulus", "ellipse", "ring", "bell_section")
SHAPES_3D = ("ball", "spherical_shell", "ellipsoid", "bell")
SHAPES = SHAPES_2D + SHAPES_3D + ("mesh", "none")
PATTERNS = ("none", "uniform", "bidirectional", "sector")
INITIAL = ("rest", "taylor_green", "random", "shear_layer", "file")

SCHEMA: dict[str, dict[str, Key]] = {
    "case": {
        "name": Key("str", "case", "a short name used in outputs"),
        "description": Key("str", "", "free text"),
    },
    "backend": {
        "arch": Key("str", "cpu", "Taichi backend", choices=backend.ARCHS),
        "precision": Key("str", "f64", "floating-point precision", choices=backend.PRECISIONS),
        "threads": Key("int", 0, "CPU threads for Taichi and the FFT (0 = all cores)", min=0),
        "fft": Key("str", "auto", "FFT library: auto (ducc0 when installed, else scipy), ducc0, scipy",
                   choices=backend.FFT_LIBRARIES),
    },
    "grid": {
        "cells": Key("ints", REQUIRED, "cells per axis (2 or 3 entries)", length=(2, 3), min=4),
        "length": Key("floats", REQUIRED, "box edge lengths", unit="m", length=(2, 3), gt=0),
    },
    "fluid": {
        "density": Key("float", REQUIRED, "fluid density rho", unit="kg/m^3", gt=0),
        "viscosity": Key("float", REQUIRED, "dynamic viscosity mu", unit="Pa s", min=0),
        "initial": Key("str", "rest", "initial velocity field", choices=INITIAL),
        "amplitude": Key("float", 1.0, "velocity amplitude U of the initial field", unit="m/s", min=0),
        "wavenumber": Key("int", 1, "Taylor-Green: number of vortex pairs per box length", min=1),
        "background_velocity": Key("floats", None, "uniform velocity added to the initial field "
                                   "(Taylor-Green: a translating vortex array)", unit="m/s", length=(2, 3)),
        "seed": Key("int", 0, "random initial field: RNG seed", min=0),
        "initial_file": Key("str", None, "initial = 'file': a .npz with array 'u' of shape (d, N_1, ..., N_d), "
                            "face velocities (m/s); relative to the case file; projected to div u = 0"),
    },
    "time": {
        "t_end": Key("float", REQUIRED, "end time", unit="s", gt=0),
        "dt": Key("float", REQUIRED, "time step", unit="s", gt=0),
        "allow_unstable_dt": Key("bool", False, "accept a dt above the stability estimate"),
        "cfl_limit": Key("float", 1.0, "stop as diverged when max|u| dt / h exceeds this", gt=0),
    },
    "output": {
        "diagnostics_every": Key("float", None, "interval of diagnostics.csv rows (default: t_end/200)", unit="s", gt=0),
        "mesh_every": Key("float", 0.0, "interval of solid mesh VTU files (0 = off)", unit="s", min=0),
        "checkpoint_every": Key("float", 0.0, "interval of checkpoints in simulated time (0 = only at the end)", unit="s", min=0),
        "checkpoint_wall_every": Key("float", 0.0, "interval of checkpoints in wall-clock time (0 = off), e.g. 1800 on a batch system", unit="s", min=0),
        "rerun": Key("bool", False, "write a rerun recording (recording.rrd)"),
        "rerun_every": Key("float", None, "interval of rerun frames (default: mesh_every or diagnostics_every)", unit="s", gt=0),
        "progress": Key("bool", True, "show a progress bar"),
    },
    "body": {
        "shape": Key("str", "none", "solid body", choices=SHAPES),
        "mesh_file": Key("str", None, "shape = 'mesh': a meshio-readable file (.msh/.vtu/.xdmf), relative to the case file"),
        "center": Key("floats", None, "body centre (default: box centre)", unit="m", length=(2, 3)),
        "radius": Key("float", None, "disk/ball radius; ring mean radius; bell margin radius r", unit="m", gt=0),
        "inner_radius": Key("float", None, "annulus / spherical shell inner radius R_i", unit="m", gt=0),
        "outer_radius": Key("float", None, "annulus / spherical shell outer radius R_o", unit="m", gt=0),
        "semi_axes": Key("floats", None, "ellipse / ellipsoid semi-axes", unit="m", length=(2, 3), gt=0),
        "thickness": Key("float", None, "ring: radial wall thickness", unit="m", gt=0),
        "height": Key("float", None, "bell: vertical semi-axis of the exumbrellar hemi-ellipsoid", unit="m", gt=0),
        "apex_thickness": Key("float", None, "bell: mesoglea thickness at the apex", unit="m", gt=0),
        "margin_thickness": Key("float", None, "bell: mesoglea thickness at the margin", unit="m", gt=0),
        "muscle_fraction": Key("float", None, "bell: muscle band extent from the margin, fraction of the arc to the apex", gt=0, max=1),
        "mesh_spacing": Key("float", None, "target node spacing (default: half a grid cell)", unit="m", gt=0),
        "initial_stretch": Key("floats", None, "affine stretch of the reference shape about its centre at t=0 "
                               "(per-axis factors; e.g. [1.25, 0.8] makes a disk an ellipse)", length=(2, 3), gt=0),
        "point_density": Key("float", 2.0, "IB transfer points per grid cell (IBAMR IB_POINT_DENSITY)", gt=0),
        "transfer": Key("str", "auto", "force spreading / velocity interpolation points",
                        choices=("auto", "nodal", "quadrature")),
        "kernel": Key("str", "ib4", "regularised delta function", choices=("ib4", "ib3", "bspline3")),
    },
    "material": {
        "model": Key("str", "neo_hookean", "strain energy", choices=("neo_hookean",)),
        "shear_modulus": Key("float", None, "neo-Hookean shear modulus mu_s", unit="Pa", gt=0),
        "bulk_modulus": Key("float", None, "volumetric stabilisation lambda (default 2 mu_s)", unit="Pa", min=0),
    },
    "activation": {
        "pattern": Key("str", "none", "muscle activation pattern", choices=PATTERNS),
        "tension": Key("float", None, "peak active fibre tension T_max", unit="Pa", min=0),
        "tension_ratio": Key("float", None, "T_max / shear_modulus (the paper scales tension with stiffness)", min=0),
        "profile": Key("str", "pulse", "time profile a(t): smooth pulse or sustained step", choices=("pulse", "step")),
        "rise": Key("float", 0.05, "rise time of a(t)", unit="s", min=0),
        "hold": Key("float", 0.1, "hold time of the pulse", unit="s", min=0),
        "release": Key("float", 0.15, "release time of the pulse", unit="s", min=0),
        "passage_time": Key("float", 0.1, "bidirectional: time tau for the waves to reach theta = pi", unit="s", gt=0),
        "pacemaker_angle": Key("float", 0.0, "azimuth of the pacemaker / sector centre", unit="rad",
                               min=-2 * math.pi, max=2 * math.pi),
        "sector_fraction": Key("float", 0.125, "sector pattern: fraction of the margin circle stressed", gt=0, max=1),
        "period": Key("float", None, "repetition period (default: one cycle only)", unit="s", gt=0),
        "cycles": Key("int", 1, "number of activation cycles", min=1),
        "muscle": Key("str", "band", "which elements carry tension: the muscle band or all", choices=("band", "all")),
    },
    "diagnostics": {
        "circulation_delay": Key("float", 0.5, "circulation measured this long after the wave reaches the far side", unit="s", min=0),
        "arrival_threshold": Key("float", 0.05, "wave arrival: fraction of the peak margin displacement of the run", gt=0, max=1),
        "probe_every": Key("int", 1, "steps between margin-excursion / wave-arrival probes", min=1),
        "circulation_radius": Key("float", 0.5, "stopping-vortex circulation: disc radius about the margin, "
                                  "fraction of body.radius", gt=0, max=2),
        "circulation_exclusion": Key("float", 2.0, "stopping-vortex circulation: points closer to the solid than "
                                     "this many kernel radii are left out (the wall's own shear layer)", min=0),
    },
}

SECTION_DOCS = {
    "case": "name and description",
    "backend": "where and in what precision the kernels run",
    "grid": "the periodic box and its uniform MAC grid",
    "fluid": "fluid properties and initial velocity",
    "time": "time step and end time",
    "output": "what is written, and how often",
    "body": "the immersed solid (one body per case)",
    "material": "the solid's passive material law",
    "activation": "active fibre (muscle) tension",
    "diagnostics": "parameters of the measured quantities",
}


def describe() -> str:
    """A Markdown table of the whole schema (used by ``ibfsi schema`` and the README)."""
    lines = []
    for sec, keys in SCHEMA.items():
        lines.append(f"\n### [{sec}] — {SECTION_DOCS.get(sec, '')}\n")
        lines.append("| key | type | default | unit | meaning |")
        lines.append("|---|---|---|---|---|")
        for name, k in keys.items():
            d = "required" if k.default is REQUIRED else ("—" if k.default is None else repr(k.default))
            doc = k.doc + (f" (one of: {', '.join(k.choices)})" if k.choices else "")
            lines.append(f"| `{name}` | {k.kind} | {d} | {k.unit} | {doc} |")
    return "\n".join(lines)
