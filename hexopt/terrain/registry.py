"""Named terrains: ``make_terrain(name, **params)``, their names and their parameters."""

from __future__ import annotations

import inspect
from collections.abc import Callable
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


def _generator(name: str) -> Callable[..., HeightMap]:
    if name not in GENERATORS:
        raise UnknownTerrainError(name, terrain_names())
    return GENERATORS[name]
