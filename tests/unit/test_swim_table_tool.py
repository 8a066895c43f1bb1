"""The swimming robots' table tool (tools/swim_sweep_table.py): the DE jellyfish's exhale time
(docs/structures/swim_criteria.md, addendum 5) on a stroke whose answer is known by construction."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from swim_sweep_table import exhale_time, window_speed  # noqa: E402


def sawtooth_stroke(t, T, t_ex):
    """Falls from 1 to 0 over t_ex after each period's start, then rises back to 1 by its end:
    its maximum at kT, its following minimum at kT + t_ex."""
    ph = np.mod(t, T)
    return np.where(ph < t_ex, 1 - ph / t_ex, (ph - t_ex) / (T - t_ex))


def test_exhale_time_of_a_known_stroke():
    T, t_ex = 0.5, 0.15
    t = np.arange(1, 401) * 0.005              # four periods, dt 5 ms (the case's)
    s = sawtooth_stroke(t, T, t_ex)
    assert abs(exhale_time(t, s, T) - t_ex) <= 0.005 + 1e-12    # one sample
    assert exhale_time(t, np.linspace(0, 1, len(t)), T) is None  # never comes back: none


def test_window_speed_of_a_uniform_motion():
    t = np.linspace(0, 4, 401)
    w = window_speed(t, 2e-3 * t, 2.0, 2, 1.0)
    assert np.allclose([w["U_window"], w["U_first_half"], w["U_second_half"]], 2e-3, rtol=1e-12)
