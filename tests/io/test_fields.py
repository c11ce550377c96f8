"""A run's written fields read back equal the solver's own sample: the same points,
volume fractions, pressures and volumes (the figures of a finished run are those of
the live one)."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from hybrid.errors import ConfigError
from hybrid.io.fields import output_indices, read_sample
from hybrid.run import run
from hybrid.scenes import make


def _same(read, live):
    assert len(read.x) == len(live.x)
    d, j = cKDTree(read.x).query(live.x)
    assert d.max() < 1e-12                      # every live point is in the file
    assert len(set(j)) == len(j)
    for k in ("alpha", "p", "rho", "u", "volume"):
        np.testing.assert_allclose(getattr(read, k)[j], getattr(live, k), rtol=1e-12,
                                   atol=1e-14, err_msg=k)


@pytest.mark.parametrize("mode", ["coupled", "vof", "sph"])
def test_the_fields_read_back_are_the_solvers_sample(tmp_path, mode):
    sc = make("kelvin_helmholtz", {"mode": mode, "resolution": 24, "t_end": 0.1,
                                   "output_dt": 0.05})
    r = run(sc, out=tmp_path, quiet=True)
    fields = tmp_path / "fields"
    assert output_indices(fields) == [0, 1, 2]
    _same(read_sample(fields), r.solver.sample())


def test_missing_fields_say_what_is_missing(tmp_path):
    with pytest.raises(ConfigError, match="no particles"):
        read_sample(tmp_path)
    (tmp_path / "vof_00000.xdmf").write_text("")
    with pytest.raises(ConfigError, match="no output 3"):
        read_sample(tmp_path, 3)
    with pytest.raises(ConfigError, match="missing"):
        read_sample(tmp_path, 0)
