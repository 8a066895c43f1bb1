"""From a validated case to the objects of a run: the model's probes.

The one place that decides which probes a case gets (fluid probes always; the
Taylor-Green checks for a body-free Taylor-Green case; the body's probes, which its
shape decides, see :func:`ibfsi.bodies.probes.body_probes`).
"""

from __future__ import annotations

from .bodies.probes import body_probes
from .diagnostics import FluidProbe, TaylorGreenProbe
from .probe import Probe


def make_probes(case, model, dt: float) -> list[Probe]:
    probes: list[Probe] = [FluidProbe(dt)]
    if case["fluid.initial"] == "taylor_green" and not case.has_body:
        probes.append(TaylorGreenProbe())
    if model.body is not None:
        probes.extend(body_probes(case, model, dt))
    return probes
