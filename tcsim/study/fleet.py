"""A fleet study: one curve for the traffic a line carries, each vehicle at its own speeds.

A study is a fleet study when its cases name more than one vehicle (tcsim.study.cases: each
case may have its own vehicle, speed, criterion or none, and safety conditions). Its band
check runs every curve (initial, parabola, optimum and the study's band_curves) with each
vehicle at that vehicle's case speeds and the speeds halfway between them, and writes one
row per run into band.csv (:data:`COLUMNS`): the vehicle's criterion, P_CT standing and
seated, the paper's QF1 and the EN 14363 running-safety indicators, so that a designer sees
who gains and who pays. Figures: the criterion against speed, one per vehicle (a vehicle
whose cases have no criterion: the worst safety indicator relative to its limit).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tcsim.study import plots
from tcsim.study.cases import Case, band_speeds
from tcsim.study.criteria import criteria_row
from tcsim.study.results import read_json, write_csv
from tcsim.units import kmh

COLUMNS = ("study", "vehicle", "curve", "speed_kmh", "l0", "status", "criterion_name",
           "criterion", "PCT_standing", "PCT_seated", "QF1", "YQ_max", "YQ_limit",
           "sumY_max_kN", "sumY_limit_kN", "dQ_Q_max", "dQ_Q_limit", "safety_ratio", "reason")
SAFETY = (("YQ_max", "YQ_limit"), ("sumY_max_kN", "sumY_limit_kN"), ("dQ_Q_max", "dQ_Q_limit"))
SAFETY_LABEL = "safety"  # the figure of a vehicle whose cases only constrain
ROW_INCHES = 3.7  # height of a row of panels (one route) in the report's figures


def is_fleet(cases) -> bool:
    """The cases run more than one vehicle."""
    return len({c.vehicle_path for c in cases}) > 1


def vehicle_name(path) -> str:
    """The name a vehicle file gives itself (its ``name``: also in a result folder's models/)."""
    from tcsim.model.parameters import load_vehicle
    return load_vehicle(path).name


def groups(cases) -> dict:
    """{(vehicle file, track file): the cases that run them}, in the cases' order."""
    out = {}
    for case in cases:
        out.setdefault((case.vehicle_path, case.track_path), []).append(case)
    return out


def criterion_name(study, cases) -> str | None:
    """The criterion of a vehicle's cases (the first that has one), None if none has."""
    names = [study.criterion_of(c) for c in cases]
    return next((name for name, _ in names if name is not None), None)


def band(run, best_curve) -> dict:
    """The fleet band check of a StudyRun with an output folder: band.csv and
    {figure name: figure}; each vehicle's runs in runs/band/<vehicle>/<curve>/v<speed>/, a
    case's own run reused."""
    study = run.study
    curves = {"initial": study.initial, "parabola": study.parabola()}
    if best_curve is not None:
        curves["best"] = best_curve
    curves.update({name: study.family(name) for name in study.data["band_curves"]})
    rows, figures = [], {}
    for (vehicle, track), cases in groups(run.cases).items():
        name = criterion_name(study, cases)
        vehicle_rows = vehicle_band(run, curves, cases, run.out / "runs" / "band")
        rows += vehicle_rows
        figures[f"criterion_speed_{vehicle_name(vehicle)}"] = plots.speed_figure(
            [dict(r, criterion=r["criterion"] if name else r.get("safety_ratio"))
             for r in vehicle_rows], name or SAFETY_LABEL, [c.speed_kmh for c in cases])
    write_csv(rows, run.out / plots.BAND, COLUMNS)
    return figures


def vehicle_band(run, curves: dict, cases, root: Path, reuse_cases=True) -> list:
    """Rows of COLUMNS: each curve ({label: curve}) with the vehicle of ``cases`` (one vehicle
    and track) at their speeds and between them, run by ``run`` (a StudyRun) into
    root/<vehicle>/<label>/v<speed>/ or reused from there (or, if ``reuse_cases``, from the
    case's own run, runs/<label>/<case>/, of the initial curve, the parabola and the optimum)."""
    study, template = run.study, cases[0]
    vehicle, track = template.vehicle_path, template.track_path
    name = criterion_name(study, cases)
    group = [Case(f"v{kmh(v):g}", v, vehicle, track, criterion=template.criterion,
                  options=template.options, safety=template.safety)
             for v in band_speeds(cases)]
    by_speed = {c.speed: c for c in cases}
    rows = []
    for label, curve in curves.items():
        folders = {c.name: (run.out / "runs" / label / by_speed[c.speed].name
                            if reuse_cases and c.speed in by_speed
                            and label in ("initial", "parabola", "best")
                            else root / vehicle_name(vehicle) / label / c.name) for c in group}
        runs = run.run_curve(label, curve, group, folders, solution=False)
        route = study.route(curve, run.s0)
        for case in group:
            info, ts = runs[case.name]
            row = {"study": study.name, "vehicle": vehicle_name(vehicle), "curve": label,
                   "speed_kmh": case.speed_kmh, "l0": curve.l0, "status": info["status"],
                   "reason": info["reason"], "criterion_name": name or "none"}
            if info["status"] == "ok" and ts is not None:
                values = criteria_row(study, ts, route)
                row.update({k: values.get(k) for k in ("PCT_standing", "PCT_seated", "QF1")})
                row["criterion"] = info["QF"]
                row.update(safety_row(folders[case.name]))
            rows.append(row)
    return rows


def same_length(run, folder) -> list:
    """The families of practice at the optimum's length (the study's l0), each vehicle at its
    speeds and between them, run by ``run`` (a StudyRun without output folder of the study
    that a fleet result folder holds) into FOLDER/runs/same_length/ (reused when there): rows
    of COLUMNS whose curve is <family>@l0. Separates a family's shape from its length rule."""
    from tcsim.geometry import family_curve
    folder, study = Path(folder), run.study
    r = study.route_data
    curves = {f"{name}@l0": family_curve(name, r["R"], r["cant"], study.l0,
                                         r["viennese_cg_height_m"] if name == "viennese" else None)
              for name in CURVES[3:]}
    # the run folders name the result folder's models/, which the study's files are
    run.out = folder
    run.models = {(kind, path): path for case in study.cases for kind, path in
                  (("vehicle", case.vehicle_path), ("track", case.track_path))}
    return [row for cases in groups(study.cases).values()
            for row in vehicle_band(run, curves, cases, folder / "runs" / "same_length",
                                    reuse_cases=False)]


def safety_row(folder: Path) -> dict:
    """The EN 14363 indicators of a run folder's summary.json and safety_ratio, the largest
    of value / limit (> 1: a limit broken)."""
    summary = read_json(Path(folder) / "summary.json")
    if "YQ_max" not in summary:
        return {}
    out = {k: summary[k] for pair in SAFETY for k in pair}
    out["safety_ratio"] = max(summary[v] / summary[lim] for v, lim in SAFETY)
    return out


# -- the fleet report (docs/fleet.md, docs/fleet.csv): from finished result folders -----------

CURVES = ("best", "initial", "parabola", "clothoid", "cosine", "sine", "helmert", "viennese")
NAMES = {"best": "optimum", "initial": "Bloss", "parabola": "parabola (paper)"}
PRACTICE = ("initial", "clothoid", "cosine", "sine", "helmert", "viennese", "parabola")
REPORT_COLUMNS = ("study", "route", "cases", "criterion", "aggregate", "coefficients", "l0_m",
                  "optimum", "bloss", "parabola", "best_family", "best_family_value",
                  "noise", "evaluations", "wall_time_s")


def read_band(folder, name=plots.BAND) -> list:
    """band.csv (or another table of COLUMNS) of a fleet result folder, numbers as floats
    ('' as None)."""
    import csv
    with open(Path(folder) / name, newline="") as fh:
        rows = list(csv.DictReader(fh))
    for row in rows:
        for key, value in row.items():
            if key not in ("study", "vehicle", "curve", "status", "criterion_name", "reason"):
                row[key] = float(value) if value not in ("", None) else None
    return rows


def aggregates(rows, best: dict) -> dict:
    """{curve: the study's aggregate over its cases' speeds} from band rows: each case's
    criterion relative to the initial curve's (objective.relative) or as it is, combined by
    the aggregate (max or weighted mean) over the cases that have a criterion; and the same
    over every speed of the band ({curve: value} under key 'band')."""
    from tcsim.study.cases import aggregate
    counted = [c for c in best["cases"] if c.get("criterion") != "none"]
    by = {(r["curve"], r["vehicle"], round(r["speed_kmh"], 6)): r for r in rows}
    vehicles = {c["name"]: vehicle_name(c["vehicle"]) for c in best["cases"]}
    speeds = sorted({(r["vehicle"], round(r["speed_kmh"], 6)) for r in rows
                     if r["vehicle"] in {vehicles[c["name"]] for c in counted}})
    out = {"cases": {}, "band": {}}
    for curve in {r["curve"] for r in rows}:
        for label, points in (("cases", [(vehicles[c["name"]], round(c["speed_kmh"], 6), c["weight"])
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


def table(rows, best: dict) -> list:
    """Markdown lines: every curve at every speed of its vehicles (the cases' speeds in bold)."""
    cases = {(vehicle_name(c["vehicle"]), round(c["speed_kmh"], 6)) for c in best["cases"]}
    lines = ["| curve | l0 [m] | vehicle | v [km/h] | P_CT standing [%] | P_CT seated [%] | "
             "Y/Q [-] | (sum Y)_2m [kN] | dQ/Q0 [-] | QF1 [m/s^3] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    order = {c: k for k, c in enumerate(CURVES)}
    for r in sorted(rows, key=lambda r: (order.get(r["curve"], 99), r["vehicle"] != "passenger_coach",
                                         r["speed_kmh"])):
        speed = f"{r['speed_kmh']:g}"
        if (r["vehicle"], round(r["speed_kmh"], 6)) in cases:
            speed = f"**{speed}**"
        cells = [NAMES.get(r["curve"], r["curve"]), f"{r['l0']:.2f}", r["vehicle"], speed]
        for key, fmt in (("PCT_standing", ".3f"), ("PCT_seated", ".3f"), ("YQ_max", ".3f"),
                         ("sumY_max_kN", ".2f"), ("dQ_Q_max", ".3f"), ("QF1", ".4f")):
            cells.append("-" if r.get(key) is None else format(r[key], fmt))
        if r["status"] != "ok":
            cells[4] = f"{r['status']}: {r['reason']}"
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def summary(folder, rows, best: dict, noise: dict | None) -> dict:
    """docs/fleet.csv's row of a fleet result folder."""
    agg = aggregates(rows, best)["cases"]
    families = {c: agg[c] for c in PRACTICE if c in agg}
    name = min(families, key=families.get)
    cases = ";".join(f"{c['name']}={vehicle_name(c['vehicle'])}@{c['speed_kmh']:g}km/h"
                     + (f"({c['criterion']})" if c.get("criterion") else "")
                     + ("+safety" if c.get("safety") else "") for c in best["cases"])
    return {"study": best["name"], "route": f"R {best['R']:g} m, H {1000 * best['H']:g} mm",
            "cases": cases, "criterion": best["criterion"],
            "aggregate": f"{best['aggregate']} of the criterion cases"
                         + (" relative to Bloss" if best["relative"] else ""),
            "coefficients": ";".join(f"A{j}={a!r}" for j, a in best["coefficients"].items()),
            "l0_m": repr(best["l0"]), "optimum": repr(agg["best"]),
            "bloss": repr(agg["initial"]), "parabola": repr(agg["parabola"]),
            "best_family": NAMES.get(name, name), "best_family_value": repr(families[name]),
            "noise": repr(noise["noise"]) if noise else "", "evaluations": best["evaluations"],
            "wall_time_s": round(best["wall_time"])}


def curves_figure(studies: dict):
    """Curvature k R and cant h / H of every family, the parabola and the optimum along the
    TC, one row of panels per route ({title: (study, best.json)})."""
    from matplotlib.figure import Figure

    from tcsim.study.results import curve_of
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
    """The coach's P_CT (standing) relative to Bloss's at the same speed and the freight car's
    worst safety ratio against speed, every curve, one row per route ({title: band rows})."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, ROW_INCHES * len(routes)))
    axes = fig.subplots(len(routes), 2, squeeze=False)
    for (title, rows), (ax_c, ax_f) in zip(routes.items(), axes):
        bloss = {(r["vehicle"], round(r["speed_kmh"], 6)): r for r in rows
                 if r["curve"] == "initial"}

        def value(r, key):
            if key != "PCT_standing" or r.get(key) is None:
                return r.get(key)
            return r[key] / bloss[(r["vehicle"], round(r["speed_kmh"], 6))][key]

        for ax, vehicle, key, what in ((ax_c, "passenger_coach", "PCT_standing",
                                        "coach: P_CT standing / Bloss's [-]"),
                                       (ax_f, "freight_2axle", "safety_ratio",
                                        "freight car: worst safety / limit [-]")):
            for label in CURVES:
                points = sorted((r["speed_kmh"], value(r, key)) for r in rows
                                if r["curve"] == label and r["vehicle"] == vehicle
                                and r.get(key) is not None)
                if points:
                    ax.plot(*zip(*points), marker="o", ms=3,
                            **dict(plots.STYLE[label], label=NAMES.get(label, label)))
            ax.set_title(f"{title}: {what.split(' [')[0]}", fontsize=9)
            ax.set_xlabel("speed [km/h]")
            ax.set_ylabel(what, fontsize=8)
            ax.grid(alpha=0.3)
        ax_c.legend(fontsize=7)
    return fig
