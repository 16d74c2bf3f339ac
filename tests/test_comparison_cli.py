"""Tests of `hexopt experiments solvers`: listing, and bad input as one clear error."""

from __future__ import annotations

import pytest

from hexopt.cli import main
from hexopt.comparison.configurations import all_configurations


def test_list_prints_every_configuration_and_why_one_is_unavailable(capsys, tmp_path):
    """`--solvers list` names every configuration; unavailable ones carry their reason."""
    assert main(["experiments", "solvers", "--solvers", "list", "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    for name, config in all_configurations().items():
        assert name in out
        if config.unavailable:
            assert config.unavailable in out
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "extra, words",
    [
        (["--solvers", "ipopt-amd,bogus"], "bogus"),
        (["--repeats", "0"], "--repeats"),
        (["--timeout", "-1"], "--timeout"),
        (["--cpu-limit", "0"], "--cpu-limit"),
        (["--problems", "no_such_problem"], "no_such_problem"),
    ],
)
def test_bad_input_is_one_error_and_writes_nothing(capsys, tmp_path, extra, words):
    """Bad options exit 2 with `hexopt: error:` naming them, and no output folder appears."""
    out_dir = tmp_path / "out"
    code = main(["experiments", "solvers", "--problems", "flat", *extra, "--out", str(out_dir)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("hexopt: error:") and words in err and "Traceback" not in err
    assert not out_dir.exists()
