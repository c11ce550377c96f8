"""Figures of a time series: one PNG per quantity recorded at two times or more."""

from hybrid.io.figures import plot_series


def test_one_png_per_quantity(tmp_path):
    series = {"t": [0.0, 1.0, 2.0], "M": [1e-3, 1e-2, 1e-1], "E1": [0.0, -1.0, 2.0],
              "once": [1.0]}
    paths = plot_series(tmp_path / "figures", series, "demo")
    assert [p.name for p in paths] == ["M.png", "E1.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert plot_series(tmp_path / "none", {"t": [0.0]}, "demo") == []
