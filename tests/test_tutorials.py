"""Every tutorial in docs/tutorials/ runs, headless, exactly as a reader would copy it.

A tutorial is a Markdown page; its ```python blocks are run in order as one script in a fresh
interpreter, in an empty working folder, with ``MPLBACKEND=Agg``. A page whose first line is
``<!-- hexopt-test: slow -->`` runs only with ``pytest -m slow``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from hexopt.paths import REPO_ROOT

TUTORIALS = sorted((REPO_ROOT / "docs" / "tutorials").glob("*.md"))
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def python_blocks(page: Path) -> list[str]:
    """The ```python blocks of a Markdown page, in order."""
    return BLOCK.findall(page.read_text())


def is_slow(page: Path) -> bool:
    return page.read_text().startswith("<!-- hexopt-test: slow -->")


def params() -> list:
    return [
        pytest.param(p, id=p.stem, marks=[pytest.mark.slow] if is_slow(p) else [])
        for p in TUTORIALS
    ]


def test_blocks_are_found_in_a_page(tmp_path):
    """The extractor finds python blocks only, in order, and leaves other fences alone."""
    page = tmp_path / "t.md"
    page.write_text("# t\n```python\na = 1\n```\n```bash\nls\n```\ntext\n```python\nb = a\n```\n")
    assert python_blocks(page) == ["a = 1\n", "b = a\n"]


@pytest.mark.parametrize("page", params())
def test_tutorial_runs(page: Path, tmp_path: Path):
    """The tutorial's code runs start to finish without an error."""
    blocks = python_blocks(page)
    assert blocks, f"{page.name} has no python block"
    script = tmp_path / f"{page.stem}.py"
    script.write_text("\n".join(f"# --- block {i + 1}\n{b}" for i, b in enumerate(blocks)))
    env = {**os.environ, "MPLBACKEND": "Agg"}
    result = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=3600,
    )
    assert result.returncode == 0, (
        f"{page.name} failed:\n{result.stdout[-3000:]}\n{result.stderr[-6000:]}"
    )
