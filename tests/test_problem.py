from pathlib import Path

import numpy as np
import pytest

from hexopt.errors import InputFileError, ProblemFileError
from hexopt.io.terrain_file import save_terrain
from hexopt.paths import problems_dir
from hexopt.pipeline.problem import load_problem
from hexopt.terrain import make_terrain

SHIPPED = sorted(problems_dir().glob("*.toml"))
MINIMAL = """
name = "t"
[robot]
name = "snake_monster"
[terrain]
generator = "flat"
length = 2.0
[start]
x = 0.0
y = 0.0
[goal]
x = 1.0
y = 0.0
"""


def write(tmp_path, text, name="p.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_every_required_problem_is_shipped():
    """problems/ ships flat, rough, stairs, stepping stones, gap, slope, rubble, default, DEM."""
    names = {p.stem for p in SHIPPED}
    required = {"flat", "rough", "stairs", "stepping_stones", "gap", "slope", "rubble"}
    assert required | {"default", "real_dem"} <= names


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_problems_load_and_leave_margin(path):
    """Every shipped problem parses, builds its terrain, and start and goal lie well on the map."""
    problem = load_problem(path)
    hm = problem.build_terrain()
    for x, y in [(problem.start.x, problem.start.y), (problem.goal.x, problem.goal.y)]:
        assert hm.contains(x, y, margin=0.4)
    assert 1.0 <= np.hypot(problem.goal.x - problem.start.x, problem.goal.y) <= 1.6


def test_defaults_fill_optional_sections(tmp_path):
    """Only robot, terrain, start and goal are required; the rest takes documented defaults."""
    problem = load_problem(write(tmp_path, MINIMAL))
    assert problem.costmap_model == "default"
    assert problem.gait.type == "tripod" and problem.planner.beam_width >= 1
    assert problem.goal.tolerance == 0.1 and problem.goal.yaw is None
    assert problem.output_dir == Path("out/t")
    assert problem.robot.spec == "snake_monster"


@pytest.mark.parametrize(
    "edit, key",
    [
        ("[goal]\nx = 1.0\ny = 0.0\ntolerence = 0.1", "goal.tolerence"),
        ("[planner]\nbeam = 3", "planner.beam"),
        ("[gait]\ntype = 'gallop'", "gait.type"),
        ("[start]\nx = 'zero'\ny = 0.0", "start.x"),
        ("[terrain]\ngenerator = 'flat'\nlenght = 2.0", "terrain.lenght"),
        ("[terrain]\ngenerator = 'moon'", "terrain.generator"),
        ("[costmap]\nmodel = 'default'\nkind = 1", "costmap.kind"),
        ("[output]\nfolder = 'x'", "output.folder"),
        ("[robot]\nname = 'snake_monster'\nmass = 3", "robot.mass"),
        ("colour = 'red'", "colour"),
    ],
)
def test_bad_keys_and_types_name_the_key(tmp_path, edit, key):
    """Unknown keys and wrong types are ProblemFileErrors naming the file and the key."""
    sections = {}
    for block in MINIMAL.strip().split("\n["):
        head = block if block.startswith("name") else "[" + block
        sections[head.split("\n")[0]] = head
    head = edit.split("\n")[0]
    if head.startswith("["):
        sections[head] = edit
        text = "\n".join(sections.values())
    else:
        text = edit + "\n" + MINIMAL
    with pytest.raises(ProblemFileError) as info:
        load_problem(write(tmp_path, text))
    assert info.value.key == key and str(tmp_path) in info.value.message


def test_trajopt_table_goes_to_trajopt_options(tmp_path):
    """The [trajopt] table is validated by TrajoptOptions; its unknown keys are errors too."""
    with pytest.raises(ProblemFileError, match="knots"):
        load_problem(write(tmp_path, MINIMAL + "[trajopt]\nknots = 3\n"))


def test_missing_section_and_bad_toml(tmp_path):
    """A missing required section or broken TOML is a ProblemFileError; a missing file too."""
    with pytest.raises(ProblemFileError, match=r"\[goal\]"):
        load_problem(write(tmp_path, MINIMAL.split("[goal]")[0]))
    with pytest.raises(ProblemFileError, match="TOML"):
        load_problem(write(tmp_path, "name = \n"))
    with pytest.raises(InputFileError):
        load_problem(tmp_path / "nope.toml")


def test_terrain_file_is_relative_to_the_problem(tmp_path):
    """terrain.file is read relative to the problem file's folder; --terrain overrides it."""
    hm = make_terrain("steps", length=1.5, seed=3)
    (tmp_path / "maps").mkdir()
    save_terrain(hm, tmp_path / "maps" / "m.npz")
    text = MINIMAL.replace('generator = "flat"\nlength = 2.0', 'file = "maps/m.npz"')
    problem = load_problem(write(tmp_path, text))
    assert np.array_equal(problem.build_terrain().heights, hm.heights)
    other = make_terrain("flat", length=1.0)
    save_terrain(other, tmp_path / "o.npz")
    assert problem.with_terrain_file(tmp_path / "o.npz").build_terrain().shape == other.shape


def test_bad_terrain_parameter_is_a_problem_error(tmp_path):
    """A terrain parameter out of range surfaces as a ProblemFileError when the map is built."""
    problem = load_problem(write(tmp_path, MINIMAL.replace("length = 2.0", "length = -2.0")))
    with pytest.raises(ProblemFileError, match="length"):
        problem.build_terrain()
