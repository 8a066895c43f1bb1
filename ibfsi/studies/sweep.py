"""Parameter sweeps: a base case plus the parameters to vary, their Cartesian product taken.

A sweep file (TOML)::

    name = "turning_2d"                      # optional (default: the file's stem)
    base = "../bell_turn_2d.toml"            # path relative to the sweep file
    stable_dt = true                         # optional: lower each point's time.dt to the
                                             # stability estimate where it is above it
    [parameters]                             # varied; the product is taken, in file order
    "material.shear_modulus" = [25.0, 100.0, 400.0]                           # a list of values
    "activation.passage_time" = { log10_from = 0.0, log10_to = -2.0, log10_step = -0.2 }
    "diagnostics.circulation_delay" = { from = 0.25, to = 0.5, step = 0.25 }  # a linear range
    timing = [ { "time.dt" = 4e-4, "time.t_end" = 2.0 },                     # a group: keys
               { "time.dt" = 2e-4, "time.t_end" = 1.0 } ]                    # varied together
    [fixed]                                  # optional: overrides applied to every point
    "output.diagnostics_every" = 0.01
    [cluster]                                # optional: a dask_jobqueue cluster (--backend dask)
    kind = "slurm"                           # "slurm" or "pbs"
    cores = 8
    memory = "16GB"
    walltime = "04:00:00"
    jobs = 4
    [slurm]                                  # optional: options of the --emit slurm script
    partition = "compute"
    time = "04:00:00"
    cpus_per_task = 4

Keys may also be written as TOML sub-tables (``[parameters.material] shear_modulus = [...]``).
Ranges include their end point within rounding (``10**-2`` above is the 11th value).

A sweep directory::

    DIR/sweep.json              the expanded sweep: every point's index and parameters
    DIR/points/NNNN/point.json  the point's index and parameters
    DIR/points/NNNN/case.toml   the point's resolved case (base + fixed + parameters)
    DIR/points/NNNN/...         the run's own outputs (summary.json, diagnostics.csv, run.log)
    DIR/points/NNNN/failure.json  why the point failed, when it left no summary behind
    DIR/results.csv             one row per point: index, dir, status, error, parameters, metrics
    DIR/sweep.slurm             (--emit slurm) a Slurm job array, one task per point

Every point runs in its own ``ibfsi run`` process (Taichi is per process), so a crash
or a diverging point never takes the others down.  A rerun into the same DIR skips
points whose summary says completed, resumes interrupted ones from their checkpoint,
and reruns everything else; it refuses to touch a finished point whose case differs
from the one the sweep file now describes.
"""


from __future__ import annotations

import copy
import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from ..io import output
from ..io.case import Case
from .spec import (  # noqa: F401  (re-exported: the sweep API)
    SweepError,
    _suggest,
    _num,
    _clean,
    _range_count,
    log_range,
    lin_range,
    expand_values,
    Point,
    _fmt_value,
    Sweep,
    _flatten,
    _check_key,
    parse_sweep,
    load_sweep,
    _absolute_paths,
    point_case,
    validate_points,
    TOP_LEVEL_KEYS,
    LOG_KEYS,
    LIN_KEYS,
    CLUSTER_KEYS,
    SLURM_KEYS,
    CLUSTER_KINDS,
    RESULT_HEAD,
    DONE,
    VOLATILE_SECTIONS,
    RUN_RESOURCE,
)

# ---------------------------------------------------------------- the sweep directory
def point_dir(out: Path, index: int) -> Path:
    return Path(out) / "points" / f"{index:04d}"


def _strip_volatile(data: dict) -> dict:
    """The part of a case that decides its result (not the thread count, name or description)."""
    d = {s: {k: v for k, v in keys.items() if v is not None} for s, keys in data.items()}
    for sec in VOLATILE_SECTIONS:
        d.pop(sec, None)
    return d


def _stored_case_matches(pdir: Path, case: Case) -> bool | None:
    """Does the case stored in a point dir describe the same run?  None if none is stored."""
    f = pdir / "case.toml"
    if not f.exists():
        return None
    try:
        stored = tomllib.loads(f.read_text())
    except (OSError, tomllib.TOMLDecodeError):
        return False
    for sec in VOLATILE_SECTIONS:
        stored.pop(sec, None)
    return stored == _strip_volatile(copy.deepcopy(case.data))


def _summary(pdir: Path) -> dict | None:
    try:
        return output.read_json(pdir / "summary.json")
    except (OSError, ValueError):
        return None


def _point_status(pdir: Path) -> tuple[str, str, dict | None]:
    """(status, error, summary) of a point from what its directory holds."""
    summ = _summary(pdir)
    fail = None
    if (pdir / "failure.json").exists():
        try:
            fail = output.read_json(pdir / "failure.json")
        except (OSError, ValueError):
            fail = {"status": "failed", "error": "unreadable failure.json"}
    if fail is not None:
        return fail.get("status", "failed"), fail.get("error", ""), summ
    if summ is None:
        if (pdir / "summary.json").exists():
            return "failed", "unreadable summary.json", None
        return "pending", "not finished (no summary.json)", None
    status = summ.get("status", "unknown")
    err = "" if status == DONE else (summ.get("reason") or f"status {status}")
    return status, err, summ


def _point_json(sweep: Sweep, p: Point) -> dict:
    return {"index": p.index, "dir": f"points/{p.name}", "sweep": sweep.name,
            "parameters": p.params, "fixed": sweep.fixed}


def prepare(sweep: Sweep, out: Path, cases: list[Case], threads: int | None) -> list[dict]:
    """Write sweep.json and each point's point.json and case.toml; decide what each point needs.

    Returns one task per point: ``{"point", "dir", "action", "case_text"}`` with action
    "skip" (finished), "resume" (interrupted or killed, same case, checkpoint present) or
    "run" (from the start).  Raises
    SweepError if DIR holds finished points of a different sweep.
    """
    out = Path(out)
    tasks, clashes = [], []
    for p, case in zip(sweep.points, cases):
        pdir = point_dir(out, p.index)
        status, _, summ = _point_status(pdir)
        same = _stored_case_matches(pdir, case)
        if same is None and (pdir / "point.json").exists():
            try:
                same = output.read_json(pdir / "point.json").get("parameters") == \
                    json.loads(json.dumps(p.params))
            except (OSError, ValueError):
                same = False
        if status == DONE:
            if same is False:
                clashes.append(f"{pdir}: finished with a different case than point {p.name} of "
                               f"{sweep.path.name} now describes ({p.label()})")
            tasks.append({"point": p, "dir": pdir, "action": "skip", "case_text": None})
            continue
        action = "run"
        # interrupted (checkpointed on the signal) or killed (no summary; a periodic checkpoint)
        if status in ("interrupted", "pending") and same and (pdir / "checkpoint.npz").exists():
            action = "resume"
        if threads is not None:
            case.data["backend"]["threads"] = int(threads)
        tasks.append({"point": p, "dir": pdir, "action": action, "case_text": case.to_toml()})
    if clashes:
        raise SweepError([f"{out} holds a different sweep; use another --out (nothing was changed):"]
                         + clashes[:10] + ([f"... and {len(clashes) - 10} more"] if len(clashes) > 10 else []))
    for t in tasks:
        p = t["point"]
        output.write_json(t["dir"] / "point.json", _point_json(sweep, p))
        if t["action"] == "run":
            output.atomic_write_text(t["dir"] / "case.toml", t["case_text"])
    output.write_json(out / "sweep.json", {
        "name": sweep.name, "description": sweep.description, "sweep_file": str(sweep.path),
        "base": str(sweep.base), "parameters": sweep.parameters, "fixed": sweep.fixed,
        "n_points": len(sweep.points),
        "points": [_point_json(sweep, p) for p in sweep.points],
    })
    return tasks


# ---------------------------------------------------------------- running one point
_children: set = set()
_children_lock = threading.Lock()


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):  # pragma: no cover
        return os.cpu_count() or 1


def _dask_fair_threads() -> int:
    """On a dask worker: this machine's cores shared among the worker's task slots."""
    try:
        from distributed import get_worker

        w = get_worker()
        slots = getattr(w, "nthreads", None) or getattr(getattr(w, "state", None), "nthreads", 1) or 1
    except (ImportError, ValueError):
        slots = 1
    return max(1, _cpu_count() // int(slots))


def _error_tail(text: str, n: int = 6) -> str:
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("[Taichi]")]
    return " | ".join(lines[-n:])[-1500:]


def run_point(task: dict) -> dict:
    """Run one sweep point in a fresh ``python -m ibfsi.cli run`` process and wait for it.

    ``task``: ``dir`` (the point directory), ``case_text`` (the resolved case; None to use the
    case.toml already there), ``action`` ("run" or "resume"), ``threads`` (None: a fair share of
    this machine's cores), ``index``.  Importable by dask workers; it writes only inside
    ``dir``.  Returns ``{"index", "status", "error", "rc", "summary", "wall_seconds"}``;
    never raises for a failing run.
    """
    pdir = Path(task["dir"]).resolve()
    pdir.mkdir(parents=True, exist_ok=True)
    (pdir / "failure.json").unlink(missing_ok=True)
    case_path = pdir / "case.toml"
    resume = task.get("action") == "resume"
    if task.get("case_text") is not None and not resume:
        output.atomic_write_text(case_path, task["case_text"])
    threads = task.get("threads")
    if threads is None:
        threads = _dask_fair_threads() if task.get("on_dask") else max(1, _cpu_count())
    threads = max(1, int(threads))
    cmd = [sys.executable, "-m", "ibfsi.cli", "run"]
    if resume:
        cmd += ["--resume", str(pdir)]
    else:
        (pdir / "summary.json").unlink(missing_ok=True)  # a stale non-completed summary
        cmd += [str(case_path), "--out", str(pdir), "--overwrite"]
    cmd += ["--quiet", "--threads", str(threads)]
    env = dict(os.environ)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, str(threads))
    t0 = time.perf_counter()
    rc, text = None, ""
    try:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                env=env)
        with _children_lock:
            _children.add(proc)
        try:
            text, _ = proc.communicate()
            rc = proc.returncode
        finally:
            with _children_lock:
                _children.discard(proc)
    except OSError as e:
        text = f"cannot start {cmd[0]}: {e}"
    wall = time.perf_counter() - t0
    try:
        output.atomic_write_text(pdir / "run.log", " ".join(cmd) + "\n" + (text or ""))
    except OSError:
        pass
    summ = _summary(pdir)
    if rc in (0, 2, 130) and summ is not None:
        status = summ.get("status", "unknown")
        error = "" if status == DONE else (summ.get("reason") or f"status {status}")
    else:
        status = "failed"
        why = _error_tail(text)
        if rc is not None and rc < 0:
            why = f"killed by signal {-rc}" + (f": {why}" if why else "")
        error = why or f"exit code {rc}"
        if rc is not None:
            error = f"exit code {rc}: {error}" if not error.startswith("exit code") else error
        try:
            output.write_json(pdir / "failure.json", {"status": status, "error": error, "rc": rc})
        except OSError:
            pass
    return {"index": task.get("index"), "status": status, "error": error, "rc": rc,
            "summary": summ, "wall_seconds": wall}


def _stop_children(sig=signal.SIGTERM):
    with _children_lock:
        procs = list(_children)
    for p in procs:
        try:
            p.send_signal(sig)
        except OSError:
            pass


# ---------------------------------------------------------------- results
def _cell(v):
    if isinstance(v, (list, dict, tuple)):
        return json.dumps(output._jsonable(v))
    if v is None:
        return ""
    return v


def result_row(p: Point, status: str, error: str, summ: dict | None) -> dict:
    row = {"index": p.index, "dir": f"points/{p.name}", "status": status, "error": error or ""}
    for k, v in p.params.items():
        row[k] = _cell(v)
    for k, v in (summ or {}).items():
        if k in ("status", "reason") or k in row:
            continue
        row[k] = _cell(v)
    return row


def collect_rows(out: Path, points: list[Point], live: dict[int, dict] | None = None) -> list[dict]:
    """One results row per point, from ``live`` results of this invocation or the point dirs."""
    rows = []
    for p in points:
        r = (live or {}).get(p.index)
        if r is not None:
            rows.append(result_row(p, r["status"], r["error"], r["summary"]))
        else:
            status, err, summ = _point_status(point_dir(out, p.index))
            rows.append(result_row(p, status, err, summ))
    return rows


def write_results(out: Path, rows: list[dict]) -> Path:
    path = Path(out) / "results.csv"
    output.write_csv(path, rows)
    return path


def read_results(path) -> list[dict]:
    """results.csv -> rows of str (as written); see ``ibfsi.studies.report`` for typed reading."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _points_of_dir(out: Path) -> list[Point]:
    out = Path(out)
    sj = out / "sweep.json"
    if sj.exists():
        meta = output.read_json(sj)
        return [Point(d["index"], d["parameters"]) for d in meta["points"]]
    pts = []
    for pj in sorted((out / "points").glob("*/point.json")):
        d = output.read_json(pj)
        pts.append(Point(d["index"], d["parameters"]))
    if not pts:
        raise SweepError([f"{out}: not a sweep directory (no sweep.json, no points/*/point.json)"])
    return sorted(pts, key=lambda p: p.index)


def gather(out) -> list[dict]:
    """Build DIR/results.csv from the points' summary.json files; returns the rows."""
    out = Path(out)
    rows = collect_rows(out, _points_of_dir(out))
    write_results(out, rows)
    return rows


# ---------------------------------------------------------------- backends
def _progress(i, n, task, r, quiet=False):
    if quiet:
        return
    p = task["point"]
    err = f"  ({r['error'][:200]})" if r["status"] != DONE and r["error"] else ""
    print(f"[{i}/{n}] {p.name} {r['status']:<11} {r['wall_seconds']:7.1f} s  {p.label()}{err}",
          flush=True)


def _run_local(todo, workers, on_result):
    """Run the tasks on ``workers`` threads, each waiting on its own ``ibfsi run`` process.
    Ctrl-C / SIGTERM: nothing new starts; the running points get SIGTERM (they checkpoint and
    record status interrupted) and are waited for.  Returns True if interrupted."""
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="ibfsi-sweep")
    pending = {pool.submit(run_point, t): t for t in todo}
    interrupted = False
    old = None
    if threading.current_thread() is threading.main_thread():
        def _term(signum, frame):
            raise KeyboardInterrupt
        old = signal.signal(signal.SIGTERM, _term)
    try:
        while pending:
            try:
                done, _ = wait(list(pending), timeout=0.5, return_when=FIRST_COMPLETED)
                for f in done:
                    t = pending.pop(f)
                    if not f.cancelled():
                        on_result(t, f.result())
            except KeyboardInterrupt:
                if not interrupted:
                    interrupted = True
                    print("ibfsi sweep: interrupted; stopping the running points "
                          "(they checkpoint; rerun the same command to resume)", file=sys.stderr)
                    for f in list(pending):
                        if f.cancel():
                            pending.pop(f)
                _stop_children(signal.SIGTERM)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    return interrupted


def make_cluster(spec: dict, scale: bool = True):
    """A dask_jobqueue SLURMCluster / PBSCluster from a sweep file's [cluster] table, scaled
    to ``jobs`` jobs; each job runs one dask worker that takes one sweep point at a time
    (the worker resource ``ibfsi_run=1``), with all the job's cores."""
    try:
        import dask_jobqueue
    except ImportError:
        raise SweepError(["[cluster] needs dask-jobqueue: pip install dask-jobqueue "
                          "(or pass --scheduler ADDR of a running dask scheduler)"]) from None
    kind = spec.get("kind", "slurm")
    cls = {"slurm": dask_jobqueue.SLURMCluster, "pbs": dask_jobqueue.PBSCluster}[kind]
    kw = {k: v for k, v in spec.items() if k not in ("kind", "jobs")}
    kw.setdefault("processes", 1)
    kw["worker_extra_args"] = list(kw.get("worker_extra_args", [])) + ["--resources", f"{RUN_RESOURCE}=1"]
    cluster = cls(**kw)
    if scale:
        cluster.scale(jobs=int(spec.get("jobs", 1)))
    return cluster


def _run_dask(todo, client, on_result, resources=None):
    from distributed import as_completed

    futs = {}
    for t in todo:
        payload = {k: v for k, v in t.items() if k != "point"}
        payload["dir"] = str(t["dir"])
        f = client.submit(run_point, payload, pure=False, resources=resources,
                          key=f"ibfsi-point-{t['point'].name}-{os.getpid()}-{time.time_ns()}")
        futs[f] = t
    interrupted = False
    try:
        for f in as_completed(list(futs)):
            t = futs[f]
            try:
                r = f.result()
            except Exception as e:  # the worker died, or the task could not run
                r = {"index": t["index"], "status": "failed", "error": f"{type(e).__name__}: {e}",
                     "rc": None, "summary": None, "wall_seconds": 0.0}
                try:
                    output.write_json(Path(t["dir"]) / "failure.json",
                                      {"status": "failed", "error": r["error"], "rc": None})
                except OSError:
                    pass
            else:
                # no shared file system: keep what the worker reported
                if r.get("summary") is not None and not (Path(t["dir"]) / "summary.json").exists():
                    output.write_json(Path(t["dir"]) / "summary.json", r["summary"])
            on_result(t, r)
    except KeyboardInterrupt:
        interrupted = True
        print("ibfsi sweep: interrupted; cancelling the remaining points", file=sys.stderr)
        client.cancel(list(futs))
    return interrupted


# ---------------------------------------------------------------- Slurm job arrays
def slurm_script(sweep: Sweep, out: Path, n: int, threads: int | None = None) -> str:
    out = Path(out).resolve()
    s = sweep.slurm
    cpus = threads or s.get("cpus_per_task", 1)
    array = f"0-{n - 1}" + (f"%{s['max_parallel']}" if s.get("max_parallel") else "")
    lines = ["#!/bin/bash",
             f"# ibfsi sweep {sweep.name}: {n} points from {sweep.path}",
             "# submit:   sbatch " + str(out / "sweep.slurm"),
             "# collect:  ibfsi gather " + str(out),
             f"#SBATCH --job-name={s.get('job_name', 'ibfsi-' + sweep.name)}",
             f"#SBATCH --array={array}",
             f"#SBATCH --cpus-per-task={cpus}",
             f"#SBATCH --output={out}/logs/%A_%a.out"]
    for key, opt in (("partition", "partition"), ("account", "account"), ("time", "time"), ("mem", "mem")):
        if key in s:
            lines.append(f"#SBATCH --{opt}={s[key]}")
    for extra in s.get("extra", []):
        lines.append(f"#SBATCH {extra}")
    lines += ["", "set -eu"]
    lines += list(s.get("setup", []))
    lines += [f'DIR="{out}"',
              'P="$DIR/points/$(printf %04d $SLURM_ARRAY_TASK_ID)"',
              'if grep -qs \'"status": "completed"\' "$P/summary.json"; then',
              '    echo "point $SLURM_ARRAY_TASK_ID already completed"; exit 0',
              "fi",
              'ibfsi run "$DIR/points/$(printf %04d $SLURM_ARRAY_TASK_ID)/case.toml" --out "$P" '
              "--overwrite --quiet --threads ${SLURM_CPUS_PER_TASK:-" + str(cpus) + "}",
              ""]
    return "\n".join(lines)


def emit_slurm(sweep: Sweep, out: Path, cases: list[Case], threads: int | None = None) -> Path:
    """Write DIR/points/NNNN/case.toml (+ point.json) for each point and DIR/sweep.slurm."""
    out = Path(out)
    cpus = threads or sweep.slurm.get("cpus_per_task", 1)
    for t in prepare(sweep, out, cases, threads=cpus):
        if t["action"] != "skip":
            (t["dir"] / "failure.json").unlink(missing_ok=True)  # an earlier local attempt's
    (out / "logs").mkdir(parents=True, exist_ok=True)
    path = out / "sweep.slurm"
    output.atomic_write_text(path, slurm_script(sweep, out, len(cases), threads=cpus))
    os.chmod(path, 0o755)
    return path


# ---------------------------------------------------------------- the whole sweep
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
    cores = _cpu_count()
    local = backend == "local"
    if backend not in ("local", "dask"):
        raise SweepError([f"--backend {backend!r}: expected local or dask"])
    resources, cluster, own_client = None, None, None
    threads = threads_per_run
    if local:
        n_pending_guess = len(points)
        workers = workers or max(1, min(n_pending_guess, cores // 2))
        if threads is None:
            threads = sweep.fixed.get("backend.threads") or max(1, cores // workers)
    elif threads is None and sweep.fixed.get("backend.threads"):
        threads = sweep.fixed["backend.threads"]
    if not local and client is None and not scheduler:
        if not sweep.cluster:
            raise SweepError(["--backend dask needs --scheduler ADDR (a running dask scheduler) "
                              f"or a [cluster] table in {sweep.path.name}"])
    out.mkdir(parents=True, exist_ok=True)
    tasks = prepare(sweep, out, cases, threads)
    todo = [t for t in tasks if t["action"] != "skip"]
    for t in todo:
        t["index"] = t["point"].index
        t["threads"] = threads
        if t["point"].params.get("backend.threads"):  # a swept thread count wins
            t["threads"] = t["point"].params["backend.threads"]
        t["on_dask"] = not local
    live: dict[int, dict] = {}
    n_skip = len(tasks) - len(todo)
    if not quiet:
        where = f"{workers} local workers x {threads} threads" if local else "dask"
        print(f"ibfsi sweep {sweep.name}: {len(points)} points, {n_skip} already completed, "
              f"{len(todo)} to run ({where}) -> {out}", flush=True)
    lock = threading.Lock()
    done_count = [0]

    def on_result(t, r):
        with lock:
            live[t["point"].index] = r
            done_count[0] += 1
            _progress(done_count[0], len(todo), t, r, quiet)
            write_results(out, collect_rows(out, points, live))

    interrupted = False
    if todo:
        if local:
            interrupted = _run_local(todo, workers, on_result)
        else:
            if client is None:
                from distributed import Client

                if scheduler:
                    own_client = client = Client(scheduler)
                else:
                    cluster = make_cluster(sweep.cluster)
                    own_client = client = Client(cluster)
                    resources = {RUN_RESOURCE: 1}
                    if threads is None:
                        cores_job = int(sweep.cluster["cores"]) // int(sweep.cluster.get("processes", 1))
                        for t in todo:
                            t["threads"] = t["threads"] or max(1, cores_job)
            try:
                interrupted = _run_dask(todo, client, on_result, resources)
            finally:
                if own_client is not None:
                    own_client.close()
                if cluster is not None:
                    cluster.close()
    rows = collect_rows(out, points, live)
    write_results(out, rows)
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return {"rows": rows, "counts": counts, "interrupted": interrupted, "results": live}


def dry_run_lines(sweep: Sweep) -> list[str]:
    return [f"{p.name}  {p.label()}".rstrip() for p in sweep.points]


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
    counts = res["counts"]
    print(f"results: {out / 'results.csv'}  (" +
          ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) + ")")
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
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    print(f"{Path(args.dir) / 'results.csv'}: {len(rows)} points (" +
          ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) + ")")
    return 0
