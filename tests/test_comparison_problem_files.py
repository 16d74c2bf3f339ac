"""Tests of hexopt.comparison.problem_files: which problem files a sweep runs."""

from __future__ import annotations

import pytest

from hexopt.comparison.problem_files import select_problem_files
from hexopt.errors import ConfigError
from hexopt.paths import problems_dir


def test_no_pattern_means_every_shipped_problem():
    """Without --problems the sweep runs every problems/*.toml."""
    assert select_problem_files([]) == tuple(sorted(problems_dir().glob("*.toml")))


def test_names_files_and_globs_are_accepted_without_duplicates(tmp_path):
    """A shipped name, a path and a glob select files once each, in the order given."""
    mine = tmp_path / "mine.toml"
    mine.write_text("")
    chosen = select_problem_files(["flat", str(mine), str(tmp_path / "*.toml"), "flat"])
    assert [p.stem for p in chosen] == ["flat", "mine"]


def test_missing_files_and_empty_globs_are_clear_errors(tmp_path):
    """A missing file or a glob matching nothing is a ConfigError naming it."""
    with pytest.raises(ConfigError, match="nosuch"):
        select_problem_files(["nosuch"])
    with pytest.raises(ConfigError, match="matches no file"):
        select_problem_files([str(tmp_path / "*.toml")])
