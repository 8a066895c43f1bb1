"""What a newcomer meets around a run, each checked on a small run (taylor_green_2d, 32²):

* the run directory's lock file ``.ibfsi-run.lock`` names this process while the run goes and
  is gone after any end the process itself gives the run (completed, diverged, failed,
  interrupted, an exception); a refused resume leaves no lock file where there was none;
* the lock's file is removed while still locked, and an ``acquire`` that locked a removed file
  (it opened it before the unlink) takes the new one instead, so two holders never coexist;
* the progress bar's clock starts after the first step (the kernels' compile), so its first
  ETA is not the compile time x the steps left;
* the kernel library's banner (``[Taichi] version ...``, ``Starting on arch=...``) is printed
  only by ``ibfsi run --verbose``;
* a flare metric that is 0 by construction says why where ``ibfsi run`` prints it.
"""

from __future__ import annotations

import fcntl
import io
import json
import os
import subprocess
import sys

import pytest

from ibfsi import cli, simulation
from ibfsi.activation import Activation
from ibfsi.bodies.bell_probes import flare_notes, onsets_for
from ibfsi.io import dir_lock
from ibfsi.io.case import load_case
from ibfsi.io.dir_lock import DirLock, DirLocked
from ibfsi.outputs import Callback, Output
from ibfsi.simulation import RUN_LOCK, RunDirError, Simulation
from tests.helpers import CASES

SETS = {"grid.cells": [32, 32], "time.t_end": 0.05, "time.dt": 0.01, "output.rerun": False}
ROOT = CASES.parent


def _sim(out, resume=False, **extra):
    case = load_case(CASES / "taylor_green_2d.toml", {**SETS, **extra})
    return Simulation(case, out, progress=False, resume=resume, overwrite=True)


class LockSeen(Callback):
    """Records, during the run, what the lock file says and whether a second writer is refused."""

    name = "lock_seen"

    def __init__(self):
        self.holder, self.refused = None, None

    def __call__(self, sim):
        if self.holder is None:
            self.holder = json.loads((sim.out / RUN_LOCK).read_text())
            try:
                DirLock(sim.out, RUN_LOCK).acquire()
                self.refused = False
            except DirLocked:
                self.refused = True
        return None


class Stop(Callback):
    name = "stop"

    def __init__(self, status):
        self.status = status

    def __call__(self, sim):
        if self.status == "raise":
            raise RuntimeError("a bug in a user's callback")
        return self.status, f"stopped as {self.status} by the test"


class FullDisk(Output):
    name = "full_disk"

    def __init__(self):
        from ibfsi import schedules as sched

        super().__init__(sched.AtSteps([2]))

    def write(self, sim, fields):
        raise OSError(28, "No space left on device", str(sim.out / "x"))


def test_lock_names_the_run_while_it_goes_and_is_gone_when_it_completes(tmp_path):
    sim = _sim(tmp_path / "run")
    seen = LockSeen()
    sim.callbacks.append(seen)
    assert sim.run()["status"] == "completed"
    assert seen.holder["pid"] == os.getpid() and seen.refused is True
    assert not (tmp_path / "run" / RUN_LOCK).exists()


@pytest.mark.parametrize("end", ["diverged", "interrupted", "failed", "raise"])
def test_lock_file_is_removed_however_the_run_ends(tmp_path, end):
    sim = _sim(tmp_path / "run")
    if end == "failed":
        sim.outputs.insert(0, FullDisk())
    else:
        sim.callbacks.append(Stop(end))
    if end == "raise":
        with pytest.raises(RuntimeError, match="user's callback"):
            sim.run()
    else:
        assert sim.run()["status"] == end
    assert not (tmp_path / "run" / RUN_LOCK).exists()
    DirLock(tmp_path / "run", RUN_LOCK).acquire().release(remove=True)   # and free for the next run


def test_refused_resume_leaves_no_lock_file(tmp_path):
    out = tmp_path / "run"
    _sim(out).run()
    data = (out / "checkpoint.npz").read_bytes()
    (out / "checkpoint.npz").write_bytes(data[: len(data) // 2])
    before = sorted(p.name for p in out.iterdir())
    with pytest.raises(RunDirError, match="checkpoint.npz"):
        _sim(out, resume=True)
    assert sorted(p.name for p in out.iterdir()) == before and RUN_LOCK not in before


def test_an_acquire_that_locked_a_removed_file_takes_the_new_one(tmp_path, monkeypatch):
    """B opens the lock file, A ends and removes it, B's flock then succeeds on the removed file:
    B must notice and lock the file now at the path, so that C is refused (B holds it)."""
    a = DirLock(tmp_path, "x.lock").acquire()
    real, ended = fcntl.flock, []

    def flock(fd, op):
        if not ended and op & fcntl.LOCK_EX:
            ended.append(True)
            a.release(remove=True)       # between B's open and B's lock
        return real(fd, op)

    monkeypatch.setattr(dir_lock.fcntl, "flock", flock)
    b = DirLock(tmp_path, "x.lock").acquire()
    monkeypatch.setattr(dir_lock.fcntl, "flock", real)
    assert ended and json.loads((tmp_path / "x.lock").read_text())["pid"] == os.getpid()
    with pytest.raises(DirLocked, match="in use"):
        DirLock(tmp_path, "x.lock").acquire()
    b.release(remove=True)
    assert not (tmp_path / "x.lock").exists()


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_eta_starts_after_the_first_step():
    """A 5 s first step (the compile), then 0.01 s steps: right after the second step the ETA
    of the 998 steps left is ~10 s, not the hours that timing the compile gave."""
    from tqdm import tqdm

    clock = FakeClock()
    bar = tqdm(total=1000, file=io.StringIO(), mininterval=0)
    bar._time = clock                     # the bar's clock, driven by the test
    bar.start_t = bar.last_print_t = 0.0
    clock.t = 5.0
    simulation.restart_clock(bar, 1)
    assert bar.n == 1 and bar.format_dict["elapsed"] == 0.0
    clock.t += 0.01
    bar.update(1)
    d = bar.format_dict
    rate = d["rate"] or (d["n"] - d["initial"]) / d["elapsed"]
    assert (d["total"] - d["n"]) / rate == pytest.approx(9.98, rel=0.01)
    bar.close()


def test_the_run_restarts_the_clock_once_after_its_first_step(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(simulation, "restart_clock", lambda bar, n: calls.append(n) or bar.update(1))
    case = load_case(CASES / "taylor_green_2d.toml", SETS)
    Simulation(case, tmp_path / "run", progress=True).run()
    assert calls == [1]


def _ibfsi_run(tmp_path, *extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("IBFSI_VERBOSE", "ENABLE_TAICHI_HEADER_PRINT", "ENABLE_QUADRANTS_HEADER_PRINT")}
    sets = [a for kv in ("grid.cells=[16, 16]", "time.t_end=0.05", "time.dt=0.01", "output.rerun=false")
            for a in ("--set", kv)]
    r = subprocess.run([sys.executable, "-m", "ibfsi.cli", "run", "cases/taylor_green_2d.toml", "--out",
                        str(tmp_path / ("v" if extra else "q")), "--threads", "1", *sets, *extra],
                       capture_output=True, text=True, env={**env, "IBFSI_FIGURES": "0"}, cwd=ROOT,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout + r.stderr


def test_kernel_library_banner_only_with_verbose(tmp_path):
    quiet = _ibfsi_run(tmp_path)
    assert "version" not in quiet and "Starting on arch" not in quiet and "status" in quiet
    loud = _ibfsi_run(tmp_path, "--verbose", "--quiet")
    assert "] version " in loud and "Starting on arch" in loud


def _notes(activation, summary):
    return flare_notes(summary, onsets_for(activation))


def test_a_zero_flare_says_why():
    bidir = Activation("bidirectional", passage_time=0.4)
    zero = {"hyperextension_pct": 0.0, "hyperextension_inside_pct": 0.0}
    notes = _notes(bidir, {"t_end": 0.3, **zero})
    inside = notes["hyperextension_inside_pct"]
    assert "0 by construction" in inside and "t = 0 from rest" in inside
    assert "before this margin's activation onset at 0.4 s" in notes["hyperextension_pct"]
    notes = _notes(bidir, {"t_end": 2.0, **zero, "hyperextension_pct": 3.2e-14})   # round-off: 0
    assert "did not move outward" in notes["hyperextension_pct"]
    assert _notes(bidir, {"t_end": 2.0, "hyperextension_pct": 1.5, "hyperextension_inside_pct": 0.7}) == {}
    assert "hyperextension_pct" not in _notes(Activation("sector"), {"t_end": 1.0, **zero})  # never fires
    uniform = _notes(Activation("uniform"), {"t_end": 1.0, **zero})
    assert all("0 by construction" in uniform[k] for k in zero)
    assert _notes(None, {"t_end": 1.0, **zero}) == {}     # no activation: nothing to explain


def test_ibfsi_run_prints_why_a_flare_is_zero(tmp_path, capsys):
    # --threads 2: the suite's backend (conftest), so that Taichi is not re-initialised
    assert cli.main(["run", str(CASES / "bell_turn_2d.toml"), "--out", str(tmp_path / "run"),
                     "--threads", "2",
                     "--set", "grid.cells=[64, 64]", "--set", "time.t_end=0.004", "--set", "time.dt=1e-3",
                     "--set", "output.rerun=false", "--set", "output.mesh_every=0.0"]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("hyperextension_")]
    assert len(lines) == 2 and all("(0 by construction:" in ln for ln in lines)


def test_overwrite_replaces_the_snapshots(tmp_path):
    """``--overwrite`` starts the snapshots afresh: a replaced run's snap_*.npz (whose writer
    keeps files that exist, for a resumed run) must not stand in for the new run's."""
    import numpy as np

    from tests.helpers import run_case

    kw = {"grid.cells": [32, 32], "output.rerun": False, "output.mesh_every": 0.0}
    run_case("bell_turn_2d", tmp_path, **kw, **{"time.t_end": 0.004})
    first = {p.name: float(np.load(p)["t"]) for p in (tmp_path / "snapshots").glob("snap_*.npz")}
    run_case("bell_turn_2d", tmp_path, **kw, **{"time.t_end": 0.006})
    second = {p.name: float(np.load(p)["t"]) for p in (tmp_path / "snapshots").glob("snap_*.npz")}
    fresh = tmp_path / "fresh"
    run_case("bell_turn_2d", fresh, **kw, **{"time.t_end": 0.006})
    alone = {p.name: float(np.load(p)["t"]) for p in (fresh / "snapshots").glob("snap_*.npz")}
    assert first and second and set(first) != set(alone)
    assert second == alone, "the replaced run's snapshots differ from the same run's in a new directory"
