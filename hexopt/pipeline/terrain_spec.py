"""The ``[terrain]`` table of a problem: validated once, where it is made, then built.

Two forms: ``{"generator": NAME, **params}`` (a terrain of :func:`hexopt.terrain.terrain_names`
with its keyword parameters) and ``{"file": PATH, "resolution": ..., "height_range": [lo, hi],
"origin": [x, y]}`` (a terrain file, :func:`hexopt.io.terrain_file.load_terrain`). A
:class:`TerrainSpec` checks the form and the keys when it is constructed; :meth:`~TerrainSpec.
build` then makes the map, the generator or the file reader checking the values.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hexopt.errors import ConfigError
from hexopt.io.terrain_file import load_terrain
from hexopt.terrain.heightmap import HeightMap
from hexopt.terrain.registry import GENERATORS, terrain_names, terrain_parameters

#: Keys of a ``{"file": ...}`` terrain spec besides ``file``.
FILE_KEYS = ("resolution", "height_range", "origin")


@dataclass(frozen=True)
class TerrainSpec:
    """A terrain table, its form and keys validated at construction.

    Attributes:
        table: The table as written (``generator`` + parameters, or ``file`` + file keys).
        base_dir: The folder a relative ``file`` starts from (the problem file's).
        from_command_line: The table was made from ``--terrain``/``--resolution``/... options
            (errors then name the option, not the problem file).

    Raises:
        ConfigError: neither or both of ``generator`` and ``file``, an unknown generator, or
            an unknown key (the field names the key, the hint the accepted ones).

    """

    table: Mapping[str, Any]
    base_dir: Path = Path(".")
    from_command_line: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.table, Mapping):
            raise ConfigError("terrain", self.table, "must be a table", hint="generator = 'flat'")
        object.__setattr__(self, "table", dict(self.table))
        if ("generator" in self.table) == ("file" in self.table):
            raise ConfigError(
                "terrain",
                dict(self.table),
                "needs exactly one of generator or file",
                hint=f"generators: {', '.join(terrain_names())}; files: .npz, .npy, .png",
            )
        if "generator" in self.table:
            name = self.table["generator"]
            if not isinstance(name, str) or name not in GENERATORS:
                raise ConfigError(
                    "terrain.generator",
                    name,
                    "unknown terrain generator",
                    hint=f"generators: {', '.join(terrain_names())}",
                )
            accepted: tuple[str, ...] = ("generator", *terrain_parameters(name))
        else:
            if not isinstance(self.table["file"], str) or not self.table["file"]:
                raise ConfigError("terrain.file", self.table["file"], "must be a file path")
            accepted = ("file", *FILE_KEYS)
        unknown = sorted(set(self.table) - set(accepted))
        if unknown:
            raise ConfigError(
                f"terrain.{unknown[0]}",
                self.table[unknown[0]],
                "is not a key of this terrain",
                hint=f"accepted keys: {', '.join(accepted)}",
            )

    @property
    def parameters(self) -> dict[str, Any]:
        """The table without ``generator``/``file``: generator parameters or file keys."""
        return {k: v for k, v in self.table.items() if k not in ("generator", "file")}

    @property
    def path(self) -> Path | None:
        """The terrain file (relative paths from :attr:`base_dir`), or None for a generator."""
        if "file" not in self.table:
            return None
        path = Path(self.table["file"])
        return path if path.is_absolute() else self.base_dir / path

    def build(self) -> HeightMap:
        """Make the height map (the generator or the file reader checks the values).

        Raises:
            ConfigError: a parameter value is out of range.
            InputFileError, TerrainError: the file cannot be loaded.

        """
        path = self.path
        if path is None:
            return GENERATORS[self.table["generator"]](**self.parameters)
        return load_terrain(path, **self.parameters)
