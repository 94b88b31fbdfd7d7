"""``annulus model``: the cone-triangle model's predictions for (w, m, Delta)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .errors import UsageError, user_input
from .flags import finite

#: File types ``annulus model --surface`` writes (meshio; others need extra packages or
#: refuse a triangle surface in 3-D).
SURFACE_SUFFIXES = (".vtu", ".vtk", ".obj", ".ply", ".stl", ".off")


def surface_path(text: str) -> Path:
    """``--surface``: a file of a type in :data:`SURFACE_SUFFIXES`, in a folder that exists."""
    path = Path(text)
    if path.suffix.lower() not in SURFACE_SUFFIXES:
        raise UsageError(f"--surface {text}: unknown file type {path.suffix!r}; use one of "
                         f"{', '.join(SURFACE_SUFFIXES)}")
    if not path.parent.is_dir():
        raise UsageError(f"--surface {text}: folder {path.parent} does not exist")
    return path


def predict(args: argparse.Namespace) -> int:
    """Print (or write) the model's predictions."""
    import model

    from ..engine.material import PAPER_POISSON_RATIO, PAPER_YOUNG_MODULUS
    from ..scenes.scene import check_contraction, check_sheet

    if args.m != int(args.m):
        raise UsageError(f"--m must be an integer wavenumber, got {args.m}")
    given = [f"--{key}" for key in ("E", "nu") if getattr(args, key) is not None]
    if args.t is None and given:
        raise UsageError(f"{' and '.join(given)} without --t has no effect: the material "
                         "enters only the energies and strains, through the bending modulus "
                         "B = E t^3 / (12 (1 - nu^2)); give --t, or drop "
                         f"{' and '.join(given)} for the geometric predictions")
    E = PAPER_YOUNG_MODULUS if args.E is None else args.E
    nu = PAPER_POISSON_RATIO if args.nu is None else args.nu
    surface = surface_path(args.surface) if args.surface else None
    with user_input():
        check_contraction(args.delta)
        if args.t is not None:
            check_sheet(args.w, args.t, E, nu)
        record = model.predictions(args.delta, args.w, int(args.m), t=args.t, E=E, nu=nu)
        shape = model.surface(args.delta, args.w, int(args.m)) if surface else None
    if shape is not None:
        try:
            shape.write(surface)
        except OSError as err:
            raise UsageError(f"--surface {surface}: {err.strerror}") from None
    print(json.dumps(record) if args.json else model.format_predictions(record))
    return 0


def add(commands) -> None:
    """Add ``model`` to the subcommands ``commands``."""
    from ..engine.material import PAPER_POISSON_RATIO, PAPER_YOUNG_MODULUS

    parser = commands.add_parser(
        "model", help="cone-triangle predictions for (w, m, delta)",
        description="The cone-triangle model's predictions for (w, m, delta). The geometry "
        "(angles, lengths, strains of the construction) needs no material; --t adds the "
        "energies and residual strains, whose scale is the bending modulus "
        "B = E t^3 / (12 (1 - nu^2)), so --E and --nu are refused without --t.")
    parser.add_argument("--w", type=finite, required=True, help="annulus width")
    parser.add_argument("--m", type=finite, required=True, help="wavenumber")
    parser.add_argument("--delta", type=finite, required=True, help="inner contraction")
    parser.add_argument("--t", type=finite, default=None,
                        help="thickness (adds the energies and residual strains)")
    parser.add_argument("--E", type=finite, default=None,
                        help=f"Young modulus (Pa), with --t (default {PAPER_YOUNG_MODULUS:g})")
    parser.add_argument("--nu", type=finite, default=None,
                        help=f"Poisson ratio, with --t (default {PAPER_POISSON_RATIO:g})")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--surface", default=None,
                        help=f"write the 3-D surface ({', '.join(SURFACE_SUFFIXES)})")
    parser.set_defaults(handler=predict)
