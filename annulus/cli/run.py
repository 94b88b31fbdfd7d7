"""``annulus run``: run one scene into a result folder, or resume an interrupted run."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import UsageError, user_input, warn
from .flags import RUN_FLAGS, add_run_flags, flag
from .interrupt import stop_on_signals

#: Result folder of ``annulus run`` without ``--out``.
DEFAULT_OUT = "runs/default"


def run(args: argparse.Namespace) -> int:
    """Run (or resume) the scene; SIGTERM and Ctrl-C keep the accepted steps."""
    from ..io import check_folder
    from ..scenes.scene import load_scene
    from ..simulation import load_checkpoint, run_scene, summary

    overrides = {key: getattr(args, key) for key in RUN_FLAGS}
    resume = None
    if args.resume is not None:
        # --end-delta is the one input a resume takes: it extends a run that ended there.
        extend = overrides.pop("end_delta")
        given = [flag(key) for key, value in overrides.items() if value is not None]
        if given or args.scene is not None or args.overwrite:
            dropped = given + ([args.scene] if args.scene else []) + (
                ["--overwrite"] if args.overwrite else [])
            raise UsageError(f"--resume continues a run with its own inputs (--end-delta alone "
                             f"extends a dynamic run); drop {dropped} "
                             f"(other inputs are a new run: give them with another --out; "
                             f"this run's inputs are in {Path(args.resume) / 'result.json'})")
        if args.out is not None and Path(args.out).resolve() != Path(args.resume).resolve():
            raise UsageError(f"--resume continues the run in its own folder {args.resume}; "
                             f"drop --out {args.out}")
        folder = Path(args.resume)
        with user_input():
            resume = load_checkpoint(folder, extend)
            scene = load_scene(None, resume[0]["params"])
        done = len(resume[0]["steps"])
    else:
        notes: list[str] = []
        with user_input():
            scene = load_scene(args.scene, overrides, notes)
            folder = check_folder(Path(args.out or DEFAULT_OUT), args.overwrite)
        for note in notes:
            print(f"annulus: {note}", file=sys.stderr)
        done = 0
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        name = "tau" if scene.problem == "lame" else "delta"
        reached = resume[0]["steps"][-1][name] if resume and resume[0]["steps"] else 0.0
        bar = tqdm(total=scene.load_max, initial=reached, unit=name, bar_format=(
            "{l_bar}{bar}| " + name + " {n:.4f}/{total:.3f} [{elapsed}<{remaining}{postfix}]"))

    def progress(step, measured):
        seen.append(step)
        if bar is not None:
            bar.update(step.load - bar.n)
            bar.set_postfix(step=done + len(seen), newton=step.solve.iterations,
                            E=f"{step.solve.energy:.3e}", m=measured["m"])
        if stop.requested:
            raise KeyboardInterrupt

    seen: list = []
    try:
        with stop_on_signals() as stop:
            record = run_scene(scene, folder, overwrite=args.overwrite, progress=progress,
                               resume=resume, notify=warn)
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        if done + len(seen) == 0:
            print("annulus: interrupted before the first step was accepted; nothing was saved",
                  file=sys.stderr)
        else:
            print(f"annulus: interrupted; the accepted steps are saved in {folder}; "
                  f"continue with: annulus run --resume {folder}", file=sys.stderr)
        return 130
    if bar is not None:
        bar.close()
    for warning in record.get("warnings", []):
        warn(warning)
    if record["status"] != "complete":
        print(f"annulus: run failed: {record['reason']} (results so far in {folder})",
              file=sys.stderr)
        return 1
    print(summary(record, folder))
    return 0


def add(commands) -> None:
    """Add ``run`` to the subcommands ``commands``."""
    from ..scenes.scene import ONE_PERCENT_RESOLUTION, Scene, default_scene_table

    defaults = {**Scene().to_dict(), **default_scene_table()}
    parser = commands.add_parser(
        "run", help="run a scene: inner Lame (default, the packaged one) or Lame",
        description="Run a scene (inner Lame by default, or --problem lame). Flags override "
        "the scene file, which overrides the packaged default scene (defaults shown); lengths "
        "are in inner radii (1 m), SI units otherwise.")
    parser.add_argument("scene", nargs="?", default=None, help="scene file (TOML)")
    add_run_flags(parser, defaults, ONE_PERCENT_RESOLUTION)
    parser.add_argument("--out", default=None, help=f"result folder (default: {DEFAULT_OUT})")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace a previous run in --out")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--resume", default=None, metavar="DIR",
                        help="continue an interrupted run from its last accepted step; "
                        "with --end-delta, extend a complete dynamic run that ended at its "
                        "end_delta to that later Delta on the same ramp")
    parser.set_defaults(handler=run)
