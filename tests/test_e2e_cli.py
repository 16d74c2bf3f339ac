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


def user_map(tmp_path: Path) -> tuple[Path, Path]:
    """A user's 1.4 m x 1.0 m bumpy map, as .npz and as a grayscale .png of the same heights."""
    import numpy as np
    from PIL import Image

    from hexopt.io.terrain_file import save_terrain
    from hexopt.terrain import HeightMap

    x = np.arange(-0.5, 0.9 + 1e-9, 0.01)
    y = np.arange(-0.5, 0.5 + 1e-9, 0.01)
    gx, gy = np.meshgrid(x, y)
    heights = 0.01 * (1 + np.sin(6 * gx) * np.cos(5 * gy)) * (gx > 0.3)
    npz = save_terrain(
        HeightMap(heights, 0.01, (x[0], y[0]), name="user bumps"), tmp_path / "u.npz"
    )
    pixels = np.round(255 * heights / 0.02).astype(np.uint8)[::-1]
    png = tmp_path / "u.png"
    Image.fromarray(pixels, mode="L").save(png)
    return npz, png


def assert_success(
    result: subprocess.CompletedProcess[str], out: Path, pictures: list[str]
) -> None:
    """Exit 0, the summary says verified, and every promised file is there and whole."""
    import json

    import numpy as np

    assert result.returncode == 0, result.stdout + result.stderr
    assert "verdict    OK: converged, verified and walks in simulation" in result.stdout
    stages = ("terrain", "cost map", "footsteps", "trajectory NLP", "verification", "replay")
    for stage in stages:
        assert f"{stage} done in" in result.stderr or f"{stage} in MuJoCo done in" in result.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["summary"]["verdict"] == "verified-walks"
    assert report["summary"]["replay"]["walks"] and (out / "replay.json").is_file()
    assert {s["name"] for s in report["stages"]} >= {"footsteps", "trajectory NLP", "verification"}
    with np.load(out / "trajectory.npz") as data:
        assert data["q"].shape[0] == data["t"].shape[0] > 2
    for name in ["plan.json", "costmap.npz", "terrain.npz", *pictures]:
        assert (out / name).stat().st_size > 0, name
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]


@pytest.mark.slow
@pytest.mark.problems
def test_default_problem(tmp_path):
    """`hexopt plan` with no problem runs problems/default.toml to a verified trajectory."""
    out = tmp_path / "out"
    result = hexopt("plan", "--out", str(out), "--quiet", cwd=tmp_path)
    assert_success(
        result,
        out,
        ["top_view.png", "joints.png", "forces.png", "body.png", "walk.gif", "view3d.html"],
    )


@pytest.mark.slow
@pytest.mark.problems
def test_user_npz_terrain(tmp_path):
    """--terrain with the user's .npz plans and verifies a walk over that map."""
    npz, _ = user_map(tmp_path)
    out = tmp_path / "out"
    problem = str(problems_dir() / "flat.toml")
    result = hexopt(
        "plan",
        problem,
        "--terrain",
        str(npz),
        "--goal",
        "0.25",
        "0",
        "--out",
        str(out),
        "--pictures",
        "static",
        "--quiet",
        cwd=tmp_path,
    )
    assert_success(result, out, ["top_view.png", "joints.png", "forces.png", "body.png"])
    import numpy as np

    with np.load(out / "terrain.npz") as used, np.load(npz) as given:
        np.testing.assert_array_equal(used["heights"], given["heights"])


@pytest.mark.slow
@pytest.mark.problems
def test_user_png_terrain(tmp_path):
    """--terrain with a grayscale .png (+ resolution and height range) plans on those heights."""
    npz, png = user_map(tmp_path)
    out = tmp_path / "out"
    problem = str(problems_dir() / "flat.toml")
    result = hexopt(
        "plan",
        problem,
        "--terrain",
        str(png),
        "--resolution",
        "0.01",
        "--height-range",
        "0",
        "0.02",
        "--origin",
        "-0.5",
        "-0.5",
        "--goal",
        "0.25",
        "0",
        "--out",
        str(out),
        "--pictures",
        "none",
        "--quiet",
        cwd=tmp_path,
    )
    assert_success(result, out, [])
    import numpy as np

    with np.load(out / "terrain.npz") as used, np.load(npz) as given:
        np.testing.assert_allclose(used["heights"], given["heights"], atol=0.02 / 255)


@pytest.mark.slow
def test_not_converged_is_reported_and_never_written_as_success(tmp_path):
    """An NLP stopped after 2 iterations: exit 4, verdict not-converged, no trajectory.npz."""
    import json

    text = (problems_dir() / "flat.toml").read_text() + "\n[trajopt]\nmax_iter = 2\n"
    problem = tmp_path / "short.toml"
    problem.write_text(text)
    out = tmp_path / "out"
    result = hexopt(
        "plan", str(problem), "--goal", "0.2", "0", "--out", str(out), "--pictures", "none",
        "--quiet", cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 4, result.stdout + result.stderr
    assert "FAILED: the trajectory NLP did not converge" in result.stdout
    report = json.loads((out / "report.json").read_text())
    assert report["summary"]["verdict"] == "not-converged"
    assert report["solver"]["converged"] is False and report["solver"]["iterations"] <= 3
    assert (out / "trajectory.rejected.npz").is_file()
    assert not (out / "trajectory.npz").exists()


def test_map_too_rough_to_cross(tmp_path):
    """A trench wider than any stride: exit 3 saying how far the search got and why, the
    furthest state drawn, and no plan or trajectory written."""
    import numpy as np

    from hexopt.io.terrain_file import save_terrain
    from hexopt.terrain import HeightMap

    x = np.arange(-0.5, 1.6 + 1e-9, 0.01)
    y = np.arange(-0.6, 0.6 + 1e-9, 0.01)
    gx, _ = np.meshgrid(x, y)
    heights = np.where(np.abs(gx - 0.8) < 0.25, -0.2, 0.0)
    save_terrain(HeightMap(heights, 0.01, (x[0], y[0]), name="trench"), tmp_path / "trench.npz")
    out = tmp_path / "out"
    result = hexopt(
        "plan", str(problems_dir() / "flat.toml"), "--terrain", str(tmp_path / "trench.npz"),
        "--goal", "1.2", "0", "--out", str(out), "--quiet", cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 3, result.stderr
    assert "Traceback" not in result.stderr
    assert "no path to the goal" in result.stderr and "furthest state" in result.stderr
    assert "search_failed.png" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["search_failed.png"]


def test_stage_lines_count_to_one_total(tmp_path, capsys):
    """`hexopt plan` numbers its stage lines [1/N] to [N/N] with one N known from the start:
    the run's stages and the write's (here 7: no replay, no pictures), in order, each once."""
    import re

    from hexopt.cli import main

    problem = tmp_path / "short.toml"
    text = (problems_dir() / "flat.toml").read_text()
    for old, new in (
        ("x = 1.5", "x = 0.3"),
        ("length = 2.5", "length = 1.2"),
        ("width = 1.2", "width = 1.0"),
    ):
        assert old in text
        text = text.replace(old, new, 1)  # a 0.3 m walk on a 1.2 m x 1.0 m map
    problem.write_text(text + "\n[trajopt]\nknots_per_phase = 4\n")
    out = tmp_path / "out"
    args = ["--out", str(out), "--no-replay", "--pictures", "none", "--quiet"]
    code = main(["plan", str(problem), *args])
    stderr = capsys.readouterr().err
    assert code == 0, stderr
    lines = re.findall(r"^\[(\d+)/(\d+)\] (.+) \.\.\.$", stderr, flags=re.MULTILINE)
    names = [name for _, _, name in lines]
    assert names == [
        "terrain", "robot", "cost map", "footsteps", "trajectory NLP", "verification", "files",
    ], stderr  # fmt: skip
    assert [(int(k), int(n)) for k, n, _ in lines] == [(k, 7) for k in range(1, 8)], stderr
