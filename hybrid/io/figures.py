"""PNG figures of a run's time series and fields (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_series(directory: Path, series: dict[str, list[float]], title: str) -> list[Path]:
    """One PNG per recorded quantity against ``t`` (log scale for mode amplitudes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    t = np.asarray(series.get("t", []))
    out = []
    for key, values in series.items():
        if key == "t" or len(values) < 2:
            continue
        fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
        v = np.asarray(values)
        ax.plot(t, v, lw=1.6)
        if key.startswith("M") and np.all(v > 0):
            ax.set_yscale("log")
        ax.set_xlabel("t")
        ax.set_ylabel(key)
        ax.set_title(f"{title}: {key}")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        p = directory / f"{key}.png"
        fig.savefig(p)
        plt.close(fig)
        out.append(p)
    return out


def periodic_fluid_distribution(ax, sample, title: str, lo=(0.0, 0.0), hi=(1.0, 1.0),
                                period=(1.0, 2.0)) -> None:
    """Filled contour of the last fluid's volume fraction (``alpha >= 1/2`` dark) of a
    solver's :class:`~hybrid.solver.Sample` over ``[lo, hi]`` of a periodic box.

    The points are copied by ``period`` in ``x`` and ``y`` (the Kelvin–Helmholtz box:
    ``L`` and ``2L``) so that the contour closes at the window's edges.
    """
    x, y, a = sample.x[:, 0], sample.x[:, 1], sample.alpha[:, -1]
    px, py = period
    x = np.concatenate([x + sx for sx in (-px, 0.0, px) for _ in (0, 1)])
    y = np.concatenate([y + sy for _ in (0, 1, 2) for sy in (0.0, py)])
    a = np.tile(a, 6)
    mx, my = 0.1 * (hi[0] - lo[0]), 0.1 * (hi[1] - lo[1])
    sel = (y >= lo[1] - my) & (y <= hi[1] + my) & (x >= lo[0] - mx) & (x <= hi[0] + mx)
    ax.tricontourf(x[sel], y[sel], a[sel], levels=[-0.01, 0.5, 1.01],
                   colors=["#a6cee3", "#1f4e99"])
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_title(title)
