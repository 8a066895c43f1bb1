"""The probe protocol: what a measured quantity provides to the simulation loop.

A probe is paired by :class:`ibfsi.simulation.Simulation` with schedules
(:mod:`ibfsi.schedules`); it never counts steps itself.

* ``row(model, fields) -> dict``: scalars for diagnostics.csv at each output time;
  ``fields`` (:class:`ibfsi.output_fields.OutputFields`) holds the derived fields of
  that time (e.g. the turn-plane vorticity), each computed at most once per output
  however many probes and writers read it.
* ``sample(model)``: called on the probe's own iteration schedule, every
  ``sample_every`` steps (0 = never), for quantities that need more than the output
  times, e.g. a running maximum over the run.
* ``needs``: the fields the probe reads at output times that the time step does not
  always produce (``"pressure"``: the pressure is solved for only on steps that end at
  an output time of a probe that needs it, and on the last step).
* ``summary(model, rows) -> dict``: metrics for summary.json.
* ``notes(summary) -> dict``: a short word on a summary value that would puzzle without one
  (e.g. why a metric is 0 by construction), printed beside it by ``ibfsi run``; ``{}`` by default.
* ``get_state()`` / ``set_state(state)``: JSON-able state saved in checkpoints.

Probes are registered in ``PROBES`` (:class:`ProbeEntry`: builder, owned
``[diagnostics]`` keys, scope); :func:`ibfsi.build.make_probes` picks a case's set.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from .keys import Key
from .registry import Registry

PRESSURE = "pressure"
ALWAYS, WITH_BODY, OF_SHAPE = "always", "body", "shape"


class Probe:
    name = "probe"
    needs: frozenset = frozenset()
    sample_every: int = 0

    def row(self, model, fields) -> dict:
        return {}

    def sample(self, model) -> None:
        pass

    def summary(self, model, rows: list[dict]) -> dict:
        return {}

    def notes(self, summary: dict) -> dict:
        return {}

    def get_state(self) -> dict:
        return {}

    def set_state(self, state: dict) -> None:
        pass


# ----------------------------------------------------------------------------- the registry


@dataclass(frozen=True)
class ProbeEntry:
    """One probe: ``build(case, model, dt) -> Probe | None`` (None: it does not apply to this
    case), the ``[diagnostics]`` keys it owns, and when it is considered: ``always``, for every
    run ``with a body``, or only when the body shape lists it (``shape``)."""

    name: str
    doc: str
    build: Callable[[Any, Any, float], "Probe | None"]
    keys: dict[str, Key] = field(default_factory=dict)
    scope: str = OF_SHAPE


PROBES: Registry[ProbeEntry] = Registry("diagnostics", "probe")
PROBE_EVERY = Key("int", 1, "steps between margin-excursion / wave-arrival probes", min=1)
