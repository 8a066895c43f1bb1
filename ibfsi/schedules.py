"""When things happen in a run: schedules pair each probe and writer with its times.

Steps are uniform (``dt = t_end / n``), step ``k`` ends at ``t_k = k dt``.

* :class:`TimeInterval` ``(interval, dt)``: due on the first step whose end time reaches
  each multiple ``m * interval`` (to within 1e-9 dt).  Output times therefore never drift
  from the requested ones: the m-th output is at ``m * interval`` exactly when the
  interval is a whole number of steps, and otherwise less than one ``dt`` after it.
* :class:`IterationInterval` ``(n)``: every ``n``-th step (``k % n == 0``); 0 = never.
* :class:`WallTimeInterval` ``(seconds)``: the first step after each ``seconds`` of wall
  time since the last time it was due (e.g. checkpoints on a batch system, whatever the
  speed of the machine).
* :class:`AtSteps` ``(steps)``: an explicit set of steps (the quick-look snapshots).

``due(step, t)`` is asked once per step, after the step; step 0 (the initial state) is
always recorded by the simulation itself.
"""

from __future__ import annotations

import math
import time


class Schedule:
    def due(self, step: int, t: float) -> bool:  # pragma: no cover - interface
        raise NotImplementedError

    def __bool__(self) -> bool:
        return True


class Never(Schedule):
    def due(self, step, t):
        return False

    def __bool__(self):
        return False


class IterationInterval(Schedule):
    def __init__(self, n: int):
        if n < 0:
            raise ValueError(f"IterationInterval: n must be >= 0, got {n}")
        self.n = int(n)

    def due(self, step, t):
        return self.n > 0 and step % self.n == 0

    def __bool__(self):
        return self.n > 0

    def __repr__(self):
        return f"IterationInterval({self.n})"


class TimeInterval(Schedule):
    def __init__(self, interval: float, dt: float):
        if not interval > 0:
            raise ValueError(f"TimeInterval: interval must be > 0, got {interval}")
        self.interval, self.dt = float(interval), float(dt)

    def _mark(self, step: int) -> int:
        """Index of the last multiple of the interval reached by the end of ``step``."""
        return math.floor((step * self.dt + 1e-9 * self.dt) / self.interval)

    def due(self, step, t):
        return step > 0 and self._mark(step) > self._mark(step - 1)

    def __repr__(self):
        return f"TimeInterval({self.interval:g} s)"


class WallTimeInterval(Schedule):
    def __init__(self, seconds: float, clock=time.monotonic):
        if not seconds > 0:
            raise ValueError(f"WallTimeInterval: seconds must be > 0, got {seconds}")
        self.seconds, self.clock = float(seconds), clock
        self.last = clock()

    def due(self, step, t):
        now = self.clock()
        if now - self.last >= self.seconds:
            self.last = now
            return True
        return False

    def __repr__(self):
        return f"WallTimeInterval({self.seconds:g} s)"


class AtSteps(Schedule):
    def __init__(self, steps):
        self.steps = frozenset(int(s) for s in steps)

    def due(self, step, t):
        return step in self.steps

    def __bool__(self):
        return bool(self.steps)


def uniform_step(case) -> tuple[int, float]:
    """(steps, dt_used): the uniform step that lands exactly on t_end, dt_used <= time.dt
    (``ibfsi.build.uniform_step``; here, free of imports, for the estimates made before a run)."""
    t = case.time
    n = max(1, math.ceil(t.t_end / t.dt - 1e-9))
    return n, t.t_end / n


def due_steps(schedule: Schedule, n_steps: int, dt: float, forced: bool = True) -> list[int]:
    """The steps at which a writer on ``schedule`` writes in a run of ``n_steps`` steps: step 0
    and the last step when ``forced`` (:class:`ibfsi.outputs.Output`), and every step in
    between that the schedule says is due (a :class:`TimeInterval` counted in closed form)."""
    if not schedule:
        return []
    if isinstance(schedule, TimeInterval):
        import numpy as np

        k = np.arange(n_steps + 1)
        marks = np.floor((k * schedule.dt + 1e-9 * schedule.dt) / schedule.interval)
        inner = (np.nonzero(np.diff(marks) > 0)[0] + 1).tolist()
    else:
        inner = [k for k in range(1, n_steps + 1) if schedule.due(k, k * dt)]   # (not a wall-time one)
    steps = set(inner) | ({0, n_steps} if forced else set())
    return sorted(steps)


def interval(seconds: float | None, dt: float, default: Schedule | None = None) -> Schedule:
    """The schedule of an ``output.*_every`` key: None -> ``default`` (or never), 0 -> never,
    else a :class:`TimeInterval`."""
    if seconds is None:
        return default if default is not None else Never()
    if seconds <= 0:
        return Never()
    return TimeInterval(seconds, dt)
