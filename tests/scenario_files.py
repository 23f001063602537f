"""Scenario files written for a test, and the contract every bad one keeps
(test_validation, test_hostile_input): each problem is one line naming
the file and the field; through the CLI, exit 2 and only such lines."""

import pytest

from drake_adaptive.cli import main
from drake_adaptive.worlds.scenario import ScenarioError, load_scenario
from drake_adaptive.worlds.validation import ScenarioValidationError

ONE_BOX = """\
goal: [3.0, 5.0]
starts:
  - [3.0, 1.0, 1.57]
obstacles:
  - !Box {center: [3.0, 3.0], size: [1.0, 0.2]}
"""
"""A good scenario of five lines: what a case appends starts at line 6."""


def write_file(tmp_path, text, name="bad.yaml"):
    """``text`` (str or bytes) in ``tmp_path/name``; returns the path."""
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def load_problems(path, field, words):
    """Loads ``path``, which must be refused with a problem on ``field``
    whose message holds ``words``, every problem one line naming the file;
    returns the problems."""
    with pytest.raises(ScenarioValidationError) as info:
        load_scenario(path)
    assert isinstance(info.value, ScenarioError)
    problems = info.value.problems
    assert any(p.field == field and words in p.message for p in problems), [
        str(p) for p in problems]
    assert all(str(p).startswith(f"{path}: ") and "\n" not in str(p)
               for p in problems)
    return problems


def simulate_error_lines(path, capsys):
    """``simulate PATH --quiet``, which must exit 2 with nothing on stdout,
    no traceback, and one or more lines ``drake-adaptive: error: PATH:
    ...`` on stderr; returns those lines."""
    assert main(["simulate", str(path), "--quiet"]) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert lines and all(line.startswith(f"drake-adaptive: error: {path}: ")
                         for line in lines), lines
    assert "Traceback" not in captured.err and captured.out == ""
    return lines
