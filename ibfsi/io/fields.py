"""The fluid fields of a run: velocity, vorticity and pressure at the cell centres, on the
schedule ``output.fields_every`` (seconds; 0 = off), stored as ``output.fields_precision``
(``f64``, or ``f32``: half the bytes).

Files, under ``fields/`` of the run directory::

    fields_00000000.nc   one frame: a CF-style NetCDF4 (HDF5) file, named by its step
    fields_00000040.nc   ...
    grid.h5              the cells once: their corner points and connectivity (the XDMF topology)
    fields.xmf           the XDMF 3 index: a temporal collection of the frames, for ParaView and
                         VisIt (File > Open fields.xmf) and meshio (``meshio.xdmf.TimeSeriesReader``)

and in Python ``ibfsi.load(run).fields()`` is the whole series as one lazy xarray Dataset
(:func:`open_fields`; a frame's values are read when they are indexed, no dask needed);
``xarray.open_dataset`` opens any one frame, ``xarray.open_mfdataset("fields/fields_*.nc")`` all
of them where dask is installed.

Why one NetCDF4 file per frame plus an XDMF index, and not one NetCDF file appended frame by
frame: every file of a run directory is written atomically (:mod:`ibfsi.io.output`), and a
frame file is too (written under a temporary name, fsync'ed, renamed), so a run killed at any
instant, SIGKILL included, leaves whole frames only, and the index (rewritten atomically after
each frame) names only frames that exist.  An HDF5 file that is open for appending when the
process dies can be left unreadable, every frame in it lost; and a resumed run, which goes back
to its checkpoint, drops the frames written after the checkpoint by deleting files (the frames
it then writes again have the same names: no frame is duplicated or lost), where one appended
file would have to be shrunk in place.  NetCDF4 files are HDF5 files: the XDMF index points into
them (``fields_00000040.nc:/velocity``), so the heavy data is stored once, and netCDF-C tools
(``ncdump``) and xarray read each frame as NetCDF.  The XDMF grid is an unstructured one, cell
corners and hexahedra (quadrilaterals in 2D and on the meridional plane), in ``grid.h5``
once: explicit points leave no reader to guess the axis order of a structured XDMF mesh (VisIt
and ParaView have differed there), and meshio's XDMF reader takes only explicit topologies.

A frame holds, CF-style (dims slowest first, as CF orders them: ``time, z, y, x``):

* coordinates ``time`` (s; length 1 in a frame), ``step``, the cell centres ``x``, ``y``
  (``z`` in 3D) in m, or ``r`` (from the axis) and ``z`` on the axisymmetric grid, and
  ``component`` (the velocity's: ``x y z``, or ``r z theta``);
* ``velocity`` (time, [z,] y, x, component), m/s: the face velocities (the MAC grid,
  :mod:`ibfsi.grid`) averaged to the cell centres; three components always, the out-of-plane
  one 0 in 2D and on the meridional plane (the flow is swirl-free), because ParaView's
  stream tracer takes three-component vectors only (it refuses two);
* ``vorticity``, 1/s: 2D the scalar ``omega_z = dv/dx - du/dy``; 3D the vector (a ``component``
  axis x y z); axisymmetric the azimuthal ``omega_theta = du_r/dz - du_z/dr``
  (:func:`ibfsi.fluid.vorticity.cell_vorticity`);
* ``pressure``, Pa: the pressure solved with the step that ends at the frame's time (the
  projection's, time-centred at t - dt/2, mean zero in a periodic box); at t = 0 no step has
  solved it yet and it is NaN.

Each variable has ``units`` and ``long_name``; the file has ``Conventions = "CF-1.8"``.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import output

DIR = "fields"
INDEX = "fields.xmf"
GRID_FILE = "grid.h5"
FRAME_RE = re.compile(r"^fields_(\d+)\.nc$")
PRECISIONS = {"f64": np.float64, "f32": np.float32}
# bytes of one frame file beyond its arrays and coordinates (HDF5 superblock, object headers,
# the dimension scales, attributes), measured with h5netcdf 1.9 / h5py 3.16, whatever the grid
# size: 2D and axisymmetric 18.0-20.6 kB, 3D 26.3-26.6 kB; of grid.h5: 6144 B
FRAME_OVERHEAD = {2: 20_600, 3: 26_600}
GRID_OVERHEAD = 6_144


def frame_name(step: int) -> str:
    return f"fields_{step:08d}.nc"


# ----------------------------------------------------------------------------- the layout


@dataclass(frozen=True)
class Layout:
    """How a grid's fields are laid out in a frame: ``axes`` in the model's order (x y [z], or
    r z), ``dims`` the file's spatial dims (slowest first: the axes reversed), the cell-centre
    coordinates, and the vorticity's shape."""

    axes: tuple[str, ...]
    cells: tuple[int, ...]
    h: tuple[float, ...]
    axisymmetric: bool

    @property
    def dims(self) -> tuple[str, ...]:
        return self.axes[::-1]

    @property
    def file_shape(self) -> tuple[int, ...]:
        return self.cells[::-1]

    @property
    def n_cells(self) -> int:
        return math.prod(self.cells)

    @property
    def components(self) -> tuple[str, ...]:
        """The velocity's components: always three, the out-of-plane one 0 in 2D (z) and on the
        meridional plane (theta: the flow is swirl-free), which ParaView's stream tracers need."""
        if self.axisymmetric:
            return ("r", "z", "theta")
        return ("x", "y", "z")

    @property
    def vorticity_components(self) -> int:
        """0: a scalar (2D, axisymmetric); 3: the 3D vector."""
        return 3 if len(self.cells) == 3 else 0

    def centres(self, a: int) -> np.ndarray:
        return (np.arange(self.cells[a]) + 0.5) * self.h[a]

    def data_bytes(self, itemsize: int) -> int:
        """Bytes of one frame's arrays: velocity (3), vorticity (1, or 3 in 3D), pressure (1)."""
        return (3 + max(1, self.vorticity_components) + 1) * self.n_cells * itemsize

    def frame_bytes(self, itemsize: int) -> int:
        """One frame file: its arrays, the coordinates and the file's own overhead."""
        return self.data_bytes(itemsize) + 8 * (sum(self.cells) + 2) + FRAME_OVERHEAD[len(self.cells)]

    def grid_bytes(self) -> int:
        """``grid.h5``: corner points (3 float64 each) and connectivity (2^d int32 or int64 per cell)."""
        nodes = math.prod(n + 1 for n in self.cells)
        idx = 4 if nodes < 2 ** 31 else 8
        return 3 * 8 * nodes + 2 ** len(self.cells) * idx * self.n_cells + GRID_OVERHEAD


def layout(grid) -> Layout:
    axi = bool(getattr(grid, "axisymmetric", False))
    axes = ("r", "z") if axi else ("x", "y", "z")[: grid.dim]
    return Layout(axes, tuple(grid.cells), tuple(grid.h), axi)


def _file_order(a: np.ndarray) -> np.ndarray:
    """A model-order cell array (N1, ..., Nd) in the file's order (Nd, ..., N1)."""
    return np.asarray(a).T


def _vector(U: np.ndarray, dtype, n: int = 3) -> np.ndarray:
    """(c, N1, ..., Nd) -> (Nd, ..., N1, n) in ``dtype``, one component at a time; the
    components past c (the out-of-plane velocity of a 2D or axisymmetric grid) are 0."""
    out = np.zeros(U.shape[1:][::-1] + (n,), dtype=dtype)
    for c in range(U.shape[0]):
        out[..., c] = U[c].T
    return out


# ----------------------------------------------------------------------------- the files


_VELOCITY_DOC = "fluid velocity at the cell centre (the face velocities averaged)"
_VORTICITY_DOC = {2: "vorticity omega_z = dv/dx - du/dy at the cell centre",
                  3: "vorticity (omega_x, omega_y, omega_z) at the cell centre",
                  "axi": "azimuthal vorticity omega_theta = du_r/dz - du_z/dr at the cell centre"}
_PRESSURE_NOTE = ("solved with the step that ends at this time (time-centred at t - dt/2); "
                  "NaN at t = 0, before the first step solves it")
_AXIS_DOC = {"x": "x, cell centre", "y": "y, cell centre", "z": "z, cell centre",
             "r": "distance from the axis r, cell centre"}


def write_frame(path: Path, lay: Layout, t: float, step: int, velocity: np.ndarray,
                vorticity: np.ndarray, pressure: np.ndarray | None, dtype, attrs: dict) -> None:
    """One frame at ``path``, atomically: ``velocity`` (d, N...) and ``vorticity`` ((3,) N...) at
    the cell centres and ``pressure`` (N...; None: NaN) in the model's axis order."""
    import h5netcdf
    import h5py

    with output.atomic_path(path) as tmp:
        with h5netcdf.File(tmp, "w") as f:
            f.attrs.update({"Conventions": "CF-1.8", "title": "ibfsi fluid fields",
                            "geometry": "axisymmetric" if lay.axisymmetric else "cartesian",
                            "step": int(step), "t": float(t), **attrs})
            f.dimensions = {"time": 1, **dict(zip(lay.dims, lay.file_shape)), "component": 3}
            if lay.vorticity_components:
                f.dimensions["vorticity_component"] = lay.vorticity_components
            v = f.create_variable("time", ("time",), "f8", data=np.array([t], dtype=np.float64))
            v.attrs.update(units="s", long_name="time since the start of the run", standard_name="time",
                           axis="T")
            v = f.create_variable("step", ("time",), "i8", data=np.array([step], dtype=np.int64))
            v.attrs.update(long_name="time step number", units="1")
            for a, name in enumerate(lay.axes):
                v = f.create_variable(name, (name,), "f8", data=lay.centres(a))
                v.attrs.update(units="m", long_name=_AXIS_DOC[name], spacing=lay.h[a])
                if not lay.axisymmetric:
                    v.attrs["axis"] = name.upper()
            v = f.create_variable("component", ("component",), h5py.string_dtype(), data=np.array(lay.components, dtype=object))
            v.attrs["long_name"] = "velocity component"
            v = f.create_variable("velocity", ("time", *lay.dims, "component"), dtype,
                                  data=_vector(velocity, dtype)[None])
            v.attrs.update(units="m s-1", long_name=_VELOCITY_DOC, coordinates="step")
            if lay.vorticity_components:
                v = f.create_variable("vorticity_component", ("vorticity_component",), h5py.string_dtype(),
                                      data=np.array(["x", "y", "z"], dtype=object))
                v.attrs["long_name"] = "vorticity component"
                v = f.create_variable("vorticity", ("time", *lay.dims, "vorticity_component"), dtype,
                                      data=_vector(vorticity, dtype)[None])
                doc = _VORTICITY_DOC[3]
            else:
                v = f.create_variable("vorticity", ("time", *lay.dims), dtype,
                                      data=_file_order(vorticity).astype(dtype)[None])
                doc = _VORTICITY_DOC["axi" if lay.axisymmetric else 2]
            v.attrs.update(units="s-1", long_name=doc, coordinates="step")
            p = (np.full(lay.file_shape, np.nan, dtype=dtype) if pressure is None
                 else _file_order(pressure).astype(dtype))
            v = f.create_variable("pressure", ("time", *lay.dims), dtype, data=p[None])
            v.attrs.update(units="Pa", long_name="pressure at the cell centre", comment=_PRESSURE_NOTE,
                           coordinates="step")


def write_grid(path: Path, lay: Layout) -> None:
    """``grid.h5``: the cells' corner points (x, y, z; 2D and the meridional plane at z = 0) and
    their connectivity (VTK order), both in the frames' cell order, one layer at a time."""
    import h5py

    shape = lay.file_shape                      # (Nd, ..., N1)
    nodes = tuple(n + 1 for n in shape)
    n_nodes = math.prod(nodes)
    itype = np.int32 if n_nodes < 2 ** 31 else np.int64
    corners = [np.arange(n + 1) * h for n, h in zip(lay.cells, lay.h)]   # model order
    d = len(lay.cells)
    with output.atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            pts = f.create_dataset("points", (n_nodes, 3), dtype=np.float64)
            cells = f.create_dataset("cells", (lay.n_cells, 2 ** d), dtype=itype)
            if d == 2:
                ny, nx = shape
                j, i = np.meshgrid(np.arange(ny + 1), np.arange(nx + 1), indexing="ij")
                pts[:, 0] = corners[0][i.ravel()]
                pts[:, 1] = corners[1][j.ravel()]
                pts[:, 2] = 0.0
                j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
                n0 = (j * (nx + 1) + i).ravel().astype(itype)
                cells[...] = np.stack([n0, n0 + 1, n0 + nx + 2, n0 + nx + 1], axis=1)
            else:
                nz, ny, nx = shape
                layer_nodes = (ny + 1) * (nx + 1)
                j, i = np.meshgrid(np.arange(ny + 1), np.arange(nx + 1), indexing="ij")
                xy = np.stack([corners[0][i.ravel()], corners[1][j.ravel()]], axis=1)
                j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
                q = (j * (nx + 1) + i).ravel().astype(itype)
                quad = np.stack([q, q + 1, q + nx + 2, q + nx + 1], axis=1)
                for k in range(nz + 1):
                    sl = slice(k * layer_nodes, (k + 1) * layer_nodes)
                    pts[sl, :2] = xy
                    pts[sl, 2] = corners[2][k]
                    if k < nz:
                        base = itype(k * layer_nodes)
                        cells[k * nx * ny:(k + 1) * nx * ny] = np.concatenate(
                            [quad + base, quad + base + itype(layer_nodes)], axis=1)
            f.attrs["cell_type"] = "quadrilateral" if d == 2 else "hexahedron"


def _item(dims, path: str, dtype) -> str:
    dt = np.dtype(dtype)
    kind = "Int" if dt.kind in "iu" else "Float"
    return (f'<DataItem Dimensions="{" ".join(str(n) for n in dims)}" NumberType="{kind}" '
            f'Precision="{dt.itemsize}" Format="HDF">{path}</DataItem>')


def index_xml(lay: Layout, entries: list[tuple[int, float]], dtype) -> str:
    """The XDMF 3 index of the frames ``entries`` = [(step, t), ...]: a temporal collection of
    uniform grids, each the cells of ``grid.h5`` with the frame's cell-centred attributes."""
    d = len(lay.cells)
    n_nodes = math.prod(n + 1 for n in lay.cells)
    itype = np.int32 if n_nodes < 2 ** 31 else np.int64
    topo = "Quadrilateral" if d == 2 else "Hexahedron"
    shape = (1, *lay.file_shape)
    vort = ((*shape, 3), "Vector") if lay.vorticity_components else (shape, "Scalar")
    grids = []
    for step, t in entries:
        f = frame_name(step)
        grids.append(
            f'      <Grid Name="step_{step:08d}" GridType="Uniform">\n'
            f'        <Time Value="{float(t)!r}"/>\n'
            f'        <Topology TopologyType="{topo}" NumberOfElements="{lay.n_cells}">\n'
            f'          {_item((lay.n_cells, 2 ** d), f"{GRID_FILE}:/cells", itype)}\n'
            f'        </Topology>\n'
            f'        <Geometry GeometryType="XYZ">\n'
            f'          {_item((n_nodes, 3), f"{GRID_FILE}:/points", np.float64)}\n'
            f'        </Geometry>\n'
            f'        <Attribute Name="velocity" AttributeType="Vector" Center="Cell">\n'
            f'          {_item((*shape, 3), f"{f}:/velocity", dtype)}\n'
            f'        </Attribute>\n'
            f'        <Attribute Name="vorticity" AttributeType="{vort[1]}" Center="Cell">\n'
            f'          {_item(vort[0], f"{f}:/vorticity", dtype)}\n'
            f'        </Attribute>\n'
            f'        <Attribute Name="pressure" AttributeType="Scalar" Center="Cell">\n'
            f'          {_item(shape, f"{f}:/pressure", dtype)}\n'
            f'        </Attribute>\n'
            f'      </Grid>\n')
    return ('<?xml version="1.0"?>\n<Xdmf Version="3.0">\n  <Domain>\n'
            '    <Grid Name="fields" GridType="Collection" CollectionType="Temporal">\n'
            + "".join(grids) + "    </Grid>\n  </Domain>\n</Xdmf>\n")


def read_index(directory: Path) -> list[tuple[int, float]]:
    """[(step, t), ...] of the frames named by ``fields.xmf`` (empty if there is none)."""
    path = Path(directory) / INDEX
    if not path.exists():
        return []
    out = []
    for g in ET.parse(path).getroot().iter("Grid"):
        if g.get("GridType") == "Uniform":
            out.append((int(g.get("Name").split("_")[1]), float(g.find("Time").get("Value"))))
    return out


# ----------------------------------------------------------------------------- the series


class FieldSeries:
    """The frames of one run directory's ``fields/``.  ``keep_through``: None for a new run
    (whatever an earlier run left there is removed), else the step of the checkpoint a resumed
    run starts from: its frames up to that step are kept, later ones (written after the
    checkpoint by the run that stopped) removed, to be written again as the run reaches them."""

    def __init__(self, directory: Path, grid, precision: str = "f64", keep_through: int | None = None,
                 attrs: dict | None = None):
        self.dir = Path(directory)
        self.layout = layout(grid)
        self.dtype = PRECISIONS[precision]
        self.attrs = dict(attrs or {})
        self.dir.mkdir(parents=True, exist_ok=True)
        for tmp in self.dir.glob(".*.tmp"):   # a write cut short (the run was killed in it)
            tmp.unlink(missing_ok=True)
        frames = {int(m.group(1)): p for p in self.dir.iterdir() if (m := FRAME_RE.match(p.name))}
        keep = {} if keep_through is None else {k: p for k, p in frames.items() if k <= keep_through}
        known = dict(read_index(self.dir))
        self.entries: list[tuple[int, float]] = []
        for k in sorted(keep):
            t = known.get(k)
            if t is None:   # written, but the run stopped before the index named it
                t = _frame_time(keep[k])
            if t is not None:
                self.entries.append((k, t))
        kept = {k for k, _ in self.entries}
        self._write_index()           # the index first: it never names a file that is gone
        for k, p in frames.items():
            if k not in kept:
                p.unlink(missing_ok=True)
        if keep_through is None or not (self.dir / GRID_FILE).exists():
            write_grid(self.dir / GRID_FILE, self.layout)

    def _write_index(self):
        output.atomic_write_text(self.dir / INDEX, index_xml(self.layout, self.entries, self.dtype))

    def write(self, t: float, step: int, velocity, vorticity, pressure) -> None:
        write_frame(self.dir / frame_name(step), self.layout, t, step, velocity, vorticity, pressure,
                    self.dtype, self.attrs)
        self.entries = [e for e in self.entries if e[0] != step] + [(step, t)]
        self.entries.sort()
        self._write_index()


def _frame_time(path: Path) -> float | None:
    import h5py

    try:
        with h5py.File(path, "r") as f:
            return float(f["time"][0])
    except (OSError, KeyError):
        return None


# ----------------------------------------------------------------------------- reading


class _FrameStack:
    """One variable of every frame as one array (time first), read lazily: indexing it opens
    only the frames it selects and reads only the selected part of each (h5py hyperslabs;
    a list of positions along a spatial axis is read as its span, then picked)."""

    def __init__(self, files: list[Path], name: str, shape: tuple[int, ...], dtype):
        self.files, self.name = files, name
        self.shape = (len(files), *shape)
        self.dtype = np.dtype(dtype)

    def __getitem__(self, key):
        from xarray.core import indexing

        return indexing.explicit_indexing_adapter(key, self.shape, indexing.IndexingSupport.OUTER,
                                                  self._read)

    def _read(self, key: tuple):
        """Outer (orthogonal) indexing: each entry of ``key`` an int, a slice or a 1-D array."""
        import h5py

        t, rest = key[0], list(key[1:])
        scalar_t = isinstance(t, (int, np.integer))
        which = [int(t)] if scalar_t else np.arange(len(self.files))[t].tolist()
        # h5py takes ints and slices; an array is read as the slice that spans it, then picked
        read, pick = [], []
        for k in rest:
            if isinstance(k, (int, np.integer, slice)):
                read.append(k)
                if not isinstance(k, (int, np.integer)):
                    pick.append(slice(None))
            else:
                k = np.asarray(k, dtype=np.int64)
                lo = int(k.min()) if k.size else 0
                read.append(slice(lo, int(k.max()) + 1 if k.size else 0))
                pick.append(k - lo)
        parts = []
        for i in which:
            with h5py.File(self.files[i], "r") as f:
                a = np.asarray(f[self.name][(0, *read)])
            for ax, k in enumerate(pick):
                if not isinstance(k, slice):
                    a = np.take(a, k, axis=ax)
            parts.append(a)
        if scalar_t:
            return parts[0]
        if not parts:
            probe = np.zeros(self.shape[1:], dtype=self.dtype)[tuple(rest)]
            return np.empty((0, *probe.shape), dtype=self.dtype)
        return np.stack(parts)


def open_fields(run_dir):
    """The fields of a run directory as one xarray Dataset over time, lazily (module doc):
    ``ds.velocity.sel(component="x").isel(time=-1)`` reads one component of the last frame."""
    import h5netcdf
    import xarray as xr
    from xarray.backends import BackendArray
    from xarray.core import indexing

    directory = Path(run_dir) / DIR
    entries = read_index(directory)
    if not entries:
        raise FileNotFoundError(f"{run_dir}: no fluid fields (set output.fields_every > 0)")
    files = [directory / frame_name(k) for k, _ in entries]

    class _Lazy(_FrameStack, BackendArray):
        pass

    coords, data_vars = {}, {}
    with h5netcdf.File(files[0], "r") as f:
        attrs = {k: _plain(v) for k, v in f.attrs.items() if k not in ("step", "t")}
        for name, var in f.variables.items():
            va = {k: _plain(v) for k, v in var.attrs.items() if k != "coordinates"}
            if var.dimensions and var.dimensions[0] == "time":
                if name in ("time", "step"):
                    continue
                arr = _Lazy(files, name, var.shape[1:], var.dtype)
                data_vars[name] = xr.Variable(var.dimensions, indexing.LazilyIndexedArray(arr), va)
            else:
                vals = var[...]
                if vals.dtype == object:
                    vals = np.array([_plain(s) for s in vals])
                coords[name] = xr.Variable(var.dimensions, vals, va)
        time_attrs = {k: _plain(v) for k, v in f.variables["time"].attrs.items()}
    coords["time"] = xr.Variable(("time",), np.array([t for _, t in entries]), time_attrs)
    coords["step"] = xr.Variable(("time",), np.array([k for k, _ in entries], dtype=np.int64),
                                 {"long_name": "time step number", "units": "1"})
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def _plain(v):
    """An HDF5 attribute as a plain Python value (numpy scalars and bytes become numbers, str)."""
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v
