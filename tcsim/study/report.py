"""Table 2 of a multi-route study (report.md, report.csv) and redrawing saved results."""

from __future__ import annotations

from pathlib import Path

from tcsim.atomic import ResultFileError, write_atomic
from tcsim.csvfile import read_csv, write_csv
from tcsim.geometry import FAMILIES, coefficient_names
from tcsim.optimize import STATUS_GEOMETRY
from tcsim.study.criteria import criterion_unit, value_name
from tcsim.study.folder import BEST, ResultFolder, curve_of, read_json
from tcsim.study.journal import EVALUATIONS, JournalError, read_records
from tcsim.study.plots import folder_figures, save, study_figures

COLUMNS = ("route", "criterion", "degree", "R", "H_mm", "a_lim", "l0", "speed_kmh", "QF_initial",
           "QF_optimum", "ratio", "QF_parabola", "ratio_parabola", "evaluations",
           "best_evaluation", "penalty_peaks", "slope_start", "slope_end", "coefficients")
# report.csv's and design.csv's units (report_units.csv, design_units.csv); "criterion": the
# unit of the rows' criteria
_UNITS = dict({c: "-" for c in ("degree", "ratio", "ratio_parabola", "evaluations",
                                "best_evaluation", "penalty_peaks", "slope_start", "slope_end",
                                "noise_relative", "band_worst_vs_initial", "band_worst_vs_parabola",
                                "band_worst_vs_families", "pct_lateral_share")},
              R="m", H_mm="mm", a_lim="m/s^2", l0="m", speed_kmh="km/h")
_CRITERION_VALUES = ("QF_initial", "QF_optimum", "QF_parabola", "noise")


def _units(bests: list, columns) -> dict:
    unit = criterion_unit(value_name(b) for b in bests)
    return {c: unit if c in _CRITERION_VALUES else _UNITS.get(c, "") for c in columns}


def penalty_peaks(records: list) -> int:
    """Peaks of a search history (the paper's Fig. 4a): runs of consecutive evaluations whose
    curve broke the geometric conditions and got the penalty QF."""
    rejected = [r.get("status") == STATUS_GEOMETRY for r in records]
    return sum(1 for k, bad in enumerate(rejected) if bad and (k == 0 or not rejected[k - 1]))


def _row(best: dict, folder: Path) -> dict:
    # the optimum's curvature slope at the TC's ends, k'(l) R l0 = g'(u): 0 for Bloss (smooth
    # ends), 1 for the parabola; the paper's "bends in the terminal points"
    curve = curve_of(best) if best["coefficients"] is not None else None  # None: none admissible
    records = read_records(ResultFolder(folder).route(best["name"]).journal, EVALUATIONS)
    return {
        "route": best["name"], "criterion": best["criterion"], "degree": best["degree"],
        "R": best["R"], "H_mm": 1000 * best["H"], "a_lim": best.get("a_lim"),
        "l0": best["l0"], "speed_kmh": best["speed_kmh"], "QF_initial": best["QF_initial"],
        "QF_optimum": best["QF"], "ratio": best.get("ratio_initial"),
        "QF_parabola": best["QF_parabola"], "ratio_parabola": best.get("ratio_parabola"),
        "evaluations": best["evaluations"], "best_evaluation": best.get("best_evaluation"),
        "penalty_peaks": penalty_peaks(records) if records else None,
        "slope_start": float(curve.g(0.0, 1)) if curve else None,
        "slope_end": float(curve.g(1.0, 1)) if curve else None,
        "coefficients": _coefficients_text(best),
    }


def _coefficients_text(best: dict) -> str:
    """"A5=...;A4=...;A3=..." of best.json's optimum at full precision ("" for none)."""
    return ";".join(f"{name}={a!r}" for name, a in
                    coefficient_names(best["coefficients"] or {}).items())


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.5g}"
    return str(value)


def write_report(folder, bests: list, rows=None) -> tuple[Path, Path]:
    """report.csv (one row per route and criterion) and report.md (the same as a table);
    rows: those of the bests, if read already."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rows = rows or [_row(b, folder) for b in bests]
    csv_path, md_path = ResultFolder(folder).report_csv, ResultFolder(folder).report_md
    write_csv(rows, csv_path, COLUMNS, _units(bests, COLUMNS))
    heads = ("route", "criterion", "degree", "R [m]", "H [mm]", "a_lim [m/s^2]", "l0 [m]",
             "v [km/h]", "QF initial", "QF optimum", "optimum / initial", "QF parabola",
             "optimum / parabola", "simulations", "optimum at evaluation", "penalty peaks",
             "k' R l0 at start", "k' R l0 at end", "optimum coefficients")
    lines = [
        "# Optimization results (Table 2)", "",
        "QF in m/s^3 for QF1 and QF2 (m/s^2 for ACC); the parabola is the 3rd-degree parabola at "
        "its own length from (4.4)-(4.5). Per-route folders hold best.json, the journal and the "
        "figures.", "",
        "| " + " | ".join(heads) + " |",
        "|" + "---|" * len(heads),
    ]
    for row in rows:
        lines.append("| " + " | ".join(_cell(row[c]) for c in COLUMNS) + " |")
    write_atomic(md_path, "\n".join(lines) + "\n")
    return md_path, csv_path


DESIGN_COLUMNS = ("route", "study", "criterion", "cases", "aggregate", "coefficients",
                  "QF_initial", "QF_optimum", "QF_parabola", "noise", "noise_relative",
                  "band_worst_vs_initial", "band_worst_vs_parabola", "band_worst_vs_families",
                  "pct_lateral_share")


def _design_row(best: dict, folder: Path) -> dict:
    """A design study's row: its cases and aggregate, the optimum, the aggregates of the
    initial curve, optimum and parabola, the noise near the optimum (noise/noise.json, from
    tcsim noise) and, from band.csv, the optimum's worst ratio to the initial curve, to the
    parabola and to any family of practice there (band_curves) over the band's speeds, and the
    largest share of P_CT's lateral term there."""
    sub = ResultFolder(folder).route(best["name"])
    noise = read_json(sub.noise_json) if sub.noise_json.exists() else {}
    row = {"route": f"R {best['R']:g} m, H {1000 * best['H']:g} mm, l0 {best['l0']:.2f} m",
           "study": best["name"], "criterion": best["criterion"],
           "cases": ";".join(f"{c['name']}={c['speed_kmh']:g}km/h"
                             + (f"x{c['weight']:g}" if c["weight"] != 1 else "")
                             for c in best["cases"]),
           "aggregate": ("relative " if best.get("relative") else "") + best["aggregate"],
           "coefficients": _coefficients_text(best), "QF_initial": best["QF_initial"],
           "QF_optimum": best["QF"], "QF_parabola": best["QF_parabola"],
           "noise": noise.get("noise"), "noise_relative": noise.get("noise_relative")}
    if sub.band.exists():
        band = read_csv(sub.band, ("curve", "speed_kmh", "criterion"))
        value = {(r["curve"], r["speed_kmh"]): r for r in band}
        speeds = sorted({r["speed_kmh"] for r in band})
        def worst(others):
            ratios = [value[("best", v)]["criterion"] / value[(other, v)]["criterion"]
                      for other in others for v in speeds if ("best", v) in value
                      and (other, v) in value and value[(other, v)]["criterion"]]
            return max(ratios) if ratios else None
        for other in ("initial", "parabola"):
            row[f"band_worst_vs_{other}"] = worst([other])
        row["band_worst_vs_families"] = worst(FAMILIES)
        shares = [r["PCT_lateral"] / r[f"PCT_{'seated' if best['criterion'] == 'PCT_seated' else 'standing'}"]
                  for r in band if r["curve"] == "best" and r.get("PCT_lateral") is not None]
        row["pct_lateral_share"] = max(shares) if shares else None
    return row


def write_design(folder, bests: list, rows=None) -> tuple[Path, Path]:
    """design.csv and design.md: one row per design study (best.json with cases); rows:
    those of the bests, if read already."""
    folder = Path(folder)
    rows = rows or [_design_row(b, folder) for b in bests]
    csv_path, md_path = ResultFolder(folder).design_csv, ResultFolder(folder).design_md
    write_csv(rows, csv_path, DESIGN_COLUMNS, _units(bests, DESIGN_COLUMNS))
    lines = ["# Design studies", "", "Aggregates of each curve over the study's cases; the band "
             "columns compare the optimum with the initial curve, the parabola and the families "
             "(band_curves) at the cases' "
             "speeds and halfway between them (band.csv).", "",
             "| " + " | ".join(DESIGN_COLUMNS) + " |", "|" + "---|" * len(DESIGN_COLUMNS)]
    lines += ["| " + " | ".join(_cell(r.get(c)) for c in DESIGN_COLUMNS) + " |" for r in rows]
    write_atomic(md_path, "\n".join(lines) + "\n")
    return md_path, csv_path


def report_folder(folder, html: bool = False) -> list:
    """Redraw the figures of a study folder (best.json inside) or of every route folder below
    it, and rewrite report.md/.csv for several routes; with ``html``, also each study's
    report.html (tcsim.study.page) and the routes' index page. Returns the files written.
    Every file is read and checked before the first is written: a damaged one
    (ResultFileError, JournalError) leaves the folder as it was."""
    from tcsim.study import page as pages
    folder = Path(folder)
    if ResultFolder(folder).best.exists():
        written = study_figures(folder)
        return written + ([pages.write_study_page(folder)] if html else [])
    subs = sorted(p.parent for p in folder.glob(f"*/{BEST}"))
    if not subs:
        raise FileNotFoundError(f"{folder}: no {BEST} in it or in its subfolders")
    figures, bests = {}, []
    for sub in subs:
        figures[sub] = folder_figures(sub)
        bests.append(read_json(ResultFolder(sub).best))
        if bests[-1]["name"] != sub.name:
            raise ResultFileError(f"{ResultFolder(sub).best}: names the route {bests[-1]['name']!r}, "
                                  f"but lies in the route folder {sub.name!r}")
    rows, designs, design_rows = [], [], []
    for sub, best in zip(subs, bests):
        try:
            rows.append(_row(best, folder))
            if best.get("cases"):
                designs.append(best)
                design_rows.append(_design_row(best, folder))
        except (ResultFileError, JournalError):
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ResultFileError(f"{ResultFolder(sub).best}: not a complete {BEST} (its "
                                  f"{exc} is missing or of the wrong kind); delete it and run "
                                  "the study again") from None
    written = []
    for sub, figs in figures.items():
        written += save(figs, ResultFolder(sub).figures)
        if html:
            written.append(pages.write_study_page(sub))
    resolved = [ResultFolder(folder).report_md, ResultFolder(folder).report_csv]
    write_report(folder, bests, rows)
    if designs:
        resolved += list(write_design(folder, designs, design_rows))
    if html:
        resolved.append(pages.write_index_page(folder, bests))
    return written + resolved
