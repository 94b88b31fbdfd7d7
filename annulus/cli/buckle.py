"""``annulus buckle``: linear buckling of the flat state, Delta_c(m)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .errors import UsageError, user_input
from .flags import finite

#: The scene keys ``annulus buckle`` takes as flags.
BUCKLE_FLAGS = ("w", "t", "E", "nu")


def mode_range(text: str) -> range:
    """argparse type: ``A..B``, the wavenumbers A to B (2 <= A <= B)."""
    low, sep, high = text.partition("..")
    if not sep or not low.strip().isdigit() or not high.strip().isdigit():
        raise argparse.ArgumentTypeError(f"expected a wavenumber range A..B, got {text!r}")
    low, high = int(low), int(high)
    if not 2 <= low <= high:
        raise argparse.ArgumentTypeError(
            f"need 2 <= A <= B in A..B (m = 1, the tilt, is always reported), got {text!r}")
    return range(low, high + 1)


def buckle(args: argparse.Namespace) -> int:
    """Scan Delta_c(m) over ``--modes``; print it, optionally write the modes."""
    from ..io import check_folder, write_vtu
    from ..scenes import buckling
    from ..scenes.scene import ONE_PERCENT_RESOLUTION, load_scene

    overrides = {key: getattr(args, key) for key in BUCKLE_FLAGS}
    with user_input():
        scene = load_scene(args.scene, overrides)
        folder = None if args.out is None else check_folder(Path(args.out), args.overwrite)
    if folder is not None and (folder / "buckling.json").exists() and not args.overwrite:
        raise UsageError(f"output folder {folder} holds another buckling analysis; "
                         "pass --overwrite to replace it")
    per_wavelength = scene.elements_per_wavelength or ONE_PERCENT_RESOLUTION
    per_wavelength += per_wavelength % 2
    material = scene.material
    with user_input():
        modes = buckling.curve(scene.w, material, args.modes, scene.n_r, per_wavelength,
                               scene.grading, scene.membrane_order)
    tilt = buckling.tilt(modes[0].strip, material)
    critical = min(modes, key=lambda b: b.delta_c)
    edge = range_edge(critical.m, args.modes)
    record = {
        "modes": [{"m": b.m, "delta_c": b.delta_c, "overtones": b.higher.tolist()}
                  for b in modes],
        "critical": {"m": critical.m, "delta_c": critical.delta_c},
        # Where the minimum lies in the scanned range: an end ("lower", "upper") or inside (None).
        "scan": {"from": args.modes[0], "to": args.modes[-1], "minimum_at_end": edge},
        "tilt": {"m": 1, "delta_c": tilt.delta_c, "bending": tilt.bending,
                 "geometric": tilt.geometric, "geometric_closed_form": tilt.closed_form},
        "inputs": {"w": scene.w, "t": scene.t, "E": scene.E, "nu": scene.nu,
                   "elements_per_wavelength": per_wavelength, "n_r_min": scene.n_r,
                   "grading": scene.grading, "membrane_order": scene.membrane_order},
    }
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        for b in modes:
            points, triangles, w = buckling.display_mesh(b)
            write_vtu(folder / f"mode_{b.m:03d}.vtu", points, triangles, w=w)
        (folder / "buckling.json").write_text(json.dumps(record, indent=1))
    if args.json:
        print(json.dumps(record))
        return 0
    scale = 12.0 / scene.t**2  # lambda = Y' Delta_c / B, independent of t (docs/wavenumber.md)
    print(f"m = 1 (tilt): Delta_c = 0; bending {tilt.bending:.2e} J, "
          f"int N_xx dA = {tilt.geometric:.6g} J per unit Delta "
          f"(closed form {tilt.closed_form:.6g})")
    print(f"{'m':>4} {'delta_c':>12} {'12 delta_c/t^2':>15}")
    for b in modes:
        print(f"{b.m:>4} {b.delta_c:>12.5e} {b.delta_c * scale:>15.5g}")
    print(f"critical m = {critical.m}, Delta_c = {critical.delta_c:.5e}"
          + ("" if folder is None else f"; modes written to {folder}"))
    if edge is not None:
        print(edge_note(critical.m, args.modes, edge))
    return 0


def range_edge(m: int, modes: range) -> str | None:
    """Where the scan's minimum ``m`` lies: ``"lower"`` or ``"upper"`` end of ``modes``, or None.

    A minimum at an end of the scanned range is a minimum of the range only: Delta_c may
    fall further beyond it.  The lower end m = 2 is no such end (m = 1 is the tilt, whose
    Delta_c is 0 and which is reported apart).
    """
    if m == modes[-1]:
        return "upper"
    if m == modes[0] and m > 2:
        return "lower"
    return None


def edge_note(m: int, modes: range, edge: str) -> str:
    """The line that says the minimum lies on an end of the scanned range, and what to scan."""
    low, high = modes[0], modes[-1]
    wider = f"2..{high}" if edge == "lower" else f"{low}..{max(2 * high, high + 10)}"
    beyond = f"m < {m}" if edge == "lower" else f"m > {m}"
    return (f"m = {m} is the {edge} end of the scanned range {low}..{high}: the minimum over "
            f"all m may lie at {beyond}; scan a wider range (--modes {wider})")


def add(commands) -> None:
    """Add ``buckle`` to the subcommands ``commands``."""
    parser = commands.add_parser("buckle", help="linear buckling of the flat state: Delta_c(m)")
    parser.add_argument("scene", nargs="?", default=None, help="scene file (TOML)")
    for key in BUCKLE_FLAGS:
        parser.add_argument(f"--{key}", dest=key, type=finite, default=None)
    parser.add_argument("--modes", type=mode_range, default=range(2, 61), metavar="A..B",
                        help="wavenumbers (default 2..60); a minimum on an end of the range "
                        "is said to be one")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="write buckling.json and the modes as mode_MMM.vtu")
    parser.add_argument("--overwrite", action="store_true", help="replace a previous DIR")
    parser.set_defaults(handler=buckle)
