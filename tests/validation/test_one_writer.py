"""One writer per run directory and per sweep directory, and checkpoints that are not trusted
blindly, each tried for real with two processes.

* run / run: a second ``ibfsi run --overwrite`` into a directory another run is writing exits 4
  with one line naming the directory and the holder's host and pid; the first run is untouched
  and completes.
* run / resume: ``ibfsi run --resume`` of a directory that is still being written exits 4 too.
* a SIGKILLed holder leaves no stale lock: ``--resume`` right after the kill takes the lock and
  completes the run.
* sweep / sweep: a second ``ibfsi sweep`` on a sweep directory in use exits 4 (refused, not
  merged), and the first completes every point once.
* checkpoints: one holding an object array is refused without unpickling it; one of another
  grid or precision is refused naming ``grid.cells`` / ``backend.precision``; a truncated one is
  refused; each refusal leaves every file of the run directory as it was (exit 4).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.validation.test_reliability import (ROOT, TIMEOUT, _env, resume, run, start,
                                               summary, wait_for_checkpoint)

LONG = ["time.t_end=40.0"]   # 4000 steps at 32^2: several seconds, long enough to collide with


def files(out: Path) -> dict:
    return {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}


def refused_by_holder(r: subprocess.CompletedProcess, out: Path, pid: int) -> None:
    assert r.returncode == 4, r.stderr
    msg = r.stderr.strip()
    assert len(msg.splitlines()) == 1 and "Traceback" not in msg
    assert str(out) in msg and f"pid {pid}" in msg and "host " in msg


def test_second_run_and_resume_are_refused_while_the_first_writes(tmp_path):
    out = tmp_path / "run"
    first = start(out, sets=LONG)
    try:
        wait_for_checkpoint(out, first)
        refused_by_holder(run(out, "--overwrite", sets=LONG), out, first.pid)
        refused_by_holder(resume(out), out, first.pid)
    finally:
        first.send_signal(signal.SIGTERM)   # interrupted cleanly: checkpoint + summary
        first.wait(TIMEOUT)
    assert first.returncode == 130
    assert summary(out)["status"] == "interrupted"


def test_sigkilled_holder_leaves_no_stale_lock(tmp_path):
    out = tmp_path / "run"
    first = start(out, sets=["time.t_end=4.0"])
    wait_for_checkpoint(out, first, min_steps=20)
    first.kill()
    first.wait(TIMEOUT)
    r = resume(out)
    assert r.returncode == 0, r.stderr
    assert summary(out)["status"] == "completed" and summary(out)["steps"] == 400


def _sweep_file(tmp_path: Path) -> Path:
    case = ROOT / "cases" / "taylor_green_2d.toml"
    f = tmp_path / "tg_sweep.toml"
    f.write_text(f'name = "tg_lock"\nbase = "{case}"\n[parameters]\n"fluid.viscosity" = [0.01, 0.02]\n'
                 '[fixed]\n"grid.cells" = [32, 32]\n"time.t_end" = 8.0\n"output.rerun" = false\n')
    return f


def test_second_sweep_on_one_directory_is_refused(tmp_path):
    f, out = _sweep_file(tmp_path), tmp_path / "sweep"
    cmd = [sys.executable, "-m", "ibfsi.cli", "sweep", str(f), "--out", str(out), "--workers", "1",
           "--threads-per-run", "1"]
    first = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(),
                             cwd=ROOT)
    deadline = time.monotonic() + TIMEOUT
    while not (out / ".ibfsi-sweep.lock").exists() or not (out / ".ibfsi-sweep.lock").read_text():
        assert time.monotonic() < deadline and first.poll() is None
        time.sleep(0.01)
    second = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, env=_env(), cwd=ROOT)
    assert second.returncode == 4, second.stderr
    assert "sweep directory is in use" in second.stderr and f"pid {first.pid}" in second.stderr
    assert first.wait(TIMEOUT) == 0, first.stderr.read()
    for p in ("0000", "0001"):
        s = json.loads((out / "points" / p / "summary.json").read_text())
        assert s["status"] == "completed" and not s.get("resumed")


# ---------------------------------------------------------------- trusted checkpoints
@pytest.fixture(scope="module")
def interrupted(tmp_path_factory) -> Path:
    """A run stopped half way (SIGTERM: a checkpoint and status 'interrupted')."""
    out = tmp_path_factory.mktemp("ck") / "run"
    p = start(out, sets=["time.t_end=20.0"])
    wait_for_checkpoint(out, p, min_steps=20)
    p.send_signal(signal.SIGTERM)
    assert p.wait(TIMEOUT) == 130
    return out


def _copy(src: Path, dst: Path) -> Path:
    import shutil

    shutil.copytree(src, dst)
    return dst


def _refused(out: Path, *needles: str) -> None:
    before = files(out)
    r = resume(out)
    assert r.returncode == 4, r.stderr
    assert "Traceback" not in r.stderr and "checkpoint.npz" in r.stderr
    for n in needles:
        assert n in r.stderr, r.stderr
    assert files(out) == before


def _rewrite(out: Path, **change) -> None:
    with np.load(out / "checkpoint.npz") as z:
        a = {k: z[k] for k in z.files}
    a.update(change)
    np.savez(out / "checkpoint.npz", **a)


def test_object_array_in_a_checkpoint_is_never_unpickled(interrupted, tmp_path):
    out = _copy(interrupted, tmp_path / "run")
    marker = tmp_path / "pwned"

    class Payload:   # unpickling this would create the marker file
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    _rewrite(out, t=np.array([Payload()], dtype=object))
    _refused(out, "pickled")
    assert not marker.exists()


def test_checkpoint_of_another_grid_or_precision_is_refused(interrupted, tmp_path):
    out = _copy(interrupted, tmp_path / "grid")
    with np.load(out / "checkpoint.npz") as z:
        u = z["fluid_u"]
    _rewrite(out, fluid_u=np.zeros((2, 48, 48)))
    _refused(out, "fluid_u has shape (2, 48, 48)", "(2, 32, 32)", "grid.cells")
    out = _copy(interrupted, tmp_path / "precision")
    _rewrite(out, fluid_u=u.astype(np.float32))
    _refused(out, "float32", "backend.precision")


def test_truncated_checkpoint_is_refused(interrupted, tmp_path):
    out = _copy(interrupted, tmp_path / "run")
    data = (out / "checkpoint.npz").read_bytes()
    (out / "checkpoint.npz").write_bytes(data[: len(data) // 2])
    _refused(out, "truncated or corrupt")
