"""IB-part benchmark: elastic forces + spreading + two interpolations of the 3D bell at
~1e4, ~7e4 and ~5e5 nodes (h = r/16, r/32, r/64) on a 128^3 grid, in points per second,
beside the fluid step of the same grid measured in the same run.

    python benchmarks/ib_step.py
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fluid_step import measure  # noqa: E402
from run import ib_part  # noqa: E402


def main():
    fl = measure((128, 128, 128), "f64", repeats=3, numpy_ref=False)["step_s"]
    rows = ib_part((128, 128, 128), [0.02 / 16, 0.02 / 32, 0.02 / 64])
    print(f"{'points':>9} {'elements':>9} {'IB ms':>8} {'Mpoints/s':>10} {'fluid ms':>9} {'IB/fluid':>8}")
    for r in rows:
        print(f"{r['n_points']:>9} {r['n_elements']:>9} {r['ib_s'] * 1e3:8.1f} {r['points_per_s'] / 1e6:10.2f} "
              f"{fl * 1e3:9.1f} {r['ib_s'] / fl:8.2f}")


if __name__ == "__main__":
    main()
