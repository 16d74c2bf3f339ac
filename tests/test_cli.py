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


def test_building_the_command_line_loads_no_numerical_library():
    """`hexopt --help` builds every sub-command's parser without importing NumPy, Pinocchio,
    CasADi, MuJoCo or a benchmark (start-up time; measured in the issue-16 report)."""
    import subprocess
    import sys

    code = (
        "import sys; from hexopt.cli import build_parser; build_parser(); "
        "heavy = ('numpy', 'pinocchio', 'casadi', 'mujoco', 'scipy', 'hexopt_bench_'); "
        "print(sorted(m for m in sys.modules if m.startswith(heavy)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_import_hexopt_is_light_and_loads_the_api_on_first_use():
    """`import hexopt` loads no numerical library; `hexopt.plan` loads the API then."""
    import subprocess
    import sys

    code = (
        "import sys, hexopt; print('numpy' in sys.modules, 'hexopt.api' in sys.modules); "
        "hexopt.plan; print('hexopt.api' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False", "True"], out.stdout
