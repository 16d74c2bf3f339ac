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
