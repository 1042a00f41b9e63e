"""The tables and figures of docs/fleet.md and docs/fleet.csv, from finished fleet studies.

    PYTHONPATH=. python docs/make_fleet.py output/fleet/route01 output/fleet/route03

Each folder is a result folder of a studies/fleet/ study (run, then `tcsim noise ... --curve
best --out FOLDER`). Writes docs/fleet.csv, docs/figures/fleet_curves.png and
docs/figures/fleet_speed.png, and prints the Markdown tables (per route: every curve at every
speed; the aggregates and the noise) that docs/fleet.md holds.
"""

import argparse
from pathlib import Path

from tcsim.csvfile import write_csv
from tcsim.study import fleet, plots
from tcsim.study.evaluator import Evaluator
from tcsim.study.folder import ResultFolder, read_json
from tcsim.study.schema import load_study

DOCS = Path(__file__).resolve().parent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path, help="fleet result folders")
    parser.add_argument("--same-length", action="store_true",
                        help="first run (or reuse) the families at the optimum's length into "
                        "FOLDER/runs/same_length/ and FOLDER/same_length.csv")
    parser.add_argument("--workers", type=int, default=2, help="processes for those runs")
    args = parser.parse_args()
    rows_by, studies, summaries = {}, {}, []
    for folder in map(ResultFolder, args.folders):
        best = read_json(folder.best)
        noise = read_json(folder.noise_json) if folder.noise_json.exists() else None
        study = load_study(folder.resolved)
        if args.same_length:
            with Evaluator(study, args.workers, progress=print) as evaluator:
                same = fleet.same_length(evaluator, folder)
            write_csv(same, folder.same_length, fleet.COLUMNS, fleet.units(same))
        rows = fleet.read_band(folder.band)
        if folder.same_length.exists():
            rows += fleet.read_band(folder.same_length)
        vehicles = fleet.case_vehicles(study)
        title = f"{best['name']} (R {best['R']:g} m, H {1000 * best['H']:g} mm)"
        rows_by[title], studies[title] = rows, (study, best)
        summaries.append(fleet.summary(rows, best, vehicles, noise))
        agg = fleet.aggregates(rows, best, vehicles)
        worst = fleet.safety_worst(rows)
        print(f"\n### {title}\n")
        print("\n".join(fleet.table(rows, best, vehicles)))
        print("\n| curve | l0 [m] | aggregate over the cases | over the band | freight car's "
              "worst safety ratio |\n|---|---|---|---|---|")
        l0 = {r["curve"]: r["l0"] for r in rows}
        for curve in [c for c in fleet.CURVES if c in l0] + sorted(c for c in l0
                                                                   if c not in fleet.CURVES):
            print(f"| {fleet.NAMES.get(curve, curve)} | {l0[curve]:.2f} | "
                  f"{agg['cases'][curve]:.5f} | {agg['band'][curve]:.5f} | "
                  f"{worst.get(curve, float('nan')):.3f} |")
        if noise:
            print(f"\nnoise of the aggregate near the optimum: {noise['noise']:.3g} "
                  f"({100 * noise['noise_relative']:.3g} %), {noise['ok']}/{noise['points']} "
                  f"runs ok, steps of {noise['step']:g} along {noise['direction']}")
    write_csv(summaries, DOCS / "fleet.csv", fleet.REPORT_COLUMNS)
    plots.save({"fleet_curves": fleet.curves_figure(studies),
                "fleet_speed": fleet.speed_figure(rows_by)}, DOCS / "figures")


if __name__ == "__main__":
    main()
