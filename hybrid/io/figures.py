"""PNG figures of a run's time series (matplotlib, Agg backend)."""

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
