import pytest

from hexopt.cli import main


@pytest.mark.benchmark
def test_bench_trajopt_reports_levers_as_ratios_and_the_peer_figure(tmp_path, capsys):
    """`hexopt bench trajopt` on a one-step walk: every lever converges and verifies, its ratios
    are against the first lever (1.0 for itself), and the quoted Crocoddyl figure is printed."""
    import json

    out = tmp_path / "bench.json"
    code = main(["bench", "trajopt", "--steps", "1", "--rounds", "1", "--levers",
                 "sx:exact,compiled:exact", "--json", str(out)])  # fmt: skip
    assert code == 0
    result = json.loads(out.read_text())
    levers = result["ipopt_levers"]
    assert [lv["lever"] for lv in levers] == ["sx:exact", "compiled:exact"]
    assert all(lv["all_converged_and_verified"] for lv in levers)
    assert result["ipopt_ratios"][0]["solve_cpu_s"] == 1.0
    assert result["ipopt_ratios"][1]["iterations"] == pytest.approx(1.0, abs=0.2)
    assert "not run" in result["peer_reference"]["source"]
    assert "Crocoddyl" in capsys.readouterr().err


def test_lever_changes_set_options_and_nested_tables():
    """A lever ``KERNELS:HESSIAN:KEY=VALUE...`` sets those [trajopt] options; a dotted key sets
    one field of a nested table; a bad value is the options' own error naming the key."""
    import argparse
    import importlib.util

    from hexopt.errors import ProblemFileError
    from hexopt.paths import benchmarks_dir

    spec = importlib.util.spec_from_file_location(
        "bench_trajopt", benchmarks_dir() / "bench_trajopt.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    args = argparse.Namespace(knots_per_phase=4, max_iter=300, sqp_max_iter=30)
    lever = "sx:gauss_newton:linear_solver_threads=0:variable_scales.force=0.5"
    options = bench._options("ipopt", lever, args)
    assert (options.kernels, options.hessian) == ("sx", "gauss_newton")
    assert options.linear_solver_threads == 0
    assert options.variable_scales.force == 0.5
    assert options.variable_scales.acceleration == 10.0
    with pytest.raises(ProblemFileError) as info:
        bench._options("ipopt", "compiled:exact:variable_scales.force=-1", args)
    assert info.value.key == "trajopt.variable_scales.force"
