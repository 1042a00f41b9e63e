"""Run a study: reference runs, the moving-penalty Powell optimization, the optimum's run.

:class:`StudyRun` is one single-route optimization; it returns a :class:`StudyResult`. It
writes nothing unless it is given an output folder, which then holds::

    resolved.yaml        the study with every default filled (vehicle and track, the cases'
                         too: models/)
    models/              the vehicle and track files the study and its cases resolved to
                         (their chains of ``extends`` merged, their profiles beside them), so
                         the folder can be moved
    evaluations.jsonl    the journal (one line per evaluation)
    cases.jsonl          with cases: the journal of the cases' simulations (one line per
                         case of an evaluation), so that an interrupted evaluation resumes
                         case by case
    best.json            optimum, QF of the initial curve and of the parabola, versions
    runs/initial/, runs/parabola/, runs/best/
                         timeseries.csv, summary.json, run.json (curve, QF stretch, the
                         model files relative to the run's folder) and the Exudyn solution file;
                         with cases, one such folder per case (runs/<label>/<case>/) and a
                         run.json of the aggregate
    figures/*.png        see tcsim.study.plots
    .lock                the folder's lock: one study at a time (tcsim.study.lock)

Every file but the journal is written atomically (tcsim.atomic).

Reference runs and the journal are reused: rerunning a finished study simulates nothing.
Progress lines go to the function given, else to the logger ``tcsim.study`` (level INFO).
"""

from __future__ import annotations

import filecmp
import logging
import os
import shutil
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from tcsim import geometry, jit, timeseries
from tcsim.atomic import atomic_path, write_atomic
from tcsim.objectives import criterion_value, qf_stretch
from tcsim.optimize import geometry_violations, key_of, minimize_with_penalty
from tcsim.safety import safety_violations
from tcsim.study import cluster, criteria, fleet, page, plots, report
from tcsim.study.cases import Case, aggregate, band_speeds
from tcsim.study.errors import StudyError
from tcsim.study.journal import CASES_FILENAME, FILENAME, Journal, check_journal, dumps
from tcsim.study.lock import folder_lock
from tcsim.study.processes import check_stop, close_pool, worker_pool
from tcsim.study.results import (
    MODELS,
    NAMED_CURVES,
    RUNS,
    ResultFileError,
    coefficients_json,
    curve_of,
    read_json,
    versions,
    write_csv,
)
from tcsim.units import kmh

log = logging.getLogger("tcsim.study")
STUDY_FILES = ("best.json", FILENAME, CASES_FILENAME, "resolved.yaml")  # a study's folder
SOLUTION_SETTING = "write_solution"  # SimulationSettings field asking for the Exudyn solution file


# -- the simulation layer (imported late: validation and tests work without Exudyn) -----------

def load_models(study):
    """(vehicle, track) parameter objects of a study."""
    from tcsim.model.parameters import load_track, load_vehicle
    return load_vehicle(study.vehicle_path), load_track(study.track_path)


class ProcessSimulation:
    """A simulator (the signature of :func:`simulate`) running each simulation in one of
    ``workers`` processes, so that the cases of an evaluation run side by side. The workers
    die with this process and ignore Ctrl-C: the study stops after the simulations under way
    (tcsim.study.processes)."""

    def __init__(self, workers: int):
        self.pool = worker_pool(workers)
        self.workers = workers

    def __call__(self, route, vehicle, track, speed, settings=None, out_dir=None):
        return self.pool.submit(simulate, route, vehicle, track, speed, settings,
                                out_dir).result()

    def close(self):
        close_pool(self.pool)


def simulate(route, vehicle, track, speed, settings=None, out_dir=None):
    """tcsim.simulate.simulate (a seam for tests)."""
    from tcsim.simulate import simulate as _simulate
    return _simulate(route, vehicle, track, speed, settings=settings, out_dir=out_dir)


def check_folder(out: Path):
    """Refuse an output folder that is a file or a symbolic link to nothing."""
    if out.is_symlink() and not out.exists():
        raise StudyError([(str(out), "output (--out)", f"is a symbolic link to {os.readlink(out)}, "
                           "which does not exist; create its target or name another folder")])
    if out.exists() and not out.is_dir():
        raise StudyError([(str(out), "output (--out)", "is a file, not a folder; name a folder "
                           "(it is created) with --out or the study's output key")])


def check_output(out: Path, fingerprint: str):
    """Refuse an output folder that is not a folder, or whose journal belongs to a study with
    other settings (JournalMismatch); reads only, so a refused request leaves the folder as
    it was."""
    out = Path(out)
    check_folder(out)
    for parent in list(out.absolute().parents)[:3]:  # runs/<label>/<case> of another study
        if (parent / FILENAME).is_file():
            raise StudyError([(str(out), "output (--out)", f"lies inside the result folder "
                               f"{parent} of another study (its {FILENAME}); name a folder "
                               "outside it")])
    check_journal(out / FILENAME, fingerprint)
    check_journal(out / CASES_FILENAME, fingerprint)


def _settings(study, solution: bool) -> dict:
    settings = dict(study.data["simulation"])
    if solution:
        settings[SOLUTION_SETTING] = True
    return settings


@dataclass
class StudyResult:
    """The outcome of one optimization (Study.run).

    QF, QF_initial, QF_parabola: the criterion of the optimum, of the initial curve and of the
    3rd-degree parabola [m/s^3 for QF1 and QF2, m/s^2 for ACC]; coefficients: {j: A_j} of the
    optimum; curve: its TransitionCurve; evaluations: the journal's records (one per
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
        unit = plots.QF_UNITS.get(self.best.get("criterion"), "")
        return (f"StudyResult({self.best.get('name')!r}, {self.best.get('criterion')}: "
                f"fun={_short(self.fun)} {unit} (initial {_short(self.QF_initial)}, parabola "
                f"{_short(self.QF_parabola)}), success={self.success}, message={self.message!r}, "
                f"nfev={self.nfev}, out_dir={str(self.out_dir) if self.out_dir else None!r})")

    def figures(self) -> "plots.FigureSet":
        """{name: matplotlib Figure} of the paper's Fig. 2-4 for this result (shown inline in a
        notebook)."""
        return plots.figures(self.runs, self.evaluations, self.best)


class StudyRun:
    """One single-route study being run into ``out_dir`` (None: nothing written); ``simulator``
    has the signature of :func:`simulate` (default: it), e.g.
    tcsim.study.cluster.RemoteSimulation to simulate on a Dask cluster; ``i_lim`` replaces the
    study's budget of simulations; ``workers`` > 1 runs the cases of a multi-case study side by
    side in that many processes (a given simulator that runs calls side by side, such as
    RemoteSimulation, does so with any ``workers``)."""

    def __init__(self, study, out_dir=None, progress=None, simulator=None, i_lim=None,
                 workers: int = 1):
        self.study = study
        self.pool = None
        if simulator is None and workers > 1:
            self.pool = ProcessSimulation(int(workers))
        self.simulator = simulator or self.pool or simulate
        self.side_by_side = simulator is not None or self.pool is not None
        self.out = Path(out_dir) if out_dir is not None else None
        self.progress = progress_function(progress)
        self.i_lim = int(i_lim) if i_lim is not None else study.data["optimizer"]["i_lim"]
        self.vehicle, self.track = load_models(study)
        self.cases = study.cases
        self.loaded = {study.vehicle_path: self.vehicle, study.track_path: self.track}
        self.s0 = float(getattr(self.vehicle, "contact_distance", 1.5))
        self.fingerprint = study.fingerprint()
        r = study.route_data
        self.geometry_args = (r["degree"], r["R"], r["cant"], study.l0, study.idz)
        self.conditions = study.conditions()
        self.x0 = geometry.free_parameters(study.start, study.idz)
        self.runs = {}          # label -> (run.json content, time series or None)
        self.models = None      # {(key, source file): file} in the output folder's models/
        self.case_journal = None
        self.case_reference = None  # {case: the initial curve's value} (objective.relative)
        self.case_records = {}  # (key of x, case name) -> record of cases.jsonl
        self.wall_times = []    # wall times of this run's simulations [s]
        self.simulated_records = 0  # simulated evaluations so far, the journal's included
        self.page_written = float("-inf")  # when report.html was last written (perf_counter)
        self.simulations = 0    # simulations done by this run
        self.started = time.perf_counter()

    # -- pieces -------------------------------------------------------------------------
    def curve(self, x):
        return geometry.curve_from_parameters(x, *self.geometry_args)

    def first_direction(self, towards):
        """Powell's first direction: to the parabola y = l^3 / (6 R l0) written as a curve of
        the study's degree (IDZ=1: all its free parameters are 0); None otherwise."""
        if towards != "parabola" or self.study.idz != 1:
            return None
        c = self.study.start
        parabola = geometry.TransitionCurve(c.degree, c.R, c.H, c.l0, {3: 1.0 / 6.0})
        d = geometry.free_parameters(parabola, 1) - self.x0
        return d if np.linalg.norm(d) > 0 else None

    def quality(self, result, route, case=None) -> tuple:
        """(criterion value or None, status, reason) of a SimulationResult (in a case: with its
        own criterion; a case without one has the value None)."""
        status, reason = result.status, result.reason
        derailment_counts = self.study.data["conditions"]["derailment"]
        criterion, options = self.study.criterion_of(case)
        if status == "ok" or (status == "derailed" and not derailment_counts):
            try:
                qf = None if criterion is None else criterion_value(
                    criterion, result.timeseries, route, **options)
                return qf, "ok", reason if status == "ok" else f"derailed, counted: {reason}"
            except ValueError as exc:
                return None, "failed", f"quality function: {exc}"
        return None, status, reason

    def write_models(self, root: Path) -> dict:
        """root/models/: the study's vehicle.yaml and track.yaml and each case's own vehicle or
        track file (as vehicle_<its name>.yaml, ...), each with its bases merged in and the
        profile files it names copied beside it; returns {(key, source file): file}."""
        from tcsim.model.parameters import resolved_parameters
        folder = root / MODELS
        names = {("vehicle", self.study.vehicle_path): "vehicle.yaml",
                 ("track", self.study.track_path): "track.yaml"}
        for case in self.cases:
            for key in ("vehicle", "track"):
                source = getattr(case, f"{key}_path")
                if (key, source) not in names:
                    names[(key, source)] = _free_name(f"{key}_{source.stem}.yaml",
                                                      names.values())
        resolved = {k: resolved_parameters(k[1], k[0]) for k in names}
        folder.mkdir(parents=True, exist_ok=True)  # every file read: now write
        files = {}
        for (key, source), data in resolved.items():
            contact = data.get("contact", {})
            for name in ("wheel_profile", "rail_profile"):
                if Path(str(contact.get(name, ""))).is_absolute():
                    contact[name] = _copy_profile(Path(contact[name]), folder)
            files[(key, source)] = folder / names[(key, source)]
            write_atomic(files[(key, source)],
                         f"# {key} file of study '{self.study.name}', resolved from {source}\n"
                         + yaml.safe_dump(data, sort_keys=False))
        return files

    def resolved_models(self) -> dict:
        """resolved_yaml's changes for the output folder: the study and each case name the
        folder's own copies of their files (models/)."""
        rel = {k: path.relative_to(self.out).as_posix() for k, path in self.models.items()}
        files = {key: rel[(key, getattr(self.study, f"{key}_path"))] for key in ("vehicle", "track")}
        if self.cases:
            files["cases"] = [dict(c.to_dict(), vehicle=rel[("vehicle", c.vehicle_path)],
                                   track=rel[("track", c.track_path)]) for c in self.cases]
        return files

    def _case_of_study(self) -> Case:
        """The study's own running condition (a study without cases has only it)."""
        return Case("", self.study.speed, self.study.vehicle_path, self.study.track_path)

    def _models(self, case: Case):
        """(vehicle, track) of a case, each file read once."""
        from tcsim.model.parameters import load_track, load_vehicle
        for path, loader in ((case.vehicle_path, load_vehicle), (case.track_path, load_track)):
            if path not in self.loaded:
                self.loaded[path] = loader(path)
        return self.loaded[case.vehicle_path], self.loaded[case.track_path]

    def simulate_cases(self, curve, cases, folders=None, solution=True):
        """Simulate ``curve`` in each case (side by side when the simulator allows); yields
        (case, (QF, status, reason), SimulationResult, route, wall time) as each finishes.
        folders: {case name: folder} of runs written with their files (the Exudyn solution
        file if ``solution``), else in memory."""
        route = self.study.route(curve, self.s0)
        folders = folders or {}
        models = {case.name: self._models(case) for case in cases}  # read here, not in threads

        def run(case):
            check_stop()
            vehicle, track = models[case.name]
            folder = folders.get(case.name)
            start = time.perf_counter()
            try:
                result = self.simulator(route, vehicle, track, case.speed,
                                        settings=_settings(self.study,
                                                           solution and folder is not None),
                                        out_dir=folder)
            except ValueError as exc:  # the model refuses the set-up (e.g. a route too short)
                raise StudyError([(str(self.study.path), "route / simulation",
                                   f"the simulation refuses the run{_of_case(case)}: {exc}")]
                                 ) from None
            # the simulation's own wall time (a queued one waits for a worker first)
            wall = getattr(result, "summary", {}).get("wall_time")
            return case, result, wall if wall is not None else time.perf_counter() - start

        if len(cases) > 1 and self.side_by_side:
            with ThreadPoolExecutor(max_workers=len(cases)) as threads:
                futures = [threads.submit(run, case) for case in cases]
                for future in as_completed(futures):
                    case, result, wall = future.result()
                    self.simulations += 1
                    yield case, self.quality(result, route, case), result, route, wall
            return
        for case in cases:
            case, result, wall = run(case)
            self.simulations += 1
            yield case, self.quality(result, route, case), result, route, wall

    def reference_run(self, label: str, curve, folder=None, reuse: bool = True) -> dict:
        """Simulate a curve into ``folder`` (default runs/<label>/ of the output folder; with
        no output folder, in memory), with its Exudyn solution file, or reuse what that folder
        holds for the same curve and study; returns the run.json content. With cases, each
        case runs into its own subfolder, and the content is that of the aggregate."""
        if folder is None and self.out is not None:
            folder = self.out / "runs" / label
        folder = Path(folder) if folder is not None else None
        cases = self.cases or [self._case_of_study()]
        folders = {c.name: (folder / c.name if c.name else folder) if folder is not None else None
                   for c in cases}
        runs = self.run_curve(label, curve, cases, folders, reuse)
        if not self.cases:
            self.runs[label] = runs[""]
            return runs[""][0]
        if label == "initial" and curve is self.study.initial:
            self.case_reference = {name: run[0]["QF"] for name, run in runs.items()}
        info = self.aggregate_info(label, {name: run[0] for name, run in runs.items()})
        if folder is not None:
            write_atomic(folder / "run.json", dumps(info) + "\n")
        self.runs[label] = (info, runs[info["reference_case"]][1])
        self.progress(f"[{self.study.name}] {label} curve: {info['status']}, "
                      f"{self.study.data['objective']['aggregate']} of {len(cases)} cases "
                      f"{self.study.criterion} = {_fmt(info['QF'])}")
        return info

    def relative_reference(self):
        """The initial curve's values in the cases, which a relative objective divides by,
        from an initial run in memory (a study's own runs set them from runs/initial)."""
        if self.cases and self.study.data["objective"]["relative"] and self.case_reference is None:
            self.reference_run("initial", self.study.initial)

    def run_curve(self, label, curve, cases, folders: dict, reuse=True, solution=True) -> dict:
        """{case name: (run.json content, time series)} of a curve in each case: the runs of
        the cases' folders (None: in memory) reused when they hold this curve, the others
        simulated side by side, each written (with the Exudyn solution file if ``solution``)
        as it finishes."""
        out = {}
        for case in cases:
            found = self._reused(folders[case.name], curve, case) if reuse else None
            if found is not None:
                out[case.name] = found
        todo = [c for c in cases if c.name not in out]
        written = {c.name: folders[c.name] for c in todo if folders[c.name] is not None}
        for case, (qf, status, reason), result, route, wall in self.simulate_cases(
                curve, todo, written, solution):
            info = self.run_info(label, curve, case, route, qf, status, reason, wall, result)
            if case.name in written:
                info.update(self.model_paths(written[case.name], case))
                written[case.name].mkdir(parents=True, exist_ok=True)
                write_atomic(written[case.name] / "run.json", dumps(info) + "\n")
            out[case.name] = (info, result.timeseries or None)
            self.progress(f"[{self.study.name}] {label} curve{_of_case(case)}: {status}, "
                          f"{self.study.criterion} = {_fmt(qf)}, {wall:.1f} s")
        return out

    def _reused(self, folder, curve, case):
        """(run.json content, time series) a folder holds for this curve, case and study, or
        None."""
        if folder is None or not (folder / "run.json").exists():
            return None
        info = _read_if_complete(folder / "run.json")  # a damaged one: simulated again
        if (info.get("study") != self.fingerprint
                or any(info.get(k) != v for k, v in geometry.curve_record(curve).items())
                or info.get("l0") != curve.l0 or info.get("speed") != case.speed):
            return None
        ts_path = folder / timeseries.FILENAME
        return info, timeseries.read(ts_path) if ts_path.exists() else None

    def stretch(self, route):
        """The QF stretch of the study's criterion (P_CT: the paper's, for the figures)."""
        return qf_stretch(route, self.study.criterion_options().get("beyond_tc"))

    def run_info(self, label, curve, case, route, qf, status, reason, wall, result) -> dict:
        """run.json of one simulation of a curve."""
        info = {"label": label, **geometry.curve_record(curve), "QF": qf, "status": status,
                "reason": reason, "criterion": self.study.criterion_of(case)[0],
                "objective": self.study.objective_settings().to_dict(),
                "qf_stretch": list(self.stretch(route)), "tc": [route.tc_start, route.tc_end],
                "speed": case.speed, "route": self.route_arguments(),
                "wall_time": wall, "study": self.fingerprint,
                "safety_conditions": self.safety_conditions(result, case)}
        if case.name:
            info["case"] = case.name
        return info

    def aggregate_info(self, label, infos: dict) -> dict:
        """run.json of a curve over the cases: the aggregate criterion, each case's value and
        status, and the reference case (the one nearest the route's speed) whose time series
        the figures show."""
        record = self.aggregate_record(infos)
        reference = min((c for c in self.cases if c.counts),
                        key=lambda c: abs(c.speed - self.study.speed)).name
        info = dict(infos[reference], label=label, QF=record["QF"], status=record["status"],
                    reason=record["reason"], speed=self.study.speed,
                    wall_time=sum(i["wall_time"] for i in infos.values()),
                    safety_conditions=record.get("constraints"), reference_case=reference,
                    timeseries=f"{reference}/{timeseries.FILENAME}",
                    aggregate=self.study.data["objective"]["aggregate"],
                    cases={c.name: {"speed_kmh": c.speed_kmh, "weight": c.weight,
                                    **{k: infos[c.name][k] for k in ("QF", "status", "reason")}}
                           for c in self.cases})
        info.pop("case", None)
        for key in ("vehicle", "track"):
            info.pop(key, None)
        return info

    def aggregate_record(self, by_case: dict) -> dict:
        """The evaluation of a curve from its cases' records ({name: {QF, status, reason,
        constraints or safety_conditions}}): failed if any case failed, else the aggregate."""
        for case in self.cases:
            rec = by_case[case.name]
            if rec["status"] != "ok":
                return {"QF": None, "status": rec["status"],
                        "reason": f"case {case.name}: {rec['reason']}",
                        "cases": {c.name: by_case[c.name]["QF"] for c in self.cases}}
        counting = [c for c in self.cases if c.counts]  # a case without criterion constrains
        values = [by_case[c.name]["QF"] for c in counting]
        scales = [1.0] * len(values)
        if self.study.data["objective"]["relative"]:  # the initial curve's (itself: 1)
            reference = self.case_reference or {c.name: by_case[c.name]["QF"] for c in counting}
            scales = [reference[c.name] for c in counting]
            if not all(scale and scale > 0 for scale in scales):
                return {"QF": None, "status": "failed", "reason": "relative: the initial "
                        "curve's value is not positive in every case", "cases": {}}
        out = {"QF": aggregate(np.divide(values, scales), [c.weight for c in counting],
                               self.study.data["objective"]["aggregate"]),
               "status": "ok", "reason": "", "cases": {c.name: by_case[c.name]["QF"]
                                                       for c in self.cases}}
        conditions = [by_case[c.name].get("constraints", by_case[c.name].get("safety_conditions"))
                      for c in self.cases]
        if any(conditions):  # the worst case's violation of each condition
            out["constraints"] = {k: max(c[k] for c in conditions if c and k in c)
                                  for k in set().union(*(c for c in conditions if c))}
        return out

    def model_paths(self, folder: Path, case: Case) -> dict:
        """run.json's vehicle and track, relative to the run's folder: the output folder's
        models/, or for a run outside an output folder, models/ written into the run's; a
        case's own vehicle or track file where it has one."""
        files = self.models if self.models is not None else self.write_models(folder)
        return {key: os.path.relpath(files[(key, getattr(case, f"{key}_path"))].resolve(),
                                     folder.resolve()) for key in ("vehicle", "track")}

    def route_arguments(self) -> dict:
        """Keyword arguments of geometry.Route besides the curve."""
        r = self.study.route_data
        args = {k: r[k] for k in ("straight_length", "arc_length", "run_out", "reverse",
                                  "cant_pivot")}
        return dict(args, s0=self.s0)

    def at_initial(self, x) -> bool:
        """x is the initial curve (the start when the initial curve is a polynomial)."""
        return (self.study.start is self.study.initial
                and np.array_equal(np.asarray(x, dtype=float), self.x0))

    def evaluate(self, x) -> dict:
        """One evaluation of the optimization: a simulation, or one per case (the initial
        point reuses the initial run, unless that is of a family: then the start is another
        curve, the polynomial nearest it)."""
        if self.at_initial(x):
            info = self.initial
            out = {"QF": info["QF"], "status": info["status"], "reason": info["reason"],
                   "wall_time": info["wall_time"], "reused": "runs/initial",
                   "constraints": info.get("safety_conditions")}
            if self.cases:
                out["cases"] = {name: c["QF"] for name, c in info["cases"].items()}
            return out
        return self.evaluate_point(x)

    def evaluate_point(self, x) -> dict:
        """The criterion at x: one simulation, or the aggregate of one per case."""
        if self.cases:
            return self.evaluate_cases(x)
        curve = self.curve(x)
        [(_, (qf, status, reason), result, _, _)] = self.simulate_cases(
            curve, [self._case_of_study()])
        return {"QF": qf, "status": status, "reason": reason,
                "constraints": self.safety_conditions(result, self._case_of_study())}

    def evaluate_cases(self, x) -> dict:
        """The cases of one evaluation: those in the case journal are reused, the others
        simulated (side by side) and journaled as each finishes."""
        key = key_of(x)
        done = {name: rec for (k, name), rec in self.case_records.items() if k == key}
        todo = [c for c in self.cases if c.name not in done]
        start = time.perf_counter()
        for case, (qf, status, reason), result, _, wall in self.simulate_cases(self.curve(x), todo):
            rec = {"params": list(key), "case": case.name, "speed_kmh": case.speed_kmh,
                   "QF": qf, "status": status, "reason": reason,
                   "constraints": self.safety_conditions(result, case), "wall_time": wall}
            if self.case_journal is not None:
                self.case_journal.append(rec)
            self.case_records[(key, case.name)] = done[case.name] = rec
        return dict(self.aggregate_record(done), wall_time=time.perf_counter() - start)

    def safety_conditions(self, result, case=None) -> dict | None:
        """The run's EN 14363 indicators as conditions (the case's safety, else
        conditions.safety), else None."""
        wanted = case.safety if case is not None and case.safety is not None else \
            self.study.data["conditions"]["safety"]
        if not wanted or "YQ_max" not in result.summary:
            return None
        return safety_violations(result.summary)

    def constraints(self, x) -> dict:
        return geometry_violations(self.curve(x), self.conditions)

    def describe(self, x) -> dict:
        return {"coefficients": coefficients_json(self.curve(x))}

    def report_progress(self, rec, state):
        if state["source"] == "repeat":
            return
        i_lim, best = state["i_lim"], state["best"]
        from_journal = state["source"] == "journal"
        if rec.get("simulated"):
            self.simulated_records += 1
            if not from_journal:  # the time left is judged by this run's simulations only
                self.wall_times.append(rec["wall_time"])
        done, walls = self.simulated_records, self.wall_times
        left = np.mean(walls) * max(i_lim - done, 0) if walls else float("nan")
        self.progress(
            f"[{self.study.name}] eval {rec['i']:4d}  sim {done:3d}/{i_lim}  "
            f"{self.study.criterion} {_fmt(rec['QF'])}  penalty {rec['penalty']:.4g}  "
            f"best {_fmt(best['QF'] if best else None)}  "
            + ("(journal) " if from_journal else f"left ~{_duration(left)}  ")
            + rec["status"] + (f": {rec['reason']}" if rec["reason"] else "")
        )
        if self.out is not None and not from_journal and \
                time.perf_counter() - self.page_written > page.RELOAD_S:
            page.write_study_page(self.out)   # a browser can watch the study run
            self.page_written = time.perf_counter()

    def best_run(self, best_curve, at_start: bool) -> dict:
        """The optimum's reference run; when the start was best, the initial run is it."""
        if at_start:
            info, ts = self.runs["initial"]
            if self.out is not None:
                _copy_run(self.out / "runs" / "initial", self.out / "runs" / "best")
            self.runs["best"] = (dict(info, label="best"), ts)
            return self.runs["best"][0]
        return self.reference_run("best", best_curve)

    # -- the whole study ------------------------------------------------------------------
    def check_runs(self):
        """Refuse, before anything is written, a set-up the simulation would refuse: a route
        too short for the vehicle's run on it (the initial curve's and the parabola's)."""
        from tcsim.simulate import SimulationSettings, run_span
        settings = SimulationSettings.from_dict(_settings(self.study, False))
        for label, curve in (("initial", self.study.initial), ("parabola", self.study.parabola())):
            for n, case in enumerate(self.cases or [self._case_of_study()], 1):
                route = self.study.route(curve, self.s0)
                try:
                    _, s_end = run_span(route, self._models(case)[0], settings)
                except ValueError as exc:
                    raise StudyError([(str(self.study.path), "route / simulation",
                                       f"the {label} curve's run{_of_case(case)}: {exc}")]
                                     ) from None
                self.check_criterion(route, s_end, case, n)

    def check_criterion(self, route, s_end, case, n):
        """Refuse a case whose vehicle's run cannot give its criterion: P_CT needs the car
        body FOLLOW seconds past the TC's end (EN 12299), which the run of a vehicle whose
        leading wheelset leaves the route first (or that stops at the QF stretch's end plus
        simulation.end_margin) does not reach."""
        from tcsim.comfort import FOLLOW
        criterion = self.study.criterion_of(case)[0]
        need = route.tc_end + FOLLOW * case.speed
        if criterion is None or not criterion.startswith("PCT") or s_end >= need - 1e-6:
            return
        key = f"cases[{n}].criterion" if case.criterion else "objective.criterion"
        raise StudyError([(str(self.study.path), key, f"the vehicle "
                           f"{case.vehicle_path.stem} cannot give {criterion}{_of_case(case)}: "
                           f"EN 12299 follows the car body {FOLLOW:g} s past the TC's end, to "
                           f"s = {need:.1f} m, but its run on this route ends at s = "
                           f"{s_end:.1f} m (its leading wheelset "
                           f"{self._models(case)[0].semi_wheelbase:.2f} m ahead of the body's "
                           "centre; the run stops simulation.end_margin past the QF stretch): "
                           f"set simulation.end_s to {need:.1f} m or more with route.run_out "
                           "long enough, or choose another criterion")])

    def run(self) -> StudyResult:
        self.check_runs()
        try:
            if self.out is None:
                return self.optimize(None)
            check_output(self.out, self.fingerprint)  # before anything is written
            self.out.mkdir(parents=True, exist_ok=True)
            with folder_lock(self.out, self.progress):
                check_output(self.out, self.fingerprint)  # again: a study may have begun meanwhile
                self.models = self.write_models(self.out)
                # vehicle and track: the folder's own copies, so that the folder can move
                write_atomic(self.out / "resolved.yaml", self.study.resolved_yaml(
                    output=None, **self.resolved_models()))
                if self.cases:
                    self.case_journal = Journal(self.out, self.fingerprint, CASES_FILENAME)
                    self.case_records = {(key_of(r["params"]), r["case"]): r
                                         for r in self.case_journal.records()}
                return self.optimize(Journal(self.out, self.fingerprint))
        finally:
            if self.pool is not None:
                self.pool.close()

    def optimize(self, journal) -> StudyResult:
        """Reference runs, the optimization (continuing ``journal``, or None), the optimum's
        run, best.json and the figures."""
        study = self.study
        if self.simulator is simulate and jit.compilation_pending():
            self.progress(f"[{study.name}] {jit.compilation_notice()}")
        self.initial = self.reference_run("initial", study.initial)
        parabola = self.reference_run("parabola", study.parabola())
        opt = study.data["optimizer"]
        result = minimize_with_penalty(
            self.evaluate, self.x0, constraints=self.constraints, describe=self.describe,
            settings=study.penalty_settings(), i_lim=self.i_lim, powell=opt["powell"],
            journal=journal, progress=self.report_progress,
            first_direction=self.first_direction(opt["first_direction"]),
        )
        records = (journal.records() if journal is not None
                   else sorted({r["i"]: r for r in result.history}.values(), key=lambda r: r["i"]))
        if result.record is None:
            return self.finish(result, records, parabola, self.no_admissible_curve(records))
        best_curve = self.curve(result.x)
        best_run = self.best_run(best_curve, self.at_initial(result.x))
        best = {
            "name": study.name, "criterion": study.criterion, "degree": best_curve.degree,
            "R": best_curve.R, "H": best_curve.H, "l0": best_curve.l0,
            "speed_kmh": kmh(study.speed), "a_lim": study.route_data["a_lim"],
            "idz": study.idz, "coefficients": coefficients_json(best_curve),
            "formula": best_curve.formula(), "QF": result.value,
            "QF_best_run": best_run["QF"], "QF_initial": self.initial["QF"],
            "QF_parabola": parabola["QF"], "parabola_l0": parabola["l0"],
            "ratio_initial": _ratio(result.value, self.initial["QF"]),
            "ratio_parabola": _ratio(result.value, parabola["QF"]),
            "journal_records": len(records), "best_evaluation": result.record["i"],
            "objective": study.objective_settings().to_dict(),
            "conditions": self.conditions.to_dict(), "initial_curve": coefficients_json(study.start),
            "wall_time": time.perf_counter() - self.started, "versions": versions(),
            "admissible": True,
        }
        if study.start is not study.initial:  # a family: the start is the polynomial nearest it
            best["initial_family"] = geometry.curve_record(study.initial)
        if self.cases:
            best.update(self.cases_summary(result.record, best_run, parabola))
        return self.finish(result, records, parabola, best, best_curve)

    def cases_summary(self, record, best_run, parabola) -> dict:
        """best.json's account of a multi-case study: the cases, the aggregate and each
        case's value for the optimum, the initial curve and the parabola."""
        return {"aggregate": self.study.data["objective"]["aggregate"],
                "relative": self.study.data["objective"]["relative"],
                "cases": [c.to_dict() for c in self.cases],
                "QF_cases": record.get("cases") or {n: c["QF"] for n, c in best_run["cases"].items()},
                "QF_cases_initial": {n: c["QF"] for n, c in self.initial["cases"].items()},
                "QF_cases_parabola": {n: c["QF"] for n, c in parabola["cases"].items()}}

    def band(self, best_curve) -> dict:
        """The curves across the cases' speeds and the speeds between them, with the study's
        own vehicle and track (band.csv, runs/band/); returns {name: figure}."""
        curves = {"initial": self.study.initial, "parabola": self.study.parabola()}
        if best_curve is not None:
            curves["best"] = best_curve
        curves.update({name: self.study.family(name) for name in self.study.data["band_curves"]})
        # a case with the study's own vehicle and track is a speed of the band: its run is reused
        known = {(label, c.speed): self.out / "runs" / label / c.name for label in curves
                 for c in self.cases if (c.vehicle_path, c.track_path)
                 == (self.study.vehicle_path, self.study.track_path)}
        rows = criteria.speed_rows(self, curves, band_speeds(self.cases), self.out / "runs" / "band",
                                  known)
        write_csv(rows, self.out / plots.BAND, criteria.SPEED_COLUMNS)
        return {"criterion_speed": plots.speed_figure(rows, self.study.criterion,
                                                     [c.speed_kmh for c in self.cases])}

    def no_admissible_curve(self, records) -> dict:
        """best.json of a study in which no simulation succeeded: what was tried, the number
        of evaluations of each status and their reasons."""
        study, curve = self.study, self.study.start
        failed = [r for r in records if r["status"] != "ok"]
        statuses = {s: sum(r["status"] == s for r in records)
                    for s in sorted({r["status"] for r in records})}
        return {
            "name": study.name, "criterion": study.criterion, "degree": curve.degree,
            "R": curve.R, "H": curve.H, "l0": curve.l0, "speed_kmh": kmh(study.speed),
            "a_lim": study.route_data["a_lim"], "idz": study.idz, "admissible": False,
            "message": "no admissible curve was found: every evaluation derailed, failed or "
                       "broke the conditions",
            "statuses": statuses, "reasons": sorted({r["reason"] for r in failed}),
            "coefficients": None, "formula": None, "QF": None, "QF_best_run": None,
            "QF_initial": self.initial["QF"], "QF_parabola": self.runs["parabola"][0]["QF"],
            "parabola_l0": self.runs["parabola"][0]["l0"], "ratio_initial": None,
            "ratio_parabola": None, "journal_records": len(records), "best_evaluation": None,
            "objective": study.objective_settings().to_dict(),
            "conditions": self.conditions.to_dict(), "initial_curve": coefficients_json(curve),
            "wall_time": time.perf_counter() - self.started, "versions": versions(),
        }

    def finish(self, result, records, parabola, best, best_curve=None) -> StudyResult:
        """best.json, the figures, the closing progress line and the StudyResult."""
        study = self.study
        best.update(evaluations=result.n_simulations, new_evaluations=result.n_new_simulations,
                    stop_reason=result.stop_reason, outer_iterations=result.outer_iterations)
        best["units"] = best_units(best)
        runs = {label: self.runs[label] for label in RUNS if label in self.runs}
        if self.out is not None:
            if self.simulations == 0:  # nothing new: the wall time is still the first run's
                best["wall_time"] = _read_if_complete(self.out / "best.json").get(
                    "wall_time", best["wall_time"])
            write_atomic(self.out / "best.json", dumps(best) + "\n")
            figures = plots.figures(runs, records, best if best["admissible"] else None)
            if fleet.is_fleet(self.cases):  # vehicles of their own: a band for each
                figures.update(fleet.band(self, best_curve))
            elif self.cases:
                figures.update(self.band(best_curve))
            plots.save(figures, self.out / plots.FOLDER)
            page.write_study_page(self.out)
        if not best["admissible"]:
            self.progress(f"[{study.name}] done: {best['message']}; statuses {best['statuses']}"
                          + (f"; {self.out}" if self.out else ""))
        else:
            self.progress(
                f"[{study.name}] done: {study.criterion} {_fmt(result.value)} "
                f"(initial {_fmt(self.initial['QF'])}, parabola {_fmt(parabola['QF'])}), "
                f"{result.n_simulations} simulations ({result.n_new_simulations} new), "
                f"{result.stop_reason}" + (f"; {self.out}" if self.out else ""))
        coefficients = dict(best_curve.coefficients) if best_curve is not None else {}
        return StudyResult(study, result.value, self.initial["QF"], parabola["QF"],
                           coefficients, best_curve, records, best, runs, self.out,
                           np.asarray(result.x, dtype=float))


def _copy_run(source: Path, folder: Path):
    """A run folder copied as the run labelled best (with cases: each case's folder too)."""
    folder.mkdir(parents=True, exist_ok=True)
    # run.json last: a kill during the copy leaves a folder that is not taken for the run
    for path in sorted(source.iterdir(), key=lambda p: p.name == "run.json"):
        if path.is_dir():
            _copy_run(path, folder / path.name)
        elif path.name == "run.json":
            write_atomic(folder / path.name, dumps(dict(read_json(path), label="best")) + "\n")
        else:
            with atomic_path(folder / path.name) as tmp:
                shutil.copy2(path, tmp)


def _read_if_complete(path: Path) -> dict:
    """A result file's content; {} when it is missing or damaged (it is derived anew)."""
    try:
        return read_json(path)
    except (FileNotFoundError, ResultFileError):
        return {}


def _of_case(case) -> str:
    return f" ({case.name}, {case.speed_kmh:.2f} km/h)" if case.name else ""


def _free_name(name: str, taken) -> str:
    """name, or name with _2, _3, ... before its suffix, whichever is not taken."""
    stem, suffix = Path(name).stem, Path(name).suffix
    k = 1
    while name in taken:
        k += 1
        name = f"{stem}_{k}{suffix}"
    return name


def _copy_profile(source: Path, folder: Path) -> str:
    """Copy a profile file into folder under its own name (or a free one, if another file of
    that name is there already); returns the name."""
    taken = {p.name for p in folder.iterdir() if not filecmp.cmp(p, source, shallow=False)}
    name = _free_name(source.name, taken)
    if not (folder / name).exists():
        with atomic_path(folder / name) as tmp:
            shutil.copy2(source, tmp)
    return name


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


def run_study(study, max_evals=None, progress=None, simulator=None, out_dir=None,
              workers: int = 1, scheduler: str | None = None) -> dict:
    """Run one single-route study into ``out_dir`` (default: the study's output folder), with
    at most ``max_evals`` evaluations (default: its i_lim); the cases of a multi-case study in
    ``workers`` processes, or on the Dask cluster at ``scheduler`` (tcsim.study.cluster);
    returns the content of best.json."""
    out = Path(out_dir) if out_dir is not None else Path(study.output)
    if scheduler:
        check_output(out, study.fingerprint())
        with cluster.connect(scheduler, workers) as client:
            remote = cluster.RemoteSimulation(client, simulate)
            return StudyRun(study, out, progress, remote, max_evals).run().best
    # one case asks for one simulation at a time: worker processes would only wait
    workers = workers if len(study.cases) > 1 else 1
    return StudyRun(study, out, progress, simulator, max_evals, workers).run().best


def _worker(study, max_evals, out_dir):
    return StudyRun(study, out_dir, None, None, max_evals).run()


def progress_function(progress):
    """The function given each progress line: ``True`` prints it, ``False`` drops it, None
    sends it to the logger ``tcsim.study`` (level INFO), a callable is called with it."""
    if progress is True:
        return _print_line
    if progress is False:
        return log.debug
    if progress is None:
        return log.info
    if not callable(progress):
        raise TypeError(f"progress: expected True, False, None or a function of one line, got "
                        f"{type(progress).__name__}")
    return progress


def _print_line(line: str):
    print(line, flush=True)


def run_multi(multi, max_evals=None, workers: int = 1, progress=None,
              scheduler: str | None = None, out_dir=None) -> list:
    """Run every route of a multi-route study into ``out_dir``/<route> (default: the study's
    output) in ``workers`` processes, or on the Dask cluster at ``scheduler`` (default: the
    study's own setting; see tcsim.study.cluster); writes report.md and report.csv; returns
    a StudyResult per route, in the study's order."""
    results = {}
    progress = progress_function(progress)
    out = Path(out_dir) if out_dir is not None else Path(multi.output)
    folders = {s.name: out / s.name for s in multi.studies}
    for study in multi.studies:  # every route's folder before the first route runs
        check_output(folders[study.name], study.fingerprint())
    scheduler = scheduler or multi.scheduler
    if scheduler:
        def run_route(study, simulator):
            return StudyRun(study, folders[study.name], progress, simulator, max_evals).run()
        results = cluster.run_routes(multi, scheduler, run_route, simulate, workers, progress)
    elif workers <= 1:
        for study in multi.studies:
            results[study.name] = StudyRun(study, folders[study.name], progress, None,
                                           max_evals).run()
    else:
        pool = worker_pool(workers, runs_routes=True)
        try:
            futures = {pool.submit(_worker, study, max_evals, folders[study.name]): study.name
                       for study in multi.studies}
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                progress(f"[{multi.name}] {len(results)}/{len(multi.studies)} routes done")
        finally:
            close_pool(pool)
    ordered = [results[s.name] for s in multi.studies]
    report.write_report(out, [r.best for r in ordered])
    return ordered


def named_curve(study, which: str) -> geometry.TransitionCurve:
    """A study's initial curve, its optimum (from best.json), its parabola or a family of
    practice at its own length; raises FileNotFoundError when there is no best.json yet."""
    if which == "initial":
        return study.initial
    if which == "parabola":
        return study.parabola()
    if which in geometry.FAMILIES:
        return study.family(which)
    if which == "best":
        best_path = Path(study.output) / "best.json"
        if not best_path.exists():
            raise FileNotFoundError(f"{best_path}: no best.json yet; run the study first")
        best = read_json(best_path, "curve")
        if best["coefficients"] is None:
            raise StudyError([(str(best_path), "admissible", best.get("message", "no optimum"))])
        try:
            return curve_of(best)
        except (TypeError, ValueError) as exc:
            raise ResultFileError(f"{best_path}: its optimum is not a curve ({exc}); delete it "
                                  "and run the study again") from None
    raise ValueError(f"curve must be one of {', '.join(NAMED_CURVES)}, got {which!r}")


def simulate_curve(study, which: str, out: Path | None = None, progress=None) -> dict:
    """One simulation of the initial, best or parabola curve into ``out`` (default
    <output>/simulate_<which>); returns its run.json content."""
    curve = named_curve(study, which)
    folder = Path(out) if out else Path(study.output) / f"simulate_{which}"
    check_folder(folder)
    found = [name for name in STUDY_FILES if (folder / name).exists()]
    if found:
        raise StudyError([(str(folder), "output (--out)", f"holds a study's results "
                           f"({', '.join(found)}): simulate writes a run folder; name another "
                           "one (the default is <output>/simulate_<curve>)")])
    run = StudyRun(study, None, progress)
    if which != "initial":
        run.relative_reference()
    folder.mkdir(parents=True, exist_ok=True)
    with folder_lock(folder, run.progress):
        return run.reference_run(which, curve, folder=folder, reuse=False)


# best.json's numbers and their units ("criterion": the unit of the study's criterion)
_BEST_UNITS = {"R": "m", "H": "m", "l0": "m", "parabola_l0": "m", "speed_kmh": "km/h",
               "a_lim": "m/s^2", "wall_time": "s", "cg_height": "m", "s0": "m"}
_BEST_CRITERION = ("QF", "QF_best_run", "QF_initial", "QF_parabola", "QF_cases",
                   "QF_cases_initial", "QF_cases_parabola")
_BEST_COUNTS = ("degree", "idz", "ratio_initial", "ratio_parabola", "journal_records",
                "best_evaluation", "evaluations", "new_evaluations", "outer_iterations")


def best_units(best: dict) -> dict:
    """{key: unit} of best.json's numbers (``-`` for a ratio or a count)."""
    unit = plots.QF_UNITS.get(best.get("criterion"), "?")
    units = {k: u for k, u in _BEST_UNITS.items() if k in best}
    units.update({k: unit for k in _BEST_CRITERION if k in best})
    units.update({k: "-" for k in _BEST_COUNTS if k in best})
    return units


def _short(value) -> str:
    return "None" if value is None else f"{value:.5g}"
