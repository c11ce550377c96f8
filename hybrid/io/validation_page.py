"""Validation pages written by the validation runs: ``docs/validation/<case>.md``.

A validation run measures, then calls :func:`write_page` with the case's description
(:class:`Case`: set-up, command, reference value with its citation, tolerance) and what
it measured (:class:`Check` rows compared with their bounds, an optional table of
results and figures). The page is never edited by hand: rerunning the command (or
``make validate``) rewrites it, with the machine and the code version it ran on.
:func:`write_pending` writes the page of a case that has not been run here yet (it
names the command that will write it), and every write refreshes the index
``docs/validation/README.md`` from the pages' status lines.

Usage (inside a validation run)::

    from hybrid.io.validation_page import Case, Check, write_page

    case = Case(name="taylor_green", title="Taylor–Green vortex, SPH",
                setup="...", command="python workflows/validate.py taylor_green",
                reference="decay rate 8 pi^2 / Re (exact)", tolerance="<= 1 % at 100 x 100")
    write_page(case, [Check("decay-rate error, 100 x 100", err, "<=", 0.01)],
               table=rows, figures=[fig])

Figures are matplotlib figures (saved as PNG) or paths of PNG files (copied);
they become ``<case>.png``, ``<case>_2.png``, ... next to the page.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from hybrid.io.provenance import ROOT, code_version, machine, machine_line

#: where the pages go unless told otherwise
DEFAULT_DIR = ROOT / "docs" / "validation"
#: first line of every generated page: the status the index reads back
_STATUS = re.compile(r"^<!-- validation-page (\{.*\}) -->$")
_RELATIONS = ("<=", "<", ">=", ">", "within")
#: the machine and the code when the validation run started (this module's first import,
#: at the top of a validation run): what the pages' provenance records
RUN_START: dict[str, Any] = {"machine": machine(), "code": code_version()}


@dataclass(frozen=True)
class Case:
    """What a validation case is, independent of any run.

    ``name`` is the page's file stem; ``setup``, ``reference`` and ``notes`` are
    Markdown; ``command`` regenerates the page; ``tests`` names the pytest tests that
    assert the same tolerances.
    """

    name: str
    title: str
    setup: str
    command: str
    reference: str
    tolerance: str
    tests: tuple[str, ...] = ()
    notes: str = ""


@dataclass(frozen=True)
class Check:
    """One measured value against its bound.

    ``relation`` is ``<=``, ``<``, ``>=``, ``>`` (``value relation bound``) or
    ``within`` (``|value - reference| <= bound |reference|``, ``bound`` relative).
    """

    name: str
    value: float
    relation: str
    bound: float
    reference: float | None = None
    fmt: str = ".4g"

    def __post_init__(self) -> None:
        if self.relation not in _RELATIONS:
            raise ValueError(f"relation {self.relation!r}: one of {_RELATIONS}")
        if self.relation == "within" and self.reference is None:
            raise ValueError("relation 'within' needs a reference value")

    def passed(self) -> bool:
        v = float(self.value)
        if not math.isfinite(v):
            return False
        b = float(self.bound)
        if self.relation == "<=":
            return v <= b
        if self.relation == "<":
            return v < b
        if self.relation == ">=":
            return v >= b
        if self.relation == ">":
            return v > b
        ref = float(self.reference)  # within
        return abs(v - ref) <= b * abs(ref)

    def bound_text(self) -> str:
        if self.relation == "within":
            return f"within {self.bound:.3g} of {self.reference:{self.fmt}}"
        return f"{self.relation} {self.bound:{self.fmt}}"


@dataclass
class Page:
    """What :func:`write_page` wrote: the page, its figures and the verdict."""

    path: Path
    figures: list[Path] = field(default_factory=list)
    passed: bool = True


def fmt(value: Any, spec: str = ".4g") -> str:
    """A table cell: floats by ``spec``, everything else by ``str``."""
    if isinstance(value, float):
        if math.isnan(value):
            return "–"
        return format(value, spec) if math.isfinite(value) else str(value)
    return str(value)


def markdown_table(rows: Sequence[dict[str, Any]], spec: str = ".4g") -> str:
    """A Markdown table of ``rows`` (dicts with the same keys, the first row's order)."""
    if not rows:
        return ""
    keys = list(rows[0])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(r.get(k, ""), spec) for k in keys) + " |")
    return "\n".join(lines) + "\n"


def _status_line(case: Case, status: str, passed: bool | None, note: str = "") -> str:
    info = {"case": case.name, "title": case.title, "status": status, "passed": passed}
    if note:
        info["note"] = note
    return f"<!-- validation-page {json.dumps(info, ensure_ascii=False)} -->"


def _save_figures(case: Case, figures: Sequence[Any], out: Path) -> list[Path]:
    paths = []
    for k, fig in enumerate(figures):
        p = out / (f"{case.name}.png" if k == 0 else f"{case.name}_{k + 1}.png")
        if isinstance(fig, (str, Path)):
            if Path(fig).resolve() != p.resolve():
                shutil.copyfile(fig, p)
        else:
            fig.savefig(p, dpi=110)
        paths.append(p)
    return paths


def _head(case: Case) -> list[str]:
    return [f"# {case.title}", "",
            "*Generated by the validation run; do not edit: rerun the command below "
            "(or `make validate`).*", "",
            "## Set-up", "", case.setup.strip(), "",
            "## Command", "", "```sh", case.command, "```", "",
            "## Reference", "", case.reference.strip(), "",
            "## Tolerance", "", case.tolerance.strip(), ""]


def write_page(case: Case, checks: Sequence[Check], table: Sequence[dict[str, Any]] = (),
               figures: Sequence[Any] = (), *, results: str = "", wall_s: float | None = None,
               index_note: str = "", out_dir: Path | str | None = None) -> Page:
    """Write ``<out_dir>/<case.name>.md`` (default ``docs/validation``) and its figures.

    ``checks`` are the measured values against their bounds (the verdict of the page);
    ``table`` rows of results (dicts, one column per key); ``results`` extra Markdown
    below the table (from the run, not typed numbers); ``wall_s`` the run's wall time;
    ``index_note`` a few words for the index row (e.g. that smaller sizes were run).
    Returns the :class:`Page`; the index is refreshed.
    """
    out = Path(out_dir) if out_dir is not None else DEFAULT_DIR
    out.mkdir(parents=True, exist_ok=True)
    figs = _save_figures(case, figures, out)
    passed = all(c.passed() for c in checks)
    lines = [_status_line(case, "generated", passed, index_note), *_head(case),
             "## Current result", ""]
    if checks:
        lines += ["| check | measured | bound | |", "|---|---|---|---|"]
        for c in checks:
            lines.append(f"| {c.name} | {fmt(float(c.value), c.fmt)} | {c.bound_text()} | "
                         f"{'pass' if c.passed() else '**fail**'} |")
        lines.append("")
    if table:
        lines += [markdown_table(table)]
    if results.strip():
        lines += [results.strip(), ""]
    for p in figs:
        lines += [f"![{case.title}]({p.name})", ""]
    if case.tests:
        lines += ["Asserted by " + ", ".join(f"`{t}`" for t in case.tests) + ".", ""]
    if case.notes.strip():
        lines += ["## Notes", "", case.notes.strip(), ""]
    run = f"; wall time {wall_s:.0f} s" if wall_s is not None else ""
    lines += ["## Provenance", "",
              f"Code `{RUN_START['code']}`; {machine_line(RUN_START['machine'])}{run}.", ""]
    path = out / f"{case.name}.md"
    path.write_text("\n".join(lines))
    write_index(out)
    return Page(path, figs, passed)


def write_pending(case: Case, reason: str, out_dir: Path | str | None = None) -> Page:
    """The page of a case not run here yet: its description, the command that will
    write its result, and ``reason`` (why it was not run). No numbers."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_DIR
    out.mkdir(parents=True, exist_ok=True)
    lines = [_status_line(case, "pending", None), *_head(case), "## Current result", "",
             f"Not generated yet: {reason.strip()} Run the command above (or "
             "`make validate`) to write this section.", ""]
    if case.tests:
        lines += ["Asserted by " + ", ".join(f"`{t}`" for t in case.tests) + ".", ""]
    if case.notes.strip():
        lines += ["## Notes", "", case.notes.strip(), ""]
    path = out / f"{case.name}.md"
    path.write_text("\n".join(lines))
    write_index(out)
    return Page(path, [], True)


def read_status(path: Path) -> dict[str, Any] | None:
    """The status a generated page carries on its first line (None if it has none)."""
    try:
        first = Path(path).read_text().split("\n", 1)[0]
    except OSError:
        return None
    m = _STATUS.match(first)
    return json.loads(m.group(1)) if m else None


def write_index(out_dir: Path | str | None = None) -> Path:
    """``README.md`` of the pages: one row per case with its status and verdict."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_DIR
    rows = []
    for p in sorted(out.glob("*.md")):
        if p.name == "README.md":
            continue
        st = read_status(p)
        if st is None:
            continue
        if st["status"] == "pending":
            verdict = "not run here yet: `make validate` writes it"
        else:
            verdict = "pass" if st["passed"] else "**fail**"
        if st.get("note"):
            verdict += f" ({st['note']})"
        rows.append(f"| [{st['title']}]({p.name}) | {verdict} |")
    text = "\n".join([
        "# Validation", "",
        "One page per case: set-up, command, reference value with its source, tolerance "
        "and the current result. The pages are written by the validation runs "
        "(`hybrid.io.validation_page`), not by hand; `make validate` runs the slow tests "
        "and every case and rewrites them. A page marked *not run here yet* describes "
        "its case and the command that will fill it, and holds no numbers.", "",
        "| case | current result |", "|---|---|", *rows, ""])
    path = out / "README.md"
    path.write_text(text)
    return path
