"""Schedules: output times land on the requested times and never drift (ibfsi.schedules)."""

import numpy as np
import pytest

from ibfsi import schedules as sched
from tests.helpers import run_case


def due_steps(s, n, dt):
    return [k for k in range(1, n + 1) if s.due(k, k * dt)]


def test_a_whole_number_of_steps_is_every_nth_step():
    dt = 1e-3
    assert due_steps(sched.TimeInterval(0.01, dt), 100, dt) == list(range(10, 101, 10))
    assert due_steps(sched.IterationInterval(7), 30, dt) == [7, 14, 21, 28]
    assert not sched.IterationInterval(0) and due_steps(sched.IterationInterval(0), 30, dt) == []


@pytest.mark.parametrize("interval,dt", [(0.0105, 1e-3), (0.07, 0.03), (1 / 3, 0.01), (2e-3, 7e-4)])
def test_output_times_stay_within_one_step_after_each_requested_time(interval, dt):
    """Rounding the interval to whole steps (the old rule) drifts by up to half a step per output;
    the m-th output must instead be the first step at or after m * interval."""
    n = 2000
    steps = due_steps(sched.TimeInterval(interval, dt), n, dt)
    t = np.array(steps) * dt
    m = np.arange(1, len(steps) + 1)
    assert len(steps) == int(np.floor(n * dt / interval + 1e-9))
    assert np.all(t >= m * interval - 1e-9 * dt) and np.all(t < m * interval + dt)


def test_wall_time_interval_follows_the_clock():
    now = [0.0]
    s = sched.WallTimeInterval(10.0, clock=lambda: now[0])
    hits = []
    for k in range(1, 60):
        now[0] += 0.75
        if s.due(k, 0.0):
            hits.append(k)
    assert hits == [14, 28, 42, 56]   # the first step after each 10 s of wall time


def test_interval_keys():
    dt = 0.1
    assert not sched.interval(0.0, dt) and not sched.interval(None, dt)
    assert sched.interval(None, dt, sched.IterationInterval(3)).n == 3
    with pytest.raises(ValueError, match="interval must be > 0"):
        sched.TimeInterval(-1.0, dt)


def test_diagnostics_rows_land_on_the_requested_times(tmp_path):
    """A run whose diagnostics interval is not a whole number of steps: each row's time is the
    first step time at or after m * interval (before: round(interval / dt) steps, which drifts)."""
    dt, every = 2e-3, 5e-3   # 2.5 steps
    s, sim = run_case("taylor_green_2d", tmp_path, **{"time.dt": dt, "time.t_end": 0.05,
                                                       "output.diagnostics_every": every})
    t = np.array([r["t"] for r in sim.rows])[1:-1]   # the first (t = 0) and forced last rows aside
    m = np.arange(1, len(t) + 1)
    assert len(t) >= 8
    assert np.all(t >= m * every - 1e-12) and np.all(t < m * every + dt)
