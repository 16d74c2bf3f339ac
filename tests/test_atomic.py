import numpy as np
import pytest

from hexopt.errors import OutputError
from hexopt.io.atomic import atomic_path, write_json_atomic, write_npz_atomic


def test_failed_write_leaves_nothing(tmp_path):
    """An exception inside the block leaves neither the target nor a temporary file."""
    target = tmp_path / "out.npz"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"partial")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_npz_and_json_round_trip(tmp_path):
    """Written files read back identically and no temporary file remains."""
    write_npz_atomic(tmp_path / "a.npz", x=np.arange(3))
    write_json_atomic(tmp_path / "a.json", {"x": np.arange(2)})
    assert np.load(tmp_path / "a.npz")["x"].tolist() == [0, 1, 2]
    assert (tmp_path / "a.json").read_text().count("0") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "a.npz"]


def test_missing_folder_is_an_output_error(tmp_path):
    """Writing into a folder that does not exist is a clear hexopt error."""
    with pytest.raises(OutputError):
        write_json_atomic(tmp_path / "nope" / "a.json", {})


def test_written_files_get_the_usual_permissions(tmp_path):
    """Atomic writes give the mode a plain open() would (not mkstemp's private 0600)."""
    import os

    umask = os.umask(0o022)
    try:
        path = write_json_atomic(tmp_path / "a.json", {})
    finally:
        os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o644
