import pytest

from hexopt.errors import ConfigError, ProblemFileError
from hexopt.footsteps.options import PlannerOptions


@pytest.mark.parametrize(
    "field, value",
    [
        ("beam_width", 0),
        ("beam_width", 2.5),
        ("max_foothold_cost", 1.5),
        ("stability_margin", 0.0),
        ("stride", -0.1),
        ("advance_fractions", ()),
        ("advance_fractions", (1.2,)),
        ("w_foothold", -1.0),
        ("refine_body", "yes"),
        ("reserve", -1),
    ],
)
def test_bad_planner_options_are_rejected(field, value):
    """Out-of-range or mistyped planner options raise a ConfigError naming the field."""
    with pytest.raises(ConfigError, match=f"planner.{field}"):
        PlannerOptions(**{field: value})


def test_table_round_trip():
    """Options written with to_dict read back equal through from_dict (TOML lists → tuples)."""
    options = PlannerOptions(beam_width=6, stride=0.2, lateral_offsets=(0.0, 0.3))
    assert PlannerOptions.from_dict(options.to_dict(), "p.toml") == options


def test_unknown_planner_key():
    """An unknown [planner] key is a ProblemFileError listing the accepted keys."""
    with pytest.raises(ProblemFileError, match="planner.beamwidth") as info:
        PlannerOptions.from_dict({"beamwidth": 3}, "p.toml")
    assert "beam_width" in info.value.hint
