"""``hexopt terrain``: list, show and save terrains; draw the template bank.

- ``hexopt terrain list``: every terrain name with its parameters and defaults.
- ``hexopt terrain show FILE|NAME --out PNG [-p key=value ...]``: top view + 3-D view.
- ``hexopt terrain make FILE|NAME --out MAP.npz [-p key=value ...]``: generate (or convert a
  ``.npy``/image) and save as ``.npz``.
- ``hexopt terrain templates [--bank 115|51] --out PNG``: all templates in one figure.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hexopt.commands._terrain_options import add_terrain_arguments, parse_params, terrain_from_args

__all__ = ["parse_params", "register"]  # parse_params: re-exported for other commands


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt terrain`` and its sub-commands."""
    parser = subparsers.add_parser("terrain", help="list, show and save terrains; draw templates")
    sub = parser.add_subparsers(dest="terrain_command", metavar="ACTION")

    listing = sub.add_parser("list", help="terrain names with their parameters")
    listing.set_defaults(func=run_list)

    show = sub.add_parser("show", help="draw a terrain: top view + 3-D view")
    add_terrain_arguments(show)
    show.add_argument("--out", type=Path, required=True, metavar="PNG", help="image to write")
    show.set_defaults(func=run_show)

    make = sub.add_parser("make", help="generate or convert a terrain and save it as .npz")
    add_terrain_arguments(make)
    make.add_argument("--out", type=Path, required=True, metavar="NPZ", help=".npz to write")
    make.set_defaults(func=run_make)

    templates = sub.add_parser("templates", help="draw every template of a bank in one figure")
    templates.add_argument("--bank", choices=("115", "51"), default="115")
    templates.add_argument("--size", type=int, default=11, help="patch side [cells]")
    templates.add_argument("--out", type=Path, required=True, metavar="PNG", help="image")
    templates.set_defaults(func=run_templates)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


def run_list(args: argparse.Namespace) -> int:
    """Print every terrain and its parameters."""
    from hexopt.terrain import terrain_names, terrain_parameters

    for name in terrain_names():
        params = ", ".join(f"{k}={v!r}" for k, v in terrain_parameters(name).items())
        print(f"{name}: {params}")
    return 0


def run_show(args: argparse.Namespace) -> int:
    """Draw the terrain to ``--out``."""
    from hexopt.viz.terrain import plot_terrain

    heightmap = terrain_from_args(args)
    path = plot_terrain(heightmap, args.out)
    print(f"wrote {path} ({heightmap.ny} × {heightmap.nx} cells, {heightmap.resolution} m/cell)")
    return 0


def run_make(args: argparse.Namespace) -> int:
    """Save the terrain to ``--out`` (.npz)."""
    from hexopt.io.terrain_file import save_terrain

    heightmap = terrain_from_args(args)
    path = save_terrain(heightmap, args.out)
    print(f"wrote {path}: {heightmap.name}")
    return 0


def run_templates(args: argparse.Namespace) -> int:
    """Draw the template bank to ``--out``."""
    from hexopt.features import template_bank
    from hexopt.features.plot import plot_templates

    bank = template_bank(args.bank, size=args.size)
    path = plot_templates(bank, args.out)
    print(f"wrote {path} ({len(bank)} templates)")
    return 0
