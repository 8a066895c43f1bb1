"""Python API for notebooks and scripts: ``ibfsi.run``, ``ibfsi.load``, ``ibfsi.sweep``.

    import ibfsi
    r = ibfsi.run("cases/ring_resonance_2d.toml", out="runs/ring", overrides={"material.shear_modulus": 25.0})
    r.summary["contraction_pct"]           # summary.json as a dict
    r.diagnostics["t"], r.diagnostics["margin_outside_pct"]   # diagnostics.csv as arrays
    r.case["grid"]["cells"]                # the resolved case
    r.mesh(-1)                             # the last solid mesh (meshio.Mesh)
    ds = r.fields()                        # the fluid fields (output.fields_every): a lazy xarray Dataset
    ds.vorticity.isel(time=-1)             # (dims time, y, x; units 1/s): read when indexed
    r.figures()                            # quick-look PNGs (drawn if missing)
    r2 = ibfsi.load("runs/ring")           # a finished run
    s = ibfsi.sweep("cases/sweeps/ring_resonance_2d.toml", out="runs/rr", workers=2)
    s.results                              # results.csv rows (dicts), s.runs() -> [Run]

Taichi is initialised by the first ``run`` (``ibfsi.backend.init``), never at import.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .io import toml as tomllib


class Run:
    """One run directory (see ``ibfsi.simulation`` for its files)."""

    def __init__(self, path):
        self.path = Path(path)
        if not (self.path / "case.toml").exists():
            raise FileNotFoundError(f"{self.path}: not a run directory (no case.toml)")

    def __repr__(self) -> str:
        return f"Run({str(self.path)!r}, status={self.summary.get('status')!r})"

    @property
    def summary(self) -> dict:
        from .io.output import read_json

        f = self.path / "summary.json"
        return read_json(f) if f.exists() else {}

    @property
    def case(self) -> dict:
        return tomllib.loads((self.path / "case.toml").read_text())

    @property
    def diagnostics(self) -> dict:
        """``diagnostics.csv`` as a mapping of column name -> NumPy array."""
        from .io.quicklook import read_diagnostics

        return read_diagnostics(self.path / "diagnostics.csv")

    def mesh_files(self) -> list[Path]:
        return sorted((self.path / "mesh").glob("*.vtu"))

    def mesh(self, i: int = -1):
        """The i-th solid mesh of the series (meshio.Mesh; positions, velocity, J, tension)."""
        import meshio

        files = self.mesh_files()
        if not files:
            raise FileNotFoundError(f"{self.path}: no mesh series (set output.mesh_every > 0)")
        return meshio.read(files[i])

    def fields(self):
        """The fluid fields (``output.fields_every``) as one xarray Dataset over ``time``: the
        velocity, the vorticity and the pressure at the cell centres, with their coordinates and
        units (:mod:`ibfsi.io.fields`).  Lazy: a frame's values are read from its file when they
        are indexed (``.values``, ``.load()``), no dask needed."""
        from .io.fields import open_fields

        return open_fields(self.path)

    def figures(self) -> list[Path]:
        figs = sorted((self.path / "figures").glob("*.png"))
        if not figs:
            from .io.quicklook import make_figures

            figs = make_figures(self.path)
        return figs


class SweepRun:
    def __init__(self, path):
        self.path = Path(path)

    @property
    def results(self) -> list[dict]:
        from .studies.report.data import read_results_csv

        return read_results_csv(self.path / "results.csv")

    def runs(self) -> list[Run]:
        return [Run(self.path / r["dir"]) for r in self.results if (self.path / str(r["dir"]) / "case.toml").exists()]


def resolve(case: str | Path | dict, out=None, overrides: dict[str, Any] | None = None,
            threads: int | None = None):
    """(the validated Case, its run directory): the one place that turns what a user gives
    (a file path or a dictionary of sections, overrides, a thread count) into a case and
    applies the defaults of a run (``runs/<case.name>``); ``ibfsi run`` uses it too.
    Raises ``ibfsi.errors.CaseError`` for an invalid case (its ``messages`` name the keys)."""
    from .io.case import load_case, loads_case

    overrides = dict(overrides or {})
    if threads is not None:   # an ordinary override, validated with the case
        overrides["backend.threads"] = threads
    if isinstance(case, dict):
        import tomli_w

        c = loads_case(tomli_w.dumps(case), source="<dict>", base_dir=Path.cwd(), overrides=overrides)
    else:
        c = load_case(case, overrides)
    return c, (Path(out) if out is not None else Path("runs") / c["case.name"])


def run(case: str | Path | dict, out=None, overrides: dict[str, Any] | None = None, *,
        threads: int | None = None, overwrite: bool = False, progress: bool = False) -> Run:
    """Run a case (a file path or a case dictionary of sections) into ``out`` and return the Run.
    Raises ``ibfsi.errors.CaseError`` for an invalid case (its ``messages`` name the keys)."""
    from .simulation import Simulation

    c, out = resolve(case, out, overrides, threads)
    Simulation(c, out, overwrite=overwrite, progress=progress).run()
    return Run(out)


def load(run_dir) -> Run:
    """A run directory as a :class:`Run`: ``load(d).summary``, ``.diagnostics``, ``.mesh(i)``,
    ``.fields()`` (the fluid fields as a lazy xarray Dataset)."""
    return Run(run_dir)


def sweep(sweep_file, out=None, *, workers: int | None = None, threads_per_run: int | None = None,
          backend: str = "local", scheduler: str | None = None, quiet: bool = True) -> SweepRun:
    from .studies.spec import load_sweep
    from .studies.sweep import run_sweep

    sw = load_sweep(sweep_file)
    out = Path(out) if out is not None else Path("runs") / sw.name
    run_sweep(sw, out, workers=workers, backend=backend, scheduler=scheduler,
              threads_per_run=threads_per_run, quiet=quiet)
    return SweepRun(out)
