"""Tests of label files and of the interactive labeller, driven headless through its events."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.backend_bases import KeyEvent, MouseEvent  # noqa: E402

from hexopt.cli import main  # noqa: E402
from hexopt.errors import InputFileError, ModelMismatchError  # noqa: E402
from hexopt.learning.labeller import Labeller  # noqa: E402
from hexopt.learning.labels import (  # noqa: E402
    LabelRecord,
    append_label,
    labels_to_patchset,
    read_labels,
)
from hexopt.learning.oracle import oracle_labels  # noqa: E402
from hexopt.terrain import make_terrain  # noqa: E402


@pytest.fixture(scope="module")
def terrain():
    return make_terrain("rubble", length=0.5, width=0.4)


def press(fig, key):
    fig.canvas.callbacks.process("key_press_event", KeyEvent("key_press_event", fig.canvas, key))


def click(fig, button):
    """Click the centre of a matplotlib Button through the canvas, like a mouse would."""
    fig.canvas.draw()
    bbox = button.ax.get_window_extent()
    x, y = (bbox.x0 + bbox.x1) / 2, (bbox.y0 + bbox.y1) / 2
    for name in ("button_press_event", "button_release_event"):
        fig.canvas.callbacks.process(name, MouseEvent(name, fig.canvas, x, y, button=1))


def test_record_round_trip_is_exact(tmp_path):
    """A record written and read back has the same fields and bit-identical heights."""
    patch = np.random.default_rng(0).normal(0, 0.01, (11, 11))
    record = LabelRecord("t", 7, 9, 0.07, -0.3, -1, patch, 0.01)
    append_label(tmp_path / "l.csv", record)
    (back,) = read_labels(tmp_path / "l.csv")
    assert (back.terrain, back.iy, back.ix, back.label) == ("t", 7, 9, -1)
    np.testing.assert_array_equal(back.patch, patch)


def test_keys_and_buttons_append_each_label_immediately(tmp_path, terrain):
    """g / b / s keys and the three buttons each append one row to the file at once."""
    out = tmp_path / "labels.csv"
    labeller = Labeller(terrain, 6, out)
    fig = labeller.build_figure()
    expected = []
    for key, value in (("g", 1), ("b", -1), ("s", 0)):
        press(fig, key)
        expected.append(value)
        assert [r.label for r in read_labels(out)] == expected
    for name, value in (("bad (b)", -1), ("good (g)", 1), ("skip (s)", 0)):
        click(fig, labeller.buttons[name])
        expected.append(value)
        assert [r.label for r in read_labels(out)] == expected
    assert labeller.done
    press(fig, "g")  # after the end nothing more is written
    assert len(read_labels(out)) == 6
    cells = [(r.iy, r.ix) for r in read_labels(out)]
    assert cells == labeller.queue and len(set(cells)) == 6


def test_a_stopped_session_resumes_without_losing_or_repeating_labels(tmp_path, terrain):
    """Stopping after 3 labels and rerunning shows only the remaining cells of the same draw."""
    out = tmp_path / "labels.csv"
    first = Labeller(terrain, 5, out, seed=4)
    fig = first.build_figure()
    for key in "gbg":
        press(fig, key)
    second = Labeller(terrain, 5, out, seed=4)
    assert second.already == 3 and len(second.queue) == 2
    assert set(second.queue).isdisjoint({(r.iy, r.ix) for r in read_labels(out)})
    for key in "bb":
        second.on_key(KeyEvent("key_press_event", fig.canvas, key))
    assert [r.label for r in read_labels(out)] == [1, -1, 1, -1, -1]
    assert Labeller(terrain, 5, out, seed=4).done


def test_label_file_of_another_patch_size_or_resolution_is_refused(tmp_path, terrain):
    """Resuming into a file of other patches raises ModelMismatchError and writes nothing."""
    out = tmp_path / "labels.csv"
    append_label(out, LabelRecord("t", 5, 5, 0.0, 0.0, 1, np.zeros((9, 9)), 0.01))
    before = out.read_text()
    with pytest.raises(ModelMismatchError, match="9 × 9"):
        Labeller(terrain, 3, out)
    other = tmp_path / "other.csv"
    append_label(other, LabelRecord("t", 5, 5, 0.0, 0.0, 1, np.zeros((11, 11)), 0.02))
    with pytest.raises(ModelMismatchError, match="m/cell"):
        Labeller(terrain, 3, other)
    assert out.read_text() == before


def test_not_a_label_file_is_a_clear_error(tmp_path):
    """A CSV with another header or a broken row is an InputFileError."""
    bad = tmp_path / "x.csv"
    bad.write_text("a,b,c\n1,2,3\n")
    with pytest.raises(InputFileError, match="not a hexopt label file"):
        read_labels(bad)


def test_label_command_with_the_oracle_writes_the_oracle_labels(tmp_path, capsys):
    """`hexopt label NAME --n 7 --oracle` appends 7 rows equal to the oracle's verdicts."""
    out = tmp_path / "l.csv"
    args = ["label", "jacksboro", "--n", "7", "--out", str(out), "--oracle"]
    assert main(args) == 0
    records = read_labels(out)
    assert len(records) == 7
    patches = np.stack([r.patch for r in records])
    np.testing.assert_array_equal([r.label for r in records], oracle_labels(patches, 0.01))
    data = labels_to_patchset(records)
    assert len(data) == 7 and data.patches.shape == (7, 11, 11)
    assert main(args) == 0 and len(read_labels(out)) == 7  # nothing left to label
