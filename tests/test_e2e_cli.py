"""End-to-end tests of ``hexopt plan`` as a user runs it: bad input gives one clear error line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from hexopt.paths import REPO_ROOT, problems_dir


def hexopt(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run the ``hexopt`` command in a fresh interpreter, headless."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, "-m", "hexopt", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def problem_with(tmp_path: Path, old: str, new: str) -> Path:
    """The default problem file with one line replaced, written next to the test."""
    text = (problems_dir() / "default.toml").read_text()
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def assert_clean_error(result: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("hexopt: error: ")]
    assert len(errors) == 1, result.stderr
    for fragment in fragments:
        assert fragment in result.stderr


def test_unknown_key_in_problem_file(tmp_path):
    """An unknown key is exit 2, one line naming the key and what is accepted, no output folder."""
    bad = problem_with(tmp_path, "beam_width = 4", "beam_width = 4\nbeam_widht = 3")
    result = hexopt("plan", str(bad), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert_clean_error(result, "planner.beam_widht", "hint")
    assert not (tmp_path / "out").exists()


def test_wrong_type_in_problem_file(tmp_path):
    """A string where a number belongs is exit 2 naming the key; nothing is written."""
    bad = problem_with(tmp_path, "x = 1.5", 'x = "far"')
    result = hexopt("plan", str(bad), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert_clean_error(result, "goal.x", "finite number")
    assert not (tmp_path / "out").exists()


def test_missing_problem_file(tmp_path):
    """A problem path that does not exist is exit 2 naming the path."""
    result = hexopt("plan", str(tmp_path / "nope.toml"), cwd=tmp_path)
    assert_clean_error(result, "nope.toml", "no such problem file")


def test_unwritable_output_folder(tmp_path):
    """An output folder that cannot be created is exit 2 before any work, and nothing appears."""
    blocker = tmp_path / "blocker"
    blocker.write_text("a file, not a folder")
    before = sorted(p.name for p in tmp_path.iterdir())
    result = hexopt("plan", "--out", str(blocker / "out"), "--pictures", "none", cwd=tmp_path)
    assert_clean_error(result, "blocker")
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("flag", [["--goal", "1.0"], ["--pictures", "movie"]])
def test_bad_command_line(tmp_path, flag):
    """A malformed option is argparse's usage error (exit 2), not a crash."""
    result = hexopt("plan", *flag, cwd=tmp_path)
    assert result.returncode == 2 and "usage:" in result.stderr


def test_repo_root_is_the_source_tree():
    """The shipped default problem is where the command looks for it."""
    assert (REPO_ROOT / "problems" / "default.toml").is_file()


def test_goal_off_the_map(tmp_path):
    """--goal off the map is exit 2 naming the goal and the map's extent; nothing is written."""
    out = tmp_path / "out"
    result = hexopt("plan", "--goal", "9", "0", "--out", str(out), "--quiet", cwd=tmp_path)
    assert_clean_error(result, "the goal (9.000, 0.000) m is off the map", "x in [")
    assert not out.exists()
    assert [p for p in tmp_path.iterdir()] == []
