"""Validation of the wave-speed estimators on a synthetic travelling front with a known speed.

A front s_f(t) = c (t - t0) runs round the margin from the loaded sector (arc distance
s = r |theta - theta_p|); each node's displacement rises smoothly once the front has passed,
d(s, t) = A * ramp((s_f(t) - s) / w).  The start-up delay t0 is the part of a real run the
threshold estimator c_r = r pi / t_arrival cannot separate from the travel time; the front fit
(slope of s against arrival time) must recover c whatever t0 is, for every threshold.
"""

import math

import numpy as np
import pytest

from ibfsi.bodies.bell_probes import WaveSpeedProbe


def synthetic_probe(c, t0, r=0.02, width=0.004, amp=1e-3, dt=2e-4, t_end=0.6, thr=0.05):
    p = object.__new__(WaveSpeedProbe)
    p.rel = np.linspace(0.0, math.pi, WaveSpeedProbe.N_NODES)
    p.r, p.thr, p.sector_half = r, thr, math.pi / 8
    p.mu, p.rho = 100.0, 1000.0
    p.t = list(np.arange(dt, t_end, dt))
    s = r * p.rel
    p.disp = [amp * np.clip((c * (t - t0) - s) / width, 0.0, 1.0) for t in p.t]
    return p


@pytest.mark.parametrize("t0", [0.0, 0.02, 0.05])
def test_front_fit_recovers_the_speed_whatever_the_start_up_delay(t0):
    c = 0.3
    out = synthetic_probe(c, t0).summary(None, [])
    assert out["wave_speed_front"] == pytest.approx(c, rel=1e-3)
    # the error bar over thresholds x0.5 .. x2 is as small as the front is sharp
    assert out["wave_speed_front_min"] == pytest.approx(c, rel=1e-3)
    assert out["wave_speed_front_max"] == pytest.approx(c, rel=1e-3)
    # the threshold estimate reads the delay as travel time: r pi / (t0 + r pi / c + ...)
    expect = 0.02 * math.pi / (t0 + 0.02 * math.pi / c + 0.05 * 0.004 / c)
    assert out["wave_speed_recorded"] == pytest.approx(expect, rel=2e-3)
    assert out["wave_speed_recorded_min"] <= out["wave_speed_recorded"] <= out["wave_speed_recorded_max"]


def test_a_dispersive_front_shows_in_the_threshold_error_bar():
    """A front whose ramp is wide compared with the arc (a dispersive wave) gives arrival times
    that depend on the threshold; the spread must show it, and c_r min < max."""
    c, w = 0.3, 0.03
    out = synthetic_probe(c, 0.0, width=w).summary(None, [])
    # crossings of 2.5 % and 10 % of the amplitude lie (0.1 - 0.025) w / c apart
    assert out["passage_time_spread"] == pytest.approx(0.075 * w / c / out["passage_time"], rel=0.02)
    assert out["wave_speed_recorded_max"] / out["wave_speed_recorded_min"] == pytest.approx(
        1.0 + out["passage_time_spread"], rel=0.01)
    # a uniformly wide ramp still travels at c: the offset-free fit is unchanged
    assert out["wave_speed_front"] == pytest.approx(0.3, rel=1e-3)


def test_a_front_that_never_arrives_is_reported_not_guessed():
    out = synthetic_probe(0.01, 0.0, t_end=0.3).summary(None, [])
    assert math.isnan(out["wave_speed_recorded"])
    assert "did not reach" in out["wave_note"]
