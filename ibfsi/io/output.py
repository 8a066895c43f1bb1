"""Run-directory writers.  Every file is written atomically: to a temporary name
in the same directory, flushed and fsync'ed, then ``os.replace``d, so a killed run
never leaves a half-written summary, table or checkpoint behind.  The file gets the
mode an ordinary ``open()`` would give it (0666 less the umask), not the 0600 of
the temporary file, so colleagues sharing a project directory can read results."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import socket
import subprocess
import tempfile
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

import numpy as np


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


@contextmanager
def atomic_path(path: Path):
    """A temporary path in ``path``'s directory for a library that writes a file itself (h5py,
    h5netcdf); on a clean exit it is fsync'ed, given the ordinary mode and renamed to ``path``,
    on an error removed: ``path`` is the old file or the new one, never half of each."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path: Path, data: bytes) -> None:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def jsonable(v):
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist())
    if isinstance(v, (np.floating, float)):
        v = float(v)
        return v if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def write_json(path: Path, obj) -> None:
    atomic_write_text(path, json.dumps(jsonable(obj), indent=2, sort_keys=False) + "\n")


def read_json(path: Path):
    with open(path) as fh:
        return json.load(fh)


def write_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        atomic_write_text(path, "")
        return
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: _fmt(r.get(k, "")) for k in cols})
    atomic_write_text(path, buf.getvalue())


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return v


def write_npz(path: Path, arrays: dict) -> None:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())


def git_revision() -> str | None:
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() or None if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def now_iso() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def host() -> str:
    return socket.gethostname()


class MeshSeries:
    """Solid mesh time series: one VTU per output time plus a ParaView ``.pvd`` index."""

    def __init__(self, directory: Path, name: str = "body"):
        self.dir = Path(directory)
        self.name = name
        self.entries: list[tuple[float, str]] = []
        pvd = self.dir / f"{name}.pvd"
        if pvd.exists():  # resume: keep what was written
            import re
            for m in re.finditer(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd.read_text()):
                self.entries.append((float(m.group(1)), m.group(2)))

    def write(self, t: float, mesh) -> None:
        import meshio

        self.dir.mkdir(parents=True, exist_ok=True)
        fname = f"{self.name}_{len(self.entries):05d}.vtu"
        tmp = self.dir / f".{fname}.tmp.vtu"
        meshio.write(tmp, mesh, file_format="vtu")
        os.replace(tmp, self.dir / fname)
        self.entries = [e for e in self.entries if e[0] < t - 1e-15] + [(t, fname)]
        items = "\n".join(f'    <DataSet timestep="{tt!r}" group="" part="0" file="{f}"/>'
                          for tt, f in self.entries)
        atomic_write_text(self.dir / f"{self.name}.pvd",
                          '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                          f"  <Collection>\n{items}\n  </Collection>\n</VTKFile>\n")
