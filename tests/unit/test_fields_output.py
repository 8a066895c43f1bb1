"""The fluid fields (``output.fields_every``, ibfsi/io/fields.py) read back by real readers: xarray
(the lazy ``ibfsi.load(run).fields()`` and ``xarray.open_dataset`` of one frame), meshio's XDMF
time-series reader and, where it is installed, ParaView's ``pvpython``; the values are the
model's at each frame's time (and the exact Taylor-Green flow to discretisation error); 2D, 3D
and axisymmetric grids; f32 storage halves the arrays' bytes; a run resumed from a checkpoint
continues the series without a duplicate or a lost frame; the disk estimate is the files'."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import ibfsi
from ibfsi import memory
from ibfsi import schedules as sched
from ibfsi.fluid import initial
from ibfsi.fluid.vorticity import cell_centred_velocity, cell_vorticity
from ibfsi.io import fields as F
from ibfsi.io.case import CaseError, load_case
from ibfsi.outputs import Callback, Output
from ibfsi.simulation import Simulation
from tests.helpers import CASES

xr = pytest.importorskip("xarray")
meshio = pytest.importorskip("meshio")

TG2 = {"grid.cells": [16, 16], "time.t_end": 0.05, "time.dt": 0.01, "output.rerun": False,
       "output.fields_every": 0.02}


class ModelLog(Output):
    """Copies of the model's arrays at the fields writer's times (the same schedule)."""

    name = "model_log"

    def __init__(self, schedule):
        super().__init__(schedule)
        self.frames = {}

    def write(self, sim, fields):
        m = sim.model
        self.frames[m.steps] = (m.t, m.state.u.copy(), m.state.p.copy())


def _run(case_name, out, log=False, resume=False, callbacks=(), **sets):
    case = load_case(CASES / f"{case_name}.toml", sets)
    sim = Simulation(case, out, progress=False, overwrite=not resume, resume=resume)
    logger = None
    if log:
        logger = ModelLog(sim.output("fields").schedule)
        sim.outputs.append(logger)
    sim.callbacks.extend(callbacks)
    summary = sim.run()
    return sim, summary, logger


@pytest.fixture(scope="module")
def tg2(tmp_path_factory):
    out = tmp_path_factory.mktemp("tg2") / "run"
    sim, summary, log = _run("taylor_green_2d", out, log=True, **TG2)
    assert summary["status"] == "completed"
    return sim, log


def test_xarray_gets_the_models_fields_at_each_frame(tg2):
    sim, log = tg2
    ds = ibfsi.load(sim.out).fields()
    g = sim.model.grid
    # the frames: step 0, every 0.02 s (steps 2 and 4), and the last step
    assert ds.step.values.tolist() == [0, 2, 4, 5] == sorted(log.frames)
    assert np.allclose(ds.time.values, [0.0, 0.02, 0.04, 0.05], rtol=0, atol=1e-15)
    assert ds.velocity.dims == ("time", "y", "x", "component")
    assert ds.component.values.tolist() == ["x", "y", "z"]
    assert ds.vorticity.dims == ds.pressure.dims == ("time", "y", "x")
    for name, unit in (("x", "m"), ("y", "m"), ("time", "s"), ("velocity", "m s-1"),
                       ("vorticity", "s-1"), ("pressure", "Pa")):
        assert ds[name].attrs["units"] == unit and (name in "xy" or ds[name].attrs["long_name"])
    assert np.allclose(ds.x.values, (np.arange(16) + 0.5) * g.h[0])
    for i, k in enumerate(ds.step.values):
        t, u, p = log.frames[int(k)]
        assert ds.time.values[i] == t
        U = cell_centred_velocity(u, g)
        # f64 storage: the model's values exactly, in the file's (y, x) order
        assert np.array_equal(ds.velocity.isel(time=i).sel(component="x").values, U[0].T)
        assert np.array_equal(ds.velocity.isel(time=i).sel(component="y").values, U[1].T)
        assert not ds.velocity.isel(time=i).sel(component="z").values.any()
        assert np.array_equal(ds.vorticity.isel(time=i).values, cell_vorticity(u, g).T)
        if k == 0:   # no step has solved the pressure at t = 0
            assert np.isnan(ds.pressure.isel(time=i).values).all()
        else:
            assert np.array_equal(ds.pressure.isel(time=i).values, p.T)
            assert np.abs(p).max() > 0.1


def test_the_stored_velocity_is_the_exact_taylor_green_flow(tg2):
    sim, _ = tg2
    c, g = sim.case, sim.model.grid
    ds = ibfsi.load(sim.out).fields()
    f = c.fluid
    for i in (1, 3):
        t = float(ds.time[i])
        ex = cell_centred_velocity(initial.taylor_green(g, t, f.viscosity / f.density, f.amplitude,
                                                        f.wavenumber, f.background_velocity), g)
        got = ds.velocity.isel(time=i).values[..., :2]
        ref = np.stack([ex[0].T, ex[1].T], axis=-1)
        err = np.linalg.norm(got - ref) / np.linalg.norm(ref - np.array(f.background_velocity))
        assert err < 2e-2, err   # 16 x 16 cells, second order


def test_the_dataset_is_lazy(tg2, tmp_path):
    """A frame's values are read when indexed: a frame file removed after opening fails only
    when that frame is read."""
    sim, _ = tg2
    run = tmp_path / "copy"
    shutil.copytree(sim.out, run)
    ds = ibfsi.load(run).fields()
    assert isinstance(ds.velocity.variable._data, xr.core.indexing.LazilyIndexedArray)
    (run / "fields" / F.frame_name(2)).unlink()
    last = ds.pressure.isel(time=-1).values          # frame 5: still there
    assert last.shape == (16, 16) and np.isfinite(last).all()
    # slices and steps are the numpy array's
    full = np.stack([ds.vorticity.isel(time=i).values for i in (0, 2, 3)])
    assert np.array_equal(ds.vorticity.isel(time=[0, 2, 3]).values[:, ::-1, 3:9:2],
                          full[:, ::-1, 3:9:2])
    with pytest.raises((OSError, FileNotFoundError)):
        ds.velocity.isel(time=1).values


def test_xarray_opens_a_frame_file_by_itself(tg2):
    sim, _ = tg2
    ds = ibfsi.load(sim.out).fields()
    one = xr.open_dataset(sim.out / "fields" / F.frame_name(4))
    assert one.attrs["Conventions"] == "CF-1.8" and one.step.values.tolist() == [4]
    assert one.velocity.attrs["units"] == "m s-1"
    for v in ("velocity", "vorticity", "pressure"):
        assert np.array_equal(one[v].values[0], ds[v].sel(time=0.04).values)
    one.close()


def test_meshio_reads_the_xdmf_series(tg2):
    sim, _ = tg2
    ds = ibfsi.load(sim.out).fields()
    with meshio.xdmf.TimeSeriesReader(sim.out / "fields" / F.INDEX) as r:
        points, cells = r.read_points_cells()
        assert r.num_steps == 4
        assert [c.type for c in cells] == ["quad"] and len(cells[0].data) == 256
        # the cells' centres, in the order of the frames' values: x fastest, then y
        centre = points[cells[0].data].mean(axis=1)
        X, Y = np.meshgrid(ds.x.values, ds.y.values)
        assert np.allclose(centre[:, 0], X.ravel()) and np.allclose(centre[:, 1], Y.ravel())
        for k in range(r.num_steps):
            t, _, cell_data = r.read_data(k)
            assert t == float(ds.time[k])
            vel = np.asarray(cell_data["velocity"][0]).reshape(-1, 3)
            assert np.array_equal(vel, ds.velocity.isel(time=k).values.reshape(-1, 3))
            p = np.asarray(cell_data["pressure"][0]).ravel()
            assert np.array_equal(p, ds.pressure.isel(time=k).values.ravel(), equal_nan=True)


def test_the_disk_estimate_is_the_files(tg2, capsys):
    sim, _ = tg2
    est = memory.disk_estimate(sim.case)
    files = sorted((sim.out / "fields").glob("fields_*.nc"))
    assert est["frames"] == len(files) == 4
    for f in files:
        assert est["per_frame"] == pytest.approx(f.stat().st_size, rel=0.03)
    assert est["grid"] == pytest.approx((sim.out / "fields" / F.GRID_FILE).stat().st_size, rel=0.01)
    assert est["total"] == est["fields"] + est["grid"] + est["checkpoint"]
    # printed before the run, and the memory estimate counts the fields' arrays
    case = load_case(CASES / "taylor_green_2d.toml", TG2)
    Simulation(case, sim.out.parent / "printed", progress=False)._release(remove=True)
    assert "ibfsi: fluid fields: 4 frames of 30" in capsys.readouterr().err
    assert memory.estimate(case)["fields output"] > 0
    assert "fields output" not in memory.estimate(load_case(CASES / "taylor_green_2d.toml"))


def test_frame_count_is_the_schedules():
    for every, dt, n in ((0.02, 0.01, 5), (0.015, 0.01, 10), (0.3, 0.1, 7), (0.005, 0.01, 4)):
        s = sched.interval(every, dt)
        direct = sorted({0, n} | {k for k in range(1, n + 1) if s.due(k, k * dt)})
        assert sched.due_steps(s, n, dt) == direct


def test_f32_storage_halves_the_bytes(tg2, tmp_path):
    sim64, _ = tg2
    sim32, s, _ = _run("taylor_green_2d", tmp_path / "f32", **TG2, **{"output.fields_precision": "f32"})
    a, b = ibfsi.load(sim64.out).fields(), ibfsi.load(sim32.out).fields()
    assert b.velocity.dtype == np.float32 and a.velocity.dtype == np.float64
    assert np.array_equal(b.velocity.values, a.velocity.values.astype(np.float32))
    import h5py

    def data_bytes(path):
        with h5py.File(path, "r") as f:
            return sum(f[v].id.get_storage_size() for v in ("velocity", "vorticity", "pressure"))

    f64 = sim64.out / "fields" / F.frame_name(4)
    f32 = sim32.out / "fields" / F.frame_name(4)
    assert 2 * data_bytes(f32) == data_bytes(f64) == (3 + 1 + 1) * 256 * 8
    # the files: the arrays' half, less a few hundred bytes of HDF5 alignment
    assert f64.stat().st_size - f32.stat().st_size == pytest.approx(data_bytes(f64) // 2, rel=0.1)
    est = memory.disk_estimate(sim32.case)
    assert est["per_frame"] == pytest.approx(f32.stat().st_size, rel=0.03)


class StopAfterOutputs(Callback):
    """Stops the run after the outputs of the step that reaches ``t_stop`` (a kill after a frame
    past the last checkpoint)."""

    name = "stop_after"
    after_outputs = True

    def __init__(self, t_stop):
        self.t_stop = t_stop

    def __call__(self, sim):
        return ("interrupted", "test stop") if sim.model.t >= self.t_stop - 1e-12 else None


def test_a_resumed_run_continues_the_series_without_duplicates(tmp_path):
    sets = {**TG2, "time.t_end": 0.08, "output.fields_every": 0.01, "output.checkpoint_every": 0.04}
    ref, _, _ = _run("taylor_green_2d", tmp_path / "ref", **sets)
    out = tmp_path / "resumed"
    sim, s, _ = _run("taylor_green_2d", out, callbacks=[StopAfterOutputs(0.06)], **sets)
    assert s["status"] == "interrupted" and sim.last_checkpoint[0] == 4
    written = sorted(int(p.name[7:15]) for p in (out / "fields").glob("fields_*.nc"))
    assert written == [0, 1, 2, 3, 4, 5, 6]            # frames 5, 6 are past the checkpoint
    sim2, s2, _ = _run("taylor_green_2d", out, resume=True, **sets)
    assert s2["status"] == "completed"
    a, b = ibfsi.load(ref.out).fields(), ibfsi.load(out).fields()
    assert b.step.values.tolist() == list(range(9)) == a.step.values.tolist()
    assert len(list((out / "fields").glob("*.nc"))) == 9 and not list((out / "fields").glob(".*"))
    for v in ("velocity", "vorticity", "pressure"):
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True)   # the same run, bitwise
    with meshio.xdmf.TimeSeriesReader(out / "fields" / F.INDEX) as r:
        r.read_points_cells()
        assert [r.read_data(k)[0] for k in range(r.num_steps)] == a.time.values.tolist()


def test_a_new_run_removes_an_earlier_runs_frames(tmp_path):
    from ibfsi.grid import Grid

    g = Grid((4, 6), (1.0, 2.0))
    s = F.FieldSeries(tmp_path / "fields", g)
    for k in (0, 3, 7):
        s.write(0.1 * k, k, np.ones((2, 4, 6)), np.ones((4, 6)), np.ones((4, 6)))
    (tmp_path / "fields" / ".fields_00000009.nc.abc.tmp").write_bytes(b"half")   # a write cut short
    kept = F.FieldSeries(tmp_path / "fields", g, keep_through=3)
    assert kept.entries == [(0, 0.0), (3, 0.30000000000000004)]
    assert sorted(p.name for p in (tmp_path / "fields").iterdir()) == [
        F.INDEX, F.frame_name(0), F.frame_name(3), F.GRID_FILE]
    F.FieldSeries(tmp_path / "fields", g)
    assert sorted(p.name for p in (tmp_path / "fields").iterdir()) == [F.INDEX, F.GRID_FILE]
    assert F.read_index(tmp_path / "fields") == []


def test_a_3d_run_writes_and_loads_the_vorticity_vector(tmp_path):
    sim, s, log = _run("taylor_green_3d", tmp_path / "tg3", log=True, **{
        "grid.cells": [8, 8, 8], "time.t_end": 0.06, "time.dt": 0.02, "output.rerun": False,
        "output.fields_every": 0.04})
    ds = ibfsi.load(sim.out).fields()
    assert ds.velocity.dims == ("time", "z", "y", "x", "component")
    assert ds.vorticity.dims == ("time", "z", "y", "x", "vorticity_component")
    assert ds.z.attrs["units"] == "m" and ds.step.values.tolist() == [0, 2, 3]
    g = sim.model.grid
    t, u, p = log.frames[3]
    om = cell_vorticity(u, g)
    for c, name in enumerate("xyz"):
        assert np.array_equal(ds.vorticity.isel(time=-1).sel(vorticity_component=name).values, om[c].T)
        assert np.array_equal(ds.velocity.isel(time=-1).sel(component=name).values,
                              cell_centred_velocity(u, g)[c].T)
    assert np.array_equal(ds.pressure.isel(time=-1).values, p.T)
    with meshio.xdmf.TimeSeriesReader(sim.out / "fields" / F.INDEX) as r:
        points, cells = r.read_points_cells()
        assert cells[0].type == "hexahedron" and len(cells[0].data) == 512
        centre = points[cells[0].data].mean(axis=1)
        Z, Y, X = np.meshgrid(ds.z.values, ds.y.values, ds.x.values, indexing="ij")
        assert np.allclose(centre, np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1))
        _, _, cd = r.read_data(2)
        assert np.array_equal(np.asarray(cd["vorticity"][0]).reshape(-1, 3),
                              ds.vorticity.isel(time=-1).values.reshape(-1, 3))


def test_an_axisymmetric_run_writes_and_loads_r_z_and_omega_theta(tmp_path):
    sim, s, log = _run("bell_swim_axisymmetric", tmp_path / "axi", log=True, **{
        "grid.cells": [16, 32], "time.t_end": 0.002, "output.rerun": False, "output.mesh_every": 0.0,
        "output.fields_every": 0.001})
    assert s["status"] == "completed"
    ds = ibfsi.load(sim.out).fields()
    assert ds.attrs["geometry"] == "axisymmetric"
    assert ds.velocity.dims == ("time", "z", "r", "component")
    assert ds.component.values.tolist() == ["r", "z", "theta"]
    assert ds.vorticity.dims == ("time", "z", "r") and "omega_theta" in ds.vorticity.attrs["long_name"]
    assert ds.r.attrs["units"] == "m" and ds.r.values[0] == pytest.approx(0.5 * 0.04 / 16)
    g = sim.model.grid
    t, u, p = log.frames[4]
    U = cell_centred_velocity(u, g)
    last = ds.isel(time=-1)
    assert np.array_equal(last.velocity.sel(component="r").values, U[0].T)
    assert np.array_equal(last.velocity.sel(component="z").values, U[1].T)
    assert not last.velocity.sel(component="theta").values.any()   # swirl-free
    assert np.array_equal(last.vorticity.values, cell_vorticity(u, g).T)
    assert np.abs(last.vorticity.values).max() > 0                  # the bell has moved the fluid
    assert np.array_equal(last.pressure.values, p.T)
    with meshio.xdmf.TimeSeriesReader(sim.out / "fields" / F.INDEX) as r:
        points, cells = r.read_points_cells()
        centre = points[cells[0].data].mean(axis=1)                  # x = r, y = z
        Zc, Rc = np.meshgrid(ds.z.values, ds.r.values, indexing="ij")
        assert np.allclose(centre[:, :2], np.stack([Rc.ravel(), Zc.ravel()], axis=1))


def test_invalid_keys_are_named():
    for sets, words in (({"output.fields_every": -0.1}, "[output] fields_every: must be >= 0"),
                        ({"output.fields_every": "often"}, "[output] fields_every: expected a number"),
                        ({"output.fields_precision": "f16"}, "[output] fields_precision: 'f16' is not allowed"),
                        ({"output.field_every": 0.1}, "did you mean 'fields_every'")):
        with pytest.raises(CaseError) as e:
            load_case(CASES / "taylor_green_2d.toml", sets)
        assert words in str(e.value)


PVPYTHON = shutil.which("pvpython")
PV_SCRIPT = """
import json, sys
from paraview.simple import OpenDataFile
from paraview import servermanager as sm
r = OpenDataFile(sys.argv[1])
times = list(r.TimestepValues)
r.UpdatePipeline(times[-1])
d = sm.Fetch(r)
cd = d.GetCellData()
print(json.dumps({"times": times, "cells": d.GetNumberOfCells(),
                  "velocity": list(cd.GetArray("velocity").GetTuple(17)),
                  "pressure": cd.GetArray("pressure").GetTuple(17)[0],
                  "vorticity": cd.GetArray("vorticity").GetTuple(17)[0]}))
"""


@pytest.mark.skipif(PVPYTHON is None, reason="ParaView's pvpython is not installed")
def test_paraview_opens_the_series(tg2, tmp_path):
    sim, _ = tg2
    ds = ibfsi.load(sim.out).fields()
    script = tmp_path / "pv.py"
    script.write_text(PV_SCRIPT)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    res = subprocess.run([PVPYTHON, str(script), str(sim.out / "fields" / F.INDEX)], capture_output=True,
                         text=True, timeout=300, env=env)
    assert res.returncode == 0, res.stderr[-2000:]
    got = json.loads(res.stdout.strip().splitlines()[-1])
    assert got["times"] == ds.time.values.tolist() and got["cells"] == 256
    last = ds.isel(time=-1)
    flat = lambda a: a.values.reshape(256, *a.shape[2:])   # noqa: E731  (cells x fastest)
    assert got["velocity"] == flat(last.velocity)[17].tolist()
    assert got["pressure"] == flat(last.pressure)[17] and got["vorticity"] == flat(last.vorticity)[17]
    print(f"pvpython ({sys.platform}): {got}")
