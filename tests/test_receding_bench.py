import json

import pytest

from hexopt.cli import main


@pytest.mark.benchmark
def test_bench_receding_reports_both_modes_and_ratios_against_the_shortest_route(tmp_path):
    """`hexopt bench receding` on 0.2 and 0.4 m routes: both modes converge and verify, the
    windows' seams hold, and each mode's ratios are against its own shortest route (1.0 there,
    distance ratio 2.0 for the longer)."""
    out = tmp_path / "bench.json"
    code = main(["bench", "receding", "--lengths", "0.2,0.4", "--window-phases", "3",
                 "--overlap-phases", "1", "--json", str(out)])  # fmt: skip
    assert code == 0
    result = json.loads(out.read_text())
    runs = result["runs"]
    assert {(r["mode"], r["length_m"]) for r in runs} == {
        (m, x) for m in ("one-shot", "windows") for x in (0.2, 0.4)
    }
    assert all(r["converged"] and r["verified"] for r in runs), runs
    assert all(r["seams_passed"] and len(r["windows"]) >= 2 for r in runs if r["mode"] == "windows")
    ratios = {(r["mode"], r["length_m"]): r for r in result["ratios"]}
    assert ratios[("windows", 0.2)]["optimize_cpu_s_ratio"] == 1.0
    assert ratios[("one-shot", 0.4)]["distance_ratio"] == 2.0
    assert result["machine"]["nproc"] >= 1


@pytest.mark.benchmark
def test_a_solve_past_the_cpu_cap_is_reported_capped_not_as_a_result(tmp_path):
    """With a 1 s CPU cap the one-shot solve is stopped and reported as capped, without times."""
    out = tmp_path / "bench.json"
    code = main(["bench", "receding", "--lengths", "0.4", "--modes", "one-shot",
                 "--max-cpu", "1", "--json", str(out)])  # fmt: skip
    assert code == 0
    (run,) = json.loads(out.read_text())["runs"]
    assert "capped" in run and "solve_s" not in run
