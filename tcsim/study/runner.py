"""The optimization of a study: reference runs, the moving-penalty Powell search, the
optimum's run, best.json and the figures; :func:`run`, the one entry point (tcsim.run) of
single- and multi-route studies, which also runs the band check of a multi-case study.

It simulates through tcsim.study.evaluator.Evaluator and writes through
tcsim.study.folder.ResultFolder (the layout of a result folder is described there). Reference
runs and the journal are reused: rerunning a finished study simulates nothing. Progress lines
and counted tasks (the optimization's simulations: a bar on a terminal) go through
tcsim.study.progress.
"""

from __future__ import annotations

import time
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tcsim import geometry, jit
from tcsim.config import ArgumentError
from tcsim.optimize import I_LIM_KEY, geometry_violations, key_of, minimize_with_penalty
from tcsim.study import cluster, evaluator, fleet, page, plots, report
from tcsim.study.band import band_check
from tcsim.study.errors import callable_argument, count_argument, path_argument
from tcsim.study.evaluator import Evaluator
from tcsim.study.folder import RUNS, ResultFolder, best_record, best_units, coefficients_json
from tcsim.study.journal import CASES, Journal
from tcsim.study.lock import folder_lock
from tcsim.study.processes import close_pool, worker_pool
from tcsim.study.progress import fmt, reporter, short


@dataclass
class StudyResult:
    """The outcome of one optimization (Study.run).

    QF, QF_initial, QF_parabola: the criterion of the optimum, of the initial curve and of the
    3rd-degree parabola [m/s^3 for QF1 and QF2, m/s^2 for ACC]; coefficients: {"A5": A_5, ...}
    of the optimum (the keys of best.json and the journal; curve.coefficients holds them by
    power j); curve: its TransitionCurve; evaluations: the journal's records (one per
    evaluation); best: the content of best.json; runs: {label: (run.json content, time
    series)} of the reference runs; out_dir: the result folder, or None.
    """

    study: object
    QF: float
    QF_initial: float | None
    QF_parabola: float | None
    coefficients: dict
    curve: geometry.TransitionCurve
    evaluations: list
    best: dict
    runs: dict = field(repr=False)
    out_dir: Path | None = None
    x: np.ndarray | None = None  # the optimum's free parameters (the initial curve's if none)

    # scipy.optimize.OptimizeResult's names
    @property
    def fun(self) -> float | None:
        """The criterion of the optimum (QF), None if no curve was admissible."""
        return self.QF

    @property
    def success(self) -> bool:
        """An admissible optimum was found."""
        return bool(self.best.get("admissible"))

    @property
    def message(self) -> str:
        """Why the search stopped (converged, outer_iterations, i_lim), or why it failed."""
        return self.best.get("message") or self.best.get("stop_reason", "")

    @property
    def nfev(self) -> int:
        """Simulations behind the result (those read from the journal included)."""
        return int(self.best.get("evaluations", len(self.evaluations)))

    @property
    def history(self):
        """The evaluations as a pandas DataFrame, one row each (tcsim.study.tables)."""
        from tcsim.study.tables import evaluations_frame
        return evaluations_frame(self.evaluations, self.best.get("criterion", "QF"))

    def __repr__(self):
        unit = best_units(self.best).get("QF", "")  # a relative objective's: a ratio
        return (f"StudyResult({self.best.get('name')!r}, {self.best.get('criterion')}: "
                f"fun={short(self.fun)} {unit} (initial {short(self.QF_initial)}, parabola "
                f"{short(self.QF_parabola)}), success={self.success}, message={self.message!r}, "
                f"nfev={self.nfev}, out_dir={str(self.out_dir) if self.out_dir else None!r})")

    def figures(self) -> "plots.FigureSet":
        """{name: matplotlib Figure} of the paper's Fig. 2-4 for this result (shown inline in a
        notebook)."""
        return plots.figures(self.runs, self.evaluations, self.best)


class Optimization:
    """The optimization of one single-route study, simulating through ``evaluator`` and
    writing into ``folder`` (a ResultFolder; None: nothing written); ``i_lim`` replaces the
    study's budget of simulations."""

    def __init__(self, study, evaluator: Evaluator, folder: ResultFolder | None = None,
                 progress=None, i_lim=None):
        self.study = study
        self.evaluator = evaluator
        self.folder = folder
        self.progress = reporter(progress)
        self.i_lim = int(i_lim) if i_lim is not None else study.optimizer.i_lim
        self.x0 = geometry.free_parameters(study.start, study.idz)
        self.case_journal = None
        self.case_records = {}  # (key of x, case name) -> record of cases.jsonl
        self.page_written = float("-inf")  # when report.html was last written (perf_counter)
        self.started = time.perf_counter()

    @property
    def runs(self) -> dict:
        return self.evaluator.runs

    # -- pieces -------------------------------------------------------------------------
    def curve(self, x):
        return self.study.curve(x)

    def first_direction(self, towards):
        """Powell's first direction: to the parabola y = l^3 / (6 R l0) written as a curve of
        the study's degree (IDZ=1: all its free parameters are 0); None otherwise."""
        if towards != "parabola" or self.study.idz != 1:
            return None
        c = self.study.start
        parabola = geometry.TransitionCurve(c.degree, c.R, c.H, c.l0, {3: 1.0 / 6.0})
        d = geometry.free_parameters(parabola, 1) - self.x0
        return d if np.linalg.norm(d) > 0 else None

    def reference_run(self, label, curve) -> dict:
        """A curve's run into runs/<label>/ (no result folder: in memory)."""
        folder = self.folder.run(label) if self.folder is not None else None
        return self.evaluator.reference_run(label, curve, folder=folder)

    def at_initial(self, x) -> bool:
        """x is the initial curve (the start when the initial curve is a polynomial)."""
        return (self.study.start is self.study.initial
                and np.array_equal(np.asarray(x, dtype=float), self.x0))

    def evaluate(self, x) -> dict:
        """One evaluation of the optimization: a simulation, or one per case (the initial
        point reuses the initial run, unless that is of a family: then the start is another
        curve, the polynomial nearest it); the cases in the case journal are reused, the others
        journaled as each finishes."""
        if self.at_initial(x):
            info = self.initial
            out = {"QF": info["QF"], "status": info["status"], "reason": info["reason"],
                   "wall_time": info["wall_time"], "reused": ResultFolder.run_name("initial"),
                   "constraints": info.get("safety_conditions")}
            if self.study.cases:
                out["cases"] = {name: c["QF"] for name, c in info["cases"].items()}
            return out
        key = key_of(x)
        known = {name: rec for (k, name), rec in self.case_records.items() if k == key}

        def journaled(rec):
            if self.case_journal is not None:
                self.case_journal.append(rec)
            self.case_records[(key, rec["case"])] = rec
        return self.evaluator.evaluate(self.curve(x), known, journaled, list(key))

    def constraints(self, x) -> dict:
        return geometry_violations(self.curve(x), self.study.conditions.shape)

    def describe(self, x) -> dict:
        return {"coefficients": coefficients_json(self.curve(x))}

    def report_progress(self, rec, state):
        if state["source"] == "repeat":
            return
        best = state["best"]
        from_journal = state["source"] == "journal"
        self.progress.step(  # the time left: judged by this run's simulations only
            f"[{self.study.name}] eval {rec['i']:4d}  "
            f"{self.study.criterion} {fmt(rec['QF'])}  penalty {rec['penalty']:.4g}  "
            f"best {fmt(best['QF'] if best else None)}  "
            + rec["status"] + (f": {rec['reason']}" if rec["reason"] else ""),
            new=not from_journal and "reused" not in rec, count=int(bool(rec.get("simulated"))))
        if self.folder is not None and not from_journal and \
                time.perf_counter() - self.page_written > page.RELOAD_S:
            page.write_study_page(self.folder.root)   # a browser can watch the study run
            self.page_written = time.perf_counter()

    def best_run(self, best_curve, at_start: bool) -> dict:
        """The optimum's reference run; when the start was best, the initial run is it."""
        if at_start:
            info, ts = self.runs["initial"]
            if self.folder is not None:
                self.folder.copy_run("initial", "best")
            self.runs["best"] = (dict(info, label="best"), ts)
            return self.runs["best"][0]
        return self.reference_run("best", best_curve)

    # -- the whole study ------------------------------------------------------------------
    def run(self) -> "StudyResult":
        """Into the result folder (under its lock), or in memory without one."""
        if self.folder is None:
            return self.optimize(None)
        fingerprint = self.evaluator.fingerprint
        self.folder.root.mkdir(parents=True, exist_ok=True)
        with folder_lock(self.folder.root, self.progress):
            self.folder.check(fingerprint)  # again: a study may have begun meanwhile
            self.evaluator.models = self.folder.write_models(self.study, self.study.cases)
            self.folder.write_resolved(self.study, self.study.cases, self.evaluator.models)
            if self.study.cases:
                self.case_journal = Journal(self.folder.cases_journal, fingerprint, CASES)
                self.case_records = {(key_of(r["params"]), r["case"]): r
                                     for r in self.case_journal.records()}
            result = self.optimize(Journal(self.folder.journal, fingerprint))
            if self.study.cases:  # the band check, under the same lock (a fleet: per vehicle)
                check = fleet.band if fleet.is_fleet(self.study.cases) else band_check
                plots.save(check(self.evaluator, self.folder, result.curve), self.folder.figures)
                page.write_study_page(self.folder.root)
            return result

    def optimize(self, journal) -> "StudyResult":
        """Reference runs, the optimization (continuing ``journal``, or None), the optimum's
        run, best.json and the figures."""
        study = self.study
        if self.evaluator.runs_here and jit.compilation_pending():
            self.progress(f"[{study.name}] {jit.compilation_notice()}")
        self.initial = self.reference_run("initial", study.initial)
        parabola = self.reference_run("parabola", study.parabola())
        opt = study.optimizer
        with self.progress.task(f"[{study.name}] optimization", self.i_lim, "simulations"):
            result = minimize_with_penalty(
                self.evaluate, self.x0, constraints=self.constraints, describe=self.describe,
                settings=study.optimizer.penalty, i_lim=self.i_lim, powell=opt.powell.to_dict(),
                journal=journal, progress=self.report_progress,
                first_direction=self.first_direction(opt.first_direction),
            )
        records = (journal.records() if journal is not None
                   else sorted({r["i"]: r for r in result.history}.values(), key=lambda r: r["i"]))
        wall = time.perf_counter() - self.started
        if result.record is None:
            best = best_record(study, study.conditions.shape, self.initial, parabola, records, wall)
            return self.finish(result, records, parabola, best)
        best_curve = self.curve(result.x)
        best_run = self.best_run(best_curve, self.at_initial(result.x))
        best = best_record(study, study.conditions.shape, self.initial, parabola, records, wall,
                           best_curve, result.value, best_run, result.record["i"],
                           result.record.get("cases"))
        return self.finish(result, records, parabola, best, best_curve)

    def finish(self, result, records, parabola, best, best_curve=None) -> "StudyResult":
        """best.json, the figures, the closing progress line and the StudyResult."""
        study = self.study
        best.update(evaluations=result.n_simulations, new_evaluations=result.n_new_simulations,
                    stop_reason=result.stop_reason, outer_iterations=result.outer_iterations)
        runs = {label: self.runs[label] for label in RUNS if label in self.runs}
        if self.folder is None:
            best["units"] = best_units(best)
        else:
            # nothing new: the wall time is still the first run's
            self.folder.write_best(best, keep_wall_time=self.evaluator.simulations == 0)
            plots.save(plots.figures(runs, records, best if best["admissible"] else None),
                       self.folder.figures)
            page.write_study_page(self.folder.root)
        where = f"; {self.folder.root}" if self.folder is not None else ""
        if not best["admissible"]:
            self.progress(f"[{study.name}] done: {best['message']}; statuses {best['statuses']}"
                          + where)
        else:
            self.progress(
                f"[{study.name}] done: {study.criterion} {fmt(result.value)} "
                f"(initial {fmt(self.initial['QF'])}, parabola {fmt(parabola['QF'])}), "
                f"{result.n_simulations} simulations ({result.n_new_simulations} new), "
                f"{result.stop_reason}" + where)
        coefficients = coefficients_json(best_curve) if best_curve is not None else {}
        return StudyResult(study, result.value, self.initial["QF"], parabola["QF"],
                           coefficients, best_curve, records, best, runs,
                           self.folder.root if self.folder is not None else None,
                           np.asarray(result.x, dtype=float))


# -- the entry point ----------------------------------------------------------------------------

def run(study, out_dir=None, workers: int = 1, scheduler: str | None = None, progress=True,
        max_evals: int | None = None):
    """Run a study (tcsim.run; Study.run and MultiStudy.run are this).

    A single-route study (a Study): the initial curve's and the parabola's runs, the
    moving-penalty Powell search, the optimum's run and, with cases, the band check; into
    ``out_dir`` (a journal there is continued), or in memory with ``out_dir`` None; returns its
    StudyResult. A multi-route study (a MultiStudy): every route into ``out_dir``/<route>
    (default: the study's output), then report.md and report.csv; returns a StudyResult per
    route, in the study's order.

    workers: processes that run the cases of one evaluation side by side (a multi-route
    study: its routes); scheduler: a Dask scheduler's address, or ``local`` (a LocalCluster
    of ``workers`` processes), for the simulations (default: a multi-route study's own
    setting; tcsim.study.cluster); progress: True prints each progress line (with a progress
    bar on a terminal), False keeps quiet, None sends them to the logger ``tcsim.study``, a
    function is given each line (tcsim.study.progress);
    max_evals: at most this many evaluations (default: the study's optimizer.i_lim)."""
    function = "tcsim.run"
    if not hasattr(study, "studies") and not hasattr(study, "fingerprint"):
        raise ArgumentError([(function, "study", "expected a Study or MultiStudy (tcsim."
                              f"load_study(name or file)), got {type(study).__name__}")])
    path_argument(function, "out_dir", out_dir)
    count_argument(function, "workers", workers)
    callable_argument(function, "progress", progress)
    if scheduler is not None and not isinstance(scheduler, str):
        raise ArgumentError([(function, "scheduler", "expected tcp://HOST:PORT, 'local' or "
                              f"None, got {type(scheduler).__name__}")])
    if max_evals is not None:
        count_argument(function, "max_evals", max_evals, I_LIM_KEY.hi)
    if hasattr(study, "studies"):
        return _run_routes(study, out_dir, workers, scheduler, progress, max_evals)
    return run_route(study, out_dir, progress, max_evals, workers, scheduler)


def run_route(study, out_dir=None, progress=None, max_evals=None, workers: int = 1,
              scheduler: str | None = None, simulator=None) -> "StudyResult":
    """One single-route study into ``out_dir`` (None: in memory); see :func:`run`."""
    folder = ResultFolder(out_dir) if out_dir is not None else None
    if folder is not None:
        folder.check(study.fingerprint())  # before anything is written (or connected)
    # one case asks for one simulation at a time: worker processes would only wait
    workers = workers if len(study.cases) > 1 else 1
    progress = reporter(progress)  # one for the evaluator and the optimization: one bar
    with Evaluator(study, workers, scheduler, simulator, progress) as ev:
        ev.check_runs()
        return Optimization(study, ev, folder, progress, max_evals).run()


def _route_in_process(study, max_evals, out_dir):
    return run_route(study, out_dir, None, max_evals)


def _run_routes(multi, out_dir, workers, scheduler, progress, max_evals) -> list:
    """Every route of a multi-route study (see :func:`run`)."""
    results = {}
    progress = reporter(progress)
    out = ResultFolder(out_dir if out_dir is not None else multi.output)
    folders = {s.name: out.route(s.name).root for s in multi.studies}
    for study in multi.studies:  # every route's folder before the first route runs
        ResultFolder(folders[study.name]).check(study.fingerprint())
    scheduler = scheduler or multi.scheduler
    if scheduler:
        def on_cluster(study, simulator):
            return run_route(study, folders[study.name], progress, max_evals,
                             simulator=simulator)
        results = cluster.run_routes(multi, scheduler, on_cluster, evaluator.simulate, workers,
                                     progress)
    elif workers <= 1:
        for study in multi.studies:
            results[study.name] = run_route(study, folders[study.name], progress, max_evals)
    else:
        pool = worker_pool(workers, runs_routes=True)
        try:
            futures = {pool.submit(_route_in_process, study, max_evals, folders[study.name]):
                       study.name for study in multi.studies}
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                progress(f"[{multi.name}] {len(results)}/{len(multi.studies)} routes done")
        finally:
            close_pool(pool)
    ordered = [results[s.name] for s in multi.studies]
    report.write_report(out.root, [r.best for r in ordered])
    return ordered
