"""The cases of a sweep's points: each point's resolved case (base + [fixed] + its parameters,
its time step checked) and the check of every point before anything runs."""

from __future__ import annotations

from pathlib import Path

from ..io.case import Case, CaseError, load_case
from .spec import Point, Sweep, SweepError


def _absolute_paths(case: Case) -> None:
    """Paths inside a case are relative to its file; a point's case lives elsewhere."""
    mf = case.data["body"].get("mesh_file")
    if mf and not Path(mf).is_absolute():
        case.data["body"]["mesh_file"] = str((case.base_dir / mf).resolve())


def point_case(sweep: Sweep, point: Point) -> Case:
    """The resolved case of one point (raises CaseError)."""
    from ..stability import check_time_step, estimate

    case = load_case(sweep.base, overrides=sweep.overrides(point))
    if sweep.stable_dt:
        dt_max, _ = estimate(case)
        if case.time.dt > dt_max:
            case.data["time"]["dt"] = float(f"{dt_max:.4g}") if float(f"{dt_max:.4g}") <= dt_max \
                else dt_max
    check_time_step(case)
    _absolute_paths(case)
    return case


def validate_points(sweep: Sweep) -> list[Case]:
    """Resolve and check every point's case before anything runs; SweepError lists all problems
    (a problem shared by several points is reported once, with the points it affects)."""
    cases, problems = [], {}
    for p in sweep.points:
        try:
            cases.append(point_case(sweep, p))
        except CaseError as e:
            for m in e.messages:
                problems.setdefault(m, []).append(p)
            cases.append(None)
    if problems:
        msgs = []
        for m, pts in problems.items():
            if len(pts) == 1:
                who = f"point {pts[0].name} ({pts[0].label() or 'no parameters'})"
            else:
                who = f"{len(pts)} points ({', '.join(p.name for p in pts[:6])}{', ...' if len(pts) > 6 else ''})"
            msgs.append(f"{sweep.path.name}: {who}: {m}")
        raise SweepError(msgs)
    return cases

