"""Clamps as exact constraints: prescribed degrees of freedom, eliminated from the solve.

A clamp at node ``k`` fixes its position and rotation, ``q_{3k+a} = g_a(t)`` (the reference
values, or a prescribed motion of the support for a driven clamp).  The free unknowns are
solved for; the constrained ones are set.  The clamp's reaction is the force the support exerts
on the structure, read from the equations of the constrained rows:

    R = M a + f_int(q) - f_ext          (rows of the constrained dofs)

so a load-cell measurement (force and moment at the root) is ``R`` itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Clamp:
    node: int
    values: np.ndarray          # (3,) the clamped x, y, theta
    name: str = "root"

    def dofs(self) -> np.ndarray:
        return 3 * self.node + np.arange(3)


class Constraints:
    def __init__(self, ndof: int, clamps: list[Clamp]):
        self.ndof = ndof
        self.clamps = list(clamps)
        fixed = np.concatenate([c.dofs() for c in self.clamps]) if self.clamps else np.zeros(0, int)
        if len(np.unique(fixed)) != len(fixed):
            raise ValueError("two clamps constrain the same node")
        self.fixed = fixed.astype(int)
        mask = np.ones(ndof, bool)
        mask[self.fixed] = False
        self.free = np.flatnonzero(mask)

    def values(self) -> np.ndarray:
        return np.concatenate([c.values for c in self.clamps]) if self.clamps else np.zeros(0)

    def apply(self, q: np.ndarray) -> None:
        q[self.fixed] = self.values()

    def reactions(self, residual_full: np.ndarray) -> dict[str, np.ndarray]:
        """Per clamp: (Fx, Fy, moment) the support exerts on the structure."""
        return {c.name: residual_full[c.dofs()].copy() for c in self.clamps}
