"""``docs/benchmarks.md``: the commands without runs, the rows of a real (tiny) run, and
one line per run on the console."""

from hybrid.io import bench_page


def test_bench_page_without_runs_holds_commands_and_no_tables(tmp_path):
    results = {s: [(label, cmd, None, None) for label, cmd in bench_page.RUNS[s]]
               for s in bench_page.RUNS}
    text = bench_page.write(results, None, tmp_path / "b.md").read_text()
    assert "hybrid bench sph --json" in text and "hybrid bench coupled -n 120" in text
    assert "|---" not in text and "Not run yet" in text


def test_bench_page_rows_from_a_real_run(tmp_path):
    cmd = ["bench", "sph", "-n", "400", "--steps", "2", "--json"]
    res, load = bench_page.run_one(cmd, 1)
    text = bench_page.write({"sph": [("tiny", cmd, res, load)]}, 1,
                            tmp_path / "b.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| tiny |"))
    assert f"| {res['n_particles']:,} | 2 |" in row and "NUMBA_NUM_THREADS=1" in text


def test_main_prints_one_line_per_run_and_no_progress(tmp_path, capsys, monkeypatch):
    """The console output of ``make bench`` is a line per run and the page written (the
    runs' own output, progress bars included, stays in their captured pipes)."""
    cmd = ["bench", "sph", "-n", "400", "--steps", "2", "--json"]
    monkeypatch.setattr(bench_page, "RUNS", {"sph": [("tiny", cmd)]})
    assert bench_page.main(["--solvers", "sph", "--threads", "1",
                            "--out", str(tmp_path / "b.md")]) == 0
    out = capsys.readouterr()
    assert out.out.splitlines() == ["[bench] hybrid " + " ".join(cmd),
                                    f"[bench] wrote {tmp_path / 'b.md'}"]
    assert out.err == ""
