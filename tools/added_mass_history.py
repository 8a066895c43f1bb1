"""The sphere's added mass of tests/validation/test_axisymmetric_added_mass.py at one a/h and
number of ramp steps, on one thread, keeping the force history (swim criteria addenda 9 and 10,
docs/structures/swim_criteria.md; results in docs/axisymmetric/added_mass/).

    python tools/added_mass_history.py A_OVER_H [STEPS] [--out DIR]

C_a is the test's: the least-squares slope of the ties' force F_n against each step's mean
prescribed acceleration over the ramp, over rho V, minus 1.  The JSON keeps F_n and the
accelerations, so the ratio F_n / (rho V a_n) shows the ties' start-up and any ringing.
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "validation"))
import test_axisymmetric_added_mass as t  # noqa: E402

from ibfsi.build import build_model  # noqa: E402
from ibfsi.io.case import loads_case  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a_over_h", type=int)
    ap.add_argument("steps", type=int, nargs="?", default=t.N)
    ap.add_argument("--out", type=Path, default=Path.home() / "ibfsi-runs" / "added_mass")
    a = ap.parse_args()
    n, steps = a.a_over_h, a.steps
    dt = t.T / steps
    h = t.A / n
    case = t.CASE.replace("[grid]", "[backend]\nthreads = 1\n[grid]")
    text = case.format(nr=round(t.R / h), nz=round(t.LZ / h), R=t.R, Lz=t.LZ, rho=t.RHO, nu=t.NU,
                       t_end=steps * dt, dt=dt, a=t.A, U=t.U0, T=t.T)
    t0 = time.perf_counter()
    model = build_model(loads_case(text))
    pc = model.structure
    F = []
    for _ in range(steps):
        model.step(dt)
        F.append(2 * math.pi * float(pc.F[:, 1].sum()))       # the ties' force on the fluid
    F = np.array(F)
    V = np.array([pc.body_velocity(k * dt)[1] for k in range(steps + 1)])
    accel = np.diff(V) / dt
    C = float(F @ accel / (accel @ accel)) / (t.RHO * t.VOL) - 1
    r = {"a_over_h": n, "steps": steps, "C": C, "error_pct": 100 * (C / t.added_mass_tube(t.LAMBDA) - 1),
         "F": F.tolist(), "accel": accel.tolist(), "wall_s": time.perf_counter() - t0}
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / f"a{n}_N{steps}.json").write_text(json.dumps(r, indent=1))
    print(f"a/h = {n}, {steps} steps: C_a = {C:.5f} ({r['error_pct']:+.2f} %), {r['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
