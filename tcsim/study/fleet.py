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

from tcsim.csvfile import write_csv
from tcsim.study import plots
from tcsim.study.band import band_speeds
from tcsim.study.cases import Case
from tcsim.study.criteria import criteria_row, criterion_unit
from tcsim.study.folder import RUNS, read_json
from tcsim.units import kmh

COLUMNS = ("study", "vehicle", "curve", "speed_kmh", "l0", "status", "criterion_name",
           "criterion", "PCT_standing", "PCT_seated", "QF1", "YQ_max", "YQ_limit",
           "sumY_max_kN", "sumY_limit_kN", "dQ_Q_max", "dQ_Q_limit", "safety_ratio", "reason")
SAFETY = (("YQ_max", "YQ_limit"), ("sumY_max_kN", "sumY_limit_kN"), ("dQ_Q_max", "dQ_Q_limit"))
# band_units.csv (criterion: the unit of the vehicles' criteria)
UNITS = dict(dict.fromkeys(COLUMNS, ""), speed_kmh="km/h", l0="m", PCT_standing="%",
             PCT_seated="%", QF1="m/s^3", YQ_max="-", YQ_limit="-", sumY_max_kN="kN",
             sumY_limit_kN="kN", dQ_Q_max="-", dQ_Q_limit="-", safety_ratio="-")
SAFETY_LABEL = "safety"  # the figure of a vehicle whose cases only constrain


def is_fleet(cases) -> bool:
    """The cases run more than one vehicle."""
    return len({c.vehicle_path for c in cases}) > 1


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
    rows, figures, names = [], {}, []
    vehicles = groups(study.cases)
    with evaluator.progress.task(f"[{study.name}] fleet band: {len(vehicles)} vehicles x "
                                 f"{len(curves)} curves", len(curves) * sum(
                                     len(band_speeds(cases)) for cases in vehicles.values()),
                                 "simulations"):
        for (vehicle, track), cases in vehicles.items():
            name, template = criterion_name(study, cases), next(c for c in cases)
            names.append(name)
            group = [Case(f"v{kmh(v):g}", v, vehicle, track, criterion=template.criterion,
                          options=template.options, safety=template.safety)
                     for v in band_speeds(cases)]
            by_speed = {c.speed: c for c in cases}
            root = folder.band_runs / Path(vehicle).stem
            vehicle_rows = []
            for label, curve in curves.items():
                # a case's own run (runs/<label>/<case>/) is the band's run at its speed
                folders = {c.name: (folder.run(label, by_speed[c.speed].name)
                                    if c.speed in by_speed and label in RUNS
                                    else root / label / c.name) for c in group}
                runs = evaluator.run_curve(label, curve, group, folders, solution=False)
                route = study.route(curve, evaluator.s0)
                for case in group:
                    info, ts = runs[case.name]
                    row = {"study": study.name, "vehicle": Path(vehicle).stem, "curve": label,
                           "speed_kmh": case.speed_kmh, "l0": curve.l0, "status": info["status"],
                           "reason": info["reason"], "criterion_name": name or "none"}
                    if info["status"] == "ok" and ts is not None:
                        values = criteria_row(study, ts, route)
                        row.update({k: values.get(k)
                                    for k in ("PCT_standing", "PCT_seated", "QF1")})
                        row["criterion"] = info["QF"]
                        row.update(safety_row(folders[case.name]))
                    vehicle_rows.append(row)
            rows += vehicle_rows
            figures[f"criterion_speed_{Path(vehicle).stem}"] = plots.speed_figure(
                [dict(r, criterion=r["criterion"] if name else r.get("safety_ratio"))
                 for r in vehicle_rows], name or SAFETY_LABEL, [c.speed_kmh for c in cases])
    write_csv(rows, folder.band, COLUMNS,
              dict(UNITS, criterion=criterion_unit(n for n in names if n is not None)))
    return figures


def safety_row(run_folder: Path) -> dict:
    """The EN 14363 indicators of a run folder's summary.json and safety_ratio, the largest
    of value / limit (> 1: a limit broken)."""
    summary = read_json(Path(run_folder) / "summary.json")
    if "YQ_max" not in summary:
        return {}
    out = {k: summary[k] for pair in SAFETY for k in pair}
    out["safety_ratio"] = max(summary[v] / summary[lim] for v, lim in SAFETY)
    return out
