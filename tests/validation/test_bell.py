"""Validation of the jellyfish model, reduced 2D mode at a coarse CI grid.

* Symmetry: a ``uniform`` activation of the mirror-symmetric bell section gives no turn
  (|angle| < 1e-8 deg, round-off), the section stays mirror-symmetric (x -> -x), both
  margins and both stopping vortices agree and the centroid does not drift sideways, all
  to round-off; and it swims forward (apex first, axial displacement between 1e-3 and 1
  times the margin's stroke).
* Turning: a ``bidirectional`` wave near the material wave speed (tau = 0.2 s, c_a =
  0.31 m/s ~ c_t) turns the section; moving the pacemaker to the other margin is the
  mirror image, so the turn measured from the pacemaker (both measures) is the same
  to round-off.
* Margins measured separately: while only the pacemaker's half has fired (tau = 1 s,
  looked at before 0.4 s), the inside margin contracts at least twice as much as the outside one moves
  either way (the bell pulls its far margin a little outward through the apex).
* Wave speed (2D ring): the recorded speed scales as sqrt(mu) for mu = 25, 100,
  400 Pa (ratios 2.0 +- 10 %), whatever the arrival threshold.
"""

import math

import numpy as np
import pytest

from tests.helpers import run_case

COARSE = {"grid.cells": [128, 128], "time.dt": 1e-3, "output.diagnostics_every": 0.02}


def test_uniform_activation_swims_without_turning(tmp_path):
    """Uniform activation of the mirror-symmetric (x -> 2c - x) bell section, validated
    against that symmetry and against the sign the physics gives:

    * symmetry (exact for the discrete scheme, so to round-off): the nodes stay mirror
      images (< 1e-9 m), the turn angles (body and axis) are round-off (< 1e-8 deg;
      measured 2e-13 to 1.2e-12 deg), the inside and outside margins contract alike and
      the two stopping vortices are equal (relative difference < 1e-9; measured ~3e-13),
      and the centroid does not move sideways (< 1e-12 m);
    * it swims: the contraction expels the bell cavity's fluid through the opening, so the
      reaction moves the bell apex first, ``swim_distance_axial`` > 0 (forward; measured
      1.5e-4 m at t = 0.6 s, the margin stroke delta = contraction * r = 2.0e-3 m).
      Bounded by physical scales, not by the measured value: above 1e-3 delta = 2e-6 m (a
      real displacement, ten orders above the ~1e-16 m round-off of the lateral drift) and
      below delta (a bell that moves farther than its margin strokes in the first stroke,
      at a swimming Reynolds number U r / nu ~ 5, U the mean swim speed, would be a
      plausibility failure: a loose sanity bound, not a theorem)."""
    s, sim = run_case("bell_swim_2d", tmp_path, **COARSE, **{"time.t_end": 0.6})
    body = sim.model.body
    mirror = body.body_data.mirror
    x = body.x.astype(np.float64)
    c = 0.08  # the box centre: the section is centred on x = L/2
    sym = np.abs((2 * c - x[mirror, 0]) - x[:, 0]).max() + np.abs(x[mirror, 1] - x[:, 1]).max()
    w = body.mesh.node_volumes / body.mesh.node_volumes.sum()
    lateral = float(w @ x[:, 0]) - c
    stroke = s["contraction_pct"] / 100.0 * sim.case["body.radius"]
    d = s["swim_distance_axial"]
    print(f"uniform: turn {s['turn_angle_deg']:.2e} deg (axis {s['axis_turn_deg']:.2e}), "
          f"symmetry defect {sym:.2e} m, lateral centroid drift {lateral:.2e} m, contraction "
          f"outside/inside {s['contraction_pct']:.6f} / {s['contraction_inside_pct']:.6f} %, "
          f"axial displacement {d:.3e} m = {d / stroke:.3f} x margin stroke {stroke:.3e} m")
    assert s["status"] == "completed"
    assert sym < 1e-9
    assert abs(s["turn_angle_deg"]) < 1e-8 and abs(s["axis_turn_deg"]) < 1e-8
    assert s["contraction_pct"] > 1.0      # the activation does deform the bell
    for k in ("contraction_pct", "hyperextension_pct"):
        out, ins = s[k], s[k.replace("_pct", "_inside_pct")]
        assert abs(out - ins) <= 1e-9 * max(abs(out), abs(ins)) + 1e-12, (k, out, ins)
    gi, go = s["circulation_inside"], s["circulation_outside"]
    assert gi > 0 and abs(go - gi) <= 1e-9 * gi
    assert abs(lateral) < 1e-12
    assert 1e-3 * stroke < d < stroke      # forward, apex first


@pytest.mark.parametrize("tau", [0.2])
def test_bidirectional_turn_mirrors_with_the_pacemaker(tmp_path, tau):
    out = {}
    for ang in (0.0, math.pi):
        s, _ = run_case("bell_turn_2d", tmp_path / f"p{ang:.1f}", **COARSE,
                        **{"time.t_end": 1.0, "activation.passage_time": tau,
                           "activation.pacemaker_angle": ang})
        out[ang] = s
    a0, api = out[0.0], out[math.pi]
    print(f"tau = {tau}: turn {a0['turn_angle_deg']:.4f} / {api['turn_angle_deg']:.4f} deg, "
          f"axis turn {a0['axis_turn_deg']:.4f} / {api['axis_turn_deg']:.4f} deg (pacemaker +x / -x)")
    assert abs(a0["turn_angle_deg"]) > 0.05                      # it does turn
    for k in ("turn_angle_deg", "axis_turn_deg", "contraction_pct", "contraction_inside_pct"):
        assert abs(a0[k] - api[k]) < 1e-6 * abs(a0[k]) + 1e-9, k


def test_one_side_firing_moves_that_margin_only(tmp_path):
    s, _ = run_case("bell_turn_2d", tmp_path, **COARSE,
                    **{"time.t_end": 0.4, "activation.passage_time": 1.0})
    print(f"tau = 1 s, t = 0.4 s (pacemaker half only): contraction inside {s['contraction_inside_pct']:.2f} %, "
          f"outside {s['contraction_pct']:.2f} %; hyperextension outside {s['hyperextension_pct']:.2f} %")
    assert s["contraction_inside_pct"] > 1.0
    # (the former midpoint reference read the same number on both margins)
    assert s["contraction_inside_pct"] > 2.0 * max(s["contraction_pct"], s["hyperextension_pct"])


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
