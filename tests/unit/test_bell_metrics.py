"""Validation of the jellyfish diagnostics on synthetic motions with known answers.

* Turn angles: a rigid rotation of the bell by a known angle (plus a translation)
  gives that angle in both measures (best-fit rotation and central axis), with
  the documented sign (positive = away from the pacemaker), and zero margin
  excursion; for any pacemaker azimuth.
* Margin excursions: moving one margin node radially by a known amount (on a
  rotated, translated bell) reads that amount on that margin only, inside and
  outside being the pacemaker's margin and the one opposite, fixed before the
  motion (2D section and 3D bell).
* Circulation: a Lamb–Oseen vortex of known circulation Gamma beside the bell at
  rest (2D section; 3D bell with a straight line vortex) reads Gamma on the side
  where it sits (within 3 %) and ~0 on the other; a vortex of the other sign,
  or one centred on the wall (inside the excluded shear-layer zone), reads ~0.
* Stroke and drift: a history made of a net-zero stroke and a steady drift splits into
  exactly those parts.
"""

import math

import numpy as np
import pytest

from ibfsi.bodies import bell_metrics as bm
from ibfsi.bodies.bell import bell_3d
from ibfsi.bodies.section import bell_section
from ibfsi.grid import Grid

R = 0.02


def _frame(geo, theta_p=0.0):
    w = np.zeros(geo.points.shape[0])
    np.add.at(w, geo.cells.ravel(), np.repeat(geo.volumes, geo.cells.shape[1]))
    mn = geo.body_data.margin_nodes
    return bm.BellFrame(geo.points, w, geo.body_data.apex, mn["index"], mn["angle"], theta_p, R)


def _rot3(axis, ang):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(ang) * K + (1 - math.cos(ang)) * K @ K


@pytest.fixture(scope="module")
def bell():
    return bell_3d(radius=R, h=R / 6, center=(0.04, 0.04, 0.03))


@pytest.fixture(scope="module")
def section():
    return bell_section(radius=R, h=R / 12, center=(0.08, 0.07))


@pytest.mark.parametrize("theta_p", [0.0, math.pi / 2, 2.0])
def test_rigid_rotation_reads_its_angle(bell, theta_p):
    fr = _frame(bell, theta_p)
    c = fr.C0
    beta = math.radians(17.0)
    # rotate about the horizontal axis normal to the turn plane so that the
    # axis tilts toward the pacemaker by beta: a turn of -beta
    n = np.cross(fr.e_v, fr.e_p)            # e_z x e_p
    Rm = _rot3(n, beta)
    assert np.dot(Rm @ fr.e_v, fr.e_p) > 0  # tilted toward the pacemaker
    x = (bell.points - c) @ Rm.T + c + np.array([0.003, -0.002, 0.005])
    assert fr.turn_angle_deg(x) == pytest.approx(-17.0, abs=1e-9)
    assert fr.axis_turn_deg(x) == pytest.approx(-17.0, abs=1e-9)
    e = fr.excursions(x)
    assert abs(e["inside"]) < 1e-12 and abs(e["outside"]) < 1e-12


def test_rigid_rotation_section(section):
    fr = _frame(section, 0.0)
    c = fr.C0
    b = math.radians(-9.0)                  # counter-clockwise by -9 deg: axis tilts to +x
    Rm = np.array([[math.cos(b), -math.sin(b)], [math.sin(b), math.cos(b)]])
    x = (section.points - c) @ Rm.T + c + np.array([0.001, 0.004])
    assert fr.turn_angle_deg(x) == pytest.approx(-9.0, abs=1e-9)
    assert fr.axis_turn_deg(x) == pytest.approx(-9.0, abs=1e-9)
    frpi = _frame(section, math.pi)         # the other margin's pacemaker: the same motion turns away
    assert frpi.turn_angle_deg(x) == pytest.approx(9.0, abs=1e-9)


@pytest.mark.parametrize("which", ["inside", "outside"])
def test_one_margin_moved_reads_on_that_margin_only_3d(bell, which):
    fr = _frame(bell, math.pi / 2)
    n = fr.margins()[which]
    X = bell.points
    radial = X[n] - fr.C0
    radial[2] = 0.0
    radial /= np.linalg.norm(radial)
    x = X.copy()
    x[n] += 0.05 * R * radial               # 5 % of r outward
    Rm = _rot3([1.0, 1.0, 0.0], 0.2)        # and a rigid motion on top
    x = (x - fr.C0) @ Rm.T + fr.C0 + 0.004
    e = fr.excursions(x)
    other = "outside" if which == "inside" else "inside"
    assert e[which] == pytest.approx(0.05, abs=5e-4)
    assert abs(e[other]) < 5e-4
    # inside/outside are the pacemaker's margin and its opposite
    ang = lambda k: math.atan2(*(X[k] - fr.C0)[[1, 0]])
    assert abs(bm.wrap(ang(fr.inside) - math.pi / 2)) < 0.3
    assert abs(bm.wrap(ang(fr.outside) + math.pi / 2)) < 0.3


def test_one_margin_moved_section(section):
    fr = _frame(section, 0.0)
    x = section.points.copy()
    x[fr.inside, 0] -= 0.10 * R             # the +x margin moved 10 % of r toward the axis
    e = fr.excursions(x)
    assert e["inside"] == pytest.approx(-0.10, abs=2e-3)
    assert abs(e["outside"]) < 2e-3         # the other margin does not see it


# ---------------------------------------------------------------------- circulation
def _lamb_oseen_2d(grid, x0, gamma, rc):
    u = np.zeros(grid.vector_shape)
    for a in range(2):
        X, Y = grid.coordinates(a)
        dx, dy = X - x0[0], Y - x0[1]
        r2 = dx ** 2 + dy ** 2 + 1e-300
        ut_over_r = gamma / (2 * math.pi * r2) * (1 - np.exp(-r2 / rc ** 2))
        u[a] = -ut_over_r * dy if a == 0 else ut_over_r * dx
    return u


def _lamb_oseen_line_y(grid, x0, gamma, rc):
    """Line vortex along y through (x0, z0): velocity in x-z."""
    u = np.zeros(grid.vector_shape)
    for a in (0, 2):
        X, _, Z = grid.coordinates(a)
        dx, dz = X - x0[0], Z - x0[2]
        r2 = dx ** 2 + dz ** 2 + 1e-300
        ut_over_r = gamma / (2 * math.pi * r2) * (1 - np.exp(-r2 / rc ** 2))
        u[a] = np.broadcast_to(-ut_over_r * dz if a == 0 else ut_over_r * dx, grid.cells)
    return u


def test_lamb_oseen_beside_the_section(section):
    g = Grid((256, 256), (0.16, 0.16))
    h = g.h[0]
    fr = _frame(section, 0.0)
    x = section.points
    excl = 2.0 * 2 * h                       # two IB_4 kernel radii
    gamma, rc = 2.0e-4, 0.08 * R
    out_margin = x[fr.outside]               # the -x margin (opposite the pacemaker at +x)
    centre = out_margin + np.array([0.0, -0.3 * R])
    g_meas = bm.stopping_circulations(_lamb_oseen_2d(g, centre, gamma, rc), g, x, fr, 0.5 * R, excl)
    print(f"Lamb-Oseen Gamma = {gamma:.3e}: outside {g_meas['outside']:.4e}, inside {g_meas['inside']:.2e}")
    assert g_meas["outside"] == pytest.approx(gamma, rel=0.03)
    assert g_meas["inside"] < 1e-3 * gamma
    # the starting-vortex sign on that side is not the stopping vortex
    g_neg = bm.stopping_circulations(_lamb_oseen_2d(g, centre, -gamma, rc), g, x, fr, 0.5 * R, excl)
    assert g_neg["outside"] < 0.02 * gamma
    # the mirror image beside the inside margin (stopping sign there is negative)
    in_centre = x[fr.inside] + np.array([0.0, -0.3 * R])
    g_in = bm.stopping_circulations(_lamb_oseen_2d(g, in_centre, -gamma, rc), g, x, fr, 0.5 * R, excl)
    assert g_in["inside"] == pytest.approx(gamma, rel=0.03) and g_in["outside"] < 1e-3 * gamma
    # vorticity hugging the wall (a vortex of core h centred on the margin) is excluded
    g_wall = bm.stopping_circulations(_lamb_oseen_2d(g, out_margin, gamma, h), g, x, fr, 0.5 * R, excl)
    g_wall_all = bm.stopping_circulations(_lamb_oseen_2d(g, out_margin, gamma, h), g, x, fr, 0.5 * R, 0.0)
    print(f"wall vortex: {g_wall['outside']:.2e} with the exclusion, {g_wall_all['outside']:.2e} without")
    assert g_wall["outside"] < 0.05 * gamma and g_wall_all["outside"] > 0.8 * gamma


def test_lamb_oseen_line_vortex_beside_the_3d_bell():
    geo = bell_3d(radius=R, h=R / 8, center=(0.04, 0.04, 0.045))
    g = Grid((96, 96, 96), (0.08, 0.08, 0.08))
    h = g.h[0]
    fr = _frame(geo, 0.0)
    x = geo.points
    gamma, rc = 2.0e-4, 1.5 * h
    centre = x[fr.outside] + np.array([0.0, 0.0, -0.35 * R])
    u = _lamb_oseen_line_y(g, centre, gamma, rc)
    meas = bm.stopping_circulations(u, g, x, fr, 0.5 * R, 4 * h)
    print(f"3D line vortex Gamma = {gamma:.3e}: outside {meas['outside']:.4e}, inside {meas['inside']:.2e}")
    assert meas["outside"] == pytest.approx(gamma, rel=0.03)
    assert meas["inside"] < 0.01 * gamma


def test_stroke_and_drift_splits_a_known_history():
    """Three 2 s cycles sampled every 0.7607 ms (not aligned with the cycles' marks, as the 3D
    runs' steps).  In each: a stroke A sin(2 pi tau / 0.5) over 0-0.5 s (net 0), then a curved
    coast U s + B s^2 (0.7 - s) to 1.2 s (s = tau - 0.5), then a steady drift at U to the cycle's
    end, with U = 2 pi A / 0.5, the speed the stroke starts and ends with, so x is C^1 throughout
    (the coast's speed peaks at U + 0.163 B, above the stroke's U).  Known answers: stroke 0,
    coast and swim 0.7 U + 0.8 U, drift speed U (the fit sees only the last 0.8 s, a line), and
    the peak speeds +-U (the window is the stroke's only: over the whole cycle the coast's
    U + 0.163 B would win).  Tolerance 1e-5 on the displacements: linear interpolation's error
    is dt^2 max|x''| / 8 = 4e-6 (|x''| <= 2.8 B); taking the nearest sample instead would err by
    up to dt/2 x U = 1e-3.  ``cycles`` caps the count; no whole cycle gives none."""
    from ibfsi.bodies.bell_metrics import stroke_and_drift

    A, B, T, dt = 0.2, 20.0, 2.0, 7.607e-4
    U = 2 * np.pi * A / 0.5
    per_cycle = 0.7 * U + 0.8 * U

    def x_cycle(tau):
        s = tau - 0.5
        return np.where(tau <= 0.5, A * np.sin(2 * np.pi * tau / 0.5),
                        np.where(tau <= 1.2, U * s + B * s * s * (0.7 - s), 0.7 * U + U * (tau - 1.2)))

    t = np.arange(0.0, 3 * T, dt)
    k = np.floor(t / T)
    x = k * per_cycle + x_cycle(t - k * T)
    assert len(stroke_and_drift(t, x, T)) == 2   # the samples end just short of 3 T
    t = np.append(t, 3 * T)
    x = np.append(x, 3 * per_cycle)
    parts = stroke_and_drift(t, x, T)
    assert len(parts) == 3
    for c in parts:
        assert abs(c["stroke"]) < 1e-5
        assert abs(c["coast"] - per_cycle) < 1e-5 and abs(c["swim"] - per_cycle) < 1e-5
        assert abs(c["drift_speed"] - U) < 1e-9
        assert abs(c["peak_forward"] / U - 1) < 1e-4
        assert abs(c["peak_backward"] / -U - 1) < 1e-4
    assert len(stroke_and_drift(t, x, T, cycles=2)) == 2
    assert stroke_and_drift(t[:100], x[:100], T) == []
