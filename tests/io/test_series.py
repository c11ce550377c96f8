"""series.csv: ``t`` first, and read back as written."""

from hybrid.io.series import read_series, write_series


def test_series_round_trip(tmp_path):
    s = {"M": [0.1, 0.2, 0.3], "t": [0.0, 0.5, 1.0]}
    write_series(tmp_path / "series.csv", s)
    assert (tmp_path / "series.csv").read_text().splitlines()[0] == "t,M"
    assert read_series(tmp_path / "series.csv") == s


def test_values_round_trip_bit_for_bit_and_t_comes_first(tmp_path):
    import numpy as np

    rng = np.random.default_rng(3)
    s = {"E1": rng.normal(size=7).tolist(), "t": np.cumsum(rng.uniform(size=7)).tolist(),
         "M": (10.0 ** rng.uniform(-300, 300, 7)).tolist()}
    back = read_series(write_series(tmp_path / "a" / "series.csv", s))
    assert list(back) == ["t", "E1", "M"] and back == s
    assert read_series(write_series(tmp_path / "empty.csv", {"t": []})) == {"t": []}
