"""Study files: the key table (SCHEMA: type, default, unit, range, meaning of every key; the
reference docs/keys.md, ``tcsim keys``), loading and validation into a Study.

A study file is YAML with the sections below (units in the keys where they are not SI). A file
may ``extends: base.yaml`` (relative to itself, or a built-in study's name; read by
tcsim.config, as vehicle and track files are): mappings merge key by key, anything else is
replaced. A multi-route study lists its routes under ``studies:``: each item is a study file
(relative to the list's file) or a mapping merged over the list file's own sections; each route
writes into ``<output>/<its name>``.

Every problem is reported as ``FILE: KEY: REASON``; :class:`StudyError` holds all of them.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path

from tcsim import builtin, config, geometry
from tcsim.config import ArgumentError, ConfigError, Key
from tcsim.objectives import BEYOND_TC, NAMED_CRITERIA, OBJECTIVE_KEYS
from tcsim.optimize import (
    CONDITION_KEYS,
    I_LIM_KEY,
    PENALTY_KEYS,
    POWELL_KEYS,
    ROUNDING,
    Conditions,
    powell_options,
)
from tcsim.simulate import SIMULATION_KEYS, SimulationSettings
from tcsim.study.cases import AGGREGATES, SPEED_KMH, parse_cases
from tcsim.study.cluster import scheduler_address
from tcsim.study.errors import StudyError, path_argument, plain
from tcsim.study.folder import MULTI_FILES
from tcsim.study.study import MultiStudy, Study
from tcsim.units import kmh, ms

MAX_ROUTES = 1000  # routes of a multi-route study
SPEED_WARNING = 0.001  # relative difference between given speed and formula that warns


SCHEMA = {
    "name": Key(str, None, "study name, the name of its output folder (and of a route's folder "
                f"in a multi-route study): {config.NAME_CHARACTERS}; default: the file's stem",
                nullable=True),
    "description": Key(str, "", "free text"),
    "extends": Key(str, None, "base study file, relative to this file, or a built-in study's "
                   "name", nullable=True),
    "output": Key(str, None, "output folder; default output/<name> in the working directory",
                  nullable=True),
    "route": {
        "R": Key(float, 1200.0, "radius of the circular arc", "m", 50.0, 1e5,
                 hint="R is in metres (1200, not 1.2)"),
        "cant": Key(float, None, "cant (superelevation) H at the TC's end; or cant_mm", "m",
                    0.0, 0.2, nullable=True,
                    hint="cant is in metres (0.075); for millimetres write cant_mm: 75"),
        "cant_mm": Key(float, None, "cant H; or cant in metres", "mm", 0.0, 200.0, nullable=True,
                       hint="cant_mm is in millimetres (75); for metres write cant: 0.075"),
        "a_lim": Key(float, 0.0, "unbalanced lateral acceleration a_lim", "m/s^2", -1.5, 2.0),
        "speed": Key(float, None, "speed; or speed_kmh; neither: the speed formula", "m/s",
                     0.5, 120.0, nullable=True),
        "speed_kmh": Key(float, None, "speed; or speed [m/s]; neither: the speed formula",
                         "km/h", *SPEED_KMH, nullable=True),
        "straight_length": Key(float, 50.0, "straight before the TC", "m", 0.0, 1e4),
        "arc_length": Key(float, 100.0, "circular arc after the TC", "m", 0.0, 1e4),
        "run_out": Key(float, 10.0, "extra length after the arc", "m", 0.0, 1e3),
        "reverse": Key(bool, False, "arc + TC + straight instead of straight + TC + arc"),
        "cant_pivot": Key(("inner", "centre"), "inner", "line the cant turns the track about"),
        "degree": Key(int, 5, "TC polynomial degree n", "", geometry.MIN_DEGREE,
                      geometry.MAX_DEGREE),
        "initial_curve": Key(object, "standard",
                             "standard, parabola, {j: A_j} explicit coefficients, or a family "
                             f"of practice ({', '.join(geometry.FAMILIES)}; docs/families.md): "
                             "the reference runs use it, the optimizer starts from the "
                             "polynomial of the degree nearest it"),
        "viennese_cg_height_m": Key(float, geometry.families.CG_HEIGHT,
                                    "Viennese bend: height of the centre-of-gravity line above "
                                    "the track plane (IFC GravityCenterLineHeight); default: "
                                    "the car body of Table 1 (0.46 + 1.04 m); a fleet whose "
                                    "vehicles' heights differ must give it", "m", 0.0,
                                    geometry.families.CG_HEIGHT_MAX,
                                    hint="viennese_cg_height_m is in metres (1.5, not 1500)"),
        "l0": Key(float, None, "TC length; null: max(l_f, l_psi) of (4.4)-(4.5)", "m", 1.0,
                  2000.0, nullable=True),
        "f": Key(float, geometry.F_LIM, "wheel rise velocity limit f of (4.4)", "m/s", 0.001,
                 1.0, hint="f is in m/s (the paper's 56 mm/s is 0.056)"),
        "psi": Key(float, geometry.PSI_LIM, "limit psi of (4.5)", "m/s^3", 0.01, 20.0),
        "ifc": Key(str, None, "IFC 4.3 file (relative to this file) whose alignment gives the "
                   "route: R, cant, l0, initial_curve, straight_length, arc_length and reverse "
                   "are read from its transition, degree is the larger of the curve's and "
                   "route.degree; a family's transition is initial_curve by the family's name "
                   "(docs/export.md); needs tcsim[ifc]",
                   nullable=True),
        "alignment": Key(str, None, "with ifc: the IfcAlignment's name; null: the file's only "
                         "one", nullable=True),
        "transition": Key(int, 1, "with ifc: which transition of the alignment (1: the first)",
                          "", 1, 10000),
    },
    "vehicle": Key(str, "freight_2axle", "vehicle file, relative to the file that names it, or "
                   "a built-in vehicle's name"),
    "track": Key(str, "flexible_discrete", "track file, relative to the file that names it, or "
                 "a built-in track's name"),
    "simulation": SIMULATION_KEYS,
    "objective": {
        "criterion": Key(tuple(NAMED_CRITERIA), "QF1", "QF1 (2.1), QF2 (2.2), ACC, or P_CT of EN 12299 "
                         "for standing or seated passengers (measure, differentiation and "
                         "filter apply to QF1, QF2 and ACC; beyond_tc to those as well)"),
        **OBJECTIVE_KEYS,
        "beyond_tc": BEYOND_TC,
        "aggregate": Key(AGGREGATES, "mean", "with cases: the evaluation's criterion is the "
                         "weighted mean of the cases' values or their maximum (cases of "
                         "criterion none left out)"),
        "relative": Key(bool, False, "with cases: each case's value divided by the initial "
                        "curve's in that case before aggregating (max: a value below 1 is "
                        "better than the initial curve in every case)"),
    },
    "cases": Key(list, None, "running conditions a curve is judged under (robust design, a "
                 "fleet): each a mapping with speed_kmh [km/h] or a_lim [m/s^2], optionally "
                 "name, vehicle, track (files or built-in names), weight, its own criterion "
                 "(none: only its conditions count), objective options and safety (the table "
                 "below); the TC's length stays the route's; null: the route's own speed only",
                 nullable=True),
    "conditions": {
        "idz": Key((1, 2), 1, "IDZ=1 normalization; IDZ=2 also tangency at both ends"),
        **CONDITION_KEYS,
        "derailment": Key(bool, True, "a derailed run is penalized (false: its QF is used when "
                          "the run covered the QF stretch)"),
        "safety": Key(bool, False, "EN 14363 running safety as conditions: a run whose Y/Q, "
                      "track shift force or wheel unloading is over its limit is penalized by "
                      "the moving penalty as a broken geometric condition (violation: value / "
                      "limit - 1)"),
    },
    "optimizer": {
        "i_lim": I_LIM_KEY,
        "first_direction": Key(("parabola",), "parabola",
                               "Powell's first search direction: from the initial curve towards "
                               "the parabola of the same length (IDZ=1; the curves between two "
                               "admissible curves are admissible, and the standard curves sit in "
                               "a corner of the admissible set); null: coordinate directions",
                               nullable=True),
        "powell": POWELL_KEYS,
        "penalty": PENALTY_KEYS,
    },
    "band_curves": Key(list, [], "with cases: families of practice (docs/families.md) also "
                       "run across the speed band (band.csv, the criterion-speed figure), "
                       "each at its own length"),
    "studies": Key(list, None, "routes of a multi-route study: files or mappings", nullable=True),
    "scheduler": Key(str, None, "a multi-route study's Dask scheduler, tcp://HOST:PORT, or local "
                     "(a LocalCluster of --workers processes); null: --workers processes here. "
                     "Needs the extra tcsim[dask]; --scheduler overrides it", nullable=True),
}

def reference(kinds=("study", "vehicle", "track")) -> str:
    """The key reference of study, vehicle and track files (Markdown; docs/keys.md)."""
    from tcsim.model.parameters import TRACK_REFERENCE, VEHICLE
    from tcsim.study.cases import CASE_KEYS
    tables = {"study": ("Study files (studies/)", SCHEMA),
              "vehicle": ("Vehicle files (vehicle_models/)", VEHICLE),
              "track": ("Track files (track_models/)", TRACK_REFERENCE)}
    head = ["# Keys of study, vehicle and track files", "",
            "Made by `tcsim keys` from the key tables (tcsim/study/schema.py, "
            "tcsim/model/parameters.py); a test keeps this file current. Units are those of "
            "the files. Every file may `extends:` another (relative to itself, or a built-in "
            "file's name): mappings merge key by key. A track of type rigid has no vertical "
            "and lateral sections; one of type massless has no mass_kg in them, and only it has "
            "spin and rail_damper.", ""]
    chosen = {tables[k][0]: tables[k][1] for k in kinds}
    if "study" in kinds:  # a study file's cases: list, each item a mapping of these keys
        chosen = {**dict(list(chosen.items())[:1]),
                  "A case of a study's cases: list": CASE_KEYS, **dict(list(chosen.items())[1:])}
    return "\n".join(head) + "\n" + config.markdown(chosen)


_REPLACED_WHOLE = {"route.initial_curve", "studies"}  # never merged key by key
_MULTI_ONLY = ("studies", "scheduler")  # keys of a multi-route study's own file
_MULTI_FILES = MULTI_FILES  # beside its routes


# -- single study -----------------------------------------------------------------------------

def _initial_curve(r, l0, idz, where, problems, warnings):
    """(the initial curve, the polynomial the optimizer starts from) or None: a
    TransitionCurve (normalized; IDZ=2 checked) both, or a FamilyCurve and its nearest
    polynomial of the degree."""
    degree, R, H = r["degree"], r["R"], r["cant"]
    spec = r["initial_curve"]
    file, key = where("route.initial_curve"), "route.initial_curve"
    if isinstance(spec, str) and spec in geometry.FAMILIES:
        try:
            family = geometry.family_curve(spec, R, H, l0, r["viennese_cg_height_m"]
                                           if spec == "viennese" else None)
            return family, geometry.nearest_polynomial(family, degree, idz)
        except ValueError as exc:
            problems.append((file, key, f"{spec}: {exc}"))
            return None
    try:
        if spec == "standard":
            curve = geometry.standard_curve(degree, R, H, l0)
        elif spec == "parabola":
            curve = geometry.TransitionCurve(degree, R, H, l0, {3: 1.0 / 6.0})
        elif isinstance(spec, dict):
            coefficients = {}
            for j, a in spec.items():
                jj = str(j).upper().lstrip("A")
                if not jj.isdigit() or isinstance(a, bool) or not isinstance(a, (int, float)):
                    problems.append((file, f"{key}.{j}", f"expected A_j: number by j, got {config.brief(j)}: {config.brief(a)}"))
                    return None
                coefficients[int(jj)] = float(a)
            raw = geometry.TransitionCurve(degree, R, H, l0, coefficients)
            curve = raw.normalized()
            if abs(raw.end_value - 1.0) > 1e-6:
                warnings.append((file, key, f"coefficients normalized (IDZ=1): k(l0) R was "
                                 f"{raw.end_value:.7g}, not 1"))
        else:
            problems.append((file, key, f"expected standard, parabola, a family "
                             f"({', '.join(geometry.FAMILIES)}) or a mapping of "
                             f"coefficients A_j by j, got {config.brief(spec)}"
                             + geometry.families.ifc_hint(spec)))
            return None
    except ValueError as exc:
        problems.append((file, key, str(exc)))
        return None
    if idz == 2:
        tangency = abs(curve.coefficients.get(3, 0.0)) + abs(float(curve.g(1.0, 1)))
        if tangency > 1e-6:
            problems.append((file, key, "the initial curve does not meet IDZ=2 (ramp slope not "
                             "zero at both ends): use a standard curve or tangent coefficients"))
            return None
    return curve, curve


def _given_twice(r, a, b, what, where, path, problems) -> bool:
    """Report a quantity given in two units (route keys a and b); True if it was."""
    if r[a] is None or r[b] is None:
        return False
    files = {where(f"route.{a}"), where(f"route.{b}")}
    problems.append((config.blame(str(path), where, f"route.{a}", f"route.{b}"),
                     f"route.{a} / route.{b}", f"give {what}"
                     + (" (set the other to null to override a base file's)" if len(files) > 1
                        else "")))
    return True


def _build_study(data: dict, origin: dict, path: Path, problems, name=None, output=None) -> Study | None:
    """The Study of merged study data, or None with every problem appended to ``problems``."""
    n_before = len(problems)
    warnings = []
    d = config.check(SCHEMA, data, origin, str(path), problems)
    where = lambda dotted: origin.get(dotted, str(path))  # noqa: E731
    for key in _MULTI_ONLY:
        if d.pop(key, None) is not None:
            problems.append((where(key), key, f"{key} belongs to a multi-route study's file "
                             "(beside its list of studies), not to a single route"))
    d.pop("extends", None)
    d["name"] = name or d["name"] or path.stem
    bad_name = None if name else config.name_problem(d["name"])
    if bad_name:
        problems.append((where("name"), "name", bad_name + ("" if data.get("name") else
                         "; the study's name is its file's stem: give it a name:")))
    for n, family in enumerate(d["band_curves"] or [], 1):
        if family not in geometry.FAMILIES:
            problems.append((where("band_curves"), f"band_curves[{n}]", f"{family!r} is not a "
                             f"family of practice: one of {', '.join(geometry.FAMILIES)}"))
    models = {}  # {file: parameters} of every vehicle and track file, each read once
    files = _model_files(d, where, problems, models)  # every section's problems first
    if not any(k.startswith("simulation") for _, k, _ in problems[n_before:]):
        _check_simulation(d["simulation"], where, problems)
    if len(problems) > n_before:
        return None
    r = d["route"]
    _route_from_ifc(r, where, warnings, problems)
    if len(problems) > n_before:
        return None
    _cant(r, where, path, problems)
    speed = _speed(r, where, path, problems, warnings)
    if len(problems) > n_before:
        return None
    cases = _cases(d, files, where, problems, warnings, origin, models)
    if not cases:  # the route's own speed is a run (with cases: only the TC's design speed)
        check_speed(models[files["vehicle"]], files["vehicle"], speed,
                    config.blame(str(path), where, "route.speed_kmh", "vehicle"),
                    "route.speed_kmh", problems)
    if len(problems) > n_before:
        return None
    unset = _viennese_height(d, cases, origin, where, problems, models)
    if len(problems) > n_before:
        return None
    l0 = _length(r, speed, where, problems, warnings)
    n_free = _free_parameters(d, where, path, problems) if l0 is not None else None
    if n_free is None:
        return None
    curves = _initial_curve(r, l0, d["conditions"]["idz"], where, problems, warnings)
    if curves is None:
        return None
    initial, start = curves
    r["initial_curve"] = (r["initial_curve"] if isinstance(r["initial_curve"], str)
                          else {int(j): a for j, a in initial.coefficients.items()})
    broken = {k: v for k, v in _geometry_check(start, d).items() if v > ROUNDING}
    if broken:
        warnings.append((where("route.initial_curve"), "route.initial_curve",
                         ("the polynomial nearest it, where the optimizer starts, "
                          if start is not initial else "the initial curve ")
                         + "breaks the conditions: "
                         + ", ".join(f"{k} by {v:.3g}" for k, v in broken.items())))
    try:
        powell_options(d["optimizer"]["powell"], n_free)
    except ValueError as exc:
        problems.append((where("optimizer.powell"), "optimizer.powell", str(exc)))
    if len(problems) > n_before:
        return None
    if d["output"] is not None and not d["output"].isprintable():
        problems.append((where("output"), "output", f"{config.brief(d['output'])} holds a "
                         "control character (a NUL, a line break, ...): not a folder's name"))
        return None
    out = Path(output) if output else Path(d["output"] or Path("output") / d["name"])
    d["output"] = str(out)
    return Study(d["name"], path, d, speed, l0, out, files["vehicle"], files["track"], initial,
                 warnings, cases, start, unset=unset,
                 loaded=models)


def _viennese_height(d, cases, origin, where, problems, models) -> dict:
    """{key: why it must be given} of the route's Viennese-bend height in a fleet study whose
    vehicles' centres of gravity differ and which does not give it (the default, Table 1's car
    body, is then no one's in particular); a problem if the study uses the bend itself."""
    key = "route.viennese_cg_height_m"
    if key in origin or not cases:
        return {}
    vehicles = sorted({c.vehicle_path for c in cases})
    heights = {v: models[v].body_height + models[v].rolling_radius for v in vehicles}
    if len(set(heights.values())) < 2:
        return {}
    why = ("missing: the Viennese bend is designed for one centre of gravity, and the cases' "
           "vehicles have their own (" + ", ".join(f"{Path(v).stem} {h:.2f} m" for v, h in
                                                  heights.items())
           + " over the track plane): give the height the bend is for")
    used = d["route"]["initial_curve"] == "viennese" or "viennese" in d["band_curves"]
    if used:
        problems.append((where("cases"), key, why))
    return {key: why}


def _cases(d: dict, files: dict, where, problems, warnings, origin, models) -> list:
    """The study's Cases ([] without ``cases:``), their own vehicle and track files read (into
    ``models``) and checked; d["cases"] resolved (speed_kmh, weight and files filled in)."""
    if d["cases"] is None:
        for key in ("aggregate", "relative"):
            if (f"objective.{key}" in origin
                    and d["objective"][key] != SCHEMA["objective"][key].default):
                warnings.append((where(f"objective.{key}"), f"objective.{key}", "does nothing "
                                 "without cases: (it combines the cases' values)"))
        return []
    cases = parse_cases(d["cases"], d["route"], files, where, problems)
    n_before = len(problems)
    for kind, loader_files in (("vehicle", {c.vehicle_path for c in cases}),
                               ("track", {c.track_path for c in cases})):
        for file in sorted(loader_files - {files[kind]}):
            _check_models({kind: file}, problems, models)
    if len(problems) == n_before:
        for n, case in enumerate(cases, 1):
            check_speed(models[case.vehicle_path], case.vehicle_path, case.speed,
                        where("cases"), f"cases[{n}]", problems)
            criterion = case.criterion or d["objective"]["criterion"]
            if case.options and not criterion.startswith("QF") and criterion != "ACC":
                problems.append((where("cases"), f"cases[{n}].objective", f"options of "
                                 f"QF1, QF2 and ACC; the case's criterion {criterion} has none "
                                 "(P_CT's signals and interval are EN 12299's)"))
    d["cases"] = [c.to_dict() for c in cases]
    return cases


def check_speed(vehicle, vehicle_file, speed, file, key, problems):
    """A run of the vehicle (its parameters, read from vehicle_file) at the speed [m/s] is
    refused above its maximum service speed."""
    limit = vehicle.max_speed
    if limit is not None and speed > limit * (1 + 1e-9):
        problems.append((file, key, f"{kmh(speed):.4g} km/h is above the maximum service speed "
                         f"of the vehicle {Path(vehicle_file).name} ({kmh(limit):g} km/h, its "
                         "service.max_speed_kmh): its running gear is not built for it; run "
                         "it slower or give the case a vehicle built for that speed"))


def _route_from_ifc(r: dict, where, warnings, problems):
    """With route.ifc: R, cant, l0, initial_curve, straight_length, arc_length, reverse and
    degree (at least route.degree: the optimizer may start a higher degree from the file's
    curve) from the file's transition (tcsim.ifc.reader); a family's transition gives
    initial_curve its name (and viennese_cg_height_m the Viennese bend's height)."""
    if r["ifc"] is None:
        if r["alignment"] is not None:
            problems.append((where("route.alignment"), "route.alignment", "needs route.ifc"))
        return
    from tcsim.ifc import IfcError, reader
    file = where("route.ifc")
    ifc = Path(file).parent / r["ifc"] if file not in (DICT, OVERRIDES) else Path(r["ifc"])
    try:
        found = reader.read(ifc, r["alignment"], r["transition"])
    except IfcError as exc:
        problems.append((file, "route.ifc", str(exc)))
        return
    warnings.extend((file, "route.ifc", w) for w in found.pop("warnings"))
    r["ifc"] = str(ifc.resolve())
    coefficients, family, cg_height = (found.pop(k) for k in ("coefficients", "family",
                                                               "cg_height"))
    if family:  # a family of practice: the study's initial curve by name
        r.update(found, degree=r["degree"], cant_mm=None, initial_curve=family)
        if family == "viennese":
            r["viennese_cg_height_m"] = cg_height
        return
    found["degree"] = max(found["degree"], r["degree"])
    r.update(found, cant_mm=None, initial_curve={j: a for j, a in coefficients.items()})


def _cant(r: dict, where, path, problems):
    """route.cant [m] from exactly one of cant [m] and cant_mm [mm]."""
    if _given_twice(r, "cant", "cant_mm", "the cant once: cant [m] or cant_mm [mm]", where,
                    path, problems):
        r["cant"] = None
    elif r["cant"] is None and r["cant_mm"] is None:
        problems.append((str(path), "route.cant", "missing: give cant [m] or cant_mm [mm]"))
    elif r["cant_mm"] is not None:
        if 0 < r["cant_mm"] < 1.0:
            problems.append((where("route.cant_mm"), "route.cant_mm",
                             f"{r['cant_mm']!r} mm is not a plausible cant; cant_mm is in "
                             f"millimetres (75), for metres write cant: {r['cant_mm']!r}"))
        r["cant"] = r["cant_mm"] / 1000.0
    r.pop("cant_mm")


def _speed(r: dict, where, path, problems, warnings) -> float | None:
    """The speed [m/s] from speed [m/s], speed_kmh or the speed formula; route.speed_kmh set."""
    formula = None
    if r["cant"] is not None:
        try:
            formula = geometry.speed_kmh(r["R"], r["cant"], r["a_lim"])
        except ValueError as exc:
            problems.append((where("route.a_lim"), "route.a_lim", str(exc)))
    twice = _given_twice(r, "speed", "speed_kmh", "the speed once: speed [m/s] or speed_kmh "
                         "[km/h]", where, path, problems)
    if not twice and r["speed"] is not None:
        if formula is not None and abs(r["speed"] - formula) < 0.01 * formula:
            problems.append((where("route.speed"), "route.speed",
                             f"{r['speed']} m/s equals the speed formula's value in km/h "
                             f"({formula:.2f}); write speed_kmh: {r['speed']}"))
        r["speed_kmh"] = kmh(r["speed"])
    elif not twice and r["speed_kmh"] is None and formula is not None:
        spec = SCHEMA["route"]["speed_kmh"]
        if not spec.lo <= formula <= spec.hi:  # a derived speed gets the range of a given one
            problems.append((config.blame(str(path), where, "route.a_lim", "route.R"),
                             "route.a_lim", f"the speed formula gives {formula:.4g} km/h for "
                             f"R = {r['R']:g} m, H = {1000 * r['cant']:g} mm, a_lim = "
                             f"{r['a_lim']:g} m/s^2, outside speed_kmh's plausible range "
                             f"{config.range_text(spec)} km/h"))
            r.pop("speed")
            return None
        r["speed_kmh"] = formula
    given = r.pop("speed")
    if r["speed_kmh"] is None or twice:
        return None
    if formula is not None and abs(r["speed_kmh"] - formula) > SPEED_WARNING * formula:
        warnings.append((where("route.speed_kmh"), "route.speed_kmh",
                         f"{r['speed_kmh']:.2f} km/h differs from the speed formula's "
                         f"{formula:.2f} km/h for R = {r['R']:g} m, H = {1000 * r['cant']:g} mm, "
                         f"a_lim = {r['a_lim']:g} m/s^2"
                         + (f" ({100 * (r['speed_kmh'] / formula - 1):+.1f} %)" if formula else
                            " (no cant and no unbalanced acceleration: the formula's speed is 0)")))
    return float(given) if given is not None else ms(r["speed_kmh"])  # given in m/s: kept


def _length(r: dict, speed: float, where, problems, warnings) -> float | None:
    """route.l0 [m]: as given, or the rule (4.4)-(4.5) for the standard curve of the degree
    (for an initial curve of a family: with that family's multiplier)."""
    if r["l0"] is None:
        try:
            multiplier_of = r["degree"] if r["degree"] % 2 else 3
            if isinstance(r["initial_curve"], str) and r["initial_curve"] in geometry.FAMILIES:
                multiplier_of = r["initial_curve"]
            r["l0"] = geometry.transition_length(multiplier_of, r["cant"], speed, r["a_lim"],
                                                 r["f"], r["psi"])
        except ValueError as exc:
            problems.append((where("route.cant"), "route.l0", f"no length from (4.4)-(4.5): {exc}"))
            return None
        spec = SCHEMA["route"]["l0"]
        if not spec.lo <= r["l0"] <= spec.hi:  # a derived length gets the range of a given one
            problems.append((where("route.cant"), "route.l0", f"(4.4)-(4.5) give l0 = "
                             f"{r['l0']:.4g} m, outside l0's plausible range "
                             f"{config.range_text(spec)} m (give l0)"))
            return None
        if multiplier_of == 3 and r["degree"] % 2 == 0:
            warnings.append((where("route.degree"), "route.l0", "even degree: no single "
                             "standard curve, l0 from the parabola's multiplier (give l0)"))
    return r["l0"]


def _free_parameters(d: dict, where, path, problems) -> int | None:
    """The number of free parameters of the degree under the conditions (None: a problem)."""
    r, idz = d["route"], d["conditions"]["idz"]
    try:
        n_free = geometry.n_free_parameters(r["degree"], idz)
    except ValueError as exc:
        problems.append((where("conditions.idz"), "conditions.idz", str(exc)))
        return None
    if n_free == 0:
        problems.append((config.blame(str(path), where, "route.degree", "conditions.idz"),
                         "route.degree / conditions.idz",
                         f"degree {r['degree']} under IDZ={idz} leaves no free parameter to "
                         "optimize (the curve is fixed by the conditions)"))
        return None
    if r["degree"] % 2 == 0 and r["initial_curve"] == "standard":
        problems.append((config.blame(str(path), where, "route.degree", "route.initial_curve"),
                         "route.initial_curve", f"degree {r['degree']} (even) has no single "
                         "standard curve: use parabola or explicit coefficients"))
        return None
    return n_free


def _geometry_check(curve, d):
    from tcsim.optimize import geometry_violations
    return geometry_violations(curve, Conditions.from_section(d["conditions"]))


def _model_files(d: dict, where, problems, models: dict) -> dict:
    """{vehicle, track: file} of a study (d's values replaced by the files), each file read
    into ``models`` and checked; every problem noted."""
    files = {}
    for key in ("vehicle", "track"):
        if d[key] is None:
            continue
        found = builtin.resolve(d[key], key, Path(where(key)).parent)
        if found is None:
            problems.append((where(key), key, f"no such file {config.brief(d[key])} beside the study file "
                             f"and no built-in {key} of that name (built-in: "
                             f"{', '.join(builtin.names(key))})"))
        else:
            files[key] = found
            d[key] = str(found)
    _check_models(files, problems, models)
    return files


def _check_models(files, problems, models: dict):
    """Read the vehicle and track files ({vehicle, track: file}) into ``models`` ({file:
    parameters}; each file once); every problem of them, named by their own files and keys,
    noted."""
    from tcsim.model.parameters import load_track, load_vehicle
    for key, loader in (("vehicle", load_vehicle), ("track", load_track)):
        if key in files and files[key] not in models:
            try:
                models[files[key]] = loader(files[key])
            except ConfigError as exc:
                problems.extend(exc.problems)


def _check_simulation(settings: dict, where, problems):
    """What the key table cannot see: SimulationSettings' checks across keys."""
    try:
        SimulationSettings(**settings)
    except ValueError as exc:
        problems.append((where("simulation"), "simulation", str(exc)))


# -- entry point ------------------------------------------------------------------------------

DICT = "<dict>"            # the source of a study given as a mapping
OVERRIDES = "<overrides>"  # the source of load_study's keyword arguments


def load_study(source, output=None, **overrides):
    """A validated Study or MultiStudy; raises StudyError with every problem found.

    source: a study file, a built-in study's name (``smoke``, ``route01``) or a mapping laid
    out as a study file (file names in it relative to the working directory); overrides:
    sections merged over it as a file extending it would (``optimizer={"i_lim": 2}``);
    output: the output folder (of a multi-route study: the folder of its routes' folders).
    """
    problems = []
    if not isinstance(source, (str, os.PathLike, Mapping)) or isinstance(source, bytes):
        raise ArgumentError([("load_study", "source", "expected a study file (str or "
                              "os.PathLike), a built-in study's name or a mapping laid out as "
                              f"a study file, got {type(source).__name__} {config.brief(source)}")])
    path_argument("load_study", "output", output)
    overrides = {k: _plain(v, k) for k, v in overrides.items()}
    if isinstance(source, Mapping):
        source = _plain(dict(source), "source")
        data, origin = config.extend(source, DICT, _cwd(), "study", problems, _REPLACED_WHOLE)
        path = _cwd() / str(source.get("name") or "study")
    else:
        path_argument("load_study", "source", source, nullable=False)
        path = builtin.resolve(str(source), "study") or Path(source)
        data, origin = config.read(path, "study", problems, _REPLACED_WHOLE)
        path = path.resolve()
    if data is None:
        raise StudyError(problems or [(str(path), "(file)", "cannot be read")])
    if overrides:
        config.merge(data, overrides, origin, OVERRIDES, _REPLACED_WHOLE)
    items = data.get("studies")
    if items is None:
        study = _build_study(data, origin, path, problems, output=output)
        if problems:
            raise StudyError(problems)
        return study
    return _load_multi(data, origin, path, items, problems, output)


def _plain(value, name):
    """A JSON-plain copy of an argument (numpy values, tuples and paths converted; keys as a
    file's); ArgumentError naming the argument and key for anything else."""
    return json.loads(json.dumps(plain(value, "load_study", name)))


def _cwd() -> Path:
    """The working directory; a StudyError if it was deleted (a study given as a mapping
    names its files relative to it)."""
    try:
        return Path.cwd()
    except FileNotFoundError:
        raise StudyError([("(working directory)", "(cwd)", "the working directory no longer "
                           "exists (deleted or moved away): cd into a folder that exists")]
                         ) from None


def _load_multi(data, origin, path, items, problems, output):
    where = origin.get("studies", str(path))
    if not isinstance(items, list) or not items:
        raise StudyError([(where, "studies", "expected a non-empty list of study files or mappings")])
    if len(items) > MAX_ROUTES:
        raise StudyError([(where, "studies", f"{len(items)} routes, above the limit of "
                           f"{MAX_ROUTES}")])
    name = data.get("name") or path.stem
    if config.name_problem(name):
        raise StudyError([(origin.get("name", str(path)), "name", config.name_problem(name))])
    out = Path(output) if output else Path(data.get("output") or Path("output") / name)
    shared = {k: v for k, v in data.items()
              if k not in (*_MULTI_ONLY, "name", "output", "description")}
    scheduler = config.check_value(SCHEMA["scheduler"], data.get("scheduler"),
                             (origin.get("scheduler", str(path)), "scheduler"), problems)
    if scheduler is not None:
        try:
            scheduler_address(scheduler)
        except ValueError as exc:
            problems.append((origin.get("scheduler", str(path)), "scheduler", str(exc)))
    studies, warnings, names = [], [], set()
    for n, item in enumerate(items, 1):
        key = f"studies[{n}]"
        if isinstance(item, str):
            sub_path = builtin.resolve(item, "study", path.parent) or path.parent / item
            sub_data, sub_origin = config.read(sub_path, "study", problems, _REPLACED_WHOLE)
            if sub_data is None:
                continue
            sub_name = sub_data.get("name") or sub_path.stem
        elif isinstance(item, dict) and isinstance(item.get("name"), str):
            sub_data, sub_origin = json.loads(json.dumps(shared)), dict(origin)
            config.merge(sub_data, item, sub_origin, f"{where} ({key})", _REPLACED_WHOLE)
            sub_path, sub_name = path, item["name"]
        else:
            problems.append((where, key, "expected a study file name or a mapping with a name"))
            continue
        bad_name = config.name_problem(sub_name)
        if bad_name:
            problems.append((where, f"{key}.name", bad_name))
            continue
        if sub_name.casefold() in names or sub_name in _MULTI_FILES:
            problems.append((where, key, f"two routes named {sub_name!r} (names that differ "
                             "only in upper and lower case count as one)" if sub_name not in
                             _MULTI_FILES else f"{sub_name} is a file of the study's folder: "
                             "give the route another name"))
            continue
        names.add(sub_name.casefold())
        sub_data.pop("output", None)
        study = _build_study(sub_data, sub_origin, sub_path, problems, name=sub_name,
                             output=out / sub_name)
        if study is not None:
            studies.append(study)
            warnings += [w for w in study.warnings if w not in warnings]
    if problems:
        raise StudyError(problems)
    for study in studies:
        study.warnings = []  # reported once, by the multi-route study
    return MultiStudy(name, path, out, studies, warnings, scheduler)
