"""The terrain-family benchmark runs end to end on one level and one seed."""

import argparse
import importlib.util

import pytest

from hexopt.paths import benchmarks_dir


def load_bench():
    path = benchmarks_dir() / "bench_terrains.py"
    spec = importlib.util.spec_from_file_location("bench_terrains_under_test", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_bench_terrains_scores_a_level_and_writes_its_table(tmp_path):
    """One trench level, one seed: accuracies in [0, 1], a search verdict, a Markdown table."""
    bench = load_bench()
    parser = argparse.ArgumentParser()
    bench.add_arguments(parser)
    table = tmp_path / "table.md"
    args = parser.parse_args(["--levels", "trench 12", "--seeds", "1", "--markdown", str(table)])
    result = bench.run(args)
    (row,) = result["rows"]
    assert 0 <= row["safe_accepted"] <= 1 and 0 <= row["hole_rejected"] <= 1
    assert row["search_success"] in (0.0, 1.0)
    assert "trench 12 cm" in table.read_text()


def test_every_level_names_a_family_and_valid_parameters():
    """Each level's pinned parameters are accepted by its family (a tiny map is drawn)."""
    from hexopt.terrain.families import make_family

    bench = load_bench()
    for family, pinned in bench.LEVELS.values():
        make_family(family, 0, length=1.0, width=0.6, **pinned)


def test_default_seeds_are_the_held_out_ones():
    """The benchmark scores, by default, seeds the default recipe never trains on."""
    from hexopt.learning.training import FAMILY_MAPS, HELD_OUT_SEED

    bench = load_bench()
    parser = argparse.ArgumentParser()
    bench.add_arguments(parser)
    assert parser.parse_args([]).first_seed == HELD_OUT_SEED
    assert max(FAMILY_MAPS.values()) <= HELD_OUT_SEED  # training seeds are 0 ... n - 1
