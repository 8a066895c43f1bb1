"""Running a sweep: ``run_sweep`` and the ``ibfsi sweep`` / ``ibfsi gather`` entry points.

One invocation per sweep directory: ``run_sweep`` holds an exclusive lock on it
(``.ibfsi-sweep.lock``, :mod:`ibfsi.io.dir_lock`) while it runs, and a second invocation on the
same directory is refused (``SweepLocked``, exit 4) rather than sharing the work; each point's
``ibfsi run`` also locks its own point directory, so no point is ever run twice at once (a
Slurm array's tasks lock only their points).  ``gather`` and results.csv read only completed
points' summaries, and results.csv is replaced atomically.

The sweep-file format is in :mod:`ibfsi.studies.spec`, the sweep directory and what a rerun
resumes in :mod:`ibfsi.studies.rundir`, one point's process in :mod:`ibfsi.studies.runner`,
results.csv in :mod:`ibfsi.studies.results`, the backends in :mod:`ibfsi.studies.backends`
and the Slurm job array in :mod:`ibfsi.studies.slurm`.
"""

from __future__ import annotations

import sys
import threading
from pathlib import Path

from ..io.dir_lock import DirLock, DirLocked
from .backends import run_local, run_on_dask
from .point_cases import validate_points
from .results import collect_rows, gather, status_counts, write_results
from .rundir import DONE, prepare
from .runner import cpu_count
from .slurm import emit_slurm
from .spec import Sweep, SweepError, load_sweep


SWEEP_LOCK = ".ibfsi-sweep.lock"


class SweepLocked(RuntimeError):
    """Another ``ibfsi sweep`` holds the sweep directory."""


def _progress(i, n, task, r, quiet=False):
    if quiet:
        return
    p = task["point"]
    err = f"  ({r['error'][:200]})" if r["status"] != DONE and r["error"] else ""
    print(f"[{i}/{n}] {p.name} {r['status']:<11} {r['wall_seconds']:7.1f} s  {p.label()}{err}",
          flush=True)


def _check_backend(sweep: Sweep, backend: str, client, scheduler) -> None:
    if backend not in ("local", "dask"):
        raise SweepError([f"--backend {backend!r}: expected local or dask"])
    if backend == "dask" and client is None and not scheduler and not sweep.cluster:
        raise SweepError(["--backend dask needs --scheduler ADDR (a running dask scheduler) "
                          f"or a [cluster] table in {sweep.path.name}"])


def _plan(sweep: Sweep, local: bool, workers: int | None, threads: int | None):
    """(workers, threads per run): locally half the cores as workers (at least 1) sharing the
    cores; a [fixed] backend.threads or ``threads`` wins."""
    cores = cpu_count()
    if local:
        workers = workers or max(1, min(len(sweep.points), cores // 2))
        if threads is None:
            threads = sweep.fixed.get("backend.threads") or max(1, cores // workers)
    elif threads is None and sweep.fixed.get("backend.threads"):
        threads = sweep.fixed["backend.threads"]
    return workers, threads


def _to_run(tasks: list[dict], threads: int | None, local: bool) -> list[dict]:
    """The tasks that are not skipped, with their index, thread count and backend."""
    todo = [t for t in tasks if t["action"] != "skip"]
    for t in todo:
        t["index"] = t["point"].index
        t["threads"] = threads
        if t["point"].params.get("backend.threads"):  # a swept thread count wins
            t["threads"] = t["point"].params["backend.threads"]
        t["on_dask"] = not local
    return todo


def _recorder(out: Path, points, live: dict, n_todo: int, quiet: bool):
    """``on_result(task, result)``: keep the result, report progress, rewrite results.csv."""
    lock = threading.Lock()
    done_count = [0]

    def on_result(t, r):
        with lock:
            live[t["point"].index] = r
            done_count[0] += 1
            _progress(done_count[0], n_todo, t, r, quiet)
            write_results(out, collect_rows(out, points, live))

    return on_result


def run_sweep(sweep: Sweep | str | Path, out, *, workers: int | None = None, backend: str = "local",
              scheduler: str | None = None, client=None, threads_per_run: int | None = None,
              quiet: bool = False) -> dict:
    """Run (or resume) a sweep into ``out``; returns ``{"rows", "counts", "interrupted", "results"}``.

    backend "local": ``workers`` concurrent ``ibfsi run`` processes (default: half the cores,
    at least 1), each with ``threads_per_run`` threads (default: cores // workers).
    backend "dask": one task per point on ``client``, or on ``distributed.Client(scheduler)``,
    or on a dask_jobqueue cluster built from the sweep's [cluster] table.
    """
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    out = Path(out).resolve()
    cases = validate_points(sweep)
    points = sweep.points
    local = backend == "local"
    _check_backend(sweep, backend, client, scheduler)
    workers, threads = _plan(sweep, local, workers, threads_per_run)
    out.mkdir(parents=True, exist_ok=True)
    lock = DirLock(out, SWEEP_LOCK, what="sweep directory")
    try:   # one sweep invocation per directory: a second one is refused (exit 4), not merged
        lock.acquire()
    except DirLocked as e:
        raise SweepLocked(str(e)) from None
    try:
        return _run_locked(sweep, out, cases, points, local, workers, threads, backend, client,
                           scheduler, quiet)
    finally:
        lock.release(remove=True)   # no lock file naming a dead pid is left behind


def _run_locked(sweep, out, cases, points, local, workers, threads, backend, client, scheduler, quiet):
    tasks = prepare(sweep, out, cases, threads)
    todo = _to_run(tasks, threads, local)
    live: dict[int, dict] = {}
    if not quiet:
        where = f"{workers} local workers x {threads} threads" if local else "dask"
        print(f"ibfsi sweep {sweep.name}: {len(points)} points, {len(tasks) - len(todo)} already "
              f"completed, {len(todo)} to run ({where}) -> {out}", flush=True)
    on_result = _recorder(out, points, live, len(todo), quiet)
    interrupted = False
    if todo and local:
        interrupted = run_local(todo, workers, on_result)
    elif todo:
        interrupted = run_on_dask(sweep, todo, on_result, client=client, scheduler=scheduler,
                                  threads=threads)
    rows = collect_rows(out, points, live)
    write_results(out, rows)
    return {"rows": rows, "counts": status_counts(rows), "interrupted": interrupted, "results": live}


def dry_run_lines(sweep: Sweep) -> list[str]:
    return [f"{p.name}  {p.label()}".rstrip() for p in sweep.points]


def _count_text(counts: dict[str, int]) -> str:
    return ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))


def main(args) -> int:
    """``ibfsi sweep SWEEP.toml [--out DIR] [--workers N] [--backend local|dask] [--scheduler ADDR]
    [--dry-run] [--emit slurm] [--threads-per-run T]``."""
    try:
        sweep = load_sweep(args.sweep_file)
        if getattr(args, "dry_run", False):
            validate_points(sweep)
            for line in dry_run_lines(sweep):
                print(line)
            print(f"# {len(sweep.points)} points of sweep {sweep.name} (base {sweep.base}); "
                  "nothing run", file=sys.stderr)
            return 0
        out = Path(getattr(args, "out", None) or Path("runs") / sweep.name)
        threads = getattr(args, "threads_per_run", None)
        if getattr(args, "emit", None) == "slurm":
            cases = validate_points(sweep)
            path = emit_slurm(sweep, out, cases, threads)
            print(f"wrote {len(cases)} point cases under {out / 'points'} and {path}\n"
                  f"submit with:  sbatch {path}\nthen collect:  ibfsi gather {out}")
            return 0
        res = run_sweep(sweep, out, workers=getattr(args, "workers", None),
                        backend=getattr(args, "backend", "local") or "local",
                        scheduler=getattr(args, "scheduler", None), threads_per_run=threads)
    except SweepError as e:
        print("\n".join(e.messages), file=sys.stderr)
        return 3
    except SweepLocked as e:
        print(f"ibfsi sweep: {e}", file=sys.stderr)
        return 4
    counts = res["counts"]
    print(f"results: {out / 'results.csv'}  (" + _count_text(counts) + ")")
    if res["interrupted"]:
        return 130
    return 0 if set(counts) <= {DONE} else 1


def gather_main(args) -> int:
    """``ibfsi gather DIR``: DIR/results.csv from the points' summary.json files."""
    try:
        rows = gather(args.dir)
    except SweepError as e:
        print("\n".join(e.messages), file=sys.stderr)
        return 3
    except SweepLocked as e:
        print(f"ibfsi sweep: {e}", file=sys.stderr)
        return 4
    print(f"{Path(args.dir) / 'results.csv'}: {len(rows)} points (" + _count_text(status_counts(rows)) + ")")
    return 0
