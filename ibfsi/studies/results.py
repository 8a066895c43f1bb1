"""The results table: DIR/results.csv, one row per point (index, dir, status, error,
the point's parameters, then its summary metrics), written, read back and gathered."""

from __future__ import annotations

import json
from pathlib import Path

from ..io import output
from .rundir import point_dir, point_status, points_of_dir
from .spec import Point

def csv_cell(v):
    """A value as a results.csv cell: lists and tables as JSON, None as empty."""
    if isinstance(v, (list, dict, tuple)):
        return json.dumps(output.jsonable(v))
    if v is None:
        return ""
    return v


def result_row(p: Point, status: str, error: str, summ: dict | None) -> dict:
    row = {"index": p.index, "dir": f"points/{p.name}", "status": status, "error": error or ""}
    for k, v in p.params.items():
        row[k] = csv_cell(v)
    for k, v in (summ or {}).items():
        if k in ("status", "reason") or k in row:
            continue
        row[k] = csv_cell(v)
    return row


def collect_rows(out: Path, points: list[Point], live: dict[int, dict] | None = None) -> list[dict]:
    """One results row per point, from ``live`` results of this invocation or the point dirs."""
    rows = []
    for p in points:
        r = (live or {}).get(p.index)
        if r is not None:
            rows.append(result_row(p, r["status"], r["error"], r["summary"]))
        else:
            status, err, summ = point_status(point_dir(out, p.index))
            rows.append(result_row(p, status, err, summ))
    return rows


def write_results(out: Path, rows: list[dict]) -> Path:
    path = Path(out) / "results.csv"
    output.write_csv(path, rows)
    return path


def status_counts(rows: list[dict]) -> dict[str, int]:
    """How many rows have each status."""
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return counts


def gather(out) -> list[dict]:
    """Build DIR/results.csv from the points' summary.json files; returns the rows."""
    out = Path(out)
    rows = collect_rows(out, points_of_dir(out))
    write_results(out, rows)
    return rows
