"""A validated study: its resolved data (SI units, every default filled), its typed sections
(objective, simulation, conditions, optimizer: built once, when the schema makes the Study),
what follows from it (route, curves, models, fingerprint) and :meth:`Study.run` (tcsim.run).
Made by tcsim.study.schema."""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import yaml

from tcsim import geometry, jit
from tcsim.model.parameters import parameter_files
from tcsim.objectives import Criterion, ObjectiveSettings
from tcsim.optimize import Conditions, PenaltySettings, PowellSettings
from tcsim.simulate import SimulationSettings
from tcsim.study import runner
from tcsim.study.cases import NO_CRITERION
from tcsim.study.errors import StudyError

# a vehicle file's top-level section that decides no run (only which speeds a study may ask
# for): left out of the digest, so that journals of files written before it stay valid
_NOT_DIGESTED = re.compile(rb"^service:[^\n]*\n(?:(?:[ #][^\n]*)?\n)*", re.MULTILINE)


def _digest(path: Path, kind: str) -> str:
    """sha256 of a parameter file's bytes and, after them, of each file it extends (a
    vehicle file's service section left out)."""
    h = hashlib.sha256()
    for file in parameter_files(path, kind):
        h.update(_NOT_DIGESTED.sub(b"", file.read_bytes()))
    return h.hexdigest()


_LATER_OBJECTIVE_KEYS = {"beyond_tc": None, "aggregate": "mean", "relative": False}  # defaults


@dataclass(frozen=True)
class StudyConditions:
    """A study's conditions section: IDZ, the curve's shape conditions (checked without a
    simulation), whether a derailed run is penalized, and EN 14363 safety as conditions."""

    idz: int
    shape: Conditions
    derailment: bool
    safety: bool


@dataclass(frozen=True)
class OptimizerSettings:
    """A study's optimizer section: the budget i_lim, Powell's first direction and options,
    and the moving penalty."""

    i_lim: int
    first_direction: str | None
    powell: PowellSettings
    penalty: PenaltySettings


def _typed(data: dict) -> dict:
    """The typed sections of resolved study data."""
    o, c, opt = data["objective"], data["conditions"], data["optimizer"]
    return {
        "objective": Criterion(o["criterion"],
                               ObjectiveSettings(**{f.name: o[f.name]
                                                    for f in fields(ObjectiveSettings)}),
                               o["beyond_tc"], o["aggregate"], o["relative"]),
        "simulation": SimulationSettings.from_dict(data["simulation"]),
        "conditions": StudyConditions(c["idz"], Conditions.from_section(c), c["derailment"],
                                      c["safety"]),
        "optimizer": OptimizerSettings(opt["i_lim"], opt["first_direction"],
                                       PowellSettings(**opt["powell"]),
                                       PenaltySettings(**opt["penalty"])),
    }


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
    # {dotted key: why it must be given} of a setting the study left to a default that does
    # not fit it (a fleet's Viennese-bend height): asking for what needs it raises StudyError
    unset: dict = field(default_factory=dict)
    # {file: parameters} of the vehicle and track files (the cases' too), as the schema read
    # them, each once; a file missing here is read when first asked for
    loaded: dict = field(default_factory=dict, repr=False)
    # the typed sections, from data
    objective: Criterion = field(init=False, repr=False)
    simulation: SimulationSettings = field(init=False, repr=False)
    conditions: StudyConditions = field(init=False, repr=False)
    optimizer: OptimizerSettings = field(init=False, repr=False)

    def __post_init__(self):
        if self.start is None:
            self.start = self.initial
        for name, value in _typed(self.data).items():
            setattr(self, name, value)
        self._fingerprint = None

    def models(self, vehicle_path: Path | None = None, track_path: Path | None = None) -> tuple:
        """(vehicle, track) parameter objects of the study's own files (or of a case's), each
        file read once."""
        from tcsim.model.parameters import load_track, load_vehicle
        for path, loader in ((vehicle_path or self.vehicle_path, load_vehicle),
                             (track_path or self.track_path, load_track)):
            if path not in self.loaded:
                self.loaded[path] = loader(path)
        return (self.loaded[vehicle_path or self.vehicle_path],
                self.loaded[track_path or self.track_path])

    @property
    def route_data(self) -> dict:
        return self.data["route"]

    @property
    def idz(self) -> int:
        return self.conditions.idz

    @property
    def band_curves(self) -> list:
        """The families of practice run across the speed band beside the study's curves."""
        return list(self.data["band_curves"])

    @property
    def criterion(self) -> str:
        """The objective's criterion's name."""
        return self.objective.name

    def criterion_for(self, case=None) -> Criterion | None:
        """The Criterion of a case (tcsim.study.cases.Case; None: the study's own): the case's
        own criterion and objective options where it sets them, else the study's; None for a
        case that only constrains (criterion none)."""
        if case is None or (not case.criterion and not case.options):
            return self.objective
        name = case.criterion or self.objective.name
        if name == NO_CRITERION:
            return None
        o = dict(self.objective.settings.to_dict(), beyond_tc=self.objective.beyond_tc,
                 **case.options)
        beyond_tc = o.pop("beyond_tc")
        return replace(self.objective, name=name, settings=ObjectiveSettings(**o),
                       beyond_tc=beyond_tc)

    def curve(self, x) -> geometry.TransitionCurve:
        """The polynomial of the study's degree, R, H and l0 with the free parameters x under
        its IDZ (what the optimizer varies)."""
        r = self.route_data
        return geometry.curve_from_parameters(x, r["degree"], r["R"], r["cant"], self.l0,
                                              self.idz)

    def parabola(self) -> geometry.TransitionCurve:
        """The 3rd-degree parabola at its own length from (4.4)-(4.5)."""
        r = self.route_data
        l0 = geometry.transition_length(3, r["cant"], self.speed, r["a_lim"], r["f"], r["psi"])
        return geometry.parabola(r["R"], r["cant"], l0)

    def family(self, name: str) -> geometry.FamilyCurve:
        """A family's curve (tcsim.geometry.families) at its own length from (4.4)-(4.5), with
        the multiplier of its cant ramp; the Viennese bend with route.viennese_cg_height_m."""
        r = self.route_data
        key = "route.viennese_cg_height_m"
        if name == "viennese" and key in self.unset:
            raise StudyError([(str(self.path), key, self.unset[key])])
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
        for, so a journal stays valid when they change. Computed once."""
        if self._fingerprint is None:
            self._fingerprint = self._hash()
        return self._fingerprint

    def _hash(self) -> str:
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

    def run(self, out_dir=None, workers: int = 1, progress=True, scheduler=None,
            max_evals=None) -> "runner.StudyResult":
        """tcsim.run(self, ...): the optimization; nothing is written without ``out_dir``."""
        return runner.run(self, out_dir, workers, scheduler, progress, max_evals)

    def resolved_yaml(self, **changes) -> str:
        """The study as it resolved (every default filled, SI units, speed and l0 fixed), as
        YAML that loads as a study; ``changes`` replace top-level keys."""
        header = (f"# resolved study '{self.name}' from {self.path}: every default filled, SI "
                  "units, speed and l0 fixed\n")
        return header + yaml.safe_dump(dict(self.data, **changes), sort_keys=False)


@dataclass
class MultiStudy:
    """A study of several routes."""

    name: str
    path: Path
    output: Path
    studies: list
    warnings: list = field(default_factory=list)
    scheduler: str | None = None  # Dask scheduler address or "local"; None: local processes

    def run(self, out_dir=None, workers: int = 1, progress=True, scheduler=None,
            max_evals=None) -> list:
        """tcsim.run(self, ...): every route; returns a StudyResult per route."""
        return runner.run(self, out_dir, workers, scheduler, progress, max_evals)
