"""Pinned arm roots (``structure.root_joint = "pin"``) and the DE diaphragm's linkage
(``[structure.linkage]``, :mod:`ibfsi.structure.linkage_load`), in vacuum (no fluid step: the
arms and core are built from a case and solved by Newton's method directly).  The arms are the
DE jellyfish's TPU fins at theta_1 = 33.5 deg from the vertical core axis, made stiff where a
rigid-body closed form is checked.  Each check's closed form is in its docstring.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from ibfsi.io.case import loads_case
from ibfsi.structure import diaphragm as dg
from ibfsi.structure.build import build_structure, core_system

CASE = """[grid]
cells = [20, 20, 20]
length = [0.4, 0.4, 0.4]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[time]
t_end = 0.1
dt = 5.0e-3
[structure]
kind = "rod"
arms = {arms}
angle = -56.5
core_radius = 0.03
core_offset = [0.0331, 0.0500]
core_freedom = "{freedom}"
core_axis = [0.0, 0.0, 1.0]
root_joint = "{joint}"
{drive}
{linkage}
[[structure.segment]]
length = 0.03
width = 0.05
layer = [ {{ thickness = {t}, youngs_modulus = 40.0e6, density = 1200.0 }} ]
[[structure.segment]]
length = 0.06
width = 0.07
layer = [ {{ thickness = {t}, youngs_modulus = 40.0e6, density = 1200.0 }} ]
"""
DRIVE = """[[structure.drive]]
name = "hv"
waveform = "{waveform}"
amplitude = 5000.0
frequency = {f}"""
LINKAGE = """[structure.linkage]
law = "de_diaphragm"
drive = "hv"
shear_modulus = 27450.0
permittivity = 4.0e-11
cast_radius = 0.025
prestretch_radius = 0.063
cast_thickness = 1.0e-3
plate_radius = 0.015
spring_rate = 107.0
spring_free_height = 0.060
damping = {c}
crank_length = 0.030
rod_length = 0.100
rest_fin_angle = 33.5
rest_rod_angle = 318.5"""


def case(arms=1, freedom="clamped", joint="pin", linkage=True, waveform="dc", f=0.0, c=0.0, t="0.4e-3"):
    return loads_case(CASE.format(arms=arms, freedom=freedom, joint=joint, t=t,
                                  drive=DRIVE.format(waveform=waveform, f=f) if linkage else "",
                                  linkage=LINKAGE.format(c=c) if linkage else ""))


def built(cs):
    from ibfsi.structure.linkage_load import DiaphragmLinkage

    st = build_structure(cs)
    system, con = core_system(st)
    lk = DiaphragmLinkage.from_case(cs.data["structure"], st, st.rod.ndof) if cs.data["structure"]["linkage"] else None
    return st, system, con, lk


def newton(system, con, extra, q=None, tol=1e-12, iters=40):
    """Static equilibrium ``f_int(q) + extra(q) = 0`` on the independent unknowns (the slaves
    reset from the core after each update); returns q and the full residual.  Raises if the
    update has not fallen to 1e-15 within ``iters`` iterations (the test would read an
    unconverged state)."""
    q = system.reference() if q is None else q
    con.apply(q)
    fr = con.indep
    for _ in range(iters):
        f, K = system.force_and_tangent(q)
        fe, Ke = extra(q)
        R = f + fe
        dq = spla.spsolve((K + Ke)[fr][:, fr].tocsc(), -R[fr])
        q[fr] += dq
        con.apply(q)
        if np.max(np.abs(dq)) <= 1e-15:
            break
    else:
        raise AssertionError(f"Newton did not converge in {iters} iterations (last update {np.max(np.abs(dq)):.3g})")
    f, _ = system.force_and_tangent(q)
    return q, f + extra(q)[0]


def test_a_pin_frees_the_roots_rotation_only():
    """With pins, each arm's root rotation is a Newton unknown and its position a slave of the
    core (3 arms: 3 x 2 slaves, not 3 x 3; a clamp slaves all 3 x 3).  That the freed rotation
    carries no moment is checked under load by the simply supported arm below."""
    st, system, con, _ = built(case(arms=3, linkage=False))
    n = st.rod.ndof
    assert list(con.slave) == [0, 1, n, n + 1, 2 * n, 2 * n + 1]
    assert all(k * n + 2 in set(con.indep) for k in range(3))
    clamped = built(case(arms=3, linkage=False, joint="clamped"))[2]
    assert len(clamped.slave) == 9


def test_a_pinned_arm_is_simply_supported():
    """A pinned arm (the pin at s = 0) on a tip spring of rate k_s along its normal, with a force
    F along its normal at its mid-length node: a simply supported beam.  Statics: the pin and the
    spring each take F / 2, the pin no moment.  Linear deflection (Euler-Bernoulli; the
    corotational element's cubic shape functions are nodally exact for nodal loads):

        w(s) = (F / (2 k_s)) s / L + F s (3 L^2 - 4 s^2) / (48 EI)      (s <= L / 2, mirrored),

    the first term the rigid turn about the pin.  F is small (w / L ~ 1e-6) so the geometric
    nonlinearity, relative (w / L)^2, is below the tolerance 1e-6 of the largest w; the pin's
    moment reaction (its rotation row's residual) <= 1e-9 F L.  A clamp instead makes it a
    cantilever on the tip spring: compatibility at the tip (the load's tip deflection
    5 F L^3 / (48 EI) less the spring force P's P L^3 / (3 EI) equals P / k_s) gives P = 5 F / 32,
    so the clamp carries the moment (1/2 - 5/32) F L = 11 F L / 32 and the shear F - P = 27 F / 32
    (both to 1e-6).
    One segment of uniform section (the arm's first, 50 mm wide, 90 mm long)."""
    cs = case(linkage=False)
    cs.data["structure"]["segment"] = [dict(cs.data["structure"]["segment"][0], length=0.09)]
    cs.data["structure"]["element_length"] = 0.0045          # 20 elements: a node at mid-length
    for joint in ("pin", "clamped"):
        cs.data["structure"]["root_joint"] = joint
        st, system, con, _ = built(cs)
        rod = st.rod
        L, EI = float(rod.arc_length()[-1]), float(rod.EI[0])
        ne = rod.n - 1
        assert ne % 2 == 0
        k_s = 3 * EI / L ** 3
        F = 1e-6 * k_s * L
        mid, tip = ne // 2, ne
        def extra(q):
            fe = np.zeros(len(q))
            fe[3 * mid + 1] = -F
            fe[3 * tip + 1] = k_s * q[3 * tip + 1]
            K = 0 * system.M
            K = K.tolil()
            K[3 * tip + 1, 3 * tip + 1] = k_s
            return fe, K.tocsr()
        q, R = newton(system, con, extra)
        s = rod.arc_length()
        w = q[1:rod.ndof:3]
        sm = np.minimum(s, L - s)
        exact = F / (2 * k_s) * s / L + F * sm * (3 * L * L - 4 * sm * sm) / (48 * EI)
        moment = R[2]
        print(f"{joint}: max w {np.max(np.abs(w)):.4e} m, error {np.max(np.abs(w - exact)) / np.max(exact):.2e}; "
              f"root moment {moment:.3e} N m (F L = {F * L:.3e}); pin row {R[1]:.6e} vs -F/2 {-F / 2:.6e}")
        if joint == "pin":
            assert np.max(np.abs(w - exact)) <= 1e-6 * np.max(exact)
            assert abs(moment) <= 1e-9 * F * L
            assert R[1] == pytest.approx(-F / 2, rel=1e-6)      # the pin's row: half the load
        else:
            assert abs(moment) == pytest.approx(11 / 32 * F * L, rel=1e-6)
            assert R[1] == pytest.approx(-27 / 32 * F, rel=1e-6)   # the clamp's shear


def test_the_linkage_at_rest_is_the_documents_slider_crank():
    """At the arms' reference (straight, theta_1 = 33.5 deg) the kinematics give the document's
    closure (Table 1; diaphragm.slider_crank): S = l_OA sin theta_1 + l_AB sin theta_2 =
    -49.7 mm, D = 99.9 mm (to 0.05 mm, the printed digits), D(r_ref) = D_rest to 1e-15 m; the
    transmission ``dD/dtheta_1`` of the arm turned rigidly about its pin (central differences,
    step 1e-6 rad) is the document's G (eqs. 13-15, diaphragm.transmission) to 1e-8 relative; at
    V = 0 the net force P(h_rest) = 0 to 1e-12 of k H (the rest is an equilibrium), so the load
    vanishes there."""
    st, system, con, lk = built(case(arms=8))
    assert 1e3 * lk.S == pytest.approx(-49.7, abs=0.05) and 1e3 * lk.D_rest == pytest.approx(99.9, abs=0.05)
    q = system.reference()
    con.apply(q)
    r = q[3 * lk.node_A:3 * lk.node_A + 2] - q[0:2]
    D, g, _ = lk.kinematics(r)
    assert abs(D - lk.D_rest) <= 1e-15
    turn = lambda a: np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])   # noqa: E731
    sgn = 1.0 if lk.p @ (turn(1e-3) @ r - r) > 0 else -1.0           # theta_1 grows outward (towards p)
    d = 1e-6
    G_fd = (lk.kinematics(turn(sgn * d) @ r)[0] - lk.kinematics(turn(-sgn * d) @ r)[0]) / (2 * d)
    th1, th2 = math.radians(33.5), math.radians(318.5)
    G = float(dg.transmission(th1, th2, 0.03))
    print(f"S {lk.S * 1e3:.3f} mm, D {lk.D_rest * 1e3:.3f} mm, h_rest {lk.h_rest * 1e3:.4f} mm; "
          f"G {G * 1e3:.4f} vs {G_fd * 1e3:.4f} mm/rad")
    assert G_fd == pytest.approx(G, rel=1e-8)
    P = lk.per_arm(q, 0 * q, 0.0)[0][2]
    assert abs(P) <= 1e-12 * lk.k * lk.H
    f, _ = lk.load_and_tangent(q, 0 * q, 0.0, 0.0)
    assert np.max(np.abs(f)) <= 1e-12 * lk.k * lk.H


def test_the_linkage_tangent_is_its_derivative():
    """``load_and_tangent``'s K against central differences of its f (step 1e-7 of the arm's
    length in each dof of arm 0's root O and station A and of arm 1's, with the velocity
    following q through the Newmark relation v = v_0 + cv (q - q_0), as in a step), at a bent,
    moving state (the arms' dofs perturbed by 1 mm and 1e-2 m/s, random, seeded), 5 kV, damping
    10 N s/m: the largest difference <= 1e-6 of the largest entry of K (central differences'
    truncation error ~ (1e-7)^2 relative)."""
    st, system, con, lk = built(case(arms=3, c=10.0))
    rng = np.random.default_rng(3)
    q0 = system.reference()
    con.apply(q0)
    q0 = q0 + 1e-3 * rng.standard_normal(len(q0))
    v0 = 1e-2 * rng.standard_normal(len(q0))
    cv = 400.0                         # gamma / (beta dt) of a 5 ms step, order of magnitude
    vel = lambda q: v0 + cv * (q - q0)   # noqa: E731
    f0, K = lk.load_and_tangent(q0, v0, 5000.0, cv)
    K = K.toarray()
    n = st.rod.ndof
    cols = [c for k in (0, 1) for c in (k * n, k * n + 1, k * n + 3 * lk.node_A, k * n + 3 * lk.node_A + 1)]
    e = 1e-7 * 0.09
    worst = 0.0
    for c in cols:
        dq = np.zeros(len(q0))
        dq[c] = e
        fp = lk.load_and_tangent(q0 + dq, vel(q0 + dq), 5000.0, cv)[0]
        fm = lk.load_and_tangent(q0 - dq, vel(q0 - dq), 5000.0, cv)[0]
        worst = max(worst, float(np.max(np.abs((fp - fm) / (2 * e) - K[:, c]))))
    print(f"tangent: worst {worst:.3e} of max |K| {np.max(np.abs(K)):.3e} ({worst / np.max(np.abs(K)):.1e})")
    assert np.max(np.abs(K)) > 0 and worst <= 1e-6 * np.max(np.abs(K))


def test_under_a_constant_voltage_the_pinned_fins_turn_rigidly_to_the_diaphragms_balance():
    """Eight pinned, stiff fins (1 cm thick TPU: EI 1e5 times the sheet's) under a dc 5 kV, in
    vacuum, statics.  A pinned fin loaded only by the beam at A (a two-force member, not through
    O) balances only when that force vanishes: P = k (H - h) - F(h, V) = 0, so h = h_V, the root
    of the scalar law (brentq on diaphragm_force), and the fin is straight, turned rigidly about
    its pin by the angle that the slider-crank closure gives, D(theta_1) = D_rest - (h_V -
    h_rest) (diaphragm.slider_crank, solved for theta_1).  Checks: the plate height from every
    arm is h_V to 1e-9 H; every node lies on the straight fin turned by that angle (1e-9 of the
    arm's length); the pins' moment rows are zero (1e-9 k H l_OA); the fin opens (theta_1 grows:
    the document's "the bell expands" under voltage)."""
    import scipy.optimize as so

    st, system, con, lk = built(case(arms=8, t="1.0e-2"))
    V = 5000.0
    extra = lambda q: lk.load_and_tangent(q, 0 * q, V, 0.0)   # noqa: E731
    q, R = newton(system, con, extra)
    hV = so.brentq(lambda h: lk.k * (lk.H - h) - float(lk.force(h, V)), 0.0, lk.H, xtol=1e-16)
    D_target = lk.D_rest - (hV - lk.h_rest)
    S, l_OA, l_AB = lk.S, 0.03, 0.1
    th1 = so.brentq(lambda t: float(dg.slider_crank(t, l_OA, l_AB, S)[1]) - D_target,
                    math.radians(1.0), math.radians(80.0), xtol=1e-15)
    turn = th1 - math.radians(33.5)
    n = st.rod.ndof
    s = st.rod.arc_length()
    worst_h, worst_x, opened = 0.0, 0.0, []
    for k, (h, hd, P, g, Hm, rd) in enumerate(lk.per_arm(q, 0 * q, V)):
        worst_h = max(worst_h, abs(h - hV))
        x = q[k * n:(k + 1) * n][0::3] - q[k * n]
        y = q[k * n:(k + 1) * n][1::3] - q[k * n + 1]
        ang = math.atan2(y[-1], x[-1])
        exp = np.stack([s * math.cos(ang), s * math.sin(ang)], axis=1)
        worst_x = max(worst_x, float(np.max(np.hypot(x - exp[:, 0], y - exp[:, 1]))),
                      abs(abs(ang) - abs(turn)) * s[-1])
        opened.append((x[-1] * lk.p[0] + y[-1] * lk.p[1]) / s[-1] - lk.p[0])   # sin(theta_1) - sin(33.5)
    moments = [R[k * n + 2] for k in range(8)]
    print(f"h_V - h_rest {1e3 * (hV - lk.h_rest):.4f} mm, turn {math.degrees(turn):.4f} deg; worst h {worst_h:.2e} m, "
          f"worst node {worst_x:.2e} m, pin moments {max(map(abs, moments)):.2e} N m")
    assert turn > 0 and hV > lk.h_rest and min(opened) > 0
    assert worst_h <= 1e-9 * lk.H
    assert worst_x <= 1e-9 * s[-1]
    assert max(map(abs, moments)) <= 1e-9 * lk.k * lk.H * 0.03
