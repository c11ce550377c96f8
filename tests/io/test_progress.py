"""The progress bar: nothing without a terminal or when disabled; on a terminal it
follows the simulated time."""

import io
import sys

from hybrid.io.progress import Progress


def test_no_terminal_or_disabled_means_no_bar(monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    for enabled in (True, False):
        p = Progress(2.0, "case", enabled=enabled)
        assert p.bar is None
        p.update(0.5, dt=1e-3, step=1)
        p.close()
    assert sys.stderr.getvalue() == ""


def test_on_a_terminal_the_bar_follows_t(monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    err = Tty()
    monkeypatch.setattr(sys, "stderr", err)
    p = Progress(2.0, "case")
    assert p.bar is not None
    p.bar.fp = err
    p.update(0.5, dt=1e-3, step=1)
    p.update(1.25, dt=2e-3, step=2)
    assert p.bar.n == 1.25 and p.bar.postfix.startswith("dt=0.002")
    p.close()
    assert "case" in err.getvalue()
    assert Progress(2.0, "off", enabled=False).bar is None
