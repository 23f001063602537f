"""``drake-adaptive compare``: the table, its counting and its files."""

import json
import os

from drake_adaptive.cli import main
from drake_adaptive.benchmarks.compare import comparison_table, markdown
from drake_adaptive.benchmarks.crossing import crossing_summary
from drake_adaptive.loop.rows import BENCHMARK_COLUMNS, RunRow

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")


def _run(suite, world, outcome, planner="paper"):
    return RunRow(suite=suite, world=world, planner=planner,
                  outcome=outcome, reachable=True, path_length=5.0,
                  reference_length=4.0, shortest_length=4.0, sim_time=10.0)


def test_crossing_counts_per_crossing():
    rows = [_run("crossing", "c2/r0", "reached"),
            _run("crossing", "c2/r1", "reached"),
            _run("crossing", "c3/r0", "reached"),
            _run("crossing", "c3/r1", "collision"),
            _run("crossing", "c3/r2", "collision")]
    s = crossing_summary(rows)
    assert s == {"crossings": 2, "all_arrived": 1, "with_contact": 1,
                 "robots": 5, "robots_arrived": 3}


def test_table_order_and_markdown():
    rows = [_run("barn", "b", "stuck"), _run("paper", "p", "reached"),
            _run("paper", "p", "reached", planner="bug2"),
            _run("crossing", "c/r0", "reached")]
    table = comparison_table(rows)
    assert [(t["suite"], t["planner"]) for t in table] == [
        ("paper", "bug2"), ("paper", "paper"), ("barn", "paper"),
        ("crossing", "paper")]
    text = markdown(table, note="note")
    assert text.startswith("note\n\n| suite | planner |")
    assert "| barn | `paper` | 1 | 1 | 0.0% | 0 | 1 |" in text
    assert "1/1 / 0 |" in text
    assert "| paper | `paper` | 1 | 1 | 100.0% |" in text


def test_compare_writes_table_json_and_figure(tmp_path, capsys):
    code = main(["compare", "--out", str(tmp_path), "--suites",
                 "random,barn", "--random", "2", "--barn", DATA,
                 "--barn-worlds", "4", "--planners", "paper", "--workers",
                 "1", "--quiet"])
    assert code == 0
    saved = json.load(open(tmp_path / "comparison.json"))
    suites = {(t["suite"], t["runs"]) for t in saved["table"]}
    assert suites == {("random", 2), ("barn", 1)}
    assert {r["world"] for r in saved["rows"]} == {"seed_0", "seed_1",
                                                   "barn_4"}
    assert all(r["reachable"] is not None for r in saved["rows"])
    text = (tmp_path / "comparison.md").read_text()
    assert "--random 2" in text and "| random | `paper` | 2 |" in text
    assert (tmp_path / "comparison.png").stat().st_size > 10_000
    out = capsys.readouterr().out
    assert "random worlds" in out and "BARN worlds" in out  # as worlds


def test_compare_refuses_barn_without_folder(capsys):
    assert main(["compare", "--suites", "barn", "--out", "/tmp/x"]) == 2
    assert "--barn DIR" in capsys.readouterr().err


def test_compare_reuses_barn_results(tmp_path, capsys):
    saved = tmp_path / "barn_paper.json"
    row = _run("barn", "barn_4", "stuck").as_dict(BENCHMARK_COLUMNS)
    saved.write_text(json.dumps({"summary": {}, "planner": "paper",
                                 "set": [], "runs": [row]}))
    code = main(["compare", "--out", str(tmp_path / "out"), "--suites",
                 "barn", "--barn", DATA, "--barn-worlds", "4",
                 "--planners", "paper", "--barn-results", str(saved),
                 "--workers", "1", "--quiet"])
    assert code == 0
    table = json.load(open(tmp_path / "out" / "comparison.json"))["table"]
    # The saved row, not a new run (a new one would not be this one).
    assert [(t["suite"], t["runs"], t["stuck"]) for t in table] == [
        ("barn", 1, 1)]
    assert main(["compare", "--out", str(tmp_path / "out"), "--suites",
                 "barn", "--barn", DATA, "--barn-worlds", "2,4",
                 "--barn-results", str(saved)]) == 2
    assert "lacks worlds 2" in capsys.readouterr().err


def test_compare_reuses_whole_pairs_of_an_earlier_comparison(tmp_path,
                                                             capsys):
    from drake_adaptive.benchmarks.compare import write_comparison
    # An earlier comparison: paper on random seeds 0-2 (seed 1 stuck, which
    # a new run of that easy world would not be), bug2 on seed 0 only.
    earlier = [_run("random", f"seed_{k}", "stuck" if k == 1 else "reached")
               for k in range(3)] + [_run("random", "seed_0", "reached",
                                          planner="bug2")]
    write_comparison(earlier, str(tmp_path / "old"), note="the old run")
    saved = str(tmp_path / "old" / "comparison.json")
    out = tmp_path / "new"
    code = main(["compare", "--out", str(out), "--suites", "random",
                 "--random", "2", "--planners", "paper", "--reuse", saved,
                 "--workers", "1", "--quiet"])
    assert code == 0
    table = json.load(open(out / "comparison.json"))["table"]
    # Seeds 0 and 1 of the saved rows, none run again.
    assert [(t["planner"], t["runs"], t["stuck"]) for t in table] == [
        ("paper", 2, 1)]
    text = open(out / "comparison.md").read()
    assert "0 of them run now" in text and "the old run" in text
    # bug2 is there for seed 0 only: not whole for --random 2.
    assert main(["compare", "--out", str(out), "--suites", "random",
                 "--random", "2", "--planners", "paper,bug2", "--reuse",
                 saved, "--workers", "1", "--quiet"]) == 2
    assert "random bug2: lacks 1 of 2 runs (e.g. seed_1)" in \
        capsys.readouterr().err


def test_comparison_figure_numbers_stand_clear_of_ticks_and_neighbours():
    """A success number stands above BARN's tick when the tick is over the
    bar (it was struck through), and the times to arrive are upright (the
    three-digit times of neighbouring bars overlapped written across)."""
    import matplotlib
    matplotlib.use("Agg")
    from drake_adaptive.viz.compare import plot_comparison
    # On the BARN suite: the only one its tick is drawn on.
    table = [{"suite": "barn", "planner": planner, "success": success,
              "barn_success": barn, "mean_time_to_arrive": 100.0 + k}
             for k, (planner, success, barn) in enumerate(
                 (("paper", 0.675, 0.70), ("vfh", 0.90, 0.50)))]
    figure = plot_comparison(table)
    success_axis, _, time_axis, _ = figure.axes[:4]
    heights = {t.get_text(): t.get_position()[1]
               for t in success_axis.texts}
    assert heights["68"] > 70.0      # above the tick at 70 over the bar
    assert 90.0 < heights["90"] < 93.0   # just above its bar
    times = [t for t in time_axis.texts if t.get_text() in ("100", "101")]
    assert len(times) == 2
    assert all(t.get_rotation() == 90.0 for t in times)


def _marks(figure):
    """The BARN-success ticks ("_") and 2 m/s score diamonds drawn."""
    return [line for axis in figure.axes for line in axis.get_lines()
            if line.get_marker() in ("_", "D")]


def test_the_figure_marks_barn_only_on_barn_and_names_suites_as_worlds():
    from drake_adaptive.viz.compare import plot_comparison
    rows = [_run("paper", "p", "reached").replace(barn_success=True,
                                                  v_max=0.4, barn_time=10.0),
            _run("random", "r", "reached").replace(barn_success=True,
                                                   v_max=0.4, barn_time=9.0)]
    figure = plot_comparison(comparison_table(rows))
    assert not _marks(figure)  # No BARN suite: no BARN tick or diamond.
    ticks = [t.get_text() for t in figure.axes[0].get_xticklabels()]
    assert ticks == ["paper worlds", "random worlds"]
    titles = " ".join(a.get_title() for a in figure.axes)
    assert "BARN" not in titles and "clip(" not in titles
    rows.append(_run("barn", "b", "reached").replace(
        barn_success=True, v_max=0.4, barn_time=8.0))
    figure = plot_comparison(comparison_table(rows))
    assert len(_marks(figure)) == 2  # The BARN suite's tick and diamond.
    assert [t.get_text() for t in figure.axes[3].get_xticklabels()] == [
        "BARN worlds"]


def test_the_note_records_only_the_options_of_suites_that_ran(tmp_path,
                                                              capsys):
    out = tmp_path / "o"
    assert main(["compare", "--out", str(out), "--suites", "random",
                 "--random", "1", "--planners", "paper", "--workers", "1",
                 "--quiet"]) == 0
    note = (out / "comparison.md").read_text().splitlines()[0]
    assert "--random 1" in note
    assert "--robots" not in note and "--rotations" not in note
    assert "--barn" not in note
    for line in capsys.readouterr().out.splitlines():
        assert len(line) <= 100, line
