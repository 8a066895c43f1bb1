"""Validation of the planar corotational rod (ibfsi.structure) against beam theory.

* clamped cantilever, in vacuum: the first three bending frequencies against Euler-Bernoulli
  (beta_n L = 1.8751, 4.6941, 7.8548), within 1 %, converging at second order;
* tangent stiffness against central differences of the internal force, and the internal force
  against the gradient of the strain energy;
* large rotations: a tip moment M bends the cantilever into a circular arc of radius EI/M
  (exact elastica); M = pi EI / L closes it into a half circle;
* the generalised-alpha scheme: free vibration at the first mode's period, energy conserved
  with rho_inf = 1 and second-order convergence in dt; the clamp's reaction balances a static
  tip load (force P, moment P L).
"""

import numpy as np
import pytest

from ibfsi.structure.constraints import Clamp, Constraints
from ibfsi.structure.integrator import GeneralizedAlpha, static_solve
from ibfsi.structure.modes import natural_modes
from ibfsi.structure.rod import PlanarRod
from ibfsi.structure.section import BeamSection, Layer

L = 0.1
SEC = BeamSection.rectangle(0.01, 0.5e-3, 100e9, 8000.0)
BETA_L = np.array([1.8751040687, 4.6940911330, 7.8547574382])


def cantilever(n, section=SEC, length=L):
    X = np.stack([np.linspace(0, length, n + 1), np.zeros(n + 1)], axis=1)
    rod = PlanarRod(X, section.axial_stiffness, section.bending_stiffness, section.mass_per_length,
                    section.rotary_inertia)
    return rod, Constraints(rod.ndof, [Clamp(0, np.zeros(3))])


def euler_bernoulli(section=SEC, length=L):
    return BETA_L ** 2 / (2 * np.pi * length ** 2) * np.sqrt(section.bending_stiffness / section.mass_per_length)


def test_cantilever_frequencies_within_one_percent_and_second_order():
    exact = euler_bernoulli()
    errs = []
    for n in (20, 40):
        f, _ = natural_modes(*cantilever(n), count=3)
        errs.append(np.abs(f / exact - 1))
    assert np.all(errs[0] < 0.01), errs[0]                   # 20 elements: all three within 1 %
    rate = np.log2(errs[0][1:] / errs[1][1:])                # modes 2, 3 (mode 1 is at round-off)
    assert np.all(rate > 1.8), rate
    f, _ = natural_modes(*cantilever(40), count=3)
    assert f[1] / f[0] == pytest.approx(6.267, rel=2e-3)
    assert f[2] / f[0] == pytest.approx(17.55, rel=5e-3)


def test_tangent_and_force_are_derivatives():
    n = 7
    s = np.linspace(0, 3, n + 1)
    rod = PlanarRod(np.stack([np.linspace(0, L, n + 1), 0.01 * np.sin(s)], 1), SEC.axial_stiffness,
                    SEC.bending_stiffness, SEC.mass_per_length, SEC.rotary_inertia)
    rng = np.random.default_rng(0)
    q = rod.reference() + 1e-3 * rng.standard_normal(rod.ndof)
    q[2::3] += 0.3 * rng.standard_normal(n + 1)
    f, K = rod.force_and_tangent(q)
    eps = 1e-7
    E = np.eye(rod.ndof)
    KF = np.stack([(rod.internal_force(q + eps * E[k]) - rod.internal_force(q - eps * E[k])) / (2 * eps)
                   for k in range(rod.ndof)], axis=1)
    g = np.array([(rod.strain_energy(q + eps * E[k]) - rod.strain_energy(q - eps * E[k])) / (2 * eps)
                  for k in range(rod.ndof)])
    assert np.abs(K.toarray() - KF).max() < 1e-8 * np.abs(KF).max()
    assert np.abs(g - f).max() < 1e-8 * np.abs(f).max()


def test_rigid_rotation_costs_no_energy():
    rod, _ = cantilever(10)
    q = rod.reference()
    a = 1.1
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    x = rod.X0 @ R.T + [0.3, -0.2]
    q[0::3], q[1::3], q[2::3] = x[:, 0], x[:, 1], a
    assert rod.strain_energy(q) < 1e-20 * SEC.bending_stiffness / L
    assert np.abs(rod.internal_force(q)).max() < 1e-13 * SEC.axial_stiffness   # round-off of EA


@pytest.mark.parametrize("n", [20, 40])
def test_tip_moment_rolls_a_half_circle(n):
    rod, con = cantilever(n)
    M = np.pi * SEC.bending_stiffness / L                    # curvature pi / L: a half circle
    f = np.zeros(rod.ndof)
    f[-1] = M
    q = static_solve(rod, con, f, load_steps=8)
    R = L / np.pi
    tip = rod.positions(q)[-1]
    assert q[-1] == pytest.approx(np.pi, abs=1e-9)           # the tip rotation is exact
    # the tip lies at (0, 2R) in the elastica.  Each chord of arc angle pi/n is shorter than its
    # arc by (pi/n)^2 / 24, so the tip falls short by 2R (pi/n)^2 / 24: second order
    err = np.hypot(tip[0], tip[1] - 2 * R)
    assert err == pytest.approx(2 * R * (np.pi / n) ** 2 / 24, rel=0.05)


def released(rod, con, deflection):
    """The cantilever held by a tip load to a tip deflection (fraction of L), at rest."""
    fe = np.zeros(rod.ndof)
    fe[-2] = deflection * 3 * SEC.bending_stiffness / L ** 2
    return static_solve(rod, con, fe, load_steps=10)


def test_free_vibration_period_energy_and_order():
    """Started in the first mode's shape at a tip amplitude of 1e-4 L (the linear regime)."""
    rod, con = cantilever(20)
    f, shapes = natural_modes(rod, con, count=1)
    T = 1 / f[0]
    q_start = rod.reference() + 1e-4 * L / np.abs(shapes[0][1::3]).max() * shapes[0]

    def run(steps, rho_inf=1.0):
        ga = GeneralizedAlpha(rod, con, rho_inf=rho_inf)
        ga.q = q_start.copy()
        ga.start()
        e0 = ga.energy()
        tip = [ga.q[-2]]
        for _ in range(steps):
            ga.step(T / steps * 2)                           # two periods
            tip.append(ga.q[-2])
        return ga, e0, np.array(tip)

    ga, e0, tip = run(200)
    # rho_inf = 1 conserves energy for a linear system; here up to the geometric nonlinearity
    assert abs(ga.energy() / e0 - 1) < 1e-7
    errs = []
    for steps in (100, 200):
        _, _, tip = run(steps)
        errs.append(abs(tip[-1] - tip[0]) / abs(tip[0]))     # back at the start after 2 periods
    assert errs[1] < 2e-3
    assert np.log2(errs[0] / errs[1]) > 1.8                  # second order in dt
    ga, e0, _ = run(200, rho_inf=0.8)                        # the default: slight dissipation
    assert 0.99 < ga.energy() / e0 < 1.0


def test_large_amplitude_release_is_stable_with_the_default_rho_inf():
    """Released from a tip deflection of 0.6 L, four periods at 100 steps per period: with the
    default rho_inf = 0.8 the energy may only decay (by a little)."""
    rod, con = cantilever(20)
    f, _ = natural_modes(rod, con, count=1)
    ga = GeneralizedAlpha(rod, con)
    ga.q = released(rod, con, 0.6)
    ga.start()
    e0 = ga.energy()
    for _ in range(400):
        ga.step(1 / f[0] / 100)
    assert 0.99 < ga.energy() / e0 < 1.0


def test_clamp_reaction_balances_a_tip_load():
    rod, con = cantilever(20)
    P = 1e-3
    f = np.zeros(rod.ndof)
    f[-2] = P                                                # transverse tip force
    ga = GeneralizedAlpha(rod, con, rho_inf=0.0)             # rho_inf = 0: the transient dies fast
    ga.q = static_solve(rod, con, f, load_steps=2)
    ga.start(lambda t: f)
    ga.step(1e-3, lambda t: f)
    Fx, Fy, Mz = ga.reaction["root"]
    tip = rod.positions(ga.q)[-1]
    assert Fy == pytest.approx(-P, rel=1e-6) and abs(Fx) < 1e-9
    assert Mz == pytest.approx(-P * tip[0], rel=1e-6)        # moment of the load about the root
    # small deflection: the tip moves P L^3 / (3 EI)
    assert tip[1] == pytest.approx(P * L ** 3 / (3 * SEC.bending_stiffness), rel=1e-3)


def test_bimorph_section():
    """Two equal layers of moduli E1, E2 (thickness h each, width b): the transformed-section
    result EI = b h^3 (E1^2 + 14 E1 E2 + E2^2) / (12 (E1 + E2)) (Timoshenko & Gere)."""
    b, h, E1, E2 = 0.01, 1e-4, 2e9, 1e9
    s = BeamSection.layered(b, [Layer(h, E1, 1000.0), Layer(h, E2, 3000.0)])
    assert s.bending_stiffness == pytest.approx(b * h ** 3 * (E1 ** 2 + 14 * E1 * E2 + E2 ** 2) / (12 * (E1 + E2)))
    assert s.axial_stiffness == pytest.approx(b * h * (E1 + E2))
    assert s.neutral_axis == pytest.approx(h * (E1 * 0.5 + E2 * 1.5) / (E1 + E2))
    assert s.mass_per_length == pytest.approx(b * h * 4000.0)
    one = BeamSection.layered(b, [Layer(h, E1, 1000.0), Layer(h, E1, 1000.0)])
    assert one.bending_stiffness == pytest.approx(E1 * b * (2 * h) ** 3 / 12)
