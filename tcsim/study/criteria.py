"""A curve's criteria: every criterion of one run, and the rows of a curve across speeds.

The band check of a study (band.csv) and ``tcsim compare --speed`` read their runs the same
way: the study's own criterion beside the paper's QF1 and QF2, the comfort-filtered ones and
P_CT (:data:`SPEED_COLUMNS`).
"""

from __future__ import annotations

from pathlib import Path

from tcsim import comfort
from tcsim.objectives import COMFORT_FILTERED, CRITERION_UNITS, criterion_value
from tcsim.study.cases import Case

# a row of a curve at a speed: the study's criterion, the paper's QF1 and QF2, the
# comfort-filtered QF1 and QF2 (tcsim.objectives.COMFORT_FILTERED), P_CT and its two terms
# (lateral, roll) for the posture of the study's criterion (standing unless PCT_seated)
SPEED_COLUMNS = ("study", "curve", "speed_kmh", "l0", "status", "criterion", "QF1", "QF2",
                 "QF1_filtered", "QF2_filtered", "PCT_standing", "PCT_seated", "PCT_lateral",
                 "PCT_roll", "reason")
_SPEED_UNITS = {"study": "", "curve": "", "speed_kmh": "km/h", "l0": "m", "status": "",
                "QF1": "m/s^3", "QF2": "m/s^3", "QF1_filtered": "m/s^3", "QF2_filtered": "m/s^3",
                "PCT_standing": "%", "PCT_seated": "%", "PCT_lateral": "%", "PCT_roll": "%",
                "reason": ""}


def criterion_unit(criteria) -> str:
    """The unit of a column holding the value of each row's criterion (one of ``criteria``;
    "relative QF1": a relative objective's, a ratio): theirs if they share one, else each
    criterion's ("QF1 m/s^3; PCT_standing %")."""
    def unit(name):
        return "-" if name.startswith("relative ") else CRITERION_UNITS.get(name, "?")
    criteria = sorted(set(criteria))
    units = {unit(c) for c in criteria}
    if len(units) == 1:
        return units.pop()
    return "; ".join(f"{c} {unit(c)}" for c in criteria)


def value_name(best: dict) -> str:
    """What best.json's QF values are: its criterion, or "relative <criterion>" for a
    relative objective's aggregate (each case divided by the initial curve's: a ratio)."""
    return ("relative " if best.get("relative") else "") + str(best.get("criterion"))


def speed_units(studies) -> dict:
    """{column: unit} of SPEED_COLUMNS for the rows of ``studies`` (band.csv, compare --speed)."""
    return dict(_SPEED_UNITS, criterion=criterion_unit(s.criterion for s in studies))


def criteria_row(study, ts: dict, route) -> dict:
    """Every criterion of one run: the study's own (with its options), the paper's QF1 and
    QF2, the comfort-filtered ones, P_CT standing and seated and the two terms of P_CT for
    the study's posture [m/s^3, %]."""
    row, missing = {}, []

    def value(column, function):
        try:
            return function()
        except ValueError as exc:  # e.g. a run too short for P_CT's interval: that column only
            missing.append(f"{column}: {exc}")
            return None

    row["criterion"] = value("criterion", lambda: study.objective.value(ts, route))
    for name in ("QF1", "QF2"):
        row[name] = value(name, lambda: criterion_value(name, ts, route))
        row[f"{name}_filtered"] = value(f"{name}_filtered", lambda: criterion_value(
            name, ts, route, settings=COMFORT_FILTERED))
    for posture in comfort.POSTURES:
        row[f"PCT_{posture}"] = value(f"PCT_{posture}", lambda: criterion_value(
            f"PCT_{posture}", ts, route))
    row["PCT_lateral"], row["PCT_roll"] = value(
        "PCT terms", lambda: comfort.pct_peaks(ts, route).terms(study.objective.posture)
    ) or (None, None)
    if missing:
        row["reason"] = "; ".join(missing)
    return row


def speed_rows(run, curves: dict, speeds, root: Path | None, known=None) -> list:
    """Rows of SPEED_COLUMNS: each curve ({label: curve}) at each speed with the study's
    vehicle and track (speeds: {speed as the table shows it [km/h]: speed run [m/s]}), run by
    ``run`` (an Evaluator; side by side when it has workers) into root/<label>/v<speed>/
    (None: in memory), or read from there, or from the folder ``known[(label, speed
    [m/s])]``, when they were run before."""
    study, rows, known = run.study, [], known or {}
    with run.progress.task(f"[{study.name}] {len(curves)} curves x {len(speeds)} speeds",
                           len(curves) * len(speeds), "simulations"):
        for label, curve in curves.items():
            cases = {shown: Case(f"v{shown:g}", v, study.vehicle_path, study.track_path)
                     for shown, v in speeds.items()}
            folders = {c.name: known.get((label, c.speed),
                                         Path(root) / label / c.name if root is not None else None)
                       for c in cases.values()}
            runs = run.run_curve(label, curve, list(cases.values()), folders, solution=False)
            route = study.route(curve, run.s0)
            for shown, case in cases.items():
                info, ts = runs[case.name]
                row = {"study": study.name, "curve": label, "speed_kmh": shown,
                       "l0": curve.l0, "status": info["status"], "reason": info["reason"]}
                if info["status"] == "ok" and ts is not None:
                    row.update(criteria_row(study, ts, route))  # its reason: criteria it lacks
                rows.append(row)
    return rows
