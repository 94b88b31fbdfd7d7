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

    from ..scenes.scene import check_contraction, check_sheet

    if args.m != int(args.m):
        raise UsageError(f"--m must be an integer wavenumber, got {args.m}")
    surface = surface_path(args.surface) if args.surface else None
    with user_input():
        check_contraction(args.delta)
        if args.t is not None:
            check_sheet(args.w, args.t, args.E, args.nu)
        record = model.predictions(args.delta, args.w, int(args.m), t=args.t, E=args.E, nu=args.nu)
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

    parser = commands.add_parser("model", help="cone-triangle predictions for (w, m, delta)")
    parser.add_argument("--w", type=finite, required=True, help="annulus width")
    parser.add_argument("--m", type=finite, required=True, help="wavenumber")
    parser.add_argument("--delta", type=finite, required=True, help="inner contraction")
    parser.add_argument("--t", type=finite, default=None, help="thickness (adds energies)")
    parser.add_argument("--E", type=finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    parser.add_argument("--nu", type=finite, default=PAPER_POISSON_RATIO, help="Poisson ratio")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--surface", default=None,
                        help=f"write the 3-D surface ({', '.join(SURFACE_SUFFIXES)})")
    parser.set_defaults(handler=predict)
