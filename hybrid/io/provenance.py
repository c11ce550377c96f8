"""Where a generated page's numbers come from: the machine, the threads, the code.

Used by :mod:`hybrid.io.validation_page` and :mod:`hybrid.io.bench_page`, so that every
generated page says on what it was measured.
"""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
from pathlib import Path

#: the repository root (``hybrid/io/provenance.py`` -> three levels up)
ROOT = Path(__file__).resolve().parents[2]


def cpu_model() -> str:
    """The CPU's model name from ``/proc/cpuinfo`` (``platform.processor()`` elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict[str, object]:
    """CPU model, logical cores, 1-minute load average and the thread settings."""
    try:
        load = round(os.getloadavg()[0], 2)
    except OSError:  # pragma: no cover - not on Linux
        load = None
    return {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "load_1min": load,
        "NUMBA_NUM_THREADS": os.environ.get("NUMBA_NUM_THREADS", "(all cores)"),
        "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "(unset)"),
    }


def code_version() -> str:
    """``git describe --always --dirty`` of the repository, or the package version."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "describe", "--always", "--dirty"],
                             capture_output=True, text=True, timeout=10)
        if out.returncode == 0 and out.stdout.strip():
            return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    from hybrid import __version__

    return __version__


def machine_line(info: dict[str, object] | None = None) -> str:
    """One Markdown line: CPU, cores, load and threads."""
    m = machine() if info is None else info
    return (f"{m['cpu']}, {m['cores']} logical cores, 1-minute load {m['load_1min']} "
            f"at the start of the run; `NUMBA_NUM_THREADS` {m['NUMBA_NUM_THREADS']}, "
            f"`OMP_NUM_THREADS` {m['OMP_NUM_THREADS']}")


def source_hash() -> str:
    """12 hex digits of SHA-256 over the package's source and data files.

    What a result depends on: the files under ``hybrid/`` (``.py`` and shipped data), by
    path and content. A commit that touches only docs, tests or workflows keeps it, so
    cached results of long runs (:mod:`hybrid.io.cache`) survive such commits; an
    uncommitted edit of the package changes it.
    """
    h = hashlib.sha256()
    pkg = ROOT / "hybrid"
    for f in sorted(pkg.rglob("*")):
        if f.is_file() and "__pycache__" not in f.parts and f.suffix in (".py", ".csv", ".json"):
            h.update(f.relative_to(pkg).as_posix().encode())
            h.update(b"\0")
            h.update(f.read_bytes())
    return h.hexdigest()[:12]
