"""Tests of the documentation: the site builds without warnings and the references are complete."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from hexopt.paths import REPO_ROOT

DOCS = REPO_ROOT / "docs"


def nav_pages(nav: list) -> list[str]:
    pages: list[str] = []
    for entry in nav:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        pages += nav_pages(value) if isinstance(value, list) else [value]
    return pages


@pytest.fixture(scope="module")
def config() -> dict:
    return yaml.safe_load((REPO_ROOT / "mkdocs.yml").read_text())


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site built by `mkdocs build --strict` (which fails on any warning)."""
    out = tmp_path_factory.mktemp("site")
    result = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert "WARNING" not in result.stderr, result.stderr
    return out


def test_mkdocs_builds_strict_without_warnings(site):
    """`mkdocs build --strict` succeeds, prints no warning, and fills every table marker."""
    assert (site / "index.html").is_file()
    html = (site / "reference" / "problem-file" / "index.html").read_text()
    assert "hexopt-table" not in html
    assert not (site / "_hooks").exists()


def test_every_page_is_in_the_nav(config):
    """Every Markdown page under docs/ is in the navigation; every nav entry exists."""
    pages = set(nav_pages(config["nav"]))
    on_disk = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    assert on_disk == pages, sorted(on_disk ^ pages)


def documented_keys(page: str) -> set[str]:
    return set(re.findall(r"`([a-z_][a-z0-9_.]*)`", (DOCS / "reference" / page).read_text()))


def built_text(site: Path, page: str) -> str:
    """The text of a built page, tags stripped, code spans kept as `name`."""
    html = (site / "reference" / page / "index.html").read_text()
    html = re.sub(r"<code>(.*?)</code>", r"`\1`", html)
    return re.sub(r"<[^>]+>", " ", html)


def test_problem_reference_lists_every_key(site):
    """Every section, option field, cost weight and terrain generator parameter is documented."""
    from hexopt.footsteps.options import PlannerOptions
    from hexopt.gait.options import GaitOptions
    from hexopt.pipeline.problem import SECTIONS, TOP_KEYS
    from hexopt.pipeline.terrain_spec import FILE_KEYS
    from hexopt.terrain import terrain_names, terrain_parameters
    from hexopt.trajopt.options import CostWeights, TrajoptOptions, VariableScales

    text = built_text(site, "problem-file").replace("&quot;", '"')
    keys = set(re.findall(r"`([a-z_][a-z0-9_.]*)`", text))
    for section in SECTIONS:
        assert f"[{section}]" in text, section
    expected = (
        (set(TOP_KEYS) - set(SECTIONS)) | set(FILE_KEYS) | {"file", "generator", "model", "dir"}
    )
    for options in (GaitOptions, PlannerOptions, TrajoptOptions, CostWeights, VariableScales):
        expected |= {f.name for f in dataclasses.fields(options)}
    for name in terrain_names():
        expected |= {name, *terrain_parameters(name)}
    missing = sorted(k for k in expected if k not in keys and f"`{k}`" not in text)
    assert not missing, f"undocumented problem-file keys: {missing}"


def test_trajectory_reference_lists_every_array(tmp_path):
    """Every array that write_trajectory puts in a trajectory.npz is documented."""
    from hexopt.io.trajectory_file import Trajectory, TrajectoryGrid, write_trajectory
    from hexopt.terrain import HeightMap

    n, nf = 3, 2
    grid = TrajectoryGrid(
        t=np.arange(n, dtype=float),
        q=np.zeros((n, 9)),
        v=np.zeros((n, 8)),
        a=np.zeros((n, 8)),
        tau=np.zeros((n, 2)),
        forces=np.zeros((n, nf, 3)),
        contact=np.ones((n, nf), dtype=bool),
        feet=np.zeros((n, nf, 3)),
        com=np.zeros((n, 3)),
        footholds=np.zeros((n, nf, 3)),
    )
    trajectory = Trajectory(
        knots=grid,
        dense=grid,
        joint_names=("j1", "j2"),
        foot_names=("f1", "f2"),
        robot="r",
        robot_urdf="r.urdf",
        terrain=HeightMap(np.zeros((3, 3)), 0.1),
        mu=0.8,
        solver={"status": "x", "iterations": 3},
    )
    path = write_trajectory(tmp_path / "trajectory.npz", trajectory)
    with np.load(path) as data:
        names = set(data.files)
    keys = documented_keys("trajectory-file.md")
    missing = sorted(
        name
        for name in names
        if name.removeprefix("dense_") not in keys and not name.startswith("solver_")
    )
    assert not missing, f"undocumented trajectory arrays: {missing}"
    assert "solver_*" in (DOCS / "reference" / "trajectory-file.md").read_text()


def test_output_reference_lists_every_output_file():
    """Every file hexopt plan may write is described in the output-file reference."""
    from hexopt.pipeline import OUTPUT_FILES

    text = (DOCS / "reference" / "trajectory-file.md").read_text()
    assert [f for f in OUTPUT_FILES if f"`{f}`" not in text] == []


def test_cli_reference_lists_every_plan_option():
    """Every option of `hexopt plan --help` appears in the command-line reference."""
    from hexopt.cli import build_parser

    parser = build_parser()
    plan = parser._subparsers._group_actions[0].choices["plan"]
    flags = {s for a in plan._actions for s in a.option_strings if s.startswith("--")}
    text = (DOCS / "reference" / "cli.md").read_text()
    assert sorted(f for f in flags - {"--help"} if f"`{f}" not in text) == []


def test_api_reference_documents_every_exported_name(site):
    """Every name `hexopt` exports from hexopt.api has its generated reference entry (a
    mkdocstrings `:::` directive by its defining module) and the built page holds its docstring."""
    import inspect

    import hexopt
    import hexopt.api

    pages = sorted((DOCS / "reference" / "api").glob("*.md"))
    text = "\n".join(p.read_text() for p in pages)
    html = "\n".join(
        (
            site / "reference" / "api" / ("" if p.stem == "index" else p.stem) / "index.html"
        ).read_text()
        for p in pages
    )
    words = " ".join(re.sub(r"<[^>]+>", "", html).split())
    for name in hexopt.api.__all__:
        obj = getattr(hexopt, name)
        assert f"::: {obj.__module__}.{obj.__qualname__}\n" in text, name
        summary = re.sub(r":[a-z]+:|`|~", "", inspect.getdoc(obj).splitlines()[0])
        assert " ".join(summary.split()[:4]) in words, name
