"""A validated study: its resolved data (SI units, every default filled), what follows from
it (route, curves, settings, fingerprint) and :meth:`Study.run`. Made by tcsim.study.schema."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, fields
from pathlib import Path

import yaml

from tcsim import geometry, jit
from tcsim.config import ArgumentError
from tcsim.model.parameters import parameter_files
from tcsim.objectives import ObjectiveSettings
from tcsim.optimize import Conditions, PenaltySettings
from tcsim.simulate import SimulationSettings
from tcsim.study import runner
from tcsim.study.errors import callable_argument, count_argument, path_argument


def _digest(path: Path, kind: str) -> str:
    """sha256 of a parameter file's bytes and, after them, of each file it extends."""
    chain = parameter_files(path, kind)
    h = hashlib.sha256(chain[0].read_bytes())
    for base in chain[1:]:
        h.update(base.read_bytes())
    return h.hexdigest()


_LATER_OBJECTIVE_KEYS = {"beyond_tc": None, "aggregate": "mean", "relative": False}  # defaults


@dataclass
class Study:
    """A validated single-route study: resolved data (SI, defaults filled) and what follows."""

    name: str
    path: Path
    data: dict
    speed: float                 # m/s
    l0: float                    # m
    output: Path
    vehicle_path: Path
    track_path: Path
    initial: geometry.TransitionCurve  # or a geometry.FamilyCurve (route.initial_curve)
    warnings: list = field(default_factory=list)
    cases: list = field(default_factory=list)  # tcsim.study.cases.Case; []: the route's speed
    # the polynomial the optimizer starts from: the initial curve, or the one nearest a family
    start: geometry.TransitionCurve | None = None

    def __post_init__(self):
        if self.start is None:
            self.start = self.initial

    @property
    def route_data(self) -> dict:
        return self.data["route"]

    @property
    def idz(self) -> int:
        return self.data["conditions"]["idz"]

    @property
    def criterion(self) -> str:
        return self.data["objective"]["criterion"]

    def criterion_options(self) -> dict:
        """Keyword options of tcsim.objectives.criterion_value for the study's criterion (P_CT
        has none: its signals and interval are the standard's)."""
        if self.criterion.startswith("PCT"):
            return {}
        return {"settings": self.objective_settings(),
                "beyond_tc": self.data["objective"]["beyond_tc"]}

    def objective_settings(self) -> ObjectiveSettings:
        o = self.data["objective"]
        return ObjectiveSettings(**{f.name: o[f.name] for f in fields(ObjectiveSettings)})

    def conditions(self) -> Conditions:
        c = self.data["conditions"]
        return Conditions(**{k: c[k] for k in ("curvature_bounds", "monotone_curvature",
                                                "max_ramp_slope")})

    def penalty_settings(self) -> PenaltySettings:
        return PenaltySettings(**self.data["optimizer"]["penalty"])

    def parabola(self) -> geometry.TransitionCurve:
        """The 3rd-degree parabola at its own length from (4.4)-(4.5)."""
        r = self.route_data
        l0 = geometry.transition_length(3, r["cant"], self.speed, r["a_lim"], r["f"], r["psi"])
        return geometry.parabola(r["R"], r["cant"], l0)

    def family(self, name: str) -> geometry.FamilyCurve:
        """A family's curve (tcsim.geometry.families) at its own length from (4.4)-(4.5), with
        the multiplier of its cant ramp; the Viennese bend with route.viennese_cg_height_m."""
        r = self.route_data
        l0 = geometry.transition_length(name, r["cant"], self.speed, r["a_lim"], r["f"], r["psi"])
        return geometry.family_curve(name, r["R"], r["cant"], l0, r["viennese_cg_height_m"]
                                     if name == "viennese" else None)

    def route(self, curve, s0: float = 1.5) -> geometry.Route:
        r = self.route_data
        return geometry.Route(curve, r["straight_length"], r["arc_length"], r["run_out"],
                              r["reverse"], r["cant_pivot"], s0)

    def fingerprint(self) -> str:
        """Hash of what decides an evaluation's record: route, vehicle and track files'
        contents, simulation, objective, conditions, the penalty tolerance and whether the
        contact code runs compiled (tcsim.jit; TCSIM_NO_JIT=1 or no numba: not). The rest of the
        optimizer section (i_lim, Powell options, weights) only changes which points are asked
        for, so a journal stays valid when they change."""
        data = {k: self.data[k] for k in ("route", "objective", "conditions")}
        # the Viennese bend's h_cg decides no evaluation's record (the optimizer's curves are
        # polynomials; a run of a curve is matched by the curve itself): journals stay valid
        data["route"] = {k: v for k, v in data["route"].items() if k != "viennese_cg_height_m"}
        # keys added with the robust objective count only when used: older journals stay valid
        data["objective"] = {k: v for k, v in data["objective"].items()
                             if not (k in _LATER_OBJECTIVE_KEYS and v == _LATER_OBJECTIVE_KEYS[k]
                                     and not self.cases)}
        if self.cases:
            data["cases"] = [dict(c.to_dict(), vehicle=_digest(c.vehicle_path, "vehicle"),
                                  track=_digest(c.track_path, "track")) for c in self.cases]
        # simulation settings as given (defaults left out): journals of earlier versions,
        # which kept only the given ones, stay valid
        defaults = SimulationSettings()
        data["simulation"] = {k: v for k, v in self.data["simulation"].items()
                              if getattr(defaults, k) != v}
        data["tolerance"] = self.data["optimizer"]["penalty"]["tolerance"]
        data["vehicle_file"] = _digest(self.vehicle_path, "vehicle")
        data["track_file"] = _digest(self.track_path, "track")
        if not jit.ENABLED:  # the interpreted hot path may differ in the last digits
            data["jit"] = False
        text = json.dumps(data, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def run(self, out_dir=None, workers: int = 1, progress=True) -> "runner.StudyResult":
        """Run the optimization: the initial curve's and the parabola's runs, the moving-penalty
        Powell search, the optimum's run. Nothing is written without ``out_dir``; with it, the
        result folder of tcsim.study.runner (a journal there is continued). ``progress``: True
        prints each progress line (with a progress bar on a terminal), False keeps quiet, None
        sends them to the logger ``tcsim.study``, a function is given each line
        (tcsim.study.progress). ``workers``
        processes run the cases of one evaluation side by side (a study without cases asks
        for one simulation at a time)."""
        _check_run_arguments("Study.run", out_dir, workers, progress)
        return runner.StudyRun(self, out_dir, progress, workers=workers).run()

    def resolved_yaml(self, **changes) -> str:
        """The study as it resolved (every default filled, SI units, speed and l0 fixed), as
        YAML that loads as a study; ``changes`` replace top-level keys."""
        header = (f"# resolved study '{self.name}' from {self.path}: every default filled, SI "
                  "units, speed and l0 fixed\n")
        return header + yaml.safe_dump(dict(self.data, **changes), sort_keys=False)


def _check_run_arguments(function, out_dir, workers, progress):
    path_argument(function, "out_dir", out_dir)
    count_argument(function, "workers", workers)
    callable_argument(function, "progress", progress)


@dataclass
class MultiStudy:
    """A study of several routes."""

    name: str
    path: Path
    output: Path
    studies: list
    warnings: list = field(default_factory=list)
    scheduler: str | None = None  # Dask scheduler address or "local"; None: local processes

    def run(self, out_dir=None, workers: int = 1, progress=True, scheduler=None) -> list:
        """Run every route (in ``workers`` processes, or on the Dask cluster at ``scheduler``,
        default the study's own); writes each route's folder and report.md/.csv under
        ``out_dir`` (default: the study's output); returns a StudyResult per route.
        ``progress`` as for :meth:`Study.run`."""
        _check_run_arguments("MultiStudy.run", out_dir, workers, progress)
        if scheduler is not None and not isinstance(scheduler, str):
            raise ArgumentError([("MultiStudy.run", "scheduler", "expected tcp://HOST:PORT, "
                                  f"'local' or None, got {type(scheduler).__name__}")])
        return runner.run_multi(self, workers=workers, progress=progress, scheduler=scheduler,
                                out_dir=out_dir)
