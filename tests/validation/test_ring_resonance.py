"""The reduced 2D mode's resonance: a three-point, coarse ring sweep.

One bidirectional pulse on the margin ring (``cases/ring_resonance_2d.toml`` at 128^2,
the laptop grid of ``cases/sweeps/ring_resonance_2d.toml``), mu = 100 Pa, at
c_a = 0.5, 1.25 and 4 c_t: the far-side (outside) contraction must peak inside the
range — larger at 1.25 c_t than at either end, and at least 3x its value at the
fastest wave. (The full sweep measured 1.88, 11.8 and 2.28 % at these points.)
"""

import math

from ibfsi.studies.spec import load_sweep
from ibfsi.studies.sweep import run_sweep
from tests.helpers import CASES


def test_reduced_ring_sweep_has_an_interior_peak(tmp_path):
    taus = [0.398107170553, 0.158489319246, 0.0501187233627]
    entries = ",\n".join(f'  {{ "activation.passage_time" = {t!r}, "time.t_end" = {t + 0.6!r} }}' for t in taus)
    sw = tmp_path / "ring3.toml"
    sw.write_text(f'''name = "ring3"
base = "{(CASES / 'ring_resonance_2d.toml').as_posix()}"
[parameters]
tau = [
{entries}
]
[fixed]
"grid.cells" = [128, 128]
"time.dt" = 5.0e-4
"output.mesh_every" = 0.0
''')
    res = run_sweep(load_sweep(sw), tmp_path / "out", workers=2, threads_per_run=1, quiet=True)
    assert res["counts"] == {"completed": 3}, res["counts"]
    rows = sorted(res["rows"], key=lambda r: -float(r["activation.passage_time"]))   # slow -> fast
    ct = math.sqrt(100.0 / 1000.0)
    for r in rows:
        print(f"c_a/c_t = {0.02 * math.pi / float(r['activation.passage_time']) / ct:.2f}: outside contraction "
              f"{float(r['contraction_pct']):.2f} %, inside {float(r['contraction_inside_pct']):.2f} %")
    slow, mid, fast = (float(r["contraction_pct"]) for r in rows)
    assert mid > slow and mid > fast
    assert mid > 3.0 * fast
