"""Named terrains: ``make_terrain(name, **params)`` and ``terrain_from_spec`` for problem files."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from hexopt.errors import ConfigError, UnknownTerrainError
from hexopt.terrain import dem, generators
from hexopt.terrain.heightmap import HeightMap

#: Every named terrain, in the order :func:`terrain_names` lists them.
GENERATORS: dict[str, Callable[..., HeightMap]] = {
    "flat": generators.flat,
    "slope": generators.slope,
    "steps": generators.steps,
    "stairs": generators.stairs,
    "stepping_stones": generators.stepping_stones,
    "gap": generators.gap,
    "rubble": generators.rubble,
    "fractal": generators.fractal,
    "jacksboro": dem.jacksboro,
    "topobathy": dem.topobathy,
}

#: Keys of a ``{"file": ...}`` terrain spec besides ``file``.
FILE_KEYS = ("resolution", "height_range", "origin")


def terrain_names() -> list[str]:
    """Names accepted by :func:`make_terrain`."""
    return list(GENERATORS)


def terrain_parameters(name: str) -> dict[str, Any]:
    """Return the keyword parameters of terrain ``name`` with their defaults.

    Raises:
        UnknownTerrainError: no terrain has that name.

    """
    return {
        key: parameter.default
        for key, parameter in inspect.signature(_generator(name)).parameters.items()
    }


def make_terrain(name: str, **params: Any) -> HeightMap:
    """Generate the named terrain; see :mod:`hexopt.terrain.generators` and ``dem``.

    Args:
        name: One of :func:`terrain_names`.
        **params: Its keyword parameters (SI units), e.g. ``length``, ``resolution``, ``seed``.

    Raises:
        UnknownTerrainError: no terrain has that name.
        ConfigError: an unknown or invalid parameter (the message names the accepted ones).

    """
    generator = _generator(name)
    accepted = terrain_parameters(name)
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        raise ConfigError(
            unknown[0],
            params[unknown[0]],
            f"is not a parameter of terrain {name!r}",
            hint=f"{name} accepts: {', '.join(accepted)}",
        )
    return generator(**params)


def terrain_from_spec(spec: Mapping[str, Any], base_dir: str | Path = ".") -> HeightMap:
    """Build the terrain a problem file's ``[terrain]`` table describes.

    Two forms: ``{"generator": NAME, **params}`` calls :func:`make_terrain`;
    ``{"file": PATH, "resolution": ..., "height_range": [lo, hi], "origin": [x, y]}`` calls
    :func:`~hexopt.terrain.files.load_terrain` with ``PATH`` taken relative to ``base_dir``
    (the problem file's folder) unless absolute.

    Raises:
        ConfigError: neither or both of ``generator`` and ``file``, or an unknown key (the
            message names the key and the accepted ones).
        UnknownTerrainError: the generator name is unknown.
        InputFileError, TerrainError: the file cannot be loaded.

    """
    from hexopt.terrain.files import load_terrain

    if not isinstance(spec, Mapping):
        raise ConfigError("terrain", spec, "must be a table", hint="e.g. {generator = 'flat'}")
    has_generator, has_file = "generator" in spec, "file" in spec
    if has_generator == has_file:
        raise ConfigError(
            "terrain",
            dict(spec),
            "needs exactly one of 'generator' or 'file'",
            hint=f"generators: {', '.join(terrain_names())}; files: .npz, .npy, .png",
        )
    rest = {key: value for key, value in spec.items() if key not in ("generator", "file")}
    if has_generator:
        name = spec["generator"]
        if not isinstance(name, str):
            raise ConfigError("terrain.generator", name, "must be a terrain name")
        _generator(name)
        accepted = terrain_parameters(name)
        unknown = sorted(set(rest) - set(accepted))
        if unknown:
            raise ConfigError(
                f"terrain.{unknown[0]}",
                rest[unknown[0]],
                f"is not a parameter of terrain {name!r}",
                hint=f"accepted keys: generator, {', '.join(accepted)}",
            )
        return make_terrain(name, **rest)
    unknown = sorted(set(rest) - set(FILE_KEYS))
    if unknown:
        raise ConfigError(
            f"terrain.{unknown[0]}",
            rest[unknown[0]],
            "is not a key of a terrain file spec",
            hint=f"accepted keys: file, {', '.join(FILE_KEYS)}",
        )
    path = Path(spec["file"])
    if not path.is_absolute():
        path = Path(base_dir) / path
    return load_terrain(path, **rest)


def _generator(name: str) -> Callable[..., HeightMap]:
    if name not in GENERATORS:
        raise UnknownTerrainError(name, terrain_names())
    return GENERATORS[name]
