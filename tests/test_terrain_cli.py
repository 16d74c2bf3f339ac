import numpy as np
import pytest
from PIL import Image

from hexopt.cli import main
from hexopt.commands.terrain import parse_params
from hexopt.errors import ConfigError
from hexopt.features import template_bank
from hexopt.features.plot import plot_templates
from hexopt.io.terrain_file import load_terrain
from hexopt.terrain import make_terrain
from hexopt.viz.terrain import plot_terrain


def is_png(path, min_size=(400, 300)):
    with Image.open(path) as image:
        return image.format == "PNG" and image.size >= min_size


@pytest.mark.parametrize("name", ["stairs", "jacksboro"])
def test_plot_terrain_writes_a_png(tmp_path, name):
    """plot_terrain writes one PNG (long and square maps) and nothing else."""
    path = plot_terrain(make_terrain(name), tmp_path / "t.png")
    assert is_png(path)
    assert [p.name for p in tmp_path.iterdir()] == ["t.png"]


def test_plot_templates_draws_the_whole_bank(tmp_path):
    """plot_templates writes one figure for all 115 templates."""
    assert is_png(plot_templates(template_bank("115"), tmp_path / "bank.png"), (1500, 1000))


def test_cli_show_make_list_templates(tmp_path, capsys):
    """The terrain sub-commands write what they say and exit 0."""
    assert main(["terrain", "list"]) == 0
    assert "stepping_stones:" in capsys.readouterr().out
    png = tmp_path / "s.png"
    assert main(["terrain", "show", "stairs", "-p", "riser=0.05", "--out", str(png)]) == 0
    assert is_png(png)
    npz = tmp_path / "g.npz"
    assert main(["terrain", "make", "gap", "-p", "gap_width=0.2", "--out", str(npz)]) == 0
    assert "gap_width=0.2" in load_terrain(npz).name
    assert main(["terrain", "show", str(npz), "--out", str(tmp_path / "g.png")]) == 0
    assert main(["terrain", "templates", "--bank", "51", "--out", str(tmp_path / "b.png")]) == 0


def test_cli_shows_an_image_terrain(tmp_path):
    """An image terrain is shown given its resolution and height range."""
    Image.fromarray(np.random.default_rng(0).integers(0, 255, (30, 40), dtype=np.uint8)).save(
        tmp_path / "m.png"
    )
    args = ["terrain", "show", str(tmp_path / "m.png"), "--out", str(tmp_path / "v.png")]
    assert main([*args, "--resolution", "0.01", "--height-range", "0", "0.05"]) == 0
    assert main(args) == 2  # resolution missing


@pytest.mark.parametrize(
    "argv, message",
    [
        (["terrain", "show", "lava"], "unknown terrain 'lava'"),
        (["terrain", "show", "stairs", "-p", "rise=1"], "not a parameter"),
        (["terrain", "show", "rubble", "-p", "rock_size=-1"], "rock_size=-1"),
        (["terrain", "make", "flat", "-p", "novalue"], "key=value"),
    ],
)
def test_cli_errors_are_one_line_and_write_nothing(tmp_path, capsys, argv, message):
    """Bad names or parameters exit 2 with one clear error line and leave no output file."""
    out = tmp_path / ("x.npz" if argv[1] == "make" else "x.png")
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.startswith("hexopt: error:")
    assert list(tmp_path.iterdir()) == []


def test_parse_params_literals():
    """-p values are Python literals (numbers, lists, booleans) or plain strings."""
    assert parse_params(["a=1", "b=0.5", "c=[1, 2]", "d=word"]) == {
        "a": 1,
        "b": 0.5,
        "c": [1, 2],
        "d": "word",
    }
    with pytest.raises(ConfigError):
        parse_params(["=3"])
