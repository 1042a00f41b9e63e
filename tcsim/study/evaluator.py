"""The service that simulates a curve in every case of a study: quality, safety, aggregate.

:class:`Evaluator` owns the simulator (here, ``workers`` processes, or a Dask cluster at
``scheduler``) and the study's vehicle and track models; it is a context manager, which closes
what it opened. The optimization (tcsim.study.runner), ``tcsim compare``, ``tcsim noise`` and
the band check (tcsim.study.band) all simulate through it::

    with Evaluator(study, workers=2) as evaluator:
        info = evaluator.reference_run("initial", study.initial)
        record = evaluator.evaluate(curve)        # {QF, status, reason, constraints, cases}
"""

from __future__ import annotations

import contextlib
import os
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from tcsim.safety import safety_violations
from tcsim.study import cluster
from tcsim.study.cases import Case, aggregate
from tcsim.study.errors import StudyError
from tcsim.study.folder import (
    ResultFolder,
    aggregate_run_record,
    named_curve,
    reused_run,
    run_record,
    write_run,
)
from tcsim.study.lock import folder_lock
from tcsim.study.processes import check_stop, close_pool, worker_pool
from tcsim.study.progress import fmt, of_case, reporter

SOLUTION_SETTING = "write_solution"  # SimulationSettings field asking for the Exudyn solution file


# -- the simulation layer (imported late: validation and tests work without Exudyn) -----------

def load_models(study):
    """(vehicle, track) parameter objects of a study (read once, by the schema)."""
    return study.models()


def simulate(route, vehicle, track, speed, settings=None, out_dir=None):
    """tcsim.simulate.simulate (a seam for tests)."""
    from tcsim.simulate import simulate as _simulate
    return _simulate(route, vehicle, track, speed, settings=settings, out_dir=out_dir)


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


class Evaluator:
    """Simulates curves in a study's cases (a study without cases: at its own speed).

    workers > 1 runs the cases of an evaluation side by side in that many processes;
    scheduler (an address, or ``local``) runs them on a Dask cluster (tcsim.study.cluster);
    simulator (the signature of :func:`simulate`, e.g. a cluster's) replaces both and is
    called side by side for the cases; progress as for tcsim.run. Use it in a ``with`` block
    (or call :meth:`close`): it owns the pool or the cluster's client."""

    def __init__(self, study, workers: int = 1, scheduler: str | None = None, simulator=None,
                 progress=None):
        self.study = study
        self.progress = reporter(progress)
        self.vehicle, self.track = load_models(study)  # before a pool or a cluster is opened
        self.s0 = float(getattr(self.vehicle, "contact_distance", 1.5))
        self.fingerprint = study.fingerprint()
        self._stack = contextlib.ExitStack()
        if simulator is None and scheduler:
            client = self._stack.enter_context(cluster.connect(scheduler, workers))
            simulator = cluster.RemoteSimulation(client, simulate)
        elif simulator is None and workers > 1:
            pool = ProcessSimulation(int(workers))
            self._stack.callback(pool.close)
            simulator = pool
        # a given simulator (a cluster's, a pool's) runs calls side by side
        self.side_by_side = simulator is not None
        self._simulator = simulator
        self.runs = {}          # label -> (run.json content, time series or None)
        self.models = None      # {(key, source file): file} in the result folder's models/
        self.case_reference = None  # {case: the initial curve's value} (objective.relative)
        self.simulations = 0    # simulations done

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self._stack.close()

    @property
    def runs_here(self) -> bool:
        """The simulations run in this process (tcsim.simulate's, not a pool's or cluster's)."""
        return self._simulator is None

    @property
    def simulator(self):
        return self._simulator or simulate  # read late: tests replace simulate

    @property
    def cases(self) -> list:
        """The study's cases, or its own running condition alone."""
        return self.study.cases or [self.study_case()]

    def study_case(self) -> Case:
        """The study's own running condition (a study without cases has only it)."""
        return Case("", self.study.speed, self.study.vehicle_path, self.study.track_path)

    # -- one simulation ---------------------------------------------------------------------
    def quality(self, result, route, case=None) -> tuple:
        """(criterion value or None, status, reason) of a SimulationResult (in a case: with its
        own criterion; a case without one has the value None)."""
        status, reason = result.status, result.reason
        criterion = self.study.criterion_for(case)
        if status == "ok" or (status == "derailed" and not self.study.conditions.derailment):
            try:
                qf = None if criterion is None else criterion.value(result.timeseries, route)
                return qf, "ok", reason if status == "ok" else f"derailed, counted: {reason}"
            except ValueError as exc:
                return None, "failed", f"quality function: {exc}"
        return None, status, reason

    def safety_conditions(self, result, case=None) -> dict | None:
        """The run's EN 14363 indicators as conditions (the case's safety, else
        conditions.safety), else None."""
        wanted = (case.safety if case is not None and case.safety is not None
                  else self.study.conditions.safety)
        if not wanted or "YQ_max" not in result.summary:
            return None
        return safety_violations(result.summary)

    def case_models(self, case: Case):
        """(vehicle, track) of a case (each file read once, by the study)."""
        own = (case.vehicle_path == self.study.vehicle_path,
               case.track_path == self.study.track_path)
        if all(own):
            return self.vehicle, self.track
        vehicle, track = self.study.models(case.vehicle_path, case.track_path)
        return (self.vehicle if own[0] else vehicle), (self.track if own[1] else track)

    def settings(self, solution: bool) -> dict:
        """The study's simulation settings (with the Exudyn solution file if ``solution``)."""
        settings = self.study.simulation.to_dict()
        if solution:
            settings[SOLUTION_SETTING] = True
        return settings

    def simulate_cases(self, curve, cases, folders=None, solution=True):
        """Simulate ``curve`` in each case (side by side when the simulator allows); yields
        (case, (QF, status, reason), SimulationResult, route, wall time) as each finishes.
        folders: {case name: folder} of runs written with their files (the Exudyn solution
        file if ``solution``), else in memory."""
        route = self.study.route(curve, self.s0)
        folders = folders or {}
        models = {case.name: self.case_models(case) for case in cases}  # here, not in threads
        simulator = self.simulator

        def run(case):
            check_stop()
            vehicle, track = models[case.name]
            folder = folders.get(case.name)
            start = time.perf_counter()
            try:
                result = simulator(route, vehicle, track, case.speed,
                                   settings=self.settings(solution and folder is not None),
                                   out_dir=folder)
            except ValueError as exc:  # the model refuses the set-up (e.g. a route too short)
                raise StudyError([(str(self.study.path), "route / simulation",
                                   f"the simulation refuses the run{of_case(case)}: {exc}")]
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

    # -- a curve's runs, written into folders ------------------------------------------------
    def run_curve(self, label, curve, cases, folders: dict, reuse=True, solution=True) -> dict:
        """{case name: (run.json content, time series)} of a curve in each case: the runs of
        the cases' folders (None: in memory) reused when they hold this curve, the others
        simulated side by side, each written (with the Exudyn solution file if ``solution``)
        as it finishes."""
        out = {}
        for case in cases:
            found = (reused_run(folders[case.name], curve, case.speed, self.fingerprint)
                     if reuse else None)
            if found is not None:
                out[case.name] = found
                self.progress.step(new=False)
        todo = [c for c in cases if c.name not in out]
        written = {c.name: folders[c.name] for c in todo if folders[c.name] is not None}
        for case, (qf, status, reason), result, route, wall in self.simulate_cases(
                curve, todo, written, solution):
            info = run_record(self.study, self.fingerprint, label, curve, case, route, qf,
                              status, reason, wall, self.safety_conditions(result, case),
                              self.s0)
            if case.name in written:
                info.update(self.model_paths(written[case.name], case))
                write_run(written[case.name], info)
            out[case.name] = (info, result.timeseries or None)
            self.progress.step(f"[{self.study.name}] {label} curve{of_case(case)}: {status}, "
                               f"{self.study.criterion} = {fmt(qf)}, {wall:.1f} s")
        return out

    def reference_run(self, label: str, curve, folder=None, reuse: bool = True) -> dict:
        """Simulate a curve into ``folder`` (None: in memory), with its Exudyn solution file,
        or reuse what that folder holds for the same curve and study; returns the run.json
        content. With cases, each case runs into its own subfolder, and the content is that
        of the aggregate."""
        folder = Path(folder) if folder is not None else None
        folders = {c.name: (folder / c.name if c.name else folder) if folder is not None else None
                   for c in self.cases}
        runs = self.run_curve(label, curve, self.cases, folders, reuse)
        if not self.study.cases:
            self.runs[label] = runs[""]
            return runs[""][0]
        if label == "initial" and curve is self.study.initial:
            self.case_reference = {name: run[0]["QF"] for name, run in runs.items()}
        infos = {name: run[0] for name, run in runs.items()}
        info = aggregate_run_record(self.study, label, infos, self.aggregate_record(infos))
        if folder is not None:
            write_run(folder, info)
        self.runs[label] = (info, runs[info["reference_case"]][1])
        self.progress(f"[{self.study.name}] {label} curve: {info['status']}, "
                      f"{self.study.objective.aggregate} of {len(self.cases)} cases "
                      f"{self.study.criterion} = {fmt(info['QF'])}")
        return info

    def relative_reference(self):
        """The initial curve's values in the cases, which a relative objective divides by,
        from an initial run in memory (a study's own runs set them from runs/initial)."""
        if self.study.cases and self.study.objective.relative and self.case_reference is None:
            self.reference_run("initial", self.study.initial)

    def model_paths(self, folder: Path, case: Case) -> dict:
        """run.json's vehicle and track, relative to the run's folder: the result folder's
        models/, or for a run outside a result folder, models/ written into the run's; a
        case's own vehicle or track file where it has one."""
        files = self.models if self.models is not None else ResultFolder(folder).write_models(
            self.study, self.study.cases)
        return {key: os.path.relpath(files[(key, getattr(case, f"{key}_path"))].resolve(),
                                     folder.resolve()) for key in ("vehicle", "track")}

    # -- an evaluation: the criterion of a curve over the cases -------------------------------
    def evaluate(self, curve, known: dict | None = None, journal=None, params=None) -> dict:
        """The evaluation record of a curve: {QF, status, reason, constraints}, with cases also
        {cases: {name: value}}; ``known``: {case name: record} already done (a case journal's),
        each case simulated here appended to ``journal`` (records with ``params``)."""
        if not self.study.cases:
            [(case, (qf, status, reason), result, _, _)] = self.simulate_cases(
                curve, [self.study_case()])
            return {"QF": qf, "status": status, "reason": reason,
                    "constraints": self.safety_conditions(result, case)}
        done = dict(known or {})
        todo = [c for c in self.study.cases if c.name not in done]
        start = time.perf_counter()
        for case, (qf, status, reason), result, _, wall in self.simulate_cases(curve, todo):
            rec = {"params": params, "case": case.name, "speed_kmh": case.speed_kmh,
                   "QF": qf, "status": status, "reason": reason,
                   "constraints": self.safety_conditions(result, case), "wall_time": wall}
            if journal is not None:
                journal(rec)
            done[case.name] = rec
        return dict(self.aggregate_record(done), wall_time=time.perf_counter() - start)

    def aggregate_record(self, by_case: dict) -> dict:
        """The evaluation of a curve from its cases' records ({name: {QF, status, reason,
        constraints or safety_conditions}}): failed if any case failed, else the aggregate."""
        cases, objective = self.study.cases, self.study.objective
        for case in cases:
            rec = by_case[case.name]
            if rec["status"] != "ok":
                return {"QF": None, "status": rec["status"],
                        "reason": f"case {case.name}: {rec['reason']}",
                        "cases": {c.name: by_case[c.name]["QF"] for c in cases}}
        counting = [c for c in cases if c.counts]  # a case without criterion constrains
        values = [by_case[c.name]["QF"] for c in counting]
        scales = [1.0] * len(values)
        if objective.relative:  # the initial curve's (itself: 1)
            reference = self.case_reference or {c.name: by_case[c.name]["QF"] for c in counting}
            scales = [reference[c.name] for c in counting]
            if not all(scale and scale > 0 for scale in scales):
                return {"QF": None, "status": "failed", "reason": "relative: the initial "
                        "curve's value is not positive in every case", "cases": {}}
        out = {"QF": aggregate(np.divide(values, scales), [c.weight for c in counting],
                               objective.aggregate),
               "status": "ok", "reason": "", "cases": {c.name: by_case[c.name]["QF"]
                                                       for c in cases}}
        conditions = [by_case[c.name].get("constraints", by_case[c.name].get("safety_conditions"))
                      for c in cases]
        if any(conditions):  # the worst case's violation of each condition
            out["constraints"] = {k: max(c[k] for c in conditions if c and k in c)
                                  for k in set().union(*(c for c in conditions if c))}
        return out

    # -- checks before anything is written ---------------------------------------------------
    def check_runs(self):
        """Refuse, before anything is written, a set-up the simulation would refuse: a route
        too short for the vehicle's run on it (the initial curve's and the parabola's), or a
        run too short for its case's criterion."""
        from tcsim.simulate import run_span
        for label, curve in (("initial", self.study.initial), ("parabola", self.study.parabola())):
            route = self.study.route(curve, self.s0)
            for n, case in enumerate(self.cases, 1):
                try:
                    _, s_end = run_span(route, self.case_models(case)[0], self.study.simulation)
                except ValueError as exc:
                    raise StudyError([(str(self.study.path), "route / simulation",
                                       f"the {label} curve's run{of_case(case)}: {exc}")]
                                     ) from None
                self.check_criterion(route, s_end, case, n)

    def check_criterion(self, route, s_end, case, n):
        """Refuse a case whose vehicle's run cannot give its criterion: P_CT needs the car
        body FOLLOW seconds past the TC's end (EN 12299), which the run of a vehicle whose
        leading wheelset leaves the route first (or that stops at the QF stretch's end plus
        simulation.end_margin) does not reach."""
        from tcsim.comfort import FOLLOW
        criterion = self.study.criterion_for(case)
        need = route.tc_end + FOLLOW * case.speed
        if criterion is None or not criterion.name.startswith("PCT") or s_end >= need - 1e-6:
            return
        key = f"cases[{n}].criterion" if case.criterion else "objective.criterion"
        raise StudyError([(str(self.study.path), key, f"the vehicle "
                           f"{case.vehicle_path.stem} cannot give {criterion.name}"
                           f"{of_case(case)}: EN 12299 follows the car body {FOLLOW:g} s past "
                           f"the TC's end, to s = {need:.1f} m, but its run on this route ends "
                           f"at s = {s_end:.1f} m (its leading wheelset "
                           f"{self.case_models(case)[0].semi_wheelbase:.2f} m ahead of the "
                           "body's centre; the run stops simulation.end_margin past the QF "
                           f"stretch): set simulation.end_s to {need:.1f} m or more with "
                           "route.run_out long enough, or choose another criterion")])


def simulate_curve(study, which: str, out: Path | None = None, progress=None) -> dict:
    """One simulation of a named curve (tcsim.study.folder.named_curve) into ``out``
    (default <output>/simulate_<which>); returns its run.json content."""
    curve = named_curve(study, which)
    folder = ResultFolder(out) if out else ResultFolder.simulation(study.output, which)
    folder.check_run_folder()
    with Evaluator(study, progress=progress) as evaluator:
        if which != "initial":
            evaluator.relative_reference()
        folder.root.mkdir(parents=True, exist_ok=True)
        with folder_lock(folder.root, evaluator.progress):
            return evaluator.reference_run(which, curve, folder=folder.root, reuse=False)
