"""Soak (not in the default suite: ``python -m pytest -q -m slow tests/validation/test_soak.py -s``).

A 16-point 2D sweep on 2 workers; while it runs, random points' ``ibfsi run`` processes are
SIGKILLed; the sweep is rerun until every point is completed.  Every point's final summary
must equal an uninterrupted run of the same point (one thread: bitwise).  Prints the points,
kills, sweep invocations and the comparison.
"""

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.helpers import CASES
from tests.validation.test_batch_faults import env, pids_running

pytestmark = pytest.mark.slow

TG = CASES / "taylor_green_2d.toml"
FIXED = {"grid.cells": [64, 64], "time.t_end": 0.4, "time.dt": 1e-3, "output.checkpoint_every": 0.02,
         "output.diagnostics_every": 0.02, "output.rerun": False}
AMPS = [round(0.25 + 0.05 * i, 2) for i in range(16)]
COMPARE = ("kinetic_energy_final", "l2_error_u", "max_divergence", "steps", "t_end")


def write(tmp: Path, name: str, amps) -> Path:
    f = tmp / name
    fx = "\n".join(f'"{k}" = {json.dumps(v)}' for k, v in FIXED.items())
    f.write_text(f'base = "{TG}"\n[parameters]\n"fluid.amplitude" = {json.dumps(amps)}\n[fixed]\n{fx}\n')
    return f


def summaries(out: Path) -> dict:
    res = {}
    for p in sorted((out / "points").iterdir()):
        s = p / "summary.json"
        if s.exists():
            res[p.name] = json.loads(s.read_text())
    return res


def test_random_kills_and_resumes_until_done(tmp_path):
    rng = random.Random(16)
    ref_out = tmp_path / "ref"
    p = subprocess.run([sys.executable, "-m", "ibfsi.cli", "sweep", str(write(tmp_path, "ref.toml", AMPS)),
                        "--out", str(ref_out), "--workers", "2", "--threads-per-run", "1"],
                       capture_output=True, text=True, env=env())
    assert p.returncode == 0, p.stderr
    ref = summaries(ref_out)
    f, out = write(tmp_path, "s.toml", AMPS), tmp_path / "soak"
    kills, invocations = 0, 0
    while True:
        invocations += 1
        sw = subprocess.Popen([sys.executable, "-m", "ibfsi.cli", "sweep", str(f), "--out", str(out),
                               "--workers", "2", "--threads-per-run", "1"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env())
        while sw.poll() is None:
            time.sleep(rng.uniform(0.5, 2.0))
            victims = pids_running(str(out / "points"))
            if victims and kills < 12 and rng.random() < 0.5:
                os.kill(rng.choice(victims), signal.SIGKILL)
                kills += 1
        sw.communicate()
        done = summaries(out)
        if len(done) == 16 and all(s["status"] == "completed" for s in done.values()):
            break
        assert invocations < 30, "the soak did not converge"
    same = sum(all(done[k][m] == ref[k][m] for m in COMPARE) for k in ref)
    print(f"\nsoak: {len(AMPS)} points, {kills} SIGKILLs, {invocations} sweep invocations, "
          f"{same}/{len(ref)} summaries equal to the uninterrupted runs")
    assert kills >= 4
    assert same == len(ref)
