"""Faults of batch work, each provoked for real:

* a sweep point's process killed with SIGKILL mid-run: recorded as failed with the signal, the
  other points finish, and a rerun of the sweep resumes that point from its checkpoint;
* a Dask worker killed mid-point (LocalCluster with a nanny): the run started by the lost worker
  stops (it dies with its parent), the scheduler retries the task, and the retry resumes from the
  checkpoint - the point is completed, never silently lost;
* a full disk during output (a 16 MB tmpfs filled while the run goes on; an injected write error
  where mounting is not allowed): the run stops as ``failed`` saying so, the checkpoint before it is
  intact, and ``--resume`` after freeing space completes it;
* the emitted Slurm array script killed mid-run (SIGTERM as ``--signal=B:TERM@...`` sends it, and
  SIGKILL) and run again: the point resumes from its checkpoint instead of starting over.

Every resumed run must end bitwise equal to an uninterrupted run with the same threads (the
kill-and-resume property of tests/validation/test_reliability.py): Taichi's and the BLAS
library's alike (``backend.init`` holds BLAS to ``backend.threads``; a threaded BLAS norm differs
in its last bit with the thread count, tests/unit/test_blas_threads.py).
"""

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.helpers import CASES

TG = CASES / "taylor_green_2d.toml"
LONG = {"grid.cells": [128, 128], "time.t_end": 0.8, "time.dt": 1e-3, "output.checkpoint_every": 0.02,
        "output.diagnostics_every": 0.01, "backend.threads": 1}
COMPARE = ("kinetic_energy_final", "l2_error_u", "max_divergence", "steps", "t_end")


def env():
    return dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))


def sets(overrides):
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={json.dumps(v)}"]
    return out


def ibfsi(*args, **kw):
    return subprocess.run([sys.executable, "-m", "ibfsi.cli", *args], capture_output=True, text=True,
                          env=env(), **kw)


def start(*args):
    return subprocess.Popen([sys.executable, "-m", "ibfsi.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env())


def wait_for(path: Path, timeout=120.0, proc=None):
    t0 = time.time()
    while not path.exists():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"{path} never appeared; the process ended with {proc.returncode}: "
                                 f"{proc.stderr.read() if proc.stderr else ''}")
        if time.time() - t0 > timeout:
            raise AssertionError(f"{path} did not appear in {timeout} s")
        time.sleep(0.05)


def summary(d: Path) -> dict:
    return json.loads((d / "summary.json").read_text())


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "run"
    p = ibfsi("run", str(TG), "--out", str(out), "--quiet", *sets(LONG))
    assert p.returncode == 0, p.stderr
    return summary(out)


def assert_same(s, ref):
    assert s["status"] == "completed"
    for k in COMPARE:
        assert s[k] == ref[k], (k, s[k], ref[k])


def pids_running(fragment: str) -> list[int]:
    """PIDs of ``ibfsi.cli run`` processes whose command line contains ``fragment``."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:
                continue
            if "ibfsi.cli run" in cmd and fragment in cmd:
                out.append(int(d.name))
    return out


def sweep_file(tmp_path: Path, amplitudes) -> Path:
    f = tmp_path / "s.toml"
    fixed = "\n".join(f'"{k}" = {json.dumps(v)}' for k, v in LONG.items() if k != "backend.threads")
    f.write_text(f'base = "{TG}"\n[parameters]\n"fluid.amplitude" = {json.dumps(amplitudes)}\n'
                 f'[fixed]\n{fixed}\n')
    return f


# ------------------------------------------------------------------ a point killed with SIGKILL
def test_sigkilled_sweep_point_is_recorded_then_resumed(tmp_path, uninterrupted):
    f, out = sweep_file(tmp_path, [1.0, 0.5, 0.25]), tmp_path / "sw"
    sw = start("sweep", str(f), "--out", str(out), "--workers", "2", "--threads-per-run", "1")
    wait_for(out / "points" / "0000" / "checkpoint.npz", proc=sw)
    victims = pids_running(str(out / "points" / "0000"))   # this test's point only, never another run's
    assert victims, "the point's process was not found"
    for pid in victims:
        os.kill(pid, signal.SIGKILL)
    sw.communicate(timeout=600)
    assert sw.returncode == 1                                   # not every point completed
    rows = {r["index"]: r for r in _csv(out / "results.csv")}
    assert rows["0"]["status"] == "failed" and "SIGKILL" in rows["0"]["error"]
    assert rows["1"]["status"] == rows["2"]["status"] == "completed"
    step_killed = int(np.load(out / "points" / "0000" / "checkpoint.npz")["steps"])
    assert 0 < step_killed < 800
    # rerun: the killed point goes on from its checkpoint, the finished ones are left alone
    p = ibfsi("sweep", str(f), "--out", str(out), "--workers", "2", "--threads-per-run", "1")
    assert p.returncode == 0, p.stderr
    assert "--resume" in (out / "points" / "0000" / "run.log").read_text().splitlines()[0]
    assert_same(summary(out / "points" / "0000"), uninterrupted)


def _csv(path: Path):
    import csv

    with open(path) as fh:
        return list(csv.DictReader(fh))


# ------------------------------------------------------------------ a Dask worker lost mid-point
def test_lost_dask_worker_point_is_retried_and_resumed(tmp_path, uninterrupted):
    distributed = pytest.importorskip("distributed")
    from ibfsi.studies import point_cases, rundir, spec
    from ibfsi.studies.runner import run_point

    f = sweep_file(tmp_path, [1.0])
    sweep = spec.load_sweep(f)
    cases = point_cases.validate_points(sweep)
    task = rundir.prepare(sweep, tmp_path / "dk", cases, threads=1)[0]
    payload = {k: v for k, v in task.items() if k != "point"}
    payload["dir"] = str(task["dir"])
    payload["threads"] = 1      # as ibfsi.studies.sweep._to_run sets it (else the runner takes the worker's fair share)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        fut = client.submit(run_point, payload, pure=False)
        try:
            wait_for(Path(task["dir"]) / "checkpoint.npz")
        except AssertionError:
            raise AssertionError(f"task {fut.status}: {fut.exception() if fut.status == 'error' else ''}; "
                                 f"{sorted(os.listdir(task['dir']))}") from None
        (worker_pid,) = client.run(os.getpid).values()
        os.kill(worker_pid, signal.SIGKILL)                     # the worker dies mid-point
        r = fut.result(timeout=600)                             # the nanny restarts it; the task is retried
    assert r["status"] == "completed", r
    log = (Path(task["dir"]) / "run.log").read_text().splitlines()[0]
    assert "--resume" in log                                    # the retry went on from the checkpoint
    assert not pids_running(str(task["dir"]))                   # no orphan of the lost worker
    assert_same(summary(Path(task["dir"])), uninterrupted)


# ------------------------------------------------------------------ a full disk
def _mount_tmpfs(where: Path, size: str) -> bool:
    where.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0:
        return False
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
                          capture_output=True).returncode == 0


def test_full_disk_stops_the_run_and_keeps_the_checkpoint(tmp_path, uninterrupted):
    disk = tmp_path / "disk"
    if not _mount_tmpfs(disk, "16m"):
        pytest.skip("cannot mount a size-limited tmpfs here (needs root); see the injected-error test")
    try:
        out = disk / "run"
        # the rerun recording off: rerun-sdk 0.46's file writer can block the process forever
        # when the disk fills (0.41 reports and returns); the run's own outputs are the subject
        proc = start("run", str(TG), "--out", str(out), "--quiet", *sets({**LONG, "output.rerun": False}))
        wait_for(out / "checkpoint.npz", proc=proc)
        with open(disk / "filler", "wb") as fh:                # fill the disk while the run goes on
            try:
                while True:
                    fh.write(b"\0" * (1 << 16))
                    fh.flush()
            except OSError as e:
                assert e.errno == errno.ENOSPC
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 5, err                        # EXIT_CODES["failed"]
        assert "No space left on device" in err and "last checkpoint (step" in err
        ck = np.load(out / "checkpoint.npz")                    # intact: a complete, loadable file
        assert 0 < int(ck["steps"]) < 800 and np.isfinite(ck["fluid_u"]).all()
        (disk / "filler").unlink()                              # free space, then go on
        p = ibfsi("run", "--resume", str(out), "--quiet")
        assert p.returncode == 0, p.stderr
        assert_same(summary(out), uninterrupted)
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


def test_injected_write_error_is_a_failed_status_with_the_checkpoint_named(tmp_path, monkeypatch):
    """Where no small filesystem can be mounted: the checkpoint write after the first one raises
    ENOSPC; the summary says failed, why, and which checkpoint is intact."""
    from ibfsi.io import output
    from ibfsi.io.case import load_case
    from ibfsi.simulation import Simulation

    real, calls = output.write_npz, []

    def flaky(path, arrays):
        if Path(path).name == "checkpoint.npz":
            calls.append(path)
            if len(calls) == 2:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, arrays)

    monkeypatch.setattr(output, "write_npz", flaky)
    case = load_case(TG, {**LONG, "grid.cells": [32, 32], "time.t_end": 0.1})
    s = Simulation(case, tmp_path / "run", progress=False).run()
    assert s["status"] == "failed"
    assert "No space left on device" in s["reason"] and "last checkpoint (step 20," in s["reason"]
    assert summary(tmp_path / "run")["status"] == "failed"
    assert int(np.load(tmp_path / "run" / "checkpoint.npz")["steps"]) == 20


# ------------------------------------------------------------------ the Slurm array script
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_slurm_task_cut_short_resumes_from_its_checkpoint(tmp_path, uninterrupted, sig):
    f, out = sweep_file(tmp_path, [1.0]), tmp_path / "arr"
    p = ibfsi("sweep", str(f), "--out", str(out), "--emit", "slurm")
    assert p.returncode == 0, p.stderr
    script = (out / "sweep.slurm").read_text()
    assert "#SBATCH --signal=B:TERM@120" in script and "#SBATCH --requeue" in script
    e = dict(env(), SLURM_ARRAY_TASK_ID="0", SLURM_CPUS_PER_TASK="1")
    job = subprocess.Popen(["bash", str(out / "sweep.slurm")], env=e, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    pdir = out / "points" / "0000"
    wait_for(pdir / "checkpoint.npz", proc=job)
    job.send_signal(sig)                 # the batch shell is the run itself (exec): it gets the signal
    job.communicate(timeout=120)
    if sig == signal.SIGTERM:
        assert job.returncode == 130 and summary(pdir)["status"] == "interrupted"
    else:
        assert job.returncode == -signal.SIGKILL
    again = subprocess.run(["bash", str(out / "sweep.slurm")], env=e, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert "resuming from its checkpoint" in again.stdout
    assert_same(summary(pdir), uninterrupted)
