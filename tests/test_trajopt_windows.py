import numpy as np
import pytest

from hexopt.errors import ConfigError, ProblemFileError
from hexopt.robot import load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import knot_schedule
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.windows import RecedingConfig, slice_schedule, split_windows


@pytest.mark.parametrize(
    ("window", "overlap", "field"),
    [(1, 0, "window_phases"), (4, 0, "overlap_phases"), (4, 4, "overlap_phases"),
     (4, 5, "overlap_phases"), (4.0, 1, "window_phases"), (True, 1, "window_phases")],
)  # fmt: skip
def test_bad_window_config_is_one_config_error_naming_the_field(window, overlap, field):
    """A window under 2 phases, an overlap outside [1, W-1] or a non-integer is a ConfigError."""
    with pytest.raises(ConfigError) as info:
        RecedingConfig(window, overlap)
    assert info.value.field == field
    assert info.value.hint


@pytest.mark.parametrize(
    ("table", "key"),
    [({"window_phases": 1}, "trajopt.window_phases"),
     ({"window_phases": -3}, "trajopt.window_phases"),
     ({"window_phases": 6, "overlap_phases": 6}, "trajopt.overlap_phases"),
     ({"window_phases": 6, "overlap_phases": 0}, "trajopt.overlap_phases"),
     ({"window_phases": "6"}, "trajopt.window_phases")],
)  # fmt: skip
def test_bad_trajopt_window_keys_name_the_key(table, key):
    """Bad ``[trajopt]`` window keys raise one ProblemFileError naming the key and the file."""
    with pytest.raises(ProblemFileError) as info:
        TrajoptOptions.from_dict(table, source="p.toml")
    assert info.value.key == key
    assert "p.toml" in str(info.value)


def test_options_receding_is_none_by_default_and_roundtrips():
    """No windows unless asked; window options survive to_dict/from_dict."""
    assert TrajoptOptions().receding is None
    options = TrajoptOptions(window_phases=8, overlap_phases=3)
    assert options.receding == RecedingConfig(8, 3)
    assert TrajoptOptions.from_dict(options.to_dict()) == options


@pytest.mark.parametrize(
    ("phases", "window", "overlap"), [(1, 4, 2), (4, 4, 2), (5, 4, 2), (25, 8, 3), (26, 6, 1)]
)
def test_windows_cover_the_plan_once_and_overlap_as_asked(phases, window, overlap):
    """Kept parts tile the phases without gap or double; each window overlaps the next by O."""
    windows = split_windows(phases, RecedingConfig(window, overlap), 4)
    kept = [p for w in windows for p in range(w.first_phase, w.kept_end_phase)]
    assert kept == list(range(phases))
    assert windows[-1].last and windows[-1].end_phase == phases
    assert all(not w.last for w in windows[:-1])
    for a, b in zip(windows, windows[1:]):
        assert a.end_phase - b.first_phase == overlap
        assert a.end_phase - a.first_phase == window
        assert a.kept_end_knot == b.first_knot
    assert all(w.end_phase - w.first_phase > min(overlap, phases - 1) for w in windows)
    assert windows[-1].kept_end_knot == phases * 4 + 1


def test_sliced_schedule_is_the_whole_plan_schedule_on_the_window():
    """A window's schedule is the plan's knots (times, contacts, footholds) on its range."""
    robot = load_robot("snake_monster")
    terrain = make_terrain("flat", length=1.5, width=1.2)
    plan = tripod_walk_plan(robot, terrain, n_steps=5)
    full = knot_schedule(plan, 4)
    window = split_windows(5, RecedingConfig(3, 1), 4)[1]
    part = slice_schedule(full, window)
    assert part.n == window.n_knots == 13
    np.testing.assert_array_equal(part.t, full.t[8:21])
    np.testing.assert_array_equal(part.contact, full.contact[8:21])
    np.testing.assert_array_equal(part.footholds, full.footholds[8:21])
