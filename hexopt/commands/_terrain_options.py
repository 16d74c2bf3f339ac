"""Command-line options that name a terrain, shared by every command taking ``FILE|NAME``.

``add_terrain_arguments(parser)`` adds the positional ``terrain`` (a name of
:func:`~hexopt.terrain.terrain_names` or a ``.npz``/``.npy``/image file), repeatable
``-p KEY=VALUE`` generator parameters, ``--resolution``, ``--height-range`` and ``--origin``;
``terrain_from_args(args)`` opens the terrain they describe.
"""

from __future__ import annotations

import argparse
import ast
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexopt.errors import ConfigError, UnknownTerrainError

if TYPE_CHECKING:
    from hexopt.terrain.heightmap import HeightMap


def _parse_value(text: str) -> Any:
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def parse_params(items: list[str] | None) -> dict[str, Any]:
    """Parse ``["riser=0.05", "n_steps=3"]`` into ``{"riser": 0.05, "n_steps": 3}``.

    Values are Python literals (numbers, lists, booleans); anything else stays a string.

    Raises:
        ConfigError: an item is not ``key=value``.

    """
    params: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError("-p", item, "must be key=value", hint="e.g. -p riser=0.05")
        params[key.strip()] = _parse_value(value.strip())
    return params


def add_terrain_arguments(parser: argparse.ArgumentParser, metavar: str = "FILE|NAME") -> None:
    """Add the terrain options (see the module doc) to ``parser``."""
    parser.add_argument("terrain", metavar=metavar, help="terrain name or .npz/.npy/image file")
    parser.add_argument(
        "-p",
        "--param",
        action="append",
        metavar="KEY=VALUE",
        help="generator parameter (SI units), repeatable, e.g. -p riser=0.05 -p seed=3",
    )
    add_terrain_file_options(parser)


def add_terrain_file_options(parser: argparse.ArgumentParser) -> None:
    """Add ``--resolution``, ``--height-range`` and ``--origin``: how to read a terrain file."""
    parser.add_argument(
        "--resolution", type=float, metavar="M", help="cell size [m/cell] of a .npy/image terrain"
    )
    parser.add_argument(
        "--height-range",
        type=float,
        nargs=2,
        metavar=("LOW", "HIGH"),
        help="heights [m] of black and white pixels of an image terrain",
    )
    parser.add_argument(
        "--origin", type=float, nargs=2, metavar=("X", "Y"), help="world (x, y) [m] of cell (0, 0)"
    )


def terrain_file_options(args: argparse.Namespace) -> dict[str, Any]:
    """The ``resolution``, ``height_range``, ``origin`` options given (None where not given)."""
    return {
        "resolution": getattr(args, "resolution", None),
        "height_range": getattr(args, "height_range", None),
        "origin": getattr(args, "origin", None),
    }


def terrain_from_args(args: argparse.Namespace) -> HeightMap:
    """Open the terrain that :func:`add_terrain_arguments`' options describe.

    For a generator name, ``--resolution``/``--origin`` are generator parameters too.

    Raises:
        UnknownTerrainError: neither a terrain name nor an existing file.
        ConfigError: generator parameters given for a file, or an invalid parameter.
        InputFileError: the file cannot be loaded.

    """
    from hexopt.terrain.registry import terrain_names  # NumPy: only when a command runs

    params = parse_params(getattr(args, "param", None))
    file_options = terrain_file_options(args)
    if args.terrain in terrain_names():
        extra = {key: value for key, value in file_options.items() if value is not None}
        return open_terrain(args.terrain, **(extra | params))
    if params:
        raise ConfigError("-p", args.param, "generator parameters need a terrain name, not a file")
    return open_terrain(args.terrain, **file_options)


def open_terrain(name_or_path: str | Path, **options: object) -> HeightMap:
    """Open a terrain by name (:func:`make_terrain`) or by file (:func:`load_terrain`).

    A known terrain name wins over a file of the same name in the current folder. ``options``
    are passed through (generator parameters, or ``resolution``/``height_range``/``origin``).

    Raises:
        UnknownTerrainError: neither a terrain name nor an existing file.

    """
    from hexopt.io.terrain_file import load_terrain  # NumPy: only when a command runs
    from hexopt.terrain.registry import make_terrain, terrain_names

    text = str(name_or_path)
    if text in terrain_names():
        return make_terrain(text, **options)
    if Path(text).is_file():
        return load_terrain(text, **options)  # type: ignore[arg-type]
    raise UnknownTerrainError(text, terrain_names())
