"""Sweep files, the sweep runner (local / dask / Slurm array), resume, failures and gather.

Every point is a tiny Taylor-Green run (16x16 cells, a few steps) so the whole file stays
well under a minute; each point is its own ``ibfsi run`` process.
"""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ibfsi import cli
from ibfsi.io.case import load_case
from ibfsi.studies import backends, point_cases, runner
from ibfsi.studies import results as rt
from ibfsi.studies import spec as sp
from ibfsi.studies import sweep as sw

ROOT = Path(__file__).resolve().parents[2]
TG = ROOT / "cases" / "taylor_green_2d.toml"
TINY = {"grid.cells": [16, 16], "time.t_end": 0.05}


def write_sweep(tmp: Path, body: str, name="s.toml", fixed=None) -> Path:
    """A sweep file in ``tmp`` whose base is the shipped Taylor-Green case (relative path)."""
    base = os.path.relpath(TG, tmp)
    fixed = dict(TINY if fixed is None else fixed)
    fx = "\n".join(f'"{k}" = {json.dumps(v)}' for k, v in fixed.items())
    path = tmp / name
    path.write_text(f'base = "{base}"\n{body}\n[fixed]\n{fx}\n')
    return path


def results(out: Path) -> list[dict]:
    with open(out / "results.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def mtimes(out: Path) -> dict:
    return {p.parent.name: p.stat().st_mtime_ns for p in (out / "points").glob("*/summary.json")}


# ------------------------------------------------------------------ expansion
def test_log_range_negative_step_inclusive():
    v = sp.log_range(0.0, -2.0, -0.2)
    assert len(v) == 11
    assert v[0] == 1.0 and v[-1] == 0.01 and v[5] == 0.1
    assert all(a > b for a, b in zip(v, v[1:]))
    assert v[1] == pytest.approx(10 ** -0.2, rel=1e-12)


def test_log_range_positive_and_partial_span():
    assert sp.log_range(0, 2, 1) == [1.0, 10.0, 100.0]
    v = sp.log_range(0.0, 1.0, 0.3)  # 1, 10^0.3, 10^0.6, 10^0.9: the end is not on the grid
    assert len(v) == 4 and v[-1] == pytest.approx(10 ** 0.9)
    assert sp.lin_range(1.0, 0.0, -0.25) == [1.0, 0.75, 0.5, 0.25, 0.0]
    assert sp.log_range(-1, -1, 0.5) == [0.1]


@pytest.mark.parametrize("spec, msg", [
    ({"log10_from": 0, "log10_to": -2, "log10_step": 0.2}, "never gets from"),
    ({"log10_from": 0, "log10_to": -2, "log10_step": 0}, "must not be 0"),
    ({"log10_from": 0, "log10_to": -2}, "missing 'log10_step'"),
    ({"log10_from": 0, "log10_to": -2, "log10_stp": -1}, "did you mean 'log10_step'"),
    ({"log10_from": "a", "log10_to": -2, "log10_step": -1}, "finite number"),
    ([], "empty"),
    (3.0, "a single value belongs in [fixed]"),
])
def test_bad_ranges(spec, msg):
    with pytest.raises(sp.SweepError) as e:
        sp.expand_values("activation.passage_time", spec)
    assert msg in str(e.value)


def test_product_in_file_order(tmp_path):
    f = write_sweep(tmp_path, '[parameters]\n"fluid.viscosity" = [0.01, 0.02]\n'
                    '"fluid.amplitude" = { log10_from = 0.0, log10_to = -1.0, log10_step = -0.5 }\n'
                    '[parameters.time]\ndt = [0.01, 0.005]\n')
    s = sp.load_sweep(f)
    assert list(s.parameters) == ["fluid.viscosity", "fluid.amplitude", "time.dt"]
    pts = s.points
    assert len(pts) == 12 and [p.index for p in pts] == list(range(12))
    assert pts[0].params == {"fluid.viscosity": 0.01, "fluid.amplitude": 1.0, "time.dt": 0.01}
    assert pts[1].params["time.dt"] == 0.005  # the last key varies fastest
    assert pts[2].params["fluid.amplitude"] == pytest.approx(10 ** -0.5)
    assert pts[-1].params == {"fluid.viscosity": 0.02, "fluid.amplitude": 0.1, "time.dt": 0.005}
    assert s.base == TG.resolve() and s.name == "s"
    cases = point_cases.validate_points(s)
    assert cases[7]["fluid.viscosity"] == 0.02 and cases[7]["grid.cells"] == [16, 16]
    assert cases[7]["case.name"] == "s-0007"


def test_groups_vary_keys_together(tmp_path):
    f = write_sweep(tmp_path, '[parameters]\n"fluid.viscosity" = [0.01, 0.02]\n'
                    'timing = [{ "time.dt" = 0.01, "time.t_end" = 0.05 }, { "time.dt" = 0.005, "time.t_end" = 0.02 }]',
                    fixed={"grid.cells": [16, 16]})
    pts = sp.load_sweep(f).points
    assert len(pts) == 4
    assert pts[1].params == {"fluid.viscosity": 0.01, "time.dt": 0.005, "time.t_end": 0.02}
    bad = write_sweep(tmp_path, '[parameters]\ng = [{ "time.dt" = 0.01 }, { "time.t_end" = 0.05 }]', name="b.toml")
    with pytest.raises(sp.SweepError, match="must set the same keys"):
        sp.load_sweep(bad)


def test_stable_dt_lowers_unstable_steps(tmp_path):
    body = '[parameters]\n"fluid.amplitude" = [1.0, 50.0]'
    with pytest.raises(sp.SweepError, match="stability estimate"):
        point_cases.validate_points(sp.load_sweep(write_sweep(tmp_path, body)))
    f = write_sweep(tmp_path, body, name="st.toml")
    f.write_text("stable_dt = true\n" + f.read_text())
    cases = point_cases.validate_points(sp.load_sweep(f))
    assert cases[0]["time.dt"] == 0.01  # already stable: untouched
    assert 0.003 < cases[1]["time.dt"] < 0.0039  # 0.5 h / (50 + |U0|) with h = 2 pi / 16


def _count_points_from_toml(parameters: dict) -> int:
    """The number of points a [parameters] table describes, computed from the TOML alone
    (not with the sweep module): the product over parameters of a list's length or of a
    range's count floor((to - from) / step) + 1; a sub-table ``[parameters.<section>]``
    holds one parameter per key."""
    import math

    count = 1
    for key, v in parameters.items():
        if isinstance(v, list):
            count *= len(v)
        elif isinstance(v, dict) and {"log10_from", "log10_to", "log10_step"} <= set(v):
            count *= int(math.floor((v["log10_to"] - v["log10_from"]) / v["log10_step"] + 1e-9)) + 1
        elif isinstance(v, dict) and {"from", "to", "step"} <= set(v):
            count *= int(math.floor((v["to"] - v["from"]) / v["step"] + 1e-9)) + 1
        elif isinstance(v, dict):
            count *= _count_points_from_toml(v)
        else:
            raise AssertionError(f"{key}: not a list or range: {v!r}")
    return count


def test_shipped_sweeps_parse():
    """Every shipped sweep file loads (known top-level keys, its base exists) and its number
    of points equals the product of its parameter list lengths computed independently from
    the TOML; for the sweeps whose size the study design fixes, also that number (written
    here by hand: e.g. multi_cycle_2d/3d = 3 passage times; turning = 3 moduli x 11
    passage times)."""
    d = ROOT / "cases" / "sweeps"
    n = {"wave_speed_table_2d": 3, "wave_speed_table_3d": 3, "turning_2d": 33,
         "turning_2d_reduced": 6, "turning_3d": 33, "multi_cycle_2d": 3, "multi_cycle_3d": 3}
    seen = set()
    for f in sorted(d.glob("*.toml")):
        doc = sp.tomllib.loads(f.read_text())
        assert set(doc) <= set(sp.TOP_LEVEL_KEYS), f
        expected = _count_points_from_toml(doc.get("parameters", {}))
        points = sp.load_sweep(f).points
        assert len(points) == expected, (f.name, len(points), expected)
        assert [p.index for p in points] == list(range(expected)), f.name
        if f.stem in n:
            assert expected == n[f.stem], (f.name, expected)
            seen.add(f.stem)
    assert seen == set(n), f"shipped sweeps missing: {set(n) - seen}"
    t = sp.tomllib.loads((d / "turning_2d.toml").read_text())
    taus = sp.expand_values("activation.passage_time", t["parameters"]["activation.passage_time"])
    assert taus[0] == 1.0 and taus[-1] == 0.01


@pytest.mark.parametrize("body, msg", [
    ('bse = "x"\n[parameters]\n"fluid.viscosity" = [0.01]', "unknown top-level key 'bse' (did you mean 'base'?)"),
    ('[parameters]\n"fluid.viscosty" = [0.01]', "did you mean 'fluid.viscosity'"),
    ('[parameters]\n"fluids.viscosity" = [0.01]', "unknown section [fluids]"),
    ('[parameters]\n"viscosity" = [0.01]', "expected a dotted case key"),
    ('[parameters]\n"grid.cells" = [[8, 8]]', 'both in [parameters] and in [fixed]'),
    ('[cluster]\nkind = "lsf"\ncores = 2\nmemory = "1GB"', "'lsf' is not one of"),
    ('[slurm]\npartitionn = "x"', "did you mean 'partition'"),
])
def test_sweep_file_errors(tmp_path, body, msg):
    f = write_sweep(tmp_path, body)
    with pytest.raises(sp.SweepError) as e:
        sp.load_sweep(f)
    assert msg in str(e.value)


def test_bad_point_values_rejected_before_running(tmp_path, capsys):
    f = write_sweep(tmp_path, '[parameters]\n"fluid.viscosity" = [0.01, -1.0]\n"fluid.amplitude" = [1.0, 50.0]')
    out = tmp_path / "out"
    rc = cli.main(["sweep", str(f), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 3
    # one problem shared by several points is reported once
    assert "2 points (0002, 0003)" in err and "[fluid] viscosity: must be >= 0" in err
    assert "point 0001 (fluid.viscosity=0.01  fluid.amplitude=50)" in err
    assert "exceeds the stability estimate" in err  # the time-step check runs before anything
    assert not out.exists()  # nothing was run or written


def test_missing_base(tmp_path):
    (tmp_path / "s.toml").write_text('base = "nope.toml"\n[parameters]\n"fluid.viscosity" = [1.0]\n')
    with pytest.raises(sp.SweepError, match="does not exist"):
        sp.load_sweep(tmp_path / "s.toml")


def test_dry_run(tmp_path, capsys):
    f = write_sweep(tmp_path, '[parameters]\n"fluid.viscosity" = [0.01, 0.02]\n'
                    '"fluid.amplitude" = { log10_from = 0.0, log10_to = -1.0, log10_step = -1.0 }')
    rc = cli.main(["sweep", str(f), "--dry-run", "--out", str(tmp_path / "o")])
    lines = capsys.readouterr().out.splitlines()
    assert rc == 0
    assert lines == ["0000  fluid.viscosity=0.01  fluid.amplitude=1",
                     "0001  fluid.viscosity=0.01  fluid.amplitude=0.1",
                     "0002  fluid.viscosity=0.02  fluid.amplitude=1",
                     "0003  fluid.viscosity=0.02  fluid.amplitude=0.1"]
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------ local runs
LOCAL_BODY = '[parameters]\n"fluid.amplitude" = [1.0, 0.5, 0.25]'


@pytest.fixture(scope="module")
def local_sweep_pristine(tmp_path_factory):
    """One local 3-point sweep, run once per module and never modified: tests get copies."""
    tmp = tmp_path_factory.mktemp("local")
    f = write_sweep(tmp, LOCAL_BODY)
    out = tmp / "out"
    rc = cli.main(["sweep", str(f), "--out", str(out), "--workers", "2"])
    return out, rc


@pytest.fixture
def local_sweep(local_sweep_pristine, tmp_path):
    """A fresh copy of the finished local sweep (its sweep file and output directory) in this
    test's own tmp_path, so a test that deletes or reruns points cannot affect another and
    the tests pass in any order."""
    import shutil

    pristine, rc = local_sweep_pristine
    tmp = tmp_path / "local"
    tmp.mkdir()
    f = write_sweep(tmp, LOCAL_BODY)
    out = tmp / "out"
    shutil.copytree(pristine, out)
    return f, out, rc


def test_local_sweep_results(local_sweep):
    f, out, rc = local_sweep
    assert rc == 0
    rows = results(out)
    assert [r["index"] for r in rows] == ["0", "1", "2"]
    assert [r["dir"] for r in rows] == ["points/0000", "points/0001", "points/0002"]
    assert {r["status"] for r in rows} == {"completed"} and all(r["error"] == "" for r in rows)
    assert [float(r["fluid.amplitude"]) for r in rows] == [1.0, 0.5, 0.25]
    head = list(rows[0])
    assert head[:5] == ["index", "dir", "status", "error", "fluid.amplitude"]
    for key in ("l2_error_u", "max_divergence", "wall_seconds", "steps"):
        assert key in head
    assert all(float(r["l2_error_u"]) < 1e-2 for r in rows)
    assert json.loads(rows[0]["cells"]) == [16, 16]  # lists are stored as JSON
    # kinetic energy scales with amplitude^2 (plus the background flow): distinct points ran
    ke = [float(r["kinetic_energy_final"]) for r in rows]
    assert ke[0] > ke[1] > ke[2]
    for i in range(3):
        pdir = out / "points" / f"{i:04d}"
        pj = json.loads((pdir / "point.json").read_text())
        assert pj["index"] == i and pj["parameters"] == {"fluid.amplitude": [1.0, 0.5, 0.25][i]}
        assert (pdir / "diagnostics.csv").exists() and (pdir / "run.log").exists()
        case = load_case(pdir / "case.toml")
        assert case["fluid.amplitude"] == [1.0, 0.5, 0.25][i] and case["grid.cells"] == [16, 16]
        assert case["backend.threads"] >= 1
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["n_points"] == 3 and meta["points"][2]["parameters"] == {"fluid.amplitude": 0.25}
    assert not list(out.rglob("*.tmp"))


def test_resume_skips_finished(local_sweep, capsys):
    f, out, _ = local_sweep
    before = mtimes(out)
    assert len(before) == 3
    rc = cli.main(["sweep", str(f), "--out", str(out), "--workers", "2"])
    assert rc == 0
    assert "3 already completed, 0 to run" in capsys.readouterr().out
    assert mtimes(out) == before
    assert len(results(out)) == 3


def test_killed_point_rerun_on_resume(local_sweep):
    f, out, _ = local_sweep
    # a worker killed mid-run leaves its case and partial outputs but no summary.json;
    # point 1 had no checkpoint yet (rerun from the start), point 2 had one (resumed from it)
    (out / "points" / "0001" / "summary.json").unlink()
    (out / "points" / "0001" / "checkpoint.npz").unlink()
    (out / "points" / "0002" / "summary.json").unlink()
    before = mtimes(out)
    rows = rt.gather(out)
    assert [r["status"] for r in rows] == ["completed", "pending", "pending"]
    assert "no summary.json" in rows[1]["error"]
    res = sw.run_sweep(f, out, workers=2, quiet=True)
    assert res["counts"] == {"completed": 3} and sorted(res["results"]) == [1, 2]
    after = mtimes(out)
    assert after["0000"] == before["0000"] and {"0001", "0002"} <= set(after)
    assert "--overwrite" in (out / "points" / "0001" / "run.log").read_text().splitlines()[0]
    assert "--resume" in (out / "points" / "0002" / "run.log").read_text().splitlines()[0]
    rows = results(out)
    assert [r["status"] for r in rows] == ["completed"] * 3
    assert float(rows[2]["l2_error_u"]) < 1e-2 and rows[2]["steps"] == "5"


def test_changed_sweep_refuses_to_overwrite(local_sweep, tmp_path, capsys):
    f, out, _ = local_sweep
    g = write_sweep(f.parent, '[parameters]\n"fluid.amplitude" = [1.0, 0.5, 0.25]', name="changed.toml",
                    fixed={**TINY, "fluid.viscosity": 0.05})
    g.write_text(g.read_text().replace('base', 'name = "s"\nbase', 1))
    before = mtimes(out)
    rc = cli.main(["sweep", str(g), "--out", str(out)])
    assert rc == 3
    assert "holds a different sweep" in capsys.readouterr().err
    assert mtimes(out) == before


def test_failed_point_recorded_others_complete(tmp_path):
    f = write_sweep(tmp_path, '[parameters]\n"time.dt" = [0.05, 0.5]',
                    fixed={"grid.cells": [16, 16], "time.t_end": 0.5, "time.allow_unstable_dt": True})
    out = tmp_path / "out"
    res = sw.run_sweep(f, out, workers=2, quiet=True)
    rows = results(out)
    assert [r["status"] for r in rows] == ["completed", "diverged"]
    assert rows[0]["error"] == "" and "CFL" in rows[1]["error"]
    assert res["counts"] == {"completed": 1, "diverged": 1}
    # rerunning retries the diverged point only (it diverges again) and keeps the finished one
    before = mtimes(out)
    res = sw.run_sweep(f, out, workers=2, quiet=True)
    assert list(res["results"]) == [1]
    assert mtimes(out)["0000"] == before["0000"]
    assert cli.main(["sweep", str(f), "--out", str(out)]) == 1  # not all points completed


def test_run_point_failure_without_summary(tmp_path):
    """A run that dies before writing a summary (here: an unreadable case) is 'failed' with its error."""
    pdir = tmp_path / "points" / "0000"
    r = runner.run_point({"dir": str(pdir), "case_text": "[grid]\ncells = [16, 16]\n", "action": "run",
                      "threads": 1, "index": 0})
    assert r["status"] == "failed" and r["rc"] == 3
    assert "required" in r["error"]
    fail = json.loads((pdir / "failure.json").read_text())
    assert fail["status"] == "failed" and fail["rc"] == 3
    row = rt.collect_rows(tmp_path, [sp.Point(0, {"fluid.viscosity": 1.0})])[0]
    assert row["status"] == "failed" and "required" in row["error"]


# ------------------------------------------------------------------ dask
def test_dask_backend_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    f = write_sweep(tmp_path, '[parameters]\n"fluid.amplitude" = [1.0, 0.5]')
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=":0") as cluster:
        rc = cli.main(["sweep", str(f), "--out", str(out), "--backend", "dask",
                       "--scheduler", cluster.scheduler_address])
    assert rc == 0
    rows = results(out)
    assert [r["status"] for r in rows] == ["completed", "completed"]
    assert [float(r["fluid.amplitude"]) for r in rows] == [1.0, 0.5]
    assert all(float(r["l2_error_u"]) < 1e-2 for r in rows)
    assert (out / "points" / "0001" / "summary.json").exists()


def test_dask_needs_a_scheduler(tmp_path, capsys):
    f = write_sweep(tmp_path, '[parameters]\n"fluid.amplitude" = [1.0]')
    assert cli.main(["sweep", str(f), "--out", str(tmp_path / "o"), "--backend", "dask"]) == 3
    assert "--scheduler" in capsys.readouterr().err


def test_jobqueue_cluster_from_sweep_file(tmp_path):
    pytest.importorskip("dask_jobqueue")
    f = write_sweep(tmp_path, '[parameters]\n"fluid.amplitude" = [1.0]\n[cluster]\nkind = "slurm"\n'
                    'cores = 8\nmemory = "16GB"\nwalltime = "01:30:00"\njobs = 3\nqueue = "short"')
    s = sp.load_sweep(f)
    cluster = backends.make_cluster(s.cluster, scale=False)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "#SBATCH" in script and "-t 01:30:00" in script and "-p short" in script
    assert "--nthreads 8" in script and "--resources ibfsi_run=1" in script


# ------------------------------------------------------------------ Slurm
def test_slurm_emit_and_gather(tmp_path, capsys):
    f = write_sweep(tmp_path, '[parameters]\n"fluid.amplitude" = [1.0, 0.5, 0.25]\n'
                    '[slurm]\npartition = "short"\ntime = "00:10:00"\ncpus_per_task = 2\n'
                    'setup = ["echo setting up"]')
    out = tmp_path / "arr"
    rc = cli.main(["sweep", str(f), "--out", str(out), "--emit", "slurm"])
    assert rc == 0 and "sbatch" in capsys.readouterr().out
    script = (out / "sweep.slurm").read_text()
    assert script.startswith("#!/bin/bash")
    assert "#SBATCH --array=0-2\n" in script
    assert "#SBATCH --partition=short" in script and "#SBATCH --time=00:10:00" in script
    assert "#SBATCH --cpus-per-task=2" in script and "echo setting up" in script
    assert 'ibfsi run "$DIR/points/$(printf %04d $SLURM_ARRAY_TASK_ID)/case.toml" --out "$P"' in script
    assert f'DIR="{out.resolve()}"' in script
    for i, a in enumerate([1.0, 0.5, 0.25]):
        case = load_case(out / "points" / f"{i:04d}" / "case.toml")
        assert case["fluid.amplitude"] == a and case["grid.cells"] == [16, 16]
        assert json.loads((out / "points" / f"{i:04d}" / "point.json").read_text())["index"] == i
    assert not (out / "results.csv").exists()
    # nothing ran yet: gather reports every point as pending
    assert cli.main(["gather", str(out)]) == 0
    assert [r["status"] for r in results(out)] == ["pending"] * 3
    # run array task 1 the way Slurm would, then gather
    env = dict(os.environ, SLURM_ARRAY_TASK_ID="1", SLURM_CPUS_PER_TASK="1",
               PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))
    p = subprocess.run(["bash", str(out / "sweep.slurm")], env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert cli.main(["gather", str(out)]) == 0
    rows = results(out)
    assert [r["status"] for r in rows] == ["pending", "completed", "pending"]
    assert float(rows[1]["fluid.amplitude"]) == 0.5 and float(rows[1]["l2_error_u"]) < 1e-2
    # a resubmitted task of a finished point does nothing
    m = mtimes(out)
    p = subprocess.run(["bash", str(out / "sweep.slurm")], env=env, capture_output=True, text=True)
    assert p.returncode == 0 and "already completed" in p.stdout and mtimes(out) == m


def test_gather_not_a_sweep_dir(tmp_path, capsys):
    assert cli.main(["gather", str(tmp_path)]) == 3
    assert "not a sweep directory" in capsys.readouterr().err


# ------------------------------------------------------------------ authenticated dask
def _write_pems(sec, d: Path) -> dict:
    """The temporary credentials' PEM contents as files (what a user passes as tls_* keys)."""
    d.mkdir()
    files = {"tls_ca_file": sec.tls_ca_file, "tls_cert": sec.tls_client_cert, "tls_key": sec.tls_client_key}
    out = {}
    for k, pem in files.items():
        (d / k).write_text(pem)
        out[k] = str(d / k)
    return out


def test_secured_cluster_refuses_a_client_without_credentials_and_runs_a_sweep_with_them(tmp_path):
    """A LocalCluster with TLS and temporary credentials: a client without them (plain tcp to its
    port, or tls with another user's own CA and certificate) cannot connect; the sweep given the
    credentials as [cluster] tls_ca_file / tls_cert / tls_key and --scheduler tls://... completes."""
    distributed = pytest.importorskip("distributed")
    pytest.importorskip("cryptography")
    from distributed.security import Security

    sec = Security.temporary()
    pems = _write_pems(sec, tmp_path / "pki")
    tls = "".join(f'{k} = "{v}"\n' for k, v in pems.items())
    f = write_sweep(tmp_path, '[parameters]\n"fluid.amplitude" = [1.0]\n[cluster]\n' + tls)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, security=sec,
                                  protocol="tls://", dashboard_address=":0") as cluster:
        addr = cluster.scheduler_address
        assert addr.startswith("tls://")
        for bad, creds in ((addr.replace("tls://", "tcp://"), Security()), (addr, Security.temporary())):
            with pytest.raises((OSError, TimeoutError)):
                distributed.Client(bad, timeout="3s", security=creds)
        rc = cli.main(["sweep", str(f), "--out", str(tmp_path / "out"), "--backend", "dask",
                       "--scheduler", addr])
    assert rc == 0
    assert [r["status"] for r in results(tmp_path / "out")] == ["completed"]


def test_tls_keys_are_checked(tmp_path, capsys):
    f = write_sweep(tmp_path, '[parameters]\n"fluid.amplitude" = [1.0]\n[cluster]\ntls_ca_file = "nope.pem"\n')
    with pytest.raises(sp.SweepError) as e:
        sp.load_sweep(f)
    msg = "\n".join(e.value.messages)
    assert "give all three or none" in msg and "not a readable file" in msg
    g = write_sweep(tmp_path, '[parameters]\n"fluid.amplitude" = [1.0]\n')
    assert cli.main(["sweep", str(g), "--out", str(tmp_path / "o"), "--backend", "dask",
                     "--scheduler", "tls://127.0.0.1:1"]) == 3
    assert "needs the sweep file's [cluster] tls_ca_file" in capsys.readouterr().err


def test_jobqueue_cluster_gets_temporary_credentials_by_default(tmp_path):
    pytest.importorskip("dask_jobqueue")
    pytest.importorskip("cryptography")
    base = '[parameters]\n"fluid.amplitude" = [1.0]\n[cluster]\nkind = "slurm"\ncores = 2\nmemory = "2GB"\n'
    sec = backends.security_of(sp.load_sweep(write_sweep(tmp_path, base)).cluster)
    assert sec is not None and sec.require_encryption and "BEGIN CERTIFICATE" in sec.tls_ca_file
    cluster = backends.make_cluster(sp.load_sweep(write_sweep(tmp_path, base)).cluster, scale=False,
                                    security=sec)
    try:
        assert cluster.scheduler_address.startswith("tls://")
    finally:
        cluster.close()
    off = sp.load_sweep(write_sweep(tmp_path, base + "tls = false\n"))
    assert backends.security_of(off.cluster) is None
