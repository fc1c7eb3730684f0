"""The ``bloomfront`` command line: ``run`` (off-screen export) and ``view`` (interactive).

``bloomfront`` with no arguments runs the built-in default (Taihu, three northern bays, two
days) into ``./bloomfront-out/``. Bad input prints one line, ``bloomfront: error: ...``, to
stderr and returns a non-zero status, without a traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import gis
import solver
from app import __version__, units
from app.errors import AppError, ScenarioError
from app.scenario import LakeSpec, Scenario, default_scenario, load_scenario, parse_size

__all__ = ["build_parser", "main", "scenario_from_args"]

DEFAULT_OUT = Path("bloomfront-out")


class _UsageError(Exception):
    """A command-line mistake that argparse found."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage dump
        raise _UsageError(f"{message} (see '{self.prog} --help')")


def _lonlat(text: str) -> tuple[float, float]:
    try:
        lon, lat = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--lake-at {text!r} is not LON,LAT, such as 120.2,31.2"
        ) from None
    return lon, lat


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number > 0")
    return value


def _add_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario",
        nargs="?",
        type=Path,
        metavar="SCENARIO.toml",
        help="scenario file (default: the built-in Taihu scenario)",
    )
    p.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help=f"output folder (default: ./{DEFAULT_OUT}/); for view, where 's' saves "
        "screenshots (default: the current folder)",
    )
    lake = p.add_mutually_exclusive_group()
    lake.add_argument(
        "--lake",
        type=Path,
        metavar="FILE",
        help="lake outline, GeoJSON or ESRI Shapefile in lon/lat",
    )
    lake.add_argument(
        "--lake-at",
        type=_lonlat,
        metavar="LON,LAT",
        help="the built-in (GSHHG) lake containing this point",
    )
    lake.add_argument(
        "--image",
        type=Path,
        metavar="FILE",
        help="top-view picture of the lake (with a world file)",
    )
    p.add_argument(
        "--crs",
        metavar="CRS",
        help="CRS of the --image world file, such as EPSG:32651 (default lon/lat)",
    )
    p.add_argument("--duration", metavar="TIME", help='simulated time, such as "2 days"')
    p.add_argument(
        "--cells", type=_positive_int, metavar="N", help="grid cells along the lake's longer side"
    )
    p.add_argument(
        "--frames",
        type=_positive_int,
        metavar="N",
        help="number of output times (frames), from 0 to the duration",
    )
    p.add_argument("--size", metavar="WxH", help="frame size in pixels, such as 1280x960")
    p.add_argument("--movie", type=Path, metavar="FILE", help="also write a movie (.mp4 or .gif)")
    p.add_argument("--fps", type=_positive_int, metavar="N", help="movie frames per second")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``bloomfront``."""
    parser = _Parser(
        prog="bloomfront",
        description="Simulate and animate a floating algae bloom spreading over a lake.",
        epilog="With no command, 'bloomfront' runs the built-in Taihu scenario.",
    )
    parser.add_argument("--version", action="version", version=f"bloomfront {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="{run,view}", parser_class=_Parser)
    run = commands.add_parser(
        "run",
        help="simulate and write frames, a movie and results",
        description="Simulate off-screen and write frames/, area.csv, "
        "fronts.geojson, phi.pvd and phi_final.vti into the output folder.",
    )
    _add_options(run)
    view = commands.add_parser(
        "view",
        help="simulate in the interactive viewer",
        description="Open the interactive viewer on a scenario.",
    )
    _add_options(view)
    return parser


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """Return the scenario named on the command line, with the options applied over it.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of ``run`` or ``view``.

    Returns
    -------
    Scenario
        The scenario file's (or the built-in default), command-line values winning.
    """
    scenario = default_scenario() if args.scenario is None else load_scenario(args.scenario)
    changes: dict = {}
    if args.lake is not None or args.lake_at is not None or args.image is not None:
        changes["lake"] = LakeSpec(
            file=args.lake, lake_at=args.lake_at, image=args.image, crs=args.crs
        )
        if args.scenario is None:  # the default's seeds are in Taihu: seed the new lake
            changes["seeds"] = ()
            changes["name"] = ""
    if args.crs is not None and args.image is None:
        raise ScenarioError("--crs goes with --image (the CRS of its world file)")
    if args.duration is not None:
        changes["duration"] = units.parse(args.duration, "time", name="--duration")
        if changes["duration"] <= 0:
            raise ScenarioError(f"--duration {args.duration!r} must be more than 0 s")
    if args.cells is not None:
        changes["grid"] = dataclasses.replace(scenario.grid, cells=args.cells, spacing=None)
    output = {}
    if args.frames is not None:
        if args.frames < 2:
            raise ScenarioError(f"--frames {args.frames} must be 2 or more (start and end)")
        output.update(frames=args.frames, every=None, times=None)
    if args.movie is not None:
        output["movie"] = args.movie.absolute()  # relative to where the command runs
    if args.fps is not None:
        output["fps"] = args.fps
    if output:
        changes["output"] = dataclasses.replace(scenario.output, **output)
    if args.size is not None:
        changes["render"] = dataclasses.replace(
            scenario.render, size=parse_size(args.size, "--size")
        )
    return scenario.replace(**changes) if changes else scenario


def _summary(result, out: Path) -> str:
    a0, a1 = result.areas[0] / 1e6, result.areas[-1] / 1e6
    movie = f", movie {result.movie}" if result.movie is not None else ""
    return (
        f"bloomfront: wrote {len(result.times)} frames, area.csv, fronts.geojson, phi.pvd and "
        f"phi_final.vti into {out}{os.sep}{movie} (covered area {a0:.1f} -> {a1:.1f} km^2 over "
        f"{units.format_duration(float(result.times[-1]))})"
    )


def _run(args: argparse.Namespace) -> int:
    from app.run import run_case
    from app.setup import build_case
    from app.viewer import no_display_reason

    if sys.platform.startswith("linux") and no_display_reason() is not None:
        # no X server to talk to: render with OSMesa rather than try X first (and warn)
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkOSOpenGLRenderWindow")
    scenario = scenario_from_args(args)
    out = args.out if args.out is not None else DEFAULT_OUT
    case = build_case(scenario)
    movie = scenario.output.movie
    if movie is not None and not movie.is_absolute():
        movie = out / movie  # a scenario's movie goes into the output folder
    try:
        result = run_case(case, out, movie=movie, fps=scenario.output.fps, quiet=args.quiet)
    except OSError as error:
        where = error.filename if error.filename else out
        raise AppError(
            f"cannot write {str(where)!r}: {error.strerror or error}; "
            "choose a folder you can write to"
        ) from None
    print(_summary(result, out))
    for note in case.notes:
        print(f"bloomfront: {note}")
    return 0


def _view(args: argparse.Namespace) -> int:
    from app.setup import build_case
    from app.viewer import check_display, view

    check_display()  # before the case is built, so that the error comes at once
    view(build_case(scenario_from_args(args)), screenshot_dir=args.out)
    return 0


def _one_line(error: BaseException) -> str:
    if isinstance(error, OSError):
        reason = error.strerror or str(error)
        text = f"{error.filename}: {reason}" if error.filename else reason
    else:
        text = str(error)
    return " ".join(text.split())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``bloomfront`` command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 1 on bad input or an output that cannot be written, 2 on a
        command-line mistake, 130 when interrupted.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    first = argv[0] if argv else ""
    implicit = first not in ("run", "view", "-h", "--help", "--version")
    if implicit:
        argv.insert(0, "run")
    try:
        if implicit and first.isidentifier() and not Path(first).exists():  # a mistyped command
            raise _UsageError(
                f"unknown command {first!r}; use 'bloomfront run' or 'bloomfront view', "
                "optionally with a SCENARIO.toml (see 'bloomfront --help')"
            )
        args = build_parser().parse_args(argv)
        return _view(args) if args.command == "view" else _run(args)
    except _UsageError as error:
        print(f"bloomfront: error: {_one_line(error)}", file=sys.stderr)
        return 2
    except (AppError, solver.SolverError, gis.GISError, OSError) as error:
        print(f"bloomfront: error: {_one_line(error)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("bloomfront: interrupted; nothing was written", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
