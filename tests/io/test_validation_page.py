"""Generated pages: validation pages with their verdict and index, the benchmarks page."""

import math
from pathlib import Path

import pytest

from hybrid.io.validation_page import (Case, Check, read_status, write_index, write_page,
                                       write_pending)

CASE = Case(name="demo_case", title="A demo case", setup="A box.", command="python x.py",
            reference="1 (exact)", tolerance="within 10 %", tests=("tests/x.py::test_y",))


@pytest.mark.parametrize("value,relation,bound,reference,ok", [
    (1.0, "<=", 1.0, None, True), (1.0, "<", 1.0, None, False),
    (2.0, ">=", 2.0, None, True), (2.0, ">", 2.0, None, False),
    (1.05, "within", 0.1, 1.0, True), (0.85, "within", 0.1, 1.0, False),
    (math.nan, "<=", 1.0, None, False)])
def test_check_relations(value, relation, bound, reference, ok):
    assert Check("q", value, relation, bound, reference).passed() is ok


def test_check_refuses_unknown_relation_and_within_without_reference():
    with pytest.raises(ValueError):
        Check("q", 1.0, "==", 1.0)
    with pytest.raises(ValueError):
        Check("q", 1.0, "within", 0.1)


def test_page_carries_the_run_its_verdict_and_the_index_lists_it(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    png = tmp_path / "given.png"
    fig.savefig(png)
    page = write_page(CASE, [Check("error", 0.05, "<=", 0.1), Check("order", 1.5, ">", 2.0)],
                      table=[{"n": 16, "error": 0.05}], figures=[fig, png], wall_s=3.0,
                      index_note="small sizes", out_dir=tmp_path)
    plt.close(fig)
    text = page.path.read_text()
    assert not page.passed and "**fail**" in text and "| 16 | 0.05 |" in text
    assert [p.name for p in page.figures] == ["demo_case.png", "demo_case_2.png"]
    assert all(p.stat().st_size > 0 for p in page.figures)
    for section in ("## Set-up", "## Command", "## Reference", "## Tolerance",
                    "## Current result", "## Provenance", "tests/x.py::test_y"):
        assert section in text
    assert read_status(page.path) == {"case": "demo_case", "title": "A demo case",
                                      "status": "generated", "passed": False,
                                      "note": "small sizes"}
    pending = write_pending(Case(name="later", title="Later case", setup="s", command="c",
                                 reference="r", tolerance="t"), "not run here.", tmp_path)
    assert read_status(pending.path)["status"] == "pending"
    assert "Not generated yet: not run here." in pending.path.read_text()
    index = write_index(tmp_path).read_text()
    assert "| [A demo case](demo_case.md) | **fail** (small sizes) |" in index
    assert "| [Later case](later.md) | not run here yet" in index
