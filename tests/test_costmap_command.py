"""Tests of ``hexopt costmap``: outputs, their contents, and clean failures."""

import numpy as np

from hexopt.cli import main
from hexopt.learning import CostMap


def test_costmap_command_writes_npz_and_png(tmp_path, capsys):
    """`hexopt costmap NAME --out DIR` writes costmap.npz on the terrain grid and a PNG."""
    out = tmp_path / "out"
    code = main(["costmap", "rubble", "-p", "length=0.6", "-p", "width=0.4", "--out", str(out)])
    assert code == 0
    cm = CostMap.load(out / "costmap.npz")
    assert cm.cost.shape == cm.terrain.shape == (41, 61)
    assert (out / "costmap.png").stat().st_size > 10_000
    assert "costmap.npz" in capsys.readouterr().out


def test_costmap_command_with_the_oracle_and_a_terrain_file(tmp_path):
    """--model oracle works on a terrain .npz file and stores the oracle's name."""
    from hexopt.io.terrain_file import save_terrain
    from hexopt.terrain import make_terrain

    path = save_terrain(make_terrain("steps", length=0.5, width=0.3), tmp_path / "t.npz")
    assert main(["costmap", str(path), "--model", "oracle", "--out", str(tmp_path / "o")]) == 0
    cm = CostMap.load(tmp_path / "o" / "costmap.npz")
    assert cm.model_name == "oracle" and np.any(cm.cost[cm.valid] > 0.5)


def test_costmap_command_fails_cleanly_without_partial_output(tmp_path, capsys):
    """Unknown terrain, bad model file, wrong resolution: one error line, no output folder."""
    out = tmp_path / "never"
    assert main(["costmap", "no_such_terrain", "--out", str(out)]) != 0
    assert main(["costmap", "flat", "--model", str(tmp_path / "x.json"), "--out", str(out)]) != 0
    assert main(["costmap", "flat", "-p", "resolution=0.02", "--out", str(out)]) != 0
    err = capsys.readouterr().err
    assert "unknown terrain" in err and "not found" in err and "resolution" in err
    assert not out.exists()
