"""Peak memory of a run, estimated before anything is allocated.

The estimate counts the arrays the solver allocates (read off the code, not fitted),
in units of one real field of the grid, ``N = prod(cells)`` values of ``r`` bytes
(8 in f64, 4 in f32), with ``d`` the dimension:

* fluid state: ``u``, ``n_old`` (d each) and ``p`` (1): 2d + 1;
* the Navier-Stokes step: right-hand side ``s`` (d), its Fourier coefficients (d
  half-spectrum complex arrays, the same bytes as d real fields), the start-up
  midpoint velocity (d), the divergence (1), the Laplacian symbol and its inverse
  and the pressure coefficients (2 together); the ghost-padded Taichi copies of
  the velocity for the QUICK/Laplacian stencil, ``U`` and the start-up ``V`` (d each,
  on the padded grid ``prod(n_i + 4)``);
* transients of one step: the FFT library's output of the inverse transform (d) and,
  with a body, the spread force density (d) and the coupling's force field (d);
  without a body the zero force field (d);
* at output times, the turn-plane vorticity: cell-centred velocity (d) and the
  differences that form it (4 in 3D, 2 in 2D), freed after the output;
* with ``output.fields_every > 0``, at the fields' times (:mod:`ibfsi.io.fields`): the
  cell-centred velocity (d) and vorticity (1, 3 in 3D) in float64, the differences that form
  it (3, float64), and one array being written in the storage precision (3 components),
  freed after the output;
* the immersed body: per node positions, reference positions, velocity, force,
  midpoint position and velocity, interpolation scratch (7 d reals); per element
  the shape-function gradients ((d+1) d), deformation gradient and stress (2 d^2),
  fibre direction (d) and tension, J, volume (3), and on the CPU for large meshes the
  element-force slots of the gather assembly ((d+1) d reals, (d+1) int32 map entries;
  solid/fem.py); the mesh's own float64 reference arrays, whatever the working precision
  (points d, shape-function gradients d^2, volume and fibre d + 1, cells d + 1 int64);
  per transfer point position,
  force, sort keys (2 d reals + 2 int32); node and element counts from the solid's
  volume V (the shape's ``volume`` formula) and the node spacing h (default half a
  cell): ``NODES_PER_CELL V / h^d`` nodes and ``ELEMENTS_PER_CELL V / h^d`` elements;
* the process itself before the first array: Python, NumPy, SciPy, Taichi and its
  LLVM runtime (``PROCESS_BASELINE``), plus the rerun SDK when the run records
  (``RERUN_SDK``); both measured by ``benchmarks/memory.py``.

``disk_estimate(case)`` is the disk the fluid fields take (``output.fields_every``): the bytes of
one frame file (its arrays in ``output.fields_precision`` and the file's own overhead), the
number of frames (the schedule's, with the first and the last step), the grid file written once,
and ``checkpoint.npz`` (the fluid state, rewritten in place); ``ibfsi run`` prints it before the
run (:mod:`ibfsi.preflight`) and warns when it exceeds the free space of the run directory.

``check(case)`` refuses a run whose estimate exceeds the memory the machine has
available (``MemAvailable`` of /proc/meminfo) or ``backend.memory_limit_gb``, with
both numbers; ``backend.memory_limit_gb = 0`` turns the check off (a batch system
that knows better).
"""

from __future__ import annotations

import math
from pathlib import Path

GB = 1024 ** 3
# nodes / elements per (volume / h^d) of the shipped simplex generators (node spacing <= h):
# measured on the 3D bell (2.82, 14.8), the 2D bell section (2.87, 5.37) and the ball (3.06, 14.9)
NODES_PER_CELL = 3.0
ELEMENTS_PER_CELL = {2: 5.4, 3: 15.0}
PROCESS_BASELINE = 0.20 * GB   # Python + NumPy + SciPy + Taichi 1.7 (CPU): 0.199 GB measured, benchmarks/memory.py
RERUN_SDK = 0.07 * GB          # the rerun recorder's library (output.rerun): 0.268 - 0.199 GB measured


def field_counts(dim: int, has_body: bool) -> dict[str, float]:
    """Real fields of the grid (N values each) per part, as listed in the module docstring."""
    d = dim
    out = {"fluid state": 2 * d + 1,
           "step work arrays": d + d + d + 1 + 2,
           "FFT output": d,
           "force fields": 2 * d if has_body else d,
           "output vorticity": d + (4 if d == 3 else 2)}
    return out


def padded_fields(dim: int) -> int:
    return 2 * dim   # U and V on the ghost-padded grid


def solid_bytes(case, r: int) -> float:
    """Bytes of the body's arrays (0 without a body)."""
    if not case.has_body:
        return 0.0
    d = case.dim   # axisymmetric: 2, the meridian
    from .grid import default_mesh_spacing

    h = case.body.mesh_spacing or default_mesh_spacing(
        min(L / n for L, n in zip(case.grid.length, case.grid.cells)), case.body.point_density)
    n = _solid_volume(case) / h ** d
    nodes, elements = NODES_PER_CELL * n + 100, ELEMENTS_PER_CELL[d] * n + 100
    points = nodes * (2.0 if case.body.transfer == "quadrature" else 1.0)
    per_node = 7 * d * r
    per_element = ((d + 1) * d + 2 * d * d + d + 3) * r + (d + 1) * 4
    from .solid.assembly import assembly_form

    if assembly_form(case.backend.arch, elements) == "gather":
        per_element += (d + 1) * d * r + (d + 1) * 4
    per_node += d * 8                                   # the mesh's float64 points
    per_element += (d * d + d + 1) * 8 + (d + 1) * 8    # its float64 D_m^-1, volume, fibre; int64 cells
    per_point = 2 * d * r + 8
    return nodes * per_node + elements * per_element + points * per_point


def _solid_volume(case) -> float:
    """The solid's volume (area in 2D): the shape's own formula, else a bound from its extent
    (a mesh file: a tenth of the box)."""
    from .catalog import BODY_SHAPES

    b = case.body
    entry = BODY_SHAPES[b.shape]
    if case.grid.geometry == "axisymmetric":   # the meridian's area
        return entry.meridian_area(b) if entry.meridian_area is not None else 0.25 * math.prod(case.grid.length)
    if entry.volume is not None:
        return entry.volume(b) * math.prod(b.initial_stretch or [1.0])
    r = entry.extent(b) if entry.extent is not None else None
    if r is None:
        return math.prod(case.grid.length) * 0.1
    return (2 * r) ** case.dim


def structure_bytes(case) -> float:
    """A coupled structure's dense arrays: the implicit coupling's mobility, its regularised
    inverse or Cholesky factor (built in place) and, during a refresh, the previous one: 3 (m d)^2
    float64 (coupling/penalty.py) for m markers (the rod's
    tied nodes, times the markers across its width in 3D, times its arms, plus a rigid core's
    surface points;
    a held body's surface points, or its meridian's in the axisymmetric geometry), the grid's Green's tensor (d^2 fields; not in the
    axisymmetric geometry), plus a second fluid state for the force-free step."""
    s = case.data["structure"]
    if s["kind"] == "none":
        return 0.0
    g = case.data["grid"]
    d = len(g["cells"])
    h = min(L / n for L, n in zip(g["length"], g["cells"]))
    sp = s["marker_spacing"] or h          # the markers' spacing (coupling/penalty.py)
    axisymmetric = g["geometry"] == "axisymmetric"
    if s["kind"] == "held":
        a = s["radius"]
        if axisymmetric:     # the meridian's points, one per ring (structure/held.py)
            m = math.ceil(math.pi * a / sp)
        else:
            m = 2 * math.pi * a / sp if d == 2 else 4 * math.pi * a * a / sp ** 2
    else:
        el = max(s["element_length"] or h / 2, sp)   # markers on nodes about sp apart
        m = 0.0
        for seg in s["segment"]:
            n_along = max(2, math.ceil(seg["length"] / el))
            m += n_along * (1 if d == 2 else max(1, math.ceil(seg["width"] / sp)))
        m *= s.get("arms") or 1                  # each arm its own markers (structure/core.py)
        if s.get("core_shape") == "plate" and s.get("core_size") is not None:   # structure/core.py's plate_points
            l, b, _ = s["core_size"]
            m += max(2, math.ceil(l / sp - 1e-9)) * (1 if d == 2 else max(1, math.ceil(b / sp - 1e-9)))
        elif s.get("core_radius") is not None:     # a core's surface points (structure/held.py's layout)
            a = s["core_radius"]
            m += max(8, math.ceil(2 * math.pi * a / sp)) if d == 2 else max(20, math.ceil(4 * math.pi * a * a / sp ** 2))
    implicit = s["coupling"] == "implicit"
    dense = 3 * (m * d) ** 2 * 8 if implicit else 0.0
    # coupling/mobility.py (axisymmetric: column by column, no Green's tensor)
    green = d * d * math.prod(g["cells"]) * 8 if implicit and not axisymmetric else 0.0
    return dense + green + 3 * d * math.prod(g["cells"]) * 8


def estimate(case) -> dict:
    """{part: bytes} and "total" for the peak of a run of ``case``."""
    r = 4 if case.backend.precision == "f32" else 8
    cells = list(case.grid.cells)
    n = math.prod(cells)
    n_pad = math.prod(c + 4 for c in cells)
    d = len(cells)
    parts = {k: v * n * r for k, v in field_counts(d, case.has_body).items()}
    if case.grid.geometry == "axisymmetric":
        from .fluid.cylindrical import KL, KU

        nr, nz = cells
        parts["banded Stokes factors"] = 3 * (nz // 2 + 1) * ((2 * KL + KU + 1) * 3 * nr * 8 + 3 * nr * 4)
        parts["transfer doubled grid"] = 2 * d * 2 * n * r
    else:
        parts["stencil ghost copies"] = padded_fields(d) * n_pad * r   # Taichi fields of the default precision
    if case.output.fields_every:
        s = 4 if case.output.fields_precision == "f32" else 8
        nv = 3 if d == 3 else 1
        parts["fields output"] = (d + nv + 3) * n * 8 + 3 * n * s
    parts["solid"] = solid_bytes(case, r)
    parts["structure"] = structure_bytes(case)
    parts["process baseline"] = PROCESS_BASELINE + (RERUN_SDK if case.output.rerun else 0.0)
    parts["total"] = sum(parts.values())
    return parts


def disk_estimate(case) -> dict:
    """The disk of the fluid fields (module doc): ``frames``, ``per_frame``, ``fields`` (all the
    frames), ``grid`` (``fields/grid.h5``), ``checkpoint`` and ``total``, in bytes; no frames and
    no grid file when ``output.fields_every`` is 0."""
    from . import schedules as sched
    from .io.fields import Layout

    out, g = case.output, case.grid
    r = 4 if case.backend.precision == "f32" else 8
    n_cells = math.prod(g.cells)
    d = len(g.cells)
    ckpt = (2 * d + 1) * n_cells * r
    if not out.fields_every:
        return {"frames": 0, "per_frame": 0, "fields": 0, "grid": 0, "checkpoint": ckpt, "total": ckpt}
    lay = Layout(("r", "z") if g.geometry == "axisymmetric" else ("x", "y", "z")[:d], tuple(g.cells),
                 tuple(L / n for L, n in zip(g.length, g.cells)), g.geometry == "axisymmetric")
    n, dt = sched.uniform_step(case)
    frames = len(sched.due_steps(sched.interval(out.fields_every, dt), n, dt))
    per = lay.frame_bytes(4 if out.fields_precision == "f32" else 8)
    grid = lay.grid_bytes()
    return {"frames": frames, "per_frame": per, "fields": frames * per, "grid": grid,
            "checkpoint": ckpt, "total": frames * per + grid + ckpt}


def _size(b: float) -> str:
    for unit, f in (("GB", GB), ("MB", 1024 ** 2), ("kB", 1024)):
        if b >= f:
            return f"{b / f:.3g} {unit}"
    return f"{b:.0f} B"


def disk_note(case, out_dir=None) -> list[str]:
    """What ``ibfsi run`` prints before a run that writes the fluid fields: the frames, their
    size and the total (:func:`disk_estimate`), and a warning when that exceeds the free space
    where the run directory is (``out_dir``; its nearest existing parent)."""
    est = disk_estimate(case)
    if not est["frames"]:
        return []
    o = case.output
    lines = [f"ibfsi: fluid fields: {est['frames']} frames of {_size(est['per_frame'])} "
             f"({o.fields_precision}, every {o.fields_every:g} s) = {_size(est['fields'])}, "
             f"with the grid and the checkpoint {_size(est['total'])} on disk"]
    if out_dir is not None:
        import shutil

        p = Path(out_dir).resolve()
        while not p.exists() and p != p.parent:
            p = p.parent
        try:
            free = shutil.disk_usage(p).free
        except OSError:
            free = None
        if free is not None and est["total"] > free:
            lines.append(f"ibfsi: warning: [output] fields_every: the run's fields need about "
                         f"{_size(est['total'])} but {p} has {_size(free)} free; a run that fills the "
                         f"disk stops as failed (its last checkpoint intact): raise fields_every, use "
                         f"fields_precision = 'f32', or free space")
    return lines


def available_bytes() -> float | None:
    """``MemAvailable`` of /proc/meminfo (None where unknown)."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def check(case) -> None:
    """Raise CaseError when the estimated peak exceeds the available memory (see module doc)."""
    from .errors import CaseError

    limit_gb = case.backend.memory_limit_gb
    if limit_gb == 0:
        return
    limit = limit_gb * GB if limit_gb is not None else available_bytes()
    if limit is None:
        return
    est = estimate(case)
    if est["total"] > limit:
        top = sorted(((v, k) for k, v in est.items() if k != "total"), reverse=True)[:3]
        parts = ", ".join(f"{k} {v / GB:.2f} GB" for v, k in top)
        where = f"backend.memory_limit_gb = {limit_gb:g}" if limit_gb is not None else "MemAvailable"
        raise CaseError([f"{case.source}: [grid] cells: the run needs about {est['total'] / GB:.2f} GB "
                         f"({parts}) but {limit / GB:.2f} GB is available ({where}); use a coarser "
                         "grid, f32, or set backend.memory_limit_gb (0 = no check) if the batch "
                         "system grants more"])
