"""Progress bar for the time loop (tqdm), off when not a TTY, when quiet, or off rank 0."""

from __future__ import annotations

import sys
from typing import Any


class Progress:
    """Progress in simulated time ``t`` of ``t_end`` with a postfix (dt, step)."""

    def __init__(self, t_end: float, label: str, enabled: bool = True) -> None:
        self.bar: Any = None
        if enabled and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=t_end, desc=label, unit="t", dynamic_ncols=True,
                            bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} [{elapsed}<{remaining}{postfix}]")
        self.t = 0.0

    def update(self, t: float, **postfix: Any) -> None:
        if self.bar is None:
            return
        self.bar.update(t - self.t)
        self.t = t
        self.bar.set_postfix({k: (f"{v:.3g}" if isinstance(v, float) else v)
                              for k, v in postfix.items()}, refresh=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
