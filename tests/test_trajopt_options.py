import pytest

from hexopt.errors import ConfigError, ProblemFileError
from hexopt.trajopt.options import CostWeights, TrajoptOptions


def test_defaults_are_valid_and_roundtrip():
    """Default options validate and survive to_dict/from_dict unchanged."""
    options = TrajoptOptions()
    assert options.solver == "ipopt" and options.dynamics == "full"
    assert TrajoptOptions.from_dict(options.to_dict()) == options


def test_from_dict_reads_nested_weights():
    """A nested weights table sets the named weights and keeps the others at default."""
    options = TrajoptOptions.from_dict({"knots_per_phase": 4, "weights": {"torque": 2}})
    assert options.knots_per_phase == 4
    assert options.weights.torque == 2.0
    assert options.weights.posture == CostWeights().posture


@pytest.mark.parametrize(
    ("table", "key"),
    [
        ({"solvr": "ipopt"}, "trajopt.solvr"),
        ({"solver": "snopt"}, "trajopt.solver"),
        ({"knots_per_phase": 1}, "trajopt.knots_per_phase"),
        ({"knots_per_phase": 3.0}, "trajopt.knots_per_phase"),
        ({"rest_at_ends": 1}, "trajopt.rest_at_ends"),
        ({"tau_scale": 0.0}, "trajopt.tau_scale"),
        ({"clearance": "2cm"}, "trajopt.clearance"),
        ({"weights": {"torqe": 1.0}}, "trajopt.weights.torqe"),
        ({"weights": {"torque": -1.0}}, "trajopt.weights.torque"),
        ({"mu": True}, "trajopt.mu"),
        ({"linear_solver_ordering": "nested"}, "trajopt.linear_solver_ordering"),
        ({"linear_solver_scaling": "mc64"}, "trajopt.linear_solver_scaling"),
        ({"linear_solver_threads": -1}, "trajopt.linear_solver_threads"),
        ({"linear_solver_threads": 1.0}, "trajopt.linear_solver_threads"),
    ],
)
def test_bad_tables_name_the_key(table, key):
    """Unknown keys, wrong types and out-of-range values raise ProblemFileError naming the key."""
    with pytest.raises(ProblemFileError) as info:
        TrajoptOptions.from_dict(table, source="p.toml")
    assert info.value.key == key
    assert "p.toml" in str(info.value)


def test_direct_construction_validates():
    """Constructing the dataclass directly with a bad value raises ConfigError with a hint."""
    with pytest.raises(ConfigError) as info:
        TrajoptOptions(friction="square")
    assert info.value.field == "friction" and "pyramid" in info.value.hint
    with pytest.raises(ConfigError):
        TrajoptOptions().with_(clearance_ramp=0.7)


@pytest.mark.parametrize(("name", "code"), [("amd", 0), ("qamd", 6), ("auto", 7)])
def test_ordering_reaches_ipopt_as_mumps_pivot_order(name, code):
    """linear_solver_ordering is passed to IPOPT as MUMPS's pivot-order code."""
    from types import SimpleNamespace

    from hexopt.trajopt.backends import backend_for

    options = TrajoptOptions(linear_solver_ordering=name)
    backend = backend_for(options)
    settings = backend.settings(SimpleNamespace(derivatives=None), options)
    assert backend.plugin == "ipopt"
    assert settings["ipopt"]["mumps_pivot_order"] == code


@pytest.mark.parametrize(("name", "codes"), [("none", (0, 0)), ("auto", (77, 7))])
def test_scaling_reaches_ipopt_as_mumps_scaling(name, codes):
    """linear_solver_scaling is passed to IPOPT as MUMPS's two scaling codes."""
    from types import SimpleNamespace

    from hexopt.trajopt.backends import backend_for

    options = TrajoptOptions(linear_solver_scaling=name)
    ipopt = backend_for(options).settings(SimpleNamespace(derivatives=None), options)["ipopt"]
    assert (ipopt["mumps_scaling"], ipopt["mumps_permuting_scaling"]) == codes
