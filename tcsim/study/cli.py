"""``tcsim run|simulate|compare|noise|stability|report|validate|keys|view|export`` (also ``python -m tcsim.study``).

Exit codes: 0 done, 2 bad input (study file, missing or damaged results, no display, --scheduler
without the dask extra or with no scheduler answering, export without the ifc extra or to a
bad path, an IFC file that cannot be read), 130 interrupted
(the journal keeps every finished evaluation: run the same command again to continue), 143
stopped by SIGTERM (the same), 1 a worker process killed (out of memory?; the same).
Limits and the cases tried: docs/hardening.md.
"""

from __future__ import annotations

import argparse
import errno
import os
import sys
from pathlib import Path

from tcsim.study.options import option_number
from tcsim.study.progress import Reporter
from tcsim.units import kmh, ms

EXIT_BAD_INPUT = 2
EXIT_WORKER_LOST = 1  # a worker process was killed (out of memory?): the same command resumes
SOLUTION_MAGIC = b"EXUBIN\n"  # the first bytes of Exudyn's binary solution file


def _warn(warnings):
    for file, key, message in warnings:
        print(f"warning: {file}: {key}: {message}", file=sys.stderr)


def _load(path, out=None):
    from tcsim.study.schema import load_study
    study = load_study(path, output=out)
    _warn(study.warnings)
    return study


def cmd_validate(args) -> int:
    from tcsim.study.study import MultiStudy
    study = _load(args.study)
    routes = study.studies if isinstance(study, MultiStudy) else [study]
    if args.resolved:
        print("\n---\n".join(s.resolved_yaml() for s in routes), end="")
        return 0
    for s in routes:
        r = s.route_data
        print(f"{s.name}: degree {r['degree']}, R = {r['R']:g} m, H = {1000 * r['cant']:g} mm, "
              f"a_lim = {r['a_lim']:g} m/s^2, v = {r['speed_kmh']:.2f} km/h, l0 = {s.l0:.2f} m, "
              f"{s.criterion}, IDZ={s.idz}, i_lim = {s.optimizer.i_lim} -> {s.output}")
        if r["ifc"]:
            curve = r["initial_curve"]
            print(f"  route from {r['ifc']}: transition {r['transition']}"
                  + (f" of alignment {r['alignment']!r}" if r["alignment"] else "")
                  + (f", the {curve} family" if isinstance(curve, str) else ", a polynomial"))
        if s.cases:
            o = s.objective
            print(f"  {len(s.cases)} cases, {'relative ' if o.relative else ''}"
                  f"{o.aggregate}: " + ", ".join(
                      f"{c.name} {c.speed_kmh:.2f} km/h" + (f" x{c.weight:g}" if c.weight != 1 else "")
                      + ("" if c.vehicle_path == s.vehicle_path else f" vehicle {c.vehicle_path.name}")
                      + ("" if c.track_path == s.track_path else f" track {c.track_path.name}")
                      for c in s.cases))
    if isinstance(study, MultiStudy) and study.scheduler:
        print(f"{study.name}: routes on the Dask scheduler {study.scheduler}")
    print(f"{args.study}: ok")
    return 0


# progress lines and bars on standard output (tcsim.study.progress); none with -q (set by main)
_print = Reporter()
_HANDLER = None  # the handler main() gave the logger tcsim


def _logging(quiet: bool, verbose: bool):
    """tcsim's log on stderr: notices (INFO) by default, warnings only with -q, everything
    with -v."""
    import logging
    global _HANDLER, _print
    _print = Reporter()  # main() called again in one process: no task of an earlier call
    _print.quiet = quiet
    logger = logging.getLogger("tcsim")
    if _HANDLER is not None:   # main() called again in one process
        logger.removeHandler(_HANDLER)
    _HANDLER = logging.StreamHandler(sys.stderr)
    _HANDLER.setFormatter(logging.Formatter("%(name)s: %(message)s"))
    logger.addHandler(_HANDLER)
    logger.setLevel(logging.WARNING if quiet else logging.DEBUG if verbose else logging.INFO)


def cmd_run(args) -> int:
    from tcsim.study.folder import ResultFolder
    from tcsim.study.processes import stop_on_interrupt
    from tcsim.study.runner import run
    from tcsim.study.study import MultiStudy
    study = _load(args.study, args.out)
    if args.scheduler and not isinstance(study, MultiStudy) and not study.cases:
        print(f"{args.study}: --scheduler runs the routes of a multi-route study (studies: ...) "
              "or the cases of a multi-case study (cases: ...); a single route of one case asks "
              "for one simulation at a time: run it without --scheduler", file=sys.stderr)
        return EXIT_BAD_INPUT
    stop_on_interrupt()
    if isinstance(study, MultiStudy):
        scheduler = args.scheduler or study.scheduler
        if scheduler and scheduler != "local" and args.workers > 1:
            print(f"warning: --workers {args.workers} is ignored: the cluster at {scheduler} "
                  "has its own workers", file=sys.stderr)
        run(study, study.output, args.workers, scheduler, _print, args.max_evals)
        print(f"report: {ResultFolder(study.output).report_md}")
    else:
        if args.workers > 1 and len(study.cases) < 2:
            print(f"warning: --workers {args.workers} is ignored: a single route of one case "
                  "asks for one simulation at a time", file=sys.stderr)
        best = run(study, study.output, args.workers, args.scheduler, _print,
                   args.max_evals).best
        print(_result_line(best, study.output))
    return 0


def _result_line(best: dict, folder) -> str:
    """The one line a study's run prints (also with -q)."""
    from tcsim.study.folder import best_units
    if not best.get("admissible", True):
        return f"{best['name']}: {best['message']}; {folder}"
    return (f"{best['name']}: {best['criterion']} {best['QF']:.6g} "
            f"{best_units(best)['QF']} (initial {best['QF_initial']:.6g}, parabola "
            f"{best['QF_parabola']:.6g}), {best['evaluations']} simulations, "
            f"{best['stop_reason']}; {folder}")


def _single_route(args, out=None):
    """The single-route study a command names (its output folder ``out`` if given), or None
    (after saying why)."""
    from tcsim.study.study import MultiStudy
    study = _load(args.study, out)
    if isinstance(study, MultiStudy):
        print(f"{args.study}: {args.command} takes a single-route study", file=sys.stderr)
        return None
    return study


def cmd_simulate(args) -> int:
    from tcsim.study.evaluator import simulate_curve
    study = _single_route(args)
    if study is None:
        return EXIT_BAD_INPUT
    info = simulate_curve(study, args.curve, Path(args.out) if args.out else None, _print)
    print(f"{args.curve} curve: {info['status']} {info['reason']} "
          f"{study.criterion} = {info['QF']}")
    return 0


def cmd_stability(args) -> int:
    from tcsim import builtin, stability
    from tcsim.geometry import standard_curve
    from tcsim.model.parameters import load_track, load_vehicle
    from tcsim.study.folder import check_folder
    speeds = _merged(args.speed, "--speed")
    length = stability.RUN_LENGTH if args.length is None else args.length
    small = stability.SMALL_DISTURBANCE if args.small_mm is None else 1e-3 * args.small_mm
    large = stability.LARGE_DISTURBANCE if args.large_mm is None else 1e-3 * args.large_mm
    if _too_large(args, "--speed values", len(speeds), LIMITS["--speed"]):
        return EXIT_BAD_INPUT
    where = args.study or "tcsim stability"
    shortest = 2 * stability.WINDOW + 10.0
    problem = (f"--length: at least {shortest:g} m, got {length:g}" if not length >= shortest
               else "--small-mm, --large-mm: need small < large" if not small < large
               else "--speed: give at least one speed [km/h] (or a study: its speed)"
               if not (speeds or args.study) else
               "--vehicle, --track, --arc: a study names its own vehicle, track and arc; give "
               "the study or these" if args.study and (args.vehicle or args.track or args.arc)
               else None)
    if problem:
        print(f"{where}: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    check_folder(Path(args.out))  # before the analysis, not after it
    if args.study:
        study = _single_route(args)
        if study is None:
            return EXIT_BAD_INPUT
        if any(c.vehicle_path != study.vehicle_path or c.track_path != study.track_path
               for c in study.cases):
            print(f"notice: {args.study}: stability analyses the study's own vehicle "
                  f"({study.vehicle_path.name}) and track ({study.track_path.name}), not the "
                  "cases' own files (give a study of that vehicle and track for those)",
                  file=sys.stderr)
        vehicle, track = study.models()
        # the study's arc, entered through its initial transition curve
        arc = None if args.straight_only else stability.Arc(study.initial,
                                                            study.route_data["cant_pivot"])
        speeds = speeds or [kmh(study.speed)]
    else:
        files = {}
        for kind, name in (("vehicle", args.vehicle or "freight_2axle"),
                           ("track", args.track or "flexible_discrete")):
            files[kind] = builtin.resolve(name, kind, Path.cwd())
            if files[kind] is None:
                print(f"{name}: no such {kind} file and no built-in {kind} of that name "
                      f"(built-in: {', '.join(builtin.names(kind))})", file=sys.stderr)
                return EXIT_BAD_INPUT
        vehicle, track = load_vehicle(files["vehicle"]), load_track(files["track"])
        arc = None
        if args.arc and not args.straight_only:
            radius, cant_mm, l0 = args.arc
            if not (50 <= radius <= 1e5 and 1 <= l0 <= 2000  # the study keys' R and l0
                    and 0 <= 1e-3 * cant_mm < 0.5 * vehicle.contact_distance):
                print(f"{where}: --arc: need R_M in [50, 1e5], L0_M in [1, 2000] and 0 <= "
                      f"CANT_MM < half the contact distance, got {radius:g} {cant_mm:g} "
                      f"{l0:g}", file=sys.stderr)
                return EXIT_BAD_INPUT
            arc = stability.Arc(standard_curve(degree=5, R=radius, H=1e-3 * cant_mm, l0=l0))
    stability.write_results(args.out, vehicle, track, speeds, nonlinear=not args.linear_only,
                            length=length, small=small, large=large, arc=arc, progress=_print,
                            linear_step_kmh=args.linear_step or stability.LINEAR_STEP_KMH)
    return 0


def cmd_compare(args) -> int:
    from tcsim.study.compare import COLUMNS, SPEED_COLUMNS, compare, format_rows, parse_curve
    from tcsim.study.schema import check_speed
    from tcsim.study.study import MultiStudy
    specs = _merged(args.curve or ["initial"], "--curve")
    args.speed = _merged(args.speed, "--speed")
    if (_too_large(args, "--speed values", len(args.speed), LIMITS["--speed"])
            or _too_large(args, "simulations (studies x curves x speeds)", len(args.studies)
                          * len(specs) * max(len(args.speed), 1), LIMITS["simulations"])):
        return EXIT_BAD_INPUT
    if args.out and (Path(args.out).is_dir() or Path(args.out).name in ("", ".", "..")):
        print(f"{args.out}: --out names a folder; name the CSV file to write (e.g. "
              f"{Path(args.out) / 'compare.csv'})", file=sys.stderr)
        return EXIT_BAD_INPUT
    studies = [_load(path) for path in args.studies]
    for path, study in zip(args.studies, studies):  # every mistake before the first simulation
        if isinstance(study, MultiStudy):
            print(f"{path}: compare takes single-route studies", file=sys.stderr)
            return EXIT_BAD_INPUT
        nyquist = 0.5 / study.simulation.sampling_period
        if not args.lowpass_hz < nyquist:
            print(f"{path}: --lowpass-hz {args.lowpass_hz:g} is not below the time series' "
                  f"Nyquist frequency {nyquist:g} Hz", file=sys.stderr)
            return EXIT_BAD_INPUT
        for spec in specs:
            try:
                parse_curve(spec, study)
            except ValueError as exc:
                print(f"{path}: {exc}", file=sys.stderr)
                return EXIT_BAD_INPUT
        problems = []  # the study's vehicle runs at each --speed
        for v in args.speed:
            check_speed(study.models()[0], study.vehicle_path, ms(v), path, f"--speed {v:g}",
                        problems)
        if problems:
            print(f"{path}: {problems[0][1]}: {problems[0][2]}", file=sys.stderr)
            return EXIT_BAD_INPUT
    rows = compare(studies, specs, args.lowpass_hz, args.out, _print, args.speed, args.workers,
                   args.keep_runs)
    print(format_rows(rows, SPEED_COLUMNS if args.speed else COLUMNS))
    if args.out:
        print(f"table: {args.out}")
    return 0


def cmd_noise(args) -> int:
    from tcsim import geometry
    from tcsim.study.compare import parse_curve
    from tcsim.study.noise import direction, estimate
    if _too_large(args, "--points (2 N + 1 evaluations)", args.points, LIMITS["--points"]):
        return EXIT_BAD_INPUT
    if args.points * args.step > LIMITS["noise span"]:
        print(f"{args.study}: --points {args.points} x --step {args.step:g} = "
              f"{args.points * args.step:g} reaches beyond {LIMITS['noise span']:g} (coefficient "
              "units) from the curve: the noise is measured near it; use a smaller --step",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    study = _single_route(args, args.out)
    if study is None:
        return EXIT_BAD_INPUT
    from tcsim.study.folder import ResultFolder, check_folder
    check_folder(Path(study.output))
    check_folder(ResultFolder(study.output).noise)
    try:  # every mistake before the first simulation
        _, curve = parse_curve(args.curve, study)
        direction(study, geometry.free_parameters(curve, study.idz), args.direction)
    except ValueError as exc:
        print(f"{args.study}: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    r = estimate(study, args.curve, args.direction, args.step, args.points, args.workers, _print)
    if r["noise"] is None:
        print(f"{study.name}: {r['message']}; {r['folder']}")
        return 0
    print(f"{study.name}: {study.criterion} near the {r['curve']} curve along {r['direction']} "
          f"(steps of {r['step']:g}, {r['ok']}/{r['points']} runs ok): value {r['value']:.6g}, "
          f"slope {r['slope']:.4g} per unit step, noise {r['noise']:.3g} "
          f"({100 * r['noise_relative']:.3g} %), smallest resolvable step "
          f"{r['resolvable_step']:.3g}; {r['folder']}")
    return 0


def cmd_export(args) -> int:
    """A study's or a result folder's curve on its route, as an IFC 4.3 alignment."""
    from tcsim.ifc import IfcError, require_ifcopenshell, writer
    from tcsim.model.parameters import load_vehicle
    from tcsim.study.compare import parse_curve
    from tcsim.study.folder import ResultFolder
    from tcsim.study.study import MultiStudy
    require_ifcopenshell()
    target = Path(args.ifc)
    if target.suffix.lower() != ".ifc" or target.is_dir():
        raise IfcError(f"--ifc {args.ifc}: expected a file name ending in .ifc")
    if not target.parent.is_dir():
        raise IfcError(f"--ifc {args.ifc}: no folder {str(target.parent)!r} to write it in")
    source = Path(args.source)
    if source.is_dir():
        resolved = ResultFolder(source).resolved
        if not resolved.is_file():
            raise IfcError(f"{source}: not a result folder (no {resolved.name}): give a result "
                           "folder or a study file")
        study = _load(resolved, source)
    else:
        study = _load(args.source)
    if isinstance(study, MultiStudy):
        raise IfcError(f"{args.source}: a multi-route study: export one route's result folder")
    try:
        label, curve = parse_curve(args.curve, study)
    except ValueError as exc:
        raise IfcError(str(exc)) from None
    s0 = load_vehicle(study.vehicle_path).contact_distance
    name = args.name or f"{study.name} {label}"
    if hasattr(curve, "family"):  # a family of practice: its IFC type carries it
        kind, formula = f"{curve.family} ({curve.ifc_type})", curve.ifc_type
    else:
        kind, formula = f"degree-{curve.degree}", curve.formula()
    writer.write(study.route(curve, s0), target, name, f"tcsim {label} curve: {formula}")
    print(f"{target}: alignment {name!r}: straight, {kind} transition "
          f"(l0 = {curve.l0:g} m), arc R = {curve.R:g} m, cant {1000 * curve.H:g} mm")
    return 0


def cmd_report(args) -> int:
    from tcsim.study.report import report_folder
    for path in report_folder(args.folder, html=args.html):
        print(path)
    return 0


def cmd_keys(args) -> int:
    from tcsim.study.schema import reference
    print(reference((args.kind,) if args.kind else ("study", "vehicle", "track")), end="")
    return 0


def _has_display() -> bool:
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def cmd_view(args) -> int:
    path = Path(args.file)
    if not path.is_file():
        print(f"{path}: no such solution file", file=sys.stderr)
        return EXIT_BAD_INPUT
    with open(path, "rb") as fh:
        head = fh.read(len(SOLUTION_MAGIC))
    if head != SOLUTION_MAGIC:
        print(f"{path}: not an Exudyn solution file (they begin with {SOLUTION_MAGIC!r}; a run "
              "folder's is solution.sol)", file=sys.stderr)
        return EXIT_BAD_INPUT
    if not _has_display():
        print(f"{path}: no display (DISPLAY is not set), so Exudyn's SolutionViewer cannot open "
              "a window; run it on a desktop or with X forwarding (ssh -X)", file=sys.stderr)
        return EXIT_BAD_INPUT
    from tcsim.study.viewer import view
    view(path)
    return 0


# requests above these sizes need --force (each a run of simulations)
LIMITS = {"--points": 25, "--speed": 50, "simulations": 200,
          "noise span": 1.0}  # the farthest noise point from the curve (coefficient units)


def _merged(values, option: str, key=lambda v: v) -> list:
    """The values of a repeated option without repeats (a notice names each one dropped)."""
    out, seen = [], set()
    for v in values or []:
        if key(v) in seen:
            print(f"notice: {option} {v:g} is given twice: run once" if isinstance(v, float)
                  else f"notice: {option} {v} is given twice: run once", file=sys.stderr)
            continue
        seen.add(key(v))
        out.append(v)
    return out


def _too_large(args, what: str, size: int, limit: int) -> bool:
    """True (after saying why) when a request of ``size`` is above ``limit`` without --force."""
    if size <= limit or args.force:
        return False
    print(f"{args.study if hasattr(args, 'study') else args.studies[0]}: {what}: {size} is "
          f"above the limit of {limit}; ask for it with --force", file=sys.stderr)
    return True


def _path(text: str) -> str:
    """argparse type: a path that is not empty (an unset shell variable would name the working
    directory)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a path, got an empty one (an unset variable?)")
    return text


def _scheduler(text: str) -> str:
    from tcsim.study.cluster import scheduler_address
    try:
        return scheduler_address(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def parser() -> argparse.ArgumentParser:
    import tcsim
    from tcsim.study.folder import NAMED_CURVES
    p = argparse.ArgumentParser(
        prog="tcsim",
        description="Optimize railway transition curves with a vehicle-track simulation. A "
                    "STUDY is a study file or a built-in study's name (smoke, route01, table2, "
                    "...); the same as python -m tcsim.study.")
    p.add_argument("--version", action="version", version=f"tcsim {tcsim.__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="run a study (optimization; reuses its journal)",
                         description="Run a study: reference runs of the initial curve and the "
                         "parabola, the moving-penalty Powell optimization, best.json, figures; "
                         "a multi-route study also writes report.md and report.csv. Rerunning "
                         "continues from the journal (evaluations.jsonl).")
    run.add_argument("study", help="study file (YAML) or built-in study name")
    run.add_argument("--out", type=_path, help="output folder (default: the study's output, output/<name>)")
    run.add_argument("--max-evals", type=option_number("--max-evals"), metavar="N", help="i_lim: at most N simulations")
    run.add_argument("--workers", type=option_number("--workers"), default=1, metavar="N",
                     help="run the routes of a multi-route study, or the cases of a "
                     "multi-case study's evaluation, in N processes (with --scheduler local: a "
                     "LocalCluster of N workers)")
    run.add_argument("--scheduler", type=_scheduler, metavar="ADDRESS",
                     help="run a multi-route or multi-case study's simulations on the Dask "
                     "cluster at "
                     "tcp://HOST:PORT, or on a LocalCluster with 'local' (default: the study's "
                     "scheduler setting); needs the extra: pip install -e \".[dask]\"")
    run.set_defaults(func=cmd_run)

    simulate = sub.add_parser("simulate", help="one simulation of a study's curve",
                              description="Simulate the initial, best (from best.json) or "
                              "parabola curve of a study, or a family of practice at its own "
                              "length (docs/families.md); writes timeseries.csv, summary.json, "
                              "run.json and the Exudyn solution file.")
    simulate.add_argument("study", help="study file (YAML) or built-in study name")
    simulate.add_argument("--curve", choices=NAMED_CURVES, default="initial")
    simulate.add_argument("--out", type=_path, help="output folder (default <output>/simulate_<curve>)")
    simulate.set_defaults(func=cmd_simulate)

    comp = sub.add_parser("compare", help="curves under several set-ups, every jerk measure",
                          description="Simulate each curve under each study's set-up (vehicle, "
                          "track, route) and read each run with the felt, plan and relative "
                          "jerk: QF1, QF2, QF1 low-passed, the TC's share of QF1 and the "
                          "trailing wheelset's hunting amplitude in the arc. Nothing is "
                          "written but the --out table, and the runs with --keep-runs.")
    comp.add_argument("studies", nargs="+", help="single-route study files (YAML)")
    comp.add_argument("--curve", action="append", metavar="CURVE",
                      help="initial, parabola, best, a family of practice (clothoid, cosine, "
                      "sine, helmert, bloss, viennese: at its own length; docs/families.md) or "
                      "coefficients 'A5=...;A4=...;A3=...' at the study's l0 (repeatable; "
                      "default initial)")
    comp.add_argument("--lowpass-hz", type=option_number("--lowpass-hz"), default=10.0, metavar="HZ",
                      help="cut-off of the low-passed QF1 column (default 10 Hz)")
    comp.add_argument("--speed", type=option_number("--speed"), action="append", metavar="KMH",
                      help="run each curve at this speed [km/h] (repeatable; the TC keeps the "
                      "study's length): one row per curve and speed with the study's criterion "
                      "and QF1, QF2, the comfort-filtered QF1/QF2, P_CT standing and seated")
    comp.add_argument("--workers", type=option_number("--workers"), default=1, metavar="N",
                      help="with --speed: N processes side by side")
    comp.add_argument("--out", type=_path, help="also write the table as CSV here")
    comp.add_argument("--keep-runs", type=_path, metavar="DIR",
                      help="keep each run (time series, summary, solution file) in "
                      "DIR/<study>/<curve>/ and reuse what is there; default: runs stay in memory")
    comp.add_argument("--force", action="store_true", help="run a request above the limits "
                      f"({LIMITS['--speed']} speeds, {LIMITS['simulations']} simulations)")
    comp.set_defaults(func=cmd_compare)

    noise = sub.add_parser("noise", help="noise of a study's criterion near a curve",
                           description="Evaluate the study's criterion (over its cases) at "
                           "2N+1 points along a direction of the free coefficients and fit a "
                           "parabola: the residuals' spread is the noise, beside the slope; "
                           "writes <output>/noise/noise.json and noise.csv.")
    noise.add_argument("study", help="single-route study file (YAML) or built-in study name")
    noise.add_argument("--curve", default="initial", metavar="CURVE",
                       help="initial (default), parabola, best or 'A5=...;A4=...;A3=...'")
    noise.add_argument("--direction", default="parabola", metavar="DIR",
                       help="parabola (towards it, default) or a free coefficient (A5, A4, ...)")
    noise.add_argument("--step", type=option_number("--step"), default=1e-3, metavar="H",
                       help="step along the unit direction (coefficient units, default 1e-3)")
    noise.add_argument("--points", type=option_number("--points"), default=4, metavar="N",
                       help="N steps each way (default 4: 9 evaluations)")
    noise.add_argument("--workers", type=option_number("--workers"), default=1, metavar="N",
                       help="run the cases of each evaluation in N processes")
    noise.add_argument("--out", type=_path, help="the study's output folder (best.json is read there, "
                       "noise/ written there; default: the study's output)")
    noise.add_argument("--force", action="store_true",
                       help=f"run more than {LIMITS['--points']} points each way")
    noise.set_defaults(func=cmd_noise)

    stab = sub.add_parser("stability", help="critical speeds of a vehicle on its track",
                          description="Linear (eigenvalues about the steady centred motion on "
                          "straight track: hunting frequency, damping ratio, linear critical "
                          "speed) and nonlinear (sustained motion after a small and a large "
                          "disturbance, nonlinear critical speed, on straight track and in an "
                          "arc entered through a transition curve) stability of a study's "
                          "vehicle and track (its arc: the study's, through its initial "
                          "curve), or of --vehicle and --track (an arc: --arc): "
                          "stability.csv, stability.json, bifurcation.png and root_locus.png "
                          "in --out (python -m tcsim.stability is the same).")
    stab.add_argument("study", nargs="?", help="single-route study file (YAML) or built-in "
                      "study name (none: --vehicle, --track, --speed)")
    stab.add_argument("--speed", type=option_number("stability --speed"), action="append", metavar="KMH",
                      help="speed [km/h], repeatable (default: the study's speed)")
    stab.add_argument("--out", type=_path, required=True, help="output folder")
    stab.add_argument("--vehicle", help="without a study: vehicle file or built-in name "
                      "(default freight_2axle)")
    stab.add_argument("--track", help="without a study: track file or built-in name (default "
                      "flexible_discrete)")
    stab.add_argument("--arc", type=float, nargs=3, metavar=("R_M", "CANT_MM", "L0_M"),
                      help="without a study: also run in a circular arc of radius R_M and cant "
                      "CANT_MM, entered through a Bloss transition curve of length L0_M")
    stab.add_argument("--length", type=option_number("--length"),
                      help="run per disturbance on the straight and in the arc [m] (default: "
                      "tcsim.stability.RUN_LENGTH, 200 m)")
    stab.add_argument("--small-mm", type=option_number("--small-mm"),
                      help="small disturbance [mm] (default: SMALL_DISTURBANCE, 0.2 mm)")
    stab.add_argument("--large-mm", type=option_number("--large-mm"),
                      help="large disturbance [mm] (default: LARGE_DISTURBANCE, 5 mm)")
    stab.add_argument("--linear-step", type=option_number("--linear-step"),
                      help="speed step of the linear analysis [km/h] (default: "
                      "LINEAR_STEP_KMH, 2.5 km/h)")
    stab.add_argument("--linear-only", action="store_true", help="no nonlinear runs")
    stab.add_argument("--straight-only", action="store_true",
                      help="nonlinear runs on the straight only, not in the arc")
    stab.add_argument("--force", action="store_true",
                      help=f"run more than {LIMITS['--speed']} speeds")
    stab.set_defaults(func=cmd_stability)

    report = sub.add_parser("report", help="figures and tables again from saved results",
                            description="Redraw the figures of a study folder, or of every "
                            "route folder in a multi-route folder, and rewrite report.md/.csv.")
    report.add_argument("folder", help="study output folder")
    report.add_argument("--html", action="store_true",
                        help="also write report.html: one self-contained page per study "
                        "(figures, tables, the resolved study, the search history)")
    report.set_defaults(func=cmd_report)

    validate = sub.add_parser("validate", help="check a study file",
                              description="Load and check a study file; print what it resolves "
                              "to. Exit code 2 with a FILE: KEY: REASON line for every problem.")
    validate.add_argument("study", help="study file (YAML) or built-in study name")
    validate.add_argument("--resolved", action="store_true",
                          help="print the resolved study (every default filled, SI units, the "
                          "files found; a multi-route study: each route's) as YAML")
    validate.set_defaults(func=cmd_validate)

    keys = sub.add_parser("keys", help="every key of study, vehicle and track files",
                          description="Print the keys of study, vehicle and track files: type, "
                          "default, unit, plausible range and meaning (Markdown; the same as "
                          "docs/keys.md).")
    keys.add_argument("kind", nargs="?", choices=("study", "vehicle", "track"),
                      help="only this kind of file's keys")
    keys.set_defaults(func=cmd_keys)

    export = sub.add_parser("export", help="a curve on its route as an IFC 4.3 alignment",
                            description="Write the route (straight, transition, circular arc) "
                            "with the chosen curve as an IFC 4.3 (IFC4X3_ADD2) alignment: "
                            "horizontal, vertical and cant layouts and their geometry "
                            "(docs/export.md). Needs the extra: pip install -e \".[ifc]\"")
    export.add_argument("source", metavar="RESULT|STUDY",
                        help="a result folder (with resolved.yaml) or a study file")
    export.add_argument("--curve", default="best", metavar="CURVE",
                        help="best (default), initial, parabola or coefficients "
                        "'[NAME:]A5=...;A4=...' at the study's l0")
    export.add_argument("--ifc", required=True, metavar="FILE.ifc", help="the file to write")
    export.add_argument("--name", help="the alignment's name (default: study and curve)")
    export.set_defaults(func=cmd_export)

    view = sub.add_parser("view", help="open Exudyn's SolutionViewer on a solution file",
                          description="Rebuild the model of a run (from the run folder's "
                          "run.json; the vehicle and track files are the result folder's "
                          "models/) and open Exudyn's SolutionViewer on its solution file. "
                          "Needs a display.")
    view.add_argument("file", help="Exudyn solution file in a run folder (runs/<label>/...)")
    view.set_defaults(func=cmd_view)
    for command in sub.choices.values():   # every command, those added above included
        loudness = command.add_mutually_exclusive_group()
        loudness.add_argument("-q", "--quiet", action="store_true",
                              help="print only the result (and warnings and errors)")
        loudness.add_argument("-v", "--verbose", action="store_true",
                              help="also print tcsim's log (each simulation, the solver's set-up)")
    return p


_WHAT_TO_DO = {
    errno.ENOSPC: "the disk is full: free space (or write elsewhere with --out), then run the "
                  "same command again",
    errno.EDQUOT: "the disk quota is spent: free space (or write elsewhere with --out), then run "
                  "the same command again",
    errno.EACCES: "not writable: choose a writable output folder (--out)",
    errno.EPERM: "not writable: choose a writable output folder (--out)",
    errno.EROFS: "a read-only file system: choose a writable output folder (--out)",
    errno.ENOTDIR: "a file stands where a folder is needed: choose another output folder (--out)",
    errno.EEXIST: "a file stands where a folder is needed: choose another output folder (--out)",
}


def _os_error(exc: OSError) -> str:
    """One line: the path, what went wrong and what to do."""
    if exc.filename is None or exc.strerror is None:
        return str(exc)
    todo = _WHAT_TO_DO.get(exc.errno, "check the path")
    return f"{exc.filename}: {exc.strerror}; {todo}"


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    _logging(args.quiet, args.verbose)
    try:
        os.getcwd()
    except FileNotFoundError:
        if args.command != "keys":
            print("error: the working directory no longer exists (deleted, or moved away): cd "
                  "into a folder that exists and run the command again", file=sys.stderr)
            return EXIT_BAD_INPUT
    import matplotlib
    matplotlib.use("Agg")  # the command line draws into files only, never a window

    from concurrent.futures.process import BrokenProcessPool

    from tcsim.atomic import ResultFileError
    from tcsim.config import ConfigError  # StudyError too
    from tcsim.ifc import IfcError
    from tcsim.study.cluster import ClusterError
    from tcsim.study.journal import JournalError
    from tcsim.study.lock import FolderLocked
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"error: {exc}".replace("\n", "\nerror: "), file=sys.stderr)
        return EXIT_BAD_INPUT
    except (JournalError, ResultFileError, FolderLocked, ClusterError, IfcError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # a missing result file, a full disk, a folder not writable ...
        print(f"error: {_os_error(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenProcessPool:
        print("error: a worker process ended abruptly (killed, or out of memory?); finished "
              "evaluations are in the journal: run the same command again to continue",
              file=sys.stderr)
        return EXIT_WORKER_LOST
    except KeyboardInterrupt as exc:
        print("interrupted: finished evaluations are in the journal; run the same command "
              "again to continue", file=sys.stderr)
        from tcsim.study.processes import exit_code
        return exit_code(exc)
