"""Validation of the jellyfish model (issue 4), reduced 2D mode at a coarse CI grid.

* Momentum: an internal (active) stress cannot push the body: a ``uniform``
  activation of the mirror-symmetric bell section gives no turn (|angle| < 0.5 deg),
  and the section stays mirror-symmetric (x -> -x) to round-off.
* Turning: a ``bidirectional`` wave near the material wave speed (tau = 0.2 s, c_a =
  0.31 m/s ~ c_t) turns the section toward the margin that fires first (negative
  angle for the pacemaker at +x); moving the pacemaker to the other margin mirrors
  the turn (sign flips, magnitude equal).
* Wave speed (2D ring): the recorded speed scales as sqrt(mu) for mu = 25, 100,
  400 Pa (ratios 2.0 +- 10 %), whatever the arrival threshold.
"""

import math

import numpy as np
import pytest

from tests.helpers import run_case

COARSE = {"grid.cells": [128, 128], "time.dt": 1e-3, "output.diagnostics_every": 0.02}


def test_uniform_activation_swims_without_turning(tmp_path):
    s, sim = run_case("bell_swim_2d", tmp_path, **COARSE, **{"time.t_end": 0.6})
    body = sim.model.body
    mirror = body.geometry.info["mirror"]
    x = body.x
    c = 0.08  # the box centre: the section is centred on x = L/2
    sym = np.abs((2 * c - x[mirror, 0]) - x[:, 0]).max() + np.abs(x[mirror, 1] - x[:, 1]).max()
    print(f"uniform: turn {s['turn_angle_deg']:.2e} deg, symmetry defect {sym:.2e} m, "
          f"contraction {s['contraction_pct']:.2f} %, axial displacement {s['swim_distance_axial']:.2e} m")
    assert s["status"] == "completed"
    assert abs(s["turn_angle_deg"]) < 0.5
    assert sym < 1e-9
    assert s["contraction_pct"] > 1.0      # the activation does deform the bell


@pytest.mark.parametrize("tau", [0.2])
def test_bidirectional_turn_mirrors_with_the_pacemaker(tmp_path, tau):
    out = {}
    for ang in (0.0, math.pi):
        s, _ = run_case("bell_turn_2d", tmp_path / f"p{ang:.1f}", **COARSE,
                        **{"time.t_end": 1.0, "activation.passage_time": tau,
                           "activation.pacemaker_angle": ang})
        out[ang] = s["turn_angle_deg"]
    print(f"tau = {tau}: turn angle {out[0.0]:.4f} deg (pacemaker +x), {out[math.pi]:.4f} deg (pacemaker -x)")
    assert abs(out[0.0]) > 0.05                      # it does turn
    assert out[0.0] < 0                              # toward the +x margin, which fired first
    assert out[0.0] * out[math.pi] < 0               # and the sign flips with the pacemaker
    assert abs(out[0.0] + out[math.pi]) < 1e-6 * abs(out[0.0]) + 1e-9


def test_ring_wave_speed_scales_with_sqrt_modulus(tmp_path):
    res = {}
    for mu in (25.0, 100.0, 400.0):
        f = math.sqrt(mu / 100.0)
        s, sim = run_case("ring_wave_speed_2d", tmp_path / f"mu{mu:g}",
                          **{"material.shear_modulus": mu, "time.dt": 5e-4 / f, "time.t_end": 0.25 / f})
        probe = [p for p in sim.probes if p.name == "wave_speed"][0]
        res[mu] = (s, {thr: math.pi * 0.02 / probe.arrivals(thr)[-1] for thr in (0.025, 0.05, 0.1)})
        print(f"mu = {mu:g} Pa: c_t = {s['wave_speed_theory']:.4f}, c_r = {s['wave_speed_recorded']:.4f} m/s, "
              f"c_r/c_t = {s['wave_speed_ratio']:.3f}, threshold spread {s['passage_time_spread']:.2f}")
    for thr in (0.025, 0.05, 0.1):
        r1 = res[100.0][1][thr] / res[25.0][1][thr]
        r2 = res[400.0][1][thr] / res[100.0][1][thr]
        print(f"threshold {thr}: c(100)/c(25) = {r1:.3f}, c(400)/c(100) = {r2:.3f}")
        assert abs(r1 - 2.0) < 0.2 and abs(r2 - 2.0) < 0.2
