"""EN 14363 running-safety indicators (tcsim.safety) of the initial, parabola and optimum curves
of a multi-route result folder such as Table 2's: one row per route, each indicator for the
three curves beside its limit.

Each run folder (<route>/runs/{initial,parabola,best}/) gives its summary.json; where that
predates the indicators (runs before tcsim.safety), they are computed from its timeseries.csv
with the vehicle file its run.json names (static wheel load, track-shift alpha) and the route's
radius, as tcsim.simulate does for every new run.

    python benchmarks/safety_table2.py output/table2 [--csv safety.csv]

prints a Markdown table (docs/stability.md) and, with --csv, writes one row per run.
"""

import argparse
import json
import sys
from pathlib import Path

from tcsim import timeseries
from tcsim.csvfile import write_csv
from tcsim.model.parameters import load_vehicle
from tcsim.safety import safety_indicators

CURVES = (("initial", "initial"), ("parabola", "parabola"), ("best", "optimum"))
FIELDS = ("route", "curve", "R_m", "speed_kmh", "status", "YQ_max", "YQ_limit", "YQ_wheel",
          "YQ_s", "sumY_max_kN", "sumY_limit_kN", "sumY_wheelset", "sumY_s", "dQ_Q_max",
          "dQ_Q_limit", "dQ_Q_wheel", "dQ_Q_s", "safety_ok", "source")


def run_indicators(run_dir):
    """The safety indicators of one run folder (dict of tcsim.safety.safety_indicators with
    "status" and "source": "summary" or "timeseries")."""
    run_dir = Path(run_dir)
    summary = json.loads((run_dir / "summary.json").read_text())
    where = dict(R_m=summary["route"]["R"], speed_kmh=summary["speed_kmh"],
                 status=summary["status"])
    if "YQ_max" in summary:
        return dict({k: summary[k] for k in FIELDS[5:-1]}, source="summary", **where)
    run = json.loads((run_dir / "run.json").read_text())
    vehicle = load_vehicle(run["vehicle"])
    series = timeseries.read(run_dir / timeseries.FILENAME)
    out = safety_indicators(series, vehicle.static_wheel_load, vehicle.track_shift_alpha,
                            where["R_m"])
    return dict(out, source="timeseries", **where)


def collect(folder):
    """One row per run of every route folder under `folder` that has runs/ (FIELDS)."""
    rows = []
    for route in sorted(p for p in Path(folder).iterdir() if (p / "runs").is_dir()):
        for label, name in CURVES:
            if (route / "runs" / label / "summary.json").exists():
                rows.append(dict(run_indicators(route / "runs" / label), route=route.name,
                                 curve=name))
    return rows


def markdown(rows):
    """One line per route: each indicator for initial / parabola / optimum, and the limits."""
    routes = {}
    for r in rows:
        routes.setdefault(r["route"], {})[r["curve"]] = r
    names = [name for _, name in CURVES]
    lines = ["| route | R [m], V [km/h] | (Y/Q)_2m max | (sum Y)_2m max [kN] | Delta Q / Q0 max "
             "| all within |", "|---|---|---|---|---|---|"]

    def three(runs, key, fmt):
        return " / ".join(fmt.format(runs[n][key]) if n in runs else "-" for n in names)

    for route, runs in routes.items():
        any_run = next(iter(runs.values()))
        ok = "yes" if all(r["safety_ok"] for r in runs.values()) else "no"
        lines.append(f"| {route} | {any_run['R_m']:g}, {any_run['speed_kmh']:g} | "
                     f"{three(runs, 'YQ_max', '{:.3f}')} (lim "
                     f"{any_run['YQ_limit']:g}) | {three(runs, 'sumY_max_kN', '{:.1f}')} (lim "
                     f"{any_run['sumY_limit_kN']:.1f}) | {three(runs, 'dQ_Q_max', '{:.3f}')} "
                     f"(lim {any_run['dQ_Q_limit']:g}) | {ok} |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", help="multi-route result folder (e.g. output/table2)")
    parser.add_argument("--csv", help="also write one row per run here")
    args = parser.parse_args(argv)
    if not Path(args.folder).is_dir():
        print(f"{args.folder}: no such folder", file=sys.stderr)
        return 2
    rows = collect(args.folder)
    if not rows:
        print(f"{args.folder}: no route folder with runs/", file=sys.stderr)
        return 2
    print("curves: initial / parabola / optimum")
    print(markdown(rows))
    statuses = {r["status"] for r in rows}
    print(f"{len(rows)} runs, statuses {sorted(statuses)}; indicators from "
          f"{sorted({r['source'] for r in rows})}")
    if args.csv:
        write_csv(rows, args.csv, FIELDS)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
