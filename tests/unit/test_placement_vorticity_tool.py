"""tools/placement_vorticity.py: picks the snapshot nearest each requested time and draws two
runs side by side (a smoke test on synthetic snapshots of the format the runs write)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

TOOL = Path(__file__).resolve().parents[2] / "tools" / "placement_vorticity.py"
sys.path.insert(0, str(TOOL.parent))
from placement_vorticity import field, nearest, snapshots  # noqa: E402


def fake_run(root: Path, swim: float) -> Path:
    run = root / "sweep" / "points" / "0000"
    (run / "snapshots").mkdir(parents=True)
    s = np.linspace(-0.04, 0.04, 16)
    v = np.roll(np.linspace(-0.04, 0.04, 16), 5)     # wrapped about the centroid, as the runs write it
    for i, t in enumerate((0.0, 0.5, 1.0)):
        np.savez(run / "snapshots" / f"snap_{i:08d}.npz", t=np.float64(t), s=s, v=v,
                 omega=np.outer(np.sin(40 * s), np.cos(40 * v)) * (1 + t), body_s=s[:4], body_v=v[:4])
    (run / "summary.json").write_text(json.dumps({"swim_distance_per_cycle": [swim]}))
    return run


def test_the_nearest_snapshot_and_a_figure(tmp_path):
    a = fake_run(tmp_path / "a", 1e-3)
    b = fake_run(tmp_path / "b", -1e-3)
    snaps = snapshots(a)
    assert [t for t, _ in snaps] == [0.0, 0.5, 1.0]
    assert nearest(snaps, 0.7)[0] == 0.5 and nearest(snaps, 0.8)[0] == 1.0
    t, s, z, w, _, _ = field(snaps[1][1])
    assert t == 0.5 and np.all(np.diff(z) > 0)           # z sorted, omega permuted with it
    with np.load(snaps[1][1]) as d:
        j = int(np.argmin(d["v"]))
        assert np.array_equal(w[0], d["omega"][:, j])
    out = tmp_path / "fig.png"
    r = subprocess.run([sys.executable, str(TOOL), str(a), str(b), "--times", "0", "1", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 1000
