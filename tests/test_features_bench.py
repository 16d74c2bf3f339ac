import argparse
import importlib.util

from hexopt.paths import benchmarks_dir


def load_bench():
    path = benchmarks_dir() / "bench_features.py"
    spec = importlib.util.spec_from_file_location("bench_features_under_test", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bench_features_runs_small_and_agrees_with_the_loop():
    """The benchmark runs end to end on a tiny map; its loop baseline matches feature_map."""
    bench = load_bench()
    parser = argparse.ArgumentParser()
    bench.add_arguments(parser)
    args = parser.parse_args(["--size", "40", "--repeats", "1", "--sample", "20", "--no-memory"])
    result = bench.run(args)
    assert result["max_abs_diff_vs_loop"] < 1e-5
    for key in ("feature_map_s", "bare_gemm_s", "per_patch_loop_scaled_s", "ratio_to_gemm"):
        assert result[key] > 0
    assert "memory" not in result
