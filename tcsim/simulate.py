"""One run of the vehicle along a route at constant speed: route + vehicle + track + speed ->
:class:`SimulationResult` (time series on a fixed sampling period, summary, status).

The run starts in the exact static equilibrium on the straight with the leading wheelset
``start_before_tc`` before the TC's start (the car sits still in that equilibrium on the rest of
the straight, so the straight before it need not be run), or, with ``start_before_tc=None``,
on a route that starts with its arc, or for a run that ends before the leading wheelset reaches
the TC, with the car body's centre at ``semi_wheelbase + start_margin`` from the route's start.
It ends when the body's centre is ``end_margin`` past the QF stretch (or at ``end_s``). It never raises for a run that derails or fails: the status says so.

Statuses: "ok"; "derailed" (flange climb: Nadal's Y/Q above its limit over ``derail_distance``;
wheel lift: Q below ``lift_fraction`` of its static value over ``derail_distance``; lateral
limit: a wheel more than ``lateral_limit`` beside its rail); "failed" (solver error, non-finite
numbers, wall-time limit).

Time series columns (SI; ``1L`` = leading wheelset, left wheel; wheelsets 1-2 of the 2-axle
car, 1-4 of a bogie vehicle, wheels 1L..2R or 1L..4R):
  t [s]; s [m], v [m/s]: the car body centre's arc position on the route and its speed along the
  track; body_y, body_vy, body_ay, body_jy: its lateral coordinate in the track frame at its own
  arc position and that coordinate's time derivatives (docs/conventions.md); body_y_plan,
  body_ay_plan, body_jy_plan: the same for its horizontal lateral coordinate square to the plan
  tangent (not turning with the cant: where the cant's slope has a kink, as at the ends of a
  parabolic TC, the canted-frame body_ay has a step change of its rate and body_jy a spike
  growing as the sampling period shrinks; the plan coordinate keeps a finite jerk); body_ay_felt,
  body_jy_felt: lateral specific force on a body-fixed accelerometer at the centre of mass
  (gravity included; positive to the body's left) and its time derivative; body_z, body_roll:
  height over the track plane and roll relative to the track [rad]; ws1_y, ws2_y, ...,
  ws1_ay, ...: wheelsets' lateral coordinates and accelerations relative to the track; ws1_z,
  ...: axle heights over the track plane; ws1_spin, ... [rad/s]: angular velocity about the
  axle; bogie1_y, bogie1_z, bogie1_ay, bogie1_roll, bogie1_yaw (and bogie2_*; bogie vehicles
  only): the bogie frames' centres of mass in the track frame at the pivots' arc positions and
  their roll and yaw relative to the track [rad]; Q*, Y*: per
  wheel, Q the force of the wheel on its rail along the track normal (down +), Y the lateral one
  towards the field side (outwards +), so a flange-climbing wheel has Y/Q > 0;
  xi_*, eta_*, spin_* [1/m], gamma_* [rad]: creepages and contact angle of the wheel's most
  loaded contact; gamma_max_*: largest contact angle in contact; ncontacts_*; rail_z_*,
  track_y_1, track_y_2, ... [m]: displacements of the track masses (vertical along b under each
  wheel, lateral along n under each wheelset; zero on a rigid track).
Derivatives of the relative coordinate are second-order central differences on the sampling
grid of a position interpolated with quintic Hermite polynomials from the solver's steps.
Contact quantities (Q, Y, creepages, angles) are averages over each sampling period.
"""

from __future__ import annotations

import contextvars
import json
import logging
import math
import os
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from tcsim import jit, timeseries, units
from tcsim.geometry import curve_record
from tcsim.model import wheel_rail as wr
from tcsim.model.parameters import GRAVITY, load_track, load_vehicle
from tcsim.atomic import ResultFileError, write_atomic
from tcsim.config import ArgumentError, Key, validate

SOLUTION_FILE = "solution.sol"  # Exudyn's solution file in a run's folder
# a function of (simulated time, end time) [s] that a run calls about every WATCH_PERIOD s of
# wall time from its post-step function: progress inside a run (tcsim.study.progress sets it
# in a thread while a task is open; a context variable, so other threads' runs are not seen)
WATCH = contextvars.ContextVar("tcsim_simulation_watch", default=None)
WATCH_PERIOD = 0.5  # [s] of wall time
SOLVERS = ("DOPRI5", "RK44", "RK67", "ExplicitMidpoint", "ExplicitEuler")


@dataclass(frozen=True)
class SimulationSettings:
    """Settings of a run (SI units).

    solver: Exudyn explicit solver (DOPRI5 with error control by default);
    absolute_tolerance, relative_tolerance: its error control on coordinates and velocities
    (1e-5: QF1 of Route 1 changes by 0.02 % when halved; the step is mostly held by the
    stability of the lateral track masses damped by the creep forces, about 0.62 ms);
    max_step, min_step [s]: step size bounds (a fixed step = max_step if adaptive is False);
    sampling_period [s]: of the time series;
    start_before_tc [m]: the leading wheelset starts this far before the TC (None: the whole
    straight is run; a state at the TC's start the same within 1e-9 m either way, tested; 5 m
    lets the solver's start-up settle before the TC: where the car hunts in the arc, QF1 still
    moves by a few per cent with this distance, e.g. Route 3's Bloss curve 1.208-1.257 m/s^3 for
    2-10 m, as with any other change of the integration);
    start_margin [m]: with start_before_tc None (or a route starting with its arc), the body
    centre starts this far beyond the semi-wheelbase from the route's start; end_margin [m]:
    run ends this far past the QF stretch; end_s [m]: or at this arc position of the body
    (None: QF stretch + end_margin);
    nadal_limit: Y/Q limit of flange climbing (None: Nadal's formula with a 70 deg flange and
    the vehicle's friction coefficient); derail_distance [m]; lift_fraction [-];
    lateral_limit [m]; wall_time_limit [s] (None: unlimited);
    write_solution: also write Exudyn's (binary) solution file into out_dir;
    compiled_suspension: the suspension's linear spring-dampers from the compiled user function
    (False: from Exudyn's connectors, the exact path, 10 % slower for the freight car; the same
    accelerations to 1e-9, tested for both vehicles);
    disturbance [m]: initial lateral displacement of the leading wheelset, body_lift [m]:
    of the car body along the track normal, out of the static equilibrium (for tests).
    """

    solver: str = "DOPRI5"
    adaptive: bool = True
    absolute_tolerance: float = 1e-5
    relative_tolerance: float = 1e-5
    max_step: float = 2e-3
    min_step: float = 1e-8
    sampling_period: float = 2.5e-3
    start_before_tc: float | None = 5.0
    start_margin: float = 1.0
    end_margin: float = 2.0
    end_s: float | None = None
    nadal_limit: float | None = None
    derail_distance: float = 2.0
    lift_fraction: float = 0.05
    lateral_limit: float = 0.03
    wall_time_limit: float | None = None
    write_solution: bool = False
    compiled_suspension: bool = True
    disturbance: float = 0.0
    body_lift: float = 0.0

    def __post_init__(self):
        validate(self, SIMULATION_KEYS)  # each field's type and range, as a study file's
        if self.min_step > self.max_step:
            raise ValueError("SimulationSettings.min_step must not exceed max_step")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "SimulationSettings":
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"unknown SimulationSettings field(s): {', '.join(sorted(unknown))}")
        return cls(**d)


def _key(name, doc, unit="", nullable=None, **limits):
    """A simulation key: its default is SimulationSettings' own (the key table holds the
    unit, range and meaning, the dataclass the default: each declared once); nullable: null
    is a value (default: where the default is null)."""
    default = _DEFAULTS[name]
    kind = SOLVERS if name == "solver" else type(default) if default is not None else float
    return Key(kind, default, doc, unit, nullable=default is None if nullable is None
               else nullable, **limits)


_DEFAULTS = {f.name: f.default for f in fields(SimulationSettings)}
# the keys of SimulationSettings (the study files' simulation section): default, unit, range
SIMULATION_KEYS = {
    "solver": _key("solver", "Exudyn's explicit solver (DOPRI5: with error control)"),
    "adaptive": _key("adaptive", "adaptive step size (false: fixed step max_step)"),
    "absolute_tolerance": _key("absolute_tolerance", "error control on coordinates and "
                               "velocities", "-", lo=0.0, lo_open=True),
    "relative_tolerance": _key("relative_tolerance", "relative error control", "-",
                               lo=0.0, lo_open=True),
    "max_step": _key("max_step", "largest step", "s", lo=0.0, hi=0.1, lo_open=True),
    "min_step": _key("min_step", "smallest step", "s", lo=0.0, hi=0.1, lo_open=True),
    "sampling_period": _key("sampling_period", "sampling period of the time series", "s",
                            lo=0.0, hi=0.1, lo_open=True),
    "start_before_tc": _key("start_before_tc", "the leading wheelset starts this far before "
                            "the TC, in the exact static equilibrium; null: the whole "
                            "straight is run", "m", nullable=True, lo=0.0),
    "start_margin": _key("start_margin", "with start_before_tc null (or a route starting "
                         "with its arc): the car body starts this far beyond the "
                         "semi-wheelbase from the route's start", "m", lo=0.0),
    "end_margin": _key("end_margin", "the run ends this far past the QF stretch", "m",
                       lo=0.0),
    "end_s": _key("end_s", "or at this arc position of the car body; null: QF stretch + "
                  "end_margin", "m", lo=0.0),
    "nadal_limit": _key("nadal_limit", "Y/Q limit of flange climbing; null: Nadal's "
                        "formula, 70 deg flange, the vehicle's friction", "-", lo=0.0,
                        lo_open=True),
    "derail_distance": _key("derail_distance", "distance a derailment criterion must hold",
                            "m", lo=0.0, lo_open=True),
    "lift_fraction": _key("lift_fraction", "wheel lift: Q below this part of the static Q",
                          "-", lo=0.0, hi=1.0, lo_open=True),
    "lateral_limit": _key("lateral_limit", "derailed when a wheel is this far beside its "
                          "rail", "m", lo=0.0, lo_open=True),
    "wall_time_limit": _key("wall_time_limit", "a run taking longer fails; null: no limit",
                            "s", lo=0.0, lo_open=True),
    "write_solution": _key("write_solution", "also write Exudyn's solution file (the "
                           "reference runs of a study always do)"),
    "compiled_suspension": _key("compiled_suspension", "the primary suspension's forces "
                                "from the compiled user function (false: from Exudyn's "
                                "connectors, the exact path, 10 % slower)"),
    "disturbance": _key("disturbance", "initial lateral displacement of the leading "
                        "wheelset", "m", lo=-0.02, hi=0.02),
    "body_lift": _key("body_lift", "initial lift of the car body out of its static "
                      "equilibrium", "m", lo=-0.05, hi=0.05),
}


@dataclass
class SimulationResult:
    """status, reason, timeseries (column -> array), summary (dict, as in summary.json)."""

    status: str
    reason: str
    timeseries: dict
    summary: dict

    def __repr__(self):
        n = len(next(iter(self.timeseries.values()))) if self.timeseries else 0
        span = (f", t {self.timeseries['t'][0]:.3g}-{self.timeseries['t'][-1]:.3g} s"
                if n and "t" in self.timeseries else "")
        qf = self.summary.get("QF1")
        return (f"SimulationResult(status={self.status!r}"
                + (f", reason={self.reason!r}" if self.reason else "")
                + f", {len(self.timeseries)} columns x {n} samples{span}"
                + (f", QF1={qf:.5g} m/s^3" if isinstance(qf, (int, float)) else "") + ")")

    def to_dataframe(self):
        """The time series as a pandas DataFrame (one column per series, SI units); the units
        are in ``frame.attrs["units"]`` ({column: unit}), status and reason in ``frame.attrs``.
        Needs pandas (``pip install pandas``)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("SimulationResult.to_dataframe needs pandas: pip install pandas") from None
        frame = pd.DataFrame({k: np.asarray(v, dtype=float) for k, v in self.timeseries.items()})
        frame.attrs.update(units={k: timeseries.unit(k) for k in self.timeseries},
                           status=self.status, reason=self.reason)
        return frame

    def save(self, folder):
        """Write timeseries.csv with its units file (tcsim.timeseries) and summary.json into
        folder (created)."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        if self.timeseries:
            timeseries.write(folder / timeseries.FILENAME, self.timeseries)
        write_atomic(folder / "summary.json", json.dumps(self.summary, indent=2, default=_json))

    @classmethod
    def load(cls, folder) -> "SimulationResult":
        """The result a run folder holds (written by :meth:`save`); raises FileNotFoundError
        for a folder that holds none (saying which folders do) and ResultFileError for a
        damaged summary.json or timeseries.csv."""
        if not isinstance(folder, (str, os.PathLike)):
            raise ArgumentError([("SimulationResult.load", "folder", "expected a run folder "
                                  f"(str or os.PathLike), got {type(folder).__name__}")])
        folder = Path(folder)
        if not (folder / "summary.json").is_file():
            raise FileNotFoundError(f"{folder}: no summary.json: not a run folder; "
                                    + _run_folders(folder))
        try:
            summary = json.loads((folder / "summary.json").read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            summary = exc
        if not isinstance(summary, dict) or not isinstance(summary.get("status"), str):
            raise ResultFileError(f"{folder / 'summary.json'}: not a run's summary (a JSON "
                                  "object with its status); simulate the run again")
        ts_path = folder / timeseries.FILENAME
        series = timeseries.read(ts_path) if ts_path.exists() else {}
        return cls(summary["status"], summary.get("reason", ""), series, summary)


def _run_folders(folder: Path) -> str:
    """Where the run folders below a folder (a study's result folder: runs/<label>/, a
    multi-case study's runs/<label>/<case>/; a run of several cases: one per case) are."""
    found = sorted({p.parent for depth in ("*", "*/*", "*/*/*")
                    for p in folder.glob(f"{depth}/summary.json")})
    if found:
        return "the run folders below it: " + ", ".join(
            str(p) for p in found[:10]) + (" ..." if len(found) > 10 else "")
    return "a run folder holds summary.json and timeseries.csv (simulate(..., out_dir=...))"


def _json(x):
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return str(x)


class _Monitor:
    """Post-step recorder and derailment watch (the contact object's diagnostics hold the
    accepted state: the solver's last right-hand side of a step is at its end)."""

    def __init__(self, system, settings, nadal, q0_wheel):
        self.system, self.settings = system, settings
        self.nadal, self.q0_wheel = nadal, q0_wheel
        self.t, self.q, self.v, self.a, self.diag = [], [], [], [], []
        self.climb = np.zeros(len(system.wheel_names))
        self.lift = np.zeros(len(system.wheel_names))
        self.status, self.reason = "ok", ""
        self.wall0 = time.perf_counter()
        self.seconds = 0.0                  # wall time spent here [s]
        self.watch, self.t_end, self.watched = WATCH.get(), 0.0, self.wall0

    def record(self, mbs, t):
        start = time.perf_counter()
        ok = self._record(mbs, t)
        if self.watch is not None and start - self.watched > WATCH_PERIOD:
            self.watched = start
            self.watch(t, self.t_end)
        self.seconds += time.perf_counter() - start
        return ok

    def _record(self, mbs, t):
        sysd = mbs.systemData
        q, v = self.system.object_state(np.asarray(sysd.GetODE2Coordinates()),
                                        np.asarray(sysd.GetODE2Coordinates_t()))
        a = np.asarray(sysd.GetODE2Coordinates_tt())[self.system.index]
        if self.t and abs(self.system.last_time - t) > 1e-12:
            self.system.evaluate(t, q, v)   # diagnostics of exactly this state
        d = self.system.diag
        ds = self.system.speed * (t - self.t[-1]) if self.t else 0.0   # distance of the step
        self.t.append(t)
        self.q.append(q)
        self.v.append(v)
        self.a.append(a)
        self.diag.append(d.copy())
        return self._check(t, q, v, d, ds)

    def _check(self, t, q, v, d, ds):
        s = self.settings
        outcome, k = wr.watch(q, v, d, self.climb, self.lift, ds, self.nadal,
                              s.lift_fraction * self.q0_wheel, s.derail_distance,
                              s.lateral_limit)
        if outcome != wr.WATCH_OK:
            where = f"(t = {t:.3f} s, s = {d[self.system.summary_row, 0]:.2f} m)"
            name = self.system.wheel_names[k]
            if outcome == wr.WATCH_NON_FINITE:
                return self._stop("failed", f"non-finite state at t = {t:.4f} s")
            if outcome == wr.WATCH_CLIMB:
                return self._stop("derailed", f"flange climb on wheel {name}: Y/Q > "
                                  f"{self.nadal:.3f} over {s.derail_distance} m {where}")
            if outcome == wr.WATCH_LIFT:
                return self._stop("derailed", f"wheel lift on wheel {name}: Q < "
                                  f"{s.lift_fraction:g} Q0 over {s.derail_distance} m {where}")
            return self._stop("derailed", f"lateral limit on wheel {name}: "
                              f"{d[k, wr.D_DY] * 1e3:.1f} mm beside its rail {where}")
        if s.wall_time_limit is not None and time.perf_counter() - self.wall0 > s.wall_time_limit:
            return self._stop("failed", f"wall-time limit of {s.wall_time_limit} s reached at "
                              f"t = {t:.3f} s")
        return True

    def _stop(self, status, reason):
        self.status, self.reason = status, reason
        return False


def run_span(route, vehicle, settings) -> tuple[float, float]:
    """(s_start, s_end) [m]: where the car body's centre starts and ends a run on the route;
    raises ValueError when the route is too short for the vehicle and settings (a check that
    needs no simulation, so a study makes it before it writes anything)."""
    a = vehicle.semi_wheelbase
    s_start = a + settings.start_margin
    s_end = route.qf_stretch[1] + settings.end_margin if settings.end_s is None else settings.end_s
    s_end = min(s_end, route.length - a - 1e-3)
    qf_end = route.qf_stretch[1]
    if settings.end_s is None and not route.reverse and s_end < qf_end:
        need = route.run_out + qf_end - s_end + 1e-3
        raise ValueError(f"route too short for the vehicle: its leading wheelset, {a:.2f} m ahead "
                         f"of the body's centre, leaves the route before the body reaches the QF "
                         f"stretch's end at s = {qf_end:.2f} m (route.run_out at least "
                         f"{math.ceil(need * 10) / 10:g} m)")
    if (settings.start_before_tc is not None and not route.reverse
            and s_end > route.tc_start - a):            # the run reaches the TC
        s_start = max(s_start, route.tc_start - a - settings.start_before_tc)
    if not s_end > s_start:
        raise ValueError(f"route too short: the body would run from s = {s_start:.2f} m to "
                         f"{s_end:.2f} m")
    return s_start, s_end


@dataclass(frozen=True)
class Scenario:
    """One simulation's inputs: the route (tcsim.geometry.Route), the vehicle and the track
    (parameter objects from load_vehicle / load_track, or their YAML files or built-in names),
    the speed [m/s] held along the route and the SimulationSettings (or a dict of its fields;
    None: the defaults). ``simulate(scenario)`` runs it."""

    route: object
    vehicle: object
    track: object
    speed: float
    settings: object = None


def simulate(route, vehicle=None, track=None, speed=None, settings=None,
             out_dir=None) -> SimulationResult:
    """Run the vehicle along the route at constant speed [m/s]; see the module docstring.

    ``simulate(scenario, out_dir=None)`` with a :class:`Scenario`, or with its parts:
    ``simulate(route, vehicle, track, speed, settings=None, out_dir=None)``; vehicle, track:
    parameter objects from load_vehicle / load_track, or paths of their YAML files; settings:
    SimulationSettings or a dict of its fields; out_dir: folder for timeseries.csv,
    summary.json (and the solution file if settings ask for it), or None.
    """
    if isinstance(route, Scenario):
        given = [name for name, value in (("vehicle", vehicle), ("track", track),
                                          ("speed", speed), ("settings", settings))
                 if value is not None]
        if given:
            raise ArgumentError([("simulate", given[0], "a Scenario holds it: give "
                                  "simulate(scenario, out_dir=...) or the parts, not both")])
        route, vehicle, track, speed, settings = (route.route, route.vehicle, route.track,
                                                  route.speed, route.settings)
    missing = [name for name, value in (("vehicle", vehicle), ("track", track), ("speed", speed))
               if value is None]
    if missing:
        raise ArgumentError([("simulate", missing[0], "missing: give a Scenario, or the route, "
                              "vehicle, track and speed [m/s]")])
    if isinstance(speed, bool) or not isinstance(speed, (int, float, np.number)):
        raise ArgumentError([("simulate", "speed", f"expected a number [m/s], got "
                              f"{type(speed).__name__}")])
    from tcsim.model.assembly import VehicleTrackSystem  # imports Exudyn
    if jit.compilation_pending():
        logging.getLogger("tcsim").info(jit.compilation_notice())

    import exudyn as exu

    wall0 = time.perf_counter()
    if settings is None:
        settings = SimulationSettings()
    elif isinstance(settings, dict):
        settings = SimulationSettings.from_dict(settings)
    vehicle, track = load_vehicle(vehicle), load_track(track)
    s_start, s_end = run_span(route, vehicle, settings)
    t_end = (s_end - s_start) / speed
    summary = dict(status="failed", reason="", simulated_time=0.0, wall_time=0.0, QF1=None,
                   QF2=None, speed=float(speed), speed_kmh=units.kmh(float(speed)),
                   vehicle=vehicle.name, track=track.name, route=_route_info(route),
                   settings=asdict(settings), s_start=s_start, s_end=s_end)
    if not speed > 0:
        raise ValueError(f"speed must be > 0 m/s, got {speed!r}")
    try:
        system = VehicleTrackSystem(route, vehicle, track, speed, s_start, settings.disturbance,
                                    settings.body_lift, settings.compiled_suspension)
    except (RuntimeError, ArithmeticError) as error:  # no static equilibrium, numerics
        summary.update(reason=f"set-up failed: {error}", wall_time=time.perf_counter() - wall0)
        result = SimulationResult("failed", summary["reason"], {}, summary)
        if out_dir is not None:
            result.save(out_dir)
        return result
    nadal = settings.nadal_limit
    if nadal is None:
        from tcsim.contact.derailment import nadal_limit
        nadal = float(nadal_limit(math.radians(70.0), vehicle.friction))
    monitor = _Monitor(system, settings, nadal, vehicle.static_wheel_load)
    monitor.t_end = t_end
    mbs = system.mbs
    mbs.SetPostStepUserFunction(monitor.record)
    sim = exu.SimulationSettings()
    ti = sim.timeIntegration
    ti.solverType = getattr(exu.DynamicSolverType, settings.solver)
    ti.endTime = t_end
    ti.numberOfSteps = max(1, int(math.ceil(t_end / settings.max_step)))
    ti.automaticStepSize = bool(settings.adaptive)
    ti.absoluteTolerance = settings.absolute_tolerance
    ti.relativeTolerance = settings.relative_tolerance
    ti.minimumStepSize = settings.min_step
    ti.verboseMode = 0
    # DOPRI5's last stage is the end-of-step state (FSAL): no extra evaluation for accelerations
    # (QF1 of Route 1 the same to 5e-5, 13 % fewer contact evaluations)
    ti.explicit.computeEndOfStepAccelerations = settings.solver != "DOPRI5"
    sim.solution.sensors.writePeriod = 1e9
    sim.solution.file.write = bool(settings.write_solution and out_dir is not None)
    if sim.solution.file.write:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        sim.solution.file.binary = True
        # written under a temporary name, renamed when the solver returns: a killed run
        # leaves no solution file that looks complete
        sim.solution.file.name = str(Path(out_dir) / (SOLUTION_FILE + ".part"))
        sim.solution.file.writePeriod = settings.sampling_period
    sim.solution.solverInformationFileName = ""
    t_solve = time.perf_counter()
    printing = exu.config.printToConsole
    exu.config.printToConsole = False  # Exudyn's notes (allocation counts, failure banners)
    try:
        mbs.SolveDynamic(sim)
    except Exception as error:  # solver trouble (step size, user function): a status
        if monitor.status == "ok":
            monitor.status, monitor.reason = "failed", f"solver error: {str(error).strip()[:300]}"
    finally:
        exu.config.printToConsole = printing
    if sim.solution.file.write and Path(sim.solution.file.name).exists():
        os.replace(sim.solution.file.name, Path(out_dir) / SOLUTION_FILE)
    solve_wall = time.perf_counter() - t_solve
    if monitor.status == "ok" and (not monitor.t or monitor.t[-1] < t_end - 1e-9):
        monitor.status, monitor.reason = "failed", "solver stopped before the end time"
    series = _timeseries(system, monitor, settings.sampling_period) if len(monitor.t) > 3 else {}
    status, reason = monitor.status, monitor.reason
    if status == "ok" and series:
        s_a, s_b = route.qf_stretch
        if series["s"][0] <= s_a and series["s"][-1] >= s_b:
            from tcsim.objectives import ObjectiveSettings, quality_function
            summary["QF1"] = quality_function(series, route, "QF1")
            summary["QF2"] = quality_function(series, route, "QF2")
            summary["objective_settings"] = ObjectiveSettings().to_dict()
        else:
            summary["qf_note"] = "the run does not cover the QF stretch: QF1, QF2 not taken"
    summary.update(
        status=status, reason=reason,
        simulated_time=float(monitor.t[-1]) if monitor.t else 0.0,
        wall_time=time.perf_counter() - wall0, solve_wall_time=solve_wall,
        contact_time=system.contact_time, contact_evaluations=system.evaluations,
        contact_repeated=system.repeated,
        monitor_time=monitor.seconds,
        steps=max(len(monitor.t) - 1, 0), nadal_limit=nadal,
        static_wheel_loads=system.static_wheel_loads.tolist(),
        static_rail_deflection=system.static_rail_deflection)
    if series:
        for wheel in system.wheel_names:
            q = series["Q" + wheel]
            summary[f"max_YQ_{wheel}"] = float(np.max(series["Y" + wheel] / np.maximum(q, 1.0)))
        # the felt (accelerometer) peak is the one a passenger and the criteria see; the
        # relative (canted-frame) one holds the frame's spikes at ramp kinks, named as such
        for measure, column in (("felt", "body_ay_felt"), ("relative", "body_ay")):
            summary[f"body_ay_{measure}_max_abs"] = float(np.max(np.abs(series[column])))
    # EN 14363 running-safety indicators beside their limits (tcsim.safety); not of a failed
    # run or one that went backwards, whose last states are garbage
    if series and status != "failed" and np.all(np.diff(series["s"]) > 0):
        from tcsim.safety import safety_indicators
        summary.update(safety_indicators(series, vehicle.static_wheel_load,
                                         vehicle.track_shift_alpha, route.curve.R))
    summary["units"] = summary_units(summary)
    # Exudyn keeps the system's memory (about 7 MB a run) until its container is reset
    system.SC.Reset()
    result = SimulationResult(status, reason, series, summary)
    if out_dir is not None:
        result.save(out_dir)
    return result


# (pattern of summary.json's number keys, unit), first match wins
_SUMMARY_UNITS = (
    (r"QF[12]", "m/s^3"), (r".*_time", "s"), (r"speed", "m/s"), (r"speed_kmh", "km/h"),
    (r"s_(start|end)|.*_s", "m"), (r"static_wheel_loads", "N"), (r"static_rail_deflection", "m"),
    (r"body_ay_.*_max_abs", "m/s^2"), (r".*_kN", "kN"),
    (r"contact_(evaluations|repeated)|steps|nadal_limit|max_YQ_.*|YQ_(max|limit)|dQ_Q_.*"
     r"|sumY_wheelset", "-"),
)


def summary_units(summary: dict) -> dict:
    """{key: unit} of summary.json's numbers (``-`` for a ratio or a count)."""
    units = {}
    for key, value in summary.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, list)):
            continue
        units[key] = timeseries.unit(key, _SUMMARY_UNITS)
    return units


def _route_info(route):
    return dict(curve_record(route.curve), length=route.length, tc_start=route.tc_start,
                tc_end=route.tc_end, qf_stretch=list(route.qf_stretch), reverse=route.reverse)


def _hermite5(t, tk, p, v, a):
    """Quintic Hermite interpolation of p(t) (rows at tk, with derivatives v, a) at t, and its
    first and second derivatives."""
    i = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, len(tk) - 2)
    h = (tk[i + 1] - tk[i])[:, None]
    u = ((t - tk[i]) / h[:, 0])[:, None]
    p0, p1, v0, v1, a0, a1 = p[i], p[i + 1], v[i] * h, v[i + 1] * h, a[i] * h**2, a[i + 1] * h**2
    # basis on [0, 1]: value, first and second derivative
    u2, u3, u4, u5 = u**2, u**3, u**4, u**5
    H = [1 - 10 * u3 + 15 * u4 - 6 * u5, u - 6 * u3 + 8 * u4 - 3 * u5,
         0.5 * (u2 - 3 * u3 + 3 * u4 - u5), 10 * u3 - 15 * u4 + 6 * u5,
         -4 * u3 + 7 * u4 - 3 * u5, 0.5 * (u3 - 2 * u4 + u5)]
    dH = [-30 * u2 + 60 * u3 - 30 * u4, 1 - 18 * u2 + 32 * u3 - 15 * u4,
          0.5 * (2 * u - 9 * u2 + 12 * u3 - 5 * u4), 30 * u2 - 60 * u3 + 30 * u4,
          -12 * u2 + 28 * u3 - 15 * u4, 0.5 * (3 * u2 - 8 * u3 + 5 * u4)]
    ddH = [-60 * u + 180 * u2 - 120 * u3, -36 * u + 96 * u2 - 60 * u3,
           0.5 * (2 - 18 * u + 36 * u2 - 20 * u3), 60 * u - 180 * u2 + 120 * u3,
           -24 * u + 84 * u2 - 60 * u3, 0.5 * (6 * u - 24 * u2 + 20 * u3)]
    order = (p0, v0, a0, p1, v1, a1)
    val = sum(b * c for b, c in zip(H, order))
    d1 = sum(b * c for b, c in zip(dH, order)) / h
    d2 = sum(b * c for b, c in zip(ddH, order)) / h**2
    return val, d1, d2


def _relative(route, p, s_guess):
    """Arc position s of points p (n, 3), their lateral and normal coordinates in the track
    frame there, and the frame."""
    s = np.clip(s_guess, 0.0, route.length)
    for _ in range(3):
        f = route.frame(s)
        s = np.clip(s + np.einsum("ij,ij->i", f.tangent, p - f.position), 0.0, route.length)
    f = route.frame(s)
    d = p - f.position
    return s, np.einsum("ij,ij->i", f.lateral, d), np.einsum("ij,ij->i", f.normal, d), f


def _plan_lateral(f, p):
    """Horizontal lateral coordinate of points p from the centre line, square to the plan
    tangent (does not turn with the cant)."""
    t = f.tangent
    n_h = np.stack([-t[:, 1], t[:, 0], np.zeros(len(t))], axis=1)
    n_h /= np.linalg.norm(n_h, axis=1)[:, None]
    return np.einsum("ij,ij->i", n_h, p - f.position)


def _timeseries(system, mon, dt):
    tk = np.asarray(mon.t)
    keep = np.concatenate(([True], np.diff(tk) > 1e-12))
    tk = tk[keep]
    q, v, a = (np.asarray(x)[keep] for x in (mon.q, mon.v, mon.a))
    diag = np.asarray(mon.diag)[keep]
    row = system.summary_row
    t = np.arange(0.0, tk[-1] + 1e-12, dt)
    route = system.route
    out = {"t": t}
    # car body: position by quintic Hermite; felt specific force from its acceleration
    p, pv, pa = _hermite5(t, tk, q[:, 0:3], v[:, 0:3], a[:, 0:3])
    s_guess = np.interp(t, tk, diag[:, row, 0])
    s, y, z, f = _relative(route, p, s_guess)
    out["s"] = s
    out["v"] = np.einsum("ij,ij->i", f.tangent, pv)
    out["body_y"] = y
    out["body_vy"] = np.gradient(y, t, edge_order=2)
    out["body_ay"] = np.gradient(out["body_vy"], t, edge_order=2)
    out["body_jy"] = np.gradient(out["body_ay"], t, edge_order=2)
    out["body_y_plan"] = _plan_lateral(f, p)
    out["body_ay_plan"] = _second_derivative(out["body_y_plan"], t)
    out["body_jy_plan"] = np.gradient(out["body_ay_plan"], t, edge_order=2)
    rot = np.stack([np.interp(t, tk, q[:, 3 + k]) for k in range(3)], axis=1)
    A = np.array([wr.rotation_vector_matrix(*r) for r in rot])
    specific = pa - np.array([0.0, 0.0, -GRAVITY])
    out["body_ay_felt"] = np.einsum("ij,ij->i", A[:, :, 1], specific)
    out["body_jy_felt"] = np.gradient(out["body_ay_felt"], t, edge_order=2)
    out["body_z"] = z
    out["body_roll"] = np.arcsin(np.clip(np.einsum("ij,ij->i", A[:, :, 1], f.normal), -1, 1))
    for j in range(1, system.wheelsets + 1):
        o = 6 * j
        pw, _, _ = _hermite5(t, tk, q[:, o:o + 3], v[:, o:o + 3], a[:, o:o + 3])
        _, yw, zw, _ = _relative(route, pw, np.interp(t, tk, diag[:, row, 1 + j]))
        out[f"ws{j}_y"] = yw
        out[f"ws{j}_z"] = zw
        out[f"ws{j}_ay"] = _second_derivative(yw, t)
        out[f"ws{j}_spin"] = np.interp(t, tk, v[:, o + 4])
    # contact quantities vibrate faster than the sampling (wheelset and rail masses on the
    # Hertzian springs): averages over each sampling period, not point samples (no aliasing)
    names = system.wheel_names
    for label, col in (("Q", wr.D_Q), ("Y", wr.D_Y)):
        for k, name in enumerate(names):
            out[f"{label}{name}"] = _box_average(t, tk, diag[:, k, col])
    for label, col in (("xi", wr.D_XI), ("eta", wr.D_ETA), ("spin", wr.D_SPIN),
                       ("gamma", wr.D_GAMMA), ("gamma_max", wr.D_GAMMA_MAX),
                       ("ncontacts", wr.D_CONTACTS), ("dy", wr.D_DY)):
        for k, name in enumerate(names):
            out[f"{label}_{name}"] = _box_average(t, tk, diag[:, k, col])
    out["speed_force"] = _box_average(t, tk, diag[:, row, 1])
    track = [f"{kind}_{j}{side}" for j in range(1, system.wheelsets + 1)
             for kind, side in (("rail_z", "L"), ("rail_z", "R"), ("track_y", ""))]
    for k, name in enumerate(track):
        if system.flexible:
            out[name] = np.interp(t, tk, q[:, system.track_base + k])
        elif system.massless:    # from the quasi-static balances, in the wheels' rows
            j, side = divmod(k, 3)
            field = wr.D_RAIL_Y if side == 2 else wr.D_RAIL_Z
            out[name] = np.interp(t, tk, diag[:, 2 * j + min(side, 1), field])
        else:
            out[name] = np.zeros_like(t)
    for k in range(system.bogies):
        _bogie_frame(out, f"bogie{k + 1}", route, t, tk, q, v, a, 6 * (1 + system.wheelsets + k),
                     s_guess + system.vehicle.bogie.pivot_semi_distance * (1 - 2 * k))
    return out


def _bogie_frame(out, name, route, t, tk, q, v, a, o, s_guess):
    """A bogie frame's columns: lateral and vertical coordinates of its centre of mass in the
    track frame [m] and its lateral acceleration [m/s^2], roll and yaw relative to the track
    [rad]."""
    p, _, _ = _hermite5(t, tk, q[:, o:o + 3], v[:, o:o + 3], a[:, o:o + 3])
    _, y, z, f = _relative(route, p, s_guess)
    out[f"{name}_y"] = y
    out[f"{name}_z"] = z
    out[f"{name}_ay"] = _second_derivative(y, t)
    rot = np.stack([np.interp(t, tk, q[:, o + 3 + k]) for k in range(3)], axis=1)
    A = np.array([wr.rotation_vector_matrix(*r) for r in rot])
    out[f"{name}_roll"] = np.arcsin(np.clip(np.einsum("ij,ij->i", A[:, :, 1], f.normal), -1, 1))
    out[f"{name}_yaw"] = np.arcsin(np.clip(-np.einsum("ij,ij->i", A[:, :, 1], f.tangent), -1, 1))


def _second_derivative(x, t):
    return np.gradient(np.gradient(x, t, edge_order=2), t, edge_order=2)


def _box_average(t, tk, x):
    """Mean of x (given at the steps tk, linear between them) over [t - dt/2, t + dt/2] at each
    sample t (windows clipped to the run)."""
    integral = np.concatenate(([0.0], np.cumsum(0.5 * (x[1:] + x[:-1]) * np.diff(tk))))
    half = 0.5 * (t[1] - t[0]) if len(t) > 1 else 0.0
    lo, hi = np.maximum(t - half, tk[0]), np.minimum(t + half, tk[-1])
    width = hi - lo
    inside = width > 0
    mean = (np.interp(hi, tk, integral) - np.interp(lo, tk, integral)) / np.where(inside, width, 1)
    return np.where(inside, mean, np.interp(t, tk, x))
