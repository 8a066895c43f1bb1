"""The rerun recording, decoded with rerun's own reader (``rerun.chunk.RrdReader``): it is on by
default, holds the entities the docs promise over the run's whole time range, logs the mesh
topology once, and carries a blueprint."""

import numpy as np
import pytest

from tests.helpers import run_case

rerun_chunk = pytest.importorskip("rerun.chunk")


def decode(path):
    reader = rerun_chunk.RrdReader(str(path))
    chunks = {}
    for ch in reader.stream():
        chunks.setdefault(ch.entity_path, []).append(ch)
    return reader, chunks


def times(chunks, entity) -> np.ndarray:
    """sim_time of every temporal row of ``entity``, in seconds."""
    t = []
    for ch in chunks[entity]:
        if not ch.is_static:
            col = ch.to_record_batch().column("sim_time").to_numpy()
            t.extend(np.asarray(col).astype("timedelta64[ns]").astype(np.int64) / 1e9)
    return np.sort(np.array(t))


def test_recording_is_on_by_default_and_decodes(tmp_path):
    s, sim = run_case("bell_swim_2d", tmp_path, **{"grid.cells": [64, 64], "time.t_end": 0.005})
    rrd = tmp_path / "recording.rrd"
    assert s["status"] == "completed" and rrd.stat().st_size > 0
    reader, chunks = decode(rrd)
    assert len(reader.recordings()) == 1 and len(reader.blueprints()) == 1
    for entity in ("/body/mesh", "/fluid/vorticity", "/diagnostics/kinetic_energy",
                   "/diagnostics/turn_angle_deg", "/diagnostics/margin_outside_pct"):
        assert entity in chunks, sorted(chunks)
    # the triangles once (static), positions and colours on every frame
    static = [ch for ch in chunks["/body/mesh"] if ch.is_static]
    assert len(static) == 1 and "Mesh3D:triangle_indices" in static[0].to_record_batch().schema.names
    # frames every t_end / 100, i.e. every step here: from t = 0 to t_end
    t = times(chunks, "/body/mesh")
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.005, abs=1e-12) and len(t) == s["steps"] + 1
    assert times(chunks, "/fluid/vorticity")[-1] == pytest.approx(0.005, abs=1e-12)


def test_recording_can_be_turned_off(tmp_path):
    run_case("bell_swim_2d", tmp_path, **{"grid.cells": [64, 64], "time.t_end": 0.002,
                                          "output.rerun": False})
    assert not (tmp_path / "recording.rrd").exists()
