"""Run a study: reference runs, the moving-penalty Powell optimization, best.json and figures.

Output folder of a study (``study.output``)::

    resolved.yaml        the study with every default filled
    evaluations.jsonl    the journal (one line per evaluation)
    best.json            optimum, QF of the initial curve and of the parabola, versions
    runs/initial/, runs/parabola/, runs/best/
                         timeseries.csv, summary.json, run.json (curve and QF stretch) and the
                         Exudyn solution file of each reference run
    figures/*.png        see tcsim.study.plots

Reference runs and the journal are reused: rerunning a finished study simulates nothing.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import shutil
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from tcsim import geometry
from tcsim.objectives import quality_function
from tcsim.optimize import geometry_violations, minimize_with_penalty
from tcsim.study.journal import Journal, dumps
from tcsim.study.schema import MultiStudy, Study, StudyError

RUNS = ("initial", "parabola", "best")
_stop = {"requested": False}
_figures_lock = threading.Lock()  # pyplot's state is global: routes in threads draw in turn


def stop_on_interrupt():
    """Make Ctrl-C (SIGINT) stop a study after the simulation under way: Exudyn's solver does
    not pass the interrupt on, so it is noted here and acted on between simulations. A second
    Ctrl-C ends the process at once."""
    def handler(signum, frame):
        _stop["requested"] = True
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        print("interrupt: stopping after the current simulation (Ctrl-C again to kill)",
              file=sys.stderr, flush=True)
    signal.signal(signal.SIGINT, handler)


def _check_stop():
    if _stop["requested"]:
        raise KeyboardInterrupt()
SOLUTION_SETTING = "write_solution"  # SimulationSettings field asking for the Exudyn solution file


# -- the simulation layer (imported late: validation and tests work without Exudyn) -----------

def load_models(study: Study):
    """(vehicle, track) parameter objects of a study."""
    from tcsim.model.parameters import load_track, load_vehicle
    return load_vehicle(study.vehicle_path), load_track(study.track_path)


def simulate(route, vehicle, track, speed, settings=None, out_dir=None):
    """tcsim.simulate.simulate (a seam for tests)."""
    from tcsim.simulate import simulate as _simulate
    return _simulate(route, vehicle, track, speed, settings=settings, out_dir=out_dir)


def _settings(study: Study, solution: bool) -> dict:
    settings = dict(study.data["simulation"])
    if solution:
        settings[SOLUTION_SETTING] = True
    return settings


def versions() -> dict:
    import numpy
    import scipy

    import tcsim
    out = {"tcsim": tcsim.__version__, "numpy": numpy.__version__, "scipy": scipy.__version__,
           "python": platform.python_version()}
    try:
        import exudyn
        out["exudyn"] = exudyn.__version__
    except ImportError:
        out["exudyn"] = None
    return out


def read_timeseries(path) -> dict:
    """Columns of a timeseries.csv as float arrays."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    names, values = rows[0], np.array(rows[1:], dtype=float).reshape(-1, len(rows[0]))
    return {name: values[:, k] for k, name in enumerate(names)}


def coefficients_json(curve) -> dict:
    return {str(j): float(a) for j, a in curve.coefficients.items()}


def curve_of(run: dict) -> geometry.TransitionCurve:
    """The TransitionCurve stored in a run.json or best.json."""
    return geometry.TransitionCurve(run["degree"], run["R"], run["H"], run["l0"],
                                    {int(j): a for j, a in run["coefficients"].items()})


class StudyRun:
    """One single-route study being run; ``simulator`` has the signature of :func:`simulate`
    (default: it), e.g. tcsim.study.cluster.RemoteSimulation to simulate on a Dask cluster."""

    def __init__(self, study: Study, progress=None, simulator=None):
        self.study = study
        self.simulator = simulator or simulate
        self.out = Path(study.output)
        self.progress = progress or (lambda line: None)
        self.vehicle, self.track = load_models(study)
        self.s0 = float(getattr(self.vehicle, "contact_distance", 1.5))
        self.fingerprint = study.fingerprint()
        r = study.route_data
        self.geometry_args = (r["degree"], r["R"], r["cant"], study.l0, study.idz)
        self.conditions = study.conditions()
        self.x0 = geometry.free_parameters(study.initial, study.idz)
        self.started = time.perf_counter()

    # -- pieces -------------------------------------------------------------------------
    def curve(self, x):
        return geometry.curve_from_parameters(x, *self.geometry_args)

    def first_direction(self, towards):
        """Powell's first direction: to the parabola y = l^3 / (6 R l0) written as a curve of
        the study's degree (IDZ=1: all its free parameters are 0); None otherwise."""
        if towards != "parabola" or self.study.idz != 1:
            return None
        c = self.study.initial
        parabola = geometry.TransitionCurve(c.degree, c.R, c.H, c.l0, {3: 1.0 / 6.0})
        d = geometry.free_parameters(parabola, 1) - self.x0
        return d if np.linalg.norm(d) > 0 else None

    def quality(self, result, route) -> tuple:
        """(QF or None, status, reason) of a SimulationResult."""
        status, reason = result.status, result.reason
        derailment_counts = self.study.data["conditions"]["derailment"]
        if status == "ok" or (status == "derailed" and not derailment_counts):
            try:
                qf = quality_function(result.timeseries, route, self.study.criterion,
                                      self.study.objective_settings())
                return qf, "ok", reason if status == "ok" else f"derailed, counted: {reason}"
            except ValueError as exc:
                return None, "failed", f"quality function: {exc}"
        return None, status, reason

    def reference_run(self, label: str, curve, folder=None, reuse: bool = True) -> dict:
        """Simulate a curve, with its Exudyn solution file, into ``folder`` (default
        runs/<label>/), or reuse what that folder holds for the same curve and study; returns
        the run.json content."""
        folder = Path(folder) if folder is not None else self.out / "runs" / label
        info_path = folder / "run.json"
        coefficients = coefficients_json(curve)
        if reuse and info_path.exists():
            info = json.loads(info_path.read_text())
            if (info.get("study") == self.fingerprint and info.get("coefficients") == coefficients
                    and info.get("l0") == curve.l0):
                return info
        route = self.study.route(curve, self.s0)
        _check_stop()
        start = time.perf_counter()
        try:
            result = self.simulator(route, self.vehicle, self.track, self.study.speed,
                                    settings=_settings(self.study, True), out_dir=folder)
        except ValueError as exc:  # the model refuses the set-up (e.g. a route too short)
            raise StudyError([(str(self.study.path), "route / simulation",
                               f"the simulation refuses the {label} curve's run: {exc}")]) from None
        wall = time.perf_counter() - start
        qf, status, reason = self.quality(result, route)
        info = {"label": label, "degree": curve.degree, "R": curve.R, "H": curve.H, "l0": curve.l0,
                "coefficients": coefficients, "QF": qf, "status": status, "reason": reason,
                "criterion": self.study.criterion, "objective": self.study.objective_settings().to_dict(),
                "qf_stretch": list(route.qf_stretch), "speed": self.study.speed,
                "route": self.route_arguments(), "vehicle": str(self.study.vehicle_path),
                "track": str(self.study.track_path),
                "wall_time": wall, "study": self.fingerprint}
        folder.mkdir(parents=True, exist_ok=True)
        info_path.write_text(dumps(info) + "\n")
        self.progress(f"[{self.study.name}] {label} curve: {status}, "
                      f"{self.study.criterion} = {_fmt(qf)}, {wall:.1f} s")
        return info

    def route_arguments(self) -> dict:
        """Keyword arguments of geometry.Route besides the curve."""
        r = self.study.route_data
        args = {k: r[k] for k in ("straight_length", "arc_length", "run_out", "reverse",
                                  "cant_pivot")}
        return dict(args, s0=self.s0)

    def evaluate(self, x) -> dict:
        """One simulation of the optimization (the initial point reuses runs/initial)."""
        if np.array_equal(np.asarray(x, dtype=float), self.x0):
            info = self.initial
            return {"QF": info["QF"], "status": info["status"], "reason": info["reason"],
                    "wall_time": info["wall_time"], "reused": "runs/initial"}
        curve = self.curve(x)
        route = self.study.route(curve, self.s0)
        _check_stop()
        result = self.simulator(route, self.vehicle, self.track, self.study.speed,
                                settings=_settings(self.study, False), out_dir=None)
        qf, status, reason = self.quality(result, route)
        return {"QF": qf, "status": status, "reason": reason}

    def constraints(self, x) -> dict:
        return geometry_violations(self.curve(x), self.conditions)

    def describe(self, x) -> dict:
        return {"coefficients": coefficients_json(self.curve(x))}

    def report_progress(self, rec, state):
        if state["source"] == "repeat":
            return
        i_lim, best = state["i_lim"], state["best"]
        if rec.get("simulated"):
            self.wall_times.append(rec["wall_time"])
        done = len(self.wall_times)
        walls = self.wall_times
        left = np.mean(walls) * max(i_lim - done, 0) if walls else float("nan")
        tag = " (journal)" if state["source"] == "journal" else ""
        self.progress(
            f"[{self.study.name}] eval {rec['i']:4d}  sim {done:3d}/{i_lim}  "
            f"{self.study.criterion} {_fmt(rec['QF'])}  penalty {rec['penalty']:.4g}  "
            f"best {_fmt(best['QF'] if best else None)}  left ~{_duration(left)}  "
            f"{rec['status']}{tag}" + (f": {rec['reason']}" if rec["reason"] else "")
        )

    # -- the whole study ------------------------------------------------------------------
    def run(self, max_evals: int | None = None) -> dict:
        study = self.study
        self.out.mkdir(parents=True, exist_ok=True)
        data = study.data
        if max_evals is not None:
            data["optimizer"]["i_lim"] = int(max_evals)
        (self.out / "resolved.yaml").write_text(study.resolved_yaml())
        self.initial = self.reference_run("initial", study.initial)
        parabola = self.reference_run("parabola", study.parabola())
        journal = Journal(self.out, self.fingerprint)
        self.wall_times = []
        opt = data["optimizer"]
        result = minimize_with_penalty(
            self.evaluate, self.x0, constraints=self.constraints, describe=self.describe,
            settings=study.penalty_settings(), i_lim=opt["i_lim"], powell=opt["powell"],
            journal=journal, progress=self.report_progress,
            first_direction=self.first_direction(opt["first_direction"]),
        )
        best_curve = self.curve(result.x)
        if np.array_equal(result.x, self.x0):  # the start was best: its run is the best run
            folder = self.out / "runs" / "best"
            shutil.copytree(self.out / "runs" / "initial", folder, dirs_exist_ok=True)
            info = json.loads((folder / "run.json").read_text())
            (folder / "run.json").write_text(dumps(dict(info, label="best")) + "\n")
        best_run = self.reference_run("best", best_curve)
        best = {
            "name": study.name, "criterion": study.criterion, "degree": best_curve.degree,
            "R": best_curve.R, "H": best_curve.H, "l0": best_curve.l0,
            "speed_kmh": study.speed * 3.6, "a_lim": study.route_data["a_lim"],
            "idz": study.idz, "coefficients": coefficients_json(best_curve),
            "formula": best_curve.formula(), "QF": result.value,
            "QF_best_run": best_run["QF"], "QF_initial": self.initial["QF"],
            "QF_parabola": parabola["QF"], "parabola_l0": parabola["l0"],
            "ratio_initial": _ratio(result.value, self.initial["QF"]),
            "ratio_parabola": _ratio(result.value, parabola["QF"]),
            "evaluations": result.n_simulations, "new_evaluations": result.n_new_simulations,
            "journal_records": len(journal.records()), "best_evaluation": result.record["i"],
            "stop_reason": result.stop_reason, "outer_iterations": result.outer_iterations,
            "objective": study.objective_settings().to_dict(),
            "conditions": self.conditions.to_dict(), "initial_curve": coefficients_json(study.initial),
            "wall_time": time.perf_counter() - self.started, "versions": versions(),
        }
        (self.out / "best.json").write_text(json.dumps(best, indent=2) + "\n")
        from tcsim.study.plots import study_figures
        with _figures_lock:
            study_figures(self.out)
        self.progress(f"[{study.name}] done: {study.criterion} {_fmt(result.value)} "
                      f"(initial {_fmt(self.initial['QF'])}, parabola {_fmt(parabola['QF'])}), "
                      f"{result.n_simulations} simulations ({result.n_new_simulations} new), "
                      f"{result.stop_reason}; {self.out}")
        return best


def _ratio(a, b):
    return a / b if a is not None and b not in (None, 0) else None


def _fmt(value) -> str:
    return "   -      " if value is None else f"{value:.5g}"


def _duration(seconds) -> str:
    if not np.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


def _print(line: str):
    print(line, flush=True)


def run_study(study: Study, max_evals=None, progress=_print, simulator=None) -> dict:
    """Run one single-route study; returns the content of best.json."""
    return StudyRun(study, progress, simulator).run(max_evals)


def _worker(study, max_evals):
    os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
    stop_on_interrupt()
    return run_study(study, max_evals)


def run_multi(multi: MultiStudy, max_evals=None, workers: int = 1, progress=_print,
              scheduler: str | None = None) -> list:
    """Run every route of a multi-route study (in ``workers`` processes, or on the Dask
    cluster at ``scheduler``, default the study's own setting: see tcsim.study.cluster);
    writes report.md and report.csv; returns the best.json contents in the study's order."""
    results = {}
    scheduler = scheduler or multi.scheduler
    if scheduler:
        from tcsim.study.cluster import run_routes
        results = run_routes(multi, scheduler, max_evals, workers, progress)
    elif workers <= 1:
        for study in multi.studies:
            results[study.name] = run_study(study, max_evals, progress)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(_worker, study, max_evals): study.name for study in multi.studies}
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                progress(f"[{multi.name}] {len(results)}/{len(multi.studies)} routes done")
    from tcsim.study.report import write_report
    write_report(multi.output, [results[s.name] for s in multi.studies])
    return [results[s.name] for s in multi.studies]


NAMED_CURVES = ("initial", "best", "parabola")


def named_curve(study: Study, which: str) -> geometry.TransitionCurve:
    """A study's initial curve, its optimum (from best.json) or its parabola; raises
    FileNotFoundError when there is no best.json yet."""
    if which == "initial":
        return study.initial
    if which == "parabola":
        return study.parabola()
    if which == "best":
        best_path = Path(study.output) / "best.json"
        if not best_path.exists():
            raise FileNotFoundError(f"{best_path}: no best.json yet; run the study first")
        return curve_of(json.loads(best_path.read_text()))
    raise ValueError(f"curve must be one of {', '.join(NAMED_CURVES)}, got {which!r}")


def simulate_curve(study: Study, which: str, out: Path | None = None) -> dict:
    """One simulation of the initial, best or parabola curve into ``out`` (default
    <output>/simulate_<which>); returns its run.json content."""
    curve = named_curve(study, which)
    folder = Path(out) if out else Path(study.output) / f"simulate_{which}"
    return StudyRun(study, _print).reference_run(which, curve, folder=folder, reuse=False)
