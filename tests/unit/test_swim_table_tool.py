"""The swimming robots' table tool (tools/swim_sweep_table.py): the DE jellyfish's exhale time
(docs/structures/swim_criteria.md, addendum 5) on a stroke whose answer is known by construction."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from swim_sweep_table import exhale_time, window_speed  # noqa: E402


def sawtooth_stroke(t, T, t_ex):
    """Falls from 1 to 0 over t_ex after each period's start, then rises back to 1 by its end:
    its maximum at kT, its following minimum at kT + t_ex."""
    ph = np.mod(t, T)
    return np.where(ph < t_ex, 1 - ph / t_ex, (ph - t_ex) / (T - t_ex))


def test_exhale_time_of_a_known_stroke():
    """The sawtooth's maximum and minimum fall on samples: the answer is exact (to round-off);
    shifted by a time that is no multiple of dt, it is the nearest sample's (within dt / 2)."""
    T, t_ex, dt = 0.5, 0.15, 0.005
    t = np.arange(1, 401) * dt                 # four periods, dt 5 ms (the case's)
    s = sawtooth_stroke(t, T, t_ex)
    assert abs(exhale_time(t, s, T) - t_ex) <= 1e-9
    s = sawtooth_stroke(t + 0.1 + 0.3 * dt, T, t_ex + 0.0025)   # maximum between samples, t_ex 0.1525
    assert abs(exhale_time(t, s, T) - 0.1525) <= dt / 2 + 1e-12
    assert exhale_time(t, np.linspace(0, 1, len(t)), T) is None  # never comes back: none


def test_window_speed_of_an_accelerating_motion():
    """X = c t^2: the mean speed over [t0, t1] is c (t0 + t1), so the window [2, 4] s (two periods
    at 1 Hz) gives 6c and its halves [2, 3], [3, 4] 5c and 7c; three periods from 2 s ([2, 5]),
    7c, halves of one period each at the window's end, [3, 4] and [4, 5]: 7c and 9c."""
    c = 2e-3
    t = np.linspace(0, 6, 601)
    w = window_speed(t, c * t ** 2, 2.0, 2, 1.0)
    assert [w["U_window"], w["U_first_half"], w["U_second_half"]] == pytest.approx([6 * c, 5 * c, 7 * c], rel=1e-9)
    w = window_speed(t, c * t ** 2, 2.0, 3, 1.0)
    assert [w["U_window"], w["U_first_half"], w["U_second_half"]] == pytest.approx([7 * c, 7 * c, 9 * c], rel=1e-9)
    assert "U_first_half" not in window_speed(t, c * t ** 2, 2.0, 1, 1.0)   # one period: no halves
