import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hexopt.errors import ConfigError, ProblemFileError
from hexopt.gait import Gait, GaitOptions, leg_layout, make_gait

# A hexapod layout in an order that is NOT front-to-back, so nothing relies on index order.
LEGS = ("rm", "lf", "rr", "lm", "rf", "lr")
HIPS = np.array(
    [[0.0, -0.1, 0], [0.2, 0.1, 0], [-0.2, -0.1, 0], [0.0, 0.1, 0], [0.2, -0.1, 0], [-0.2, 0.1, 0]]
)
NEIGHBOURS = [{"lf", "lm"}, {"lm", "lr"}, {"rf", "rm"}, {"rm", "rr"}]


def gait(kind, **kw):
    return make_gait(GaitOptions(type=kind, **kw), LEGS, HIPS)


def test_layout_sorts_sides_front_to_back():
    """Left legs have y > 0, right y < 0, each ranked by decreasing x."""
    assert leg_layout(LEGS, HIPS) == (["lf", "lm", "lr"], ["rf", "rm", "rr"])


@pytest.mark.parametrize("kind, duty", [("tripod", 0.5), ("ripple", 2 / 3), ("wave", 5 / 6)])
def test_duty_factors(kind, duty):
    """Tripod, ripple and wave have duty factors 1/2, 2/3, 5/6 for every leg of a hexapod."""
    assert gait(kind).duty_factors() == pytest.approx(np.full(6, duty))


def test_tripod_groups_are_the_two_tripods():
    """The tripod swings {lf, rm, lr} and {rf, lm, rr}, in the robot's leg order."""
    groups = {frozenset(g) for g in gait("tripod").swing_groups}
    assert groups == {frozenset({"lf", "rm", "lr"}), frozenset({"rf", "lm", "rr"})}
    assert gait("tripod").swing_groups[0] == tuple(leg for leg in LEGS if leg in {"lf", "rm", "lr"})


@pytest.mark.parametrize("kind", ["tripod", "ripple"])
def test_neighbours_never_swing_together(kind):
    """No two neighbouring legs on a side, nor a left/right pair, are in the air at once."""
    for group in gait(kind).swing_groups:
        for pair in [*NEIGHBOURS, {"lf", "rf"}, {"lm", "rm"}, {"lr", "rr"}]:
            assert not pair <= set(group)


def test_wave_goes_back_to_front():
    """The wave gait lifts one leg at a time, rear to front, left side first."""
    assert gait("wave").swing_groups == (("lr",), ("lm",), ("lf",), ("rr",), ("rm",), ("rf",))


def test_user_sequence_and_timing():
    """A user sequence is kept as given; phases share the cycle time equally."""
    g = gait("sequence", sequence=(("lf", "rr"), ("rf", "lr"), ("lm",), ("rm",)), cycle_time=2.0)
    assert g.n_phases == 4 and g.phase_durations == (0.5,) * 4 and g.cycle_time == 2.0
    assert g.contacts_at(0.1).tolist() == [True, False, False, True, True, True]
    assert g.contacts_at(2.1).tolist() == g.contacts_at(0.1).tolist()


@pytest.mark.parametrize(
    "sequence, match",
    [
        ((("lf", "lm", "lr", "rf"),), "fewer than 3"),
        ((("lf", "rm", "lr"),), "never swings"),
        ((("lf", "zz"), ("rf", "lm", "rr", "rm", "lr")), "unknown leg"),
        ((("lf", "lf"), ("rf", "lm", "rr"), ("rm", "lr")), "twice"),
    ],
)
def test_invalid_sequences_are_rejected(sequence, match):
    """Too few feet down, a leg that never swings, unknown or repeated legs are ConfigErrors."""
    with pytest.raises(ConfigError, match=match):
        gait("sequence", sequence=sequence)


def test_fewer_stance_feet_when_asked():
    """Swinging four legs is allowed when min_stance_legs is lowered explicitly."""
    g = gait("sequence", sequence=(("lf", "lm", "lr", "rf"), ("rm", "rr")), min_stance_legs=2)
    assert g.contact_matrix().sum(axis=1).tolist() == [2, 4]


def test_bad_durations_are_rejected():
    """Non-positive phase durations are rejected."""
    with pytest.raises(ConfigError, match="positive"):
        Gait("x", ("a", "b"), (("a",), ("b",)), (0.5, 0.0), 0.05, 1)
    with pytest.raises(ConfigError, match="cycle_time"):
        GaitOptions(cycle_time=-1.0)


def test_from_table_rejects_unknown_keys():
    """An unknown [gait] key is a ProblemFileError naming the key and the accepted ones."""
    with pytest.raises(ProblemFileError, match="gait.cylce_time") as info:
        GaitOptions.from_dict({"cylce_time": 1.0}, "p.toml")
    assert "cycle_time" in info.value.hint
    with pytest.raises(ProblemFileError, match="cycle_time"):
        GaitOptions.from_dict({"cycle_time": "fast"}, "p.toml")
    opts = GaitOptions.from_dict({"type": "sequence", "sequence": [["lf"], ["rf"]]}, "p.toml")
    assert opts.sequence == (("lf",), ("rf",))


@given(st.integers(2, 4), st.sampled_from(["tripod", "ripple", "wave"]))
def test_any_symmetric_robot_gets_a_valid_gait(m, kind):
    """For 2m legs, each periodic gait lets every leg swing exactly once per cycle."""
    legs = tuple(f"{s}{i}" for s in "lr" for i in range(m))
    hips = np.array([[-i, 1 if s == "l" else -1, 0] for s in "lr" for i in range(m)], float)
    g = make_gait(GaitOptions(type=kind, min_stance_legs=1), legs, hips)
    swings = (~g.contact_matrix()).sum(axis=0)
    assert swings.tolist() == [1] * 2 * m
