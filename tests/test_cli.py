import subprocess
import sys

from hexopt.cli import main
from hexopt.errors import HexoptError, OutOfMapError


def test_help_lists_commands(capsys):
    """`hexopt` with no command prints the help and exits non-zero."""
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_module_entry_point_runs():
    """`python -m hexopt --version` works as the console script does."""
    out = subprocess.run(
        [sys.executable, "-m", "hexopt", "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.startswith("hexopt ")


def test_errors_carry_data_and_hint():
    """hexopt errors keep the offending data and a fix."""
    error = OutOfMapError(3.0, 1.0, (0.0, 1.0, 0.0, 1.0))
    assert isinstance(error, HexoptError)
    assert error.x == 3.0 and error.hint
