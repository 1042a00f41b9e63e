"""The cases of a multi-case (robust) objective: one curve judged at several speeds or set-ups.

A study may list ``cases:``; each case is a speed (``speed_kmh``) or an unbalanced lateral
acceleration (``a_lim``, the speed then follows from the speed formula for the route's R and
H), optionally its own vehicle or track file (a path relative to the study file, or a built-in
name such as ``variants/friction_0.2``) and a weight. The curve, and so the TC's length, stays
that of the route's own speed (its design speed); only the running conditions change. The
criterion of one evaluation is the weighted mean of the cases' values or their maximum
(``objective.aggregate``). A case that derails or fails makes the whole evaluation fail: a
curve is a design only if every train it is meant for passes it.

A fleet (tcsim.study.fleet) mixes vehicles at their own speeds: a case may give its own
``criterion`` (and ``objective`` options of the QF criteria) or ``none`` (it enters no
aggregate: only its conditions count), and ``safety``, its runs' EN 14363 indicators as
conditions of the moving penalty (each condition's worst case counts). A case above its
vehicle's ``service.max_speed_kmh`` is refused.

    cases:
      - {speed_kmh: 80}
      - {speed_kmh: 87.33, weight: 2}
      - {a_lim: 0.6, vehicle: my_car.yaml}
      - {speed_kmh: 140, vehicle: passenger_coach, criterion: PCT_standing}
      - {speed_kmh: 60, criterion: none, safety: true}
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from tcsim import builtin, geometry
from tcsim.config import NAME_CHARACTERS, Key, brief, check, name_problem, range_text
from tcsim.objectives import BEYOND_TC, NAMED_CRITERIA, OBJECTIVE_KEYS
from tcsim.units import kmh, ms

AGGREGATES = ("mean", "max")
NO_CRITERION = "none"  # a case's criterion: it enters no aggregate, only its conditions count
MAX_CASES = 10_000  # cases of a study
# plausible speeds of a railway vehicle [km/h]: a route's and a case's speed_kmh, --speed
SPEED_KMH = (2.0, 430.0)

CASE_KEYS = {
    "name": Key(str, None, "the case's label, the name of its run folders (journal, tables): "
                f"{NAME_CHARACTERS}; default v<speed>", nullable=True),
    "speed_kmh": Key(float, None, "the case's speed; or a_lim", "km/h", *SPEED_KMH,
                     nullable=True),
    "a_lim": Key(float, None, "or the unbalanced lateral acceleration whose formula speed "
                 "(route R and H) the case runs at", "m/s^2", -1.5, 2.0, nullable=True),
    "vehicle": Key(str, None, "the case's vehicle file (relative to the study file) or a "
                   "built-in name; null: the study's", nullable=True),
    "track": Key(str, None, "the case's track file or a built-in name; null: the study's",
                 nullable=True),
    "weight": Key(float, 1.0, "weight in the mean (aggregate: mean)", "-", 0.0, 1e6),
    "criterion": Key((*NAMED_CRITERIA, NO_CRITERION), None, "the case's own criterion (e.g. "
                     "P_CT for a coach, QF1 for a freight car); none: the case enters no "
                     "aggregate, only its conditions (safety) count; null: the study's",
                     nullable=True),
    # the study's objective options a case may set for itself (null: the study's)
    "objective": {key: replace(spec, default=None, nullable=True,
                               doc=f"{spec.doc}; null: the study's objective.{key}")
                  for key, spec in {**OBJECTIVE_KEYS, "beyond_tc": BEYOND_TC}.items()},
    "safety": Key(bool, None, "EN 14363 running safety (Y/Q, track shift force, wheel "
                  "unloading) as conditions of this case's runs; null: conditions.safety",
                  nullable=True),
}


@dataclass(frozen=True)
class Case:
    """One running condition of a robust objective: speed [m/s], vehicle and track files, the
    weight of its value in the mean, and where the case sets them its own criterion (``none``:
    it only constrains), that criterion's options ({key of objective: value}) and whether its
    runs' running safety is a condition (None: the study's settings)."""

    name: str
    speed: float
    vehicle_path: Path
    track_path: Path
    weight: float = 1.0
    criterion: str | None = None
    options: dict = field(default_factory=dict)
    safety: bool | None = None

    @property
    def speed_kmh(self) -> float:
        return kmh(self.speed)

    @property
    def counts(self) -> bool:
        """The case's value enters the aggregate (it has a criterion)."""
        return self.criterion != NO_CRITERION

    def to_dict(self) -> dict:
        out = {"name": self.name, "speed_kmh": self.speed_kmh, "weight": self.weight,
               "vehicle": str(self.vehicle_path), "track": str(self.track_path)}
        # the fleet keys only where set: a study without them keeps its fingerprint
        for key, value in (("criterion", self.criterion), ("objective", self.options),
                           ("safety", self.safety)):
            if value not in (None, {}):
                out[key] = value
        return out


def aggregate(values, weights, how: str) -> float:
    """The criterion of an evaluation from its cases' values: the weighted mean or the
    maximum (weights ignored)."""
    values = np.asarray(values, dtype=float)
    if how == "max":
        return float(np.max(values))
    if how == "mean":
        w = np.asarray(weights, dtype=float)
        return float(np.sum(w * values) / np.sum(w))
    raise ValueError(f"aggregate must be one of {AGGREGATES}, got {how!r}")


def band_speeds(cases) -> list:
    """The cases' speeds [m/s] and the midpoints between neighbours: where a robust optimum
    is checked (a midpoint is a speed of the band table: a whole micro-km/h, 87.5 between 80
    and 95)."""
    speeds = sorted({c.speed for c in cases})
    return sorted(set(speeds) | {ms(round(0.5 * (kmh(a) + kmh(b)), 6))
                                 for a, b in zip(speeds, speeds[1:])})


def parse_cases(items, route: dict, files: dict, where, problems) -> list:
    """The Cases of a study's ``cases:`` list (route: its resolved route section, SI; files:
    {vehicle, track: the study's files}; where(dotted key) -> the file that set it); every
    problem is appended to ``problems``."""
    file = where("cases")
    if not isinstance(items, list) or not items:
        problems.append((file, "cases", "expected a non-empty list of cases, each a mapping "
                         "with speed_kmh or a_lim (and optionally name, vehicle, track, weight)"))
        return []
    if len(items) > MAX_CASES:
        problems.append((file, "cases", f"{len(items)} cases, above the limit of {MAX_CASES} "
                         "(each evaluation simulates every case)"))
        return []
    cases, names = [], set()
    for n, item in enumerate(items, 1):
        key = f"cases[{n}]"
        before = len(problems)
        c = check(CASE_KEYS, item, {}, file, problems, key + ".")
        if len(problems) > before:
            continue
        speed = _speed(c, route, file, key, problems)
        paths = _files(c, files, Path(file).parent, file, key, problems)
        if speed is None or paths is None:
            continue
        name = c["name"] or f"v{kmh(speed):g}"
        if name_problem(name):
            problems.append((file, f"{key}.name", name_problem(name)))
            continue
        if name.casefold() in names:  # one folder on a case-insensitive file system
            problems.append((file, f"{key}.name", f"two cases named {name!r} (names that differ "
                             "only in upper and lower case count as one): give each a name"))
            continue
        if name == "run.json":
            problems.append((file, f"{key}.name", "run.json is the file beside the cases' "
                             "folders: give the case another name"))
            continue
        same = next((other.name for other in cases if (other.speed, other.vehicle_path,
                     other.track_path) == (speed, paths["vehicle"], paths["track"])), None)
        if same is not None:
            problems.append((file, key, f"the same running condition as the case {same}: every "
                             "evaluation would simulate it twice; give it once (with the sum "
                             "of the weights)"))
            continue
        names.add(name.casefold())
        options = {k: v for k, v in c["objective"].items() if v is not None}
        cases.append(Case(name, speed, paths["vehicle"], paths["track"], c["weight"],
                          c["criterion"], options, c["safety"]))
    if cases and len(cases) == len(items):
        if not any(c.counts for c in cases):
            problems.append((file, "cases", f"every case's criterion is {NO_CRITERION}: at "
                             "least one case must give the value the optimizer minimizes"))
        elif sum(c.weight for c in cases if c.counts) <= 0:
            problems.append((file, "cases", "every weight is 0: at least one case must count"))
    return cases


def _speed(c: dict, route: dict, file, key, problems) -> float | None:
    if (c["speed_kmh"] is None) == (c["a_lim"] is None):
        problems.append((file, key, "give the case's speed_kmh or its a_lim (exactly one)"))
        return None
    if c["speed_kmh"] is not None:
        return ms(c["speed_kmh"])
    try:
        speed = geometry.speed_kmh(route["R"], route["cant"], c["a_lim"])
    except ValueError as exc:
        problems.append((file, f"{key}.a_lim", str(exc)))
        return None
    spec = CASE_KEYS["speed_kmh"]
    if not spec.lo <= speed <= spec.hi:  # a derived speed gets the range of a given one
        problems.append((file, f"{key}.a_lim", f"{c['a_lim']!r} m/s^2 gives {speed:.4g} km/h "
                         f"(the speed formula for R = {route['R']:g} m, H = "
                         f"{1000 * route['cant']:g} mm), outside speed_kmh's plausible range "
                         f"{range_text(spec)} km/h"))
        return None
    return ms(speed)


def _files(c: dict, files: dict, folder: Path, file, key, problems) -> dict | None:
    out = {}
    for kind in ("vehicle", "track"):
        if c[kind] is None:
            out[kind] = files.get(kind)
            continue
        found = builtin.resolve(c[kind], kind, folder)
        if found is None:
            problems.append((file, f"{key}.{kind}", f"no such file {brief(c[kind])} beside the study "
                             f"file and no built-in {kind} of that name (built-in: "
                             f"{', '.join(builtin.names(kind))})"))
            return None
        out[kind] = found
    return out
