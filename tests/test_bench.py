"""``hybrid bench`` dispatch: each benchmark gets ``n`` under its own name, ``comm`` only
when there are several ranks, and an unknown one is refused."""

from types import SimpleNamespace

import pytest

from hybrid import bench as B


@pytest.fixture
def calls(monkeypatch):
    import hybrid.coupling.bench as cb
    import hybrid.sph.bench as sb
    import hybrid.sph.scaling as ss
    import hybrid.vof_fem.bench as vb

    seen = []

    def recorder(tag):
        def fn(**kw):
            seen.append((tag, kw))
            return {"tag": tag}
        return fn

    monkeypatch.setattr(sb, "bench", recorder("sph"))
    monkeypatch.setattr(sb, "skip_bench", recorder("skip"))
    monkeypatch.setattr(ss, "scaling", recorder("scaling"))
    monkeypatch.setattr(vb, "bench", recorder("vof"))
    monkeypatch.setattr(cb, "bench", recorder("coupled"))
    return seen


def test_each_benchmark_gets_its_arguments(calls):
    two = SimpleNamespace(size=2)
    one = SimpleNamespace(size=1)
    assert B.run_bench("sph", n=100, steps=3, case="kh", comm=two) == {"tag": "sph"}
    B.run_bench("sph", comm=one)
    B.run_bench("vof", n=16)
    B.run_bench("coupled", n=60, comm=two)
    B.run_bench("skip", n=50, steps=2)
    B.run_bench("scaling", n=800)
    assert calls == [
        ("sph", {"steps": 3, "n_particles": 100, "case": "kh", "comm": two}),
        ("sph", {}),
        ("vof", {"n": 16}),
        ("coupled", {"resolution": 60, "comm": two}),
        ("skip", {"steps": 2, "n_particles": 50}),
        ("scaling", {"n_particles": 800}),
    ]


def test_unknown_benchmark_is_refused(calls):
    with pytest.raises(ValueError, match="gpu"):
        B.run_bench("gpu")
    assert calls == []
