"""The ``bloomfront`` command line: ``run`` (off-screen export) and ``view`` (interactive).

``bloomfront`` with no arguments runs the built-in default (Taihu, three northern bays, two
days) into ``./bloomfront-out/``. Bad input prints one line, ``bloomfront: error: ...``, to
stderr and returns a non-zero status, without a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import errno
import logging
import math
import os
import re
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path

import gis
import solver
from app import __version__, units
from app._interrupts import Terminated, interrupts
from app.errors import AppError, ScenarioError
from app.scenario import (
    AUTO_CELLS,
    GridSpec,
    LakeSpec,
    Scenario,
    default_scenario,
    load_scenario,
    parse_size,
)

__all__ = ["build_parser", "main", "scenario_from_args"]

DEFAULT_OUT = Path("bloomfront-out")


class _UsageError(Exception):
    """A command-line mistake (exit status 2)."""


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


def _folder(text: str) -> Path:
    if not text.strip():  # an unset shell variable: never the current folder by accident
        raise argparse.ArgumentTypeError(f"{text!r} is empty; name a folder (bloomfront-out)")
    return Path(text)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number > 0")
    return value


def _cells(text: str) -> int | str:
    """``--cells``: a whole number > 0, or "auto" (:data:`app.scenario.AUTO_CELLS`)."""
    return "auto" if text.strip().lower() == "auto" else _positive_int(text)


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
        type=_folder,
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
    p.add_argument(
        "--points",
        type=Path,
        metavar="FILE.csv",
        help="watch points (columns name,lon,lat): their arrival times go into points.csv "
        "(instead of the scenario's [[points]])",
    )
    p.add_argument("--duration", metavar="TIME", help='simulated time, such as "2 days"')
    p.add_argument(
        "--cells",
        type=_cells,
        metavar="N",
        help=f'grid cells along the lake\'s longer side, or "auto" ({AUTO_CELLS})',
    )
    p.add_argument(
        "--frames",
        type=_positive_int,
        metavar="N",
        help="number of output times (frames), from 0 to the duration",
    )
    p.add_argument("--size", metavar="WxH", help="frame size in pixels, such as 1280x960")
    p.add_argument("--name", metavar="TEXT", help="the title of frames and of the viewer")
    p.add_argument(
        "--camera", choices=("oblique", "top"), help="the camera of frames and of the viewer"
    )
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
    commands = parser.add_subparsers(
        dest="command", metavar="{run,view,score,calibrate,ensemble}", parser_class=_Parser
    )
    run = commands.add_parser(
        "run",
        help="simulate and write frames, a movie and results",
        description="Simulate off-screen and write frames/, area.csv, "
        "fronts.geojson, phi.pvd and phi_final.vti into the output folder.",
    )
    _add_options(run)
    run.add_argument(
        "--overwrite",
        action="store_true",
        help="replace files in the output folder that bloomfront did not write (by default "
        "such files are refused; files of an earlier run are always replaced)",
    )
    view = commands.add_parser(
        "view",
        help="simulate in the interactive viewer",
        description="Open the interactive viewer on a scenario.",
    )
    _add_options(view)
    view.add_argument(
        "--ensemble",
        type=_folder,
        metavar="DIR",
        help="show the probability of cover of this 'bloomfront ensemble' output folder "
        "(run with the same scenario and options)",
    )
    from app.outputs import calibrate, score

    score.add_arguments(
        commands.add_parser(
            "score",
            help="score a run against an observed bloom map (and beside persistence)",
            description="Compare a run's state at the observed time with an observed bloom "
            "map: IoU, POD, FAR, bias and front displacement, for the run and for "
            "persistence; writes score.json into the run folder.",
        )
    )
    calibrate.add_arguments(
        commands.add_parser(
            "calibrate",
            help="fit growth and drift parameters to an observed bloom map",
            description="Search scenario parameters that best match an observed bloom map; "
            "writes calibration.json and the best scenario (TOML).",
        )
    )
    from app.ensemble import command as ensemble

    members = commands.add_parser(
        "ensemble",
        help="run perturbed members on dask: probability of cover, arrival-time ranges",
        description="Run the scenario's [ensemble] members (on a dask LocalCluster, or "
        "--scheduler) and write probability/, probability.nc, arrival_p10/p50/p90.tif, "
        f"area.csv and points.csv into the output folder (default ./{ensemble.DEFAULT_OUT}/).",
    )
    _add_options(members)
    ensemble.add_arguments(members)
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
        with _option(("--lake-at", "lake.lake_at")):
            changes["lake"] = LakeSpec(
                file=args.lake, lake_at=args.lake_at, image=args.image, crs=args.crs
            )
        if args.scenario is None:  # the default's seeds, grid and start are Taihu's
            changes["seeds"] = ()
            changes["name"] = ""
            changes["grid"] = GridSpec()  # cells chosen from the lake's size (AUTO_CELLS)
            changes["start"] = None  # no date: the elapsed time, and UTC in the files
    if args.crs is not None and args.image is None:
        raise _UsageError("--crs goes with --image (the CRS of its world file)")
    if args.points is not None:
        from app.outputs.points import read_points

        changes["points"] = read_points(args.points)
    if args.duration is not None:
        with _option(("--duration", "--duration")):
            changes["duration"] = units.parse(args.duration, "time", name="--duration")
        if not changes["duration"] > 0:
            raise _UsageError(f"--duration {args.duration!r} must be more than 0 s")
    if args.cells is not None:
        with _option(("--cells", "grid.cells")):
            changes["grid"] = dataclasses.replace(scenario.grid, cells=args.cells, spacing=None)
    output = {}
    if args.frames is not None:
        if args.frames < 2:
            raise _UsageError(f"--frames {args.frames} must be 2 or more (start and end)")
        output.update(frames=args.frames, every=None, times=None)
    if args.movie is not None:
        output["movie"] = args.movie.absolute()  # relative to where the command runs
    if args.fps is not None:
        if args.movie is None and scenario.output.movie is None:
            raise _UsageError(
                f"--fps {args.fps} goes with a movie; add --movie FILE.mp4 (or drop --fps)"
            )
        output["fps"] = args.fps
    if output:
        with _option(("--frames", "output.frames"), ("--fps", "output.fps"), ("--movie", "movie")):
            changes["output"] = dataclasses.replace(scenario.output, **output)
    if args.name is not None:
        if not args.name.strip():
            raise _UsageError(
                f"--name {args.name!r} is blank; give a title, or leave --name out to title "
                "frames by the scenario's name or the lake's"
            )
        changes["name"] = args.name
    render = {} if args.camera is None else {"camera": args.camera}
    if args.size is not None:
        with _option(("--size", "--size")):
            render["size"] = parse_size(args.size, "--size")
    if render:
        changes["render"] = dataclasses.replace(scenario.render, **render)
    return scenario.replace(**changes) if changes else scenario


@contextlib.contextmanager
def _option(*names: tuple[str, str]) -> Iterator[None]:
    """Report a bad command-line value as a command-line mistake naming its option.

    The scenario's own checks name the scenario key (``grid.cells = 5 is out of range``);
    for a value typed on the command line the option is named instead (``--cells 5 is
    out of range``). ``names`` are ``(option, key)`` pairs.
    """
    try:
        yield
    except ScenarioError as error:
        text = str(error)
        for option, key in names:
            if text.startswith(f"{key} = "):
                text = f"{option} {text[len(key) + 3 :]}"
            elif text.startswith(f"{key} "):
                text = f"{option} {text[len(key) + 1 :]}"
        raise _UsageError(text) from None


def _summary(result, out: Path) -> str:
    a0, a1 = result.areas[0] / 1e6, result.areas[-1] / 1e6
    movie = f", movie {result.movie}" if result.movie is not None else ""
    points = ", points.csv" if result.reached else ""
    lines = [
        f"bloomfront: wrote {len(result.times)} frames, area.csv, fronts.geojson, arrival.tif, "
        f"isochrones.geojson, shore.csv, shore.geojson{points}, fields.nc, phi.pvd and "
        f"phi_final.vti "
        f"into {out}{os.sep}{movie} (covered area {a0:.1f} -> {a1:.1f} km^2 over "
        f"{units.format_duration(float(result.times[-1]))})"
    ]
    for name, first in result.reached:
        when = ("not reached" if not math.isfinite(first) else
                f"reached {units.format_duration(first)} after the start")
        lines.append(f"bloomfront: watch point {name!r}: {when}")
    return "\n".join(lines)


def _cannot_write(error: OSError, out: Path) -> str:
    """Return the one line for an output that cannot be written, with the fix that applies."""
    where = error.filename if error.filename else out
    if error.errno in (errno.ENOSPC, errno.EDQUOT):
        fix = "free some space on that disk (or choose a folder on another one) and run again"
    elif error.errno == errno.EROFS:
        fix = "that file system is read-only; choose a folder you can write to"
    else:
        fix = "choose a folder you can write to"
    return f"cannot write {str(where)!r}: {error.strerror or error}; {fix}"


def _run(args: argparse.Namespace, log: _Log) -> int:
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
        result = run_case(
            case,
            out,
            movie=movie,
            fps=scenario.output.fps,
            quiet=args.quiet,
            overwrite=args.overwrite,
            log=log.text,
        )
    except OSError as error:
        raise AppError(_cannot_write(error, out)) from None
    print(_summary(result, out))
    for note in case.notes:
        print(f"bloomfront: {note}")
    return 0


def _view(args: argparse.Namespace) -> int:
    from app.setup import build_case
    from app.viewer import check_display, view

    for given, option in ((args.movie, "--movie"), (args.fps, "--fps")):
        if given is not None:
            raise _UsageError(f"{option} goes with 'bloomfront run' (the viewer writes no movie)")
    check_display()  # before the case is built, so that the error comes at once
    ensemble = None
    if args.ensemble is not None:
        from app.ensemble.view import EnsembleView

        ensemble = EnsembleView(args.ensemble)  # before the case too
    case = build_case(scenario_from_args(args))
    if ensemble is not None:
        ensemble.check(case)
    view(case, screenshot_dir=args.out, ensemble=ensemble)
    return 0


#: The library's argument names in its hints -> what a user of the command line types.
_HINTS = (
    (re.compile(r", or pass crs=\.\.\."), ""),  # outlines take no CRS on the command line
    (re.compile(r"\bcrs='([^']*)'"), r"--crs \1"),
    (re.compile(r"\bcrs=\.\.\."), "--crs CRS"),
    (re.compile(r"\bcells=N or spacing=S"), "--cells N or grid.spacing"),
    (re.compile(r"\bcells=(\w+)"), r"--cells \1"),
    (re.compile(r"\bspacing="), "grid.spacing = "),
)


def _one_line(error: BaseException) -> str:
    if isinstance(error, OSError):
        reason = error.strerror or str(error)
        text = f"{error.filename}: {reason}" if error.filename else reason
    else:
        text = str(error)
    if isinstance(error, solver.SolverError | gis.GISError):
        for pattern, replacement in _HINTS:
            text = pattern.sub(replacement, text)
    return " ".join(text.split())


class _Log(logging.Handler):
    """Keeps what the libraries say (warnings, VTK's messages) for bloomfront.log."""

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(self.format(record))

    def text(self) -> str:
        """Return the messages so far, one a line ("" when none)."""
        return "".join(f"{line}\n" for line in self.lines)


@contextlib.contextmanager
def _quiet_libraries() -> Iterator[_Log]:
    """Send the libraries' warnings and VTK's messages to a log instead of the terminal.

    The one line of ``bloomfront: ...`` is all a user sees. Warnings that the active
    filters turn into errors (as the tests do) still raise.
    """
    import pyvista as pv

    log = _Log()
    root, ours = logging.getLogger(), logging.getLogger("bloomfront")
    level = ours.level
    root.addHandler(log)  # before any library's logging.error() sets up a stderr handler
    ours.setLevel(logging.INFO)
    logging.captureWarnings(True)
    try:
        with pv.vtk_verbosity("off"):  # VTK's own logger writes to stderr
            yield log
    finally:
        logging.captureWarnings(False)
        ours.setLevel(level)
        root.removeHandler(log)


def _joined_negative_values(argv: list[str]) -> list[str]:
    """Join ``--lake-at -81.2,42.2`` into ``--lake-at=-81.2,42.2``.

    argparse takes an argument that starts with '-' for an option, unless it is a plain
    negative number; a longitude west of Greenwich is not one.
    """
    joined: list[str] = []
    for arg in argv:
        if joined and joined[-1] == "--lake-at" and re.fullmatch(r"-[\d.][\d.,\s+-]*", arg):
            joined[-1] = f"--lake-at={arg}"
        else:
            joined.append(arg)
    return joined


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
        command-line mistake, 130 when interrupted (Ctrl-C), 143 when terminated
        (SIGTERM); an interrupted run leaves its output folder as it was.
    """
    argv = _joined_negative_values(list(sys.argv[1:] if argv is None else argv))
    first = argv[0] if argv else ""
    commands = ("run", "view", "score", "calibrate", "ensemble", "-h", "--help", "--version")
    implicit = first not in commands
    if implicit:
        argv.insert(0, "run")
    try:
        with interrupts(), _quiet_libraries() as log:
            if implicit and first.isidentifier() and not Path(first).exists():  # mistyped
                raise _UsageError(
                    f"unknown command {first!r}; use 'bloomfront run' or 'bloomfront view', "
                    "optionally with a SCENARIO.toml (see 'bloomfront --help')"
                )
            args = build_parser().parse_args(argv)
            if args.command in ("score", "calibrate", "ensemble"):
                return args.handler(args)
            return _view(args) if args.command == "view" else _run(args, log)
    except _UsageError as error:
        print(f"bloomfront: error: {_one_line(error)}", file=sys.stderr)
        return 2
    except (AppError, solver.SolverError, gis.GISError, OSError) as error:
        print(f"bloomfront: error: {_one_line(error)}", file=sys.stderr)
        return 1
    except Terminated:
        print("bloomfront: terminated (SIGTERM); the output folder is as it was", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("bloomfront: interrupted; the output folder is as it was", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
