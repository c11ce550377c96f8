"""The source hash that keys cached results: package files only, by path and content."""

from pathlib import Path

from hybrid.io import provenance


def _tree(root: Path) -> None:
    (root / "hybrid" / "sph").mkdir(parents=True)
    (root / "hybrid" / "sph" / "a.py").write_text("x = 1\n")
    (root / "hybrid" / "data.csv").write_text("t,M\n0,1\n")
    (root / "docs").mkdir()
    (root / "docs" / "page.md").write_text("text\n")


def test_source_hash_follows_package_files_and_ignores_the_rest(tmp_path, monkeypatch):
    _tree(tmp_path)
    monkeypatch.setattr(provenance, "ROOT", tmp_path)
    first = provenance.source_hash()
    assert len(first) == 12 and first == provenance.source_hash()
    (tmp_path / "docs" / "page.md").write_text("other text\n")
    (tmp_path / "hybrid" / "sph" / "__pycache__").mkdir()
    (tmp_path / "hybrid" / "sph" / "__pycache__" / "a.pyc").write_bytes(b"\x00")
    assert provenance.source_hash() == first
    (tmp_path / "hybrid" / "sph" / "a.py").write_text("x = 2\n")
    assert provenance.source_hash() != first
    (tmp_path / "hybrid" / "sph" / "a.py").write_text("x = 1\n")
    assert provenance.source_hash() == first
    (tmp_path / "hybrid" / "data.csv").rename(tmp_path / "hybrid" / "moved.csv")
    assert provenance.source_hash() != first
