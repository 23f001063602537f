"""``drake-adaptive compare``: the table, its counting and its files."""

import json
import os

from drake_adaptive.cli import main
from drake_adaptive.runs.compare import comparison_table, markdown
from drake_adaptive.runs.crossing import crossing_summary
from drake_adaptive.runs.summary import BenchmarkRun

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")


def _run(suite, world, outcome, planner="paper"):
    return BenchmarkRun(suite=suite, world=world, planner=planner,
                        outcome=outcome, reachable=True, path_length=5.0,
                        reference_length=4.0, shortest_length=4.0,
                        sim_time=10.0)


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
    assert "random" in out and "barn" in out


def test_compare_refuses_barn_without_folder(capsys):
    assert main(["compare", "--suites", "barn", "--out", "/tmp/x"]) == 2
    assert "--barn DIR" in capsys.readouterr().err
