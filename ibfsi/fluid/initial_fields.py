"""The initial-field registry: each ``fluid.initial`` is one :class:`InitialField` entry.

``build(grid, f, base_dir) -> u`` gets the typed ``[fluid]`` section ``f`` and returns
the face velocities (d, N_1, ..., N_d), projected to div u = 0 afterwards by the
model.  The fields themselves (equations, references) are in :mod:`ibfsi.fluid.initial`.
``background_velocity`` is added to every field but ``taylor_green`` (which
translates with it, an exact solution) and ``file``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..keys import Key
from ..registry import Registry
from . import initial


@dataclass(frozen=True)
class InitialField:
    name: str
    doc: str
    build: Callable[[Any, Any, Path], np.ndarray]
    keys: dict[str, Key] = field(default_factory=dict)
    moving: bool = True      # False: the fluid starts at rest (no velocity scale for the CFL estimate)


INITIAL_FIELDS: Registry[InitialField] = Registry("fluid", "fluid.initial")

AMPLITUDE = Key("float", 1.0, "velocity amplitude U of the initial field", unit="m/s", min=0)
BACKGROUND = Key("floats", None, "uniform velocity added to the initial field "
                 "(Taylor-Green: a translating vortex array)", unit="m/s", length=(2, 3))


def _rest(g, f, base):
    u = np.zeros(g.vector_shape)
    if f.background_velocity:
        u += np.asarray(f.background_velocity).reshape((g.dim,) + (1,) * g.dim)
    return u


def _file(g, f, base):
    return initial.load(g, Path(base) / f.initial_file)


INITIAL_FIELDS.register(InitialField("rest", "fluid at rest (plus background_velocity)", _rest,
                                     keys={"background_velocity": BACKGROUND}, moving=False))
INITIAL_FIELDS.register(InitialField(
    "taylor_green", "Taylor-Green vortices (2D: exact, translating with background_velocity)",
    lambda g, f, base: initial.taylor_green(g, 0.0, 0.0, f.amplitude, f.wavenumber, f.background_velocity),
    keys={"amplitude": AMPLITUDE,
          "wavenumber": Key("int", 1, "Taylor-Green: number of vortex pairs per box length", min=1),
          "background_velocity": BACKGROUND}))
INITIAL_FIELDS.register(InitialField(
    "random", "a random smooth field", lambda g, f, base: initial.random_field(g, f.amplitude, f.seed),
    keys={"amplitude": AMPLITUDE, "seed": Key("int", 0, "random initial field: RNG seed", min=0)}))
INITIAL_FIELDS.register(InitialField(
    "shear_layer", "the double shear layer of Bell, Colella & Glaz (1989)",
    lambda g, f, base: initial.shear_layer(g, f.amplitude), keys={"amplitude": AMPLITUDE}))
INITIAL_FIELDS.register(InitialField(
    "file", "a saved field", _file,
    keys={"initial_file": Key("str", None, "initial = 'file': a .npz with array 'u' of shape (d, N_1, ..., N_d), "
                              "face velocities (m/s); relative to the case file; projected to div u = 0"),
          "amplitude": AMPLITUDE}))
