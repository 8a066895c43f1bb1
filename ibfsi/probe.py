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
* ``get_state()`` / ``set_state(state)``: JSON-able state saved in checkpoints.
"""

from __future__ import annotations

PRESSURE = "pressure"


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

    def get_state(self) -> dict:
        return {}

    def set_state(self, state: dict) -> None:
        pass
