"""The ``bloomfront ensemble`` command: the scenario's members on dask, then their statistics.

``bloomfront ensemble [SCENARIO.toml] [--members N] [--scheduler ADDRESS] [--workers N]
[--out DIR]`` takes the options of ``bloomfront run`` for the scenario (lake, cells,
duration, frames, size, points) and writes into ``--out`` (default ``./bloomfront-ensemble/``)
what :mod:`app.ensemble.outputs` describes.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

from app import units
from app.cli import _positive_int
from app.ensemble.outputs import QUANTILES
from app.errors import AppError

__all__ = ["DEFAULT_OUT", "add_arguments", "command"]

DEFAULT_OUT = Path("bloomfront-ensemble")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the ensemble's own arguments to its parser (the scenario's are added by the CLI)."""
    p.add_argument(
        "--members",
        type=_positive_int,
        metavar="N",
        help="members, the unperturbed one included (default: [ensemble] members, 32)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running dask scheduler, such as tcp://host:8786 (default: a "
        "LocalCluster on this machine's cores)",
    )
    p.add_argument(
        "--workers",
        type=_positive_int,
        metavar="N",
        help="workers of the LocalCluster (default: one per core); 1 runs the "
        "members here, one after the other",
    )
    p.add_argument("--no-frames", action="store_true", help="write no frames")
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace files in the output folder that bloomfront did not write",
    )
    p.set_defaults(handler=command)


def command(args: argparse.Namespace) -> int:
    """Run ``bloomfront ensemble``: members, statistics, a summary; return 0."""
    from app.cli import _UsageError, scenario_from_args
    from app.ensemble.run import run_ensemble
    from app.viewer import no_display_reason

    for given, option in ((args.movie, "--movie"), (args.fps, "--fps")):
        if given is not None:
            raise _UsageError(
                f"{option} goes with 'bloomfront run' (an ensemble writes frames "
                "of the probability, no movie)"
            )
    if args.scheduler is not None and args.workers is not None:
        raise _UsageError(
            "--workers goes without --scheduler (the scheduler's cluster has its own workers)"
        )
    if sys.platform.startswith("linux") and no_display_reason() is not None and not args.no_frames:
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkOSOpenGLRenderWindow")
    scenario = scenario_from_args(args)
    out = args.out if args.out is not None else DEFAULT_OUT
    try:
        result = run_ensemble(
            scenario,
            out,
            members=args.members,
            scheduler=args.scheduler,
            workers=args.workers,
            frames=not args.no_frames,
            quiet=args.quiet,
            overwrite=args.overwrite,
        )
    except OSError as error:
        where = error.filename or out
        raise AppError(
            f"cannot write {str(where)!r}: {error.strerror or error}; choose a "
            "folder you can write to with --out"
        ) from None
    for member, text in result.failed:
        print(f"bloomfront: member {member} failed twice and is left out: {text}")
    a0, a1 = result.area_mean[0] / 1e6, result.area_mean[-1] / 1e6
    print(
        f"bloomfront: ensemble of {len(result.used)} of {result.members} members: wrote "
        f"probability/ ({len(result.times)} times), probability.nc, arrival_p10/p50/p90.tif, "
        f"area.csv{', points.csv' if scenario.points else ''} and ensemble.json into "
        f"{out}{os.sep} (mean covered area {a0:.1f} -> {a1:.1f} km^2 over "
        f"{units.format_duration(float(result.times[-1]))})"
    )
    stats = result.statistics
    for k, point in enumerate(scenario.points):
        hours = ", ".join(
            f"p{round(100 * q)} {units.format_duration(3600.0 * h)}"
            for q, h in zip(QUANTILES, stats.points_h[:, k], strict=True)
            if math.isfinite(h)
        )
        print(
            f"bloomfront: watch point {point.name!r}: reached by {stats.p_reached[k]:.0%} of "
            f"the members{f' ({hours} after the start)' if hours else ''}"
        )
    return 0
