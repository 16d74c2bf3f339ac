"""``hexopt footsteps``: files written on success, a clear error and a picture on failure."""

import numpy as np
import pytest
from PIL import Image

from hexopt.cli import main
from hexopt.footsteps.plan import FootstepPlan
from hexopt.io.terrain_file import load_terrain

PROBLEM = """
name = "{name}"
[robot]
name = "snake_monster"
[terrain]
generator = "gap"
length = 2.0
width = 1.2
start_x = 0.6
gap_width = {gap}
[costmap]
model = "default"
[start]
x = 0.0
y = 0.0
[goal]
x = {goal}
y = 0.0
tolerance = 0.1
[planner]
stride = 0.22
"""


def write_problem(tmp_path, name="cli", gap=0.06, goal=1.15):
    path = tmp_path / f"{name}.toml"
    path.write_text(PROBLEM.format(name=name, gap=gap, goal=goal))
    return path


def test_footsteps_writes_plan_terrain_and_picture(tmp_path, capsys):
    """A plannable problem exits 0 and writes plan.json (pointing at terrain.npz), the terrain
    and a PNG of the plan."""
    out = tmp_path / "out"
    assert main(["footsteps", str(write_problem(tmp_path)), "--out", str(out), "--quiet"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "plan.png", "terrain.npz"]
    plan = FootstepPlan.load(out / "plan.json")
    assert plan.terrain == "terrain.npz" and plan.robot == "snake_monster"
    terrain = load_terrain(out / plan.terrain)
    last = plan.phases[-1].footholds
    assert last[:, 2] == pytest.approx(terrain.height(last[:, 0], last[:, 1]))
    assert (last[:, 0] > 0.66).all()  # every foot crossed the 6 cm gap
    with Image.open(out / "plan.png") as image:
        assert image.size[0] > 800 and np.asarray(image).std() > 10
    assert "phases" in capsys.readouterr().out


def test_unreachable_goal_exits_nonzero_with_a_picture(tmp_path, capsys):
    """Behind a 0.5 m trench: exit status 3, a message saying how far the search got, the
    furthest state drawn, and no plan file."""
    out = tmp_path / "out"
    problem = write_problem(tmp_path, "far", gap=0.5, goal=1.4)
    assert main(["footsteps", str(problem), "--out", str(out), "--quiet"]) == 3
    err = capsys.readouterr().err
    assert "furthest state" in err and "% of the way" in err and "search_failed.png" in err
    assert sorted(p.name for p in out.iterdir()) == ["search_failed.png"]


def test_goal_off_the_map_is_an_error(tmp_path, capsys):
    """A goal off the map is reported with the map extent and a non-zero exit."""
    problem = write_problem(tmp_path, "off", goal=9.0)
    assert main(["footsteps", str(problem), "--out", str(tmp_path / "o"), "--quiet"]) != 0
    assert "off the" in capsys.readouterr().err


def test_bad_problem_key_is_one_clear_line(tmp_path, capsys):
    """An unknown key in the problem file exits 2 naming the key; nothing is written."""
    problem = write_problem(tmp_path)
    problem.write_text(problem.read_text() + "\n[gait]\nstep_heigth = 0.05\n")
    assert main(["footsteps", str(problem), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "gait.step_heigth" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_terrain_option_replaces_the_problem_terrain(tmp_path):
    """--terrain FILE plans on that height map, and terrain.npz is a copy of it."""
    from hexopt.io.terrain_file import save_terrain
    from hexopt.terrain import make_terrain

    steps = make_terrain("stairs", length=2.0, riser=0.03, n_steps=2)
    save_terrain(steps, tmp_path / "steps.npz")
    out = tmp_path / "out"
    args = ["footsteps", str(write_problem(tmp_path)), "--terrain", str(tmp_path / "steps.npz")]
    assert main([*args, "--out", str(out), "--quiet"]) == 0
    assert np.array_equal(load_terrain(out / "terrain.npz").heights, steps.heights)
    plan = FootstepPlan.load(out / "plan.json")
    assert plan.phases[-1].footholds[:, 2].max() == pytest.approx(0.06)
