"""Tests of the report's experiments: split hygiene, intervals, tables and their files."""

import csv

import numpy as np
import pytest

from hexopt.cli import main
from hexopt.errors import ConfigError, HexoptError
from hexopt.learning.datasets import check_disjoint
from hexopt.learning.experiments import (
    ExperimentConfig,
    check_split,
    make_split,
    table1,
    wilson_interval,
)
from hexopt.learning.seed_tables import run_seed_tables

SMALL = ExperimentConfig(
    incoming=(10, 30),
    test_small=20,
    test_large=100,
    n_trees=8,
    node_sizes=(5, 1),
    forest_incoming=30,
)


@pytest.fixture(scope="module")
def split():
    return make_split(SMALL)


def test_test_sets_have_the_asked_sizes_and_come_from_both_dems(split):
    """20 and test_large patches, half of the large set from each DEM, disjoint from training."""
    assert len(split.test_small) == 20 and len(split.test_large) == 100
    assert set(split.test_large.sources) == {"jacksboro", "topobathy"}
    assert np.sum(split.test_large.sources == "jacksboro") == 50
    check_split(split.incoming, [split.test_small, split.test_large], split.heightmaps)
    check_disjoint(split.test_small, split.test_large)


def test_leaked_test_patch_is_detected(split):
    """A training set containing a test patch, or overlapping it, fails the split check."""
    leaked = split.incoming + split.test_small.subset(np.array([0]))
    with pytest.raises(HexoptError, match="training set"):
        check_split(leaked, [split.test_small], split.heightmaps)
    # Neighbour of a test cell: a different cell, but its patch overlaps the test patch.
    neighbour = split.test_small.subset(np.array([0]))
    shifted = type(neighbour)(
        neighbour.patches + 1e-3,
        neighbour.labels,
        neighbour.costs,
        neighbour.sources,
        neighbour.cells + np.array([[0, 1]]),
        neighbour.resolution,
    )
    with pytest.raises(HexoptError, match="under both"):
        check_split(split.incoming + shifted, [split.test_small], split.heightmaps)


def test_wilson_interval_contains_the_estimate_and_narrows_with_n():
    """The 95 % interval contains k/n, lies in [0, 1] and shrinks as n grows."""
    for k, n in ((0, 20), (17, 20), (20, 20), (850, 1000)):
        low, high = wilson_interval(k, n)
        assert 0 <= low <= k / n <= high <= 1
    assert np.diff(wilson_interval(15, 20)) > np.diff(wilson_interval(750, 1000))
    # Known value: 8/10 → [0.490, 0.943] (Wilson 1927, z = 1.96).
    np.testing.assert_allclose(wilson_interval(8, 10), (0.4902, 0.9433), atol=5e-4)


def test_table1_rows_follow_the_protocol(split):
    """One row per bank × incoming size; training = templates + incoming; accuracies in [0, 1]."""
    rows, models = table1(split, SMALL)
    assert [(r["features"], r["incoming"]) for r in rows] == [
        (51, 10),
        (51, 30),
        (115, 10),
        (115, 30),
    ]
    for row in rows:
        assert row["n_train"] == row["features"] + row["incoming"]
        for key in ("template_acc", "incoming_acc", "train_acc", "test20_acc", "test_large_acc"):
            assert 0.0 <= row[key] <= 1.0
        assert row["test_large_ci_low"] <= row["test_large_acc"] <= row["test_large_ci_high"]
        assert row["solver_status"] == "optimal"
    total = rows[0]
    mix = (51 * total["template_acc"] + 10 * total["incoming_acc"]) / 61
    assert total["train_acc"] == pytest.approx(mix)


def test_seed_tables_write_markdown_csv_figure_and_json(tmp_path):
    """seed-tables writes both tables as Markdown and CSV, Figure 9 and a JSON record."""
    record = run_seed_tables(SMALL, tmp_path, progress=False)
    assert "figure9.png" in record["files"]
    for name in (
        "table1.md",
        "table1.csv",
        "table2.md",
        "table2.csv",
        "figure9.png",
        "tables.md",
        "seed_tables.json",
    ):
        assert (tmp_path / name).stat().st_size > 0
    with open(tmp_path / "table2.csv") as stream:
        rows = list(csv.DictReader(stream))
    # templates only: classifier; + incoming: classifier and regressor; × node sizes × banks
    assert len(rows) == len(record["table2"]) == 3 * 2 * 2
    assert {r["task"] for r in rows} == {"classifier", "regressor"}
    assert "test acc. (20)" in (tmp_path / "table1.md").read_text()
    assert "Wilson" in (tmp_path / "tables.md").read_text()


def test_bad_settings_are_config_errors(tmp_path):
    """An unknown bank, an odd large test set or more test patches than cells are errors."""
    with pytest.raises(ConfigError, match="banks"):
        ExperimentConfig(banks=("64",))
    with pytest.raises(ConfigError, match="even"):
        ExperimentConfig(test_large=101)
    with pytest.raises(ConfigError, match="more test patches"):
        make_split(ExperimentConfig(test_large=20_000))


def test_experiments_command_runs_the_tables(tmp_path, capsys):
    """`hexopt experiments seed-tables` prints the tables, the spread over seeds, and writes."""
    args = ["experiments", "seed-tables", "--out", str(tmp_path), "--n-trees", "3"]
    assert main([*args, "--test-large", "60", "--no-figure", "--repeat-seeds", "2"]) == 0
    out = capsys.readouterr().out
    assert "Table 1" in out and "Table 2" in out and "Over seeds 0–1" in out
    assert (tmp_path / "table1.csv").exists() and not (tmp_path / "figure9.png").exists()
    with open(tmp_path / "seeds.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 6 + 12 and all(r["seeds"] == "2" for r in rows)
    assert all(float(r["min_acc"]) <= float(r["mean_acc"]) <= float(r["max_acc"]) for r in rows)


@pytest.mark.slow
def test_full_seed_tables_with_report_settings(tmp_path):
    """The report-sized run (1000 trees, 1000 test patches) completes and beats chance."""
    record = run_seed_tables(ExperimentConfig(), tmp_path, progress=False)
    majority = record["baselines"]["test_large"]["majority_acc"]
    best = max(r["test_large_acc"] for r in record["table1"] + record["table2"])
    assert best > majority
