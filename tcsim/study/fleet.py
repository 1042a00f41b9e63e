"""A fleet study: one curve for the traffic a line carries, each vehicle at its own speeds.

A study is a fleet study when its cases name more than one vehicle (tcsim.study.cases: each
case may have its own vehicle, speed, criterion or none, and safety conditions). Its band
check runs every curve (initial, parabola, optimum and the study's band_curves) with each
vehicle at that vehicle's case speeds and the speeds halfway between them, and writes one
row per run into band.csv (:data:`COLUMNS`): the vehicle's criterion, P_CT standing and
seated, the paper's QF1 and the EN 14363 running-safety indicators, so that a designer sees
who gains and who pays. Figures: the criterion against speed, one per vehicle (a vehicle
whose cases have no criterion: the worst safety indicator relative to its limit).

The fleet report (docs/fleet.md, docs/fleet.csv by docs/make_fleet.py) reads finished fleet
result folders (:func:`read_band`, :func:`aggregates`, :func:`table`, :func:`summary`, the
figures); :func:`same_length` runs the families of practice at the optimum's length.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tcsim.csvfile import read_csv, write_csv
from tcsim.geometry import coefficient_names
from tcsim.study import plots
from tcsim.study.band import band_speeds
from tcsim.study.cases import Case, aggregate
from tcsim.study.criteria import criteria_row, criterion_unit
from tcsim.study.folder import RUNS, curve_of, read_json
from tcsim.study.lock import folder_lock
from tcsim.units import kmh

COLUMNS = ("study", "vehicle", "curve", "speed_kmh", "l0", "status", "criterion_name",
           "criterion", "PCT_standing", "PCT_seated", "QF1", "YQ_max", "YQ_limit",
           "sumY_max_kN", "sumY_limit_kN", "dQ_Q_max", "dQ_Q_limit", "safety_ratio", "reason")
SAFETY = (("YQ_max", "YQ_limit"), ("sumY_max_kN", "sumY_limit_kN"), ("dQ_Q_max", "dQ_Q_limit"))
# band_units.csv (criterion's: :func:`units`)
UNITS = dict(dict.fromkeys(COLUMNS, ""), speed_kmh="km/h", l0="m", PCT_standing="%",
             PCT_seated="%", QF1="m/s^3", YQ_max="-", YQ_limit="-", sumY_max_kN="kN",
             sumY_limit_kN="kN", dQ_Q_max="-", dQ_Q_limit="-", safety_ratio="-")
SAFETY_LABEL = "safety"  # the figure of a vehicle whose cases only constrain


def is_fleet(cases) -> bool:
    """The cases run more than one vehicle."""
    return len({c.vehicle_path for c in cases}) > 1


def vehicle_name(study, path) -> str:
    """The name a vehicle file gives itself (its ``name``: also in a result folder's models/),
    read once per study."""
    return study.models(path)[0].name


def groups(cases) -> dict:
    """{(vehicle file, track file): the cases that run them}, in the cases' order."""
    out = {}
    for case in cases:
        out.setdefault((case.vehicle_path, case.track_path), []).append(case)
    return out


def criterion_name(study, cases) -> str | None:
    """The criterion of a vehicle's cases (the first that has one), None if none has."""
    criteria = [study.criterion_for(c) for c in cases]
    return next((c.name for c in criteria if c is not None), None)


def band(evaluator, folder, best_curve) -> dict:
    """The fleet band check run by ``evaluator`` into ``folder`` (a ResultFolder): band.csv
    and {figure name: figure}; each vehicle's runs in runs/band/<vehicle>/<curve>/v<speed>/, a
    case's own run reused."""
    study = evaluator.study
    curves = {"initial": study.initial, "parabola": study.parabola()}
    if best_curve is not None:
        curves["best"] = best_curve
    curves.update({name: study.family(name) for name in study.band_curves})
    rows, figures = [], {}
    vehicles = groups(study.cases)
    with band_task(evaluator, "fleet band", curves, vehicles):
        for (vehicle, track), cases in vehicles.items():
            name = criterion_name(study, cases)
            vehicle_rows = vehicle_band(evaluator, folder, curves, cases, folder.band_runs)
            rows += vehicle_rows
            figures[f"criterion_speed_{vehicle_name(study, vehicle)}"] = plots.speed_figure(
                [dict(r, criterion=r["criterion"] if name else r.get("safety_ratio"))
                 for r in vehicle_rows], name or SAFETY_LABEL, [c.speed_kmh for c in cases])
    write_csv(rows, folder.band, COLUMNS, units(rows))
    return figures


def units(rows) -> dict:
    """The units table of rows of COLUMNS (criterion: the unit of the vehicles' criteria)."""
    return dict(UNITS, criterion=criterion_unit(
        r["criterion_name"] for r in rows if r["criterion_name"] != "none"))


def band_task(evaluator, what: str, curves: dict, vehicles: dict):
    """The progress task of a fleet's runs: every curve with each vehicle ({(vehicle, track):
    cases}) at its band's speeds."""
    study = evaluator.study
    return evaluator.progress.task(
        f"[{study.name}] {what}: {len(vehicles)} vehicles x {len(curves)} curves",
        len(curves) * sum(len(band_speeds(cases)) for cases in vehicles.values()),
        "simulations")


def vehicle_band(evaluator, folder, curves: dict, cases, root: Path, reuse_cases=True) -> list:
    """Rows of COLUMNS: each curve ({label: curve}) with the vehicle of ``cases`` (one vehicle
    and track) at their speeds and between them, run by ``evaluator`` into
    root/<vehicle>/<label>/v<speed>/ or reused from there (or, if ``reuse_cases``, from the
    case's own run in ``folder`` (a ResultFolder), runs/<label>/<case>/, of the initial curve,
    the parabola and the optimum)."""
    study, template = evaluator.study, cases[0]
    vehicle, track = template.vehicle_path, template.track_path
    name, vehicle_label = criterion_name(study, cases), vehicle_name(study, vehicle)
    group = [Case(f"v{kmh(v):g}", v, vehicle, track, criterion=template.criterion,
                  options=template.options, safety=template.safety)
             for v in band_speeds(cases)]
    by_speed = {c.speed: c for c in cases}
    rows = []
    for label, curve in curves.items():
        folders = {c.name: (folder.run(label, by_speed[c.speed].name)
                            if reuse_cases and c.speed in by_speed and label in RUNS
                            else root / vehicle_label / label / c.name) for c in group}
        runs = evaluator.run_curve(label, curve, group, folders, solution=False)
        route = study.route(curve, evaluator.s0)
        for case in group:
            info, ts = runs[case.name]
            row = {"study": study.name, "vehicle": vehicle_label, "curve": label,
                   "speed_kmh": case.speed_kmh, "l0": curve.l0, "status": info["status"],
                   "reason": info["reason"], "criterion_name": name or "none"}
            if info["status"] == "ok" and ts is not None:
                values = criteria_row(study, ts, route)
                row.update({k: values.get(k) for k in ("PCT_standing", "PCT_seated", "QF1")})
                row["criterion"] = info["QF"]
                row.update(safety_row(folders[case.name]))
            rows.append(row)
    return rows


def same_length(evaluator, folder) -> list:
    """The families of practice at the optimum's length (the study's l0), each vehicle at its
    speeds and between them, run by ``evaluator`` (the caller's, of the resolved study of the
    fleet result folder ``folder``, a ResultFolder: its models/ are the runs' vehicle and
    track) into runs/same_length/ (reused when there; under the folder's lock): rows of
    COLUMNS whose curve is <family>@l0. Separates a family's shape from its length rule."""
    from tcsim.geometry import family_curve
    study = evaluator.study
    r = study.route_data
    curves = {f"{name}@l0": family_curve(name, r["R"], r["cant"], study.l0,
                                         r["viennese_cg_height_m"] if name == "viennese" else None)
              for name in CURVES[3:]}
    evaluator.models = folder.read_models(study)
    vehicles = groups(study.cases)
    with (folder_lock(folder.root, evaluator.progress),
          band_task(evaluator, "families at the optimum's length", curves, vehicles)):
        return [row for cases in vehicles.values()
                for row in vehicle_band(evaluator, folder, curves, cases,
                                        folder.same_length_runs, reuse_cases=False)]


def safety_row(run_folder: Path) -> dict:
    """The EN 14363 indicators of a run folder's summary.json and safety_ratio, the largest
    of value / limit (> 1: a limit broken)."""
    summary = read_json(Path(run_folder) / "summary.json")
    if "YQ_max" not in summary:
        return {}
    out = {k: summary[k] for pair in SAFETY for k in pair}
    out["safety_ratio"] = max(summary[v] / summary[lim] for v, lim in SAFETY)
    return out


# -- the fleet report (docs/fleet.md, docs/fleet.csv): from finished result folders -----------

CURVES = ("best", "initial", "parabola", "clothoid", "cosine", "sine", "helmert", "viennese")
NAMES = {"best": "optimum", "initial": "Bloss", "parabola": "parabola (paper)"}
PRACTICE = ("initial", "clothoid", "cosine", "sine", "helmert", "viennese", "parabola")
ROW_INCHES = 3.7  # height of a row of panels (one route) in the report's figures
REPORT_COLUMNS = ("study", "route", "cases", "criterion", "aggregate", "coefficients", "l0_m",
                  "optimum", "bloss", "parabola", "best_family", "best_family_value",
                  "noise", "evaluations", "wall_time_s")


def read_band(path) -> list:
    """A table of COLUMNS (a fleet result folder's band.csv or same_length.csv), numbers as
    floats ('' as None); a damaged one raises ResultFileError."""
    return read_csv(path, ("vehicle", "curve", "speed_kmh", "l0", "status"))


def case_vehicles(study) -> dict:
    """{case name: its vehicle's name} of a fleet study (a result folder's resolved one)."""
    return {c.name: vehicle_name(study, c.vehicle_path) for c in study.cases}


def aggregates(rows, best: dict, vehicles: dict) -> dict:
    """{curve: the study's aggregate over its cases' speeds} from band rows: each case's
    criterion relative to the initial curve's (objective.relative) or as it is, combined by
    the aggregate (max or weighted mean) over the cases that have a criterion; and the same
    over every speed of the band ({curve: value} under key 'band'). ``vehicles``: {case
    name: vehicle name} (:func:`case_vehicles`). A case's speed [km/h] is matched as the
    files hold it (best.json's and band.csv's are the same number)."""
    counted = [c for c in best["cases"] if c.get("criterion") != "none"]
    by = {(r["curve"], r["vehicle"], r["speed_kmh"]): r for r in rows}
    speeds = sorted({(r["vehicle"], r["speed_kmh"]) for r in rows
                     if r["vehicle"] in {vehicles[c["name"]] for c in counted}})
    out = {"cases": {}, "band": {}}
    for curve in {r["curve"] for r in rows}:
        for label, points in (("cases", [(vehicles[c["name"]], c["speed_kmh"], c["weight"])
                                         for c in counted]),
                              ("band", [(v, s, 1.0) for v, s in speeds])):
            values = []
            for vehicle, speed, _ in points:
                value = by[(curve, vehicle, speed)]["criterion"]
                reference = by[("initial", vehicle, speed)]["criterion"]
                values.append(value / reference if best["relative"] else value)
            out[label][curve] = aggregate(values, [w for *_, w in points], best["aggregate"])
    return out


def safety_worst(rows) -> dict:
    """{curve: the largest safety_ratio of the constraint-only vehicle(s)' rows}."""
    out = {}
    for r in rows:
        if r["criterion_name"] == "none" and r.get("safety_ratio") is not None:
            out[r["curve"]] = max(out.get(r["curve"], 0.0), r["safety_ratio"])
    return out


def table(rows, best: dict, vehicles: dict) -> list:
    """Markdown lines: every curve at every speed of its vehicles (the cases' speeds in bold;
    ``vehicles`` as for :func:`aggregates`)."""
    cases = {(vehicles[c["name"]], c["speed_kmh"]) for c in best["cases"]}
    lines = ["| curve | l0 [m] | vehicle | v [km/h] | P_CT standing [%] | P_CT seated [%] | "
             "Y/Q [-] | (sum Y)_2m [kN] | dQ/Q0 [-] | QF1 [m/s^3] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    order = {c: k for k, c in enumerate(CURVES)}
    judged = {r["vehicle"] for r in rows if r["criterion_name"] != "none"}
    for r in sorted(rows, key=lambda r: (order.get(r["curve"], 99), r["vehicle"] not in judged,
                                         r["vehicle"], r["speed_kmh"])):
        speed = f"{r['speed_kmh']:g}"
        if (r["vehicle"], r["speed_kmh"]) in cases:
            speed = f"**{speed}**"
        cells = [NAMES.get(r["curve"], r["curve"]), f"{r['l0']:.2f}", r["vehicle"], speed]
        for key, fmt in (("PCT_standing", ".3f"), ("PCT_seated", ".3f"), ("YQ_max", ".3f"),
                         ("sumY_max_kN", ".2f"), ("dQ_Q_max", ".3f"), ("QF1", ".4f")):
            cells.append("-" if r.get(key) is None else format(r[key], fmt))
        if r["status"] != "ok":
            cells[4] = f"{r['status']}: {r['reason']}"
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def summary(rows, best: dict, vehicles: dict, noise: dict | None) -> dict:
    """docs/fleet.csv's row of a fleet result folder (``vehicles`` as for :func:`aggregates`)."""
    agg = aggregates(rows, best, vehicles)["cases"]
    families = {c: agg[c] for c in PRACTICE if c in agg}
    name = min(families, key=families.get)
    cases = ";".join(f"{c['name']}={vehicles[c['name']]}@{c['speed_kmh']:g}km/h"
                     + (f"({c['criterion']})" if c.get("criterion") else "")
                     + ("+safety" if c.get("safety") else "") for c in best["cases"])
    return {"study": best["name"], "route": f"R {best['R']:g} m, H {1000 * best['H']:g} mm",
            "cases": cases, "criterion": best["criterion"],
            "aggregate": f"{best['aggregate']} of the criterion cases"
                         + (" relative to Bloss" if best["relative"] else ""),
            "coefficients": ";".join(f"{name}={a!r}" for name, a
                                     in coefficient_names(best["coefficients"]).items()),
            "l0_m": repr(best["l0"]), "optimum": repr(agg["best"]),
            "bloss": repr(agg["initial"]), "parabola": repr(agg["parabola"]),
            "best_family": NAMES.get(name, name), "best_family_value": repr(families[name]),
            "noise": repr(noise["noise"]) if noise else "", "evaluations": best["evaluations"],
            "wall_time_s": round(best["wall_time"])}


def curves_figure(studies: dict):
    """Curvature k R and cant h / H of every family, the parabola and the optimum along the
    TC, one row of panels per route ({title: (study, best.json)})."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, ROW_INCHES * len(studies)))
    axes = fig.subplots(len(studies), 2, squeeze=False)
    for (title, (study, best)), (ax_k, ax_h) in zip(studies.items(), axes):
        curves = {"best": curve_of(best), "initial": study.initial,
                  "parabola": study.parabola(),
                  **{name: study.family(name) for name in CURVES[3:]}}
        for label, curve in curves.items():
            l = np.linspace(0.0, curve.l0, 400)
            style = dict(plots.STYLE[label], label=NAMES.get(label, label) + f" ({curve.l0:.1f} m)")
            ax_k.plot(l, curve.curvature(l) * curve.R, **style)
            ax_h.plot(l, curve.superelevation(l) / curve.H, **style)
        for ax, what in ((ax_k, "curvature k R [-]"), (ax_h, "cant h / H [-]")):
            ax.set_title(f"{title}: {what.split(' [')[0]}", fontsize=9)
            ax.set_xlabel("l [m]")
            ax.set_ylabel(what)
            ax.grid(alpha=0.3)
        ax_h.legend(fontsize=7)
    return fig


def speed_figure(routes: dict):
    """Against speed, every curve, one row per route ({title: band rows}) and one panel per
    vehicle: a vehicle with a criterion shows it relative to Bloss's at the same speed, a
    constraint-only one its worst safety indicator over its limit."""
    from matplotlib.figure import Figure
    vehicles = list(dict.fromkeys(r["vehicle"] for rows in routes.values() for r in rows))
    fig = Figure(figsize=(5 * len(vehicles), ROW_INCHES * len(routes)))
    axes = fig.subplots(len(routes), len(vehicles), squeeze=False)
    for (title, rows), row_axes in zip(routes.items(), axes):
        bloss = {(r["vehicle"], r["speed_kmh"]): r for r in rows if r["curve"] == "initial"}
        for ax, vehicle in zip(row_axes, vehicles):
            mine = [r for r in rows if r["vehicle"] == vehicle]
            criterion = next((r["criterion_name"] for r in mine
                              if r["criterion_name"] != "none"), None)

            def value(r):
                if criterion is None:
                    return r.get("safety_ratio")
                reference = bloss[(vehicle, r["speed_kmh"])].get("criterion")
                return None if r.get("criterion") is None else r["criterion"] / reference

            what = (f"{vehicle}: {criterion} / Bloss's [-]" if criterion
                    else f"{vehicle}: worst safety / limit [-]")
            for label in CURVES:
                points = sorted((r["speed_kmh"], value(r)) for r in mine
                                if r["curve"] == label and value(r) is not None)
                if points:
                    ax.plot(*zip(*points), marker="o", ms=3,
                            **dict(plots.STYLE[label], label=NAMES.get(label, label)))
            ax.set_title(f"{title}: {what.split(' [')[0]}", fontsize=9)
            ax.set_xlabel("speed [km/h]")
            ax.set_ylabel(what, fontsize=8)
            ax.grid(alpha=0.3)
        row_axes[0].legend(fontsize=7)
    return fig
