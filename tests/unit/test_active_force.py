"""An internal (active) stress cannot push the body: the nodal forces of a uniform
circumferential activation of the bell sum to zero and exert no net torque (Newton's
third law for the discrete weak form), in 3D and for the 2D section, at rest and deformed."""

import numpy as np

from ibfsi.bodies import bell, section
from ibfsi.solid.fem import ElasticForces
from ibfsi.solid.materials import NeoHookean


def _net(mesh, T=100.0, deform=0.0, seed=0):
    body = mesh.body_data
    forces = ElasticForces(mesh, NeoHookean(100.0, 200.0), body.fibres)
    x = mesh.points + deform * np.random.default_rng(seed).normal(size=mesh.points.shape)
    F = forces.zeros()
    forces.nodal_forces(x, np.where(body.muscle, T, 0.0), F)
    net = F.sum(axis=0)
    c = x.mean(axis=0)
    r = x - c
    torque = np.cross(r, F).sum(axis=0) if x.shape[1] == 3 else (r[:, 0] * F[:, 1] - r[:, 1] * F[:, 0]).sum()
    scale = np.abs(F).sum() * np.abs(r).max()
    return np.abs(net).max() / np.abs(F).sum(), np.abs(torque).max() / scale


def test_uniform_activation_exerts_no_net_force_or_torque_3d():
    mesh = bell.bell_3d(h=0.02 / 8)
    for deform in (0.0, 2e-4):
        f, t = _net(mesh, deform=deform)
        assert f < 1e-13 and t < 1e-13


def test_uniform_activation_exerts_no_net_force_or_torque_2d_section():
    mesh = section.bell_section(h=0.02 / 16)
    for deform in (0.0, 2e-4):
        f, t = _net(mesh, deform=deform)
        assert f < 1e-13 and t < 1e-13
