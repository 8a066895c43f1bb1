"""Every shipped case file loads, validates and runs a few steps (3D at its default grid);
the ``*_paper`` cases (resolutions for a GPU or a cluster) load and pass the time-step check."""

import json
import math
import os
from pathlib import Path

import pytest

from ibfsi.io.case import load_case
from tests.helpers import CASES, run_case

ALL = sorted(p.stem for p in CASES.glob("*.toml"))
PAPER = [n for n in ALL if n.endswith("_paper")]
RUNNABLE = [n for n in ALL if n not in PAPER]
# Summary metrics of each runnable case after 3 steps, recorded from the code at 09948d1 (before
# a restructuring of the modules): a refactor that changes behaviour changes these numbers.
# Regenerate (only for a deliberate change of physics, and say so in the commit):
#   IBFSI_UPDATE_REFERENCES=1 python -m pytest tests/cases -k few_steps
REFERENCE = Path(__file__).with_name("reference_summaries.json")
NOT_COMPARED = {"wall_seconds", "wall_seconds_per_step", "threads"}


def _metrics(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in NOT_COMPARED and isinstance(v, (int, float))
            and not isinstance(v, bool) and math.isfinite(v)}


def _tolerance(key: str, ref: float) -> float:
    """Parallel force spreading adds in a varying order, so two runs agree to round-off, not
    bitwise: allow 1e-7 relative (a displacement of 4e-10 m carries the round-off of positions
    of 4e-2 m), 1e-10 absolute for angles (deg) and excursions (% of r) that are round-off by
    symmetry, and only round-off for the discrete divergence."""
    if "divergence" in key:
        return 1e-12
    floor = 1e-10 if key.endswith(("_deg", "_pct")) else 1e-20
    return 1e-7 * abs(ref) + floor


@pytest.mark.parametrize("name", PAPER)
def test_paper_cases_validate(name):
    from ibfsi.stability import check_time_step

    case = load_case(CASES / f"{name}.toml")
    check_time_step(case)
    assert min(L / n for L, n in zip(case["grid.length"], case["grid.cells"])) < 0.02 / 16


@pytest.mark.parametrize("name", RUNNABLE)
def test_case_runs_a_few_steps(name, tmp_path):
    case = load_case(CASES / f"{name}.toml")
    dt = case["time.dt"]
    s, sim = run_case(name, tmp_path, **{"time.t_end": 3 * dt, "output.diagnostics_every": dt})
    assert s["status"] == "completed", s.get("reason")
    assert s["steps"] == 3
    assert s["max_divergence"] < 1e-9
    for f in ("case.toml", "summary.json", "diagnostics.csv", "manifest.json", "checkpoint.npz"):
        assert (Path(tmp_path) / f).exists()
    got = _metrics(s)
    if os.environ.get("IBFSI_UPDATE_REFERENCES"):
        refs = json.loads(REFERENCE.read_text()) if REFERENCE.exists() else {}
        refs[name] = got
        REFERENCE.write_text(json.dumps(refs, indent=1, sort_keys=True) + "\n")
        return
    ref = json.loads(REFERENCE.read_text())[name]
    assert set(ref) <= set(got), f"metrics no longer reported: {sorted(set(ref) - set(got))}"
    bad = {k: (got[k], ref[k]) for k in ref if abs(got[k] - ref[k]) > _tolerance(k, ref[k])}
    assert not bad, f"{name}: summary metrics changed (got, reference): {bad}"


def test_main_job_writes_mesh_series_and_rerun(tmp_path):
    s, sim = run_case("bell_turn_2d", tmp_path, **{"time.t_end": 0.002, "output.mesh_every": 0.001,
                                                    "output.rerun": True, "grid.cells": [64, 64]})
    import meshio

    assert (tmp_path / "mesh" / "body.pvd").exists()
    m = meshio.read(sorted((tmp_path / "mesh").glob("body_*.vtu"))[-1])
    assert {"J", "tension"} <= set(m.cell_data) and "velocity" in m.point_data
    assert (tmp_path / "recording.rrd").stat().st_size > 0
