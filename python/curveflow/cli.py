"""The ``curveflow`` command.

::

    curveflow demo [--out DIR] [-q]       the nonconvex curve driven by f = 10 (paper 1, Table 4.14)
    curveflow run RUN.toml [--set K=V]... [--out DIR] [--dry-run] [--resume] [-q]
    curveflow reproduce PAPER [--table T] [--fast] [--workers N] [-q]
    curveflow figures PAPER [--figure F] [--out DIR] [-q]
    curveflow sweep SWEEP.toml [--workers N] [--scheduler ADDRESS] [--out DIR] [-q]
    curveflow segment IMAGE [--init box|grid|ROW,COL[;ROW,COL...]|MASK.png] [--model M] [--out DIR]
    curveflow shapes
    curveflow --version

Paths (``--out``, the run file, the paths in it) may start with ``~``, the home folder. What
takes longer than a second shows progress on stderr where it is a terminal, but for ``-q``.

Exit status: 0 success, 2 bad input (the message names the key, value, file or line, and what
is allowed), 1 numerical breakdown (everything computed up to it is still written), 130
interrupted by Ctrl-C (so is everything computed up to then).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import textwrap
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import curveflow
from curveflow import _core, runfile
from curveflow._optional import MissingDependencyError, require
from curveflow._progress import Phases, StepProgress, wanted
from curveflow.errors import BreakdownError, CurveflowError, InputError, OutputError, RunInterrupted
from curveflow.flows import SurfaceDiffusion, describe
from curveflow.region import Region
from curveflow.region_solution import RegionSolution
from curveflow.solution import Solution

__all__ = ["DEMO_RUN", "main"]

DEMO_RUN = """\
# The demo: paper 1's Table 4.14 setting, the nonconvex curve (4.15) expanding under f = 10.
[curve]
shape = "nonconvex"
n = 3200

[flow]
kind = "curvature"
eps = 1.0
force = 10.0

[redistribution]
omega = 1.0

[solver]
scheme = "higher-order"
dt = 1.25e-5
t_end = 0.02
save_every = 40

[output]
name = "demo"
formats = ["png", "gif", "csv"]
"""
"""The run that ``curveflow demo`` makes (a run file of its own)."""


def _step_progress(spec: runfile.RunSpec, quiet: bool) -> StepProgress | None:
    if not wanted(quiet):
        return None
    solver = spec.sections["solver"]
    # An adaptive run's steps are not known ahead: its bar updates as often as 1000 steps would.
    dt = solver["dt"] if solver["dt"] is not None else solver["t_end"] / 1000
    return StepProgress(t_end=solver["t_end"], dt=dt, file=sys.stderr)


def _describe(spec: runfile.RunSpec) -> str:
    curve = spec.sections["curve"]
    if isinstance(spec.curve, Region):
        region = spec.curve
        named = "region" if "curves" in curve else curve["region"]
        source = f"{named} of {region.n_curves} curves ({len(region.holes)} holes, n = {region.n_nodes})"
    else:
        shown = f"{curve['shape']} curve" if "shape" in curve else curve["file"]
        source = f"{shown} (n = {spec.curve.n})"
    solver = spec.sections["solver"]
    if "topology" in solver:
        source += f", topology {solver['topology']!r}"
    scheme = f", {solver['scheme']} scheme" if solver["scheme"] else ""
    steps = (
        f"dt = {solver['dt']:g}"
        if solver["dt"] is not None
        else f"adaptive steps (rtol = {solver['rtol']:g}, atol = {solver['atol']:g})"
    )
    times = f"{steps}, t_end = {solver['t_end']:g}"
    return f"{source}, {describe(spec.flow)}{scheme}, {times}"


def _region_summary(sol: RegionSolution) -> list[str]:
    """The end of a region run: its time, curves, area and length, then every event."""
    last = sol.regions[-1]
    lines = [
        f"  t      = {sol.times[-1]:.6g} after {sol.stats.steps} steps ({sol.stats.solves} linear solves"
        + (f", {sol.stats.rejected_total} rejected)" if sol.stats.rejected else ")"),
        f"  curves = {last.n_curves} ({len(last.holes)} holes)",
        f"  area   = {sol.area[-1]:.7g} (fourth-order (4.7), holes subtracted; "
        f"polygon {sol.polygon_area[-1]:.7g})",
        f"  length = {sol.length[-1]:.7g}",
        f"  events = {len(sol.events)}",
    ]
    lines += [
        f"    t = {e.time:.6g}: {e.kind} {', '.join(map(str, e.parents))}"
        + (f" -> {', '.join(map(str, e.children))}" if e.children else "")
        for e in sol.events
    ]
    return lines


def _summary(sol: Solution | RegionSolution) -> list[str]:
    if isinstance(sol, RegionSolution):
        return _region_summary(sol)
    # Each flow's area first as its paper reports it: paper 1 the fourth-order area (4.7), paper 2
    # (surface diffusion, which preserves area) the polygon's.
    fourth, polygon = f"{sol.area[-1]:.7g}", f"{sol.polygon_area[-1]:.7g}"
    area = (
        f"{polygon} (polygon; fourth-order (4.7) {fourth})"
        if isinstance(sol.flow, SurfaceDiffusion)
        else f"{fourth} (fourth-order (4.7); polygon {polygon})"
    )
    return [
        f"  t      = {sol.times[-1]:.6g} after {sol.stats.steps} steps ({sol.stats.solves} linear solves"
        + (f", {sol.stats.rejected_total} rejected)" if sol.stats.rejected else ")"),
        f"  area   = {area}",
        f"  length = {sol.length[-1]:.7g}",
    ]


def _phases(total: int, desc: str, quiet: bool) -> contextlib.AbstractContextManager[Phases | None]:
    """A :class:`Phases` bar for ``total`` pieces of work, or nothing where no progress is wanted."""
    return Phases(total, desc=desc, file=sys.stderr) if wanted(quiet) else contextlib.nullcontext()


def _execute(spec: runfile.RunSpec, quiet: bool, resume: bool = False) -> int:
    print(f"curveflow: {_describe(spec)}")
    steps = _step_progress(spec, quiet)
    started = time.perf_counter()

    def writing(name: str) -> None:
        # The run's bar goes when its outputs start, and theirs takes its place.
        if steps is not None:
            steps.close()
        if files is not None:
            files.start(name)

    try:
        written_after = len(spec.output_files) - (runfile.store_path(spec.output) is not None)
        with _phases(written_after, "writing", quiet) as files:
            result = runfile.execute(spec, callback=steps, writing=writing, resume=resume)
    except RunInterrupted as interrupt:
        return _interrupted(interrupt)
    except OutputError as failed:
        # The run is reported as it went; then what could not be written.
        breakdown = failed.__cause__ if isinstance(failed.__cause__, BreakdownError) else None
        _report_run(failed.solution, breakdown, failed.files, started)
        print(f"curveflow: error: {failed}", file=sys.stderr)
        return 1
    finally:
        if steps is not None:
            steps.close()
    return 1 if _report_run(result.solution, result.error, result.files, started) else 0


def _report_run(
    sol: Solution | RegionSolution | None,
    breakdown: BreakdownError | None,
    files: Sequence[Path],
    started: float,
) -> bool:
    """Prints how the run ended, its diagnostics, the files written and a breakdown; returns
    whether there was one."""
    seconds = time.perf_counter() - started
    if sol is not None and len(sol):
        ending = f"stopped: {sol.stop_reason}" if sol.stop_reason is not None else "broke down"
        print(f"{ending} ({seconds:.2f} s including the outputs)")
        print("\n".join(_summary(sol)))
    kept = _report_files(files)
    if breakdown is None:
        return False
    when = (
        f" in step {breakdown.step} at t = {breakdown.time:.6g}"
        if breakdown.step is not None and breakdown.time is not None
        else ""
    )
    print(f"curveflow: numerical breakdown{when}: {breakdown.cause or breakdown}{kept}", file=sys.stderr)
    return True


def _report_files(files: Sequence[Path]) -> str:
    """Lists the files written; returns how a run cut short says what of it was kept."""
    if not files:
        return "; nothing was saved"
    print("wrote:")
    print("\n".join(f"  {path}" for path in files))
    return "; the states computed up to then are written above"


def _interrupted(interrupt: RunInterrupted) -> int:
    """Reports a run stopped by Ctrl-C, whose states up to then :func:`runfile.execute` wrote."""
    partial = interrupt.solution
    when = f" at t = {partial.times[-1]:.6g}" if partial is not None and len(partial) else ""
    kept = _report_files(interrupt.files)
    print(f"curveflow: interrupted{when}{kept}", file=sys.stderr)
    for path, reason in interrupt.failures:
        print(f"curveflow: error: cannot write {path}: {reason}", file=sys.stderr)
    return 130


def _demo(args: argparse.Namespace) -> int:
    return _execute(runfile.loads(DEMO_RUN, out=args.out, source="<demo>", name="demo"), args.quiet)


def _run(args: argparse.Namespace) -> int:
    spec = runfile.load_any(args.run_file, args.set or (), out=args.out)
    if isinstance(spec, runfile.SegmentationSpec):
        if args.dry_run:
            sys.stdout.write(spec.to_toml())
            return 0
        if args.resume:
            raise runfile.RunFileError(f"{spec.source}: a segmentation has no stored run to --resume")
        return _write_segmentation(spec.image, spec.init, spec.options, spec.out, spec.name)
    if args.dry_run:
        sys.stdout.write(spec.to_toml())
        return 0
    return _execute(spec, args.quiet, resume=args.resume)


def _unknown_paper(name: str) -> bool:
    """Reports an unknown paper name (exit status 2 follows) and says whether it was one."""
    from curveflow import papers

    known = list(papers.PAPERS)
    if name in known:
        return False
    print(
        f"curveflow: error: unknown paper {name!r}{runfile.did_you_mean(name, known)} "
        f"(known: {', '.join(known)})",
        file=sys.stderr,
    )
    return True


def _reproduce(args: argparse.Namespace) -> int:
    from curveflow import papers

    if _unknown_paper(args.paper):
        return 2
    total = 1 if args.table is not None else len(papers.PAPERS[args.paper].TABLES)
    with _phases(total, "reproducing", args.quiet) as tables:
        text = papers.reproduce(
            args.paper,
            args.table,
            full=not args.fast,
            progress=None if tables is None else tables.start,
            workers=args.workers,
        )
    print(text)
    return 0


def _figures(args: argparse.Namespace) -> int:
    from curveflow import papers

    if _unknown_paper(args.paper):
        return 2
    started = time.perf_counter()
    total = 1 if args.figure is not None else len(getattr(papers.PAPERS[args.paper], "FIGURES", {}))
    with _phases(total, "drawing", args.quiet) as figures:
        # ~ is the home folder, as in a run file's paths, also where no shell expanded it (--out=~/figures)
        paths = papers.figures(
            args.paper,
            args.figure,
            out=os.path.expanduser(args.out),
            progress=None if figures is None else figures.start,
        )
    print(f"wrote ({time.perf_counter() - started:.1f} s):")
    print("\n".join(f"  {path.resolve()}" for path in paths))
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from curveflow.sweeps import sweep

    executor: Any = "threads" if args.workers != 1 else "serial"
    client = None
    if args.scheduler:
        distributed = require("distributed", extra="dask", purpose="curveflow sweep --scheduler")
        client = executor = distributed.Client(args.scheduler)
    path = Path(os.path.expanduser(args.sweep_file))
    try:
        table = sweep(path, executor=executor, workers=args.workers, progress=wanted(args.quiet))
    finally:
        if client is not None:
            client.close()
    out = Path(os.path.expanduser(args.out))
    out.mkdir(parents=True, exist_ok=True)
    target = out / f"{path.stem}-sweep.csv"
    table.to_csv(target, index=False)
    failed = int((table["error"] != "").sum())
    shown = [c for c in table.columns if c not in ("message", "error") or failed]
    print(table[shown].to_string(index=False))
    print(f"{len(table)} runs, {failed} failed; wrote {target.resolve()}")
    return 0


def _segment(args: argparse.Namespace) -> int:
    from curveflow.segmentation import Seeds

    init: Any = args.init
    if args.init not in ("box", "grid"):
        try:
            points = [tuple(float(v) for v in pair.split(",")) for pair in args.init.split(";")]
        except ValueError:
            points = []
        init = (
            Seeds(points, radius=args.radius)
            if points and all(len(p) == 2 for p in points)
            else Path(args.init)
        )
    options = {
        "model": args.model,
        "polarity": args.polarity,
        "objects": args.objects,
        "sigma": args.sigma,
        "eps": args.eps,
        "speed": args.speed,
    }
    # The geodesic model's options: passed when given, so cf.segment's defaults hold otherwise.
    for key in ("edge", "contrast", "alpha", "balloon", "attraction", "dt"):
        if getattr(args, key) is not None:
            options[key] = getattr(args, key)
    return _write_segmentation(Path(args.image), init, options, Path(os.path.expanduser(args.out)), None)


def _write_segmentation(
    image_path: Path, init: Any, options: dict[str, Any], out: Path, name: str | None
) -> int:
    """Segments the picture at ``image_path`` from ``init`` (a :func:`curveflow.segment` init, or
    the path of a mask picture), writes every output to ``out`` and says what it did."""
    from curveflow.segmentation import segment
    from curveflow.segmentation.files import read_grey, read_mask
    from curveflow.segmentation.outputs import write_segmentation

    image, colour = read_grey(image_path)
    if isinstance(init, Path):
        init = read_mask(init)
    started = time.perf_counter()
    result = segment(image, init, **options)
    seconds = time.perf_counter() - started
    paths = write_segmentation(result, image, out, name or image_path.stem)
    region = result.region
    runs = result.runs
    print(
        f"{image_path.name}: {image.shape[0]} × {image.shape[1]} pixels"
        f"{' (colour, converted by luminance)' if colour else ''}; {len(region.outer)} object(s), "
        f"{len(region.holes)} hole(s), {int(result.mask.sum())} pixels inside, in {seconds:.2f} s "
        f"(stopped: {result.stop_reason}, {sum(len(r.events) for r in runs)} topological event(s))"
    )
    print("wrote:\n" + "\n".join(f"  {p.resolve()}" for p in paths))
    return 0


def _shapes(args: argparse.Namespace) -> int:
    print("Built-in shapes; in a run file: [curve] shape = NAME, n = NODES and the parameters.")
    print("In Python: curveflow.shapes.by_name(NAME, n, **parameters).\n")
    for name, (params, description) in _core.shape_catalog():
        shown = ", ".join(f"{p} = {default:g}" for p, default in params) or "no parameters"
        print(f"  {name:<18} {shown}\n  {'':<18} {description}")
    return 0


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="curveflow",
        description="Evolve closed plane curves by geometric flows, with tangential redistribution.",
        epilog="Exit status: 0 success, 2 bad input, 1 numerical breakdown, 130 interrupted. "
        "User guide: docs/ in the source.",
    )
    parser.add_argument("--version", action="version", version=f"curveflow {curveflow.__version__}")
    commands = parser.add_subparsers(title="commands", metavar="COMMAND", required=True)

    def quiet(sub: argparse.ArgumentParser) -> None:
        sub.add_argument("-q", "--quiet", action="store_true", help="no progress bars")

    demo = commands.add_parser(
        "demo", help="run the built-in demo and write a picture, an animation and the diagnostics"
    )
    demo.add_argument(
        "--out", metavar="DIR", default="curveflow-out", help="output folder (default: %(default)s)"
    )
    quiet(demo)
    demo.set_defaults(command=_demo)

    run = commands.add_parser("run", help="run a TOML run file (see docs/run-files.md)")
    run.add_argument("run_file", metavar="RUN.toml")
    run.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a key, e.g. --set solver.dt=1e-4 (dotted key; the value is TOML); repeatable",
    )
    run.add_argument("--out", metavar="DIR", help="output folder, instead of [output] dir")
    run.add_argument(
        "--dry-run", action="store_true", help="print the resolved run file (defaults filled in) and exit"
    )
    run.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in the store an earlier run of this file left ([output] store = true), "
        "to the file's t_end: the numbers of one run, bit for bit",
    )
    quiet(run)
    run.set_defaults(command=_run)

    from curveflow import papers  # its durations only: the paper modules are imported when used

    timings = [
        f"  {paper}\n{textwrap.indent(textwrap.fill(papers.durations(paper), 75), '    ')}"
        for paper in papers.PAPERS
    ]
    heading = f"PAPER is one of these; how long each table takes (measured {papers.MEASURED}):"
    rep = commands.add_parser(
        "reproduce",
        help="recompute a paper's tables and print them beside the printed ones",
        description="Recompute a paper's tables and print them beside the printed ones.",
        epilog="\n".join([textwrap.fill(heading, 79), *timings]),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    rep.add_argument("paper", metavar="PAPER", help="the paper's key, listed below")
    rep.add_argument("--table", metavar="T", help="one table, e.g. 4.13 (default: all)")
    rep.add_argument(
        "--workers",
        type=_positive_int,
        default=1,
        metavar="N",
        help="compute the tables side by side in N processes (default: 1, one after the other)",
    )
    rep.add_argument(
        "--fast",
        action="store_true",
        help="the quick version of each table (paper 1: its cheap rows; paper 2: direct solves)",
    )
    quiet(rep)
    rep.set_defaults(command=_reproduce)

    fig = commands.add_parser("figures", help="regenerate a paper's figures as PNG files")
    fig.add_argument("paper", metavar="PAPER", help="the paper's key (see curveflow.papers.PAPERS)")
    fig.add_argument("--figure", metavar="F", help="one figure, e.g. 5.3 (default: all)")
    fig.add_argument(
        "--out",
        metavar="DIR",
        default=os.path.join("curveflow-out", "figures"),
        help="output folder (default: %(default)s)",
    )
    quiet(fig)
    fig.set_defaults(command=_figures)

    swp = commands.add_parser(
        "sweep", help="run a base run for every combination of a sweep file's [sweep] grid (one table out)"
    )
    swp.add_argument(
        "sweep_file", metavar="SWEEP.toml", help="a run file with a [sweep] table (docs/sweeps.md)"
    )
    swp.add_argument(
        "--workers",
        type=_positive_int,
        metavar="N",
        help="threads to run on (default: the CPU count; 1: serially)",
    )
    swp.add_argument("--scheduler", metavar="ADDRESS", help="a dask.distributed scheduler to run on instead")
    swp.add_argument(
        "--out",
        metavar="DIR",
        default="curveflow-out",
        help="folder of the table SWEEP-sweep.csv (default: %(default)s)",
    )
    quiet(swp)
    swp.set_defaults(command=_sweep)

    seg = commands.add_parser(
        "segment",
        help="segment an image by an active contour (see docs/segmentation.md)",
        description="Segment IMAGE (PNG, JPEG, TIFF...; colour is converted by luminance) by "
        "evolving an initial contour until the region stops moving; writes the contours "
        "(GeoJSON and SVG, x = column, y = row), the label mask (PNG), an overlay and an "
        "animation to DIR.",
    )
    seg.add_argument("image", metavar="IMAGE")
    seg.add_argument(
        "--init",
        default="box",
        help="box (the image less 5 pixels; default), grid (small circles everywhere), seed "
        "points ROW,COL[;ROW,COL...], or a mask image (pixels above half grey are inside)",
    )
    seg.add_argument("--radius", type=float, default=5.0, help="seed circles' radius in pixels (5)")
    seg.add_argument("--model", default="chan-vese", help="chan-vese (default) or geodesic")
    seg.add_argument("--polarity", default="auto", help="auto (default), bright or dark: what the inside is")
    seg.add_argument("--objects", default="merge", help="merge (default) or apart")
    seg.add_argument("--sigma", type=float, default=1.0, help="Gaussian smoothing in pixels (1)")
    seg.add_argument("--eps", type=float, default=2.0, help="curvature weight, pixels² per unit time (2)")
    seg.add_argument("--speed", type=float, default=2.0, help="region force speed, pixels per unit time (2)")
    seg.add_argument("--edge", help="geodesic edge indicator: rational (default) or inverse-gaussian")
    seg.add_argument(
        "--contrast", type=float, help="rational edge indicator's λ, grey levels per pixel (0.05)"
    )
    seg.add_argument("--alpha", type=float, help="inverse-gaussian edge indicator's α (100)")
    seg.add_argument(
        "--balloon",
        type=float,
        help="geodesic balloon b, pixels per unit time: > 0 inflates, < 0 shrinks (0)",
    )
    seg.add_argument("--attraction", type=float, help="geodesic pull c down the edge indicator's slope (1)")
    seg.add_argument("--dt", type=float, help="time step (1)")
    seg.add_argument("--out", default="curveflow-out", help="output folder (curveflow-out)")
    quiet(seg)
    seg.set_defaults(command=_segment)

    shapes = commands.add_parser("shapes", help="list the built-in shapes and their parameters")
    shapes.set_defaults(command=_shapes)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the ``curveflow`` command on ``argv`` (default: the process arguments); returns its status."""
    args = _parser().parse_args(argv)
    try:
        status: int = args.command(args)
    except (InputError, MissingDependencyError) as err:
        print(f"curveflow: error: {err}", file=sys.stderr)
        return 2
    except BreakdownError as err:
        print(f"curveflow: numerical breakdown: {err}", file=sys.stderr)
        return 1
    except CurveflowError as err:
        print(f"curveflow: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("curveflow: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of stdout went away (`curveflow shapes | head -1`)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as err:  # any other failure of the file system, told in one line
        where = f"{err.filename}: " if err.filename else ""
        print(f"curveflow: error: {where}{err.strerror or err}", file=sys.stderr)
        return 1
    return status


if __name__ == "__main__":
    sys.exit(main())
