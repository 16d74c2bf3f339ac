"""A regular (non-editable) install ships the robots, problems and benchmarks (`pytest -m slow`).

Builds hexopt's wheel from this tree, installs it without dependencies into a fresh virtual
environment and runs that copy of hexopt from a folder outside the tree. Its dependencies come
from the running interpreter's site-packages, added by a ``.pth`` file after the new
environment's own (so the installed hexopt, not an editable one, is imported; a test checks).
"""

from __future__ import annotations

import os
import site
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from hexopt.paths import REPO_ROOT


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, dict[str, str]]:
    """(python of a venv with hexopt's wheel installed, environment to run it in)."""
    root = tmp_path_factory.mktemp("install")
    wheels = root / "wheels"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            str(REPO_ROOT),
            "-w",
            str(wheels),
        ],
        check=True,
        capture_output=True,
    )
    env_dir = root / "env"
    venv.create(env_dir, with_pip=True)
    python = env_dir / "bin" / "python"
    wheel = next(wheels.glob("hexopt-*.whl"))
    subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-deps", str(wheel)],
        check=True,
        capture_output=True,
    )
    own = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    lines = [f"import site; site.addsitedir({d!r})" for d in site.getsitepackages()]
    (Path(own) / "zz_hexopt_test_deps.pth").write_text("\n".join(lines) + "\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"MPLBACKEND": "Agg"}
    return python, env


def run(installed: tuple[Path, dict[str, str]], *args: str, cwd: Path) -> str:
    python, env = installed
    result = subprocess.run(
        [str(python), *args], env=env, cwd=cwd, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


@pytest.mark.slow
def test_wheel_install_finds_its_shipped_data(installed, tmp_path):
    """The installed copy (not this tree) serves every robot, problem and benchmark from share/.

    (A new robot, problem or benchmark must be listed in ``[tool.setuptools.data-files]``.)
    """
    code = (
        "import hexopt, hexopt.paths as p; "
        "print(hexopt.__file__); print(p.DATA_ROOT); "
        "print(sorted(x.stem for x in p.problems_dir().glob('*.toml'))); "
        "print(sorted(x.stem for x in p.benchmarks_dir().glob('bench_*.py'))); "
        "print(sorted(x.parent.name for x in p.robots_dir().glob('*/robot.toml')))"
    )
    lines = run(installed, "-c", code, cwd=tmp_path).splitlines()
    env_dir = installed[0].parent.parent
    assert Path(lines[0]).resolve().is_relative_to(env_dir.resolve()), lines[0]
    assert Path(lines[1]) == env_dir / "share" / "hexopt"
    assert eval(lines[2]) == sorted(p.stem for p in (REPO_ROOT / "problems").glob("*.toml"))
    assert eval(lines[3]) == sorted(
        p.stem for p in (REPO_ROOT / "tests/benchmarks").glob("bench_*.py")
    )
    assert eval(lines[4]) == sorted(
        p.parent.name for p in (REPO_ROOT / "robots").glob("*/robot.toml")
    )


@pytest.mark.slow
def test_wheel_install_loads_the_robot_and_the_default_problem(installed, tmp_path):
    """`hexopt robot info` and the default problem work from the installed data."""
    info = run(installed, "-m", "hexopt", "robot", "info", "snake_monster", cwd=tmp_path)
    assert "snake_monster" in info and "18" in info
    code = (
        "from hexopt.pipeline.problem import load_problem; from hexopt.paths import problems_dir; "
        "p = load_problem(problems_dir() / 'default.toml'); print(p.name, p.build_terrain().shape)"
    )
    assert run(installed, "-c", code, cwd=tmp_path).startswith("default ")
