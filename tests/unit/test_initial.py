"""User-supplied initial velocity fields."""

import numpy as np
import pytest

from ibfsi.grid import Grid


def test_user_initial_field_from_file_and_function(tmp_path):
    """A user field (fluid.initial = 'file') is read, checked and projected; from_function samples
    each component on its own faces."""
    from ibfsi.fluid.initial import from_function
    from ibfsi.io.case import CaseError, loads_case
    from ibfsi.build import build_model

    g = Grid((16, 16), (1.0, 1.0))
    u = from_function(g, lambda x, y: (np.sin(2 * np.pi * y) + 0 * x, 0 * x + 0 * y))
    x, y = g.coordinates(0)
    assert np.allclose(u[0], np.sin(2 * np.pi * y) + 0 * x)
    np.savez(tmp_path / "u0.npz", u=u)
    text = ('[grid]\ncells = [16, 16]\nlength = [1.0, 1.0]\n[fluid]\ndensity = 1.0\nviscosity = 0.01\n'
            'initial = "file"\ninitial_file = "u0.npz"\n[time]\nt_end = 0.1\ndt = 0.01\n')
    m = build_model(loads_case(text, base_dir=tmp_path))
    assert np.allclose(m.state.u, u)            # a shear flow is already solenoidal
    np.savez(tmp_path / "bad.npz", u=np.zeros((2, 8, 8)))
    with pytest.raises(CaseError, match="initial_file"):
        build_model(loads_case(text.replace("u0.npz", "bad.npz"), base_dir=tmp_path))
    with pytest.raises(CaseError, match="initial_file"):
        loads_case(text.replace('initial_file = "u0.npz"\n', ""))
