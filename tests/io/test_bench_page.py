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


def test_a_whole_run_row_has_its_steps_wall_time_and_largest_error(tmp_path):
    """A short rising-bubble run through ``hybrid run``: the row holds the summary's
    steps and wall time and the largest relative error against TP2D, signed, with its
    key (the bubble has barely moved at t = 0.05, so the rise velocity is the worst)."""
    from hybrid.scenes.rising_bubble import REFERENCE

    cmd = ["run", "rising_bubble", "--set", "case=1", "--set", "resolution=16",
           "--set", "t_end=0.05", "--quiet"]
    res, load = bench_page.run_one(cmd, 1)
    assert res["steps"] > 0 and res["wall_s"] > 0
    row = bench_page.run_row("short", res)
    err = (res["rise_velocity_max"] - REFERENCE[1]["rise_velocity_max"]) / REFERENCE[1][
        "rise_velocity_max"]
    assert row["steps"] == f"{res['steps']:,}" and row["stable"] == "True"
    assert row["largest error against the reference"] == f"{err:+.2%} (rise_velocity_max)"
    text = bench_page.write({"runs": [("short", cmd, res, load)]}, 1,
                            tmp_path / "b.md").read_text()
    assert "## Whole runs" in text and "| short |" in text
